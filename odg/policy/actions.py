"""NoMaD action space: normalised per-step waypoint deltas.

The policy predicts T=8 per-step deltas normalised to [-1, 1] with the official data-config
action stats (``train/vint_train/data/data_config.yaml``): ``min = [-2.5, -4]``,
``max = [5, 4]``, in NoMaD units (metres / (max_v / frame_rate), i.e. "robot steps").

* Eq. 3 (unnormalise):  delta = 1/2 (a + 1) * (max - min) + min
* Eq. 4 (positions):    p_t = sum_{i<=t} delta_i   (cumsum over the horizon)

All functions accept NumPy arrays or torch tensors (last axis = 2); the torch paths are
differentiable, so guidance costs can back-propagate through positions to a.
"""

from __future__ import annotations

from typing import TypeVar, Union

import numpy as np
import torch

__all__ = [
    "ACTION_MIN",
    "ACTION_MAX",
    "get_delta",
    "normalize_deltas",
    "unnormalize",
    "unnormalize_slope",
    "to_positions",
    "to_metres",
    "metres_per_unit",
]

ACTION_MIN = (-2.5, -4.0)
ACTION_MAX = (5.0, 4.0)

Array = Union[np.ndarray, torch.Tensor]
A = TypeVar("A", np.ndarray, torch.Tensor)


_TORCH_STATS: dict = {}  # (dtype, device) -> (min, max); built once: these run inside every guidance step


def _stats(like: Array) -> tuple[Array, Array]:
    if isinstance(like, torch.Tensor):
        dt = like.dtype if like.is_floating_point() else torch.float32
        key = (dt, like.device)
        if key not in _TORCH_STATS:
            _TORCH_STATS[key] = (torch.tensor(ACTION_MIN, dtype=dt, device=like.device),
                                 torch.tensor(ACTION_MAX, dtype=dt, device=like.device))
        return _TORCH_STATS[key]
    return np.asarray(ACTION_MIN, dtype=np.float64), np.asarray(ACTION_MAX, dtype=np.float64)


def get_delta(positions: A) -> A:
    """Per-step deltas of a (..., T, 2) waypoint sequence starting at the origin
    (official ``get_delta``: prepend a zero waypoint, then difference)."""
    if isinstance(positions, torch.Tensor):
        zero = torch.zeros_like(positions[..., :1, :])
        return torch.diff(torch.cat([zero, positions], dim=-2), dim=-2)
    positions = np.asarray(positions)
    zero = np.zeros_like(positions[..., :1, :])
    return np.diff(np.concatenate([zero, positions], axis=-2), axis=-2)


def normalize_deltas(deltas: A) -> A:
    """Deltas (NoMaD units) -> a in [-1, 1] (inverse of Eq. 3; not clipped)."""
    lo, hi = _stats(deltas)
    return 2.0 * (deltas - lo) / (hi - lo) - 1.0


def unnormalize(a: A) -> A:
    """Eq. 3: delta = 1/2 (a + 1) * (max - min) + min. Differentiable for tensors."""
    lo, hi = _stats(a)
    return 0.5 * (a + 1.0) * (hi - lo) + lo


def unnormalize_slope(like: Array) -> Array:
    """d delta / d a of Eq. 3, per action dimension: (max - min) / 2 (constant, the map is affine)."""
    lo, hi = _stats(like)
    return 0.5 * (hi - lo)


def to_positions(a: A) -> A:
    """Eq. 4: waypoints = cumsum over the horizon of the unnormalised deltas, (..., T, 2)."""
    d = unnormalize(a)
    if isinstance(d, torch.Tensor):
        return torch.cumsum(d, dim=-2)
    return np.cumsum(d, axis=-2)


def metres_per_unit(max_v: float, frame_rate: float) -> float:
    """NoMaD deployment scale: one action unit = max_v / frame_rate metres."""
    return float(max_v) / float(frame_rate)


def to_metres(positions: A, metres_per_unit: float) -> A:
    """Scale positions (or deltas) from NoMaD units to metres."""
    return positions * metres_per_unit
