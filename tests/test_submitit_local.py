"""The cluster path: a 2-episode sweep through ``hydra/launcher=submitit_local`` (the submitit
launcher that ``hydra/launcher=submitit_slurm`` uses, with local processes instead of Slurm jobs)
runs, writes both records and results.csv, and gives the same records as an in-process run.

Tiny env (tests/conftest.py), tiny random-weight checkpoint, 1 s budget: ~25 s measured."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from conftest import ROOT, run_cli

COMMON = ("episode.time_budget_s=1.0", "seed=3", "plot=false", "sweep_name=submitit")
METRICS = ("success", "closeness_m", "collided", "collisions", "spl", "path_length_m", "shortest_path_m",
           "steps", "sim_time_s", "trajectory", "odometry", "config", "config_hash")
TIMING_KEYS = ("wall_time_s", "wall_total_s", "stage_ms", "scene_timings_s", "_dir")


@pytest.mark.cli
@pytest.mark.slow
def test_submitit_local_sweep_runs_both_episodes(tiny_conf_dir, tiny_checkpoint, tmp_path):
    sweep = tmp_path / "sweep"
    r = run_cli(["run.py", "-m", f"hydra.searchpath=[file://{tiny_conf_dir}]", "env=tiny",
                 f"policy.checkpoint={tiny_checkpoint}", *COMMON, f"hydra.sweep.dir={sweep}", "path=1,2",
                 "hydra/launcher=submitit_local", "hydra.launcher.timeout_min=5"], timeout=240)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "[sweep] 2 episode records" in r.stdout

    recs = {}
    for p in sorted(sweep.glob("*/episode.json")):
        rec = json.loads(p.read_text())
        recs[rec["path"]] = (rec, p.parent)
    assert sorted(recs) == [1, 2], r.stdout
    for path, (rec, d) in recs.items():
        assert rec["complete"] is True and rec["method"] == "odg_full" and rec["env"] == "tiny"
        assert rec["seed"] == 3 and f"path={path}" in d.name
        missing = [k for k in METRICS if k not in rec]
        assert not missing, missing
        assert rec["steps"] == 4 and rec["sim_time_s"] == 1.0 and len(rec["trajectory"]) == 5
        assert isinstance(rec["success"], bool) and isinstance(rec["collided"], bool)
        assert 0.0 <= rec["spl"] <= 1.0 and rec["closeness_m"] > 0 and rec["shortest_path_m"] > 1.0
        assert (d / "map.npz").is_file()

    # each episode really ran as a submitit job (its own process, its own log)
    logs = sorted(sweep.glob(".submitit/*/*_log.out"))
    assert len(logs) == 2
    ran = sorted(line.split()[3] for f in logs for line in f.read_text().splitlines()
                 if line.startswith("[episode] odg_full tiny"))
    assert ran == ["path=1", "path=2"]
    assert len(list(sweep.glob(".submitit/*/*_result.pkl"))) == 2

    df = pd.read_csv(sweep / "results.csv")
    assert len(df) == 2 and df.path.tolist() == [1, 2]
    assert list(df.columns[:4]) == ["method", "env", "path", "seed"]
    for _, row in df.iterrows():
        rec = recs[int(row.path)][0]
        assert row.closeness_m == rec["closeness_m"] and row.spl == rec["spl"] and row.steps == rec["steps"]

    # the same science as an in-process run of the same config (timings aside), bit for bit
    import run as run_module
    from hydra import compose, initialize_config_dir

    rec, _ = recs[2]
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=[f"hydra.searchpath=[file://{tiny_conf_dir}]", "env=tiny",
                                           f"policy.checkpoint={tiny_checkpoint}", "path=2", *COMMON])
    ref = run_module.run(cfg, tmp_path / "ref")
    strip = lambda x: {k: v for k, v in x.items() if k not in TIMING_KEYS}  # noqa: E731
    assert json.dumps(strip(ref), sort_keys=True) == json.dumps(strip(rec), sort_keys=True)
