"""Determinism: the same resolved config and seed give a bit-identical trajectory and record
(timings aside), whatever the launcher, the worker count or the order the episodes run in."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import ROOT, run_cli, run_main

TIMING_KEYS = ("wall_time_s", "wall_total_s", "stage_ms", "scene_timings_s")
PATHS = (1, 2)
COMMON = ("episode.time_budget_s=1.0", "seed=3", "plot=false", "sweep_name=det")


def _cfg(conf_dir, ckpt, *overrides):
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose("config", overrides=[f"hydra.searchpath=[file://{conf_dir}]", "env=tiny",
                                            f"policy.checkpoint={ckpt}", *overrides])


def _strip(rec: dict) -> dict:
    out = {k: v for k, v in rec.items() if k not in TIMING_KEYS}
    out.pop("_dir", None)
    return out


def _assert_same(a: dict, b: dict, label: str = "") -> None:
    a, b = _strip(a), _strip(b)
    assert a.keys() == b.keys(), label
    for k in a:
        assert a[k] == b[k], f"{label}: field {k!r} differs"
    # bit-identical, not just equal after JSON rounding: the JSON text is the same too
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True), label


@pytest.fixture(scope="module")
def reference(tiny_conf_dir, tiny_checkpoint, tmp_path_factory):
    """PATHS run in order, in this process (as the basic launcher does): path -> (record, run dir)."""
    import run as run_module

    out = {}
    for p in PATHS:
        d = tmp_path_factory.mktemp(f"ref{p}")
        out[p] = (run_module.run(_cfg(tiny_conf_dir, tiny_checkpoint, f"path={p}", *COMMON), d), d)
    return out


def test_same_config_twice_is_bit_identical(reference, tiny_conf_dir, tiny_checkpoint, tmp_path):
    import run as run_module

    a, da_dir = reference[2]
    b = run_module.run(_cfg(tiny_conf_dir, tiny_checkpoint, "path=2", *COMMON), tmp_path)
    assert a["steps"] == 4 and len(a["trajectory"]) == 5
    _assert_same(a, b, "in-process rerun")
    da = json.loads((da_dir / "episode.json").read_text())
    db = json.loads((tmp_path / "episode.json").read_text())
    _assert_same(da, db, "records on disk")
    _assert_same(da, a, "record on disk vs returned")
    ma, mb = np.load(da_dir / "map.npz"), np.load(tmp_path / "map.npz")
    assert sorted(ma.files) == sorted(mb.files)
    for k in ma.files:
        np.testing.assert_array_equal(ma[k], mb[k])


def _sweep(run, conf_dir, ckpt, sweep, paths, *launcher):
    r = run(["run.py", "-m", f"hydra.searchpath=[file://{conf_dir}]", "env=tiny", f"policy.checkpoint={ckpt}",
                 *COMMON, f"hydra.sweep.dir={sweep}", "path=" + ",".join(map(str, paths)), *launcher])
    assert r.returncode == 0, r.stderr[-3000:]
    recs = {}
    for p in sweep.glob("*/episode.json"):
        rec = json.loads(p.read_text())
        recs[rec["path"]] = rec
    assert sorted(recs) == sorted(paths), (sorted(recs), r.stdout)
    return recs, r


def test_basic_launcher_reversed_order_gives_identical_records(reference, tiny_conf_dir, tiny_checkpoint, tmp_path):
    rev, r = _sweep(run_main, tiny_conf_dir, tiny_checkpoint, tmp_path / "rev", PATHS[::-1])
    assert r.stdout.index("path=2") < r.stdout.index("path=1")  # really ran in the other order
    for p in PATHS:
        _assert_same(reference[p][0], rev[p], f"path={p}: basic launcher, reversed order vs in-process")


@pytest.mark.cli
@pytest.mark.slow
def test_joblib_two_workers_gives_identical_records(reference, tiny_conf_dir, tiny_checkpoint, tmp_path):
    """Two joblib worker processes started by a fresh `python run.py -m`: the same records as this process's."""
    par, _ = _sweep(run_cli, tiny_conf_dir, tiny_checkpoint, tmp_path / "jl", PATHS, "hydra/launcher=joblib",
                    "hydra.launcher.n_jobs=2")
    for p in PATHS:
        _assert_same(reference[p][0], par[p], f"path={p}: joblib, 2 workers vs in-process")
