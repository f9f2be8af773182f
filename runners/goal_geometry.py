"""Where the goal trials' goals lie, against the training data's goals: each goal's clearance
(centre to the nearest obstacle) and its goal image's view depth (free distance ahead).

    python runners/goal_geometry.py --out docs/results/goal_geometry/v5                     # ~20 s
    python runners/goal_geometry.py --alt-goal-clearance 0.18 --out docs/results/goal_geometry/v10_rule

Trial goals: ``odg.training.policy_eval.goal_trial_setup`` of seeds 500 .. 500 + ``--trials`` - 1 (the gate's
500-509, then the fresh trials). Data goals, from ``--data`` (the v5 data by default):
* ``own``: every recorded frame, as the goal image of an own-route sample (its pose and heading);
* ``alternatives``: the expert data's rule for the alternatives' goals (``sector_goals``, then the
  planned route's last leg as the goal image's heading), drawn afresh at ``--views`` recorded
  poses in each of ``--rooms`` rooms; ``--alt-goal-clearance`` as ``make_dataset.py``'s.
Writes ``goal_geometry.json`` (quantiles and the shares under policy_eval's ``GOAL_CLEAR_NEAR_M``
and ``GOAL_VIEW_NEAR_M``, per set, and the trials' values per seed) to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from odg.cli import user_errors  # noqa: E402
from odg.errors import OdgError  # noqa: E402
from odg.planning.global_planner import inflated_costmap  # noqa: E402
from odg.sim.groundtruth import scene_grid  # noqa: E402
from odg.sim.procgen import generate_office  # noqa: E402
from odg.sim.world import RobotSpec  # noqa: E402
from odg.training.datagen import clearance_at  # noqa: E402
from odg.training.expert_data import ExpertDataConfig, _plan, add_clutter, sector_goals  # noqa: E402
from odg.training.policy_eval import GOAL_CLEAR_NEAR_M, GOAL_VIEW_NEAR_M, goal_trial_setup, goal_view_depth  # noqa: E402

V5 = ExpertDataConfig(alt_goals=5, alt_fov_deg=270, alt_goal_frames=True)  # make_dataset.py's v5 flags


def describe(clear: np.ndarray, view: np.ndarray) -> dict:
    """Quantiles (10/50/90 %) and the shares under the eval's near thresholds."""
    q = lambda x: np.quantile(x, [0.1, 0.5, 0.9]).round(2).tolist() if len(x) else []  # noqa: E731
    out = {"n": int(len(view)), "view_depth_q10_50_90_m": q(view),
           "share_view_near": float(np.mean(view < GOAL_VIEW_NEAR_M)) if len(view) else float("nan")}
    if clear is not None:
        out.update({"clearance_q10_50_90_m": q(clear),
                    "share_clear_near": float(np.mean(clear < GOAL_CLEAR_NEAR_M)) if len(clear) else float("nan")})
    return out


def measure(data: str, trials: int, rooms: int, views: int, alt_goal_clearance: float | None, seed: int = 0,
            robot: RobotSpec = RobotSpec()) -> dict:
    """The trials' and the data's goal geometry; ``robot``: the body the data was recorded with
    (its radius inflates the plans; default: the TurtleBot 4 of ``conf/robot``)."""
    d = np.load(data)
    poses, room_of = d["poses"], d["traj_ids"] // 1000  # expert data: trajectory id = room seed * 1000 + k
    per_trial = []
    for s in range(500, 500 + trials):
        st = goal_trial_setup(s, robot)
        if st is not None:
            per_trial.append({"seed": s, "goal_clearance_m": st["goal_clearance_m"],
                              "goal_view_depth_m": goal_view_depth(st["grid"], st["goal"], st["goal_yaw"])})
    cfg = replace(V5, alt_goal_clearance=alt_goal_clearance)
    rng = np.random.default_rng(seed)
    own_view, alt_clear, alt_view = [], [], []
    all_rooms = np.unique(room_of)
    for r in all_rooms:
        layout, _ = add_clutter(generate_office(int(r), split="train"), np.random.default_rng(int(r)), cfg, robot)
        grid = scene_grid(layout)  # the recorded scene: the room and its clutter (record_room_expert's draws)
        clear = inflated_costmap(grid, robot_radius=robot.radius).clearance_m
        idx = np.flatnonzero(room_of == r)
        own_view += [goal_view_depth(grid, poses[i, :2], float(poses[i, 2])) for i in idx]
        if r not in all_rooms[:rooms]:
            continue
        for i in rng.choice(idx, min(views, len(idx)), replace=False):
            for g in sector_goals(poses[i], clear, grid.origin_xy, grid.resolution, rng, cfg):
                path = None if g is None else _plan(grid, poses[i, :2], g, robot.radius)
                if path is None or len(path) < 4:
                    continue
                alt_clear.append(clearance_at(clear, path[-1], grid.origin_xy, grid.resolution))
                alt_view.append(goal_view_depth(grid, path[-1], math.atan2(*(path[-1] - path[-4])[::-1])))
    tc = np.array([t["goal_clearance_m"] for t in per_trial])
    tv = np.array([t["goal_view_depth_m"] for t in per_trial])
    return {"data": data, "alt_goal_clearance": alt_goal_clearance, "near_thresholds_m":
            {"clearance": GOAL_CLEAR_NEAR_M, "view_depth": GOAL_VIEW_NEAR_M},
            "trials": describe(tc, tv), "data_own_route_goal_frames": describe(None, np.array(own_view)),
            "data_alternative_goals": describe(np.array(alt_clear), np.array(alt_view)), "per_trial": per_trial}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="data/sim_dataset_v5.npz")
    ap.add_argument("--trials", type=int, default=70, help="trial seeds 500 .. 500 + this - 1")
    ap.add_argument("--rooms", type=int, default=24, help="rooms whose poses draw alternative goals")
    ap.add_argument("--views", type=int, default=10, help="recorded poses per such room")
    ap.add_argument("--alt-goal-clearance", type=float, default=None)
    ap.add_argument("--out", default="docs/results/goal_geometry")
    a = ap.parse_args(argv)
    with user_errors():
        if not Path(a.data).exists():
            raise OdgError(f"{a.data} not found; make it first: python runners/make_dataset.py (README, 'The policy')")
        res = measure(a.data, a.trials, a.rooms, a.views, a.alt_goal_clearance)
        out = Path(a.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "goal_geometry.json").write_text(json.dumps(res, indent=1))
        for k in ("trials", "data_own_route_goal_frames", "data_alternative_goals"):
            print(f"{k:28s} {json.dumps(res[k])}")
        print(f"wrote {out / 'goal_geometry.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
