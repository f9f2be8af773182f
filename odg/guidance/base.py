"""Cost guidance between denoising steps (paper Eq. 5).

A guidance variant is one subclass of :class:`CostGuidance` that implements :meth:`cost` on
metric waypoints, plus one YAML file in ``conf/guidance/``. Per control cycle the episode loop
calls :meth:`bind` with the cycle's :class:`GuidanceTarget`; the bound object's ``apply`` is what
the sampler calls on a_k during the final ``guide_steps`` denoising steps:

    a_k <- clip(a_k - eta * grad_a F(a_k), -1, 1)                                    (Eq. 5)

The gradient is of the cost alone; the network is never differentiated. By default it is
autograd through Eq. 3-4 (``odg.policy.actions``). A variant may also give the closed-form
partial derivatives of its cost (:meth:`CostGuidance.cost_grad`); the base class then applies
the chain rule of Eq. 3-4 itself, which is ~5x cheaper than building an autograd graph per
step (``tests/test_guidance_grad.py`` checks each closed form against autograd).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from odg.policy.actions import to_positions, unnormalize, unnormalize_slope


@dataclass(frozen=True)
class GuidanceTarget:
    """What a cost may aim at this cycle, in the robot body frame (x forward, y left)."""

    direction: np.ndarray  # unit desired direction d_hat (or the selector's d_trav)
    waypoint: np.ndarray  # active path point, metres
    metres_per_unit: float  # NoMaD units -> metres (max_v / rate)


class CostGuidance:
    """Base class: subclasses define ``cost(positions_m, deltas_m, target) -> scalar tensor``."""

    def __init__(self, step_size: float = 1.0, guide_steps: int = 3, autograd: bool = False):
        """``autograd=True`` ignores any closed form (reproduces, bit for bit with
        ``policy.engine=exact``, runs made before the closed forms existed)."""
        if step_size < 0 or guide_steps < 0:
            raise ValueError("guidance step_size and guide_steps must be >= 0")
        self.step_size = float(step_size)
        self.guide_steps = int(guide_steps)
        self.autograd = bool(autograd)

    def cost(self, positions_m: torch.Tensor, deltas_m: torch.Tensor, target: GuidanceTarget) -> torch.Tensor:
        raise NotImplementedError

    def cost_grad(self, positions_m: torch.Tensor, deltas_m: torch.Tensor, target: GuidanceTarget):
        """Optional closed form: ``(dF/dpositions, dF/ddeltas)`` (either may be None), or None
        (the default) to use autograd of :meth:`cost`."""
        return None

    def value(self, a: torch.Tensor, target: GuidanceTarget) -> torch.Tensor:
        """F(a) for normalised actions a (S, T, 2)."""
        pos = to_positions(a) * target.metres_per_unit  # Eq. 3-4, metres
        deltas = torch.diff(torch.cat([torch.zeros_like(pos[:, :1]), pos], dim=1), dim=1)
        return self.cost(pos, deltas, target)

    def gradient(self, a: torch.Tensor, target: GuidanceTarget) -> torch.Tensor:
        """grad_a F(a), (S, T, 2): closed form when :meth:`cost_grad` gives one, else autograd."""
        a = a.detach()
        if not self.autograd and type(self).cost_grad is not CostGuidance.cost_grad:
            deltas = unnormalize(a) * target.metres_per_unit  # Eq. 3, metres
            grads = self.cost_grad(torch.cumsum(deltas, dim=1), deltas, target)  # Eq. 4
            if grads is not None:
                return self._chain_rule(a, grads, unnormalize_slope(a) * target.metres_per_unit)
        with torch.enable_grad():
            x = a.clone().requires_grad_(True)
            (g,) = torch.autograd.grad(self.value(x, target), x)
        return g

    @staticmethod
    def _chain_rule(a: torch.Tensor, grads, scale: torch.Tensor) -> torch.Tensor:
        g_pos, g_delta = grads
        # chain rule of Eq. 4 (p_t = sum_{i<=t} delta_i) and Eq. 3 (delta = 1/2 (a+1)(max-min) + min)
        total = torch.zeros_like(a) if g_delta is None else g_delta
        if g_pos is not None:
            total = total + torch.flip(torch.cumsum(torch.flip(g_pos, (1,)), dim=1), (1,))
        return total * scale

    def step(self, a_k: torch.Tensor, target: GuidanceTarget) -> torch.Tensor:
        """Eq. 5 on a_k."""
        return (a_k.detach() - self.step_size * self.gradient(a_k, target)).clamp(-1.0, 1.0)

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
