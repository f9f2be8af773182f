"""NoMaD training samples from recorded trajectories (as NoMaD's ``ViNT_Dataset``).

A sample at step t of a trajectory holds: the context frames t-C..t (C = 3), the next T = 8
positions in the robot frame at t (in NoMaD units of ``max_v / rate`` metres, turned into
normalised per-step deltas as NoMaD's data config), a goal frame 0..``max_dist`` steps ahead with
that distance as the label, and with probability ``negative_prob`` a negative: a goal frame from
another trajectory whose action loss is masked out (distance label = ``max_dist``).

With ``labels`` (expert data, :mod:`odg.training.expert_data`) the T positions are the stored
expert rollout of each step (metres, robot frame: DART's label) instead of the positions the
recorded, possibly perturbed, robot went on to reach.

With ``pad_start`` the first C steps of a trajectory are samples too, their context padded with
the first frame, as the deployment runtime fills its context (:mod:`odg.policy.runtime`). Only
these samples see the shared start view of the several routes (goals) driven from one start, so
only they carry the data's multimodality into a label; NoMaD's ``ViNT_Dataset`` starts after the
context, as ``pad_start=False`` (v1, v2) does.

With ``alt_labels`` (N, K, T, 2) (v4 data: the expert's rollouts from the same pose toward K
other goals) and ``explore_alternatives``, a goal-masked sample's label is drawn uniformly among
its own and its finite alternatives: with no goal, every route the expert could have taken from
that view is a right answer, which is what NoMaD's undirected exploration mode models. A
goal-conditioned sample keeps its own label (the goal frame lies on its own route).

With ``alt_goal_frames`` (v5 data: each alternative's goal view, ``alt_goal_idx`` (N, K) into it,
``alt_goal_steps`` (N, K) its route length in steps) and ``goal_alternatives = p``, a share p of the
goal-conditioned samples that have one take an alternative as goal instead: its goal view as the
goal image, its label as the action, its route length (clipped to ``max_dist``) as the distance.
One view then comes with several goals, each with its own future, so the goal image is the only
way to tell them apart: without these samples the own route's goal frame adds little that the
context does not already say (v4: goal-masked, the goal trials pass 6/10; goal-conditioned 4/10).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from odg.policy.actions import get_delta, normalize_deltas
from odg.policy.preprocess import IMAGENET_MEAN, IMAGENET_STD


def relative_pose(poses: np.ndarray, t: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Pose (..., 3) of ``poses[g]`` in the robot frame of ``poses[t]`` (index arrays that
    broadcast): x ahead, y left (m), and the heading difference wrapped to (-pi, pi]."""
    x0, y0, th = poses[t, 0], poses[t, 1], poses[t, 2]
    dx, dy = poses[g, 0] - x0, poses[g, 1] - y0
    c, s = np.cos(th), np.sin(th)
    dth = np.angle(np.exp(1j * (poses[g, 2] - th)))
    return np.stack([c * dx + s * dy, -s * dx + c * dy, dth], -1)


@dataclass(frozen=True)
class SampleSpec:
    context_size: int = 3
    horizon: int = 8
    max_dist: int = 20
    negative_prob: float = 0.1
    metres_per_unit: float = 0.31 / 4.0  # max_v / rate, as NoMaD's deployment
    pad_start: bool = False  # samples at t < C with the first frame repeated as context
    explore_alternatives: bool = False  # goal-masked samples draw their label among own + alt_labels
    goal_alternatives: float = 0.0  # share of goal-conditioned samples whose goal is an alternative's goal view


class TrajectoryDataset:
    """Index of valid steps over arrays ``frames`` (N,96,96,3) uint8, ``poses`` (N,3), ``traj_ids``."""

    def __init__(self, frames: np.ndarray, poses: np.ndarray, traj_ids: np.ndarray, spec: SampleSpec = SampleSpec(),
                 trajectories: np.ndarray | None = None, labels: np.ndarray | None = None,
                 alt_labels: np.ndarray | None = None, alt_goal_frames: np.ndarray | None = None,
                 alt_goal_idx: np.ndarray | None = None, alt_goal_steps: np.ndarray | None = None):
        self.frames, self.poses, self.traj_ids, self.spec = frames, poses.astype(np.float64), traj_ids, spec
        if labels is not None and labels.shape[1] < spec.horizon:
            raise ValueError(f"labels hold {labels.shape[1]} positions per step, the horizon is {spec.horizon}")
        if spec.explore_alternatives and (alt_labels is None or labels is None):
            raise ValueError("explore_alternatives needs labels and alt_labels (v4 data: make_dataset.py --alt-goals)")
        if spec.goal_alternatives > 0 and (alt_goal_frames is None or alt_labels is None or labels is None):
            raise ValueError("goal_alternatives needs labels, alt_labels and alt_goal_frames "
                             "(v5 data: make_dataset.py --alt-goals K --alt-goal-frames)")
        self.labels = labels
        self.alt_labels = alt_labels if spec.explore_alternatives or spec.goal_alternatives > 0 else None
        self.alt_goal_frames = alt_goal_frames if spec.goal_alternatives > 0 else None
        self.alt_goal_idx, self.alt_goal_steps = alt_goal_idx, alt_goal_steps
        change = np.flatnonzero(np.diff(traj_ids)) + 1
        starts = np.concatenate([[0], change])
        ends = np.concatenate([change, [len(traj_ids)]])
        keep = np.ones(len(starts), bool) if trajectories is None else np.isin(traj_ids[starts], trajectories)
        self.starts, self.ends = starts[keep], ends[keep]
        idx, owner = [], []
        for k, (s, e) in enumerate(zip(self.starts, self.ends)):
            t = np.arange(s if spec.pad_start else s + spec.context_size, e - spec.horizon)
            idx.append(t)
            owner.append(np.full(len(t), k))
        self.index = np.concatenate(idx) if idx else np.zeros(0, int)
        self.owner = np.concatenate(owner) if owner else np.zeros(0, int)

    def __len__(self) -> int:
        return len(self.index)

    def actions(self, t: np.ndarray, alt: np.ndarray | None = None) -> np.ndarray:
        """Normalised deltas (B, T, 2) of the next T positions in the robot frame at t (with
        ``alt``, rows where it is >= 0 take that alternative label instead of their own)."""
        T, mpu = self.spec.horizon, self.spec.metres_per_unit
        if self.labels is not None:
            pos = self.labels[t, :T].astype(np.float64)
            if alt is not None and (alt >= 0).any():
                r = np.flatnonzero(alt >= 0)
                pos[r] = self.alt_labels[t[r], alt[r], :T]
            return normalize_deltas(get_delta(pos / mpu)).astype(np.float32)
        pos = relative_pose(self.poses, t[:, None], t[:, None] + np.arange(1, T + 1)[None])[..., :2] / mpu
        return normalize_deltas(get_delta(pos)).astype(np.float32)

    def context(self, rows: np.ndarray) -> np.ndarray:
        """The context frames (B, C+1, 96, 96, 3) uint8 of dataset rows ``rows``, oldest first; the
        trajectory's first frame repeats where the context would reach before it."""
        t, k = self.index[rows], self.owner[rows]
        ctx = np.maximum(t[:, None] + np.arange(-self.spec.context_size, 1)[None], self.starts[k][:, None])
        return self.frames[ctx]

    def batch(self, rows: np.ndarray, rng: np.random.Generator, goal_mask_prob: float = 0.5) -> dict[str, torch.Tensor]:
        """A training batch for dataset rows ``rows`` (uint8 images; see :func:`normalize_images`)."""
        sp = self.spec
        t = self.index[rows]
        k = self.owner[rows]
        obs = self.context(rows)
        end = self.ends[k] - 1
        dist = np.minimum(rng.integers(0, sp.max_dist + 1, len(t)), end - t)
        goal_idx = t + dist
        negative = rng.random(len(t)) < sp.negative_prob
        if negative.any() and len(self.starts) > 1:
            other = (k[negative] + rng.integers(1, len(self.starts), negative.sum())) % len(self.starts)
            goal_idx[negative] = rng.integers(self.starts[other], self.ends[other])
            dist[negative] = sp.max_dist
        else:
            negative[:] = False
        goal_mask = (rng.random(len(t)) < goal_mask_prob).astype(np.int64)
        goal = self.frames[goal_idx]
        alt = None
        if sp.explore_alternatives:  # a goal-masked sample: own or a finite alternative, uniformly
            ok = np.isfinite(self.alt_labels[t][:, :, :, 0]).all(-1)  # (B, K)
            alt = _pick(ok, rng, own=True)
            alt[(goal_mask == 0) | negative] = -1
        if self.alt_goal_frames is not None:  # a goal-conditioned sample: some take an alternative's goal
            gi = self.alt_goal_idx[t]
            ok = (gi >= 0) & np.isfinite(self.alt_labels[t][:, :, :, 0]).all(-1)
            pick = _pick(ok, rng, own=False)
            use = (goal_mask == 0) & ~negative & (pick >= 0) & (rng.random(len(t)) < sp.goal_alternatives)
            if alt is None:
                alt = np.full(len(t), -1)
            r = np.flatnonzero(use)
            alt[r] = pick[r]
            goal[r] = self.alt_goal_frames[gi[r, pick[r]]]
            dist[r] = np.minimum(np.rint(self.alt_goal_steps[t[r], pick[r]]), sp.max_dist).astype(dist.dtype)
        return {
            "obs": torch.from_numpy(np.ascontiguousarray(obs)),
            "goal": torch.from_numpy(np.ascontiguousarray(goal)),
            "actions": torch.from_numpy(self.actions(t, alt)),
            "distance": torch.from_numpy(dist.astype(np.float32)),
            "action_mask": torch.from_numpy((~negative).astype(np.float32)),
            "goal_mask": torch.from_numpy(goal_mask),
        }


def _pick(ok: np.ndarray, rng: np.random.Generator, own: bool) -> np.ndarray:
    """Per row of ``ok`` (B, K), a uniformly drawn column where ``ok`` holds, or -1: with ``own``
    the row's own label is one more choice (-1), else -1 only where no column holds."""
    n = ok.sum(1)
    choice = np.floor(rng.random(len(ok)) * (n + own)).astype(int) - int(own)
    order = np.argsort(~ok, axis=1, kind="stable")  # the valid columns first
    out = order[np.arange(len(ok)), np.clip(choice, 0, ok.shape[1] - 1)]
    return np.where((choice >= 0) & (n > 0), out, -1)


def normalize_images(x: torch.Tensor) -> torch.Tensor:
    """uint8 (B, N, H, W, 3) -> float (B, 3N, H, W), ImageNet-normalised, frames oldest first."""
    if x.ndim == 4:
        x = x[:, None]
    b, n, h, w, _ = x.shape
    x = x.permute(0, 1, 4, 2, 3).float().div_(255.0)
    mean = torch.tensor(IMAGENET_MEAN).view(1, 1, 3, 1, 1)
    std = torch.tensor(IMAGENET_STD).view(1, 1, 3, 1, 1)
    return ((x - mean) / std).reshape(b, n * 3, h, w)
