"""The shipped sim checkpoint: official format, strict load, sidecar, size, and a real episode."""

from __future__ import annotations

import pytest
import pytest
from conftest import ROOT, run_cli, run_main

from odg.config import policy_checkpoint
from odg.policy.checkpoint import load_nomad, load_state_dict_file, read_sidecar

CKPT = ROOT / "odg" / "assets" / "nomad_sim_v10.pth"  # the default policy=nomad_sim since the v10 swap
V1 = ROOT / "odg" / "assets" / "nomad_sim_v1.pth"  # the default before it, pinned as policy=nomad_sim_v1


@pytest.fixture(scope="module")
def candidates(tmp_path_factory):
    """The training history's candidates (not shipped), restored by runners/fetch_checkpoint.py
    from git history into a fresh $ODG_CHECKPOINTS (digests checked by the runner)."""
    import os
    import subprocess

    from conftest import load_runner

    fc = load_runner("fetch_checkpoint")
    if subprocess.run(["git", "-C", str(ROOT), "cat-file", "-e", f"{fc.COMMIT}^{{commit}}"]).returncode != 0:
        pytest.skip(f"this clone lacks commit {fc.COMMIT} (shallow?): the candidates cannot be restored")
    d = tmp_path_factory.mktemp("checkpoints")
    assert fc.main(["--all", "--dir", str(d)]) == 0
    old = os.environ.get("ODG_CHECKPOINTS")
    os.environ["ODG_CHECKPOINTS"] = str(d)
    yield d
    if old is None:
        os.environ.pop("ODG_CHECKPOINTS", None)
    else:
        os.environ["ODG_CHECKPOINTS"] = old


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
    r = run_main(["-m", "odg.policy.inspect", str(CKPT)])
    assert r.returncode == 0, r.stderr
    assert "param" in r.stdout.lower()
    # the numbers it reports are the checkpoint's own: 489 keys, 9,606,371 parameters today
    n_keys = len(load_state_dict_file(CKPT))
    n_params = sum(p.numel() for p in load_nomad(CKPT).parameters())
    assert f"OK (sidecar architecture), {n_keys} keys, {n_params:,} parameters" in r.stdout, r.stdout


@pytest.mark.cli
@pytest.mark.slow
def test_default_run_uses_the_shipped_policy(tmp_path):
    """`python run.py method=odg_full env=noobs` as a user types it (make run's command): a fresh
    interpreter, the default policy, exit 0, the episode line and its files."""
    r = run_cli(["run.py", "method=odg_full", "env=noobs", "episode.time_budget_s=1", f"hydra.run.dir={tmp_path}"])
    assert r.returncode == 0, r.stderr
    assert "[episode] odg_full noobs path=1 seed=0" in r.stdout
    assert (tmp_path / "episode.json").exists() and (tmp_path / "trajectory.png").exists()


@pytest.mark.slow
def test_shipped_policy_explores_without_touching_anything(tmp_path):
    """Behaviour, not format: unguided NoMaD (goal masked) with the shipped weights, 15 s in the
    paper's noobs office from path 1's start, seed 1. Measured with v10 (seeds 1, 2): 4.01 / 4.06 m
    of path in 15 s, ending 3.32 / 3.48 m from the start, never touching anything (contact 0 s);
    seed 0's route runs onto path 1's goal and stops there at 10.25 s (2.80 m), so it is not the
    seed tested. (v1, seeds 0-2: 4.65 m, 4.58-4.60 m away.) Random weights of the same
    architecture: 4.05 m of path but ends 0.43 m from the start, in contact 1.13 s (7.6 %).
    Thresholds: half the measured distance and straightness, contact under 5 % of the time."""
    import json

    import numpy as np

    r = run_main(["run.py", "method=nomad", "env=noobs", "path=1", "seed=1", "episode.time_budget_s=15", "plot=false",
                 f"hydra.run.dir={tmp_path}"])
    assert r.returncode == 0, r.stderr
    rec = json.loads((tmp_path / "episode.json").read_text())
    assert rec["config"]["policy"]["checkpoint"] == str(CKPT) and rec["method"] == "nomad"
    assert rec["steps"] == 60 and rec["sim_time_s"] == 15.0
    traj = np.asarray(rec["trajectory"])[:, :2]
    path_m = float(np.hypot(*np.diff(traj, axis=0).T).sum())
    away_m = float(np.hypot(*(traj[-1] - traj[0])))
    assert path_m >= 2.0, f"the policy drove only {path_m:.2f} m in 15 s (measured 4.01 m)"
    assert away_m >= 1.6 and away_m >= 0.5 * path_m, f"ended {away_m:.2f} m from the start after {path_m:.2f} m"
    assert rec["contact_time_s"] / rec["sim_time_s"] < 0.05, rec["contact_time_s"]


def _policy(name: str):
    """conf/policy/<name>.yaml as composed into the run config, and its checkpoint's sidecar."""
    from hydra import compose, initialize_config_dir

    import odg.config  # noqa: F401  (resolvers)

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        pol = compose("config", overrides=[f"policy={name}"]).policy
    assert pol.name == name
    return pol, read_sidecar(pol.checkpoint)


def test_named_policies_point_at_their_checkpoints(candidates):
    """The default policy=nomad_sim is v10's file; policy=nomad_sim_v1 stays pinned to the v1
    weights (the default before the swap, 4,000 eager steps); the v2 candidate loads strictly and
    is the DART-data, fast-recipe run its sidecar says."""
    default, _ = _policy("nomad_sim")
    v1, v1_meta = _policy("nomad_sim_v1")
    v2, meta = _policy("nomad_sim_v2")
    assert default.checkpoint == str(CKPT) and v1.checkpoint == str(V1)
    assert policy_checkpoint() == CKPT and policy_checkpoint("nomad_sim_v1") == V1  # the runners' default
    assert v1_meta["trained_steps"] == 4000 and v1_meta["arch"] == read_sidecar(CKPT)["arch"]
    load_nomad(v1.checkpoint)  # strict
    assert v2.checkpoint == str(candidates / "nomad_sim_v2.pth")
    assert meta["trained_steps"] == 3500 and meta["train_config"]["recipe"] == "fast"
    assert meta["train_config"]["dataset"].endswith("sim_dataset_v2.npz")
    load_nomad(v2.checkpoint)  # strict


def test_the_v4_candidate_is_the_alternative_label_run(candidates):
    """policy=nomad_sim_v4 loads strictly and is what its sidecar says: 8,000 steps on the v4
    labels (explore_alternatives, goal frames up to 40 steps), warm-started from v2's weights."""
    v4, meta = _policy("nomad_sim_v4")
    assert v4.checkpoint == str(candidates / "nomad_sim_v4.pth")
    tc = meta["train_config"]
    assert meta["trained_steps"] == 8000
    assert tc["explore_alternatives"] and tc["max_dist"] == 40 and tc["init_from"].endswith("nomad_sim_v2.pth")
    assert tc["dataset"].endswith("sim_dataset_v4.npz")
    load_nomad(v4.checkpoint)  # strict


def test_the_v5_candidate_is_the_goal_view_run(candidates):
    """policy=nomad_sim_v5 loads strictly and is what its sidecar says: 6,000 steps on the v5
    data (5 alternatives with goal views; half the goal-conditioned samples take one), from v4."""
    v5, meta = _policy("nomad_sim_v5")
    assert v5.checkpoint == str(candidates / "nomad_sim_v5.pth")
    tc = meta["train_config"]
    assert meta["trained_steps"] == 6000 and tc["goal_alternatives"] == 0.5 and tc["explore_alternatives"]
    assert tc["dataset"].endswith("sim_dataset_v5.npz") and tc["init_from"].endswith("nomad_sim_v4.pth")
    load_nomad(v5.checkpoint)  # strict


def test_the_v6_candidate_is_the_larger_goal_share_run(candidates):
    """policy=nomad_sim_v6 loads strictly and is what its sidecar says: 4,000 steps from v5's
    weights with 0.7 of the goal-conditioned samples on an alternative's goal view."""
    v6, meta = _policy("nomad_sim_v6")
    assert v6.checkpoint == str(candidates / "nomad_sim_v6.pth")
    tc = meta["train_config"]
    assert meta["trained_steps"] == 4000 and tc["goal_alternatives"] == 0.7 and tc["goal_mask_prob"] == 0.5
    assert tc["dataset"].endswith("sim_dataset_v5.npz") and tc["init_from"].endswith("nomad_sim_v5.pth")
    load_nomad(v6.checkpoint)  # strict


def test_the_v8_candidate_is_the_pose_pretrained_goal_encoder_run(candidates):
    """policy=nomad_sim_v8 loads strictly and is what its sidecar says: 2,500 steps with the goal
    encoder frozen, from v7 (itself from v5 with a goal-pose-pretrained goal encoder); its goal
    encoder differs from v5's (the pretraining changed it), and so does the rest (fine-tuned)."""
    v8, meta = _policy("nomad_sim_v8")
    assert v8.checkpoint == str(candidates / "nomad_sim_v8.pth")
    tc = meta["train_config"]
    assert meta["trained_steps"] == 2500 and tc["freeze_goal_encoder"] and tc["goal_alternatives"] == 0.5
    assert tc["dataset"].endswith("sim_dataset_v5.npz") and tc["init_from"].endswith("nomad_sim_v7.pth")
    assert len(meta["lineage"]) == 4 and "pretrain_goal" in meta["lineage"][1]
    load_nomad(v8.checkpoint)  # strict
    v8_sd, v5_sd = load_state_dict_file(v8.checkpoint), load_state_dict_file(candidates / "nomad_sim_v5.pth")
    goal = [k for k in v8_sd if k.startswith("vision_encoder.goal_encoder.")]
    assert goal and any(not (v8_sd[k] == v5_sd[k]).all() for k in goal)
    assert (v8_sd["vision_encoder.obs_encoder._conv_stem.weight"] != v5_sd["vision_encoder.obs_encoder._conv_stem.weight"]).any()


def test_the_v10_candidate_is_the_goal_pose_loss_run(candidates):
    """policy=nomad_sim_v10 loads strictly and is what its sidecar says: 2,500 steps from v8's
    export with the goal encoder trained under the goal-pose loss (not frozen); its goal encoder
    differs from v8's, and the sidecar keeps the held-out per-distance pose report."""
    v10, meta = _policy("nomad_sim_v10")
    assert v10.checkpoint == str(ROOT / "odg" / "assets" / "nomad_sim_v10.pth")
    tc = meta["train_config"]
    assert meta["trained_steps"] == 2500 and not tc["freeze_goal_encoder"] and tc["goal_pose_weight"] == 0.5
    assert tc["goal_pose_max_dist"] == 60 and tc["goal_alternatives"] == 0.5
    assert tc["dataset"].endswith("sim_dataset_v5.npz") and tc["init_from"].endswith("nomad_sim_v8.pth")
    assert [(r["steps_lo"], r["steps_hi"]) for r in meta["goal_pose_by_distance"]][:3] == [(0, 20), (20, 40), (40, 60)]
    load_nomad(v10.checkpoint)  # strict
    v10_sd, v8_sd = load_state_dict_file(v10.checkpoint), load_state_dict_file(candidates / "nomad_sim_v8.pth")
    goal = [k for k in v10_sd if k.startswith("vision_encoder.goal_encoder.")]
    assert goal and any(not (v10_sd[k] == v8_sd[k]).all() for k in goal)


def test_a_candidate_that_is_not_restored_fails_in_one_line_naming_the_command(tmp_path, monkeypatch):
    from odg.errors import CheckpointError

    monkeypatch.setenv("ODG_CHECKPOINTS", str(tmp_path))
    pol, meta = _policy("nomad_sim_v5")
    assert pol.checkpoint == str(tmp_path / "nomad_sim_v5.pth") and meta is None
    with pytest.raises(CheckpointError, match=r"fetch_checkpoint.py nomad_sim_v5\)$"):
        load_nomad(pol.checkpoint)


def test_only_the_tables_checkpoints_ship_in_the_package():
    """v10 (policy=nomad_sim) and v1 (policy=nomad_sim_v1) are what the current tables use."""
    shipped = sorted(p.name for p in (ROOT / "odg" / "assets").glob("*.pth"))
    assert shipped == ["nomad_sim_v1.pth", "nomad_sim_v10.pth"]
