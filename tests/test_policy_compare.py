"""Comparing one sweep under two policies (odg/analysis/policy_compare.py, runners/compare_policies.py)."""

from __future__ import annotations

import math

import pandas as pd
import pytest
from conftest import ROOT, run_main

from odg.analysis.policy_compare import compare_policies, deltas_markdown


def _frame(method, envs, success, collided, spl, env_seed=None):
    n = len(envs)
    return pd.DataFrame({"method": [method] * n, "env": envs, "env_seed": pd.array(env_seed or [pd.NA] * n, dtype="Int64"),
                         "path": pd.array([1] * n, dtype="Int64"), "seed": pd.array(range(n), dtype="Int64"),
                         "success": success, "closeness_m": [0.2] * n, "collided": collided, "spl": spl,
                         "condition": ["c"] * n})


def test_fixed_scene_pairs_use_mcnemar_and_holm():
    """10 reruns of one scene: every run fails before and succeeds after -> SR +1.00, McNemar exact
    p = 2 * 0.5**10; CR unchanged -> p 1; Holm over the 4 metrics."""
    envs = ["noobs"] * 10
    before = _frame("odg_full", envs, [False] * 10, [True] * 5 + [False] * 5, [0.0] * 10)
    after = _frame("odg_full", envs, [True] * 10, [True] * 5 + [False] * 5, [0.9] * 10)
    deltas, cond = compare_policies(before, after)
    by = {d.metric: d for d in deltas}
    assert cond == 0 and [d.method for d in deltas] == ["odg_full"] * 4
    assert (by["SR"].before, by["SR"].after, by["SR"].diff, by["SR"].n) == (0.0, 1.0, 1.0, 10)
    assert by["SR"].p_value == pytest.approx(2 * 0.5 ** 10) and by["SR"].test.startswith("McNemar")
    assert by["CR"].diff == 0 and by["CR"].p_value == 1.0
    assert by["SR"].p_holm == pytest.approx(min(1.0, 4 * 2 * 0.5 ** 10))  # smallest of 4 p-values
    md = deltas_markdown(deltas, ("v1", "v10"))
    assert "| ODG-NoMaD (full) | 10 | 0.00 → 1.00, +1.00 (0.002, 0.008)" in md and "Δ = v10 − v1" in md


def test_generated_layouts_are_the_unit():
    """Three paths per generated office: the pairs of an office are not independent, so the test is
    the permutation over offices (6 offices: 2**6 sign flips, smallest two-sided p = 2/64)."""
    envs = [f"procgen_{k}" for k in range(6) for _ in range(3)]
    seeds = [k for k in range(6) for _ in range(3)]
    before = _frame("nomad", envs, [False] * 18, [True] * 18, [0.0] * 18, seeds)
    after = _frame("nomad", envs, [True] * 18, [True] * 18, [0.5] * 18, seeds)
    before["path"] = after["path"] = pd.array([1, 2, 3] * 6, dtype="Int64")
    before["seed"] = after["seed"] = pd.array([0] * 18, dtype="Int64")
    by = {d.metric: d for d in compare_policies(before, after)[0]}
    assert by["SR"].n == 18 and "6 layouts" in by["SR"].test
    assert by["SR"].p_value == pytest.approx(2 / 64)
    assert math.isclose(by["SPL"].diff, 0.5)


def test_condition_mismatch_is_counted():
    before = _frame("odg_full", ["noobs"] * 3, [True] * 3, [False] * 3, [1.0] * 3)
    after = _frame("odg_full", ["noobs"] * 3, [True] * 3, [False] * 3, [1.0] * 3).assign(condition=["c", "d", "d"])
    assert compare_policies(before, after)[1] == 2


def test_runner_on_the_archived_paper_protocol(tmp_path):
    """v1's and v10's archived paper protocol (72 episodes each): NaviDiffusor's SPL is the mean of
    the two env tables' rows (v1 0.960 / 0.908, v10 0.649 / 0.700), 18 pairs."""
    out = tmp_path / "cmp.md"
    r = run_main(["runners/compare_policies.py", str(ROOT / "docs/results/archive/v1/paper/records.jsonl.gz"),
                 str(ROOT / "docs/results/paper/records.jsonl.gz"), "--labels", "v1", "v10", "--out", str(out)])
    assert r.returncode == 0, r.stderr
    row = next(line for line in out.read_text().splitlines() if line.startswith("| NaviDiffusor"))
    assert "| 18 |" in row and "0.934 → 0.675" in row
    assert "differ in a config key" not in out.read_text()  # only the policy differs between the two runs
    assert "Neither run recorded its provenance" in out.read_text()  # both archives predate the block
    r = run_main(["runners/compare_policies.py", str(ROOT / "docs/results/archive/v1/paper/records.jsonl.gz"),
                 str(ROOT / "docs/results/paper/records.jsonl.gz"), "--env-prefix", "noobs"])
    # the identical-trajectory counts are over the env prefix too: 3 paths x 3 seeds per method
    assert "NoMaD (exploration) 0/9 (SR changed in 4, CR in 5)" in r.stdout, r.stdout
    r = run_main(["runners/compare_policies.py", str(ROOT / "docs/results/archive/v1/paper/records.jsonl.gz"),
                 str(ROOT / "docs/results/paper/records.jsonl.gz"), "--env-prefix", "corridor"])
    assert r.returncode != 0 and r.stderr.strip().count("\n") == 0 and "no episode" in r.stderr


def _rec(method, seed, traj, success=True, collided=False, env="noobs"):
    return {"method": method, "env": env, "path": 1, "seed": seed, "trajectory": traj, "success": success,
            "collided": collided, "config": {"env": {"name": env}}}


def test_replay_agreement_counts_same_runs_and_flips():
    from odg.analysis.policy_compare import agreement_markdown, replay_agreement

    t = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.01]]
    before = [_rec("nomad", 0, t), _rec("nomad", 1, t), _rec("nomad", 2, t), _rec("odg_full", 0, t)]
    after = [_rec("nomad", 0, [[0.0, 0.0, 0.0], [0.1005, 0.0, 0.01]]),  # archive rounding: same run
             _rec("nomad", 1, [[0.0, 0.0, 0.0], [0.103, 0.0, 0.01]], success=False),  # 3 mm off, and failed
             _rec("nomad", 2, t + [[0.2, 0.0, 0.0]], collided=True),  # one step longer
             _rec("odg_full", 0, t), _rec("odg_full", 9, t)]  # seed 9 has no pair
    rows = {r.method: r for r in replay_agreement(before, after)}
    assert (rows["nomad"].n, rows["nomad"].identical, rows["nomad"].sr_flips, rows["nomad"].cr_flips) == (3, 1, 1, 1)
    assert (rows["odg_full"].n, rows["odg_full"].identical) == (1, 1)
    assert "NoMaD (exploration) 1/3 (SR changed in 1, CR in 1)" in agreement_markdown(list(rows.values()))


def test_an_archive_replays_itself():
    from odg.analysis.archive import load_archive
    from odg.analysis.policy_compare import replay_agreement

    recs = load_archive(ROOT / "docs/results/archive/v1/paper/records.jsonl.gz")
    rows = replay_agreement(recs, recs)
    assert sum(r.n for r in rows) == 72 and all(r.identical == r.n and r.sr_flips == r.cr_flips == 0 for r in rows)
