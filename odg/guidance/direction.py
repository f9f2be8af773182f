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
    def __init__(self, weight: float = 0.05, step_size: float = 1.0, guide_steps: int = 3, eps: float = 1e-3, autograd: bool = False):
        super().__init__(step_size=step_size, guide_steps=guide_steps, autograd=autograd)
        self.weight = float(weight)
        self.eps = float(eps)

    def cost(self, positions_m: torch.Tensor, deltas_m: torch.Tensor, target: GuidanceTarget) -> torch.Tensor:
        d = torch.as_tensor(target.direction, dtype=deltas_m.dtype)
        cos = (deltas_m @ d) / (deltas_m.norm(dim=-1) + self.eps)
        return -self.weight * cos.sum()

    def cost_grad(self, positions_m, deltas_m, target):
        """dF/ddelta_i = -w [d / (n+eps) - (delta.d) delta / (n (n+eps)^2)], n = ||delta_i||
        (0 for the second term at n = 0, as autograd's norm subgradient)."""
        d = torch.as_tensor(target.direction, dtype=deltas_m.dtype)
        n = deltas_m.norm(dim=-1, keepdim=True)
        den = n + self.eps
        dot = deltas_m @ d
        unit = deltas_m / n.clamp_min(1e-30)
        g = d / den - (dot.unsqueeze(-1) / den**2) * unit
        return None, -self.weight * g
