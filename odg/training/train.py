"""Training of the sim NoMaD checkpoint, as NoMaD's ``train_nomad`` (visualnav-transformer).

Loss = alpha * distance MSE (goal-conditioned rows only) + (1 - alpha) * epsilon MSE of the
diffusion head (rows whose goal is not a negative), alpha = 1e-4; goal masked with probability
0.5; AdamW with a cosine schedule and linear warm-up; an EMA of the weights (diffusers'
``EMAModel``, power 0.75, as NoMaD) is what gets exported. Training is resumable: the full state
(model, EMA, optimiser, schedule, step, RNG) is saved every ``save_every`` steps and at the
wall-clock budget, and a rerun continues from it, bit-identical to training in one go (the global
torch RNG, which draws the dropout and drop-connect masks, is part of the saved state).

Beyond NoMaD, all off by default: ``goal_aux_weight`` (a training-only head on the goal token),
``freeze_goal_encoder`` (the goal token's modules keep ``init_from``'s weights, e.g. those
that :mod:`odg.training.goal_pose` pretrained on goal poses, while the rest learns to use them) and
``goal_pose_weight`` (the goal encoder trains with the rest, and the goal-pose loss of
:mod:`odg.training.goal_pose` stays on beside the official loss, so the token keeps saying where
the goal lies while it adapts to the decoder).
"""

from __future__ import annotations

import csv
import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from diffusers import DDPMScheduler
from diffusers.optimization import get_scheduler
from diffusers.training_utils import EMAModel
from tqdm import tqdm

from odg.errors import OdgError
from odg.policy.checkpoint import load_into, load_state_dict_file, save_nomad
from odg.training.dataset import SampleSpec, TrajectoryDataset, normalize_images
from odg.training.goal_pose import GoalPoseHead, distance_report, fit_pose_head, goal_tokens, pose_batch
from odg.policy.nomad import build_nomad
from odg.training.train_common import _goal_modules, _split, _train_mode, prepare_model, truncate_curve


@dataclass
class TrainConfig:
    dataset: str = "data/sim_dataset.npz"
    out_dir: str = "checkpoints/train"
    export: str = "checkpoints/nomad_sim.pth"  # outside the package: training never rewrites a shipped file
    arch: dict = field(default_factory=lambda: {"width_coefficient": 0.35, "depth_coefficient": 0.35})
    steps: int = 2000
    batch_size: int = 32
    lr: float = 1e-4
    weight_decay: float = 1e-2
    warmup_steps: int = 100
    alpha: float = 1e-4
    goal_mask_prob: float = 0.5
    ema_power: float = 0.75
    num_diffusion_iters: int = 10
    val_fraction: float = 0.05
    val_every: int = 200
    save_every: int = 200
    max_minutes: float = 0.0  # 0 = no wall-clock budget
    seed: int = 0
    threads: int = 2
    max_v: float = 0.31
    rate_hz: float = 4.0
    pad_start: bool = False  # SampleSpec.pad_start: samples from a trajectory's first frame
    init_from: str = ""  # a train_state.pt, or an exported .pth, whose weights start a fresh run (warm start)
    max_dist: int = 20  # SampleSpec.max_dist: goal frames up to this many steps ahead
    explore_alternatives: bool = False  # SampleSpec.explore_alternatives (v4 data's alt_labels)
    goal_alternatives: float = 0.0  # SampleSpec.goal_alternatives (v5 data's alt_goal_frames)
    recipe: str = "fast"  # fast | eager (the v1 checkpoint's: plain eager, NCHW, memory-efficient swish)
    goal_aux_weight: float = 0.0  # > 0: + this x GoalAuxHead's loss (training only; the export is unchanged)
    freeze_goal_encoder: bool = False  # goal encoder + compress_goal_enc fixed (and in eval mode): a pretrained goal token stays
    goal_pose_weight: float = 0.0  # > 0: + this x the goal-pose MSE (GoalPoseHead, training only) on own-route goal pairs
    goal_pose_max_dist: int = 60  # those pairs' goals lie 0..this many steps ahead (goal_pose.pose_batch)


class GoalAuxHead(torch.nn.Module):
    """Training-only auxiliary head, beyond NoMaD: from the goal token (the goal encoder's output,
    before the transformer) regress the normalised deltas of the label the sample is conditioned
    on, so the goal encoder gets a direct gradient to encode where the goal lies. Not part of the
    official state dict: exports stay strict-loadable and the deployed model is unchanged."""

    def __init__(self, dim: int, horizon: int = 8, action_dim: int = 2):
        super().__init__()
        self.net = torch.nn.Linear(dim, horizon * action_dim)

    def forward(self, token: torch.Tensor) -> torch.Tensor:
        return self.net(token.reshape(token.shape[0], -1))


def _losses(model, noise_sched, batch, cfg: TrainConfig, gen: torch.Generator, aux_head: GoalAuxHead | None = None):
    obs = normalize_images(batch["obs"])
    goal = normalize_images(batch["goal"])
    if cfg.recipe == "fast":
        obs = obs.contiguous(memory_format=torch.channels_last)
        goal = goal.contiguous(memory_format=torch.channels_last)
    goal_mask = batch["goal_mask"]
    token: dict = {}
    hook = (model.vision_encoder.compress_goal_enc.register_forward_hook(lambda m, i, o: token.update(g=o))
            if aux_head is not None else None)
    cond = model("vision_encoder", obs_img=obs, goal_img=goal, input_goal_mask=goal_mask)
    if hook is not None:
        hook.remove()
    dist_pred = model("dist_pred_net", obsgoal_cond=cond).squeeze(-1)
    keep = (1 - goal_mask).float()
    dist_loss = ((dist_pred - batch["distance"]) ** 2 * keep).mean() / (1e-2 + keep.mean())
    actions = batch["actions"]
    noise = torch.randn(actions.shape, generator=gen)
    t = torch.randint(0, noise_sched.config.num_train_timesteps, (actions.shape[0],), generator=gen)
    noisy = noise_sched.add_noise(actions, noise, t)
    eps = model("noise_pred_net", sample=noisy, timestep=t, global_cond=cond)
    am = batch["action_mask"]
    per = F.mse_loss(eps, noise, reduction="none").mean(dim=(1, 2))
    diff_loss = (per * am).mean() / (1e-2 + am.mean())
    loss = cfg.alpha * dist_loss + (1 - cfg.alpha) * diff_loss
    if aux_head is not None:  # goal-conditioned samples with a label (not negatives)
        w = keep * am
        per_aux = ((aux_head(token["g"]) - actions.reshape(actions.shape[0], -1)) ** 2).mean(1)
        loss = loss + cfg.goal_aux_weight * (per_aux * w).mean() / (1e-2 + w.mean())
    return loss, dist_loss, diff_loss


def train(cfg: TrainConfig, log=print) -> dict:
    """Train (or resume) and export; returns a summary dict."""
    torch.set_num_threads(cfg.threads)
    out = Path(cfg.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    data = np.load(cfg.dataset)
    frames, poses, tids = data["frames"], data["poses"], data["traj_ids"]
    labels = data["labels"] if "labels" in data.files else None  # expert (DART) labels
    use_alt = cfg.explore_alternatives or cfg.goal_alternatives > 0
    alt = data["alt_labels"] if use_alt and "alt_labels" in data.files else None
    goals = ({k: data[k] for k in ("alt_goal_frames", "alt_goal_idx", "alt_goal_steps")}
             if cfg.goal_alternatives > 0 and "alt_goal_frames" in data.files else {})
    spec = SampleSpec(metres_per_unit=cfg.max_v / cfg.rate_hz, pad_start=cfg.pad_start, max_dist=cfg.max_dist,
                      explore_alternatives=cfg.explore_alternatives, goal_alternatives=cfg.goal_alternatives)
    tr_ids, va_ids = _split(tids, cfg.val_fraction, cfg.seed)
    train_ds = TrajectoryDataset(frames, poses, tids, spec, trajectories=tr_ids, labels=labels, alt_labels=alt, **goals)
    val_ds = (TrajectoryDataset(frames, poses, tids, spec, trajectories=va_ids, labels=labels, alt_labels=alt, **goals)
              if len(va_ids) else None)
    log(f"[train] {len(train_ds)} train / {len(val_ds) if val_ds else 0} val samples from {len(frames)} frames")

    torch.manual_seed(cfg.seed)
    model = prepare_model(build_nomad(**cfg.arch), cfg.recipe)
    if cfg.goal_pose_weight > 0 and cfg.freeze_goal_encoder:
        raise OdgError("goal_pose_weight trains the goal encoder; it cannot be combined with freeze_goal_encoder=true")
    frozen = _goal_modules(model) if cfg.freeze_goal_encoder else []
    for p in (p for m in frozen for p in m.parameters()):
        p.requires_grad_(False)
    _train_mode(model, frozen)
    aux_head = (GoalAuxHead(model.vision_encoder.obs_encoding_size, spec.horizon)
                if cfg.goal_aux_weight > 0 else None)
    pose_head = GoalPoseHead(model.vision_encoder.obs_encoding_size) if cfg.goal_pose_weight > 0 else None
    params = ([p for p in model.parameters() if p.requires_grad]
              + (list(aux_head.parameters()) if aux_head is not None else [])
              + (list(pose_head.parameters()) if pose_head is not None else []))
    opt = torch.optim.AdamW(params, lr=cfg.lr, weight_decay=cfg.weight_decay)
    sched = get_scheduler("cosine", opt, num_warmup_steps=cfg.warmup_steps, num_training_steps=cfg.steps)
    ema = EMAModel(model.parameters(), power=cfg.ema_power)
    noise_sched = DDPMScheduler(num_train_timesteps=cfg.num_diffusion_iters, beta_schedule="squaredcos_cap_v2",
                                clip_sample=True, prediction_type="epsilon")
    rng = np.random.default_rng(cfg.seed)
    pose_rng = np.random.default_rng(cfg.seed + 1)  # the goal-pose pairs' own stream: rng's draws stay as without them
    gen = torch.Generator().manual_seed(cfg.seed)
    step = 0
    state_path = out / "train_state.pt"
    if state_path.exists():
        st = torch.load(state_path, map_location="cpu", weights_only=False)
        model.load_state_dict(st["model"])
        if aux_head is not None:
            aux_head.load_state_dict(st["goal_aux_head"])
        if pose_head is not None:
            pose_head.load_state_dict(st["goal_pose_head"])
            pose_rng.bit_generator.state = st["pose_rng"]
        opt.load_state_dict(st["opt"])
        sched.load_state_dict(st["sched"])
        ema.load_state_dict(st["ema"])
        rng.bit_generator.state = st["np_rng"]
        gen.set_state(st["torch_rng"])
        if "torch_global_rng" in st:  # dropout / drop-connect draws (older states lack it)
            torch.set_rng_state(st["torch_global_rng"])
        step = int(st["step"])
        log(f"[train] resumed from {state_path} at step {step}")
    elif cfg.init_from and Path(cfg.init_from).suffix == ".pth":
        # warm start from an exported checkpoint (its EMA weights): the model and a fresh EMA of it
        load_into(model, load_state_dict_file(cfg.init_from), cfg.init_from)
        ema = EMAModel(model.parameters(), power=cfg.ema_power)
        log(f"[train] weights from the exported {cfg.init_from} (model and a fresh EMA)")
    elif cfg.init_from:
        # warm start: weights only; optimiser, schedule, step and RNG start afresh
        st = torch.load(cfg.init_from, map_location="cpu", weights_only=False)
        model.load_state_dict(st["model"])
        ema.load_state_dict(st["ema"])
        log(f"[train] weights (model + EMA) from {cfg.init_from}, trained {int(st['step'])} steps there")
    if pose_head is not None and step == 0:
        # a fresh run starts its head at the least-squares fit to the start weights' token, so the
        # pose loss's first gradients into the encoder are not those of a random head
        fit = fit_pose_head(model, pose_head, train_ds, pose_rng, cfg.goal_pose_max_dist)
        _train_mode(model, frozen)
        log(f"[train] goal-pose head fitted on {fit['pairs']} pairs: MSE {fit['mse']:.4f} "
            f"(mean predictor {fit['mse_mean_predictor']:.4f})")

    curve_path = out / "curve.csv"
    new_curve = not curve_path.exists() or step == 0
    if not new_curve:
        truncate_curve(curve_path, step)
    curve = open(curve_path, "w" if new_curve else "a", newline="")
    writer = csv.writer(curve)
    if new_curve:
        writer.writerow(["step", "loss", "dist_loss", "diffusion_loss", "val_diffusion_loss", "lr", "elapsed_s"]
                        + (["goal_pose_loss"] if pose_head is not None else []))

    def save_state():
        tmp = state_path.with_suffix(".tmp")
        torch.save({"model": model.state_dict(), "opt": opt.state_dict(), "sched": sched.state_dict(),
                    "ema": ema.state_dict(), "np_rng": rng.bit_generator.state, "torch_rng": gen.get_state(),
                    "torch_global_rng": torch.get_rng_state(), "step": step, "config": asdict(cfg),
                    **({"goal_aux_head": aux_head.state_dict()} if aux_head is not None else {}),
                    **({"goal_pose_head": pose_head.state_dict(), "pose_rng": pose_rng.bit_generator.state}
                       if pose_head is not None else {})}, tmp)
        tmp.replace(state_path)

    def val_loss() -> float:
        if val_ds is None:
            return float("nan")
        vr = np.random.default_rng(12345)
        vg = torch.Generator().manual_seed(12345)
        ema.store(model.parameters())
        ema.copy_to(model.parameters())
        model.eval()
        tot = []
        with torch.no_grad():
            for _ in range(4):
                b = val_ds.batch(vr.integers(0, len(val_ds), cfg.batch_size), vr, cfg.goal_mask_prob)
                tot.append(float(_losses(model, noise_sched, b, cfg, vg)[2]))
        _train_mode(model, frozen)
        ema.restore(model.parameters())
        return float(np.mean(tot))

    t0 = time.time()
    bar = tqdm(total=cfg.steps, initial=step, desc="train", dynamic_ncols=True, mininterval=5)
    stopped_early = False
    while step < cfg.steps:
        b = train_ds.batch(rng.integers(0, len(train_ds), cfg.batch_size), rng, cfg.goal_mask_prob)
        loss, dl, fl = _losses(model, noise_sched, b, cfg, gen, aux_head)
        pl = None
        if pose_head is not None:
            pb = pose_batch(train_ds, pose_rng.integers(0, len(train_ds), cfg.batch_size), pose_rng,
                            cfg.goal_pose_max_dist)
            pl = F.mse_loss(pose_head(goal_tokens(model, pb["current"], pb["goal"])), pb["target"])
            loss = loss + cfg.goal_pose_weight * pl
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        sched.step()
        ema.step(model.parameters())
        step += 1
        bar.update(1)
        bar.set_postfix(loss=f"{loss.item():.4f}", diff=f"{fl.item():.4f}", dist=f"{dl.item():.2f}")
        vl = val_loss() if (step % cfg.val_every == 0 or step == cfg.steps) else float("nan")
        writer.writerow([step, loss.item(), dl.item(), fl.item(), vl, sched.get_last_lr()[0], time.time() - t0]
                        + ([pl.item()] if pl is not None else []))
        if step % cfg.save_every == 0 or step == cfg.steps:
            curve.flush()
            save_state()
            export(model, ema, cfg, step)
        if cfg.max_minutes and time.time() - t0 > cfg.max_minutes * 60 and step < cfg.steps:
            save_state()
            export(model, ema, cfg, step)
            stopped_early = True
            log(f"\n[train] wall-clock budget of {cfg.max_minutes} min reached at step {step}; rerun to resume")
            break
    bar.close()
    curve.close()
    summary = {"step": step, "finished": not stopped_early, "elapsed_s": time.time() - t0}
    if pose_head is not None and not stopped_early and val_ds is not None:
        # what the exported (EMA) token says of the goal's pose, per distance, on held-out views
        ema.store(model.parameters())
        ema.copy_to(model.parameters())
        summary["goal_pose_by_distance"] = distance_report(model, pose_head, val_ds)
        ema.restore(model.parameters())
        _train_mode(model, frozen)
        (out / "goal_pose_by_distance.json").write_text(json.dumps(summary["goal_pose_by_distance"], indent=1))
        for r in summary["goal_pose_by_distance"]:
            log(f"[train] goal pose, goals {r['steps_lo']}-{r['steps_hi']} steps ahead: median position error "
                f"{r['median_pos_err_m']:.2f} m, bearing error {r['median_bearing_err_deg']:.0f} deg (n {r['n']})")
    return summary


def export(model, ema: EMAModel, cfg: TrainConfig, step: int) -> Path:
    """Write the EMA weights as an official-format plain state dict (fp16) + sidecar."""
    ema.store(model.parameters())
    ema.copy_to(model.parameters())
    meta = {
        "trained_steps": step,
        "action_stats": {"min": [-2.5, -4.0], "max": [5.0, 4.0]},
        "metres_per_unit": cfg.max_v / cfg.rate_hz,
        "rate_hz": cfg.rate_hz,
        "max_v": cfg.max_v,
        "train_config": asdict(cfg),
    }
    try:
        d = np.load(cfg.dataset)
        meta["data_room_seeds"] = [int(d["room_seeds"][0]), int(d["room_seeds"][-1])]
        meta["data_frames"] = int(len(d["traj_ids"]))
    except Exception:  # pragma: no cover - metadata only
        pass
    path = save_nomad(model, cfg.export, metadata=meta, half=True)
    ema.restore(model.parameters())
    return path


def plot_curve(curve_csv: str | Path, out_png: str | Path) -> None:
    """Training-curve figure: diffusion loss (train, smoothed, and EMA-model validation)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    df = pd.read_csv(curve_csv)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.5))
    ax[0].plot(df.step, df.diffusion_loss, alpha=0.25, color="C0", lw=0.8)
    ax[0].plot(df.step, df.diffusion_loss.rolling(50, min_periods=1).mean(), color="C0", label="train (50-step mean)")
    v = df.dropna(subset=["val_diffusion_loss"])
    ax[0].plot(v.step, v.val_diffusion_loss, "o-", color="C3", label="validation (EMA weights)")
    ax[0].set(xlabel="step", ylabel="ε-MSE", title="diffusion loss", yscale="log")
    ax[0].legend()
    ax[1].plot(df.step, df.dist_loss.rolling(50, min_periods=1).mean(), color="C2")
    ax[1].set(xlabel="step", ylabel="MSE (steps²)", title="temporal distance loss", yscale="log")
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    plt.close(fig)
