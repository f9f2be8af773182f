"""The episode loop, run.py, records, resume and multirun on a tiny layout."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from conftest import ROOT, run_main

METHODS = ("nomad", "navidiffusor", "odg_noca", "odg_full")
RECORD_KEYS = {"method": str, "env": str, "path": int, "seed": int, "success": bool, "closeness_m": float,
               "collided": bool, "collisions": int, "spl": float, "path_length_m": float, "shortest_path_m": float,
               "steps": int, "sim_time_s": float, "wall_time_s": float, "trajectory": list, "planned_path": list,
               "breakpoints": list}


def _cfg(tiny_conf_dir, tiny_checkpoint, *overrides):
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose("config", overrides=[f"hydra.searchpath=[file://{tiny_conf_dir}]", "env=tiny",
                                            f"policy.checkpoint={tiny_checkpoint}", *overrides],
                       return_hydra_config=False)


@pytest.mark.parametrize("method", METHODS)
def test_short_episode_per_method(method, tiny_conf_dir, tiny_checkpoint, tmp_path):
    import run as run_module

    cfg = _cfg(tiny_conf_dir, tiny_checkpoint, f"method={method}", "episode.time_budget_s=1.5")
    rec = run_module.run(cfg, tmp_path)
    for k, t in RECORD_KEYS.items():
        assert isinstance(rec[k], t), (k, type(rec[k]))
    assert rec["method"] == method and rec["env"] == "tiny"
    assert rec["steps"] == 6 and len(rec["trajectory"]) == 7
    assert rec["sim_time_s"] == pytest.approx(1.5)
    on_disk = json.loads((tmp_path / "episode.json").read_text())
    assert on_disk["complete"] is True and on_disk["config_hash"] == rec["config_hash"]
    assert (tmp_path / "trajectory.png").stat().st_size > 1000
    assert (tmp_path / "map.npz").exists()
    assert rec["planned_path"][0] == pytest.approx([0.5, 1.4]) and rec["planned_path"][-1] == pytest.approx([2.5, 1.4])
    assert rec["shortest_path_m"] >= 2.0 - 1e-6


def test_same_seed_same_record_and_resume_skips(tiny_conf_dir, tiny_checkpoint, tmp_path):
    import run as run_module

    cfg = _cfg(tiny_conf_dir, tiny_checkpoint, "method=odg_full", "episode.time_budget_s=1.0", "seed=3")
    a = run_module.run(cfg, tmp_path / "a")
    b = run_module.run(cfg, tmp_path / "b")
    assert a["trajectory"] == b["trajectory"] and a["config_hash"] == b["config_hash"]
    assert a["provenance"] == b["provenance"]  # what made the record: same process, same block
    import torch

    assert a["provenance"]["packages"]["torch"] == torch.__version__
    assert a["provenance"]["torch_threads"] == torch.get_num_threads() >= 1
    mtime = (tmp_path / "a" / "episode.json").stat().st_mtime_ns
    again = run_module.run(cfg, tmp_path / "a")  # resume: complete record with the same hash
    assert (tmp_path / "a" / "episode.json").stat().st_mtime_ns == mtime
    assert again["trajectory"] == a["trajectory"]
    other = _cfg(tiny_conf_dir, tiny_checkpoint, "method=odg_full", "episode.time_budget_s=1.0", "seed=4")
    c = run_module.run(other, tmp_path / "a")  # another config in the same dir is recomputed
    assert c["seed"] == 4


def test_guidance_changes_the_executed_path(tiny_conf_dir, tiny_checkpoint, tmp_path):
    import run as run_module

    recs = {m: run_module.run(_cfg(tiny_conf_dir, tiny_checkpoint, f"method={m}", "episode.time_budget_s=1.0"),
                              tmp_path / m) for m in ("nomad", "odg_noca")}
    # same seed, same first noise: only the guidance differs
    assert not np.allclose(recs["nomad"]["trajectory"], recs["odg_noca"]["trajectory"])


def test_cli_single_run_and_multirun(tiny_multirun, tmp_path):
    import shutil

    common = tiny_multirun.common
    r = run_main(["run.py", *common, f"hydra.run.dir={tmp_path / 'single'}"])
    assert r.returncode == 0, r.stderr
    assert "[episode] odg_full tiny path=1 seed=0" in r.stdout
    r = tiny_multirun.result  # run.py -m ... method=nomad,odg_full hydra.sweep.dir=<its dir>
    assert r.returncode == 0, r.stderr
    sweep = tmp_path / "sweep"
    shutil.copytree(tiny_multirun.dir, sweep)  # the rerun writes: into a copy of the shared sweep
    recs = sorted(sweep.glob("*/episode.json"))
    assert len(recs) == 2
    names = sorted(p.parent.name for p in recs)
    assert names[0] != names[1] and "method=nomad" in names[0]
    assert (sweep / "results.csv").read_text().count("\n") == 3  # header + 2 episodes, written at sweep end
    r2 = run_main(["run.py", "-m", *common, "method=nomad,odg_full", f"hydra.sweep.dir={sweep}"])
    assert r2.returncode == 0 and r2.stdout.count("skipped") == 2


def test_unknown_method_is_one_line(tmp_path):
    r = run_main(["run.py", "method=bogus", f"hydra.run.dir={tmp_path}"])
    assert r.returncode != 0
    assert "Traceback" not in r.stderr
    assert "bogus" in r.stderr


def test_wandb_offline_run_logs_under_the_run_dir(tiny_conf_dir, tiny_checkpoint, tmp_path, monkeypatch):
    import run as run_module

    monkeypatch.setenv("WANDB_MODE", "offline")
    monkeypatch.setenv("WANDB_SILENT", "true")
    cfg = _cfg(tiny_conf_dir, tiny_checkpoint, "logger=wandb", "episode.time_budget_s=0.5")
    rec = run_module.run(cfg, tmp_path)
    assert rec["complete"]
    runs = list((tmp_path / "wandb").glob("offline-run-*"))
    assert len(runs) == 1, list(tmp_path.rglob("*"))[:20]
    assert not (ROOT / "wandb").exists() or not any((ROOT / "wandb").glob("offline-run-*" + runs[0].name[-8:]))


def test_wandb_disabled_logs_nothing(tiny_conf_dir, tiny_checkpoint, tmp_path, monkeypatch):
    import run as run_module

    monkeypatch.setenv("WANDB_MODE", "disabled")
    cfg = _cfg(tiny_conf_dir, tiny_checkpoint, "logger=wandb", "episode.time_budget_s=0.5")
    run_module.run(cfg, tmp_path)
    assert not (tmp_path / "wandb").exists()
