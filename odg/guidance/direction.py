"""Direction cost of ODG-NoMaD (paper §3.3.1, Eq. 6).

    F_dir(a) = -w * sum_i  delta_i . d_hat / (||delta_i|| + eps)

on the metric per-step displacements delta_i of every sample (Eq. 3-4). The cosine form rotates
each step toward d_hat without lengthening it. Summed over samples, so every sample is steered
independently.
"""

from __future__ import annotations

import torch

from odg.guidance.base import CostGuidance, GuidanceTarget


class DirectionGuidance(CostGuidance):
    def __init__(self, weight: float = 0.05, step_size: float = 1.0, guide_steps: int = 3, eps: float = 1e-3):
        super().__init__(step_size=step_size, guide_steps=guide_steps)
        self.weight = float(weight)
        self.eps = float(eps)

    def cost(self, positions_m: torch.Tensor, deltas_m: torch.Tensor, target: GuidanceTarget) -> torch.Tensor:
        d = torch.as_tensor(target.direction, dtype=deltas_m.dtype)
        cos = (deltas_m @ d) / (deltas_m.norm(dim=-1) + self.eps)
        return -self.weight * cos.sum()
