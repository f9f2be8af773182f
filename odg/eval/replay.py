"""Paper Figs. 5 and 7 re-created from an episode record: the scene is rebuilt deterministically
from the record's config, the robot is placed at a recorded pose, and the policy (Fig. 5) or the
selector (Fig. 7) is run there again. The drawing is :mod:`odg.render.figures_guidance`.
"""

from __future__ import annotations

import numpy as np
import torch
from matplotlib.figure import Figure
from omegaconf import OmegaConf

from odg.render.figures_guidance import guidance_samples_figure, selection_figure
from odg.planning.waypoints import ActiveWaypointTracker, body_direction


def _scene_for(record: dict):
    from odg.factory import build_parts
    cfg = OmegaConf.create(record["config"])
    parts = build_parts(cfg)
    scene = parts.scene(int(cfg.path), int(cfg.seed))  # the record's own episode: its obstacles and sensors
    return cfg, parts, scene


def fig5_from_record(record: dict, step: int | None = None) -> Figure:
    """Re-run the policy at a recorded pose with and without direction guidance (same noise).
    Default pose: the recorded step where the desired direction is furthest from straight ahead."""
    from odg.factory import load_policy
    from odg.guidance.direction import DirectionGuidance
    from odg.guidance.base import GuidanceTarget

    cfg, parts, scene = _scene_for(record)
    try:
        traj = np.asarray(record["trajectory"])
        d_log = np.asarray(record["log"]["d_hat"])
        if step is None:
            step = int(np.argmax(np.abs(np.arctan2(d_log[:, 1], d_log[:, 0]))[: max(1, len(d_log) // 2)]))
        world = scene.world
        world.spawn_robot(*traj[step])
        policy = load_policy(cfg, parts.robot, parts.settings.rate_hz)
        for k in range(max(0, step - 3), step + 1):
            world.set_pose(*traj[k])
            policy.observe(world.onboard_frame().rgb)
        tracker = ActiveWaypointTracker(scene.segmentation.points, scene.segmentation.breakpoints)
        for k in range(step + 1):
            active, _ = tracker.update(traj[k][:2])
        d_hat = body_direction(traj[step], active)
        g = parts.guidance if isinstance(parts.guidance, DirectionGuidance) else DirectionGuidance()
        target = GuidanceTarget(direction=d_hat, waypoint=np.zeros(2), metres_per_unit=policy.metres_per_unit)
        out = policy.act(torch.Generator().manual_seed(int(record["seed"]) * 1000 + step), g.bind(target),
                         g.guide_steps, return_unguided=True)
        ung = (out.result.unguided_positions * policy.metres_per_unit).numpy()
        title = (f"{record['env']} path {record['path']}, step {step}: w={g.weight}, eta={g.step_size}, "
                 f"last {g.guide_steps} steps guided")
        return guidance_samples_figure(ung, out.positions_m, d_hat, title)
    finally:
        scene.world.close()


def fig7_from_record(record: dict) -> Figure | None:
    """The recorded step whose selected direction deviates most from the desired one."""
    d = np.asarray(record["log"]["d_hat"])
    s = np.asarray(record["log"]["direction"])
    if len(d) == 0:
        return None
    dev = np.degrees(np.abs(np.arctan2(d[:, 0] * s[:, 1] - d[:, 1] * s[:, 0], (d * s).sum(1))))
    step = int(np.argmax(dev))
    cfg, parts, scene = _scene_for(record)
    try:
        traj = np.asarray(record["trajectory"])
        scene.world.spawn_robot(*traj[step])
        f = scene.world.onboard_frame()
        bev = parts.bev(f.depth.depth, f.depth.intrinsics, f.depth.calibration, robot_radius=parts.robot.radius)
        sel = parts.selector.select(bev, d[step])
        title = f"{record['env']} path {record['path']} seed {record['seed']}, step {step}: deviation {sel.phi_deg:+.0f}°"
        return selection_figure(bev, d[step], sel.direction, sel.admissible, sel.headings_rad, title)
    finally:
        scene.world.close()
