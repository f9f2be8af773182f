"""Depth as a real camera measures it (stereo, or time-of-flight): noisy in depth, with holes.

Pure numpy on a depth image (metres, planar z). The model (per frame, ``rng`` drawn in a fixed
order whichever factor is zero):

* **Disparity noise.** A stereo camera measures disparity d = f b / z; an error σ_d (pixels) in
  d is an error σ_z = z² σ_d / (f b) in depth (first order), so the error grows with the square
  of the range. ``f`` is the camera's own focal length in pixels (its intrinsics), ``b`` the
  baseline. A time-of-flight camera's error is about constant in range instead (``range_std_m``);
  the two add in quadrature. Each valid pixel gets z + σ_z ε, ε ~ N(0, 1).
* **No return** (depth 0, what the OAK-D reports): beyond ``max_range_m``, nearer than
  ``min_range_m``, and where nothing was hit.
* **Edge dropout.** Stereo matching fails next to depth discontinuities (occlusion: the
  left-right check rejects them): a pixel whose 4-neighbour depth differs by more than
  ``edge_rel_jump`` of its own depth is dropped with probability ``edge_dropout``.
* **Low-texture dropout.** Stereo finds no match on uniform surfaces, in patches: a random
  field on a grid of ``patch_px`` pixels is thresholded so that a fraction ``lowtex_dropout``
  of the patches are dropped.
* **Speckle.** A fraction ``speckle`` of the pixels get a false depth drawn uniformly between
  ``min_range_m`` and their true depth (a mismatch always lands nearer: a larger disparity).
* **The camera's median filter** (``median_px`` 3 or 5; 0: off), applied last, as the OAK-D's
  on-device post-processing does (DepthAI's ``MedianFilter.KERNEL_3x3/5x5``): on disparity, where
  a hole (0) is the far end, so a window half in a hole moves a pixel farther, never nearer (a
  median on depth would pull floor pixels next to a hole up into obstacles). It removes isolated
  false matches and small holes. OpenCV's ``medianBlur`` (float32 supports 3 and 5).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from odg.errors import OdgError

__all__ = ["StereoDepthNoise", "stereo_depth", "depth_sigma"]


@dataclass(frozen=True)
class StereoDepthNoise:
    """Error levels of a stereo depth camera (all 0 / inf: ideal depth)."""

    baseline_m: float = 0.075  # OAK-D: 7.5 cm between the stereo pair
    disparity_std_px: float = 0.0  # σ_d at the camera's own resolution (its intrinsics' f)
    range_std_m: float = 0.0  # a range-independent depth error (time-of-flight cameras)
    min_range_m: float = 0.0  # nearer than this: no return (0)
    max_range_m: float | None = None  # farther than this: no return (0); None: no limit
    edge_dropout: float = 0.0  # probability that a pixel at a depth discontinuity has no return
    edge_rel_jump: float = 0.05  # a neighbour this much nearer or farther (relative) marks an edge
    lowtex_dropout: float = 0.0  # fraction of the image's patches with no stereo match
    patch_px: int = 8  # the side of a low-texture patch in pixels
    speckle: float = 0.0  # fraction of pixels with a false, nearer depth
    median_px: int = 0  # the camera's own median filter, 3 or 5 px (0: off)

    def __post_init__(self):
        for k in ("edge_dropout", "lowtex_dropout", "speckle"):
            v = getattr(self, k)
            if not 0.0 <= v <= 1.0:
                raise OdgError(f"sensors: {k} is a fraction in [0, 1], got {v}")
        if self.median_px not in (0, 3, 5):
            raise OdgError(f"sensors: median_px is 0 (off), 3 or 5, got {self.median_px}")
        if self.baseline_m <= 0 or self.disparity_std_px < 0 or self.range_std_m < 0 or self.patch_px < 1:
            raise OdgError(f"sensors: baseline_m > 0, disparity_std_px >= 0, patch_px >= 1 (got {self})")

    @property
    def ideal(self) -> bool:
        return (self.disparity_std_px == 0 and self.range_std_m == 0 and self.min_range_m <= 0 and self.max_range_m is None
                and self.edge_dropout == 0 and self.lowtex_dropout == 0 and self.speckle == 0
                and self.median_px == 0)

    def scaled(self, k: float) -> "StereoDepthNoise":
        """Every error level times ``k`` (fractions clipped to 1; the ranges are not errors)."""
        from dataclasses import replace

        return replace(self, disparity_std_px=self.disparity_std_px * k, range_std_m=self.range_std_m * k,
                       edge_dropout=min(1.0, self.edge_dropout * k),
                       lowtex_dropout=min(1.0, self.lowtex_dropout * k), speckle=min(1.0, self.speckle * k))


def depth_sigma(z: np.ndarray | float, fx: float, noise: StereoDepthNoise) -> np.ndarray | float:
    """σ_z = sqrt((z² σ_d / (f b))² + σ_r²): a disparity error σ_d at range z, and the
    range-independent error σ_r."""
    stereo = np.square(z) * noise.disparity_std_px / (fx * noise.baseline_m)
    return np.sqrt(np.square(stereo) + noise.range_std_m ** 2) if noise.range_std_m else stereo


def _edges(z: np.ndarray, rel: float) -> np.ndarray:
    """Pixels with a 4-neighbour more than ``rel`` of their depth nearer or farther."""
    e = np.zeros(z.shape, dtype=bool)
    with np.errstate(invalid="ignore"):
        dv = np.abs(np.diff(z, axis=0)) > rel * np.minimum(z[1:], z[:-1])
        dh = np.abs(np.diff(z, axis=1)) > rel * np.minimum(z[:, 1:], z[:, :-1])
    e[1:] |= dv
    e[:-1] |= dv
    e[:, 1:] |= dh
    e[:, :-1] |= dh
    return e


def stereo_depth(depth: np.ndarray, fx: float, noise: StereoDepthNoise, rng: np.random.Generator) -> tuple[np.ndarray, float]:
    """The frame ``depth`` as the stereo camera ``noise`` would measure it, and the fraction of
    its pixels left with no return (0). The draws are made in one fixed order."""
    z = np.asarray(depth, dtype=np.float32)
    h, w = z.shape
    hit = np.isfinite(z) & (z > 0)
    zt = np.where(hit, z, np.float32(0))
    eps = rng.standard_normal((h, w)).astype(np.float32)
    u_edge = rng.random((h, w))
    ph, pw = -(-h // noise.patch_px), -(-w // noise.patch_px)
    u_patch = rng.random((ph, pw))
    u_speckle = rng.random((h, w))
    u_false = rng.random((h, w)).astype(np.float32)

    out = zt + depth_sigma(zt, fx, noise).astype(np.float32) * eps
    drop = ~hit | (zt < noise.min_range_m)
    if noise.max_range_m is not None:
        drop |= zt > noise.max_range_m
    if noise.edge_dropout > 0:
        drop |= _edges(np.where(hit, z, np.float32(np.inf)), noise.edge_rel_jump) & (u_edge < noise.edge_dropout)
    if noise.lowtex_dropout > 0:
        patches = np.repeat(np.repeat(u_patch < noise.lowtex_dropout, noise.patch_px, 0), noise.patch_px, 1)
        drop |= patches[:h, :w]
    if noise.speckle > 0:
        sp = (u_speckle < noise.speckle) & ~drop
        lo = np.float32(max(noise.min_range_m, 0.0))
        out = np.where(sp, lo + u_false * np.maximum(zt - lo, 0), out)
    out = np.where(drop | (out <= 0), np.float32(0), out).astype(np.float32)
    if noise.median_px:  # on disparity (∝ 1/z), where a hole (0) is the far end, as the device filters
        disp = cv2.medianBlur(np.where(out > 0, np.float32(1) / np.maximum(out, np.float32(1e-6)), np.float32(0)),
                              noise.median_px)
        out = np.where(disp > 0, np.float32(1) / np.maximum(disp, np.float32(1e-12)), np.float32(0)).astype(np.float32)
    return out, float(np.mean(out == 0))
