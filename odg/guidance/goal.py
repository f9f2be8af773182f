"""Point-goal cost of the NaviDiffusor baseline (paper §4.1.3).

    F_goal(a) = w * sum_samples || g - p_T ||

on the metric last waypoint p_T (Eq. 3-4) of every sample, g the active intermediate path point
(finally the goal B) in the body frame. Same update rule (Eq. 5) and steps as the direction cost.
"""

from __future__ import annotations

import torch

from odg.guidance.base import CostGuidance, GuidanceTarget


class GoalGuidance(CostGuidance):
    def __init__(self, weight: float = 0.05, step_size: float = 1.0, guide_steps: int = 3, autograd: bool = False):
        super().__init__(step_size=step_size, guide_steps=guide_steps, autograd=autograd)
        self.weight = float(weight)

    def cost(self, positions_m: torch.Tensor, deltas_m: torch.Tensor, target: GuidanceTarget) -> torch.Tensor:
        g = torch.as_tensor(target.waypoint, dtype=positions_m.dtype)
        return self.weight * (positions_m[:, -1] - g).norm(dim=-1).sum()

    def cost_grad(self, positions_m, deltas_m, target):
        """dF/dp_T = w (p_T - g) / ||p_T - g|| (0 at p_T = g), zero for the other waypoints."""
        g = torch.as_tensor(target.waypoint, dtype=positions_m.dtype)
        r = positions_m[:, -1] - g
        gp = torch.zeros_like(positions_m)
        gp[:, -1] = self.weight * r / r.norm(dim=-1, keepdim=True).clamp_min(1e-30)
        return gp, None
