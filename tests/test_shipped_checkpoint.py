"""The shipped sim checkpoint: official format, strict load, sidecar, size, and a real episode."""

from __future__ import annotations

from conftest import ROOT, run_cli

from odg.policy.checkpoint import load_nomad, load_state_dict_file, read_sidecar

CKPT = ROOT / "odg" / "assets" / "nomad_sim.pth"


def test_shipped_checkpoint_loads_strictly_and_is_small():
    assert CKPT.stat().st_size <= 25 * 2**20
    sd = load_state_dict_file(CKPT)
    assert next(iter(sd)) == "vision_encoder.obs_encoder._conv_stem.weight"
    assert list(sd)[-1] == "dist_pred_net.network.4.bias"
    model = load_nomad(CKPT)
    meta = read_sidecar(CKPT)
    assert meta["arch"]["width_coefficient"] == 0.35 and meta["trained_steps"] >= 1000
    assert meta["metres_per_unit"] == 0.31 / 4
    assert not model.training


def test_inspect_reports_the_shipped_checkpoint():
    r = run_cli(["-m", "odg.policy.inspect", str(CKPT)])
    assert r.returncode == 0, r.stderr
    assert "param" in r.stdout.lower()


def test_default_run_uses_the_shipped_policy(tmp_path):
    r = run_cli(["run.py", "method=odg_full", "env=noobs", "episode.time_budget_s=1", f"hydra.run.dir={tmp_path}"])
    assert r.returncode == 0, r.stderr
    assert "[episode] odg_full noobs path=1 seed=0" in r.stdout
    assert (tmp_path / "episode.json").exists() and (tmp_path / "trajectory.png").exists()
