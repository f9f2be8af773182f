"""Paper Fig. 6: all runs of one env + path on one map, each method in its colour, drawn with the
trajectory pieces of :mod:`odg.render.trajectories` (which also draws one episode's figure).

Records are the ``episode.json`` dicts (see :func:`odg.analysis.archive.collect_records`).
"""

from __future__ import annotations

from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from odg.labels import METHOD_TEXT, ordered_methods
from odg.render.trajectories import (METHOD_COLORS, as_xy, draw_grid, draw_obstacles, draw_plan, draw_run,
                                     method_color, new_figure, set_limits)

ENV_TITLE = {"noobs": "Env-NoObs", "randobs": "Env-RandObs"}


def plot_trajectories(ax, grid, records, *, annotate: bool = True, legend: bool = True,
                      colors: dict[str, str] | None = None) -> None:
    """Paper Fig. 6 panel on ``ax``: grid (may be None), post-map obstacles, planned path with
    breakpoints, start, goal star, and every run of ``records`` (one env + path) in its method's
    colour with an annotated termination cross. Methods are drawn in paper order, so the full
    method (red) lies on top of its ablation (orange)."""
    records = list(records)
    colors = dict(METHOD_COLORS, **(colors or {}))
    draw_grid(ax, grid)
    draw_obstacles(ax, records)
    if records:
        draw_plan(ax, records[0])
    methods = ordered_methods({r.get("method", "?") for r in records})
    extra = 0
    handles = []
    k = 0
    n = sum(1 for r in records if len(as_xy(r.get("trajectory"))))
    for m in methods:
        if m in colors:
            c = colors[m]
        else:
            c = method_color(m, extra)
            extra += 1
        runs = sorted((r for r in records if r.get("method", "?") == m), key=lambda r: r.get("seed", 0))
        for r in runs:
            draw_run(ax, r, c, annotate=annotate, k=k, n=n)
            k += 1
        handles.append(Line2D([], [], color=c, lw=2, label=f"{METHOD_TEXT.get(m, m)} (n={len(runs)})"))
    set_limits(ax, grid, records)
    if legend:
        h, _ = ax.get_legend_handles_labels()
        extra_h = [Line2D([], [], ls="none", marker="x", color="black", mew=2, label="termination")]
        ax.legend(handles=handles + h + extra_h, loc="best", fontsize=6.5, framealpha=0.85)


def figure_for(env: str, path: int, records, grid) -> Figure:
    """Fig. 6 for one env + path: all seeds of all methods in ``records`` with that env/path."""
    sel = [r for r in records if r.get("env") == env and int(r.get("path", -1)) == int(path)]
    fig = new_figure()
    ax = fig.add_subplot(1, 1, 1)
    plot_trajectories(ax, grid, sel)
    ax.set_title(f"{ENV_TITLE.get(env, env)} — Path {path}")
    fig.tight_layout()
    return fig
