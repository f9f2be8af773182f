"""Exact p-values for paired differences, and Holm's adjustment for a family of them.

- :func:`mcnemar_exact`: binary outcomes (success, collided, any 0/1 column). McNemar's exact
  test = the exact two-sided binomial (sign) test, p = 0.5, on the discordant pairs (differences
  of +-1); concordant pairs (difference 0) carry no information and do not change p.
- :func:`permutation_mean`: continuous outcomes (closeness, SPL, path length, ...). Two-sided
  paired permutation test of the mean difference: the null distribution flips the sign of each
  difference (``scipy.stats.permutation_test``, ``permutation_type="samples"``). Zero differences
  are dropped first (their sign is irrelevant, p is unchanged), so scipy enumerates all
  2^n sign patterns exactly whenever 2^n <= ``n_resamples`` (10,000: n <= 13); otherwise
  10,000 random sign patterns from a fixed rng (seed 0): p = twice the smaller one-sided
  (k + 1) / (10,000 + 1), so never below 2 / 10,001.
- :func:`holm`: Holm step-down adjusted p-values (``statsmodels`` ``multipletests``).

Every result names the test that produced it (:attr:`TestResult.test`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

N_PERMUTATIONS = 10_000
RNG_SEED = 0
#: notes of a test that had nothing to test (p reported as 1.0)
UNINFORMATIVE = ("no discordant pairs", "all differences zero")


@dataclass(frozen=True)
class TestResult:
    """A two-sided p-value, the test that produced it, and a note (``""``, ``"no pairs"``, or one
    of :data:`UNINFORMATIVE` with p = 1.0)."""

    p_value: float
    test: str
    note: str = ""


def finite(x) -> np.ndarray:
    """``x`` as float64 with NaN / non-numeric entries dropped (booleans as 0/1)."""
    v = np.asarray(pd.to_numeric(pd.Series(x), errors="coerce"), dtype=np.float64)
    return v[np.isfinite(v)]


def is_binary(x) -> bool:
    """True when every finite value of ``x`` is 0 or 1 (and there is at least one)."""
    v = finite(x)
    return len(v) > 0 and bool(np.all((v == 0) | (v == 1)))


def mcnemar_exact(diffs) -> TestResult:
    """McNemar's exact test on paired binary differences ``ref - other`` in {-1, 0, 1}: the
    two-sided binomial test (``scipy.stats.binomtest``, p = 0.5) of the k positive among the
    d discordant pairs. ``test`` is ``"McNemar exact (d/n discordant)"``; no discordant pair
    gives p = 1.0 with ``note="no discordant pairs"``, no pair at all p = NaN."""
    from scipy.stats import binomtest

    d = finite(diffs)
    if not np.all(np.isin(d, (-1.0, 0.0, 1.0))):
        raise ValueError("McNemar's test needs differences of binary outcomes (-1, 0, 1)")
    pos, neg = int((d > 0).sum()), int((d < 0).sum())
    test = f"McNemar exact ({pos + neg}/{len(d)} discordant)"
    if len(d) == 0:
        return TestResult(math.nan, test, "no pairs")
    if pos + neg == 0:
        return TestResult(1.0, test, "no discordant pairs")
    return TestResult(float(binomtest(pos, pos + neg, 0.5).pvalue), test)


def _mean(x, axis=-1):
    return np.mean(x, axis=axis)


def permutation_mean(diffs, n_resamples: int = N_PERMUTATIONS, seed: int = RNG_SEED, over: str = "") -> TestResult:
    """Two-sided sign-flip permutation test of mean(``diffs``) = 0 (see the module docstring).
    ``test`` is ``"permutation (exact)"`` or ``"permutation (10,000)"``; ``over`` names the
    unit when the differences are per-cluster sums (``"permutation over 30 layouts (10,000)"``).
    All differences zero: p = 1.0, ``note="all differences zero"``; none: p = NaN."""
    from scipy.stats import permutation_test

    d = finite(diffs)
    unit = f" over {over}" if over else ""
    nz = d[d != 0]
    exact = 2.0 ** len(nz) <= n_resamples
    test = f"permutation{unit} ({'exact' if exact else f'{n_resamples:,}'})"
    if len(d) == 0:
        return TestResult(math.nan, test, "no pairs")
    if len(nz) == 0:
        return TestResult(1.0, f"permutation{unit} (exact)", "all differences zero")
    if len(nz) == 1:  # +-d: both patterns as extreme (scipy needs two observations)
        return TestResult(1.0, test)
    res = permutation_test((nz,), _mean, permutation_type="samples", vectorized=True,
                           n_resamples=n_resamples, alternative="two-sided", rng=np.random.default_rng(seed))
    return TestResult(float(min(1.0, res.pvalue)), test)


def holm(p_values) -> np.ndarray:
    """Holm-adjusted p-values of the family ``p_values`` (same order; NaN entries are not part of
    the family and stay NaN)."""
    from statsmodels.stats.multitest import multipletests

    p = np.asarray(p_values, dtype=np.float64)
    out = np.full(p.shape, math.nan)
    ok = np.isfinite(p)
    if ok.any():
        out[ok] = multipletests(p[ok], method="holm")[1]
    return out
