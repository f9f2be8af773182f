"""Goal-pose pretraining of the goal encoder (beyond NoMaD): a goal representation that 2 CPU
cores can train.

NoMaD's goal token (``compress_goal_enc`` of the EfficientNet over cat(current frame, goal image))
learns where the goal lies only through the diffusion loss; on our budget it never does (the goal
probe of :mod:`odg.training.goal_probe` finds every checkpoint at chance). Here the goal encoder is
trained alone, on a direct target: the goal frame's pose in the robot frame of the current view
(x, y over ``POSE_SCALE_M``, cos and sin of the relative heading), for the recorded frame ``d``
steps ahead on the own trajectory (0 <= d <= ``max_dist``), whose pose the data holds. The rest of
the network keeps its weights, so the export is a full official-format NoMaD state dict that a
fine-tune (``runners/train_policy.py init_from=...``) starts from. ``freeze_encoder`` trains the
head only: a linear probe of what an existing checkpoint's goal token already says.
"""

from __future__ import annotations

import csv
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch

from odg.training.dataset import SampleSpec, TrajectoryDataset, normalize_images, relative_pose

POSE_SCALE_M = 2.0  # x, y targets in units of 2 m (the goals lie 0-2.7 m ahead)


def pose_targets(rel: np.ndarray) -> np.ndarray:
    """The regression target (B, 4) of a relative pose: x / s, y / s, cos dth, sin dth."""
    return np.stack([rel[:, 0] / POSE_SCALE_M, rel[:, 1] / POSE_SCALE_M, np.cos(rel[:, 2]), np.sin(rel[:, 2])],
                    -1).astype(np.float32)


def pose_batch(ds: TrajectoryDataset, rows: np.ndarray, rng: np.random.Generator, max_dist: int) -> dict:
    """Current frames, goal frames 0..``max_dist`` steps ahead on the own trajectory, and the goal
    frames' relative poses (``rel``, metres/radians) and targets."""
    t, k = ds.index[rows], ds.owner[rows]
    d = np.minimum(rng.integers(0, max_dist + 1, len(t)), ds.ends[k] - 1 - t)
    g = t + d
    rel = relative_pose(ds.poses, t, g)
    return {"current": torch.from_numpy(np.ascontiguousarray(ds.frames[t])),
            "goal": torch.from_numpy(np.ascontiguousarray(ds.frames[g])),
            "rel": rel, "target": torch.from_numpy(pose_targets(rel))}


class GoalPoseHead(torch.nn.Module):
    """Goal token (B, D) -> predicted pose target (B, 4). Training only; not exported."""

    def __init__(self, dim: int):
        super().__init__()
        self.net = torch.nn.Linear(dim, 4)

    def forward(self, token: torch.Tensor) -> torch.Tensor:
        return self.net(token)


def goal_tokens(model, current: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
    """The NoMaD goal token (B, D) of uint8 current frames and goal frames (B, H, W, 3), for a
    model in the ``fast`` recipe's channels-last layout (:func:`odg.training.train_common.prepare_model`)."""
    cur, gl = (normalize_images(x).contiguous(memory_format=torch.channels_last) for x in (current, goal))
    return model.vision_encoder.encode_obsgoal(cur, gl).squeeze(1)


def fit_pose_head(model, head: GoalPoseHead, ds: TrajectoryDataset, rng: np.random.Generator, max_dist: int,
                  pairs: int = 1024, batch: int = 64, ridge: float = 1e-3) -> dict:
    """Set ``head`` to the ridge least-squares fit (closed form; ``ridge`` x the tokens' mean
    square on the diagonal, bias unpenalised) of the pose targets on ``model``'s goal tokens of
    ``pairs`` own-route pairs; returns the fit's MSE and the mean predictor's on those pairs."""
    model.eval()
    xs, ys = [], []
    with torch.no_grad():
        for _ in range(0, pairs, batch):
            b = pose_batch(ds, rng.integers(0, len(ds), batch), rng, max_dist)
            xs.append(goal_tokens(model, b["current"], b["goal"]).double())
            ys.append(b["target"].double())
    x, y = torch.cat(xs), torch.cat(ys)
    xm, ym = x.mean(0), y.mean(0)
    xc, yc = x - xm, y - ym
    gram = xc.T @ xc
    w = torch.linalg.solve(gram + ridge * gram.diagonal().mean() * torch.eye(len(gram), dtype=gram.dtype), xc.T @ yc)
    with torch.no_grad():
        head.net.weight.copy_(w.T.float())
        head.net.bias.copy_((ym - xm @ w).float())
        mse = float(((head(x.float()) - y.float()) ** 2).mean())
    return {"pairs": int(len(x)), "mse": mse, "mse_mean_predictor": float((yc ** 2).mean())}


def r2_scores(pred: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Per-column coefficient of determination 1 - SSE / SST (1 = perfect, 0 = the column mean)."""
    sse = ((pred - target) ** 2).sum(0)
    sst = ((target - target.mean(0)) ** 2).sum(0)
    return 1.0 - sse / np.maximum(sst, 1e-12)


@dataclass
class GoalPretrainConfig:
    dataset: str = "data/sim_dataset_v5.npz"
    init_from: str = "checkpoints/nomad_sim_v5.pth"  # not shipped: python runners/fetch_checkpoint.py nomad_sim_v5
    out_dir: str = "checkpoints/goal_pose"
    export: str = "checkpoints/goal_pose/nomad_goal_pose.pth"
    freeze_encoder: bool = False  # True: train the head only (a linear probe of init_from's goal token)
    steps: int = 3000  # ~10 min on 2 cores; validation R² still rose slowly at 3,000 (README)
    batch_size: int = 64  # the goal encoder alone costs about a third of a full NoMaD step
    lr: float = 1e-3  # not tuned: a common AdamW rate for a short supervised regression
    weight_decay: float = 1e-2
    warmup_steps: int = 100
    max_dist: int = 40  # the v5 recipe's max_dist: the own-route goal frames the fine-tune conditions on
    val_every: int = 250
    val_batches: int = 8
    max_minutes: float = 0.0
    seed: int = 0
    threads: int = 2
    val_fraction: float = 0.05  # the training split's (TrainConfig's): validation trajectories never trained on


def evaluate(model, head: GoalPoseHead, ds: TrajectoryDataset, cfg: GoalPretrainConfig) -> dict:
    """Validation R² per target column and the median position error (m), on fixed draws."""
    vr = np.random.default_rng(12345)
    preds, tgts, rels = [], [], []
    model.eval()
    with torch.no_grad():
        for _ in range(cfg.val_batches):
            b = pose_batch(ds, vr.integers(0, len(ds), cfg.batch_size), vr, cfg.max_dist)
            preds.append(head(goal_tokens(model, b["current"], b["goal"])).numpy())
            tgts.append(b["target"].numpy())
            rels.append(b["rel"])
    model.train()
    p, y, rel = np.concatenate(preds), np.concatenate(tgts), np.concatenate(rels)
    r2 = r2_scores(p, y)
    err = np.linalg.norm((p[:, :2] - y[:, :2]) * POSE_SCALE_M, axis=1)
    base = np.linalg.norm((y[:, :2] - y[:, :2].mean(0)) * POSE_SCALE_M, axis=1)
    return {"r2_x": float(r2[0]), "r2_y": float(r2[1]), "r2_cos": float(r2[2]), "r2_sin": float(r2[3]),
            "median_pos_err_m": float(np.median(err)), "median_pos_err_mean_predictor_m": float(np.median(base)),
            "median_goal_dist_m": float(np.median(np.linalg.norm(rel[:, :2], axis=1))), "samples": int(len(p))}


DISTANCE_BINS = (0, 20, 40, 60, 80)  # steps ahead; the goal trials' goals lie 2-3 m (~30-45 steps) away


def distance_report(model, head: GoalPoseHead, ds: TrajectoryDataset, edges=DISTANCE_BINS, per_bin: int = 512,
                    seed: int = 54321) -> list[dict]:
    """Where the goal token fails: per bin of steps ahead [lo, hi], the median goal distance, the
    median position error and the median bearing error of the goals at least 0.3 m away (fixed
    draws; a draw whose goal would lie past its trajectory's end is dropped and counted out)."""
    rng = np.random.default_rng(seed)
    out = []
    model.eval()
    for lo, hi in zip(edges[:-1], edges[1:]):
        rows = rng.integers(0, len(ds), per_bin)
        t, k = ds.index[rows], ds.owner[rows]
        d = rng.integers(lo, hi + 1, per_bin)
        keep = t + d <= ds.ends[k] - 1
        t, g = t[keep], t[keep] + d[keep]
        rel = relative_pose(ds.poses, t, g)
        y = pose_targets(rel)
        with torch.no_grad():
            p = np.concatenate([head(goal_tokens(model, torch.from_numpy(ds.frames[t[i:i + 64]]),
                                                 torch.from_numpy(ds.frames[g[i:i + 64]]))).numpy()
                                for i in range(0, len(t), 64)]) if len(t) else np.zeros((0, 4), np.float32)
        dist = np.linalg.norm(rel[:, :2], axis=1)
        err = np.linalg.norm((p[:, :2] - y[:, :2]) * POSE_SCALE_M, axis=1)
        far = dist >= 0.3
        bearing = np.abs(np.angle(np.exp(1j * (np.arctan2(p[far, 1], p[far, 0]) - np.arctan2(y[far, 1], y[far, 0])))))
        med = (lambda x: float(np.median(x)) if len(x) else float("nan"))
        out.append({"steps_lo": int(lo), "steps_hi": int(hi), "n": int(len(t)), "median_goal_dist_m": med(dist),
                    "median_pos_err_m": med(err), "median_bearing_err_deg": med(np.degrees(bearing))})
    model.train()
    return out


def pretrain(cfg: GoalPretrainConfig, log=print) -> dict:
    """Train the goal encoder (or, frozen, the head) on goal poses; resumable; exports the full model."""
    from diffusers.optimization import get_scheduler
    from tqdm import tqdm

    from odg.policy.checkpoint import load_into, load_state_dict_file, read_sidecar, save_nomad
    from odg.policy.nomad import build_nomad
    from odg.training.train_common import _goal_modules, _split, prepare_model, truncate_curve

    torch.set_num_threads(cfg.threads)
    out = Path(cfg.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    data = np.load(cfg.dataset)
    tids = data["traj_ids"]
    tr_ids, va_ids = _split(tids, cfg.val_fraction, cfg.seed)
    spec = SampleSpec(pad_start=True)
    train_ds = TrajectoryDataset(data["frames"], data["poses"], tids, spec, trajectories=tr_ids)
    val_ds = TrajectoryDataset(data["frames"], data["poses"], tids, spec, trajectories=va_ids)
    log(f"[goal_pose] {len(train_ds)} train / {len(val_ds)} val views from {cfg.dataset}")

    meta = read_sidecar(cfg.init_from) or {}
    arch = meta.get("train_config", {}).get("arch", {"width_coefficient": 0.35, "depth_coefficient": 0.35})
    torch.manual_seed(cfg.seed)
    model = prepare_model(build_nomad(**arch), "fast")
    load_into(model, load_state_dict_file(cfg.init_from), cfg.init_from)
    head = GoalPoseHead(model.vision_encoder.obs_encoding_size)
    enc = [] if cfg.freeze_encoder else [p for m in _goal_modules(model) for p in m.parameters()]
    for p in model.parameters():
        p.requires_grad_(False)
    for p in enc:
        p.requires_grad_(True)
    params = list(head.parameters()) + enc
    model.train()
    opt = torch.optim.AdamW(params, lr=cfg.lr, weight_decay=cfg.weight_decay)
    sched = get_scheduler("cosine", opt, num_warmup_steps=cfg.warmup_steps, num_training_steps=cfg.steps)
    rng = np.random.default_rng(cfg.seed)
    step = 0
    state_path = out / "pretrain_state.pt"
    if state_path.exists():
        st = torch.load(state_path, map_location="cpu", weights_only=False)
        model.load_state_dict(st["model"])
        head.load_state_dict(st["head"])
        opt.load_state_dict(st["opt"])
        sched.load_state_dict(st["sched"])
        rng.bit_generator.state = st["np_rng"]
        torch.set_rng_state(st["torch_global_rng"])
        step = int(st["step"])
        log(f"[goal_pose] resumed from {state_path} at step {step}")
    curve_path = out / "curve.csv"
    new_curve = step == 0 or not curve_path.exists()
    if not new_curve:
        truncate_curve(curve_path, step)
    curve = open(curve_path, "w" if new_curve else "a", newline="")
    writer = csv.writer(curve)
    if new_curve:
        writer.writerow(["step", "loss", "lr", "val_r2_x", "val_r2_y", "val_median_pos_err_m", "elapsed_s"])
    history = []
    if step == 0:
        history.append({"step": 0, **evaluate(model, head, val_ds, cfg)})
        log(f"[goal_pose] step 0: {history[-1]}")

    def save_state():
        tmp = state_path.with_suffix(".tmp")
        torch.save({"model": model.state_dict(), "head": head.state_dict(), "opt": opt.state_dict(),
                    "sched": sched.state_dict(), "np_rng": rng.bit_generator.state,
                    "torch_global_rng": torch.get_rng_state(), "step": step, "config": asdict(cfg)}, tmp)
        tmp.replace(state_path)

    t0, first_step = time.time(), step
    bar = tqdm(total=cfg.steps, initial=step, desc="goal_pose", dynamic_ncols=True, mininterval=5)
    finished = True
    while step < cfg.steps:
        b = pose_batch(train_ds, rng.integers(0, len(train_ds), cfg.batch_size), rng, cfg.max_dist)
        loss = torch.nn.functional.mse_loss(head(goal_tokens(model, b["current"], b["goal"])), b["target"])
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        sched.step()
        step += 1
        bar.update(1)
        bar.set_postfix(loss=f"{loss.item():.4f}")
        row = [step, loss.item(), sched.get_last_lr()[0], "", "", "", time.time() - t0]
        if step % cfg.val_every == 0 or step == cfg.steps:
            ev = evaluate(model, head, val_ds, cfg)
            history.append({"step": step, **ev})
            row[3:6] = [ev["r2_x"], ev["r2_y"], ev["median_pos_err_m"]]
            bar.write(f"[goal_pose] step {step}: val R² x {ev['r2_x']:.3f} y {ev['r2_y']:.3f} "
                      f"cos {ev['r2_cos']:.3f} sin {ev['r2_sin']:.3f}, median position error "
                      f"{ev['median_pos_err_m']:.2f} m (mean predictor {ev['median_pos_err_mean_predictor_m']:.2f} m)")
            save_state()
            curve.flush()
        writer.writerow(row)
        if cfg.max_minutes and time.time() - t0 > cfg.max_minutes * 60 and step < cfg.steps:
            save_state()
            finished = False
            log(f"\n[goal_pose] wall-clock budget of {cfg.max_minutes} min reached at step {step}; rerun to resume")
            break
    bar.close()
    curve.close()
    summary = {"config": asdict(cfg), "step": step, "finished": finished, "history": history}
    if finished:  # also on a rerun of a finished out_dir: it re-measures the saved state
        summary["by_distance"] = distance_report(model, head, val_ds)
        for b in summary["by_distance"]:
            log(f"[goal_pose] goals {b['steps_lo']}-{b['steps_hi']} steps ahead (median {b['median_goal_dist_m']:.2f} m,"
                f" n {b['n']}): median position error {b['median_pos_err_m']:.2f} m, "
                f"bearing error {b['median_bearing_err_deg']:.0f} deg")
    with open(out / "goal_pose.jsonl", "a") as f:  # one line per sitting (a resumed run adds one)
        f.write(json.dumps(summary) + "\n")
    if finished and not cfg.freeze_encoder and step > first_step:  # a re-measuring rerun exports nothing
        meta_out = {**meta, "trained_steps": meta.get("trained_steps"), "goal_pose_pretrain": asdict(cfg),
                    "goal_pose_val": history[-1] if history else None}
        save_nomad(model, cfg.export, metadata=meta_out, half=True)
        log(f"[goal_pose] exported {cfg.export}")
    return summary
