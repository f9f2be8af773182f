"""Goal-pose pretraining (odg.training.goal_pose): the relative pose's geometry, the batch's goals
on the own trajectory, R², and a pretraining run that changes the goal encoder only (or, frozen,
nothing), exports a strict-loading official state dict and resumes where it stopped."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from odg.policy.checkpoint import load_nomad, load_state_dict_file, read_sidecar, save_nomad
from odg.training.dataset import SampleSpec, TrajectoryDataset
from odg.training.goal_pose import (POSE_SCALE_M, GoalPretrainConfig, pose_batch, pose_targets, pretrain, r2_scores,
                                  relative_pose)
from odg.policy.nomad import build_nomad

ARCH = {"width_coefficient": 0.1, "depth_coefficient": 0.1, "mha_num_attention_layers": 1}


def test_relative_pose_is_the_goal_in_the_robot_frame():
    poses = np.array([[1.0, 2.0, math.pi / 2],    # at (1, 2) facing +y
                      [1.0, 3.0, math.pi / 2],    # 1 m ahead, same heading
                      [0.0, 2.0, -math.pi],       # 1 m to the robot's left (-x in the world), turned by +pi/2
                      [1.0, 2.0, -math.pi + 0.1]])  # same place; heading -pi+0.1 - pi/2 wraps
    rel = relative_pose(poses, np.zeros(3, int), np.array([1, 2, 3]))
    np.testing.assert_allclose(rel[0], [1.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(rel[1], [0.0, 1.0, math.pi / 2], atol=1e-12)
    np.testing.assert_allclose(rel[2, :2], [0.0, 0.0], atol=1e-12)
    assert rel[2, 2] == pytest.approx(math.pi / 2 + 0.1)  # -3pi/2 + 0.1, wrapped into (-pi, pi]
    t = pose_targets(rel)
    np.testing.assert_allclose(t[0], [1.0 / POSE_SCALE_M, 0.0, 1.0, 0.0], atol=1e-6)
    np.testing.assert_allclose(t[1], [0.0, 1.0 / POSE_SCALE_M, 0.0, 1.0], atol=1e-6)


def test_pose_batch_goals_lie_ahead_on_the_own_trajectory():
    n = 30
    traj = np.repeat([0, 1], n)
    s = np.arange(n, dtype=float)
    poses = np.concatenate([np.stack([0.1 * s, np.zeros(n), np.zeros(n)], 1),
                            np.stack([np.zeros(n), 5 + 0.1 * s, np.full(n, math.pi / 2)], 1)])
    frames = np.arange(2 * n, dtype=np.uint8)[:, None, None, None] * np.ones((1, 4, 4, 3), np.uint8)
    ds = TrajectoryDataset(frames, poses, traj, SampleSpec(pad_start=True))
    rows = np.arange(len(ds))
    b = pose_batch(ds, rows, np.random.default_rng(0), max_dist=5)
    t = ds.index[rows]
    g = b["goal"][:, 0, 0, 0].numpy().astype(int)  # frame value = its index
    assert (b["current"][:, 0, 0, 0].numpy() == t).all()
    assert ((g - t >= 0) & (g - t <= 5)).all() and (traj[g] == traj[t]).all()
    assert (g - t).max() == 5 and (g - t).min() == 0
    # straight-line trajectories: the goal lies dead ahead, 0.1 m per step, same heading
    np.testing.assert_allclose(b["rel"][:, 0], 0.1 * (g - t), atol=1e-9)
    np.testing.assert_allclose(b["rel"][:, 1:], 0.0, atol=1e-9)


def test_r2_scores():
    y = np.random.default_rng(0).normal(size=(50, 2))
    np.testing.assert_allclose(r2_scores(y, y), [1.0, 1.0])
    np.testing.assert_allclose(r2_scores(np.broadcast_to(y.mean(0), y.shape), y), [0.0, 0.0], atol=1e-12)


@pytest.fixture(scope="module")
def pose_setup(tmp_path_factory):
    """A dataset of 6 straight trajectories with textured frames, and an exported random NoMaD."""
    rng = np.random.default_rng(0)
    n, k = 24, 6
    frames = rng.integers(0, 255, (n * k, 96, 96, 3), dtype=np.uint8)
    s = np.arange(n, dtype=float)
    poses = np.concatenate([np.stack([0.07 * s + j, np.zeros(n), np.zeros(n)], 1) for j in range(k)])
    tmp = tmp_path_factory.mktemp("gp")
    np.savez(tmp / "d.npz", frames=frames, poses=poses.astype(np.float32), traj_ids=np.repeat(np.arange(k), n))
    torch.manual_seed(0)
    save_nomad(build_nomad(**ARCH), tmp / "init.pth", metadata={"train_config": {"arch": ARCH}, "trained_steps": 7},
               half=True)
    return tmp


def _cfg(tmp, name, **kw):
    return GoalPretrainConfig(dataset=str(tmp / "d.npz"), init_from=str(tmp / "init.pth"), out_dir=str(tmp / name),
                              export=str(tmp / f"{name}.pth"), steps=3, batch_size=4, warmup_steps=1, val_every=100,
                              val_batches=1, max_dist=5, threads=1, val_fraction=0.2, **kw)


def _goal_part(name: str) -> bool:
    return name.startswith(("vision_encoder.goal_encoder.", "vision_encoder.compress_goal_enc."))


def test_pretraining_changes_the_goal_encoder_only_and_exports_a_strict_checkpoint(pose_setup):
    s = pretrain(_cfg(pose_setup, "run"), log=lambda *_: None)
    assert s["finished"] and s["step"] == 3 and [h["step"] for h in s["history"]] == [0, 3]
    init = load_state_dict_file(pose_setup / "init.pth")
    out = load_state_dict_file(pose_setup / "run.pth")
    assert list(out) == list(build_nomad(**ARCH).state_dict())  # the official keys, nothing more
    changed = {k for k in init if not torch.equal(init[k], out[k])}
    assert changed and all(_goal_part(k) for k in changed)
    assert any(k.startswith("vision_encoder.goal_encoder.") for k in changed)
    load_nomad(pose_setup / "run.pth")  # strict
    meta = read_sidecar(pose_setup / "run.pth")
    assert meta["trained_steps"] == 7 and meta["goal_pose_pretrain"]["steps"] == 3


def test_frozen_encoder_is_a_linear_probe_that_exports_nothing(pose_setup):
    s = pretrain(_cfg(pose_setup, "probe", freeze_encoder=True), log=lambda *_: None)
    assert s["finished"] and not (pose_setup / "probe.pth").exists()
    st = torch.load(pose_setup / "probe" / "pretrain_state.pt", weights_only=False)
    init = load_state_dict_file(pose_setup / "init.pth")
    assert all(torch.equal(st["model"][k].to(init[k].dtype), init[k]) for k in init)


def test_pretraining_resumes_where_the_budget_stopped_it(pose_setup):
    a = pretrain(_cfg(pose_setup, "once"), log=lambda *_: None)
    for k in (1, 2):
        s = pretrain(_cfg(pose_setup, "resumed", max_minutes=1e-9), log=lambda *_: None)
        assert s["step"] == k and not s["finished"]
    b = pretrain(_cfg(pose_setup, "resumed"), log=lambda *_: None)
    assert b["finished"] and b["history"][-1] == a["history"][-1]
    x, y = (load_state_dict_file(pose_setup / f"{n}.pth") for n in ("once", "resumed"))
    assert all(torch.equal(x[k], y[k]) for k in x)


def test_runner_rejects_unknown_keys_and_missing_files_in_one_line(tmp_path):
    from conftest import run_main

    r = run_main(["runners/pretrain_goal.py", "stpes=3"])
    assert r.returncode != 0 and "unknown key(s) stpes" in r.stderr and "Traceback" not in r.stderr
    r = run_main(["runners/pretrain_goal.py", f"dataset={tmp_path / 'none.npz'}"])
    assert r.returncode != 0 and "none.npz not found" in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_distance_report_bins_goals_by_steps_ahead_and_a_rerun_re_measures_without_training(pose_setup):
    import json

    cfg = _cfg(pose_setup, "bins")
    a = pretrain(cfg, log=lambda *_: None)
    exported = (pose_setup / "bins.pth").stat().st_mtime_ns
    b = pretrain(cfg, log=lambda *_: None)  # the out_dir is finished: measure again, train and export nothing
    assert b["step"] == 3 and b["history"] == [] and json.dumps(b["by_distance"]) == json.dumps(a["by_distance"])
    assert (pose_setup / "bins.pth").stat().st_mtime_ns == exported
    bins = a["by_distance"]
    assert [(x["steps_lo"], x["steps_hi"]) for x in bins] == [(0, 20), (20, 40), (40, 60), (60, 80)]
    # straight trajectories of 24 steps, 0.07 m apart: d steps ahead lie 0.07 d away; none lie 40 ahead
    assert bins[0]["n"] > 0 and bins[0]["median_goal_dist_m"] <= 20 * 0.07 + 1e-6
    assert bins[1]["n"] == 0 or bins[1]["median_goal_dist_m"] >= 20 * 0.07 - 1e-6
    assert bins[2]["n"] == bins[3]["n"] == 0 and np.isnan(bins[2]["median_pos_err_m"])
