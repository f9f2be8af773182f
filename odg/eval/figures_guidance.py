"""Paper Fig. 5 (samples before/after direction guidance) and Fig. 7 (a traversability
selection case), re-created from an episode record: the scene is rebuilt deterministically from
the record's config and the robot is placed at a recorded pose.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from omegaconf import OmegaConf

from odg.mapping.bev import BEVGrid
from odg.planning.waypoints import ActiveWaypointTracker, body_direction


def _figure(size=(5.5, 5.0)) -> Figure:
    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    return fig


def guidance_samples_figure(unguided_m: np.ndarray, guided_m: np.ndarray, d_hat: np.ndarray, title: str = "") -> Figure:
    """Fig. 5: sample fans (S, T, 2) in the body frame (x forward, y left), plotted with x up."""
    fig = _figure()
    ax = fig.add_subplot(1, 1, 1)
    for i, p in enumerate(unguided_m):
        q = np.vstack([[0, 0], p])
        ax.plot(-q[:, 1], q[:, 0], color="0.6", lw=1.2, label="unguided samples" if i == 0 else None)
    for i, p in enumerate(guided_m):
        q = np.vstack([[0, 0], p])
        ax.plot(-q[:, 1], q[:, 0], color="tab:red", lw=1.2, label="direction-guided samples" if i == 0 else None)
    r = 0.9 * max(0.3, float(np.abs(np.concatenate([unguided_m, guided_m])).max()))
    ax.annotate("", xy=(-d_hat[1] * r, d_hat[0] * r), xytext=(0, 0),
                arrowprops=dict(arrowstyle="-|>", color="tab:blue", lw=2))
    ax.plot([], [], color="tab:blue", lw=2, label=r"desired direction $\hat{d}$")
    ax.plot(0, 0, "ko", ms=6)
    ax.set_aspect("equal")
    ax.set_xlabel("lateral  -y [m] (right)")
    ax.set_ylabel("forward x [m]")
    ax.set_title(title or "Samples before and after direction guidance (body frame)", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def selection_figure(bev: BEVGrid, d_hat: np.ndarray, selected: np.ndarray, admissible: np.ndarray,
                     headings: np.ndarray, title: str = "") -> Figure:
    """Fig. 7: BEV map (free green, obstacle red, unknown black) with the desired (white) and
    the selected (yellow) direction; admissible candidates drawn thin."""
    fig = _figure((5.5, 5.5))
    ax = fig.add_subplot(1, 1, 1)
    img = np.select([bev.states == 0, bev.states == 1], [1, 2], 0)
    x0, x1, y0, y1 = bev.extent
    # body x forward drawn upwards, y left drawn leftwards: transpose, then mirror the y axis
    ax.imshow(img.T[:, ::-1], origin="lower", extent=(-y1, -y0, x0, x1),
              cmap=ListedColormap(["black", "tab:green", "tab:red"]), vmin=0, vmax=2, interpolation="nearest")
    for h, ok in zip(headings, admissible):
        if ok:
            ax.plot([0, -1.2 * math.sin(h)], [0, 1.2 * math.cos(h)], color="w", lw=0.4, alpha=0.5)
    for vec, col, lab in ((d_hat, "white", r"desired $\hat{d}$"), (selected, "gold", r"selected $\hat{d}_{trav}$")):
        ax.annotate("", xy=(-vec[1] * 1.5, vec[0] * 1.5), xytext=(0, 0),
                    arrowprops=dict(arrowstyle="-|>", color=col, lw=2.5))
        ax.plot([], [], color=col, lw=2.5, label=lab)
    ax.plot(0, 0, "o", color="w", ms=6)
    ax.set_xlim(-2.5, 2.5)
    ax.set_ylim(-0.5, 3.0)
    ax.set_xlabel("lateral -y [m] (right)")
    ax.set_ylabel("forward x [m]")
    ax.set_title(title or "Traversability-based direction selection", fontsize=10)
    leg = ax.legend(fontsize=8, loc="upper right", facecolor="0.3", labelcolor="w")
    leg.get_frame().set_alpha(0.8)
    fig.tight_layout()
    return fig


def _scene_for(record: dict):
    from odg.config import build_parts
    from odg.eval.episode import prepare_scene

    cfg = OmegaConf.create(record["config"])
    parts = build_parts(cfg)
    scene = prepare_scene(parts.layout, int(cfg.path), planner=parts.planner, segmenter=parts.segmenter,
                          mapper=parts.mapper, robot=parts.robot, camera=parts.camera)
    return cfg, parts, scene


def fig5_from_record(record: dict, step: int | None = None) -> Figure:
    """Re-run the policy at a recorded pose with and without direction guidance (same noise).
    Default pose: the recorded step where the desired direction is furthest from straight ahead."""
    from odg.config import load_policy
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
