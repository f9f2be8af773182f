"""What training and goal-pose pretraining share: the recipe's model layout, the goal token's
modules, the train/validation split by trajectory and the resumed curve's truncation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch


def prepare_model(model, recipe: str):
    """The training recipe's model layout; the loss and the parameters are the same in both.

    ``fast`` (measured by ``benchmarks/bench_train.py``; the profile of an eager step is ~35 %
    elementwise ops and ~45 % convolutions): efficientnet_pytorch's plain ``Swish`` instead of its
    ``MemoryEfficientSwish`` autograd function (the same x·σ(x), whose custom backward recomputes
    σ in Python-level ops), channels-last weights and images for the convolutions, and the
    symmetric "same" paddings folded into the convolutions (a ``ZeroPad2d`` followed by an
    unpadded conv is the conv with that padding: one copy less forward and backward). The data
    loading is ~0.2 % of a step (numpy fancy indexing), so it stays on the main thread; neither
    ``torch.compile`` (no gain here) nor bf16 autocast (slower on this CPU, and a different loss)
    is used.
    """
    if recipe == "eager":
        return model
    if recipe != "fast":
        raise ValueError(f"recipe must be fast or eager, not {recipe!r}")
    for enc in (model.vision_encoder.obs_encoder, model.vision_encoder.goal_encoder):
        enc.set_swish(memory_efficient=False)
        for mod in enc.modules():
            pad = getattr(mod, "static_padding", None)
            if isinstance(pad, torch.nn.ZeroPad2d):
                left, right, top, bottom = pad.padding
                if left == right and top == bottom:
                    mod.padding = (top, left)
                    mod.static_padding = torch.nn.Identity()
    return model.to(memory_format=torch.channels_last)


def _goal_modules(model) -> list[torch.nn.Module]:
    """The modules that make the goal token: the obs+goal EfficientNet and its compression."""
    return [model.vision_encoder.goal_encoder, model.vision_encoder.compress_goal_enc]


def _train_mode(model, frozen: list[torch.nn.Module]) -> None:
    """Training mode, except the ``frozen`` modules (no dropout or drop-connect on a fixed encoder)."""
    model.train()
    for m in frozen:
        m.eval()


def truncate_curve(path: Path, step: int) -> int:
    """Drop the rows of a resumed run's ``curve.csv`` past the saved ``step`` (a run killed between
    two saves has flushed rows that its resume trains again); returns how many were dropped."""
    lines = path.read_text().splitlines(keepends=True)
    keep = lines[:1] + [ln for ln in lines[1:] if ln.strip() and int(ln.split(",", 1)[0]) <= step]
    if len(keep) != len(lines):
        path.write_text("".join(keep))
    return len(lines) - len(keep)


def _split(traj_ids: np.ndarray, val_fraction: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    ids = np.unique(traj_ids)
    rng = np.random.default_rng(seed)
    rng.shuffle(ids)
    n_val = max(1, int(round(len(ids) * val_fraction))) if len(ids) > 1 else 0
    return np.sort(ids[n_val:]), np.sort(ids[:n_val])
