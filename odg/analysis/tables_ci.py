"""Tables with uncertainty: per-method ``mean [lo, hi]`` and paired comparisons (Markdown, LaTeX).

Built on :mod:`odg.analysis.stats` from a results frame. Scopes: ``all`` (every episode of the sweep)
and, when the sweep has several envs, one per env — generated layouts pooled into their family
(``procgen_0..29`` -> ``procgen``, :func:`odg.analysis.stats.with_families`). Paired comparisons are
``odg_full`` minus each other method over the same episodes. Pure functions returning strings.
"""

from __future__ import annotations

import math

import pandas as pd

from odg.analysis import stats as S
from odg.analysis.results import METHOD_LATEX, METHOD_TEXT, ordered_envs
from odg.analysis.tables import METRICS as PAPER_METRICS
from odg.analysis.tables import env_title, latex_escape

DECIMALS = {label: dec for label, _, dec, _ in PAPER_METRICS}
HIGHER_IS_BETTER = {label: hi for label, _, _, hi in PAPER_METRICS}
ARROWS = {True: "↑", False: "↓"}
_TEX_ARROWS = {True: r"$\uparrow$", False: r"$\downarrow$"}


def scopes(df: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """``{"all": df, <env or family>: rows, ...}`` (per-env scopes only when there are several)."""
    fam = S.with_families(df)
    envs = ordered_envs(fam["env"].unique())
    out = {"all": fam}
    if len(envs) > 1:
        out.update({e: fam[fam["env"] == e] for e in envs})
    return out


def scope_title(scope: str, sub: pd.DataFrame) -> str:
    n_layouts = sub["layout"].nunique() if "layout" in sub else sub["env"].nunique()
    name = "all episodes" if scope == "all" else env_title(scope)
    return f"{name} ({len(sub)} episodes, {n_layouts} layout{'s' if n_layouts != 1 else ''})"


def fmt_estimate(e: S.Estimate, dec: int, signed: bool = False) -> str:
    """``0.50 [0.30, 0.70]`` (``+0.50 [+0.30, +0.70]`` if ``signed``; ``-`` when n = 0)."""
    if e.n == 0 or math.isnan(e.mean):
        return "-"
    f = f"{{:+.{dec}f}}" if signed else f"{{:.{dec}f}}"
    return f"{f.format(e.mean)} [{f.format(e.lo)}, {f.format(e.hi)}]"


def fmt_p(p: float, note: str = "") -> str:
    """``0.012``, ``<0.001``, ``1.000*`` (all differences zero), ``-`` (no pairs)."""
    if math.isnan(p):
        return "-"
    text = "<0.001" if p < 0.001 else f"{p:.3f}"
    return text + ("*" if note == "all differences zero" else "")


_CI_NOTE = ("mean [95 % CI], percentile bootstrap over episodes (10,000 resamples, rng seed 0); "
            "SR ↑, Clo. [m] ↓, CR ↓, SPL ↑")
_PAIRED_NOTE = ("ODG-NoMaD (full) minus the other method over the same episodes (matched on env/layout, "
                "path, seed): mean difference [95 % paired-bootstrap CI] and two-sided Wilcoxon "
                "signed-rank p (zero differences dropped; * = all differences zero, reported as p = 1). "
                "Better for ODG-NoMaD (full): Δ > 0 for SR and SPL, Δ < 0 for Clo. and CR")


def ci_markdown(df: pd.DataFrame) -> str:
    """Per-method ``mean [lo, hi]`` tables of every scope, as Markdown (ends with a newline)."""
    labels = [m[0] for m in S.METRICS]
    lines = [f"Per-method {_CI_NOTE}.", ""]
    for scope, sub in scopes(df).items():
        est = S.method_estimates(sub)
        lines += [f"**{scope_title(scope, sub)}**", "",
                  "| Method | n | " + " | ".join(f"{lab} {ARROWS[HIGHER_IS_BETTER[lab]]}" for lab in labels) + " |",
                  "|:---|---:|" + "|".join(["---:"] * len(labels)) + "|"]
        for method, e in est.items():
            n = max(x.n for x in e.values())
            row = [METHOD_TEXT.get(method, method), str(n)] + [fmt_estimate(e[lab], DECIMALS[lab]) for lab in labels]
            lines.append("| " + " | ".join(row) + " |")
        lines.append("")
    return "\n".join(lines)


def ci_latex(df: pd.DataFrame) -> str:
    """The tables of :func:`ci_markdown` as booktabs ``table`` environments (label ``tab:ci_<scope>``)."""
    labels = [m[0] for m in S.METRICS]
    out = []
    for scope, sub in scopes(df).items():
        est = S.method_estimates(sub)
        head = " & ".join(["Method", "$n$"] + [f"{lab} {_TEX_ARROWS[HIGHER_IS_BETTER[lab]]}" for lab in labels])
        lines = [r"\begin{table*}[t]", r"\centering",
                 r"\caption{" + latex_escape(scope_title(scope, sub)) + r": mean and 95\,\% percentile-bootstrap "
                 r"confidence interval over episodes (10{,}000 resamples).}",
                 r"\label{tab:ci_" + scope + "}", r"\small",
                 r"\begin{tabular}{l r " + " ".join("c" * len(labels)) + "}", r"\toprule", head + r" \\", r"\midrule"]
        for method, e in est.items():
            n = max(x.n for x in e.values())
            cells = [fmt_estimate(e[lab], DECIMALS[lab]) if e[lab].n else "--" for lab in labels]
            lines.append(" & ".join([METHOD_LATEX.get(method, latex_escape(method)), str(n)] + cells) + r" \\")
        lines += [r"\bottomrule", r"\end{tabular}", r"\end{table*}", ""]
        out.append("\n".join(lines))
    return "\n".join(out)


def _paired(sub: pd.DataFrame) -> dict[str, dict[str, S.PairedComparison]]:
    res: dict[str, dict[str, S.PairedComparison]] = {}
    for c in S.paired_comparisons(sub):
        res.setdefault(c.other, {})[c.metric] = c
    return res


def paired_markdown(df: pd.DataFrame) -> str:
    """Paired comparisons of ``odg_full`` with every other method, per scope, as Markdown
    (empty string when ``odg_full`` is absent)."""
    labels = [m[0] for m in S.METRICS]
    lines = []
    for scope, sub in scopes(df).items():
        res = _paired(sub)
        if not res:
            continue
        lines += [f"**{scope_title(scope, sub)}**", "",
                  "| ODG-NoMaD (full) vs | pairs | " + " | ".join(f"Δ{lab} | p" for lab in labels) + " |",
                  "|:---|---:|" + "|".join(["---:|---:"] * len(labels)) + "|"]
        for other, by in res.items():
            n = max(c.n for c in by.values())
            row = [METHOD_TEXT.get(other, other), str(n)]
            for lab in labels:
                c = by[lab]
                row += [fmt_estimate(c.diff, DECIMALS[lab], signed=True), fmt_p(c.p_value, c.note)]
            lines.append("| " + " | ".join(row) + " |")
        lines.append("")
    return "\n".join([f"{_PAIRED_NOTE}.", ""] + lines) if lines else ""


def paired_latex(df: pd.DataFrame) -> str:
    """The tables of :func:`paired_markdown` as booktabs ``table*`` (label ``tab:paired_<scope>``)."""
    labels = [m[0] for m in S.METRICS]
    out = []
    for scope, sub in scopes(df).items():
        res = _paired(sub)
        if not res:
            continue
        k = len(labels)
        group = " & ".join(rf"\multicolumn{{2}}{{c}}{{$\Delta${lab}}}" for lab in labels)
        cmid = " ".join(rf"\cmidrule(lr){{{3 + 2 * i}-{4 + 2 * i}}}" for i in range(k))
        lines = [r"\begin{table*}[t]", r"\centering",
                 r"\caption{" + latex_escape(scope_title(scope, sub)) + r": ODG-NoMaD (full) minus each method "
                 r"over the same episodes; mean difference with 95\,\% paired-bootstrap CI and two-sided Wilcoxon "
                 r"signed-rank $p$ (zero differences dropped; $^*$ all differences zero, $p=1$). "
                 r"$\Delta>0$ favours ODG-NoMaD (full) for SR and SPL, $\Delta<0$ for Clo.\ and CR.}",
                 r"\label{tab:paired_" + scope + "}", r"\small", r"\setlength{\tabcolsep}{3pt}",
                 r"\begin{tabular}{l r " + " ".join("cc" for _ in labels) + "}", r"\toprule",
                 "& & " + group + r" \\", cmid,
                 " & ".join(["vs", "pairs"] + ["$\\Delta$ [CI]", "$p$"] * k) + r" \\", r"\midrule"]
        for other, by in res.items():
            n = max(c.n for c in by.values())
            row = [METHOD_LATEX.get(other, latex_escape(other)), str(n)]
            for lab in labels:
                c = by[lab]
                row += [fmt_estimate(c.diff, DECIMALS[lab], signed=True),
                        fmt_p(c.p_value, c.note).replace("<", "$<$").replace("*", "$^*$")]
            lines.append(" & ".join(row) + r" \\")
        lines += [r"\bottomrule", r"\end{tabular}", r"\end{table*}", ""]
        out.append("\n".join(lines))
    return "\n".join(out)
