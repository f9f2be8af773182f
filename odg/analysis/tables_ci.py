"""Tables with uncertainty: per-method ``mean [lo, hi]`` and paired comparisons (Markdown, LaTeX).

Built on :mod:`odg.analysis.stats` from a results frame. Scopes: ``all`` (every episode of the sweep)
and, when the sweep has several envs, one per env — generated layouts pooled into their family
(``procgen_0..29`` -> ``procgen``, :func:`odg.analysis.stats.with_families`). CIs resample clusters
(layouts, or (env, path) scenes of a fixed env; :func:`odg.analysis.stats.cluster_labels`), and each
table says over what. Paired comparisons are ``odg_full`` minus each other method over the same
episodes, with the test behind each p and Holm's adjustment over the table. Pure functions returning
strings.
"""

from __future__ import annotations

import math

import pandas as pd

from odg.analysis import pvalues as PV
from odg.analysis import stats as S
from odg.labels import METHOD_LATEX, METHOD_TEXT, ordered_envs
from odg.analysis.tables import METRICS as PAPER_METRICS
from odg.analysis.tables import MOVING_METRICS, SCORE_METRICS
from odg.analysis.tables import env_title, latex_escape

DECIMALS = {label: dec for label, _, dec, _ in PAPER_METRICS + MOVING_METRICS + SCORE_METRICS}
HIGHER_IS_BETTER = {label: hi for label, _, _, hi in PAPER_METRICS + MOVING_METRICS + SCORE_METRICS}
ARROWS = {True: "↑", False: "↓"}
_TEX_ARROWS = {True: r"$\uparrow$", False: r"$\downarrow$"}
LABELS = [m[0] for m in S.METRICS]


def labels_of(sub: pd.DataFrame) -> list[str]:
    """:data:`LABELS`, plus the BARN score where ``sub`` holds one (:func:`odg.analysis.stats.metrics_of`)."""
    return [m[0] for m in S.metrics_of(sub)]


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
    """``0.50 [0.30, 0.70]`` (``+0.50 [+0.30, +0.70]`` if ``signed``; ``0.50 [n/a]`` with a single
    cluster; ``-`` when n = 0)."""
    if e.n == 0 or math.isnan(e.mean):
        return "-"
    f = f"{{:+.{dec}f}}" if signed else f"{{:.{dec}f}}"
    if math.isnan(e.lo) or math.isnan(e.hi):
        return f"{f.format(e.mean)} [n/a]"
    return f"{f.format(e.mean)} [{f.format(e.lo)}, {f.format(e.hi)}]"


def fmt_p(p: float, note: str = "") -> str:
    """``0.012``, ``<0.001``, ``1.000*`` (nothing to test: no discordant pair or all differences
    zero), ``-`` (no pairs)."""
    if math.isnan(p):
        return "-"
    text = "<0.001" if p < 0.001 else f"{p:.3f}"
    return text + ("*" if note in PV.UNINFORMATIVE else "")


def ci_over(sub: pd.DataFrame) -> str:
    """What the CIs of a scope resample: ``"95 % percentile bootstrap over 30 layouts (90 episodes)"``
    (per method; ranges when methods differ)."""
    cl = S.cluster_labels(sub)
    per = [(cl[sub["method"] == m].nunique(), int((sub["method"] == m).sum())) for m in sub["method"].unique()]
    gs, ns = sorted({g for g, _ in per}), sorted({n for _, n in per})
    what = S.describe_clusters(cl)
    if len(gs) > 1:
        what = f"{gs[0]}–{gs[-1]} clusters ({what} in all)"
    eps = f"{ns[0]}" if len(ns) == 1 else f"{ns[0]}–{ns[-1]}"
    return f"95 % percentile bootstrap over {what} ({eps} episodes) per method"


def tex(s: str) -> str:
    """:func:`latex_escape` plus the few non-ASCII signs of the notes."""
    s = latex_escape(s).replace(r"95 \%", r"95\,\%")
    for a, b in (("Δ", r"$\Delta$"), ("×", r"$\times$"), ("–", "--"), ("—", "---")):
        s = s.replace(a, b)
    return s


_CI_NOTE = ("mean [95 % CI]: percentile bootstrap resampling clusters — a generated layout, or an (env, path) "
            "scene of a fixed env whose seeds are reruns — with replacement and averaging all their episodes "
            "(10,000 resamples, rng seed 0; n/a: a single cluster); SR ↑, Clo. [m] ↓, CR ↓, SPL ↑")
_PAIRED_NOTE = (
    "ODG-NoMaD (full) minus the other method over the same episodes (matched on env/layout, path, seed, "
    "condition): mean difference Δ [95 % bootstrap CI resampling clusters of matched pairs, 10,000 resamples, "
    "rng seed 0]. p is two-sided, from the test named in the last column: McNemar exact (d/n discordant) = "
    "exact binomial test (p = 0.5) on the d discordant of n episode pairs (0/1 metrics: SR, CR); "
    "permutation = paired sign-flip permutation test of the mean difference over the episode pairs (Clo., "
    "SPL; exact enumeration up to 2^13 sign patterns, else 10,000 random ones, rng seed 0); permutation over "
    "N layouts = the same flipping each cluster's summed difference as a whole, used for every metric where "
    "generated layouts hold several pairs (pairs of one layout are not independent). 1.000* = nothing to test "
    "(no discordant pair, or all differences zero), p = 1. p (Holm): Holm-adjusted over all comparisons × "
    "metrics of the same table. Better for ODG-NoMaD (full): Δ > 0 for SR and SPL, Δ < 0 for Clo. and CR")


def _heads(arrows, labels=None) -> list[str]:
    return [f"{lab} {arrows[HIGHER_IS_BETTER[lab]]}" for lab in (LABELS if labels is None else labels)]


def _row_counts(e: dict[str, S.Estimate]) -> tuple[int, int]:
    return max(x.n for x in e.values()), max(x.clusters for x in e.values())


def ci_markdown(df: pd.DataFrame) -> str:
    """Per-method ``mean [lo, hi]`` tables of every scope, as Markdown (ends with a newline)."""
    lines = [f"Per-method {_CI_NOTE}.", ""]
    for scope, sub in scopes(df).items():
        est, labels = S.method_estimates(sub), labels_of(sub)
        lines += [f"**{scope_title(scope, sub)}**", "", f"CIs: {ci_over(sub)}.", "",
                  "| Method | n | clusters | " + " | ".join(_heads(ARROWS, labels)) + " |",
                  "|:---|---:|---:|" + "|".join(["---:"] * len(labels)) + "|"]
        for method, e in est.items():
            n, g = _row_counts(e)
            row = [METHOD_TEXT.get(method, method), str(n), str(g)]
            row += [fmt_estimate(e[lab], DECIMALS[lab]) for lab in labels]
            lines.append("| " + " | ".join(row) + " |")
        lines.append("")
    return "\n".join(lines)


def ci_latex(df: pd.DataFrame) -> str:
    """The tables of :func:`ci_markdown` as booktabs ``table`` environments (label ``tab:ci_<scope>``)."""
    out = []
    for scope, sub in scopes(df).items():
        est, labels = S.method_estimates(sub), labels_of(sub)
        head = " & ".join(["Method", "$n$", "clusters"] + _heads(_TEX_ARROWS, labels))
        lines = [r"\begin{table*}[t]", r"\centering",
                 r"\caption{" + latex_escape(scope_title(scope, sub)) + ": mean and "
                 + tex(ci_over(sub)) + r" (10{,}000 resamples of whole "
                 r"clusters: a generated layout, or an (env, path) scene of a fixed env).}",
                 r"\label{tab:ci_" + scope + "}", r"\small",
                 r"\begin{tabular}{l r r " + " ".join("c" * len(labels)) + "}", r"\toprule", head + r" \\", r"\midrule"]
        for method, e in est.items():
            n, g = _row_counts(e)
            cells = [fmt_estimate(e[lab], DECIMALS[lab]) if e[lab].n else "--" for lab in labels]
            lines.append(" & ".join([METHOD_LATEX.get(method, latex_escape(method)), str(n), str(g)] + cells) + r" \\")
        lines += [r"\bottomrule", r"\end{tabular}", r"\end{table*}", ""]
        out.append("\n".join(lines))
    return "\n".join(out)


def _paired(sub: pd.DataFrame, reference: str = S.REFERENCE) -> dict[str, dict[str, S.PairedComparison]]:
    res: dict[str, dict[str, S.PairedComparison]] = {}
    for c in S.paired_comparisons(sub, reference=reference):
        res.setdefault(c.other, {})[c.metric] = c
    return res


def paired_over(sub: pd.DataFrame, res: dict, reference: str = S.REFERENCE) -> str:
    """The per-table note: what the Δ CIs resample and the Holm family."""
    ref = sub["method"] == reference
    m = sum(not math.isnan(c.p_value) for by in res.values() for c in by.values())
    k = len(res)
    return (f"Δ CIs over the {S.describe_clusters(S.cluster_labels(sub)[ref])} of the matched pairs; Holm over "
            f"the {m} tests of this table ({k} comparison{'s' if k != 1 else ''} × {len(labels_of(sub))} metrics)")


def _ref_name(reference: str) -> str:
    return METHOD_TEXT.get(reference, reference)


def paired_markdown(df: pd.DataFrame, reference: str = S.REFERENCE) -> str:
    """Paired comparisons of ``reference`` (default ``odg_full``) with every other method, per
    scope, as Markdown: one row per (method, metric) with pairs, clusters, Δ [CI], p, Holm p and
    the test (empty string when ``reference`` is absent)."""
    lines = []
    for scope, sub in scopes(df).items():
        res = _paired(sub, reference)
        if not res:
            continue
        lines += [f"**{scope_title(scope, sub)}**", "", f"{paired_over(sub, res, reference)}.", "",
                  f"| {_ref_name(reference)} vs | metric | pairs | clusters | Δ [95 % CI] | p | p (Holm) | test |",
                  "|:---|:---|---:|---:|---:|---:|---:|:---|"]
        for other, by in res.items():
            for lab in labels_of(sub):
                c = by[lab]
                lines.append("| " + " | ".join([
                    METHOD_TEXT.get(other, other), f"{lab} {ARROWS[HIGHER_IS_BETTER[lab]]}", str(c.n),
                    str(c.diff.clusters), fmt_estimate(c.diff, DECIMALS[lab], signed=True),
                    fmt_p(c.p_value, c.note), fmt_p(c.p_holm), c.test]) + " |")
        lines.append("")
    note = _PAIRED_NOTE.replace("ODG-NoMaD (full)", _ref_name(reference))
    return "\n".join([f"{note}.", ""] + lines) if lines else ""


def _tex_p(text: str) -> str:
    return text.replace("<", "$<$").replace("*", "$^*$")


def paired_latex(df: pd.DataFrame, reference: str = S.REFERENCE) -> str:
    """The tables of :func:`paired_markdown` as booktabs ``table*`` (label ``tab:paired_<scope>``,
    ``tab:paired_<reference>_<scope>`` for another reference than ``odg_full``)."""
    out = []
    name = METHOD_LATEX.get(reference, latex_escape(reference))
    label = "" if reference == S.REFERENCE else f"{reference}_"
    for scope, sub in scopes(df).items():
        res = _paired(sub, reference)
        if not res:
            continue
        lines = [r"\begin{table*}[t]", r"\centering",
                 r"\caption{" + latex_escape(scope_title(scope, sub)) + ": " + name + r" minus each method "
                 r"over the same episodes; mean difference with 95\,\% bootstrap CI resampling clusters of matched "
                 r"pairs, two-sided $p$ of the named test (McNemar exact: binomial test on the discordant episode "
                 r"pairs; permutation: paired sign-flip test of the mean, exact up to $2^{13}$ patterns, else "
                 r"10{,}000; over layouts: whole clusters flipped; $^*$ nothing to test, $p=1$) and its Holm "
                 r"adjustment. " + tex(paired_over(sub, res, reference)) + r". $\Delta>0$ favours " + name + " "
                 r"for SR and SPL, $\Delta<0$ for Clo.\ and CR.}",
                 r"\label{tab:paired_" + label + scope + "}", r"\small", r"\setlength{\tabcolsep}{4pt}",
                 r"\begin{tabular}{l l r r c r r l}", r"\toprule",
                 r"vs & metric & pairs & clusters & $\Delta$ [95\,\% CI] & $p$ & $p_\mathrm{Holm}$ & test \\",
                 r"\midrule"]
        for i, (other, by) in enumerate(res.items()):
            if i:
                lines.append(r"\addlinespace")
            for j, lab in enumerate(labels_of(sub)):
                c = by[lab]
                row = METHOD_LATEX.get(other, latex_escape(other)) if j == 0 else ""
                lines.append(" & ".join([
                    row, f"{lab} {_TEX_ARROWS[HIGHER_IS_BETTER[lab]]}", str(c.n), str(c.diff.clusters),
                    fmt_estimate(c.diff, DECIMALS[lab], signed=True), _tex_p(fmt_p(c.p_value, c.note)),
                    _tex_p(fmt_p(c.p_holm)), tex(c.test)]) + r" \\")
        lines += [r"\bottomrule", r"\end{tabular}", r"\end{table*}", ""]
        out.append("\n".join(lines))
    return "\n".join(out)
