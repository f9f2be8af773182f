"""Cluster-bootstrap CIs, exact paired p-values (hand-computed), Holm, and the CI / paired tables."""

from __future__ import annotations

import importlib.util
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from odg.errors import OdgError
from odg.analysis import pvalues as PV
from odg.analysis import stats as S
from odg.analysis import tables_ci as TC
from odg.analysis.results import records_to_frame

ROOT = Path(__file__).resolve().parents[1]


def test_bootstrap_covers_mean_shrinks_and_is_deterministic():
    rng = np.random.default_rng(1)
    small, large = rng.normal(2.0, 1.0, 20), rng.normal(2.0, 1.0, 500)
    a, b = S.bootstrap_ci(small), S.bootstrap_ci(large)
    for e, v in ((a, small), (b, large)):
        assert e.lo < e.mean < e.hi and e.mean == pytest.approx(v.mean()) and e.n == len(v)
    assert (b.hi - b.lo) < 0.5 * (a.hi - a.lo)  # ~ 1/sqrt(n)
    assert b.lo < 2.0 < b.hi
    assert S.bootstrap_ci(small) == a  # fixed rng seed
    # roughly the normal-theory width for n = 500
    assert (b.hi - b.lo) == pytest.approx(2 * 1.96 * large.std() / math.sqrt(500), rel=0.15)


def test_bootstrap_edge_cases():
    assert math.isnan(S.bootstrap_ci([]).mean) and S.bootstrap_ci([]).n == 0
    assert S.bootstrap_ci([0.3]) == S.Estimate(0.3, 0.3, 0.3, 1, clusters=1)
    assert S.bootstrap_ci([1, 1, 1]).lo == 1.0
    e = S.bootstrap_ci([True, False, True, np.nan])  # booleans as 0/1, NaN dropped
    assert e.n == 3 and e.clusters == 3 and e.mean == pytest.approx(2 / 3) and 0 <= e.lo <= e.hi <= 1


def test_cluster_bootstrap_resamples_clusters_not_episodes():
    rng = np.random.default_rng(3)
    means = rng.normal(0.0, 1.0, 30)  # 30 layouts, each with 3 identical episodes
    v, cl = np.repeat(means, 3), np.repeat([f"layout:{k}" for k in range(30)], 3)
    by_cluster, by_episode = S.cluster_bootstrap(v, cl), S.bootstrap_ci(v)
    on_means = S.bootstrap_ci(means)  # same rng draws: equal-size clusters = bootstrap of their means
    assert (by_cluster.lo, by_cluster.hi) == pytest.approx((on_means.lo, on_means.hi))
    assert by_cluster.n == 90 and by_cluster.clusters == 30 and by_episode.clusters == 90
    assert (by_episode.hi - by_episode.lo) < 0.7 * (by_cluster.hi - by_cluster.lo)  # ~ 1/sqrt(3)
    assert S.cluster_bootstrap(v, cl) == by_cluster  # fixed rng seed
    one = S.cluster_bootstrap([0.1, 0.5, 0.9], ["a"] * 3)  # a single varying cluster: no interval
    assert one.mean == pytest.approx(0.5) and math.isnan(one.lo) and one.clusters == 1
    assert TC.fmt_estimate(one, 2) == "0.50 [n/a]"


def test_cluster_labels():
    df = pd.DataFrame({"method": "m", "env": ["procgen_3", "procgen_3", "procgen_4", "noobs", "noobs", "noobs"],
                       "path": [1, 2, 1, 1, 1, 2], "seed": [0, 0, 0, 0, 1, 0]})
    assert list(S.cluster_labels(df)) == ["layout:procgen_3", "layout:procgen_3", "layout:procgen_4",
                                          "scene:noobs/1", "scene:noobs/1", "scene:noobs/2"]
    fam = S.with_families(df)  # pooled frame: the layout column still tells layouts apart
    assert list(S.cluster_labels(fam)) == list(S.cluster_labels(df))
    seeded = df.assign(env="procgen", env_seed=pd.array([3, 3, 4, pd.NA, pd.NA, pd.NA], dtype="Int64"))
    assert list(S.cluster_labels(seeded))[:3] == ["layout:procgen#3", "layout:procgen#3", "layout:procgen#4"]
    lone = pd.DataFrame({"method": "m", "env": ["office_2"] * 2, "path": [1, 2], "seed": 0})
    assert list(S.cluster_labels(lone)) == ["scene:office_2/1", "scene:office_2/2"]  # a single hand-made env
    reseeded = df.assign(obstacles_reseeded=[False, False, False, True, True, False])
    assert S.cluster_labels(reseeded).nunique() == 5  # the two reseeded noobs/1 episodes split
    assert S.describe_clusters(["layout:a", "layout:b"]) == "2 layouts"
    assert S.describe_clusters(["scene:noobs/1"]) == "1 (env, path) scene"
    assert S.describe_clusters(["layout:a", "scene:x/1", "scene:x/2"]) == \
        "3 clusters (1 layout, 2 (env, path) scenes)"


def _frame(n_layouts=30, diff=0.5, noise=0.05, drop_one=True):
    """odg_full and nomad on the same procgen layouts x 3 paths; nomad closeness = full + diff."""
    rng = np.random.default_rng(0)
    rows = []
    for k in range(n_layouts):
        for path in (1, 2, 3):
            c = float(rng.uniform(0.1, 0.3))
            for m, clo, sr in (("odg_full", c, True), ("nomad", c + diff + float(rng.normal(0, noise)), False)):
                rows.append(dict(method=m, env=f"procgen_{k}", path=path, seed=0, success=sr, closeness_m=clo,
                                 collided=False, collisions=0, spl=0.9 if sr else 0.0, path_length_m=5.0,
                                 shortest_path_m=4.5, steps=80, sim_time_s=20.0, wall_time_s=5.0))
    rows = rows[::-1]  # order must not matter
    if drop_one:
        rows = rows[1:]  # one odg_full episode loses its nomad twin
    return records_to_frame(rows)


def test_paired_comparison_known_difference():
    df = _frame()
    c = S.paired_comparison(df, "nomad", "Clo.")
    assert c.n == 30 * 3 - 1  # the unmatched episode is left out
    assert c.diff.mean == pytest.approx(-0.5, abs=0.02) and c.diff.lo < -0.5 < c.diff.hi
    assert c.diff.clusters == 30 and c.diff.hi - c.diff.lo < 0.05
    # 3 pairs per generated layout: the test flips whole layouts; 2^30 patterns -> 10,000 random ones
    # 2 x the one-sided (0 + 1) / (10,000 + 1): the smallest p 10,000 random sign patterns can give
    assert c.test == "permutation over 30 layouts (10,000)" and c.p_value == pytest.approx(2 / 10_001)
    sr = S.paired_comparison(df, "nomad", "SR")
    assert sr.diff.mean == 1.0 and sr.p_value == pytest.approx(2 / 10_001)
    cr = S.paired_comparison(df, "nomad", "CR")
    assert cr.diff.mean == 0.0 and cr.p_value == 1.0 and cr.note == "all differences zero"
    allc = S.paired_comparisons(df)
    assert {(x.other, x.metric) for x in allc} == {("nomad", m) for m, _ in S.METRICS}
    assert [x.p_holm for x in allc] == pytest.approx(list(PV.holm([x.p_value for x in allc])))
    assert S.paired_comparisons(df[df.method != "odg_full"]) == []


# --- exact p-values, checked against hand computation -------------------------------------------

def test_mcnemar_exact_hand_computed():
    five = PV.mcnemar_exact([1] * 5)  # 5 of 5 discordant pairs one way: 2 * (1/2)^5
    assert five.p_value == pytest.approx(0.0625, abs=1e-12) and five.test == "McNemar exact (5/5 discordant)"
    assert PV.mcnemar_exact([-1] * 6).p_value == pytest.approx(0.03125, abs=1e-12)  # 0 of 6: 2 / 64
    seven = PV.mcnemar_exact([1] * 7 + [-1] * 3)  # 2 * (C(10,7)+C(10,8)+C(10,9)+C(10,10)) / 2^10 = 352/1024
    assert seven.p_value == pytest.approx(0.34375, abs=1e-12)
    assert 2 * sum(math.comb(10, k) for k in range(7, 11)) / 2 ** 10 == 0.34375
    ties = PV.mcnemar_exact([1] * 7 + [-1] * 3 + [0] * 50)  # concordant pairs carry no information
    assert ties.p_value == seven.p_value and ties.test == "McNemar exact (10/60 discordant)"
    assert PV.mcnemar_exact([0, 0, 0]) == PV.TestResult(1.0, "McNemar exact (0/3 discordant)", "no discordant pairs")
    assert math.isnan(PV.mcnemar_exact([]).p_value) and PV.mcnemar_exact([np.nan]).note == "no pairs"
    with pytest.raises(ValueError):
        PV.mcnemar_exact([0.5, 1.0])


def _enumerated_p(d) -> float:
    """Two-sided exact sign-flip p by brute force: share of the 2^n patterns with |sum| >= |observed|."""
    obs = abs(sum(d))
    sums = [abs(sum(s * x for s, x in zip(signs, d))) for signs in itertools.product((1, -1), repeat=len(d))]
    return sum(v >= obs - 1e-12 for v in sums) / len(sums)


def test_permutation_exact_hand_computed():
    r = PV.permutation_mean([1, 2, 3])  # sign patterns with |sum| >= 6: +++ and --- -> 2/8
    assert r.p_value == pytest.approx(0.25, abs=1e-12) and _enumerated_p([1, 2, 3]) == 0.25
    assert r.test == "permutation (exact)" and r.note == ""
    d = [0.5, -0.2, 1.0, 0.3, 0.8, 0.05]
    assert PV.permutation_mean(d).p_value == pytest.approx(_enumerated_p(d), abs=1e-12) == 6 / 64
    assert PV.permutation_mean(d + [0.0] * 20).p_value == PV.permutation_mean(d).p_value  # zeros dropped
    assert PV.permutation_mean([0.4]).p_value == 1.0  # +-d: both patterns as extreme
    assert PV.permutation_mean([0.0, 0.0]) == PV.TestResult(1.0, "permutation (exact)", "all differences zero")
    big = np.random.default_rng(0).normal(0.3, 1.0, 40)  # 2^40 patterns: 10,000 random, seeded
    r = PV.permutation_mean(big)
    assert r.test == "permutation (10,000)" and r.p_value >= 2 / 10_001 and PV.permutation_mean(big) == r
    assert PV.permutation_mean([1, 2, 3], over="3 layouts").test == "permutation over 3 layouts (exact)"


def test_holm_known_values():
    assert list(PV.holm([0.01, 0.04, 0.03])) == pytest.approx([0.03, 0.06, 0.06])
    out = PV.holm([0.01, np.nan, 0.04, 0.03])  # NaN (no pairs) is not part of the family
    assert math.isnan(out[1]) and list(out[[0, 2, 3]]) == pytest.approx([0.03, 0.06, 0.06])


def _noobs_pairs(full_cr, other_cr, method="odg_noca"):
    """odg_full and ``method`` on noobs, paths 1-3 x 10 seeds, collided flags as given (30 each)."""
    rows = []
    for m, cr in (("odg_full", full_cr), (method, other_cr)):
        for i, c in enumerate(cr):
            rows.append(dict(method=m, env="noobs", path=1 + i // 10, seed=i % 10, success=True, closeness_m=0.2,
                             collided=bool(c), collisions=int(c), spl=0.9, path_length_m=5.0,
                             shortest_path_m=4.5, steps=80, sim_time_s=20.0, wall_time_s=5.0))
    return records_to_frame(rows)


def test_binary_metric_uses_mcnemar_on_episode_pairs():
    """The README's 'selector lowers CR' case: 5 discordant pairs, all one way -> exact p = 0.0625."""
    other = [1] * 5 + [0] * 25
    df = _noobs_pairs([0] * 30, other)
    c = S.paired_comparison(df, "odg_noca", "CR")
    assert c.p_value == pytest.approx(0.0625) and c.test == "McNemar exact (5/30 discordant)"
    assert c.diff.mean == pytest.approx(-5 / 30) and c.diff.clusters == 3  # CI over 3 (env, path) scenes
    assert S.paired_comparison(df, "odg_noca", "SR").note == "no discordant pairs"
    assert S.paired_comparison(df, "odg_noca", "Clo.").note == "all differences zero"
    mixed = _noobs_pairs([0] * 27 + [1] * 3, [1] * 7 + [0] * 23)  # 7 vs 3 discordant
    assert S.paired_comparison(mixed, "odg_noca", "CR").p_value == pytest.approx(0.34375)
    tab = TC.paired_markdown(df)
    assert "| ODG-NoMaD w/o coll. avoid. | CR ↓ | 30 | 3 | -0.17 [" in tab
    assert "| 0.062 | 0.250 | McNemar exact (5/30 discordant) |" in tab  # Holm over 4 tests: 4 x 0.0625


def test_matching_uses_env_seed_and_rejects_ambiguous_keys():
    df = _frame(n_layouts=6, drop_one=False)
    df["env_seed"] = df["env"].str.split("_").str[1].astype(int)
    df["env"] = "procgen"  # same name: only env_seed tells layouts apart
    c = S.paired_comparison(df, "nomad", "Clo.")
    assert c.n == 18 and c.diff.mean == pytest.approx(-0.5, abs=0.05)
    with pytest.raises(OdgError, match="several episodes share"):
        S.paired_comparison(df.drop(columns="env_seed"), "nomad", "Clo.")


def test_env_families():
    assert S.env_family("procgen_12") == "procgen" and S.env_family("noobs") == "noobs"
    assert S.env_family("room2") == "room2"
    df = pd.DataFrame({"env": ["procgen_0", "procgen_1", "noobs", "office_2"], "method": ["a"] * 4,
                       "path": [1] * 4})
    assert list(S.with_families(df)["env"]) == ["procgen", "procgen", "noobs", "office_2"]
    assert S.min_cell_count(_frame(n_layouts=5, drop_one=False)) == 5


def test_ci_and_paired_tables_text():
    df = _frame()
    md = TC.ci_markdown(df)
    assert "| Method | n | clusters | SR ↑ | Clo. ↓ | CR ↓ | SPL ↑ |" in md
    assert "| ODG-NoMaD (full) | 90 | 30 | 1.00 [1.00, 1.00] |" in md and "| NoMaD (exploration) | 89 | 30 | 0.00" in md
    assert "all episodes (179 episodes, 30 layouts)" in md
    assert "CIs: 95 % percentile bootstrap over 30 layouts (89–90 episodes) per method." in md
    cl = S.cluster_labels(df)
    full = S.cluster_bootstrap(df.loc[df.method == "odg_full", "closeness_m"], cl[df.method == "odg_full"])
    assert TC.fmt_estimate(full, 3) in md and "[" in TC.fmt_estimate(full, 3)
    pmd = TC.paired_markdown(df)
    assert "| ODG-NoMaD (full) vs | metric | pairs | clusters | Δ [95 % CI] | p | p (Holm) | test |" in pmd
    assert ("| NoMaD (exploration) | SR ↑ | 89 | 30 | +1.00 [+1.00, +1.00] | <0.001 | <0.001 | "
            "permutation over 30 layouts (10,000) |") in pmd
    assert "| 1.000* | 1.000 | permutation over 30 layouts (exact) |" in pmd  # CR: all differences zero
    assert "Holm over the 4 tests of this table (1 comparison × 4 metrics)" in pmd
    tex = TC.ci_latex(df) + TC.paired_latex(df)
    for tok in (r"\label{tab:ci_all}", r"\label{tab:paired_all}", r"\toprule", r"\bottomrule", "$<$0.001",
                r"$p_\mathrm{Holm}$", "permutation over 30 layouts (10,000)", r"over 30 layouts (89--90 episodes)"):
        assert tok in tex
    assert "**" not in tex and "Δ" not in tex and "×" not in tex
    # several envs: one scope per env (procgen pooled) besides "all"
    two = pd.concat([df, df.assign(env="noobs", path=df["path"], seed=df["env"].str.split("_").str[1].astype(int))])
    assert list(TC.scopes(two)) == ["all", "noobs", "procgen"]


def _runner():
    spec = importlib.util.spec_from_file_location("tables_runner", ROOT / "runners" / "tables.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _write_sweep(d: Path, n_layouts: int) -> None:
    for r in _frame(n_layouts=n_layouts, drop_one=False).to_dict("records"):
        k = int(r["env"].split("_")[1])
        ep = d / f"env.seed={k},env=procgen,method={r['method']},path={r['path']},seed=0"
        ep.mkdir(parents=True)
        rec = {**r, "config": {"env": {"name": r["env"], "seed": k}}, "complete": True}
        (ep / "episode.json").write_text(json.dumps(rec, default=lambda o: None if o is pd.NA else o.item()))


def test_runner_ci_auto_and_flag(tmp_path, capsys):
    run = _runner().main
    big, small = tmp_path / "big", tmp_path / "small"
    _write_sweep(big, 5)
    _write_sweep(small, 2)
    assert run([str(big)]) == 0  # n = 5 per (method, procgen, path): CI tables by default
    assert (big / "table_ci.md").is_file() and (big / "table_paired.tex").is_file()
    assert (big / "table_procgen.md").is_file() and not (big / "table_procgen_0.md").exists()
    assert "n = 5 runs per path" in (big / "table_procgen.md").read_text()
    assert run([str(small)]) == 0 and not (small / "table_ci.md").exists()
    assert run([str(small), "--ci"]) == 0 and "[" in (small / "table_ci.md").read_text()
    assert run([str(big), "--no-ci", "--out", str(tmp_path / "o")]) == 0
    assert not (tmp_path / "o" / "table_ci.md").exists()
    capsys.readouterr()


def test_pairs_hold_the_sweep_condition_equal():
    """A sweep over a non-method knob (e.g. odometry noise) repeats (env, path, seed) once per
    level: episodes pair within the same condition (config minus the method-defining groups)."""
    base = dict(env="randobs", path=1, seed=0, collided=False, collisions=0, path_length_m=5.0,
                shortest_path_m=4.5, steps=80, sim_time_s=20.0, wall_time_s=5.0)
    rows = []
    for level, (clo_full, clo_nomad) in enumerate(((0.2, 4.0), (0.5, 4.0))):
        for m, clo in (("odg_full", clo_full), ("nomad", clo_nomad)):
            cfg = {"method": {"name": m}, "guidance": {"w": m}, "odometry_noise_level": level, "path": 1, "seed": 0}
            rows.append(dict(base, method=m, success=m == "odg_full", closeness_m=clo, spl=0.9, config=cfg))
    df = records_to_frame(rows, with_env_seed=True)
    assert df["condition"].nunique() == 2
    c = S.paired_comparison(df, "nomad", "Clo.")
    assert c.n == 2 and c.diff.mean == pytest.approx(((0.2 - 4.0) + (0.5 - 4.0)) / 2)


def test_methods_differing_in_every_method_group_still_pair():
    """The condition of an episode leaves out every group a method sets (guidance, selector,
    execution, memory, replanner): odg_plus and odg_noca on the same episode pair."""
    from odg.analysis.results import condition_of

    base = {"env": {"name": "randobs"}, "path": 1, "seed": 0, "episode": {"rate_hz": 4.0}}
    a = dict(base, method={"name": "odg_noca"}, guidance={"w": 1}, selector={"t": "none"},
             execution={"sample": "first"}, memory={}, replanner={"t": "none"})
    b = dict(base, method={"name": "odg_plus"}, guidance={"w": 2}, selector={"t": "graded"},
             execution={"sample": "aligned"}, memory={"memory_s": 10}, replanner={"t": "onboard"})
    assert condition_of({"config": a}) == condition_of({"config": b})
    c = dict(b, episode={"rate_hz": 2.0})  # a different episode rule is a different condition
    assert condition_of({"config": c}) != condition_of({"config": a})
    # the onboard BEV is the method's (odg_plus_geo centres its window); the overhead map is not
    a2 = dict(a, mapper={"overhead": {"resolution": 0.05}, "bev": {"extent": [3.0, 3.0, 0.5]}})
    b2 = dict(b, mapper={"overhead": {"resolution": 0.05}, "bev": {"extent": [3.0, 3.0, 3.0]}})
    assert condition_of({"config": a2}) == condition_of({"config": b2})
    b3 = dict(b2, mapper={"overhead": {"resolution": 0.1}, "bev": {"extent": [3.0, 3.0, 3.0]}})
    assert condition_of({"config": b3}) != condition_of({"config": a2})
    # one checkpoint run from two clones pairs; another checkpoint does not
    a4 = dict(a, policy={"checkpoint": "/work/clone_a/odg/assets/nomad_sim_v10.pth"})
    b4 = dict(b, policy={"checkpoint": "/home/u/odg/odg/assets/nomad_sim_v10.pth"})
    assert condition_of({"config": a4}) == condition_of({"config": b4})
    c4 = dict(b, policy={"checkpoint": "/home/u/odg/odg/assets/nomad_sim_v1.pth"})
    assert condition_of({"config": c4}) != condition_of({"config": a4})
    # a group added after the records, at its neutral default, is no condition; off it, it is
    a5 = dict(a, sensors={"_target_": "odg.sensors.Sensors"})
    assert condition_of({"config": a5}) == condition_of({"config": a})
    b5 = dict(a, sensors={"_target_": "odg.sensors.Sensors", "depth_noise": 0.01})
    assert condition_of({"config": b5}) != condition_of({"config": a})


def test_paired_tables_against_another_reference():
    """``reference=``: the other method minus odg_full, the same p-values, its own names and label."""
    df = _noobs_pairs([0] * 30, [1] * 5 + [0] * 25)
    ref = TC.paired_markdown(df)
    other = TC.paired_markdown(df, "odg_noca")
    assert "| ODG-NoMaD (full) | CR ↓ | 30 | 3 | +0.17 [" in other
    assert "| 0.062 | 0.250 | McNemar exact (5/30 discordant) |" in other and "| 0.062 | 0.250 |" in ref
    assert "| ODG-NoMaD w/o coll. avoid. vs | metric |" in other
    assert other.startswith("ODG-NoMaD w/o coll. avoid. minus the other method") and "ODG-NoMaD (full) minus" not in other
    tex = TC.paired_latex(df, "odg_noca")
    assert r"\label{tab:paired_odg_noca_all}" in tex and r"favours ODG-NoMaD w/o coll.\ avoid." in tex
    assert TC.paired_markdown(df, "mppi") == ""  # absent reference: nothing
