"""The same sweep under two policies: per method, each metric before and after, and the paired
difference over the same episodes.

A checkpoint swap changes every row of a results table at once; whether a row changed beyond
run-to-run jitter is a paired question per method: the episodes of ``before`` and ``after`` match
on env, layout seed, path and episode seed (:data:`odg.analysis.stats.MATCH_KEYS` without
``condition``, whose hash may differ only because keys were added to the config between the two
runs; :func:`compare_policies` counts such pairs). The tests are :func:`odg.analysis.stats.paired_test`'s:
the permutation test over layouts on generated offices, McNemar exact (SR, CR) or the paired
permutation test (Clo., SPL) on the episode pairs of fixed scenes. Holm adjusts over every
method x metric of one comparison.
"""

from __future__ import annotations

import dataclasses
import math

import pandas as pd

from odg.analysis import pvalues as P
from odg.analysis.stats import METRICS, paired_frame, paired_test

_SIDES = ("after", "before")


@dataclasses.dataclass(frozen=True)
class PolicyDelta:
    """One method's metric under the two policies: means over its matched episodes, the mean
    paired difference ``after - before``, the two-sided ``p_value`` of ``test`` and its Holm
    adjustment over the comparison's family."""

    method: str
    metric: str
    n: int
    before: float
    after: float
    diff: float
    p_value: float
    test: str
    p_holm: float = math.nan


def compare_policies(before: pd.DataFrame, after: pd.DataFrame) -> tuple[list[PolicyDelta], int]:
    """Every method present in both frames (``records_to_frame(..., with_env_seed=True)``) x
    every metric of :data:`METRICS`; returns the deltas (Holm-adjusted) and how many matched
    episode pairs have a different ``condition`` hash (reported, not excluded)."""
    from odg.labels import ordered_methods

    methods = ordered_methods(sorted(set(before["method"]) & set(after["method"])))
    out, cond_diff = [], 0
    for m in methods:
        df = pd.concat([after[after["method"] == m].assign(method="after"),
                        before[before["method"] == m].assign(method="before")], ignore_index=True)
        if "condition" in df.columns:
            keys = [k for k in ("env", "env_seed", "path", "seed") if k in df.columns]
            a, b = (df[df["method"] == s].set_index(keys)["condition"] for s in _SIDES)
            common = a.index.intersection(b.index)
            cond_diff += int((a.loc[common] != b.loc[common]).sum())
            df = df.drop(columns="condition")
        for label, col in METRICS:
            pf = paired_frame(df, *_SIDES, col)
            t = paired_test(pf)
            out.append(PolicyDelta(m, label, len(pf), float(pf["other"].mean()) if len(pf) else math.nan,
                                   float(pf["ref"].mean()) if len(pf) else math.nan,
                                   float((pf["ref"] - pf["other"]).mean()) if len(pf) else math.nan,
                                   t.p_value, t.test))
    adj = P.holm([d.p_value for d in out])
    return [dataclasses.replace(d, p_holm=float(a)) for d, a in zip(out, adj)], cond_diff


def _fmt_p(p: float) -> str:
    return "—" if not math.isfinite(p) else ("<0.001" if p < 0.001 else f"{p:.3f}")


def deltas_markdown(deltas: list[PolicyDelta], labels: tuple[str, str] = ("before", "after")) -> str:
    """One row per method: each metric ``before → after`` and the paired Δ (raw p, Holm)."""
    from odg.labels import METHOD_TEXT

    b, a = labels
    dec = {"SR": 2, "Clo.": 3, "CR": 2, "SPL": 3}
    head = "| Method | n | " + " | ".join(f"{m} {b} → {a}, Δ (p, Holm)" for m, _ in METRICS) + " |"
    lines = [head, "|:---|---:|" + "---|" * len(METRICS)]
    by_method: dict[str, list[PolicyDelta]] = {}
    for d in deltas:
        by_method.setdefault(d.method, []).append(d)
    for m, ds in by_method.items():
        cells = []
        for d in ds:
            k = dec[d.metric]
            cells.append(f"{d.before:.{k}f} → {d.after:.{k}f}, {d.diff:+.{k}f} ({_fmt_p(d.p_value)}, {_fmt_p(d.p_holm)})")
        lines.append(f"| {METHOD_TEXT.get(m, m)} | {ds[0].n} | " + " | ".join(cells) + " |")
    tests = sorted({d.test.split(" (")[0] for d in deltas if d.test})
    return "\n".join(lines) + "\n\nΔ = " + a + " − " + b + " over the same episodes; tests: " + "; ".join(tests) + \
        f"; Holm over the {len(deltas)} tests of this table.\n"


@dataclasses.dataclass(frozen=True)
class ReplayAgreement:
    """How many paired episodes ran the same: ``identical`` of ``n`` have equal trajectories to
    :data:`REPLAY_TOL_M` at every step (same length); ``sr_flips`` / ``cr_flips`` changed success
    / collided. Two runs of one config, commit and machine give ``identical == n``; fewer means a
    numerics difference (library, CPU) or a code change that the closed loop amplified."""

    method: str
    n: int
    identical: int
    sr_flips: int
    cr_flips: int


#: 1 mm and 0.001 rad with a rounding margin: archives round poses to 3 decimals
REPLAY_TOL_M = 0.0011


def replay_agreement(before: list[dict], after: list[dict]) -> list[ReplayAgreement]:
    """Per method, the episodes of two record lists paired on (env, layout seed, path, seed)."""
    import numpy as np

    from odg.analysis.results import episode_key as key
    from odg.labels import ordered_methods

    a = {key(r): r for r in before}
    out = []
    for m in ordered_methods(sorted({k[0] for k in a} & {r["method"] for r in after})):
        pairs = [(a[key(r)], r) for r in after if r["method"] == m and key(r) in a]
        same = 0
        for x, y in pairs:
            tx, ty = np.asarray(x["trajectory"], float), np.asarray(y["trajectory"], float)
            same += bool(tx.shape == ty.shape and np.abs(tx - ty).max(initial=0.0) <= REPLAY_TOL_M)
        out.append(ReplayAgreement(m, len(pairs), same, sum(x["success"] != y["success"] for x, y in pairs),
                                   sum(x["collided"] != y["collided"] for x, y in pairs)))
    return out


def agreement_markdown(rows: list[ReplayAgreement], labels: tuple[str, str] = ("before", "after")) -> str:
    from odg.labels import METHOD_TEXT

    return (f"\nSame trajectory ({labels[0]} vs {labels[1]}, every step within 1 mm), per method: "
            + "; ".join(f"{METHOD_TEXT.get(r.method, r.method)} {r.identical}/{r.n} "
                        f"(SR changed in {r.sr_flips}, CR in {r.cr_flips})" for r in rows) + ".\n")
