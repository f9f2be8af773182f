"""SR and CR against the level of each sensor error (issue 32), from the records of a
``+sweep=robustness`` (or ``robustness_val``) sweep, with level 0 from an ideal-sensor run.

A record's factor is the sensors group's one erring part (``onboard``, ``overhead``,
``calibration``, ``actuation``; ``realistic`` when several err, ``ideal`` when none: no
``sensors`` key in its record); its level is ``sensors.scale`` (0 for ideal records, which join
every factor's curve). A factor run with only one of its parts (:data:`PARTS`; e.g. the drive's
latency without its slip) is named ``factor: part``. Each (factor, method, level) cell: SR and
CR with 95 % bootstrap CIs over the unit of replication
(:func:`odg.analysis.stats.cluster_labels`: the generated layout, or the (env, path) scene), and
the share of episodes whose sensed map had no path (``failure.stage ==
"map"``), the stage that erred.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from odg.analysis.results import records_to_frame
from odg.analysis.stats import cluster_bootstrap, cluster_labels
from odg.errors import OdgError
from odg.labels import METHOD_TEXT, ordered_methods
from odg.render.trajectories import METHOD_COLORS, method_color

FACTORS = ("onboard", "overhead", "calibration", "actuation")
#: a factor's parts, each its config keys: a run with one part alone is its own factor
PARTS = {"actuation": {"latency": ("latency_periods",), "slip": ("speed_error_std", "turn_error_std")}}
CAUSES = ("success", "no path on the sensed map", "stopped short of the goal", "time-out")
AGG_COLUMNS = ("factor", "method", "level", "n", "clusters", "SR", "SR_lo", "SR_hi", "CR", "CR_lo", "CR_hi",
               "no_path")


def factor_and_level(record: dict) -> tuple[str, float]:
    """(factor, level) of one record (see the module docstring)."""
    s = (record.get("config") or {}).get("sensors") or {}
    erring = [f for f in FACTORS if s.get(f)]
    if "sensors" not in record or not erring:
        return "ideal", 0.0
    name = erring[0] if len(erring) == 1 else "realistic"
    if name in PARTS:
        on = [part for part, keys in PARTS[name].items() if any(s[name].get(k) for k in keys)]
        name = f"{name}: {on[0]}" if len(on) == 1 else name
    return name, float(s.get("scale", 1.0))


def _factor_order() -> tuple[str, ...]:
    """ideal, each factor followed by its parts, realistic."""
    return ("ideal", *[g for f in FACTORS for g in (f, *(f"{f}: {p}" for p in PARTS.get(f, {})))], "realistic")


def level_zero(records: list[dict], ideal: list[dict]) -> list[dict]:
    """The ``ideal`` records of the episodes (method, env, path, seed) that ran with erring
    sensors in ``records``, the first of each: an archive given first wins over a later one."""
    key = (lambda r: (r.get("method"), r.get("env"), r.get("path"), r.get("seed")))
    ran = {key(r) for r in records if factor_and_level(r)[0] != "ideal"}
    matched: dict = {}
    for r in ideal:
        if key(r) in ran:
            matched.setdefault(key(r), r)
    return list(matched.values())


def aggregate(records: list[dict], ideal: list[dict] | None = None) -> pd.DataFrame:
    """One row per (factor, method, level), columns :data:`AGG_COLUMNS`; ``ideal`` records (or
    the ideal ones among ``records``) are level 0 of every factor present. Of ``ideal`` only the
    episodes that ran with erring sensors count (same method, env, path, seed; the first record
    of each, so an archive given first wins over a later one), so that level 0 is the same
    sample as every other level."""
    cells: dict = defaultdict(list)
    base: dict = defaultdict(list)
    for r in list(records) + level_zero(records, ideal or []):
        f, k = factor_and_level(r)
        (base[r.get("method")] if f == "ideal" else cells[(f, r.get("method"), k)]).append(r)
    if not cells:
        raise OdgError("no record has a sensor error (run +sweep=robustness, or pass its records)")
    for f, m in sorted({(f, m) for f, m, _ in cells}):  # level 0 for the methods that ran at a level
        if base.get(m):
            cells[(f, m, 0.0)] = base[m]
    rows = []
    for (f, m, k), rs in cells.items():
        df = records_to_frame(rs, with_env_seed=True)
        cl = cluster_labels(df)
        sr = cluster_bootstrap(df.success.astype(float), cl)
        cr = cluster_bootstrap(df.collided.astype(float), cl)
        no_path = float(np.mean([(r.get("failure") or {}).get("stage") == "map" for r in rs]))
        rows.append({"factor": f, "method": m, "level": k, "n": len(df), "clusters": sr.clusters, "SR": sr.mean,
                     "SR_lo": sr.lo, "SR_hi": sr.hi, "CR": cr.mean, "CR_lo": cr.lo, "CR_hi": cr.hi, "no_path": no_path})
    agg = pd.DataFrame(rows, columns=list(AGG_COLUMNS))
    rank = {m: i for i, m in enumerate(ordered_methods(agg.method))}
    frank = {f: i for i, f in enumerate(_factor_order())}
    return (agg.assign(_f=agg.factor.map(frank), _r=agg.method.map(rank))
            .sort_values(["_f", "_r", "level"]).drop(columns=["_f", "_r"]).reset_index(drop=True))


def figure(agg: pd.DataFrame, title: str = "Sensor error") -> Figure:
    """SR (top row) and CR (bottom row) against the level of each factor (columns), per method,
    mean with its 95 % CI."""
    factors = [f for f in _factor_order()[1:] if f in set(agg.factor)]
    fig = Figure(figsize=(max(6.5, 3.4 * len(factors) + 1.0), 6.2))
    FigureCanvasAgg(fig)
    methods = ordered_methods(agg.method)
    unknown = [m for m in methods if m not in METHOD_COLORS]
    for j, f in enumerate(factors):
        sub_f = agg[agg.factor == f]
        levels = sorted(sub_f.level.unique())
        step = 0.012 * ((max(levels) - min(levels)) or 1.0)
        for row, col in enumerate(("SR", "CR")):
            ax = fig.add_subplot(2, len(factors), row * len(factors) + j + 1)
            for i, m in enumerate(methods):
                sub = sub_f[sub_f.method == m].sort_values("level")
                if sub.empty:
                    continue
                c = method_color(m, unknown.index(m) if m in unknown else 0)
                x = sub.level + step * (i - (len(methods) - 1) / 2)
                err = np.vstack([(sub[col] - sub[f"{col}_lo"]).clip(lower=0).fillna(0),
                                 (sub[f"{col}_hi"] - sub[col]).clip(lower=0).fillna(0)])
                ax.errorbar(x, sub[col], yerr=err, color=c, marker="o", ms=3.5, lw=1.4, capsize=2,
                            label=METHOD_TEXT.get(m, m))
            ax.set_ylim(-0.05, 1.05)
            ax.set_xticks(levels, [f"{k:g}" for k in levels])
            ax.grid(alpha=0.3)
            if row == 0:
                ax.set_title(f, fontsize=10)
            else:
                ax.set_xlabel("level (x the realistic error)")
            if j == 0:
                ax.set_ylabel("success rate SR" if col == "SR" else "collision rate CR")
    fig.axes[0].legend(loc="lower left", fontsize=7, framealpha=0.85)
    fig.suptitle(f"{title}: mean and 95 % CI over layouts or (env, path) scenes; level 0 = ideal sensors",
                 fontsize=9)
    fig.tight_layout()
    return fig


def level_table(agg: pd.DataFrame) -> str:
    """Markdown table of the aggregate."""
    lines = ["| factor | method | level | n | SR [95 % CI] | CR [95 % CI] | no path on the map |", "|---|---|---:|---:|---|---|---:|"]
    for r in agg.itertuples():
        lines.append(f"| {r.factor} | {r.method} | {r.level:g} | {r.n} | {r.SR:.2f} [{r.SR_lo:.2f}, {r.SR_hi:.2f}] | "
                     f"{r.CR:.2f} [{r.CR_lo:.2f}, {r.CR_hi:.2f}] | {r.no_path:.2f} |")
    return "\n".join(lines)


def failure_cause(record: dict) -> str:
    """Why an episode ended where it did, from its record alone (:data:`CAUSES`): its sensed map
    had no path (the mapping stage); it stopped because its odometry said the goal was reached
    while the true position was outside the success radius (the drive's unseen slip, or the
    map's misregistration, moved the goal it drove to); or its time ran out."""
    if record.get("success"):
        return "success"
    if (record.get("failure") or {}).get("stage") == "map":
        return "no path on the sensed map"
    if record.get("stopped"):
        return "stopped short of the goal"
    return "time-out"


def cause_table(records: list[dict], by_factor: bool = False) -> str:
    """Markdown: per method (``by_factor``: per factor, level and method), the episodes of each
    cause (:func:`failure_cause`), and how many of them touched something."""
    by: dict = defaultdict(lambda: defaultdict(lambda: [0, 0]))
    for r in records:
        cell = by[_row(r, by_factor)][failure_cause(r)]
        cell[0] += 1
        cell[1] += int(bool(r.get("collided")))
    head = "| factor | level | method | n | " if by_factor else "| method | n | "
    lines = [head + " | ".join(CAUSES) + " |", "|---" * (3 if by_factor else 1) + "|---:|" + "---:|" * len(CAUSES)]
    for row in _ordered_rows(by):
        n = sum(v[0] for v in by[row].values())
        cells = [f"{by[row][c][0]} ({by[row][c][1]} touched)" if by[row][c][0] else "0" for c in CAUSES]
        lines.append("| " + " | ".join(map(str, row)) + f" | {n} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def path_table(records: list[dict]) -> str:
    """Markdown: per factor, level and method, the successes on each path (of the episodes run)."""
    by: dict = defaultdict(lambda: defaultdict(lambda: [0, 0]))
    for r in records:
        cell = by[_row(r, True)][int(r.get("path"))]
        cell[0] += int(bool(r.get("success")))
        cell[1] += 1
    paths = sorted({p for v in by.values() for p in v})
    lines = ["| factor | level | method | " + " | ".join(f"path {p}" for p in paths) + " |",
             "|---|---|---|" + "---:|" * len(paths)]
    for row in _ordered_rows(by):
        cells = [f"{by[row][p][0]} of {by[row][p][1]}" if by[row][p][1] else "" for p in paths]
        lines.append("| " + " | ".join(map(str, row)) + " | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _row(record: dict, by_factor: bool) -> tuple:
    if not by_factor:
        return (record.get("method"),)
    f, k = factor_and_level(record)
    return f, f"{k:g}", record.get("method")


def _ordered_rows(by: dict) -> list[tuple]:
    """Rows in the aggregate's order: factor (FACTORS, then realistic), level, method."""
    rank = {m: i for i, m in enumerate(ordered_methods([row[-1] for row in by]))}
    frank = {f: i for i, f in enumerate(_factor_order())}
    return sorted(by, key=lambda row: ((frank.get(row[0], 99), float(row[1])) if len(row) == 3 else ()) + (rank[row[-1]],))
