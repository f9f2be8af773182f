"""Cost guidance between denoising steps (paper Eq. 5).

A guidance variant is one subclass of :class:`CostGuidance` that implements :meth:`cost` on
metric waypoints, plus one YAML file in ``conf/guidance/``. Per control cycle the episode loop
calls :meth:`bind` with the cycle's :class:`GuidanceTarget`; the bound object's ``apply`` is what
the sampler calls on a_k during the final ``guide_steps`` denoising steps:

    a_k <- clip(a_k - eta * grad_a F(a_k), -1, 1)                                    (Eq. 5)

The gradient is of the cost alone, by autograd through Eq. 3-4 (``odg.policy.actions``); the
network is never differentiated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from odg.policy.actions import to_positions


@dataclass(frozen=True)
class GuidanceTarget:
    """What a cost may aim at this cycle, in the robot body frame (x forward, y left)."""

    direction: np.ndarray  # unit desired direction d_hat (or the selector's d_trav)
    waypoint: np.ndarray  # active path point, metres
    metres_per_unit: float  # NoMaD units -> metres (max_v / rate)


class CostGuidance:
    """Base class: subclasses define ``cost(positions_m, deltas_m, target) -> scalar tensor``."""

    def __init__(self, step_size: float = 1.0, guide_steps: int = 3):
        if step_size < 0 or guide_steps < 0:
            raise ValueError("guidance step_size and guide_steps must be >= 0")
        self.step_size = float(step_size)
        self.guide_steps = int(guide_steps)

    def cost(self, positions_m: torch.Tensor, deltas_m: torch.Tensor, target: GuidanceTarget) -> torch.Tensor:
        raise NotImplementedError

    def value(self, a: torch.Tensor, target: GuidanceTarget) -> torch.Tensor:
        """F(a) for normalised actions a (S, T, 2)."""
        pos = to_positions(a) * target.metres_per_unit  # Eq. 3-4, metres
        deltas = torch.diff(torch.cat([torch.zeros_like(pos[:, :1]), pos], dim=1), dim=1)
        return self.cost(pos, deltas, target)

    def step(self, a_k: torch.Tensor, target: GuidanceTarget) -> torch.Tensor:
        """Eq. 5 on a_k."""
        with torch.enable_grad():
            a = a_k.detach().clone().requires_grad_(True)
            (grad,) = torch.autograd.grad(self.value(a, target), a)
        return (a_k.detach() - self.step_size * grad).clamp(-1.0, 1.0)

    def bind(self, target: GuidanceTarget) -> "BoundGuidance":
        return BoundGuidance(self, target)

    @property
    def active(self) -> bool:
        return self.guide_steps > 0 and self.step_size > 0


@dataclass
class BoundGuidance:
    """A guidance with this cycle's target: the sampler's ``Guidance`` protocol."""

    guidance: CostGuidance
    target: GuidanceTarget

    def apply(self, a_k: torch.Tensor) -> torch.Tensor:
        return self.guidance.step(a_k, self.target)


class NoGuidance(CostGuidance):
    """NoMaD's plain exploration sampling: no cost, nothing applied."""

    def __init__(self, **_):
        super().__init__(step_size=0.0, guide_steps=0)

    def cost(self, positions_m, deltas_m, target):
        return positions_m.sum() * 0.0
