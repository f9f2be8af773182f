"""An episode's record (the JSON fields of docs/architecture.md §7) and its files: map.npz, trajectory.png."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from odg.eval.contacts import CONTACT_RULES, KINDS, MOVING_KIND, summarise
from odg.eval.episode import EpisodeResult, Scene
from odg.eval.provenance import provenance

SCALARS = ("success", "closeness_m", "collided", "collisions", "spl", "path_length_m", "shortest_path_m",
           "spl_collision_free")


def _finite_or_none(a) -> list:
    return [None if not np.isfinite(v) else round(float(v), 4) for v in np.asarray(a, dtype=np.float64).ravel()]


def contact_fields(result: EpisodeResult) -> dict:
    """What was touched, for how long, how close the robot came to the obstacles the map never
    saw and how far it pushed them (docs/architecture.md §7)."""
    clear = np.asarray(result.post_map_clearance_m, dtype=np.float64)
    disp = np.asarray(result.post_map_displacement_m, dtype=np.float64)
    finite = clear[np.isfinite(clear)]
    return {
        **summarise(result.contacts, KINDS + ((MOVING_KIND,) if result.moving else ())),
        "contact_time_s": round(float(result.contact_time_s), 4),
        "min_clearance_m": round(float(finite.min()), 4) if finite.size else None,  # None: never within 1 m
        "post_map_clearance_m": _finite_or_none(clear),
        "obstacle_displacement_m": round(float(disp.max()), 4) if disp.size else 0.0,
        "post_map_displacement_m": _finite_or_none(disp),
        "contacts": [e.to_dict() for e in result.contacts],
        "contact_rules": dict(CONTACT_RULES),
        **moving_fields(result),
    }


def moving_fields(result: EpisodeResult) -> dict:
    """Only in episodes with moving obstacles (odg/sim/movers.py; none in the paper's envs): the
    robot's closest approach to any of them (footprint to footprint, true scene; None if never
    within 5 m), its contact events with them, and each mover's crossing and schedule."""
    if not result.moving:
        return {}
    clear = [m["min_clearance_m"] for m in result.moving if m["min_clearance_m"] is not None]
    return {"min_moving_clearance_m": min(clear) if clear else None,
            "moving_collisions": sum(1 for e in result.contacts if e.kind == MOVING_KIND),
            "moving_obstacles": list(result.moving)}


#: the benchmark's rules (conf/episode/barn.yaml) under which a BARN course's record is scored
BARN_RULES = {"end_on_collision": True, "success_radius": 1.0, "time_budget_s": 100.0}


def barn_fields(cfg: DictConfig, scene: Scene, result: EpisodeResult) -> dict:
    """Only on a BARN course (``layout.benchmark``, odg/sim/gazebo_world.py): ``barn_score``
    (:func:`~odg.eval.metrics.barn_score`: success without collision, the benchmark's clock, t_opt =
    l / max_v of the robot that ran; None unless the episode ran under the benchmark's rules,
    :data:`BARN_RULES`) and ``barn``: l and where it came from (the benchmark's reference path, or
    the true shortest path for a world file without one), the speed, t_opt, t and the rules."""
    bench = scene.layout.benchmark
    if bench is None or bench.name != "barn":
        return {}
    from odg.eval.metrics import barn_clock_s, barn_score, path_length

    if bench.reference_path is not None:
        ell, source = path_length(bench.reference_path), "benchmark reference path"
    else:
        ell, source = float(scene.shortest_path_m), "true shortest path (the world file has no reference path)"
    v = float(scene.world.robot_spec.max_v)
    t_opt = ell / v
    dt = result.sim_time_s / max(1, result.steps)
    t = barn_clock_s(result.trajectory[:, :2], dt)
    ep = cfg.get("episode") or {}
    rules = {"end_on_collision": bool(ep.get("end_on_collision", False)),
             "success_radius": float(ep.get("success_radius", 0.5)), "time_budget_s": float(result.time_budget_s)}
    ok = rules == BARN_RULES
    success = bool(result.metrics.success and not result.metrics.collided)
    return {
        "barn_score": barn_score(success, t, t_opt) if ok else None,
        "barn": {"path_length_m": round(ell, 4), "path_length_source": source, "v_max_mps": v,
                 "benchmark_v_max_mps": bench.v_ref, "t_opt_s": round(t_opt, 4), "time_s": round(t, 4),
                 "success": success, "rules": rules, "benchmark_rules": ok,
                 "score_benchmark_speed": (barn_score(success, t, ell / bench.v_ref) if ok and bench.v_ref else None)},
    }


def build_record(cfg: DictConfig, config_hash: str, scene: Scene, result: EpisodeResult, wall_total_s: float) -> dict:
    m = result.metrics.to_dict()
    return {
        "method": str(cfg.method.name),
        "env": str(cfg.env.name),
        "path": int(cfg.path),
        "seed": int(cfg.seed),
        **{k: m[k] for k in SCALARS},
        **barn_fields(cfg, scene, result),
        "steps": int(result.steps),
        "sim_time_s": float(result.sim_time_s),
        "wall_time_s": float(result.wall_time_s),
        "wall_total_s": float(wall_total_s),
        "time_budget_s": float(result.time_budget_s),
        "stopped": bool(result.stopped),
        "selector_fallbacks": int(result.selector_fallbacks),
        **contact_fields(result),
        "replans": int(result.num_replans),
        "replan_events": [e.to_dict() for e in result.replans],
        "onboard_obstacles": np.round(result.onboard_obstacles_xy, 4).tolist(),
        "start": scene.start.tolist(),
        "goal": scene.goal.tolist(),
        "trajectory": result.trajectory.tolist(),
        "odometry": result.odometry.tolist(),
        "planned_path": scene.segmentation.points.tolist(),
        "breakpoints": [int(b) for b in scene.segmentation.breakpoints],
        "headings_deg": [float(h) for h in np.degrees(scene.segmentation.headings)],
        "post_map_obstacles": [o.footprint().tolist() for o in scene.post_map],
        "post_map_heights": [float(o.height) for o in scene.post_map],
        "obstacles_reseeded": bool(scene.layout.post_map_obstacles.reseed_per_episode
                                   and scene.layout.post_map_obstacles.random.count > 0),
        **({"sensors": sens} if (sens := scene.sensors.record()) else {}),  # only where a sensor errs
        "stage_ms": result.stage_ms,
        "scene_timings_s": scene.timings,
        "log": result.log,
        "config": OmegaConf.to_container(cfg, resolve=True),
        "config_hash": config_hash,
        "provenance": provenance(),  # commit, libraries, CPU: what a bit-exact replay needs besides the config
        "complete": True,
    }


def save_outputs(out_dir: Path, rec: dict, scene: Scene, plot: bool = True) -> None:
    """map.npz and trajectory.png (written before the record, which marks completion)."""
    tmp = out_dir / ".map.tmp.npz"
    scene.grid.save_npz(tmp)
    os.replace(tmp, out_dir / "map.npz")
    if plot:
        from odg.render.trajectories import save_episode_figure

        save_episode_figure(rec, scene.grid, out_dir / "trajectory.png")
