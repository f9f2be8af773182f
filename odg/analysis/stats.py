"""Uncertainty of a sweep's results: bootstrap confidence intervals and paired comparisons.

Pure numpy / scipy / pandas on the results frame (:func:`odg.analysis.results.records_to_frame`,
``results.csv``: one row per episode with ``method, env, path, seed, success, closeness_m,
collided, spl, ...``).

- :func:`bootstrap_ci`: mean and percentile-bootstrap CI (10,000 resamples, fixed rng seed).
- :func:`paired_comparison`: a reference method (``odg_full``) against another over the *same
  episodes* (matched on :data:`MATCH_KEYS`: env — whose name carries the layout seed, e.g.
  ``procgen_7`` —, the env seed if the frame has an ``env_seed`` column, path and episode seed):
  mean paired difference (reference minus other), its paired-bootstrap CI (episode pairs
  resampled together) and the two-sided Wilcoxon signed-rank p-value (scipy; zero differences
  dropped, ``zero_method="wilcox"``; when every difference is zero the test is undefined and the
  p-value is reported as 1.0 with ``note="all differences zero"``).
- :func:`env_family`: ``procgen_12`` -> ``procgen`` so per-env tables aggregate over layouts.

NaN values of a metric (SPL without a finite shortest path) are left out of that metric.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd

from odg.errors import OdgError

N_RESAMPLES = 10_000
RNG_SEED = 0
LEVEL = 0.95
#: (label, source column) of the metrics with CIs; decimals and direction as odg.analysis.tables
METRICS: tuple[tuple[str, str], ...] = (("SR", "success"), ("Clo.", "closeness_m"), ("CR", "collided"), ("SPL", "spl"))
#: columns that identify one episode across methods (``env_seed`` only when present)
MATCH_KEYS: tuple[str, ...] = ("env", "env_seed", "path", "seed", "condition")
REFERENCE = "odg_full"
_FAMILY = re.compile(r"^(.*\D)_(\d+)$")


@dataclass(frozen=True)
class Estimate:
    """Mean of ``n`` values with its ``level`` bootstrap CI [lo, hi] (NaN when n = 0)."""

    mean: float
    lo: float
    hi: float
    n: int
    level: float = LEVEL


@dataclass(frozen=True)
class PairedComparison:
    """``reference`` minus ``other`` on ``metric`` over ``n`` matched episodes: the mean
    difference with its paired-bootstrap CI, and the Wilcoxon signed-rank ``p_value``."""

    reference: str
    other: str
    metric: str
    diff: Estimate
    p_value: float
    note: str = ""

    @property
    def n(self) -> int:
        return self.diff.n


def _values(x) -> np.ndarray:
    v = np.asarray(pd.to_numeric(pd.Series(x), errors="coerce"), dtype=np.float64)
    return v[np.isfinite(v)]


def bootstrap_ci(values, n_resamples: int = N_RESAMPLES, level: float = LEVEL, seed: int = RNG_SEED) -> Estimate:
    """Mean of ``values`` (NaN dropped) and its percentile-bootstrap ``level`` CI: ``n_resamples``
    resamples with replacement of the n values, the CI is the (1-level)/2 and (1+level)/2
    quantiles of the resampled means. Deterministic (rng seeded with ``seed``)."""
    v = _values(values)
    n = len(v)
    if n == 0:
        return Estimate(math.nan, math.nan, math.nan, 0, level)
    mean = float(v.mean())
    if n == 1 or np.all(v == v[0]):
        return Estimate(mean, mean, mean, n, level)
    rng = np.random.default_rng(seed)
    means = np.empty(n_resamples)
    chunk = max(1, 2_000_000 // n)  # bound the index matrix to ~16 MB
    for a in range(0, n_resamples, chunk):
        b = min(n_resamples, a + chunk)
        means[a:b] = v[rng.integers(0, n, size=(b - a, n))].mean(axis=1)
    lo, hi = np.quantile(means, [(1 - level) / 2, (1 + level) / 2])
    return Estimate(mean, float(min(lo, mean)), float(max(hi, mean)), n, level)


def wilcoxon_p(diffs) -> tuple[float, str]:
    """Two-sided Wilcoxon signed-rank p-value of paired differences (NaN dropped, zeros dropped
    as ``zero_method="wilcox"``) and a note: ``(1.0, "all differences zero")`` when nothing is
    left to rank, ``(nan, "no pairs")`` for no pairs."""
    from scipy.stats import wilcoxon

    d = _values(diffs)
    if len(d) == 0:
        return math.nan, "no pairs"
    if np.all(d == 0):
        return 1.0, "all differences zero"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # small-n / ties notices
        res = wilcoxon(d, zero_method="wilcox", alternative="two-sided")
    p = float(res.pvalue)
    return (p if math.isfinite(p) else 1.0), ""


def env_family(env: str) -> str:
    """The env a layout belongs to: a trailing ``_<integer>`` (the layout seed of a generated
    env such as ``procgen_12``) removed; other names unchanged."""
    m = _FAMILY.match(str(env))
    return m.group(1) if m else str(env)


def with_families(df: pd.DataFrame) -> pd.DataFrame:
    """``df`` with ``env`` replaced by its :func:`env_family` where a family holds several env
    names (``procgen_0..29`` -> ``procgen``); a single ``office_2`` keeps its name. The original
    name is kept in ``layout``."""
    out = df.copy()
    out["layout"] = out["env"]
    fam = out["env"].map(env_family)
    counts = out.groupby(fam)["env"].nunique()
    multi = set(counts[counts > 1].index)
    out["env"] = [f if f in multi else e for e, f in zip(out["env"], fam)]
    return out


def method_estimates(df: pd.DataFrame, **kw) -> dict[str, dict[str, Estimate]]:
    """``{method: {metric label: Estimate}}`` over all rows of ``df`` (paper method order)."""
    from odg.analysis.results import ordered_methods

    return {m: {label: bootstrap_ci(df.loc[df["method"] == m, src], **kw) for label, src in METRICS}
            for m in ordered_methods(df["method"].unique())}


def _match_keys(df: pd.DataFrame) -> list[str]:
    """:data:`MATCH_KEYS` present in ``df``; a pooled frame (:func:`with_families`) matches on
    the original env name kept in ``layout``."""
    keys = [k for k in MATCH_KEYS if k in df.columns]
    return ["layout" if k == "env" and "layout" in df.columns else k for k in keys]


def paired_frame(df: pd.DataFrame, reference: str, other: str, column: str) -> pd.DataFrame:
    """Matched episodes of two methods: the match keys and ``ref`` / ``other`` values of
    ``column`` (pairs with a NaN dropped). A duplicated episode key raises :class:`OdgError`."""
    keys = _match_keys(df)
    sides = []
    for m, name in ((reference, "ref"), (other, "other")):
        sub = df.loc[df["method"] == m, keys + [column]].copy()
        for k in keys:  # NA (e.g. no env seed) must still match itself
            sub[k] = sub[k].astype(object).where(sub[k].notna(), "<na>")
        if sub.duplicated(keys).any():
            row = sub.loc[sub.duplicated(keys, keep=False), keys].iloc[0].to_dict()
            raise OdgError(f"method {m}: several episodes share {row}; the env name (or env_seed) "
                           "must tell layouts apart")
        sides.append(sub.rename(columns={column: name}))
    merged = sides[0].merge(sides[1], on=keys, how="inner")
    for c in ("ref", "other"):
        merged[c] = pd.to_numeric(merged[c], errors="coerce").astype(float)
    return merged[np.isfinite(merged["ref"]) & np.isfinite(merged["other"])].reset_index(drop=True)


def paired_comparison(df: pd.DataFrame, other: str, metric: str, reference: str = REFERENCE, **kw) -> PairedComparison:
    """``reference`` vs ``other`` on metric label ``metric`` (one of :data:`METRICS`)."""
    src = dict(METRICS)[metric]
    pf = paired_frame(df, reference, other, src)
    d = (pf["ref"] - pf["other"]).to_numpy()
    p, note = wilcoxon_p(d)
    return PairedComparison(reference, other, metric, bootstrap_ci(d, **kw), p, note)


def paired_comparisons(df: pd.DataFrame, reference: str = REFERENCE, **kw) -> list[PairedComparison]:
    """:func:`paired_comparison` of ``reference`` against every other method, every metric
    (empty if ``reference`` is absent)."""
    from odg.analysis.results import ordered_methods

    if reference not in set(df["method"]):
        return []
    return [paired_comparison(df, m, label, reference, **kw)
            for m in ordered_methods(df["method"].unique()) if m != reference for label, _ in METRICS]


def min_cell_count(df: pd.DataFrame) -> int:
    """Fewest episodes in a (method, env family, path) cell: the paper tables' n once generated
    layouts are pooled (0 for an empty frame)."""
    if df.empty:
        return 0
    return int(with_families(df).groupby(["method", "env", "path"]).size().min())
