"""Data generation and training on a tiny dataset: the data keeps its clearance, samples are the
true future motion, the loss falls, export loads strictly, and resuming equals training in one go."""

from __future__ import annotations

import shutil

import numpy as np
import pandas as pd
import pytest
import torch

from odg.policy.actions import to_positions
from odg.policy.checkpoint import load_nomad, read_sidecar
from odg.training.datagen import DataGenConfig, record_room
from odg.training.dataset import SampleSpec, TrajectoryDataset, normalize_images
from odg.training.train import TrainConfig, train
from odg.sim.procgen import SEED_OFFSETS, generate_office
from odg.sim.world import RobotSpec

ARCH = {"width_coefficient": 0.1, "depth_coefficient": 0.1, "mha_num_attention_layers": 1}
QUIET = dict(log=lambda *_: None)


@pytest.fixture(scope="module")
def tiny_dataset(tmp_path_factory):
    parts = [record_room(s, DataGenConfig(trajs_per_room=1, max_steps_per_traj=24)) for s in (0, 1)]
    cat = {k: np.concatenate([p[k] for p in parts]) for k in ("frames", "poses", "traj_ids")}
    path = tmp_path_factory.mktemp("data") / "tiny.npz"
    np.savez(path, **cat, room_seeds=np.array([0, 1]))
    return path, cat


def true_clearance(layout, xy: np.ndarray) -> np.ndarray:
    """Distance (m) of each point to the nearest wall or furniture footprint of the TRUE scene
    (exact polygons, not the raster the generator checks against); negative inside a footprint."""
    from shapely.geometry import Point, Polygon

    W, D = layout.room.size
    polys = [Polygon(o.footprint()) for o in layout.furniture]
    out = []
    for x, y in xy:
        p = Point(float(x), float(y))
        d = min(x, y, W - x, D - y)  # walls: the room's inner faces
        for q in polys:
            d = min(d, -q.exterior.distance(p) if q.contains(p) else q.distance(p))
        out.append(d)
    return np.array(out)


def traj_starts(traj_ids: np.ndarray) -> np.ndarray:
    return np.r_[0, np.flatnonzero(np.diff(traj_ids)) + 1]


def test_recorded_trajectories_are_smooth_and_collision_free(tiny_dataset):
    _, d = tiny_dataset
    assert d["frames"].shape[1:] == (96, 96, 3) and d["frames"].dtype == np.uint8
    for t in np.unique(d["traj_ids"]):
        p = d["poses"][d["traj_ids"] == t]
        step = np.linalg.norm(np.diff(p[:, :2], axis=0), axis=1)
        assert step.max() <= 0.31 / 4 + 1e-6  # never faster than max_v at 4 Hz
    assert d["frames"].std() > 10  # real rendered images, not blanks
    for s in (0, 1):  # the rendered data too keeps the clearance (see the next test)
        sel = d["traj_ids"] // 100 == s
        assert true_clearance(generate_office(s, split="train"), d["poses"][sel, :2]).min() >= 0.19


def test_generator_keeps_its_clearance_on_the_true_scene(monkeypatch):
    """Long trajectories in 8 rooms (rendering stubbed out, the driving is unchanged): every
    recorded pose keeps the robot (radius 0.17) at least robot.radius + 0.02 = 0.19 m from any
    wall or furniture of the true geometry (datagen ends a trajectory below that on its raster),
    and every trajectory starts at least ``clearance`` (0.3 m, less half a 5 cm cell) from it.
    Measured over 30 rooms x 2 x 240 steps: min 0.230 m over all poses, 0.305 m at the starts."""
    import odg.training.datagen as dg

    class _Frame:
        rgb = np.zeros((4, 4, 3), np.uint8)

    monkeypatch.setattr(dg.World, "onboard_frame", lambda self: _Frame())
    monkeypatch.setattr(dg, "resize_frame", lambda rgb: np.zeros((96, 96, 3), np.uint8))
    cfg = DataGenConfig(trajs_per_room=2, max_steps_per_traj=240)
    radius = RobotSpec().radius
    n_poses = 0
    for s in range(8):
        d = dg.record_room(s, cfg)
        layout = generate_office(s, split="train")
        clear = true_clearance(layout, d["poses"][:, :2])
        assert len(np.unique(d["traj_ids"])) == 2, f"room {s}: a trajectory is missing"
        assert clear.min() >= radius + 0.02, f"room {s}: a pose {clear.min():.3f} m from an obstacle"
        assert clear[traj_starts(d["traj_ids"])].min() >= cfg.clearance - 0.025, f"room {s}: start too close"
        n_poses += len(clear)
    assert n_poses > 8 * 2 * 150  # the trajectories really drove (3,761 of 3,840 steps measured)


def test_samples_follow_nomad_conventions(tiny_dataset):
    _, d = tiny_dataset
    spec = SampleSpec()
    ds = TrajectoryDataset(d["frames"], d["poses"], d["traj_ids"], spec)
    # each trajectory of 24 steps gives 24 - context 3 - horizon 8 = 13 samples
    assert len(ds) == 2 * (24 - spec.context_size - spec.horizon)
    rows = np.arange(len(ds))
    b = ds.batch(rows, np.random.default_rng(0))
    assert b["obs"].shape[1:] == (4, 96, 96, 3) and b["actions"].shape[1:] == (8, 2)
    obs = normalize_images(b["obs"])
    assert obs.shape[1:] == (12, 96, 96)
    # the context frames are the frames t-3..t and the goal is the frame `distance` steps ahead
    t = ds.index[rows]
    assert torch.equal(b["obs"][:, -1], torch.from_numpy(d["frames"][t]))
    assert torch.equal(b["obs"][:, 0], torch.from_numpy(d["frames"][t - 3]))
    pos = b["action_mask"].numpy() > 0
    goal_idx = t[pos] + b["distance"].numpy()[pos].astype(int)
    assert torch.equal(b["goal"][pos], torch.from_numpy(d["frames"][goal_idx]))
    # actions are the true next 8 positions in the robot frame at t (Eq. 3/4 back to metres)
    p = d["poses"].astype(np.float64)
    fut = p[t[:, None] + np.arange(1, 9)]
    dx, dy = fut[..., 0] - p[t, 0:1], fut[..., 1] - p[t, 1:2]
    c, s = np.cos(p[t, 2:3]), np.sin(p[t, 2:3])
    want = np.stack([c * dx + s * dy, -s * dx + c * dy], -1)
    got = to_positions(b["actions"].numpy().astype(np.float64)) * spec.metres_per_unit
    np.testing.assert_allclose(got, want, atol=1e-5)
    # forward driving: the mean per-step x delta is a clear fraction of max_v / rate (= 1 unit);
    # measured 0.84 units forward and -0.04 sideways here; a sign or frame error gives <= 0
    deltas = np.diff(np.concatenate([np.zeros_like(got[:, :1]), got], 1), axis=1) / spec.metres_per_unit
    assert deltas[..., 0].mean() > 0.3 and abs(deltas[..., 1].mean()) < 0.3
    assert set(np.unique(b["goal_mask"].numpy())) <= {0, 1}


@pytest.mark.slow
def test_loss_falls_in_a_short_training_run(tiny_dataset, tmp_path):
    """30 steps of a tiny model (lr 1e-3, batch 8, seed 0, ~13 s): the training ε-MSE falls from
    1.18 (mean of steps 1-5) to 0.34 (steps 26-30), ratio 0.29, and the EMA validation loss on its
    fixed batches from 0.70 (step 10) to 0.31 (step 30), ratio 0.44 (measured). Thresholds: ratio
    < 0.5 and < 0.7."""
    path, _ = tiny_dataset
    cfg = TrainConfig(dataset=str(path), out_dir=str(tmp_path / "run"), export=str(tmp_path / "sim.pth"), arch=ARCH,
                      steps=30, batch_size=8, lr=1e-3, save_every=1000, val_every=10, warmup_steps=1, threads=1)
    train(cfg, **QUIET)
    df = pd.read_csv(tmp_path / "run" / "curve.csv")
    assert df.step.tolist() == list(range(1, 31))
    first, last = df.diffusion_loss[:5].mean(), df.diffusion_loss[-5:].mean()
    assert first > 0.8  # an untrained ε-predictor: MSE ~ 1
    assert last < 0.5 * first, (first, last)
    val = df.dropna(subset=["val_diffusion_loss"]).set_index("step").val_diffusion_loss
    assert list(val.index) == [10, 20, 30]
    assert val[30] < 0.7 * val[10], val.tolist()


def _state(out_dir):
    return torch.load(out_dir / "train_state.pt", map_location="cpu", weights_only=False)


def _assert_tree_equal(a, b, where=""):
    if isinstance(a, torch.Tensor):
        assert isinstance(b, torch.Tensor) and a.dtype == b.dtype and torch.equal(a, b), where
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            _assert_tree_equal(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            _assert_tree_equal(x, y, f"{where}[{i}]")
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"


def test_train_export_and_resume(tiny_dataset, tmp_path):
    path, _ = tiny_dataset
    cfg = TrainConfig(dataset=str(path), out_dir=str(tmp_path / "run"), export=str(tmp_path / "sim.pth"), arch=ARCH,
                      steps=2, batch_size=4, save_every=1, val_every=1, warmup_steps=1, threads=1)
    s = train(cfg, **QUIET)
    assert s["step"] == 2 and s["finished"]
    model = load_nomad(tmp_path / "sim.pth")  # strict load of the exported EMA weights
    meta = read_sidecar(tmp_path / "sim.pth")
    assert meta["trained_steps"] == 2 and meta["metres_per_unit"] == pytest.approx(0.31 / 4)
    assert meta["arch"]["width_coefficient"] == 0.1
    assert model.vision_encoder.context_size == 3
    cfg.steps = 3
    s = train(cfg, **QUIET)  # resumes from step 2
    assert s["step"] == 3
    assert read_sidecar(tmp_path / "sim.pth")["trained_steps"] == 3


@pytest.mark.slow
@pytest.mark.parametrize("extra", [{}, {"goal_aux_weight": 0.5}, {"goal_pose_weight": 0.5, "goal_pose_max_dist": 10}],
                         ids=["official", "goal_aux", "goal_pose"])
def test_resumed_training_equals_training_in_one_go(tiny_dataset, tmp_path, extra):
    """The documented resume (a wall-clock budget stops the run; rerunning the same command
    continues): 2 runs stopped by the budget after 1 step each, then one finishing the remaining
    3 steps == 5 steps in one go, bit for bit: model, EMA, optimiser (AdamW moments, step
    counts), LR schedule, both RNGs, the exported weights and every logged loss; with the goal
    auxiliary head too (its weights are in the state), and with the goal-pose loss (its head and
    its pairs' RNG are in the state, and its loss is in the curve)."""
    path, _ = tiny_dataset

    def cfg(name, **kw):
        return TrainConfig(dataset=str(path), out_dir=str(tmp_path / name), export=str(tmp_path / f"{name}.pth"),
                           arch=ARCH, steps=5, batch_size=4, save_every=100, val_every=100, warmup_steps=2,
                           lr=1e-3, threads=1, **extra, **kw)

    s = train(cfg("once"), **QUIET)
    assert s == {**s, "step": 5, "finished": True}
    for k in (1, 2):
        s = train(cfg("resumed", max_minutes=1e-9), **QUIET)  # budget used up after every step
        assert s["step"] == k and not s["finished"]
    with open(tmp_path / "resumed" / "curve.csv", "a") as f:  # a run killed past its last save had flushed these
        f.write("3,9,9,9,,9,9\n4,9,9,9,,9,9\n")
    s = train(cfg("resumed"), **QUIET)
    assert s["step"] == 5 and s["finished"]

    a, b = _state(tmp_path / "once"), _state(tmp_path / "resumed")
    assert ("goal_aux_head" in a) == ("goal_aux_weight" in extra)
    assert ("goal_pose_head" in a) == ("pose_rng" in a) == ("goal_pose_weight" in extra)
    for key in ("step", "model", "ema", "opt", "sched", "np_rng", "torch_rng"):
        _assert_tree_equal(a[key], b[key], key)
    assert [k for k in a if k != "config"] == [k for k in b if k != "config"]
    for k in a:
        if k not in ("config", "step", "model", "ema", "opt", "sched", "np_rng", "torch_rng"):
            _assert_tree_equal(a[k], b[k], k)
    _assert_tree_equal(torch.load(tmp_path / "once.pth"), torch.load(tmp_path / "resumed.pth"), "export")
    ca = pd.read_csv(tmp_path / "once" / "curve.csv")
    cb = pd.read_csv(tmp_path / "resumed" / "curve.csv")
    assert cb.step.tolist() == [1, 2, 3, 4, 5]
    cols = ["loss", "dist_loss", "diffusion_loss", "lr"] + (["goal_pose_loss"] if "goal_pose_weight" in extra else [])
    assert ("goal_pose_loss" in cb) == ("goal_pose_weight" in extra)
    for col in cols:
        assert ca[col].tolist() == cb[col].tolist(), col
    shutil.rmtree(tmp_path / "once")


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


def test_pad_start_samples_the_shared_start_view(tiny_dataset):
    """pad_start: the first C steps of a trajectory are samples too, their context the first frame
    repeated (as the deployment runtime fills its context); the other samples are unchanged."""
    _, d = tiny_dataset
    plain = TrajectoryDataset(d["frames"], d["poses"], d["traj_ids"], SampleSpec())
    padded = TrajectoryDataset(d["frames"], d["poses"], d["traj_ids"], SampleSpec(pad_start=True))
    starts = traj_starts(d["traj_ids"])
    assert len(padded) == len(plain) + 3 * len(starts)
    assert set(starts) <= set(padded.index) and not set(starts) & set(plain.index)
    rows = np.flatnonzero(np.isin(padded.index, np.concatenate([starts + k for k in range(5)])))
    b = padded.batch(rows, np.random.default_rng(0))
    t = padded.index[rows]
    first = starts[np.searchsorted(starts, t, side="right") - 1]
    for i, (ti, si) in enumerate(zip(t, first)):
        want = np.maximum(np.arange(ti - 3, ti + 1), si)  # frames before the start read the start
        assert torch.equal(b["obs"][i], torch.from_numpy(d["frames"][want]))
    common = np.flatnonzero(np.isin(padded.index, plain.index))
    np.testing.assert_array_equal(padded.actions(padded.index[common]), plain.actions(plain.index))


def test_init_from_warm_starts_weights_only(tiny_dataset, tmp_path):
    """init_from: a fresh run starts from another run's model and EMA weights (step, optimiser and
    schedule afresh); without it the same seed starts from the random initialisation."""
    path, _ = tiny_dataset
    base = dict(dataset=str(path), arch=ARCH, batch_size=4, save_every=100, val_every=100, warmup_steps=1,
                threads=1, lr=1e-3)
    train(TrainConfig(out_dir=str(tmp_path / "a"), export=str(tmp_path / "a.pth"), steps=3, **base), **QUIET)
    src = _state(tmp_path / "a")
    warm = TrainConfig(out_dir=str(tmp_path / "b"), export=str(tmp_path / "b.pth"), steps=1,
                       init_from=str(tmp_path / "a" / "train_state.pt"), **base)
    cold = TrainConfig(out_dir=str(tmp_path / "c"), export=str(tmp_path / "c.pth"), steps=1, **base)
    for c in (warm, cold):
        c.lr = 1e-12  # one step that leaves the weights where they started
        train(c, **QUIET)
    w, k = _state(tmp_path / "b"), _state(tmp_path / "c")
    assert w["step"] == 1 and w["sched"]["last_epoch"] == 1  # counted from 0 again
    name = next(n for n in src["model"] if n.endswith("weight") and src["model"][n].dim() > 1)
    assert torch.allclose(w["model"][name], src["model"][name], atol=1e-6)
    assert not torch.allclose(k["model"][name], src["model"][name], atol=1e-3)


def test_init_from_an_exported_checkpoint(tiny_dataset, tmp_path):
    """init_from a .pth (the exported EMA weights, fp16): the fresh run starts from those weights."""
    path, _ = tiny_dataset
    base = dict(dataset=str(path), arch=ARCH, batch_size=4, save_every=100, val_every=100, warmup_steps=1,
                threads=1, lr=1e-3)
    train(TrainConfig(out_dir=str(tmp_path / "a"), export=str(tmp_path / "a.pth"), steps=3, **base), **QUIET)
    warm = TrainConfig(out_dir=str(tmp_path / "b"), export=str(tmp_path / "b.pth"), steps=1,
                       init_from=str(tmp_path / "a.pth"), **base)
    warm.lr = 1e-12
    train(warm, **QUIET)
    src = torch.load(tmp_path / "a.pth", map_location="cpu")
    w = _state(tmp_path / "b")
    name = next(n for n in src if n.endswith("weight") and src[n].dim() > 1)
    assert torch.allclose(w["model"][name], src[name].float(), atol=1e-6)
    with pytest.raises(Exception, match="not found"):
        train(TrainConfig(out_dir=str(tmp_path / "c"), export=str(tmp_path / "c.pth"), steps=1,
                          init_from=str(tmp_path / "missing.pth"), **base), **QUIET)


def test_train_yaml_composes_into_a_train_config():
    """conf/train.yaml (the shipped recipe) composes and every key is a TrainConfig field; the
    earlier checkpoints' commands in its comments name only TrainConfig fields too, so each can be
    replayed as written (a stray uncommented comment line once broke the file's YAML)."""
    import dataclasses
    import re
    from pathlib import Path

    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    conf = Path(__file__).resolve().parents[1] / "conf"
    with initialize_config_dir(config_dir=str(conf), version_base="1.3"):
        cfg = compose("train")
    c = TrainConfig(**{k: v for k, v in OmegaConf.to_container(cfg, resolve=True).items() if k != "hydra"})
    assert c.dataset.endswith(".npz") and c.steps > 0 and c.batch_size == 32
    fields = {f.name for f in dataclasses.fields(TrainConfig)}
    replays = re.findall(r"^#\s+v\d+: (.+)$", (conf / "train.yaml").read_text(), flags=re.M)
    assert len(replays) >= 4
    keys = {k for line in replays for k in re.findall(r"(\w+)=", line)}
    assert keys and keys <= fields, keys - fields


def test_goal_aux_head_weighs_goal_conditioned_samples_only_and_stays_out_of_the_export(tiny_dataset, tmp_path):
    """GoalAuxHead adds its loss on goal-conditioned samples with a label only: with every goal
    masked the loss is the official one exactly; with goals it differs and its gradient reaches
    the goal encoder. The export holds exactly the official keys (strict load)."""
    from diffusers import DDPMScheduler

    from odg.policy.checkpoint import load_state_dict_file
    from odg.policy.nomad import build_nomad
    from odg.training.train import GoalAuxHead, _losses
    from odg.training.train_common import prepare_model

    path, _ = tiny_dataset
    d = np.load(path)
    ds = TrajectoryDataset(d["frames"], d["poses"], d["traj_ids"], SampleSpec(metres_per_unit=0.31 / 4))
    torch.manual_seed(0)
    model = prepare_model(build_nomad(**ARCH), "fast").eval()  # eval: no dropout draws between the calls
    head = GoalAuxHead(model.vision_encoder.obs_encoding_size)
    noise = DDPMScheduler(num_train_timesteps=10, beta_schedule="squaredcos_cap_v2", clip_sample=True,
                          prediction_type="epsilon")
    cfg = TrainConfig(goal_aux_weight=1.0)
    rows = np.arange(8)

    def loss(mask_prob, aux):
        b = ds.batch(rows, np.random.default_rng(0), mask_prob)
        return _losses(model, noise, b, cfg, torch.Generator().manual_seed(0), aux)[0]

    assert loss(1.0, head).item() == loss(1.0, None).item()  # every goal masked: nothing to add
    with_aux = loss(0.0, head)
    assert with_aux.item() > loss(0.0, None).item()
    model.zero_grad()
    (with_aux - loss(0.0, None)).backward()
    g = [p.grad for p in model.vision_encoder.goal_encoder.parameters() if p.grad is not None]
    assert g and max(float(x.abs().max()) for x in g) > 0

    train(TrainConfig(dataset=str(path), out_dir=str(tmp_path / "aux"), export=str(tmp_path / "aux.pth"), arch=ARCH,
                      steps=1, batch_size=4, warmup_steps=1, threads=1, goal_aux_weight=0.5), **QUIET)
    official = build_nomad(**ARCH).state_dict()
    assert list(load_state_dict_file(tmp_path / "aux.pth")) == list(official)
    load_nomad(tmp_path / "aux.pth")  # strict


def test_goal_pose_loss_trains_the_goal_encoder_from_a_fitted_head_and_stays_out_of_the_export(tiny_dataset, tmp_path):
    """goal_pose_weight: the head starts at the ridge fit (its MSE below the mean predictor's on
    the fitted pairs), the goal encoder moves, the export holds exactly the official keys (strict
    load), the held-out per-distance pose report is written, and it refuses a frozen encoder."""
    from odg.policy.checkpoint import load_state_dict_file
    from odg.training.goal_pose import GoalPoseHead, fit_pose_head
    from odg.policy.nomad import build_nomad
    from odg.training.train_common import prepare_model

    path, _ = tiny_dataset
    d = np.load(path)
    ds = TrajectoryDataset(d["frames"], d["poses"], d["traj_ids"], SampleSpec(pad_start=True))
    torch.manual_seed(0)
    model = prepare_model(build_nomad(**ARCH), "fast")
    head = GoalPoseHead(model.vision_encoder.obs_encoding_size)
    fit = fit_pose_head(model, head, ds, np.random.default_rng(0), max_dist=10, pairs=128, batch=64)
    assert fit["pairs"] == 128 and fit["mse"] < fit["mse_mean_predictor"]

    base = dict(dataset=str(path), arch=ARCH, batch_size=4, save_every=100, val_every=100, warmup_steps=1,
                threads=1, lr=1e-3, val_fraction=0.5)
    train(TrainConfig(out_dir=str(tmp_path / "a"), export=str(tmp_path / "a.pth"), steps=1, **base), **QUIET)
    s = train(TrainConfig(out_dir=str(tmp_path / "b"), export=str(tmp_path / "b.pth"), steps=2,
                          init_from=str(tmp_path / "a.pth"), goal_pose_weight=1.0, goal_pose_max_dist=10, **base),
              **QUIET)
    src, out = load_state_dict_file(tmp_path / "a.pth"), load_state_dict_file(tmp_path / "b.pth")
    assert list(out) == list(build_nomad(**ARCH).state_dict())
    load_nomad(tmp_path / "b.pth")  # strict
    goal = [k for k in src if k.startswith("vision_encoder.goal_encoder.") and src[k].is_floating_point()]
    assert any(not torch.equal(src[k], out[k]) for k in goal)
    rep = s["goal_pose_by_distance"]
    assert [(r["steps_lo"], r["steps_hi"]) for r in rep] == [(0, 20), (20, 40), (40, 60), (60, 80)]
    assert rep[0]["n"] > 0 and np.isfinite(rep[0]["median_pos_err_m"])
    assert (tmp_path / "b" / "goal_pose_by_distance.json").exists()
    from odg.errors import OdgError

    with pytest.raises(OdgError, match="freeze_goal_encoder"):
        train(TrainConfig(out_dir=str(tmp_path / "c"), export=str(tmp_path / "c.pth"), steps=1,
                          goal_pose_weight=1.0, freeze_goal_encoder=True, **base), **QUIET)


def test_freeze_goal_encoder_keeps_the_goal_token_and_trains_the_rest(tiny_dataset, tmp_path):
    """freeze_goal_encoder: after training from an exported checkpoint, the goal encoder and its
    compression hold the start weights exactly (EMA and export too), everything else moved."""
    from odg.policy.checkpoint import load_state_dict_file

    path, _ = tiny_dataset
    base = dict(dataset=str(path), arch=ARCH, batch_size=4, save_every=100, val_every=1, warmup_steps=1,
                threads=1, lr=1e-3)
    train(TrainConfig(out_dir=str(tmp_path / "a"), export=str(tmp_path / "a.pth"), steps=1, **base), **QUIET)
    train(TrainConfig(out_dir=str(tmp_path / "b"), export=str(tmp_path / "b.pth"), steps=3, init_from=str(tmp_path / "a.pth"),
                      freeze_goal_encoder=True, **base), **QUIET)
    src, out = load_state_dict_file(tmp_path / "a.pth"), load_state_dict_file(tmp_path / "b.pth")
    goal = [k for k in src if k.startswith(("vision_encoder.goal_encoder.", "vision_encoder.compress_goal_enc."))]
    assert goal and all(torch.equal(src[k], out[k]) for k in goal)
    moved = [k for k in src if k not in goal and src[k].is_floating_point() and not torch.equal(src[k], out[k])]
    assert any(k.startswith("noise_pred_net.") for k in moved) and any(k.startswith("vision_encoder.obs_encoder.")
                                                                        for k in moved)
    opt = _state(tmp_path / "b")["opt"]
    names = [k for k, _ in load_nomad(tmp_path / "a.pth").named_parameters()]
    assert len(opt["param_groups"][0]["params"]) == sum(k not in goal for k in names)  # the frozen ones are not in it
