"""Uncertainty of a sweep's results: cluster-bootstrap confidence intervals and paired tests.

Pure numpy / scipy / pandas on the results frame (:func:`odg.analysis.results.records_to_frame`,
``results.csv``: one row per episode with ``method, env, path, seed, success, closeness_m,
collided, spl, ...``).

Replicates are clusters (:func:`cluster_labels`), not episodes: a generated layout
(``procgen_12``) is one cluster holding all its paths and seeds; on a fixed hand-made env
(``noobs``, ``randobs``) the seeds are near-identical reruns, so each (env, path) scene is one
cluster; an episode whose obstacles were re-drawn (``obstacles_reseeded`` true) is its own.

- :func:`cluster_bootstrap`: mean over all episodes and its percentile-bootstrap CI resampling
  whole clusters with replacement (10,000 resamples, fixed rng seed). A short numpy resampler:
  ``scipy.stats.bootstrap`` cannot resample clusters. With one episode per cluster it is the
  plain episode bootstrap (:func:`bootstrap_ci`).
- :func:`paired_comparison`: a reference method (``odg_full``) against another over the *same
  episodes* (matched on :data:`MATCH_KEYS`): mean paired difference (reference minus other),
  its cluster-bootstrap CI (clusters of matched pairs resampled together) and a two-sided p from
  :mod:`odg.analysis.pvalues` on the episode pairs: McNemar's exact test for 0/1 metrics, the
  paired sign-flip permutation test of the mean for continuous ones. Where generated layouts
  hold several pairs each, the pairs of a layout are not independent and the question is
  whether the difference generalises over layouts, so the reported test is the permutation test
  over clusters instead (each cluster's summed difference flips sign as a whole).
- :func:`paired_comparisons`: all comparisons x metrics of a frame, Holm-adjusted over that family.
- :func:`env_family`: ``procgen_12`` -> ``procgen`` so per-env tables aggregate over layouts.

NaN values of a metric (SPL without a finite shortest path) are left out of that metric.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass

import numpy as np
import pandas as pd

from odg.analysis import pvalues as P
from odg.errors import OdgError

N_RESAMPLES = 10_000
RNG_SEED = 0
LEVEL = 0.95
#: (label, source column) of the metrics with CIs; decimals and direction as odg.analysis.tables
METRICS: tuple[tuple[str, str], ...] = (("SR", "success"), ("Clo.", "closeness_m"), ("CR", "collided"), ("SPL", "spl"))
#: beside :data:`METRICS` where a frame's records carry it (BARN courses, odg/eval/report.py::barn_fields)
SCORE_METRIC: tuple[str, str] = ("Score", "barn_score")
#: after CR where a frame's records have moving obstacles (odg/sim/movers.py): the share of runs touching one
MOVING_METRIC: tuple[str, str] = ("MCR", "moving_collided")
#: columns that identify one episode across methods (``env_seed`` only when present)
MATCH_KEYS: tuple[str, ...] = ("env", "env_seed", "path", "seed", "condition")
REFERENCE = "odg_full"
_FAMILY = re.compile(r"^(.*\D)_(\d+)$")
#: cluster kinds (prefix of a :func:`cluster_labels` label) -> (singular, plural) nouns
CLUSTER_NOUNS = {"layout": ("layout", "layouts"), "scene": ("(env, path) scene", "(env, path) scenes"),
                 "episode": ("reseeded episode", "reseeded episodes")}


@dataclass(frozen=True)
class Estimate:
    """Mean of ``n`` episodes with its ``level`` bootstrap CI [lo, hi] over ``clusters`` clusters
    (mean NaN when n = 0; lo, hi NaN when fewer than 2 clusters vary)."""

    mean: float
    lo: float
    hi: float
    n: int
    level: float = LEVEL
    clusters: int = 0


@dataclass(frozen=True)
class PairedComparison:
    """``reference`` minus ``other`` on ``metric`` over ``n`` matched episodes: the mean
    difference with its cluster-bootstrap CI, the two-sided ``p_value`` of ``test``, and its
    Holm adjustment ``p_holm`` over the family it was reported in (NaN until then)."""

    reference: str
    other: str
    metric: str
    diff: Estimate
    p_value: float
    test: str = ""
    note: str = ""
    p_holm: float = math.nan

    @property
    def n(self) -> int:
        return self.diff.n


def cluster_bootstrap(values, clusters=None, n_resamples: int = N_RESAMPLES, level: float = LEVEL,
                      seed: int = RNG_SEED) -> Estimate:
    """Mean of ``values`` (NaN dropped) and its percentile-bootstrap ``level`` CI over
    ``clusters`` (one label per value; None: every value its own cluster). Each of the
    ``n_resamples`` resamples draws the G clusters with replacement and takes the mean over all
    episodes of the drawn clusters; the CI is the (1-level)/2 and (1+level)/2 quantiles of those
    means. Constant values give [mean, mean]; a single varying cluster gives lo = hi = NaN.
    Deterministic (rng seeded with ``seed``)."""
    v = np.asarray(pd.to_numeric(pd.Series(values), errors="coerce"), dtype=np.float64)
    c = np.arange(len(v)) if clusters is None else np.asarray(clusters, dtype=object)
    if len(c) != len(v):
        raise ValueError("one cluster label per value")
    ok = np.isfinite(v)
    v, c = v[ok], c[ok]
    n = len(v)
    if n == 0:
        return Estimate(math.nan, math.nan, math.nan, 0, level, 0)
    codes, uniq = pd.factorize(pd.Series(c))
    sums, counts = np.bincount(codes, weights=v), np.bincount(codes)
    g, mean = len(uniq), float(v.mean())
    if np.all(v == v[0]):
        return Estimate(mean, mean, mean, n, level, g)
    if g < 2:
        return Estimate(mean, math.nan, math.nan, n, level, g)
    rng = np.random.default_rng(seed)
    means = np.empty(n_resamples)
    chunk = max(1, 2_000_000 // g)  # bound the index matrix to ~16 MB
    for a in range(0, n_resamples, chunk):
        b = min(n_resamples, a + chunk)
        idx = rng.integers(0, g, size=(b - a, g))
        means[a:b] = sums[idx].sum(axis=1) / counts[idx].sum(axis=1)
    lo, hi = np.quantile(means, [(1 - level) / 2, (1 + level) / 2])
    return Estimate(mean, float(min(lo, mean)), float(max(hi, mean)), n, level, g)


def bootstrap_ci(values, **kw) -> Estimate:
    """:func:`cluster_bootstrap` with every value its own cluster (the episode bootstrap)."""
    return cluster_bootstrap(values, None, **kw)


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


def _na_str(s: pd.Series) -> pd.Series:
    return s.astype(object).where(s.notna(), "<na>").astype(str)


def cluster_labels(df: pd.DataFrame) -> pd.Series:
    """The cluster (independent replicate) of each row, as ``"<kind>:<id>"`` strings:
    ``layout:procgen_12`` for a generated layout (an ``env_seed`` is set, or its env family holds
    several names, see :func:`with_families`), ``scene:noobs/2`` for the (env, path) of a fixed
    env, ``episode:...`` (the match keys) where ``obstacles_reseeded`` is true."""
    layout = (df["layout"] if "layout" in df.columns else df["env"]).astype(str)
    seed = df["env_seed"] if "env_seed" in df.columns else pd.Series(pd.NA, index=df.index, dtype="Int64")
    fam = layout.map(env_family)
    generated = (fam.map(layout.groupby(fam).nunique()) > 1) | seed.notna()
    lay = "layout:" + layout + np.where(seed.notna(), "#" + _na_str(seed), "")
    out = ("scene:" + layout + "/" + _na_str(df["path"])).where(~generated, lay)
    rs = df["obstacles_reseeded"].fillna(False).astype(bool) if "obstacles_reseeded" in df.columns else None
    if rs is not None and rs.any():
        ep = "episode:" + df[_match_keys(df)].apply(_na_str).agg("/".join, axis=1)
        out = out.where(~rs, ep)
    return out.astype(str)


def describe_clusters(labels) -> str:
    """``"30 layouts"``, ``"3 (env, path) scenes"``, ``"5 clusters (2 layouts, 3 (env, path) scenes)"``."""
    uniq = pd.unique(pd.Series(list(labels), dtype=object))
    kinds = pd.Series([str(u).split(":", 1)[0] for u in uniq]).value_counts()

    def one(kind, k):
        sing, plur = CLUSTER_NOUNS.get(kind, ("cluster", "clusters"))
        return f"{k} {sing if k == 1 else plur}"

    if len(kinds) == 1:
        return one(kinds.index[0], int(kinds.iloc[0]))
    return f"{len(uniq)} clusters (" + ", ".join(one(k, int(n)) for k, n in kinds.sort_index().items()) + ")"


def method_estimates(df: pd.DataFrame, **kw) -> dict[str, dict[str, Estimate]]:
    """``{method: {metric label: Estimate}}`` over all rows of ``df`` (paper method order),
    CIs over the clusters of :func:`cluster_labels`."""
    from odg.labels import ordered_methods

    cl = cluster_labels(df)
    out = {}
    for m in ordered_methods(df["method"].unique()):
        rows = df["method"] == m
        out[m] = {label: cluster_bootstrap(df.loc[rows, src], cl[rows].to_numpy(), **kw)
                  for label, src in metrics_of(df)}
    return out


def metrics_of(df: pd.DataFrame) -> tuple[tuple[str, str], ...]:
    """:data:`METRICS`, with :data:`MOVING_METRIC` after CR where ``df`` has episodes with moving
    obstacles, and :data:`SCORE_METRIC` last where it holds a BARN score (old records and other
    envs have neither: their tables are unchanged)."""
    out = METRICS
    col = MOVING_METRIC[1]
    if col in df.columns and pd.to_numeric(df[col], errors="coerce").notna().any():
        i = [m[0] for m in METRICS].index("CR") + 1
        out = METRICS[:i] + (MOVING_METRIC,) + METRICS[i:]
    col = SCORE_METRIC[1]
    if col in df.columns and pd.to_numeric(df[col], errors="coerce").notna().any():
        return out + (SCORE_METRIC,)
    return out


def _match_keys(df: pd.DataFrame) -> list[str]:
    """:data:`MATCH_KEYS` present in ``df``; a pooled frame (:func:`with_families`) matches on
    the original env name kept in ``layout``."""
    keys = [k for k in MATCH_KEYS if k in df.columns]
    return ["layout" if k == "env" and "layout" in df.columns else k for k in keys]


def paired_frame(df: pd.DataFrame, reference: str, other: str, column: str) -> pd.DataFrame:
    """Matched episodes of two methods: the match keys, ``ref`` / ``other`` values of ``column``
    and the reference episode's ``cluster`` (pairs with a NaN dropped). A duplicated episode key
    raises :class:`OdgError`."""
    keys = _match_keys(df)
    df = df.assign(cluster=cluster_labels(df))
    sides = []
    for m, name in ((reference, "ref"), (other, "other")):
        sub = df.loc[df["method"] == m, keys + [column] + (["cluster"] if name == "ref" else [])].copy()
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


def paired_test(pf: pd.DataFrame) -> P.TestResult:
    """The p-value of a :func:`paired_frame`: the permutation test over clusters when some
    generated layout holds several pairs, else McNemar exact (0/1 values) or the paired
    permutation test (continuous) on the episode pairs."""
    if pf.empty:
        return P.TestResult(math.nan, "none (no pairs)", "no pairs")
    d = pf["ref"] - pf["other"]
    sizes = pf["cluster"].value_counts()
    if (sizes[sizes.index.str.startswith("layout:")] > 1).any():
        sums = d.groupby(pf["cluster"].to_numpy(), sort=True).sum()
        return P.permutation_mean(sums.to_numpy(), over=describe_clusters(sums.index))
    if P.is_binary(pf["ref"]) and P.is_binary(pf["other"]):
        return P.mcnemar_exact(d)
    return P.permutation_mean(d)


def paired_comparison(df: pd.DataFrame, other: str, metric: str, reference: str = REFERENCE, **kw) -> PairedComparison:
    """``reference`` vs ``other`` on metric label ``metric`` (one of :data:`METRICS`); ``kw`` go
    to :func:`cluster_bootstrap`."""
    pf = paired_frame(df, reference, other, dict(METRICS + (MOVING_METRIC, SCORE_METRIC))[metric])
    d = (pf["ref"] - pf["other"]).to_numpy()
    t = paired_test(pf)
    return PairedComparison(reference, other, metric, cluster_bootstrap(d, pf["cluster"].to_numpy(), **kw),
                            t.p_value, t.test, t.note)


def paired_comparisons(df: pd.DataFrame, reference: str = REFERENCE, **kw) -> list[PairedComparison]:
    """:func:`paired_comparison` of ``reference`` against every other method, every metric
    (empty if ``reference`` is absent), with ``p_holm`` adjusted over this whole list (the
    family: all comparisons x metrics of ``df``)."""
    from odg.labels import ordered_methods

    if reference not in set(df["method"]):
        return []
    res = [paired_comparison(df, m, label, reference, **kw)
           for m in ordered_methods(df["method"].unique()) if m != reference for label, _ in metrics_of(df)]
    adj = P.holm([c.p_value for c in res])
    return [dataclasses.replace(c, p_holm=float(a)) for c, a in zip(res, adj)]


def min_cell_count(df: pd.DataFrame) -> int:
    """Fewest episodes in a (method, env family, path) cell: the paper tables' n once generated
    layouts are pooled (0 for an empty frame)."""
    if df.empty:
        return 0
    return int(with_families(df).groupby(["method", "env", "path"]).size().min())
