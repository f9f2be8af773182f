"""Closed-form cost gradients equal autograd (issue 5: guidance overhead); ``autograd=True``
reproduces the autograd update bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from odg.guidance.base import CostGuidance, GuidanceTarget
from odg.guidance.direction import DirectionGuidance
from odg.guidance.goal import GoalGuidance

TARGET = GuidanceTarget(direction=np.array([0.6, 0.8]), waypoint=np.array([1.0, -0.4]), metres_per_unit=0.0775)


def _autograd(g: CostGuidance, a: torch.Tensor) -> torch.Tensor:
    x = a.detach().clone().requires_grad_(True)
    (grad,) = torch.autograd.grad(g.value(x, TARGET), x)
    return grad


@pytest.mark.parametrize("guidance", [DirectionGuidance(), GoalGuidance(), DirectionGuidance(weight=0.3, eps=1e-2)])
def test_closed_form_gradient_equals_autograd(guidance):
    gen = torch.Generator().manual_seed(0)
    for _ in range(10):
        a = torch.rand(8, 8, 2, generator=gen) * 2 - 1
        ref = _autograd(guidance, a)
        assert torch.allclose(guidance.gradient(a, TARGET), ref, atol=1e-6, rtol=1e-4)


def test_closed_form_is_finite_at_a_zero_step():
    a = torch.zeros(2, 8, 2)
    a[..., 0] = -1.0 / 3.0  # Eq. 3: delta_x = 0.5 * (2/3) * 7.5 - 2.5 = 0
    grad = DirectionGuidance().gradient(a, TARGET)
    assert torch.isfinite(grad).all() and grad.abs().max() > 0


def test_autograd_flag_reproduces_the_autograd_update_exactly():
    a = torch.rand(8, 8, 2, generator=torch.Generator().manual_seed(4)) * 2 - 1
    for g in (DirectionGuidance(autograd=True), GoalGuidance(autograd=True)):
        old = (a - g.step_size * _autograd(g, a)).clamp(-1.0, 1.0)
        assert torch.equal(g.step(a, TARGET), old)


def test_a_variant_without_closed_form_uses_autograd():
    class Speed(CostGuidance):
        def cost(self, positions_m, deltas_m, target):
            return (deltas_m.norm(dim=-1) ** 2).sum()

    g = Speed()
    a = torch.rand(4, 8, 2, generator=torch.Generator().manual_seed(1)) * 2 - 1
    assert torch.equal(g.gradient(a, TARGET), _autograd(g, a))
