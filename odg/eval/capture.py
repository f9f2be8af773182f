"""What the control loop shows an observer each cycle, and the observer that keeps it for a video.

:func:`odg.eval.episode.run_episode` takes ``observer=None`` (the default: nothing is built or
called, the loop is unchanged); with one, it calls ``observer(StepObservation(...))`` once per
control cycle, after the command was executed. :class:`StreamCapture` copies the few arrays a
video needs (:class:`odg.render.video_streams.VideoStreams`); drawing happens after the
episode, outside the loop's timing (:mod:`odg.eval.media`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from odg.render.video_streams import VideoStreams


@dataclass(frozen=True)
class StepObservation:
    """One control cycle as the loop saw it (arrays are the loop's own: copy what you keep)."""

    step: int  # 1-based control step
    t_s: float  # sim time at the start of the step
    true_pose: np.ndarray  # (3,) where the frame was taken
    odom_pose: np.ndarray  # (3,) the pose the step planned with
    frame: Any  # odg.sim.world.OnboardFrame (rgb, depth)
    bev: Any  # odg.mapping.bev.BEVGrid, or None when the method needs no BEV
    d_hat: np.ndarray  # (2,) desired body-frame direction
    selection: Any  # odg.selection.traversability.Selection, or None (pass-through selector)
    direction: np.ndarray  # (2,) the direction handed to guidance and controller (d̂_trav)
    positions_m: np.ndarray  # (S, T, 2) sampled trajectories, body frame
    sample: int  # executed sample
    waypoint: np.ndarray  # (2,) the PD waypoint
    cmd: tuple[float, float]  # (v, w)
    active: np.ndarray  # (2,) active path waypoint (world)
    path: np.ndarray  # (P, 2) the global path being followed (world)
    movers_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # (K, 2) moving obstacles at t_s
    mover_radius: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (K,) their radii


class StreamCapture:
    """Observer that keeps per-step copies for :class:`VideoStreams`.

    ``bev`` and ``robot_radius`` (the episode's robot, conf/robot): how to make a BEV for the
    picture when the method itself makes none (NoMaD without a selector), so every video has the
    same panels."""

    def __init__(self, bev: Callable | None = None, *, robot_radius: float, rate_hz: float = 4.0):
        self._bev_fn, self._radius, self._rate = bev, float(robot_radius), float(rate_hz)
        self._rows: dict[str, list] = {k: [] for k in (
            "rgb", "bev", "positions_m", "sample", "waypoint", "d_hat", "direction", "fan_headings",
            "fan_admissible", "pose", "odom", "active", "cmd", "path_id", "movers_xy")}
        self._paths: list[np.ndarray] = []
        self._last_path = None
        self._bev_geom = (np.zeros(2), 0.05)
        self._mover_radius = np.zeros(0)

    def __call__(self, ob: StepObservation) -> None:
        r = self._rows
        bev = ob.bev
        if bev is None and self._bev_fn is not None:
            d = ob.frame.depth
            bev = self._bev_fn(d.depth, d.intrinsics, d.calibration, robot_radius=self._radius)
        if bev is not None:
            r["bev"].append(np.array(bev.states, dtype=np.int8))
            self._bev_geom = (np.asarray(bev.origin_xy, dtype=np.float64), float(bev.resolution))
        r["rgb"].append(np.array(ob.frame.rgb, dtype=np.uint8))
        r["positions_m"].append(np.array(ob.positions_m, dtype=np.float32))
        r["sample"].append(int(ob.sample))
        r["waypoint"].append(np.asarray(ob.waypoint, dtype=np.float32))
        r["d_hat"].append(np.asarray(ob.d_hat, dtype=np.float32))
        r["direction"].append(np.asarray(ob.direction, dtype=np.float32))
        sel = ob.selection
        r["fan_headings"].append(np.zeros(0, np.float32) if sel is None else np.asarray(sel.headings_rad, np.float32))
        r["fan_admissible"].append(np.zeros(0, bool) if sel is None else np.asarray(sel.admissible, bool))
        r["pose"].append(np.asarray(ob.true_pose, dtype=np.float64))
        r["odom"].append(np.asarray(ob.odom_pose, dtype=np.float64))
        r["active"].append(np.asarray(ob.active, dtype=np.float64))
        r["cmd"].append(np.asarray(ob.cmd, dtype=np.float32))
        r["movers_xy"].append(np.asarray(ob.movers_xy, dtype=np.float64).reshape(-1, 2))
        self._mover_radius = np.asarray(ob.mover_radius, dtype=np.float32)
        if ob.path is not self._last_path:  # a replanner replaced the path (or the first step)
            self._paths.append(np.asarray(ob.path, dtype=np.float64).copy())
            self._last_path = ob.path
        r["path_id"].append(len(self._paths) - 1)

    def __len__(self) -> int:
        return len(self._rows["rgb"])

    def streams(self) -> VideoStreams:
        r = self._rows
        n = len(self)
        if len(r["bev"]) != n:  # no BEV and no way to make one: an all-UNKNOWN picture
            r["bev"] = [np.full((1, 1), -1, np.int8)] * n
        paths = self._paths or [np.zeros((0, 2))]
        start = np.cumsum([0] + [len(p) for p in paths])
        j = max((len(h) for h in r["fan_headings"]), default=0)
        fan_h = np.zeros((n, j), np.float32)
        fan_a = np.zeros((n, j), bool)
        for i, (h, a) in enumerate(zip(r["fan_headings"], r["fan_admissible"])):
            fan_h[i, :len(h)], fan_a[i, :len(a)] = h, a

        def stack(key, shape, dtype):
            return np.stack(r[key]).astype(dtype) if n else np.zeros((0, *shape), dtype)

        return VideoStreams(
            rgb=stack("rgb", (1, 1, 3), np.uint8), bev=stack("bev", (1, 1), np.int8),
            bev_origin_xy=self._bev_geom[0], bev_resolution=self._bev_geom[1],
            positions_m=stack("positions_m", (1, 1, 2), np.float32), sample=np.asarray(r["sample"], np.int32),
            waypoint=stack("waypoint", (2,), np.float32), d_hat=stack("d_hat", (2,), np.float32),
            direction=stack("direction", (2,), np.float32), fan_headings=fan_h, fan_admissible=fan_a,
            pose=stack("pose", (3,), np.float64), odom=stack("odom", (3,), np.float64),
            active=stack("active", (2,), np.float64), cmd=stack("cmd", (2,), np.float32),
            path_id=np.asarray(r["path_id"], np.int32), paths=np.concatenate(paths).reshape(-1, 2),
            path_start=start.astype(np.int64), rate_hz=self._rate,
            movers_xy=stack("movers_xy", (0, 2), np.float64), mover_radius=self._mover_radius,
        )
