"""Is the policy good enough? Unguided exploration and goal reaching in unseen rooms (the
library of ``runners/eval_policy.py``, its command line)::

    python runners/eval_policy.py --rooms 20 --seconds 60 [--checkpoint PATH] [--out DIR] [--masked-goal-control]
    python runners/eval_policy.py --resummarize docs/results/policy_eval_v10   # summary + gates from the archive
    python runners/eval_policy.py --resummarize DIR --seed 10                # an archive made with --seed 10
    python runners/eval_policy.py --compare DIR_A DIR_B    # two checkpoints on the same goal trials: exact McNemar

On ``--rooms`` procedurally generated offices of the ``val`` split (never seen in training), from
a random free start, for ``--seconds`` of simulated time each:

* NoMaD exploration (goal masked, sample 0 executed, NoMaD's PD law) against two references
  from the same start: a random-waypoint baseline driven by the same controller (a new random
  heading in ±90° every 2 s; the lower reference) and the scripted expert that drives the
  training data (:func:`odg.training.expert_data.expert_command` on planned paths between random
  goals, from the true scene; the upper reference). Collisions per minute counted as contact
  onsets and as time in contact (the contact-time fraction), distance travelled per minute;
* multimodality: mean pairwise distance between the 8 sampled endpoints (m), per cycle;
* goal-conditioned mode: a goal image taken 2-3 m ahead along a planned path in sparse rooms;
  success when the robot ends within 0.5 m of the goal's position (it stops at 0.3 m), and
  "reached" when it passed within 0.5 m at any time. With ``--masked-goal-control`` the same
  trials are driven again with the goal masked (exploration): a policy that reads its goal image
  passes more of them goal-conditioned than masked (v4: 4/10 conditioned, 6/10 masked).

Each goal trial's record holds its seed, driven positions, steps in contact, planned route length
the goal image's view depth (:func:`goal_view_depth`) and the goal's clearance; the summary splits
the passes by that depth (< :data:`GOAL_VIEW_NEAR_M`: the goal image looks at an obstacle) and by
that clearance (< :data:`GOAL_CLEAR_NEAR_M`: closer to an obstacle than any training goal), each
with Fisher's exact test.

:func:`evaluate` prints a table and writes ``policy_eval.json`` (with the quality gates of
:data:`GATES` and whether each holds), ``policy_eval.png`` (exploration) and ``goal_trials.png``
(every goal trial on its room's map) to ``--out``.

The robot is a :class:`~odg.sim.world.RobotSpec` (default: the TurtleBot 4 of ``conf/robot``, the
body the policy was trained for); its radius is the planner's inflation everywhere here.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
import torch

from odg.control.pd import pd_control
from odg.errors import OdgError
from odg.planning.global_planner import inflated_costmap, plan_path
from odg.policy.checkpoint import load_nomad
from odg.policy.preprocess import transform_frames
from odg.policy.runtime import PolicyRunner
from odg.policy.sampler import encode
from odg.sim.groundtruth import scene_grid
from odg.sim.procgen import generate_office
from odg.sim.world import RobotSpec, World
from odg.training.datagen import clearance_at, sample_free_cell
from odg.training.expert_data import expert_command

RATE = 4.0
DT = 1.0 / RATE

# Quality gates (issue 14): summary key, comparison, threshold. A checkpoint replaces the
# shipped one only if it holds every gate and beats the old checkpoint on each.
GATES = (
    ("nomad_contact_fraction", "<=", 0.15),
    ("nomad_endpoint_spread_m", ">=", 0.30),
    ("goal_reached_count", ">=", 7),
    ("nomad_distance_per_min_m", ">=", 10.0),
)


def check_gates(summary: dict) -> dict:
    """``{key: {"value", "op", "threshold", "holds"}}`` for every gate."""
    out = {}
    for key, op, thr in GATES:
        v = summary.get(key, float("nan"))
        holds = bool(v <= thr) if op == "<=" else bool(v >= thr)
        out[key] = {"value": v, "op": op, "threshold": thr, "holds": holds}
    return out


def _free_start(layout, rng, robot: RobotSpec, min_clear=0.45):
    g = scene_grid(layout)
    clear = inflated_costmap(g, robot_radius=robot.radius).clearance_m
    xy = sample_free_cell(clear >= min_clear, g.origin_xy, g.resolution, rng)
    return np.array([xy[0], xy[1], rng.uniform(-math.pi, math.pi)]), g, clear


def _new_state() -> dict:
    return {"collisions": 0, "contact": False, "contact_steps": 0, "contact_time_s": 0.0}


def _drive(world: World, v: float, w: float, state: dict) -> None:
    res = world.step(v, w, DT)
    touching = bool(res.touched)
    state["collisions"] += int(touching and not state["contact"])  # contact onsets
    state["contact"] = touching
    state["contact_steps"] += int(touching)
    state["contact_time_s"] += float(res.contact_time_s)  # time in contact (physics sub-steps)


def _summary(st: dict, traj: list) -> dict:
    traj = np.asarray(traj)
    return {"collisions": st["collisions"], "contact_steps": st["contact_steps"],
            "contact_time_s": st["contact_time_s"],
            "distance_m": float(np.linalg.norm(np.diff(traj[:, :2], axis=0), axis=1).sum()),
            "trajectory": traj[:, :2].tolist()}


def explore(runner: PolicyRunner, layout, start, steps: int, seed: int, robot: RobotSpec) -> dict:
    gen = torch.Generator().manual_seed(seed)
    st = _new_state()
    spreads = []
    with World(layout, robot=robot) as world:
        world.spawn_robot(*start)
        runner.reset()
        traj = [world.true_pose()]
        for _ in range(steps):
            runner.observe(world.onboard_frame().rgb)
            out = runner.act(gen)
            ends = out.positions_m[:, -1]
            d = np.linalg.norm(ends[:, None] - ends[None], axis=-1)
            spreads.append(d[np.triu_indices(len(ends), 1)].mean())
            v, w = pd_control(out.positions_m[0, 2], dt=DT, max_v=robot.max_v, max_w=robot.max_w)
            _drive(world, v, w, st)
            traj.append(world.true_pose())
    return {**_summary(st, traj), "spread_m": float(np.mean(spreads))}


def expert(layout, start, grid, clear: np.ndarray, steps: int, seed: int, robot: RobotSpec) -> dict:
    """The data driver from ``start``: planned paths between random free goals (cells of
    ``clear`` >= 0.3 m on the true-scene ``grid``), chained."""
    rng = np.random.default_rng(seed)
    st = _new_state()
    with World(layout, robot=robot) as world:
        world.spawn_robot(*start)
        traj = [world.true_pose()]
        path = None
        for _ in range(steps):
            pose = world.true_pose()
            if path is None or np.linalg.norm(path[-1] - pose[:2]) < 0.2:
                path = None
                for _try in range(30):
                    goal = sample_free_cell(clear >= 0.3, grid.origin_xy, grid.resolution, rng)
                    if np.linalg.norm(goal - pose[:2]) < 1.5:
                        continue
                    try:
                        path = plan_path(grid, pose[:2], goal, robot_radius=robot.radius).points
                        break
                    except Exception:  # unreachable goal (or a start pushed into a lethal cell)
                        continue
            v, w = (0.0, robot.max_w) if path is None else expert_command(pose, path, 0.4, robot.max_v, robot, DT)
            _drive(world, v, w, st)
            traj.append(world.true_pose())
    return _summary(st, traj)


def random_waypoints(layout, start, steps: int, seed: int, robot: RobotSpec, hold: int = 8) -> dict:
    rng = np.random.default_rng(seed)
    st = _new_state()
    with World(layout, robot=robot) as world:
        world.spawn_robot(*start)
        traj = [world.true_pose()]
        for k in range(steps):
            if k % hold == 0:
                phi = rng.uniform(-math.pi / 2, math.pi / 2)
            wp = 3 * robot.max_v / RATE * np.array([math.cos(phi), math.sin(phi)])
            v, w = pd_control(wp, dt=DT, max_v=robot.max_v, max_w=robot.max_w)
            _drive(world, v, w, st)
            phi -= w * DT  # the heading to the waypoint turns as the robot turns
            traj.append(world.true_pose())
    return _summary(st, traj)


# a goal image whose view meets an obstacle this close is a "near" one. 1 m was picked by eye from
# v8's goal-trial plots, not searched over, and the split is
# exploratory (README "Goals further ahead"); it changes no gate
GOAL_VIEW_NEAR_M = 1.0
# a goal closer than this (centre) to an obstacle lies where no training goal does: the expert data
# draws its goals at ExpertDataConfig.clearance = 0.3 m or more (v5); the trials need the planner's robot radius
GOAL_CLEAR_NEAR_M = 0.3


def goal_view_depth(grid, xy, yaw: float, max_m: float = 15.0, step_m: float = 0.02) -> float:
    """Free distance (m) from ``xy`` along heading ``yaw`` to the first cell of ``grid`` that is not free
    (or its edge): how far the goal image looks before it meets a wall or a piece of furniture."""
    r = np.arange(0.0, max_m, step_m)
    q = np.asarray(xy, float) + r[:, None] * np.array([math.cos(yaw), math.sin(yaw)])
    inside = grid.contains(q)
    row, col = grid.world_to_cell(q[inside])
    blocked = ~inside
    blocked[inside] = grid.grid[row, col] != 0
    return float(r[np.argmax(blocked)]) if blocked.any() else float(max_m)


def goal_trial_setup(seed: int, robot: RobotSpec = RobotSpec()) -> dict | None:
    """A goal trial's room, start pose (facing along the planned route), goal 2-3 m away, the
    goal image's heading (the route's last leg), the planned route (inflated by ``robot``'s
    radius) and the goal's clearance (m, centre to the nearest obstacle); None if none is found."""
    rng = np.random.default_rng(seed)
    layout = generate_office(seed, split="val", density=0.05)
    start, grid, clear = _free_start(layout, rng, robot)
    for _ in range(30):
        yaw = rng.uniform(-math.pi, math.pi)
        dist = rng.uniform(2.0, 3.0)
        goal = start[:2] + dist * np.array([math.cos(yaw), math.sin(yaw)])
        try:
            planned = plan_path(grid, start[:2], goal, robot_radius=robot.radius)
        except Exception:
            continue
        path = planned.points
        if len(path) > 3 and np.linalg.norm(path[-1] - path[-4]) > 0:
            break
    else:
        return None
    gyaw = math.atan2(*(path[-1] - path[-4])[::-1])
    start[2] = math.atan2(*(path[min(6, len(path) - 1)] - path[0])[::-1])
    return {"layout": layout, "grid": grid, "start": start, "goal": goal, "goal_yaw": gyaw, "path": path,
            "path_m": planned.length_m, "goal_clearance_m": clearance_at(clear, goal, grid.origin_xy, grid.resolution)}


def goal_reach(runner: PolicyRunner, seed: int, steps: int, robot: RobotSpec, use_goal: bool = True) -> dict | None:
    """One goal trial; ``use_goal=False`` drives it with the goal masked (the control)."""
    setup = goal_trial_setup(seed, robot)
    if setup is None:
        return None
    layout, start, goal, gyaw = (setup[k] for k in ("layout", "start", "goal", "goal_yaw"))
    gen = torch.Generator().manual_seed(seed)
    with World(layout, robot=robot) as world:
        world.spawn_robot(goal[0], goal[1], gyaw)
        goal_img = transform_frames(world.onboard_frame().rgb)
        world.set_pose(*start)
        frames: list[np.ndarray] = []
        best = math.inf
        xy, contact_steps = [world.true_pose()[:2].tolist()], 0
        for k in range(steps):
            frames.append(world.onboard_frame().rgb)
            ctx = frames[-4:]
            ctx = [ctx[0]] * (4 - len(ctx)) + ctx
            with torch.no_grad():
                cond = encode(runner.model, transform_frames(ctx), goal_img if use_goal else None)
            res = runner.sampler.sample(runner.model, cond, num_samples=runner.num_samples, generator=gen)
            wp = (res.positions[0, 2] * runner.metres_per_unit).numpy()
            v, w = pd_control(wp, dt=DT, max_v=robot.max_v, max_w=robot.max_w)
            contact_steps += int(bool(world.step(v, w, DT).touched))
            here = world.true_pose()[:2]
            xy.append(here.tolist())
            d = float(np.linalg.norm(here - goal))
            best = min(best, d)
            if d < 0.3:
                break
        final = float(np.linalg.norm(world.true_pose()[:2] - goal))
    # what happened, not only how it ended: the planned route's length (a detour when > the straight
    # distance), the steps in contact, and the driven positions (2 decimals, ~1 kB a trial)
    return {"start_dist_m": float(np.linalg.norm(start[:2] - goal)), "final_dist_m": final, "best_dist_m": best,
            "success": final <= 0.5, "seed": seed, "goal_view_depth_m": goal_view_depth(setup["grid"], goal, gyaw),
            "path_m": setup["path_m"], "goal_clearance_m": setup["goal_clearance_m"],
            "contact_steps": contact_steps, "steps": len(xy) - 1, "goal_xy": goal.round(2).tolist(),
            "trajectory_xy": np.round(xy, 2).tolist()}


def evaluate(checkpoint: str, rooms: int = 20, seconds: float = 60.0, goal_trials: int = 10,
             goal_seconds: float = 40.0, seed: int = 0, masked_goal_control: bool = False, threads: int | None = 1,
             out: str | Path = "outputs/policy_eval", robot: RobotSpec = RobotSpec()) -> dict:
    """The whole evaluation of ``checkpoint`` (``runners/eval_policy.py`` without ``--resummarize``
    or ``--compare``): ``rooms`` val rooms explored for ``seconds`` each by NoMaD and both
    references, ``goal_trials`` goal trials (and their masked control), the summary and gates
    printed and written with the records and figures to ``out``; returns ``{"summary", "gates"}``."""
    if threads is not None:
        torch.set_num_threads(threads)
    runner = PolicyRunner(load_nomad(checkpoint), max_v=robot.max_v, rate_hz=RATE)
    steps = int(seconds * RATE)
    rows = []
    t0 = time.time()
    for r in range(rooms):
        room = seed + r
        layout = generate_office(room, split="val")
        start, grid, clear = _free_start(layout, np.random.default_rng(room), robot)
        e = explore(runner, layout, start, steps, room, robot)
        b = random_waypoints(layout, start, steps, room, robot)
        x = expert(layout, start, grid, clear, steps, room, robot)
        rows.append({"room": room, "nomad": e, "random": b, "expert": x})
        print(f"[eval_policy] room {r + 1}/{rooms}: nomad {e['collisions']} coll, "
              f"{e['contact_time_s']:.1f} s in contact, {e['distance_m']:.1f} m, spread {e['spread_m']:.2f} m"
              f" | random {b['collisions']} coll, {b['contact_time_s']:.1f} s, {b['distance_m']:.1f} m"
              f" | expert {x['collisions']} coll, {x['contact_time_s']:.1f} s, {x['distance_m']:.1f} m"
              f" ({time.time() - t0:.0f}s)", flush=True)
    goals = run_goal_trials(runner, goal_trials, goal_seconds, seed, robot, use_goal=True)
    masked = run_goal_trials(runner, goal_trials, goal_seconds, seed, robot, use_goal=False) if masked_goal_control else []
    summ = summarize(rows, goals, masked, seconds=seconds, checkpoint=checkpoint, threads=threads)
    gates = check_gates(summ)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "policy_eval.json").write_text(json.dumps({"summary": summ, "gates": gates, "rooms": rows, "goals": goals,
                                                         "goals_masked": masked}, indent=1))
    if rows:  # --rooms 0: the goal trials only
        _plot(rows, out / "policy_eval.png")
    if goals:
        _plot_goals(goals, masked, out / "goal_trials.png")
    _print(summ, gates)
    return {"summary": summ, "gates": gates}


def run_goal_trials(runner: PolicyRunner, trials: int, goal_seconds: float, seed: int, robot: RobotSpec,
                    use_goal: bool) -> list[dict]:
    """The ``trials`` goal trials (seeds 500 + seed + g), goal-conditioned or masked."""
    out = []
    for g in range(trials):
        res = goal_reach(runner, 500 + seed + g, int(goal_seconds * RATE), robot, use_goal=use_goal)
        if res is not None:
            out.append(res)
            mode = "" if use_goal else ", goal masked"
            print(f"[eval_policy] goal trial {g + 1}/{trials}{mode}: {res['start_dist_m']:.2f} m -> "
                  f"{res['final_dist_m']:.2f} m (best {res['best_dist_m']:.2f}) success={res['success']}", flush=True)
    return out


def _mean(xs: list) -> float:
    """The mean, NaN for none (``--rooms 0``: the goal trials only; or no goal trials)."""
    return float(np.mean(xs)) if len(xs) else float("nan")


def summarize(rows: list[dict], goals: list[dict], masked: list[dict], seconds: float, checkpoint: str,
              threads: int | None) -> dict:
    """The summary (the gates' inputs) from the per-room and per-trial records."""
    minutes, steps = seconds / 60.0, int(seconds * RATE)
    # the torch thread count changes float reduction order, hence the closed-loop trajectories
    summ = {"rooms": len(rows), "seconds": seconds, "checkpoint": checkpoint, "threads": threads}
    for who in ("nomad", "random", "expert"):
        summ[f"{who}_collisions_per_min"] = _mean([r[who]["collisions"] for r in rows]) / minutes
        # share of control steps with any contact (the v1 README's figure, 0.42; the gate) and
        # the time in contact per time driven (physics sub-steps; never larger)
        summ[f"{who}_contact_fraction"] = _mean([r[who]["contact_steps"] for r in rows]) / steps
        summ[f"{who}_contact_time_fraction"] = _mean([r[who]["contact_time_s"] for r in rows]) / seconds
        summ[f"{who}_distance_per_min_m"] = _mean([r[who]["distance_m"] for r in rows]) / minutes
    summ.update({
        "nomad_endpoint_spread_m": _mean([r["nomad"]["spread_m"] for r in rows]),
        "goal_success_rate": _mean([g["success"] for g in goals]),
        # NoMaD stops at a goal by its topological graph, which a single goal image lacks: also
        # report how often the robot passed within the success radius of the goal
        "goal_reached_rate": _mean([g["best_dist_m"] <= 0.5 for g in goals]),
        "goal_reached_count": int(sum(g["best_dist_m"] <= 0.5 for g in goals)),
        "goal_trials": len(goals),
        "goal_mean_final_dist_m": _mean([g["final_dist_m"] for g in goals]),
        "goal_mean_start_dist_m": _mean([g["start_dist_m"] for g in goals]),
    })
    if masked:
        from scipy.stats import binomtest

        summ["goal_masked_reached_count"] = int(sum(g["best_dist_m"] <= 0.5 for g in masked))
        summ["goal_masked_mean_final_dist_m"] = float(np.mean([g["final_dist_m"] for g in masked]))
        # paired by trial (the unit: one goal trial, the same seed in both modes): in how many did the
        # goal-conditioned run end closer, and the exact two-sided sign test on the untied pairs
        pairs = [(c["final_dist_m"], m["final_dist_m"]) for c, m in zip(goals, masked)]
        closer = sum(c < m for c, m in pairs)
        untied = sum(c != m for c, m in pairs)
        summ["goal_closer_than_masked_count"] = closer
        summ["goal_closer_than_masked_p"] = float(binomtest(closer, untied).pvalue) if untied else float("nan")
        # the same pairs on the binary outcomes (exact McNemar: a binomial test on the discordant pairs)
        for key, ok in (("reached", lambda g: g["best_dist_m"] <= 0.5), ("success", lambda g: bool(g["success"]))):
            only_c = sum(ok(c) and not ok(m) for c, m in zip(goals, masked))
            only_m = sum(ok(m) and not ok(c) for c, m in zip(goals, masked))
            summ[f"goal_{key}_only_conditioned"], summ[f"goal_{key}_only_masked"] = only_c, only_m
            summ[f"goal_{key}_mcnemar_p"] = float(binomtest(only_c, only_c + only_m).pvalue) if only_c + only_m else 1.0
    for tag, key, limit in (("view", "goal_view_depth_m", GOAL_VIEW_NEAR_M), ("clear", "goal_clearance_m", GOAL_CLEAR_NEAR_M)):
        if goals and all(key in g for g in goals):
            summ.update(_split_passes(goals, masked, [g[key] < limit for g in goals], tag))
    return summ


def _split_passes(goals: list[dict], masked: list[dict], near: list[bool], tag: str) -> dict:
    """Passes split by a per-trial flag (``view``: the goal image looks at an obstacle within
    ``GOAL_VIEW_NEAR_M``; ``clear``: the goal lies within ``GOAL_CLEAR_NEAR_M`` of one), and
    Fisher's exact test of the goal-conditioned pass rate near against open (unit: a goal trial)."""
    from scipy.stats import fisher_exact

    out = {f"goal_{tag}_near_trials": int(sum(near))}
    for who, recs in (("", goals), ("masked_", masked)):
        if not recs:
            continue
        ok = [g["best_dist_m"] <= 0.5 for g in recs]
        out[f"goal_{who}reached_{tag}_near"] = int(sum(o for o, n in zip(ok, near) if n))
        out[f"goal_{who}reached_{tag}_open"] = int(sum(o for o, n in zip(ok, near) if not n))
    a, n = out[f"goal_reached_{tag}_near"], out[f"goal_{tag}_near_trials"]
    b, m = out[f"goal_reached_{tag}_open"], len(goals) - n
    out[f"goal_{tag}_fisher_p"] = float(fisher_exact([[a, n - a], [b, m - b]]).pvalue) if n and m else float("nan")
    return out


def _print(summ: dict, gates: dict) -> None:
    print("\n".join(f"{k:30s} {v:.3f}" if isinstance(v, float) else f"{k:30s} {v}" for k, v in summ.items()))
    for k, g in gates.items():
        print(f"gate {k} {g['op']} {g['threshold']}: {g['value']:.3f} {'holds' if g['holds'] else 'FAILS'}")


def resummarize(path: str, seed: int = 0) -> int:
    """Recompute and print the summary and gates of an archived ``policy_eval.json`` (or its folder)
    from its stored records: the README's gate tables rebuild from the archive with this. ``seed``
    is the run's ``--seed`` (the goal trials' seeds of records that do not store theirs)."""
    p = Path(path)
    d = json.loads((p / "policy_eval.json" if p.is_dir() else p).read_text())
    old = d["summary"]
    for i, g in enumerate(d["goals"]):  # records before the goal-view/clearance fields: recompute from the trial's seed
        if "goal_view_depth_m" not in g or "goal_clearance_m" not in g:  # (500 + --seed + i: such archives hold
            setup = goal_trial_setup(g.get("seed", 500 + seed + i))    # every trial they asked for)
            g["goal_view_depth_m"] = goal_view_depth(setup["grid"], setup["goal"], setup["goal_yaw"])
            g["goal_clearance_m"] = setup["goal_clearance_m"]
    try:
        summ = summarize(d["rooms"], d["goals"], d.get("goals_masked", []), seconds=old["seconds"],
                         checkpoint=old["checkpoint"], threads=old.get("threads"))
    except (KeyError, TypeError) as e:
        raise OdgError(f"{path}: its records lack {e} (written by an older eval_policy.py)") from None
    _print(summ, check_gates(summ))
    return 0


def compare(path_a: str, path_b: str, seed: int = 0) -> dict:
    """Two archived runs' goal-conditioned passes (within 0.5 m) on the trials both drove, paired by
    the trial's seed (unit: one goal trial, the same room, start and goal), with the exact McNemar
    test (a two-sided binomial test on the discordant pairs). ``seed``: the ``--seed`` of archives
    whose records do not store theirs."""
    from scipy.stats import binomtest

    def passes(path: str) -> dict[int, bool]:
        p = Path(path)
        d = json.loads((p / "policy_eval.json" if p.is_dir() else p).read_text())
        return {int(g.get("seed", 500 + seed + i)): g["best_dist_m"] <= 0.5 for i, g in enumerate(d["goals"])}

    a, b = passes(path_a), passes(path_b)
    both = sorted(set(a) & set(b))
    if not both:
        raise OdgError(f"{path_a} and {path_b} share no goal trial (seeds)")
    only_a = sum(a[s] and not b[s] for s in both)
    only_b = sum(b[s] and not a[s] for s in both)
    return {"a": path_a, "b": path_b, "trials": len(both), "seeds": [both[0], both[-1]],
            "a_passes": sum(a[s] for s in both), "b_passes": sum(b[s] for s in both), "only_a": only_a,
            "only_b": only_b, "mcnemar_p": float(binomtest(only_a, only_a + only_b).pvalue) if only_a + only_b else 1.0}


def _plot(rows, path: Path, n: int = 6) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from odg.mapping.grid import OCCUPIED

    n = min(n, len(rows))
    fig = Figure(figsize=(3.2 * n, 3.0))
    FigureCanvasAgg(fig)
    for i, r in enumerate(rows[:n]):
        ax = fig.add_subplot(1, n, i + 1)
        g = scene_grid(generate_office(r["room"], split="val"))
        ax.imshow(g.grid == OCCUPIED, origin="lower", extent=g.extent, cmap="Greys")
        for key, c in (("random", "tab:blue"), ("expert", "tab:green"), ("nomad", "tab:red")):
            if key not in r:
                continue
            t = np.asarray(r[key]["trajectory"])
            ax.plot(t[:, 0], t[:, 1], color=c, lw=1, label=f"{key} ({r[key]['collisions']} coll.)")
        ax.plot(*np.asarray(r["nomad"]["trajectory"])[0], "ko", ms=4)
        ax.set_title(f"val room {r['room']}", fontsize=9)
        ax.legend(fontsize=6, loc="upper right")
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def _plot_goals(goals: list[dict], masked: list[dict], path: Path, cols: int = 10) -> None:
    """Every goal trial on its room's true map: the goal-conditioned drive (red: passed within
    0.5 m, black: not) and, if run, the masked one (grey), start dot, goal star, 0.5 m circle."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle

    from odg.mapping.grid import OCCUPIED

    rows = (len(goals) + cols - 1) // cols
    fig = Figure(figsize=(1.9 * min(cols, len(goals)), 2.0 * rows))
    FigureCanvasAgg(fig)
    for i, g in enumerate(goals):
        ax = fig.add_subplot(rows, min(cols, len(goals)), i + 1)
        grid = scene_grid(generate_office(g["seed"], split="val", density=0.05))
        ax.imshow(grid.grid == OCCUPIED, origin="lower", extent=grid.extent, cmap="Greys")
        if i < len(masked) and "trajectory_xy" in masked[i]:
            t = np.asarray(masked[i]["trajectory_xy"])
            ax.plot(t[:, 0], t[:, 1], color="0.6", lw=0.8)
        t = np.asarray(g["trajectory_xy"])
        passed = g["best_dist_m"] <= 0.5
        ax.plot(t[:, 0], t[:, 1], color="tab:red" if passed else "k", lw=1)
        ax.plot(*t[0], "o", color="tab:blue", ms=3)
        ax.plot(*g["goal_xy"], "*", color="tab:orange", ms=8)
        ax.add_patch(Circle(g["goal_xy"], 0.5, fill=False, color="tab:orange", lw=0.6))
        lo, hi = np.minimum(t.min(0), g["goal_xy"]) - 1.0, np.maximum(t.max(0), g["goal_xy"]) + 1.0
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_title(f"{g['seed']}: best {g['best_dist_m']:.2f} m", fontsize=7)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(path, dpi=110)

