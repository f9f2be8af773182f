"""An episode as a video: one frame per control step, three panels side by side.

(a) the onboard RGB frame the step acted on; (b) the BEV traversability grid (body frame, forward
up) with the selector's candidate fan (admissible rays light, blocked rays red), the desired
direction d̂ (white), the selected d̂_trav (gold), the policy's sampled trajectories (the
executed one thick) and its PD waypoint; (c) the overhead occupancy grid (what the planner saw)
with the post-map obstacles where they started, the global path being followed, the active
waypoint, the trajectory so far, the robot and its samples in the world frame, and each moving
obstacle (odg/sim/movers.py) where it was at the step, a disc of its radius.

Drawn from a record (``episode.json``), its ``map.npz`` grid and its
:class:`~odg.render.video_streams.VideoStreams`. One :class:`~matplotlib.figure.Figure` with an
Agg canvas per video, drawn in full once (axes, ticks, legend, overhead map) and kept as a
background; a frame restores it, copies the two pictures into their axes' pixels
(:class:`_Raster`), draws only the moving artists over them and writes the header with OpenCV:
~7-14 ms a frame on a shared 2-core machine, against ~120 ms for a full redraw.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from odg.render.trajectories import (GOAL_COLOR, MOVER_COLOR, OBSTACLE_COLOR, PLANNED_COLOR,
                                     REPLANNED_COLOR, method_color)
from odg.render.video_streams import VideoStreams

SIZE_PX = (1440, 400)  # width, height: multiples of 16 (H.264 macro blocks), so no resize
_DPI = 100
# BEV state + 1 -> RGB: unknown (-1) dark grey, free (0) green, obstacle (1) red (as Fig. 7)
_BEV_RGB = np.array([[40, 40, 40], [60, 160, 75], [200, 50, 45]], dtype=np.uint8)
# overhead grid value + 1 -> RGB: unknown grey, free white, occupied black (as trajectory.png)
_MAP_RGB = np.array([[176, 176, 176], [255, 255, 255], [0, 0, 0]], dtype=np.uint8)
_SAMPLE_COLOR = (0.35, 0.75, 1.0, 0.75)
_EXEC_COLOR = (1.0, 0.2, 1.0, 1.0)
_FAN_OK = (1.0, 1.0, 1.0, 0.35)
_FAN_BLOCKED = (1.0, 0.35, 0.35, 0.35)
_RAY_M = 1.5  # drawn length of the fan and of the direction arrows in the BEV panel
_BEV_HALF_WIDTH_M = 2.5  # lateral half width shown of the BEV


def bev_rgb(states: np.ndarray) -> np.ndarray:
    """BEV states (rows = body y, cols = body x) as RGB with body x up and body y to the left."""
    return _BEV_RGB[np.clip(states.astype(np.int16) + 1, 0, 2)].transpose(1, 0, 2)[:, ::-1]


def _to_world(pose: np.ndarray, body_xy: np.ndarray) -> np.ndarray:
    c, s = math.cos(pose[2]), math.sin(pose[2])
    x, y = body_xy[..., 0], body_xy[..., 1]
    return np.stack([pose[0] + c * x - s * y, pose[1] + s * x + c * y], axis=-1)


def _with_origin(samples: np.ndarray) -> np.ndarray:
    """(S, T, 2) samples with the robot (0, 0) prepended to each: (S, T + 1, 2)."""
    return np.concatenate([np.zeros((len(samples), 1, 2), samples.dtype), samples], axis=1)


class _Raster:
    """Nearest-neighbour copy of an image into an axes' pixel box of the canvas buffer: the
    index maps are computed once (the axes never move), a frame is one fancy-indexing copy
    (matplotlib's own image path resamples and colour-maps every draw: ~10x slower)."""

    def __init__(self, fig: Figure, ax, shape: tuple[int, int], x_span: tuple[float, float],
                 y_span: tuple[float, float]):
        """``shape`` (rows, cols) of the image; ``x_span`` the data x of its column 0's left edge
        and of its last column's right edge; ``y_span`` the same for rows (row 0 first)."""
        height = int(round(fig.bbox.height))
        bb = ax.get_window_extent()
        c0, c1 = int(math.ceil(bb.x0)), int(math.floor(bb.x1))
        r0, r1 = height - int(math.floor(bb.y1)), height - int(math.ceil(bb.y0))
        inv = ax.transData.inverted()
        xs = inv.transform(np.stack([np.arange(c0, c1) + 0.5, np.full(c1 - c0, bb.y0 + 1)], axis=1))[:, 0]
        ys = inv.transform(np.stack([np.full(r1 - r0, bb.x0 + 1), height - (np.arange(r0, r1) + 0.5)], axis=1))[:, 1]
        ci = np.floor((xs - x_span[0]) / (x_span[1] - x_span[0]) * shape[1]).astype(np.int64)
        ri = np.floor((ys - y_span[0]) / (y_span[1] - y_span[0]) * shape[0]).astype(np.int64)
        keep_c, keep_r = (ci >= 0) & (ci < shape[1]), (ri >= 0) & (ri < shape[0])
        cols, rows = np.arange(c0, c1)[keep_c], np.arange(r0, r1)[keep_r]
        self.box = (slice(rows[0], rows[-1] + 1), slice(cols[0], cols[-1] + 1)) if len(cols) and len(rows) else None
        self.ri, self.ci = ri[keep_r][:, None], ci[keep_c][None, :]

    def paste(self, buf: np.ndarray, img: np.ndarray) -> None:
        if self.box is not None:
            buf[self.box[0], self.box[1], :3] = img[self.ri, self.ci]


class EpisodeFrames:
    """Renders frame ``i`` of an episode's video (``render(i)`` -> (H, W, 3) uint8, a view of the
    canvas valid until the next call). Axes, ticks, legend and the overhead map are drawn once
    into a background; a frame restores it and draws only the animated artists (blitting)."""

    def __init__(self, record: dict, grid, streams: VideoStreams):
        self.rec, self.s = record, streams
        self.fig = Figure(figsize=(SIZE_PX[0] / _DPI, SIZE_PX[1] / _DPI), dpi=_DPI)
        self.canvas = FigureCanvasAgg(self.fig)
        self.traj = np.asarray(record.get("trajectory") or streams.pose, dtype=np.float64)
        self._dyn: list = []  # (axes, artist), drawn in this order every frame
        self._raster_specs: list = []  # (axes, _Raster arguments) of the RGB and the BEV picture
        gs = self.fig.add_gridspec(1, 3, left=0.035, right=0.995, bottom=0.2, top=0.87, wspace=0.18,
                                   width_ratios=[1.0, 1.07, 1.29])
        self._rgb_panel(self.fig.add_subplot(gs[0]))
        self._bev_panel(self.fig.add_subplot(gs[1]))
        self._map_panel(self.fig.add_subplot(gs[2]), grid)
        handles = [h for ax in self.fig.axes for h in ax.get_legend_handles_labels()[0]]
        self.fig.legend(handles=handles, loc="lower center", ncol=(len(handles) + 1) // 2, fontsize=7.5,
                        facecolor="0.62", edgecolor="none", framealpha=1.0, bbox_to_anchor=(0.5, 0.0),
                        columnspacing=1.2, handlelength=1.8)  # grey: the white and the light lines show
        self.canvas.draw()  # lays the axes out: the rasters' pixel boxes are known from here on
        self._background = self.canvas.copy_from_bbox(self.fig.bbox)
        self._rgb, self._bev = (_Raster(self.fig, ax, *spec) for ax, spec in self._raster_specs)

    def _animated(self, owner, artist):
        artist.set_animated(True)
        self._dyn.append((owner, artist))
        return artist

    # ------------------------------------------------------------------ static parts, once
    def _rgb_panel(self, ax) -> None:
        s = self.s
        first = s.rgb[0] if len(s) else np.zeros((120, 160, 3), np.uint8)
        h, w = first.shape[:2]
        ax.set_xlim(-0.5, w - 0.5)
        ax.set_ylim(h - 0.5, -0.5)
        ax.set_aspect("equal")
        self._raster_specs.append((ax, (first.shape[:2], (-0.5, w - 0.5), (-0.5, h - 0.5))))
        ax.set_title(f"(a) onboard RGB ({first.shape[1]}x{first.shape[0]})", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])

    def _bev_panel(self, ax) -> None:
        s, a = self.s, self._animated
        rows, cols = s.bev.shape[1:3]
        x0, y0 = (float(v) for v in s.bev_origin_xy)
        x1, y1 = x0 + cols * s.bev_resolution, y0 + rows * s.bev_resolution
        # bev_rgb: rows = body x from x0 up, cols = body -y from -y1 rightwards
        self._raster_specs.append((ax, ((cols, rows), (-y1, -y0), (x0, x1))))
        self._fan = a(ax, ax.add_collection(LineCollection([], lw=0.8)))
        self._d_hat = a(ax, ax.plot([], [], color="white", lw=2.0, label=r"desired $\hat d$")[0])
        self._d_trav = a(ax, ax.plot([], [], color="gold", lw=2.0, ls="--", label=r"selected $\hat d_{trav}$")[0])
        self._bev_samples = a(ax, ax.add_collection(LineCollection([], lw=1.1)))
        self._wp = a(ax, ax.plot([], [], ls="none", marker="o", ms=6, mfc=_EXEC_COLOR, mec="k",
                                 label="PD waypoint")[0])
        a(ax, ax.plot(0, 0, marker="o", ms=7, color="white", mec="k")[0])
        ax.plot([], [], color=_FAN_OK[:3], lw=1, label="admissible heading")
        ax.plot([], [], color=_FAN_BLOCKED[:3], lw=1, label="blocked heading")
        ax.plot([], [], color=_EXEC_COLOR, lw=2.2, label="executed sample")
        ax.plot([], [], color=_SAMPLE_COLOR[:3], lw=1.1, label="other samples")
        ax.set_xlim(-min(y1, _BEV_HALF_WIDTH_M), -max(y0, -_BEV_HALF_WIDTH_M))
        ax.set_ylim(x0, x1)
        ax.set_aspect("equal")
        ax.set_xlabel("lateral -y [m] (right)", fontsize=8, labelpad=1)
        ax.set_ylabel("forward x [m]", fontsize=8, labelpad=1)
        ax.tick_params(labelsize=7, pad=1)
        ax.set_title("(b) BEV: green free, red obstacle, grey unknown", fontsize=9)

    def _map_panel(self, ax, grid) -> None:
        rec, a = self.rec, self._animated
        if grid is not None:
            ax.imshow(_MAP_RGB[np.clip(grid.grid.astype(np.int16) + 1, 0, 2)], origin="lower", extent=grid.extent,
                      interpolation="nearest", zorder=0)
        for i, poly in enumerate(rec.get("post_map_obstacles") or []):
            ax.add_patch(Polygon(np.asarray(poly), closed=True, fc=OBSTACLE_COLOR, ec=OBSTACLE_COLOR, alpha=0.55,
                                 zorder=2, label="post-map obstacle (start)" if i == 0 else None))
        plan = np.asarray(rec.get("planned_path") or np.zeros((0, 2)))
        if len(plan):
            ax.plot(plan[:, 0], plan[:, 1], ls="--", lw=1.2, color=PLANNED_COLOR, zorder=3, label="planned path")
        goal = rec.get("goal")
        if goal is not None:
            ax.plot(goal[0], goal[1], ls="none", marker="*", ms=13, mfc=GOAL_COLOR, mec="k", zorder=8, label="goal")
        s = self.s
        self._movers = [a(ax, ax.add_patch(Circle((math.nan, math.nan), float(r), fc=MOVER_COLOR, ec="k", lw=0.6,
                                                  label="moving obstacle" if j == 0 else None)))
                        for j, r in enumerate(s.mover_radius[: s.movers_xy.shape[1]])]
        self._path = a(ax, ax.plot([], [], ls=":", lw=1.6, color=REPLANNED_COLOR)[0])
        self._map_samples = a(ax, ax.add_collection(LineCollection([], lw=0.8, colors=[_SAMPLE_COLOR])))
        self._trail = a(ax, ax.plot([], [], color=method_color(str(rec.get("method", ""))), lw=1.8,
                                    label="trajectory so far")[0])
        self._active = a(ax, ax.plot([], [], ls="none", marker="D", ms=6, mfc="white", mec=PLANNED_COLOR, mew=1.5,
                                     label="active waypoint")[0])
        self._heading = a(ax, ax.plot([], [], color="k", lw=1.5)[0])
        self._robot = a(ax, ax.plot([], [], ls="none", marker="o", ms=8, mfc="#ffd92f", mec="k", label="robot")[0])
        if grid is not None:
            x0, x1, y0, y1 = grid.extent
        else:
            pts = np.concatenate([self.traj[:, :2], plan.reshape(-1, 2)])
            (x0, y0), (x1, y1) = pts.min(0) - 0.5, pts.max(0) + 0.5
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]", fontsize=8, labelpad=1)
        ax.tick_params(labelsize=7, pad=1)
        ax.set_title("(c) overhead map, global path, trajectory", fontsize=9)

    # ------------------------------------------------------------------ per frame
    def _header(self, i: int) -> str:
        rec, s = self.rec, self.s
        v, w = (float(c) for c in s.cmd[i])
        log = rec.get("log") or {}
        phi, fb = log.get("phi_deg") or [], log.get("fallback") or []
        sel = ""
        if i < len(phi) and phi[i] is not None:
            sel = f"  phi={phi[i]:+5.1f} deg" + (" FALLBACK" if i < len(fb) and fb[i] else "")
        return (f"{rec.get('method', '?')} | {rec.get('env', '?')} path {rec.get('path', '?')} seed "
                f"{rec.get('seed', '?')} | step {i + 1:3d}/{len(s)}  t={i / s.rate_hz:6.2f} s | "
                f"v={v:+.2f} m/s  w={w:+.2f} rad/s | executed sample {int(s.sample[i])}{sel}")

    def _update(self, i: int) -> None:
        s = self.s
        # BEV panel: body (x, y) is drawn at (-y, x)
        h, ok = s.fan_headings[i], s.fan_admissible[i]
        ends = np.stack([-np.sin(h), np.cos(h)], axis=1) * _RAY_M
        self._fan.set_segments(np.stack([np.zeros_like(ends), ends], axis=1))
        self._fan.set_colors(np.where(ok[:, None], _FAN_OK, _FAN_BLOCKED) if len(h) else [_FAN_OK])
        for line, d in ((self._d_hat, s.d_hat[i]), (self._d_trav, s.direction[i])):
            line.set_data([0.0, -d[1] * _RAY_M], [0.0, d[0] * _RAY_M])
        samples = _with_origin(s.positions_m[i])
        k = int(s.sample[i])
        order = [j for j in range(len(samples)) if j != k] + [k]  # the executed sample on top
        self._bev_samples.set_segments([samples[j][:, ::-1] * (-1, 1) for j in order])
        self._bev_samples.set_colors([_SAMPLE_COLOR] * (len(order) - 1) + [_EXEC_COLOR])
        self._bev_samples.set_linewidths([1.1] * (len(order) - 1) + [2.2])
        self._wp.set_data([-s.waypoint[i][1]], [s.waypoint[i][0]])
        # map panel: world frame
        pose = s.pose[i]
        trail = self.traj[: i + 1, :2] if len(self.traj) > i else s.pose[: i + 1, :2]
        self._trail.set_data(trail[:, 0], trail[:, 1])
        self._robot.set_data([pose[0]], [pose[1]])
        for disc, xy in zip(self._movers, s.movers_xy[i]):
            disc.set_center((float(xy[0]), float(xy[1])))
        self._heading.set_data([pose[0], pose[0] + 0.35 * math.cos(pose[2])],
                               [pose[1], pose[1] + 0.35 * math.sin(pose[2])])
        self._active.set_data([s.active[i][0]], [s.active[i][1]])
        self._map_samples.set_segments(list(_to_world(pose, samples.astype(np.float64))))
        p = s.path(i) if int(s.path_id[i]) > 0 else np.zeros((0, 2))  # a replanned path, over the first plan
        self._path.set_data(p[:, 0], p[:, 1])

    def render(self, i: int) -> np.ndarray:
        self._update(i)
        self.canvas.restore_region(self._background)
        buf = np.asarray(self.canvas.buffer_rgba())  # the renderer's own memory: written in place
        self._rgb.paste(buf, self.s.rgb[i])
        self._bev.paste(buf, bev_rgb(self.s.bev[i]))
        for owner, artist in self._dyn:  # the vector artists, drawn by Agg over the images
            owner.draw_artist(artist)
        # the header changes every frame: OpenCV writes it in ~0.2 ms, a matplotlib Text took ~30 ms
        cv2.putText(buf, self._header(i), (8, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0, 255), 1, cv2.LINE_AA)
        return buf[..., :3]


@dataclass
class VideoStats:
    path: Path
    frames: int
    width: int
    height: int
    fps: float
    render_ms_per_frame: float  # drawing one frame (median)
    setup_s: float  # the figure, its first full draw and the background
    render_s: float  # drawing every frame
    total_s: float  # setup + drawing + H.264 encoding and writing


def write_video(path: str | Path, record: dict, grid, streams: VideoStreams) -> VideoStats:
    """``path`` (.mp4, H.264 through imageio-ffmpeg) with one frame per control step, played at the
    control rate; written to a temp name and renamed."""
    import imageio.v2 as imageio

    path = Path(path)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    t0 = time.perf_counter()
    frames = EpisodeFrames(record, grid, streams)
    setup = time.perf_counter() - t0
    ms = []
    try:
        with imageio.get_writer(tmp, format="FFMPEG", mode="I", fps=streams.rate_hz, codec="libx264",
                                pixelformat="yuv420p", macro_block_size=16, ffmpeg_log_level="error",
                                output_params=["-preset", "veryfast"]) as w:  # ~40 % less encoding than the default
            for i in range(len(streams)):
                t = time.perf_counter()
                img = frames.render(i)
                ms.append(1e3 * (time.perf_counter() - t))
                w.append_data(img)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)
    return VideoStats(path, len(ms), SIZE_PX[0], SIZE_PX[1], streams.rate_hz, float(np.median(ms)) if ms else 0.0,
                      setup, sum(ms) / 1e3, time.perf_counter() - t0)
