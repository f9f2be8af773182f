"""Faults: a sweep killed with SIGKILL part-way resumes without recomputing or corrupting any
finished episode; a half-written record is recomputed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from conftest import ROOT, run_main

SEEDS = (0, 1, 2, 3)


def _sweep_args(conf_dir, ckpt, sweep):
    return ["run.py", "-m", f"hydra.searchpath=[file://{conf_dir}]", "env=tiny", f"policy.checkpoint={ckpt}",
            "episode.time_budget_s=0.5", "plot=false", "sweep_name=kill", f"hydra.sweep.dir={sweep}",
            "seed=" + ",".join(map(str, SEEDS))]


def _records(sweep):
    return sorted(sweep.glob("*/episode.json"))


@pytest.mark.cli
@pytest.mark.slow
def test_sigkill_part_way_then_rerun_skips_finished(tiny_conf_dir, tiny_checkpoint, tmp_path):
    sweep = tmp_path / "sweep"
    env = dict(os.environ, WANDB_MODE="disabled", HYDRA_FULL_ERROR="0")
    proc = subprocess.Popen([sys.executable, *_sweep_args(tiny_conf_dir, tiny_checkpoint, sweep)], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not _records(sweep):
            assert proc.poll() is None, "the sweep ended before any record appeared"
            assert time.monotonic() < deadline, "no record within 120 s"
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL

    done = {p.parent.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in _records(sweep)}
    assert 1 <= len(done) < len(SEEDS), sorted(done)
    for name, (_, blob) in done.items():  # atomic: every record present is whole
        rec = json.loads(blob)
        assert rec["complete"] is True, name
    assert not (sweep / "results.csv").exists()  # only written at the sweep's end

    # a half-written record of an episode that had not finished (as a non-atomic writer would leave)
    last = next(iter(done)).replace("seed=" + next(iter(done)).rsplit("seed=", 1)[1], f"seed={SEEDS[-1]}")
    assert last not in done
    (sweep / last).mkdir(parents=True, exist_ok=True)
    full = next(iter(done.values()))[1]
    (sweep / last / "episode.json").write_bytes(full[: len(full) // 3])

    r = run_main(_sweep_args(tiny_conf_dir, tiny_checkpoint, sweep))  # the rerun: in this process
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stdout.count("(done before: skipped)") == len(done), r.stdout
    for name, (mtime, blob) in done.items():  # skipped, not recomputed
        p = sweep / name / "episode.json"
        assert p.stat().st_mtime_ns == mtime and p.read_bytes() == blob, name
    recs = [json.loads(p.read_text()) for p in _records(sweep)]
    assert len(recs) == len(SEEDS) and all(rec["complete"] is True for rec in recs)
    assert sorted(rec["seed"] for rec in recs) == list(SEEDS)
    lines = (sweep / "results.csv").read_text().strip().splitlines()
    assert len(lines) == 1 + len(SEEDS)
    header = lines[0].split(",")
    seed_col = header.index("seed")
    assert sorted(int(ln.split(",")[seed_col]) for ln in lines[1:]) == list(SEEDS)


def _cfg(conf_dir, ckpt, *overrides):
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose("config", overrides=[f"hydra.searchpath=[file://{conf_dir}]", "env=tiny",
                                            f"policy.checkpoint={ckpt}", *overrides])


@pytest.fixture(scope="module")
def finished_episode(tiny_conf_dir, tiny_checkpoint, tmp_path_factory):
    import run as run_module

    cfg = _cfg(tiny_conf_dir, tiny_checkpoint, "episode.time_budget_s=0.5", "plot=false", "sweep_name=x")
    d = tmp_path_factory.mktemp("finished")
    return cfg, run_module.run(cfg, d), d


@pytest.mark.parametrize("damage", ["truncated", "complete_missing", "complete_false"])
def test_half_written_record_is_recomputed(damage, finished_episode, tmp_path):
    import shutil

    import run as run_module
    from odg.config import config_hash
    from odg.eval.records import load_complete_record

    cfg, rec, src = finished_episode
    d = tmp_path / "ep"
    shutil.copytree(src, d)
    p = d / "episode.json"
    blob = p.read_text()
    bad = {
        "truncated": blob[: len(blob) // 2],
        "complete_missing": json.dumps({k: v for k, v in rec.items() if k != "complete"}),
        "complete_false": json.dumps({**rec, "complete": False}),
    }[damage]
    p.write_text(bad)
    assert load_complete_record(d, config_hash(cfg)) is None
    again = run_module.run(cfg, d)
    on_disk = json.loads(p.read_text())
    assert on_disk["complete"] is True and on_disk["config_hash"] == rec["config_hash"]
    assert again["trajectory"] == rec["trajectory"] == on_disk["trajectory"]
