"""Figures of the map and plan stages (paper Fig. 3 and Fig. 4), pure matplotlib on arrays.

:func:`map_figure` shows an overhead depth frame (colourised, colourbar in metres) beside the
occupancy grid M (black occupied, white free, grey unknown). :func:`segments_figure` draws dense
planned paths over the grid with their RDP segments, breakpoints and each segment's heading θ_k
as an arrow with a ``θ_k=..°`` label. Both return a :class:`matplotlib.figure.Figure` with an Agg
canvas attached (no pyplot, no display needed); save it with ``fig.savefig(path)``.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure

from odg.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

# display value 0 = occupied (black), 1 = unknown (grey), 2 = free (white)
GRID_CMAP = ListedColormap(["#000000", "#9a9a9a", "#ffffff"])
PATH_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf")


def _new_figure(figsize) -> Figure:
    fig = Figure(figsize=figsize, dpi=110)
    FigureCanvasAgg(fig)
    return fig


def grid_display(grid: OccupancyGrid) -> np.ndarray:
    """Display values of the grid states (0 occupied, 1 unknown, 2 free)."""
    g = np.asarray(grid.grid)
    out = np.ones(g.shape, dtype=np.float32)
    out[g == OCCUPIED] = 0.0
    out[g == FREE] = 2.0
    out[(g != OCCUPIED) & (g != FREE)] = 1.0  # UNKNOWN and anything else
    return out


def draw_grid(ax, grid: OccupancyGrid) -> None:
    """The occupancy grid in world metres (x right, y up)."""
    ax.imshow(grid_display(grid), origin="lower", extent=grid.extent, cmap=GRID_CMAP, vmin=0, vmax=2,
              interpolation="nearest")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")


def _grid_legend(ax) -> None:
    from matplotlib.patches import Patch

    ax.legend(handles=[Patch(facecolor="#000000", label="occupied"),
                       Patch(facecolor="#ffffff", edgecolor="#555555", label="free"),
                       Patch(facecolor="#9a9a9a", label="unknown")],
              loc="upper right", fontsize=7, framealpha=0.85)


def map_figure(depths: Sequence[np.ndarray] | np.ndarray, grid: OccupancyGrid, title: str | None = None) -> Figure:
    """Overhead depth frame(s) (colourised, colourbar in m) beside the occupancy grid (Fig. 3).

    ``depths``: one (H, W) depth image or a list of them (one per overhead camera); non-finite
    pixels (nothing hit) are drawn blank.
    """
    if isinstance(depths, np.ndarray) and depths.ndim == 2:
        depths = [depths]
    depths = [np.asarray(d, dtype=np.float64) for d in depths]
    n = len(depths)
    fig = _new_figure((4.6 * n + 5.4, 4.4))
    gs = fig.add_gridspec(1, n + 1, width_ratios=[1.0] * n + [1.25])
    for i, d in enumerate(depths):
        ax = fig.add_subplot(gs[0, i])
        m = np.ma.masked_invalid(d)
        im = ax.imshow(m, cmap="viridis", interpolation="nearest")
        ax.set_title("overhead depth" + (f" (camera {i})" if n > 1 else ""), fontsize=10)
        ax.set_xlabel("u [px]")
        ax.set_ylabel("v [px]")
        cb = fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
        cb.set_label("depth [m]")
    ax = fig.add_subplot(gs[0, n])
    draw_grid(ax, grid)
    _grid_legend(ax)
    ax.set_title(f"occupancy grid ({grid.resolution:.2f} m cells)", fontsize=10)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def _arrow_len(grid: OccupancyGrid) -> float:
    x0, x1, y0, y1 = grid.extent
    return 0.06 * max(x1 - x0, y1 - y0)


def draw_segments(ax, points: np.ndarray, breakpoints: np.ndarray, headings: np.ndarray,
                  color: str = "#1f77b4", label: str | None = None, arrow_len: float = 0.45) -> None:
    """Dense path, its RDP segments, breakpoints and heading arrows with ``θ_k`` labels (Fig. 4)."""
    pts = np.asarray(points, dtype=np.float64)
    bp = np.asarray(breakpoints, dtype=np.int64)
    th = np.asarray(headings, dtype=np.float64)
    ax.plot(pts[:, 0], pts[:, 1], "-", color=color, lw=1.0, alpha=0.45)
    corners = pts[bp]
    ax.plot(corners[:, 0], corners[:, 1], "--", color=color, lw=1.8,
            label=(f"{label}: {len(th)} segment{'s' if len(th) != 1 else ''}" if label else None))
    ax.plot(corners[:, 0], corners[:, 1], "o", color=color, ms=5, mec="k", mew=0.6)
    ax.plot(*pts[0], marker="s", color=color, ms=8, mec="k")
    ax.plot(*pts[-1], marker="*", color=color, ms=13, mec="k")
    for k, theta in enumerate(th):
        a, b = corners[k], corners[k + 1]
        mid = (a + b) / 2
        d = np.array([math.cos(theta), math.sin(theta)])
        ax.annotate("", xy=mid + d * arrow_len / 2, xytext=mid - d * arrow_len / 2,
                    arrowprops=dict(arrowstyle="-|>", color=color, lw=1.6))
        normal = np.array([-d[1], d[0]])
        txt = mid + normal * arrow_len * 0.55
        ax.text(txt[0], txt[1], f"θ_{k + 1}={int(round(math.degrees(theta)))}°", fontsize=7, color=color,
                ha="center", va="center",
                bbox=dict(boxstyle="round,pad=0.15", fc="white", ec=color, lw=0.5, alpha=0.85))


def segments_figure(grid: OccupancyGrid, segmentations: Sequence, labels: Sequence[str] | None = None,
                    title: str | None = None) -> Figure:
    """Every path's dense points with its RDP segmentation over the grid (Fig. 4).

    ``segmentations``: objects with ``points`` (N, 2), ``breakpoints`` (M+1,) and ``headings``
    (M,) rad, e.g. :class:`odg.planning.segment.Segmentation`.
    """
    x0, x1, y0, y1 = grid.extent
    w = 9.0
    h = max(3.5, min(9.0, w * (y1 - y0) / max(x1 - x0, 1e-6) + 1.0))
    fig = _new_figure((w, h))
    ax = fig.add_subplot(1, 1, 1)
    draw_grid(ax, grid)
    L = _arrow_len(grid)
    for i, s in enumerate(segmentations):
        lab = labels[i] if labels is not None else f"path {i + 1}"
        draw_segments(ax, s.points, s.breakpoints, s.headings, color=PATH_COLORS[i % len(PATH_COLORS)],
                      label=lab, arrow_len=L)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    if len(segmentations):
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=min(4, len(segmentations)),
                  fontsize=7, frameon=False)
    ax.set_title((title or "planned paths and RDP segmentation")
                 + "\n(thin: dense path, dashed: RDP segments, dots: breakpoints, arrows: headings θ_k)", fontsize=9)
    fig.tight_layout()
    return fig


__all__ = ["GRID_CMAP", "grid_display", "draw_grid", "map_figure", "draw_segments", "segments_figure",
           "FREE", "OCCUPIED", "UNKNOWN"]
