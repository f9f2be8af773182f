"""Bootstrap CIs, paired comparisons, Wilcoxon edge cases and the CI / paired tables."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from odg.errors import OdgError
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
    assert S.bootstrap_ci([0.3]) == S.Estimate(0.3, 0.3, 0.3, 1)
    assert S.bootstrap_ci([1, 1, 1]).lo == 1.0
    e = S.bootstrap_ci([True, False, True, np.nan])  # booleans as 0/1, NaN dropped
    assert e.n == 3 and e.mean == pytest.approx(2 / 3) and 0 <= e.lo <= e.hi <= 1


def test_wilcoxon_edge_cases():
    assert S.wilcoxon_p([0, 0, 0]) == (1.0, "all differences zero")
    p, note = S.wilcoxon_p([])
    assert math.isnan(p) and note == "no pairs"
    p, _ = S.wilcoxon_p([0.5, 0, 0, np.nan])  # one nonzero difference: nothing to conclude
    assert 0 < p <= 1
    p, note = S.wilcoxon_p(np.linspace(0.1, 1.0, 20))
    assert p < 0.001 and note == ""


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
    assert c.diff.hi - c.diff.lo < 0.05 and c.p_value < 1e-6
    sr = S.paired_comparison(df, "nomad", "SR")
    assert sr.diff.mean == 1.0 and sr.p_value < 1e-6
    cr = S.paired_comparison(df, "nomad", "CR")
    assert cr.diff.mean == 0.0 and cr.p_value == 1.0 and cr.note == "all differences zero"
    allc = S.paired_comparisons(df)
    assert {(x.other, x.metric) for x in allc} == {("nomad", m) for m, _ in S.METRICS}
    assert S.paired_comparisons(df[df.method != "odg_full"]) == []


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
    assert "| Method | n | SR ↑ | Clo. ↓ | CR ↓ | SPL ↑ |" in md
    assert "| ODG-NoMaD (full) | 90 | 1.00 [1.00, 1.00] |" in md and "| NoMaD (exploration) | 89 | 0.00" in md
    assert "all episodes (179 episodes, 30 layouts)" in md
    full = S.bootstrap_ci(df.loc[df.method == "odg_full", "closeness_m"])
    assert TC.fmt_estimate(full, 3) in md and "[" in TC.fmt_estimate(full, 3)
    pmd = TC.paired_markdown(df)
    assert "| NoMaD (exploration) | 89 | +1.00 [+1.00, +1.00] | <0.001 |" in pmd
    assert "1.000*" in pmd  # CR: all differences zero
    tex = TC.ci_latex(df) + TC.paired_latex(df)
    for tok in (r"\label{tab:ci_all}", r"\label{tab:paired_all}", r"\toprule", r"\bottomrule", "$<$0.001"):
        assert tok in tex
    assert "**" not in tex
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
