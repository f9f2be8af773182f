"""Render the policy's training data in procedurally generated offices.

    python runners/make_dataset.py --recipe expert --rooms 128 --out data/sim_dataset_v2.npz --workers 2
    python runners/make_dataset.py --recipe expert --rooms 128 --alt-goals 3 --out data/sim_dataset_v4.npz
    python runners/make_dataset.py --recipe expert --rooms 128 --alt-goals 5 --alt-fov 270 --alt-goal-frames \
        --out data/sim_dataset_v5.npz
    python runners/make_dataset.py --recipe v1 --rooms 64 --out data/sim_dataset.npz   # the v1 data

``--recipe expert`` (default): DART expert demonstrations with clutter, near-obstacle starts and
several goals per start (:mod:`odg.training.expert_data`); ``v1``: the pure-pursuit trajectories
the ``nomad_sim_v1`` checkpoint was trained on (:mod:`odg.training.datagen`). Rooms come from :func:`odg.sim.procgen.generate_office` with the ``train`` seed range (never an
evaluation layout). Output: one ``.npz`` with ``frames`` (N, 96, 96, 3) uint8, ``poses`` (N, 3)
and ``traj_ids`` (N,) (and, for ``expert``, the label positions ``labels`` (N, 8, 2); with
``--alt-goals K`` also ``alt_labels`` (N, K, 8, 2), the same frames' labels toward K other goals; with
``--alt-goal-frames`` also those goals' views ``alt_goal_frames`` (M, 96, 96, 3), each step's index
into them ``alt_goal_idx`` (N, K) (-1: none) and its route length in steps ``alt_goal_steps`` (N, K)), plus the
generator settings. Deterministic for a given ``--seed``.
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from odg.sim.world import RobotSpec  # noqa: E402
from odg.training.datagen import DataGenConfig, record_room  # noqa: E402
from odg.training.expert_data import ExpertDataConfig, record_room_expert  # noqa: E402


def _one(args):
    seed, cfg = args
    import torch

    torch.set_num_threads(1)
    return seed, (record_room_expert(seed, cfg) if isinstance(cfg, ExpertDataConfig) else record_room(seed, cfg))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--recipe", choices=["expert", "v1"], default="expert")
    ap.add_argument("--rooms", type=int, default=128)
    ap.add_argument("--seed", type=int, default=0, help="first room seed (train split)")
    ap.add_argument("--trajs-per-room", type=int, default=None, help="v1 only (default 2)")
    ap.add_argument("--steps", type=int, default=None, help="max steps per trajectory (v1 240, expert 100)")
    ap.add_argument("--alt-goals", type=int, default=0,
                    help="expert only: labels toward this many other goals per step too (v4: 3; 0: v2's data)")
    ap.add_argument("--alt-fov", type=float, default=ExpertDataConfig.alt_fov_deg,
                    help="expert only: the alternatives' goals lie one per equal sector of this fan (deg; v4 180, v5 270)")
    ap.add_argument("--alt-goal-frames", action="store_true",
                    help="expert only: also render each alternative goal's view (v5: goal-conditioned samples)")
    ap.add_argument("--alt-goal-clearance", type=float, default=None,
                    help="expert only: the alternatives' goals lie at least this far (m, centre) from obstacles "
                         f"(default: the starts' and goals' 0.3; the planner needs the robot radius, {RobotSpec().radius:g} m)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="data/sim_dataset_v2.npz")
    a = ap.parse_args(argv)
    if a.recipe == "v1":
        cfg = DataGenConfig(trajs_per_room=a.trajs_per_room or DataGenConfig.trajs_per_room,
                            max_steps_per_traj=a.steps or DataGenConfig.max_steps_per_traj)
    else:
        cfg = ExpertDataConfig(max_steps_per_traj=a.steps or ExpertDataConfig.max_steps_per_traj,
                               alt_goals=a.alt_goals, alt_fov_deg=a.alt_fov, alt_goal_frames=a.alt_goal_frames, alt_goal_clearance=a.alt_goal_clearance)
    seeds = list(range(a.seed, a.seed + a.rooms))
    parts: dict[int, dict] = {}
    t0 = time.time()
    with ProcessPoolExecutor(a.workers) as ex:
        for k, (seed, d) in enumerate(ex.map(_one, [(s, cfg) for s in seeds])):
            parts[seed] = d
            n = sum(len(p["frames"]) for p in parts.values())
            print(f"[make_dataset] room {k + 1}/{len(seeds)} seed={seed} frames={len(d['frames'])} total={n} "
                  f"elapsed={time.time() - t0:.0f}s", flush=True)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    keys = ("frames", "poses", "traj_ids") + (("labels",) if a.recipe == "expert" else ()) + \
        (("alt_labels",) if a.recipe == "expert" and a.alt_goals else ())
    cat = {key: np.concatenate([parts[s][key] for s in seeds]) for key in keys}
    if a.recipe == "expert" and a.alt_goals and a.alt_goal_frames:
        offsets = np.cumsum([0] + [len(parts[s]["alt_goal_frames"]) for s in seeds])
        cat["alt_goal_frames"] = np.concatenate([parts[s]["alt_goal_frames"] for s in seeds])
        cat["alt_goal_idx"] = np.concatenate([np.where(parts[s]["alt_goal_idx"] >= 0, parts[s]["alt_goal_idx"] + o, -1)
                                              for s, o in zip(seeds, offsets)])
        cat["alt_goal_steps"] = np.concatenate([parts[s]["alt_goal_steps"] for s in seeds])
    tmp = out.with_suffix(".tmp.npz")
    np.savez(tmp, **cat, rate_hz=cfg.rate_hz, room_seeds=np.array(seeds), config=str(asdict(cfg)), recipe=a.recipe)
    tmp.replace(out)
    print(f"[make_dataset] wrote {out}: {len(cat['frames'])} frames from {len(seeds)} rooms in {time.time() - t0:.0f}s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
