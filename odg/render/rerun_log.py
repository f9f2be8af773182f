"""``logger=rerun``: an episode as a Rerun recording (``episode.rrd`` in the run dir), scrubbable
by control step or sim time in the Rerun viewer (``rerun episode.rrd``).

Drawn from the same :class:`~odg.render.video_streams.VideoStreams` as the video. Entities
(world frame: x, y on the floor, z up, metres):

* static: ``world/map`` (the overhead occupancy grid, RViz colours), ``world/planned_path``,
  ``world/goal``, ``world/post_map_obstacles`` (footprints where they started);
* per step (timelines ``step`` and ``sim_time``): ``world/robot`` (Transform3D of the true pose)
  with, in its body frame, ``world/robot/body``, ``world/robot/samples`` (the policy's
  trajectories, the executed one magenta), ``world/robot/d_hat``, ``world/robot/d_trav``,
  ``world/robot/waypoint``; ``world/trajectory`` and ``world/odometry`` (so far),
  ``world/active_waypoint``, ``world/path`` (the path followed, after a replan too),
  ``world/movers`` (moving obstacles, spheres of their radius; only in episodes with movers);
  ``camera/rgb``; ``bev/grid`` (forward up) with ``bev/fan``, ``bev/samples``, ``bev/d_hat``,
  ``bev/d_trav`` in its pixel coordinates; scalars ``cmd/v``, ``cmd/w``, ``selection/phi_deg``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from odg.render.episode_video import bev_rgb
from odg.render.video_streams import VideoStreams

ENTITIES = ("world/map", "world/planned_path", "world/goal", "world/robot", "world/robot/samples",
            "world/robot/d_hat", "world/robot/d_trav", "world/trajectory", "camera/rgb", "bev/grid",
            "bev/fan", "cmd/v")
_Z = 0.02  # lines drawn just above the floor
_EXEC, _SAMPLE = (255, 50, 255), (90, 190, 255)
_MOVER = (0, 139, 139)  # trajectories.MOVER_COLOR


def _xyz(xy: np.ndarray, z: float = _Z) -> np.ndarray:
    xy = np.asarray(xy, dtype=np.float32).reshape(-1, 2)
    return np.concatenate([xy, np.full((len(xy), 1), z, np.float32)], axis=1)


def _blueprint():
    import rerun.blueprint as rrb

    return rrb.Blueprint(rrb.Horizontal(
        rrb.Vertical(rrb.Spatial2DView(origin="camera", name="onboard RGB"),
                     rrb.Spatial2DView(origin="bev", name="BEV + fan + samples")),
        rrb.Spatial3DView(origin="world", name="world"),
        rrb.Vertical(rrb.TimeSeriesView(origin="cmd", name="command"),
                     rrb.TimeSeriesView(origin="selection", name="selection")),
        column_shares=[1, 2, 1]))


@dataclass
class RrdStats:
    path: Path
    steps: int
    total_s: float


def write_rrd(path: str | Path, record: dict, grid, streams: VideoStreams) -> RrdStats:
    """Log the episode to ``path`` (written to a temp name, renamed when the recording is closed)."""
    import rerun as rr

    t0 = time.perf_counter()
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    name = f"{record.get('method', '?')}-{record.get('env', '?')}-p{record.get('path', '?')}-s{record.get('seed', '?')}"
    rec = rr.RecordingStream("odg", recording_id=name, send_properties=False)
    rec.set_log_time_enabled(False)  # the timelines are the episode's own: step and sim_time
    rec.set_log_tick_enabled(False)
    rec.save(tmp, default_blueprint=_blueprint())
    try:
        _log_static(rr, rec, record, grid)
        _log_steps(rr, rec, record, streams)
        rec.flush()
        rec.disconnect()  # closes the file (writes its footer)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)
    return RrdStats(path, len(streams), time.perf_counter() - t0)


def _log_static(rr, rec, record: dict, grid) -> None:
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    if grid is not None:
        g = grid.grid
        ros = np.where(g < 0, 255, np.where(g > 0, 100, 0)).astype(np.uint8)  # nav_msgs/OccupancyGrid values
        rec.log("world/map", rr.GridMap(
            data=ros.tobytes(), format=rr.components.ImageFormat(width=g.shape[1], height=g.shape[0],
                                                                 color_model="L", channel_datatype="U8"),
            cell_size=grid.resolution, translation=[grid.origin_xy[0], grid.origin_xy[1], 0.0],
            colormap=rr.components.Colormap.RvizMap), static=True)
    plan = record.get("planned_path") or []
    if plan:
        rec.log("world/planned_path", rr.LineStrips3D([_xyz(plan)], colors=[(44, 160, 44)], radii=0.015), static=True)
    if record.get("goal") is not None:
        rec.log("world/goal", rr.Points3D(_xyz(record["goal"][:2]), colors=[(0, 160, 0)], radii=0.08), static=True)
    polys = [np.vstack([p, p[:1]]) for p in (np.asarray(q) for q in record.get("post_map_obstacles") or []) if len(p)]
    if polys:
        rec.log("world/post_map_obstacles", rr.LineStrips3D([_xyz(p, 0.05) for p in polys], colors=[(106, 61, 154)],
                                                           radii=0.02), static=True)
    radius = ((record.get("config") or {}).get("robot") or {}).get("radius")  # conf/robot's, in every episode record
    if radius is not None:  # a hand-made record without its robot: no body drawn
        rec.log("world/robot/body", rr.Cylinders3D(lengths=[0.3], radii=[float(radius)], centers=[[0, 0, 0.15]],
                                                   colors=[(255, 217, 47)]), static=True)


def _bev_pixels(streams: VideoStreams):
    """Body (x, y) -> pixel (u, v) of the forward-up BEV image (top-left origin)."""
    rows, cols = streams.bev.shape[1:3]
    x0, y0 = (float(v) for v in streams.bev_origin_xy)
    res = streams.bev_resolution
    x1, y1 = x0 + cols * res, y0 + rows * res

    def px(body_xy: np.ndarray) -> np.ndarray:
        b = np.asarray(body_xy, dtype=np.float32)
        return np.stack([(y1 - b[..., 1]) / res, (x1 - b[..., 0]) / res], axis=-1)

    return px


def _log_steps(rr, rec, record: dict, s: VideoStreams) -> None:
    px = _bev_pixels(s)
    log = record.get("log") or {}
    phi = log.get("phi_deg") or []
    traj = np.asarray(record.get("trajectory") or s.pose)
    last_path = -1
    for i in range(len(s)):
        rec.set_time("step", sequence=i + 1)
        rec.set_time("sim_time", duration=i / s.rate_hz)
        x, y, yaw = (float(v) for v in s.pose[i])
        rec.log("world/robot", rr.Transform3D(translation=[x, y, 0.0],
                                              rotation=rr.RotationAxisAngle(axis=[0, 0, 1], radians=yaw)))
        samples = np.concatenate([np.zeros((len(s.positions_m[i]), 1, 2), np.float32), s.positions_m[i]], axis=1)
        k = int(s.sample[i])
        colors = [_EXEC if j == k else _SAMPLE for j in range(len(samples))]
        rec.log("world/robot/samples", rr.LineStrips3D([_xyz(p) for p in samples], colors=colors,
                                                       radii=[0.012 if j == k else 0.006 for j in range(len(samples))]))
        rec.log("world/robot/d_hat", rr.Arrows3D(vectors=_xyz(s.d_hat[i] * 1.0, 0.0), origins=[[0, 0, 0.3]],
                                                 colors=[(255, 255, 255)]))
        rec.log("world/robot/d_trav", rr.Arrows3D(vectors=_xyz(s.direction[i] * 1.0, 0.0), origins=[[0, 0, 0.3]],
                                                  colors=[(255, 215, 0)]))
        rec.log("world/robot/waypoint", rr.Points3D(_xyz(s.waypoint[i]), colors=[_EXEC], radii=0.04))
        rec.log("world/trajectory", rr.LineStrips3D([_xyz(traj[: i + 1, :2])], colors=[(214, 39, 40)], radii=0.02))
        rec.log("world/odometry", rr.LineStrips3D([_xyz(s.odom[: i + 1, :2])], colors=[(120, 120, 120)], radii=0.01))
        rec.log("world/active_waypoint", rr.Points3D(_xyz(s.active[i]), colors=[(255, 255, 255)], radii=0.06))
        if s.movers_xy.shape[1]:  # standing on the floor
            r = np.asarray(s.mover_radius, np.float32)
            rec.log("world/movers", rr.Points3D(np.column_stack([s.movers_xy[i], r]), radii=r, colors=[_MOVER]))
        if int(s.path_id[i]) != last_path:
            last_path = int(s.path_id[i])
            rec.log("world/path", rr.LineStrips3D([_xyz(s.path(i), 0.03)], colors=[(23, 190, 207)], radii=0.012))
        rec.log("camera/rgb", rr.Image(s.rgb[i]))
        rec.log("bev/grid", rr.Image(np.ascontiguousarray(bev_rgb(s.bev[i])[::-1])))
        h, ok = s.fan_headings[i], s.fan_admissible[i]
        if len(h):
            ends = np.stack([np.cos(h), np.sin(h)], axis=1) * 1.5
            rec.log("bev/fan", rr.LineStrips2D([px(np.stack([np.zeros(2), e])) for e in ends],
                                               colors=[(255, 255, 255) if a else (255, 90, 90) for a in ok],
                                               radii=0.3, draw_order=2))
        rec.log("bev/samples", rr.LineStrips2D([px(p) for p in samples], colors=colors, radii=0.5, draw_order=3))
        for ent, d, c in (("bev/d_hat", s.d_hat[i], (255, 255, 255)), ("bev/d_trav", s.direction[i], (255, 215, 0))):
            rec.log(ent, rr.LineStrips2D([px(np.stack([np.zeros(2), d * 1.5]))], colors=[c], radii=1.0, draw_order=4))
        rec.log("cmd/v", rr.Scalars(float(s.cmd[i][0])))
        rec.log("cmd/w", rr.Scalars(float(s.cmd[i][1])))
        if i < len(phi) and phi[i] is not None:
            rec.log("selection/phi_deg", rr.Scalars(float(phi[i])))
