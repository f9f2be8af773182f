"""Paper Tables 1 and 2 (per-env, per-path SR / Clo. / CR / SPL) from a results DataFrame.

Input: the frame of :func:`odg.analysis.results.records_to_frame` / ``results.csv`` (one row per
episode, columns ``method, env, path, seed, success, closeness_m, collided, spl, ...``).
Each cell is the mean over the runs (seeds) of one method on one path. Best value per
path--metric in bold (max SR / SPL, min Clo. / CR), ties (on the displayed, rounded value) all
bold. All functions are pure and return strings (or frames).
"""

from __future__ import annotations

import math

import pandas as pd

from odg.labels import METHOD_LATEX, METHOD_TEXT, ordered_envs, ordered_methods

#: (column label, source column, decimals, higher is better)
METRICS: tuple[tuple[str, str, int, bool], ...] = (
    ("SR", "success", 2, True),
    ("Clo.", "closeness_m", 3, False),
    ("CR", "collided", 2, False),
    ("SPL", "spl", 3, True),
)
#: beside CR in an env whose records have moving obstacles (odg/sim/movers.py): the share of
#: episodes that touched one, and the mean closest approach to one (m, footprint to footprint)
MOVING_METRICS: tuple[tuple[str, str, int, bool], ...] = (
    ("MCR", "moving_collided", 2, False),
    ("MClr.", "min_moving_clearance_m", 2, True),
)
#: after SPL in an env whose records carry the BARN benchmark's score (odg/eval/report.py::barn_fields)
SCORE_METRICS: tuple[tuple[str, str, int, bool], ...] = (("Score", "barn_score", 3, True),)
ENV_TITLE = {"noobs": "Env-NoObs", "randobs": "Env-RandObs", "procgen": "Env-ProcGen",
             "randobs_dynamic": "Env-RandObs-Dynamic", "barn": "BARN",
             "barn_unmapped": "BARN, clutter after mapping"}
ENV_LABEL_PREFIX = "tab:env_"
PAPER_CLOSENESS_RATIO = "~7x"

_LATEX_CAPTION = {
    "noobs": (r"Performance in \emph{Env-NoObs} (no post-mapping obstacles) for the "
              r"<NPATHS> start--goal pairs, each averaged over $n=<N>$ runs."),
    "randobs": (r"Performance in \emph{Env-RandObs}, where randomly placed obstacles are "
                r"inserted after the overhead map and the global path have been computed, each "
                r"averaged over $n=<N>$ runs."),
}
_LATEX_CAPTION_TAIL = (r" SR: success rate $\uparrow$; Clo.: goal closeness in metres "
                       r"$\downarrow$; CR: collision rate $\downarrow$; SPL $\uparrow$. Best value "
                       r"per path--metric in \textbf{bold}.")
_NUMBER_WORDS = {1: "one", 2: "two", 3: "three", 4: "four", 5: "five"}


def env_title(env: str) -> str:
    return ENV_TITLE.get(env, env)


def metrics_for(df: pd.DataFrame, env: str) -> tuple[tuple[str, str, int, bool], ...]:
    """:data:`METRICS`, with :data:`MOVING_METRICS` after CR where ``env`` has moving obstacles
    and :data:`SCORE_METRICS` last where its records carry a BARN score."""
    out = METRICS
    if "moving_collided" in df.columns and df.loc[df["env"] == env, "moving_collided"].notna().any():
        i = [m[0] for m in METRICS].index("CR") + 1
        out = METRICS[:i] + MOVING_METRICS + METRICS[i:]
    if "barn_score" in df.columns and pd.to_numeric(df.loc[df["env"] == env, "barn_score"],
                                                    errors="coerce").notna().any():
        out = out + SCORE_METRICS
    return out


def aggregate(df: pd.DataFrame, env: str) -> pd.DataFrame:
    """Means per method (rows, paper order) x (path, metric label) columns for one env; cells
    without runs are NaN. Run counts: :func:`run_counts`."""
    sub = df[df["env"] == env]
    metrics = metrics_for(df, env)
    methods = ordered_methods(sub["method"].unique())
    paths = sorted(int(p) for p in sub["path"].unique())
    cols = pd.MultiIndex.from_product([paths, [m[0] for m in metrics]], names=["path", "metric"])
    out = pd.DataFrame(index=pd.Index(methods, name="method"), columns=cols, dtype=float)
    for (method, path), g in sub.groupby(["method", "path"]):
        for label, src, _, _ in metrics:
            out.loc[method, (int(path), label)] = pd.to_numeric(g[src], errors="coerce").astype(float).mean()
    return out


def run_counts(df: pd.DataFrame, env: str) -> tuple[int, int]:
    """(min, max) number of runs per (method, path) cell in ``env``."""
    sub = df[df["env"] == env]
    counts = sub.groupby(["method", "path"]).size()
    if counts.empty:
        return (0, 0)
    return int(counts.min()), int(counts.max())


def _n_text(df: pd.DataFrame, env: str, latex: bool) -> str:
    lo, hi = run_counts(df, env)
    if lo == hi:
        return str(lo)
    return f"{lo}$--${hi}" if latex else f"{lo}-{hi}"


def _cells(agg: pd.DataFrame, metrics=METRICS) -> dict[tuple[str, int, str], tuple[str, bool]]:
    """(method, path, metric) -> (formatted value, bold)."""
    cells = {}
    for path in agg.columns.get_level_values("path").unique():
        for label, _, dec, higher in metrics:
            col = agg[(path, label)]
            rounded = col.round(dec)
            valid = rounded.dropna()
            best = (valid.max() if higher else valid.min()) if len(valid) else math.nan
            for method, v in col.items():
                if pd.isna(v):
                    cells[(method, path, label)] = ("", False)
                else:
                    r = rounded[method]
                    cells[(method, path, label)] = (f"{v:.{dec}f}", bool(r == best))
    return cells


def table_markdown(df: pd.DataFrame, env: str) -> str:
    """The paper table of ``env`` as a Markdown table (bold as ``**x**``, missing as ``-``),
    preceded by a one-line bold title with n and followed by nothing (ends with a newline)."""
    agg = aggregate(df, env)
    metrics = metrics_for(df, env)
    paths = list(agg.columns.get_level_values("path").unique())
    cells = _cells(agg, metrics)
    head = ["Method"] + [f"P{p} {m[0]}" for p in paths for m in metrics]
    moving = ", MCR ↓, MClr. [m] ↑" if MOVING_METRICS[0] in metrics else ""
    score = ", Score ↑ (BARN's)" if SCORE_METRICS[0] in metrics else ""
    lines = [
        f"**{env_title(env)}** — mean over n = {_n_text(df, env, False)} runs per path "
        f"(SR ↑, Clo. [m] ↓, CR ↓{moving}, SPL ↑{score}; best per path–metric in bold)",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "|".join([":---"] + ["---:"] * (len(head) - 1)) + "|",
    ]
    for method in agg.index:
        row = [METHOD_TEXT.get(method, method)]
        for p in paths:
            for label, *_ in metrics:
                text, bold = cells[(method, p, label)]
                row.append("-" if not text else (f"**{text}**" if bold else text))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def latex_escape(s: str) -> str:
    repl = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#",
            "_": r"\_", "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}"}
    return "".join(repl.get(c, c) for c in s)


def table_caption_latex(df: pd.DataFrame, env: str) -> str:
    npaths = len(df.loc[df["env"] == env, "path"].unique())
    n = _n_text(df, env, True)
    if env in _LATEX_CAPTION:
        head = (_LATEX_CAPTION[env].replace("<NPATHS>", _NUMBER_WORDS.get(npaths, str(npaths)))
                .replace("<N>", n))
    else:
        head = (rf"Performance in \emph{{{latex_escape(env)}}} for the "
                rf"{_NUMBER_WORDS.get(npaths, str(npaths))} start--goal pairs, each averaged over $n={n}$ runs.")
    tail = _LATEX_CAPTION_TAIL
    if MOVING_METRICS[0] in metrics_for(df, env):
        tail = tail.replace(
            r"SPL $\uparrow$.", r"MCR: share of runs touching a moving obstacle $\downarrow$; MClr.: closest "
            r"approach to one in metres $\uparrow$; SPL $\uparrow$.")
    if SCORE_METRICS[0] in metrics_for(df, env):
        tail = tail.replace(r"SPL $\uparrow$.", r"SPL $\uparrow$; Score: the BARN benchmark's score, success "
                            r"$\times\, t_\mathrm{opt} / \mathrm{clip}(t, 2t_\mathrm{opt}, 8t_\mathrm{opt})$ with "
                            r"$t_\mathrm{opt}$ from the robot's own top speed (at most 0.5) $\uparrow$.")
    return head + tail


def table_latex(df: pd.DataFrame, env: str) -> str:
    """The paper table of ``env`` as a booktabs ``table*`` (label ``tab:env_<env>``)."""
    agg = aggregate(df, env)
    metrics = metrics_for(df, env)
    paths = list(agg.columns.get_level_values("path").unique())
    cells = _cells(agg, metrics)
    k = len(metrics)
    spec = "l " + " ".join("c" * k for _ in paths)
    group = " & ".join(rf"\multicolumn{{{k}}}{{c}}{{Path~{p}}}" for p in paths)
    cmid = " ".join(rf"\cmidrule(lr){{{2 + i * k}-{1 + (i + 1) * k}}}" for i in range(len(paths)))
    head = " & ".join(["Method"] + [m[0] for _ in paths for m in metrics])
    lines = [
        r"\begin{table*}[t]",
        r"\centering",
        r"\caption{" + table_caption_latex(df, env) + "}",
        r"\label{" + ENV_LABEL_PREFIX + env + "}",
        r"\small",
        r"\setlength{\tabcolsep}{4.5pt}",
        r"\begin{tabular}{" + spec + "}",
        r"\toprule",
        "& " + group + r" \\",
        cmid,
        head + r" \\",
        r"\midrule",
    ]
    for method in agg.index:
        row = [METHOD_LATEX.get(method, latex_escape(method))]
        for p in paths:
            for label, *_ in metrics:
                text, bold = cells[(method, p, label)]
                row.append("--" if not text else (rf"\textbf{{{text}}}" if bold else text))
        lines.append(" & ".join(row) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}", r"\end{table*}"]
    return "\n".join(lines) + "\n"


def closeness_ratio(df: pd.DataFrame, num: str = "nomad", den: str = "odg_full") -> float:
    """Mean closeness of ``num`` over mean closeness of ``den``, all episodes of all envs
    (NaN if either is absent; inf if the denominator mean is 0)."""
    a = pd.to_numeric(df.loc[df["method"] == num, "closeness_m"], errors="coerce").mean()
    b = pd.to_numeric(df.loc[df["method"] == den, "closeness_m"], errors="coerce").mean()
    if pd.isna(a) or pd.isna(b):
        return math.nan
    if b == 0:
        return math.inf
    return float(a / b)


def summary_line(df: pd.DataFrame) -> str:
    """``closeness ratio nomad/odg_full = 6.8x (paper: ~7x)`` (``n/a`` if a method is missing)."""
    r = closeness_ratio(df)
    val = "n/a" if math.isnan(r) else ("inf" if math.isinf(r) else f"{r:.1f}x")
    return f"closeness ratio nomad/odg_full = {val} (paper: {PAPER_CLOSENESS_RATIO})"


def summary_text(df: pd.DataFrame) -> str:
    """:func:`summary_line` plus, per env, the episode count and the per-method means over all
    paths (SR, Clo., CR, SPL). Ends with a newline."""
    lines = [summary_line(df)]
    for env in ordered_envs(df["env"].unique()):
        sub = df[df["env"] == env]
        lines.append(f"{env}: {len(sub)} episodes")
        for method in ordered_methods(sub["method"].unique()):
            g = sub[sub["method"] == method]
            vals = []
            for label, src, dec, _ in metrics_for(df, env):
                v = pd.to_numeric(g[src], errors="coerce").astype(float).mean()
                vals.append(f"{label} {v:.{dec}f}" if not pd.isna(v) else f"{label} -")
            lines.append(f"  {method:<14s} n={len(g):<3d} " + "  ".join(vals))
    return "\n".join(lines) + "\n"


def all_tables(df: pd.DataFrame) -> dict[str, tuple[str, str]]:
    """``{env: (markdown, latex)}`` for every env in ``df`` (paper order first)."""
    return {env: (table_markdown(df, env), table_latex(df, env))
            for env in ordered_envs(df["env"].unique())}
