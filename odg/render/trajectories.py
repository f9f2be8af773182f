"""Trajectories drawn from episode records: the drawing pieces (grid, obstacles, plan, replans,
runs, movers, contacts), the method colours, and one episode's figure (its ``trajectory.png``,
written by the loop's report). Paper Fig. 6 (all runs of one env + path) is
:mod:`odg.analysis.figures_trajectories`, drawn with these pieces.

Everything is drawn on :class:`matplotlib.figure.Figure` objects with an Agg canvas attached, so
no pyplot state or interactive backend is involved (``fig.savefig(path)`` works headless).

Records are the ``episode.json`` dicts (see :func:`odg.analysis.archive.collect_records`); used keys:
``method, env, path, seed, trajectory [[x, y, yaw], ...], planned_path [[x, y], ...],
breakpoints [int, ...], start [x, y, yaw], goal [x, y], post_map_obstacles [[[x, y], ...], ...],
success, closeness_m, path_length_m, collisions, spl`` and, for a replanning method,
``replan_events [{ok, planned_path, ...}, ...], onboard_obstacles [[x, y], ...]``. Missing
geometry is simply not drawn.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon

from odg.labels import METHOD_TEXT

#: Fixed method colours (paper Fig. 6): NoMaD pink, NaviDiffusor blue, ablation orange, full red.
METHOD_COLORS: dict[str, str] = {
    "nomad": "#e377c2",
    "navidiffusor": "#1f77b4",
    "mppi": "#8c564b",  # brown: the classical baseline
    "odg_noca": "#ff7f0e",
    "odg_full": "#d62728",
    "odg_replan": "#1a237e",  # navy: the full method's extension
    "odg_full_guidance_only": "#ff9896",  # light red: the full method's earlier reading
    "odg_plus": "#e6ab02",  # gold: beyond the paper
    "odg_plus_geo": "#66a61e",  # green: odg_plus with the geodesic selector
}
_EXTRA_COLORS = ("#9467bd", "#8c564b", "#17becf", "#bcbd22", "#7f7f7f")
OBSTACLE_COLOR = "#6a3d9a"  # purple: distinct from the method colours and the grid greys
PLANNED_COLOR = "#2ca02c"
REPLANNED_COLOR = "#17becf"  # cyan: replanned paths (beyond the paper)
ONBOARD_COLOR = "#ff7f0e"  # orange: obstacle cells the replanner wrote into the map
GOAL_COLOR = "#00a000"
# grid value + 1 -> colour: unknown (-1) grey, free (0) white, occupied (1) black
GRID_CMAP = ListedColormap(["#b0b0b0", "#ffffff", "#000000"])


def method_color(method: str, extra_index: int = 0) -> str:
    return METHOD_COLORS.get(method, _EXTRA_COLORS[extra_index % len(_EXTRA_COLORS)])


def new_figure(figsize=(7.0, 6.0)) -> Figure:
    """A figure with an Agg canvas attached (no pyplot state)."""
    fig = Figure(figsize=figsize, dpi=120)
    FigureCanvasAgg(fig)
    return fig


def as_xy(a, ncol: int = 2) -> np.ndarray:
    """A record's point list as an (N, ncol) float array ((0, ncol) for None or empty)."""
    arr = np.asarray(a if a is not None else [], dtype=np.float64)
    if arr.size == 0:
        return np.zeros((0, ncol))
    return arr.reshape(len(arr), -1)[:, :ncol]


def draw_grid(ax, grid) -> None:
    """Occupancy grid (white free, black occupied, grey unknown) in world coordinates."""
    if grid is None:
        return
    vals = np.clip(np.asarray(grid.grid, dtype=np.int16) + 1, 0, 2)
    ax.imshow(vals, origin="lower", extent=grid.extent, cmap=GRID_CMAP, vmin=0, vmax=2,
              interpolation="nearest", zorder=0)


def _unique_obstacles(records) -> list[np.ndarray]:
    seen, out = set(), []
    for r in records:
        for poly in r.get("post_map_obstacles") or []:
            p = as_xy(poly)
            if len(p) < 3:
                continue
            key = tuple(np.round(p, 4).ravel().tolist())
            if key not in seen:
                seen.add(key)
                out.append(p)
    return out


def draw_obstacles(ax, records) -> bool:
    """Filled post-map obstacle footprints (deduplicated over ``records``); True if any drawn."""
    polys = _unique_obstacles(records)
    for i, p in enumerate(polys):
        ax.add_patch(Polygon(p, closed=True, facecolor=OBSTACLE_COLOR, edgecolor=OBSTACLE_COLOR,
                             alpha=0.75, zorder=2, label="post-map obstacle" if i == 0 else None))
    return bool(polys)


def draw_plan(ax, record) -> None:
    """Planned global path (dashed) with its RDP breakpoints, start A and goal B (green star)."""
    plan = as_xy(record.get("planned_path"))
    if len(plan):
        ax.plot(plan[:, 0], plan[:, 1], ls="--", lw=1.4, color=PLANNED_COLOR, zorder=3,
                label="planned path")
        bps = [int(i) for i in record.get("breakpoints") or [] if 0 <= int(i) < len(plan)]
        if bps:
            ax.plot(plan[bps, 0], plan[bps, 1], ls="none", marker="D", ms=4.5,
                    mfc="white", mec=PLANNED_COLOR, mew=1.2, zorder=4, label="breakpoints")
    start = record.get("start")
    if start is not None and len(start) >= 2:
        ax.plot(start[0], start[1], ls="none", marker="o", ms=8, mfc="#ffd92f", mec="black",
                zorder=6, label="start A")
        if len(start) >= 3 and math.isfinite(float(start[2])):
            L = 0.35
            ax.annotate("", xy=(start[0] + L * math.cos(start[2]), start[1] + L * math.sin(start[2])),
                        xytext=(start[0], start[1]), zorder=6,
                        arrowprops=dict(arrowstyle="->", color="black", lw=1.2))
    goal = record.get("goal")
    if goal is not None and len(goal) >= 2:
        ax.plot(goal[0], goal[1], ls="none", marker="*", ms=16, mfc=GOAL_COLOR, mec="black",
                mew=0.8, zorder=10, label="goal B")


def draw_replans(ax, record) -> None:
    """Obstacle cells marked onboard (small orange squares) and every replanned path (dotted
    cyan, its start a small circle) of one replanning episode; nothing for other records."""
    marks = as_xy(record.get("onboard_obstacles"))
    if len(marks):
        ax.plot(marks[:, 0], marks[:, 1], ls="none", marker="s", ms=1.5, color=ONBOARD_COLOR, alpha=0.8,
                zorder=2, label="marked onboard")
    paths = [as_xy(e.get("planned_path")) for e in record.get("replan_events") or [] if e.get("ok")]
    for i, p in enumerate(q for q in paths if len(q)):
        ax.plot(p[:, 0], p[:, 1], ls=":", lw=1.4, color=REPLANNED_COLOR, zorder=3,
                label=f"replanned path (x{len(paths)})" if i == 0 else None)
        ax.plot(p[0, 0], p[0, 1], ls="none", marker="o", ms=3.5, mfc="white", mec=REPLANNED_COLOR, zorder=4)


def _fmt(v, dec: int) -> str:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return "?"
    return f"{f:.{dec}f}" if math.isfinite(f) else "?"


def termination_label(record) -> str:
    return f"L={_fmt(record.get('path_length_m'), 2)} m, d={_fmt(record.get('closeness_m'), 2)} m"


def draw_run(ax, record, color: str, *, annotate: bool = True, k: int = 0, n: int = 1,
             lw: float = 1.6) -> None:
    """One run's trajectory and its termination cross, annotated ``L=.. m, d=.. m``; the labels of
    the ``n`` runs on one axes are fanned out vertically by the run index ``k`` (with leader lines)."""
    traj = as_xy(record.get("trajectory"))
    if not len(traj):
        return
    ax.plot(traj[:, 0], traj[:, 1], color=color, lw=lw, alpha=0.9, zorder=5,
            solid_capstyle="round")
    end = traj[-1]
    ax.plot(end[0], end[1], ls="none", marker="x", ms=8, mew=2.0, color=color, zorder=8)
    if annotate:
        dy = 8.0 * (k - (n - 1) / 2.0)
        ax.annotate(termination_label(record), xy=(end[0], end[1]), xytext=(14, dy),
                    textcoords="offset points", fontsize=6, color=color, zorder=9, va="center",
                    bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.6),
                    arrowprops=dict(arrowstyle="-", lw=0.5, color=color, shrinkA=0, shrinkB=2))


def set_limits(ax, grid, records) -> None:
    """Equal-aspect axes in metres over ``grid`` (or, without one, over the records' geometry)."""
    if grid is not None:
        x0, x1, y0, y1 = grid.extent
    else:
        pts = [np.zeros((0, 2))]
        for r in records:
            pts += [as_xy(r.get("trajectory")), as_xy(r.get("planned_path"))]
            pts += [as_xy([r[k]]) for k in ("start", "goal") if r.get(k) is not None]
        allp = np.concatenate(pts)
        if not len(allp):
            return
        (x0, y0), (x1, y1) = allp.min(0) - 0.5, allp.max(0) + 0.5
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


CONTACT_STYLE = {"post_map_obstacle": ("X", "#d62728"), "furniture": ("s", "#8c564b"), "wall": ("^", "#7f7f7f"),
                 "moving_obstacle": ("P", "#008b8b")}
MOVER_COLOR = "#008b8b"  # dark cyan: a moving obstacle's walk (odg/sim/movers.py)


def draw_movers(ax, record) -> None:
    """Each moving obstacle's walk (``moving_obstacles`` of a dynamic-obstacle record): its body
    at the start (hollow) and the end (filled) of the walk, joined by an arrow."""
    from matplotlib.patches import Circle

    for i, m in enumerate(record.get("moving_obstacles") or []):
        (sx, sy), (ex, ey), r = m["start_xy"], m["end_xy"], float(m.get("radius", 0.25))
        ax.add_patch(Circle((sx, sy), r, fill=False, ec=MOVER_COLOR, lw=1.2, zorder=3,
                            label="moving obstacle (walk)" if i == 0 else None))
        ax.add_patch(Circle((ex, ey), r, fc=MOVER_COLOR, ec=MOVER_COLOR, alpha=0.35, zorder=3))
        ax.annotate("", xy=(ex, ey), xytext=(sx, sy), zorder=3,
                    arrowprops=dict(arrowstyle="->", color=MOVER_COLOR, lw=1.2, ls=":"))


def draw_contacts(ax, record) -> None:
    """Each contact event of ``record`` as a marker at its first contact point, by body kind
    (impacts filled, grazes hollow), labelled with its control step."""
    seen = set()
    for e in record.get("contacts") or []:
        marker, color = CONTACT_STYLE.get(e.get("kind"), ("o", "k"))
        x, y = e.get("point_xy", (None, None))
        if x is None:
            continue
        key = (e.get("kind"), bool(e.get("impact")))
        label = None if key in seen else f"{e.get('kind', '?').replace('_', ' ')} {'impact' if key[1] else 'graze'}"
        seen.add(key)
        ax.plot(x, y, marker, ms=9, mec=color, mfc=color if key[1] else "none", mew=1.6, zorder=6, label=label)
        ax.annotate(str(e.get("step", "")), (x, y), xytext=(4, 4), textcoords="offset points", fontsize=6, color=color)


def plot_episode(record, grid) -> Figure:
    """One episode (e.g. its ``trajectory.png``): grid, obstacles, planned path, breakpoints,
    start, goal star, trajectory, termination cross, contact points; title with
    method/env/path/seed and metrics."""
    fig = new_figure((6.0, 5.6))
    ax = fig.add_subplot(1, 1, 1)
    m = record.get("method", "?")
    color = method_color(m)
    draw_grid(ax, grid)
    draw_obstacles(ax, [record])
    draw_movers(ax, record)
    draw_plan(ax, record)
    draw_replans(ax, record)
    draw_run(ax, record, color, annotate=True)
    draw_contacts(ax, record)
    set_limits(ax, grid, [record])
    ax.set_title(
        f"{m} | {record.get('env', '?')} | path {record.get('path', '?')} | seed {record.get('seed', '?')}\n"
        f"success={bool(record.get('success'))}  d={_fmt(record.get('closeness_m'), 3)} m  "
        f"L={_fmt(record.get('path_length_m'), 2)} m  collisions={record.get('collisions', '?')}  "
        f"SPL={_fmt(record.get('spl'), 3)}" + (f"  replans={record['replans']}" if record.get("replans") else ""),
        fontsize=8)
    h, _ = ax.get_legend_handles_labels()
    h = [Line2D([], [], color=color, lw=2, label=METHOD_TEXT.get(m, m))] + h
    ax.legend(handles=h, loc="best", fontsize=6.5, framealpha=0.85)
    fig.tight_layout()
    return fig


def save_episode_figure(record, grid, out: str | Path) -> Path:
    """:func:`plot_episode` saved to ``out`` (e.g. ``<episode_dir>/trajectory.png``)."""
    out = Path(out)
    fig = plot_episode(record, grid)
    fig.savefig(out)
    return out
