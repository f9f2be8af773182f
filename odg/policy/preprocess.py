"""Official NoMaD deployment preprocessing (``deployment/src/utils.py::transform_images``).

Each RGB frame is resized to 96x96 (the official code uses PIL ``resize``, bicubic; we use
``torch.nn.functional.interpolate(mode="bicubic", antialias=True)`` and clamp to [0, 1], which
approximates it), scaled to [0, 1], ImageNet mean/std normalised, and the frames are
concatenated on the channel axis, oldest first: (1, 3*N, 96, 96).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import torch
import torch.nn.functional as F

__all__ = ["IMAGENET_MEAN", "IMAGENET_STD", "IMAGE_SIZE", "resize_unit", "frame_to_tensor", "transform_frames"]

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)
IMAGE_SIZE = (96, 96)  # (width, height) as in nomad.yaml; square, so the order is moot


def resize_unit(x: torch.Tensor, image_size: tuple[int, int] = IMAGE_SIZE) -> torch.Tensor:
    """(B, 3, H, W) images in [0, 1] -> (B, 3, h, w): bicubic, antialiased, clamped to [0, 1]
    (the one resize shared by deployment and the training data)."""
    w, h = image_size
    if x.shape[-2:] != (h, w):
        x = F.interpolate(x, size=(h, w), mode="bicubic", align_corners=False, antialias=True).clamp(0.0, 1.0)
    return x


def frame_to_tensor(frame: np.ndarray | torch.Tensor, image_size: tuple[int, int] = IMAGE_SIZE) -> torch.Tensor:
    """One HxWx3 RGB frame (uint8 0..255, or float in [0, 1]) -> normalised tensor (3, h, w)."""
    x = torch.as_tensor(np.ascontiguousarray(frame) if isinstance(frame, np.ndarray) else frame)
    if x.ndim != 3 or x.shape[-1] != 3:
        raise ValueError(f"expected an HxWx3 RGB frame, got shape {tuple(x.shape)}")
    is_float = torch.is_floating_point(x)
    x = x.permute(2, 0, 1).unsqueeze(0).float()
    if not is_float:  # uint8 0..255; float frames are taken as already in [0, 1]
        x = x / 255.0
    x = resize_unit(x, image_size)
    mean = torch.tensor(IMAGENET_MEAN).view(1, 3, 1, 1)
    std = torch.tensor(IMAGENET_STD).view(1, 3, 1, 1)
    return ((x - mean) / std)[0]


def transform_frames(
    frames: Sequence[np.ndarray] | np.ndarray, image_size: tuple[int, int] = IMAGE_SIZE
) -> torch.Tensor:
    """Frames (oldest first; a single frame allowed) -> (1, 3*N, h, w) float32 tensor.

    For NoMaD's observation pass the context_size+1 = 4 latest frames; for the goal one frame.
    """
    if isinstance(frames, np.ndarray) and frames.ndim == 3:
        frames = [frames]
    return torch.cat([frame_to_tensor(f, image_size) for f in frames], dim=0).unsqueeze(0)
