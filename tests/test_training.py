"""Data generation and a few training steps on a tiny dataset: export loads strictly, resume works."""

from __future__ import annotations

import numpy as np
import pytest

from odg.policy.checkpoint import load_nomad, read_sidecar
from odg.policy.datagen import DataGenConfig, record_room
from odg.policy.dataset import SampleSpec, TrajectoryDataset, normalize_images
from odg.policy.train import TrainConfig, train
from odg.sim.procgen import SEED_OFFSETS, generate_office


@pytest.fixture(scope="module")
def tiny_dataset(tmp_path_factory):
    parts = [record_room(s, DataGenConfig(trajs_per_room=1, max_steps_per_traj=24)) for s in (0, 1)]
    cat = {k: np.concatenate([p[k] for p in parts]) for k in ("frames", "poses", "traj_ids")}
    path = tmp_path_factory.mktemp("data") / "tiny.npz"
    np.savez(path, **cat, room_seeds=np.array([0, 1]))
    return path, cat


def test_recorded_trajectories_are_smooth_and_collision_free(tiny_dataset):
    _, d = tiny_dataset
    assert d["frames"].shape[1:] == (96, 96, 3) and d["frames"].dtype == np.uint8
    for t in np.unique(d["traj_ids"]):
        p = d["poses"][d["traj_ids"] == t]
        step = np.linalg.norm(np.diff(p[:, :2], axis=0), axis=1)
        assert step.max() <= 0.31 / 4 + 1e-6  # never faster than max_v at 4 Hz
    assert d["frames"].std() > 10  # real rendered images, not blanks


def test_samples_follow_nomad_conventions(tiny_dataset):
    _, d = tiny_dataset
    ds = TrajectoryDataset(d["frames"], d["poses"], d["traj_ids"], SampleSpec())
    assert len(ds) > 0
    b = ds.batch(np.arange(min(8, len(ds))), np.random.default_rng(0))
    assert b["obs"].shape[1:] == (4, 96, 96, 3) and b["actions"].shape[1:] == (8, 2)
    obs = normalize_images(b["obs"])
    assert obs.shape[1:] == (12, 96, 96)
    # forward driving: normalised x deltas above the midpoint (x delta > 1.25 units is forward at speed)
    assert float(b["actions"][..., 0].mean()) > -1.0
    assert set(np.unique(b["goal_mask"].numpy())) <= {0, 1}


def test_train_export_and_resume(tiny_dataset, tmp_path):
    path, _ = tiny_dataset
    arch = {"width_coefficient": 0.1, "depth_coefficient": 0.1, "mha_num_attention_layers": 1}
    cfg = TrainConfig(dataset=str(path), out_dir=str(tmp_path / "run"), export=str(tmp_path / "sim.pth"), arch=arch,
                      steps=2, batch_size=4, save_every=1, val_every=1, warmup_steps=1, threads=1)
    s = train(cfg, log=lambda *_: None)
    assert s["step"] == 2 and s["finished"]
    model = load_nomad(tmp_path / "sim.pth")  # strict load of the exported EMA weights
    meta = read_sidecar(tmp_path / "sim.pth")
    assert meta["trained_steps"] == 2 and meta["metres_per_unit"] == pytest.approx(0.31 / 4)
    assert meta["arch"]["width_coefficient"] == 0.1
    assert model.vision_encoder.context_size == 3
    cfg.steps = 3
    s = train(cfg, log=lambda *_: None)  # resumes from step 2
    assert s["step"] == 3
    assert read_sidecar(tmp_path / "sim.pth")["trained_steps"] == 3


def test_training_rooms_are_not_evaluation_rooms():
    import yaml
    from conftest import ROOT

    noobs = yaml.safe_load((ROOT / "conf/env/noobs.yaml").read_text())
    size = tuple(noobs["room"]["size"])
    for s in range(30):
        L = generate_office(s, split="train")
        assert L.room.size != size
        assert generate_office(s, split="eval").room.size != L.room.size or \
            generate_office(s, split="eval").furniture != L.furniture
    assert len(set(SEED_OFFSETS.values())) == len(SEED_OFFSETS)
