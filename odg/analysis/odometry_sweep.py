"""SR and closeness against odometry noise (beyond the paper, which takes the odometry pose of
§3.3.1 as exact), from the records of a ``+sweep=odometry_noise`` sweep.

An episode's noise level is the sweep's knob ``odometry_noise_level`` k (conf/sweep/
odometry_noise.yaml) when its config has one, else its ``episode.odometry_noise.trans_frac_std``
(the three standard deviations are equal in the sweep). Each (method, level) cell aggregates all
paths and seeds: SR = mean success with its binomial standard error sqrt(p (1 - p) / n), closeness
= mean with the standard error of the mean std / sqrt(n) (0 for n = 1). The figure draws both
against k, one line per method in the paper's colours.
"""

from __future__ import annotations

import math

import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from odg.errors import OdgError
from odg.render.trajectories import METHOD_COLORS, method_color
from odg.labels import METHOD_TEXT, ordered_methods

AGG_COLUMNS = ("method", "noise_level", "n", "SR", "SR_se", "closeness_m", "closeness_se")


def noise_level(record: dict) -> float:
    """The noise knob k of one record (NaN when its config says nothing about odometry noise)."""
    cfg = record.get("config") or {}
    k = cfg.get("odometry_noise_level")
    if k is None:
        k = ((cfg.get("episode") or {}).get("odometry_noise") or {}).get("trans_frac_std")
    try:
        return float(k)
    except (TypeError, ValueError):
        return math.nan


def aggregate(records: list[dict]) -> pd.DataFrame:
    """One row per (method, noise level), columns :data:`AGG_COLUMNS`, methods in paper order
    and levels ascending. Raises a one-line :class:`OdgError` when no record has a level."""
    rows = [{"method": str(r.get("method", "?")), "noise_level": noise_level(r),
             "success": float(bool(r.get("success"))), "closeness_m": float(r.get("closeness_m", math.nan))}
            for r in records]
    df = pd.DataFrame(rows, columns=["method", "noise_level", "success", "closeness_m"])
    df = df.dropna(subset=["noise_level"])
    if df.empty:
        raise OdgError("no record carries an odometry noise level (run the sweep with +sweep=odometry_noise)")
    out = []
    for (m, k), g in df.groupby(["method", "noise_level"], sort=False):
        n = len(g)
        p = float(g.success.mean())
        clo = g.closeness_m.dropna()
        out.append({"method": m, "noise_level": float(k), "n": n, "SR": p, "SR_se": math.sqrt(p * (1 - p) / n),
                    "closeness_m": float(clo.mean()) if len(clo) else math.nan,
                    "closeness_se": float(clo.std(ddof=1) / math.sqrt(len(clo))) if len(clo) > 1 else 0.0})
    agg = pd.DataFrame(out, columns=list(AGG_COLUMNS))
    rank = {m: i for i, m in enumerate(ordered_methods(agg.method))}
    return agg.assign(_r=agg.method.map(rank)).sort_values(["_r", "noise_level"]).drop(columns="_r").reset_index(drop=True)


def figure(agg: pd.DataFrame, title: str = "Odometry noise") -> Figure:
    """SR (left) and closeness (right) against the noise level k, mean ± 1 s.e., per method (the
    methods' markers dodged sideways by 1.5 % of the level range so equal values stay visible)."""
    fig = Figure(figsize=(10.5, 4.0))
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(1, 2, i + 1) for i in range(2)]
    levels = sorted(agg.noise_level.unique())
    methods = ordered_methods(agg.method)
    unknown = [m for m in methods if m not in METHOD_COLORS]
    step = 0.015 * ((max(levels) - min(levels)) or 1.0)
    for i, m in enumerate(methods):
        sub = agg[agg.method == m].sort_values("noise_level")
        c = method_color(m, unknown.index(m) if m in unknown else 0)
        x = sub.noise_level + step * (i - (len(methods) - 1) / 2)
        for ax, (col, se) in zip(axes, (("SR", "SR_se"), ("closeness_m", "closeness_se"))):
            ax.errorbar(x, sub[col], yerr=sub[se], color=c, marker="o", ms=4, lw=1.6, capsize=3,
                        label=f"{METHOD_TEXT.get(m, m)} (n={int(sub.n.max())}/level)")
    axes[0].set_ylim(-0.05, 1.05)
    axes[0].set_ylabel("success rate SR")
    axes[1].set_ylabel("closeness [m]")
    axes[1].set_ylim(bottom=0)
    for ax in axes:
        ax.set_xlabel("odometry noise level k")
        ax.set_xticks(levels, [f"{k:g}" for k in levels])
        ax.grid(alpha=0.3)
    axes[0].legend(loc="lower left", fontsize=7, framealpha=0.85)
    fig.suptitle(f"{title}: mean ± 1 s.e. over paths and seeds; k = translation error std per m, heading "
                 "error std per rad turned, heading drift std in rad/m", fontsize=9)
    fig.tight_layout()
    return fig


def level_table(agg: pd.DataFrame) -> str:
    """Plain-text table of the aggregate (for the runner's stdout)."""
    with pd.option_context("display.float_format", lambda v: f"{v:.3f}"):
        return agg.to_string(index=False)

