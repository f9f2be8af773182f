"""DDPM sampler: shapes, clipping, determinism, guidance hook placement and autograd."""

import pytest
import torch

from odg.policy import NoMaD
from odg.policy.actions import to_positions
from odg.policy.sampler import DiffusionSampler, Guidance, encode

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def model():
    torch.manual_seed(0)
    return NoMaD(width_coefficient=0.35, depth_coefficient=0.35).eval()


@pytest.fixture(scope="module")
def cond(model):
    torch.manual_seed(3)
    return encode(model, torch.randn(1, 12, 96, 96))


def gen(seed):
    return torch.Generator().manual_seed(seed)


def test_encode_masks_missing_goal(model):
    torch.manual_seed(4)
    obs = torch.randn(2, 12, 96, 96)
    c = encode(model, obs)
    with torch.no_grad():
        ref = model("vision_encoder", obs_img=obs, goal_img=torch.randn(2, 3, 96, 96),
                    input_goal_mask=torch.ones(2, dtype=torch.long))
    assert c.shape == (2, 256)
    torch.testing.assert_close(c, ref, rtol=0, atol=1e-5)
    cg = encode(model, obs, torch.randn(1, 3, 96, 96))
    assert cg.shape == (2, 256) and (cg - c).abs().max() > 1e-4


def test_shapes_clip_and_determinism(model, cond):
    s = DiffusionSampler()
    r1 = s.sample(model, cond, num_samples=8, generator=gen(0))
    assert r1.actions_norm.shape == (8, 8, 2) and r1.positions.shape == (8, 8, 2)
    assert r1.actions_norm.abs().max() <= 1.0
    torch.testing.assert_close(r1.positions, to_positions(r1.actions_norm))
    r2 = s.sample(model, cond, num_samples=8, generator=gen(0))
    assert torch.equal(r1.actions_norm, r2.actions_norm)
    r3 = s.sample(model, cond, num_samples=8, generator=gen(1))
    assert not torch.allclose(r1.actions_norm, r3.actions_norm)
    assert r1.guided_timesteps == []
    # batch of conditions: repeat_interleave -> B * num_samples rows
    rb = s.sample(model, cond.repeat(2, 1), num_samples=3, generator=gen(0))
    assert rb.actions_norm.shape == (6, 8, 2)


class _RecordingModel(torch.nn.Module):
    def __init__(self, inner):
        super().__init__()
        self.inner = inner
        self.samples, self.timesteps = [], []

    def forward(self, func_name, **kw):
        if func_name == "noise_pred_net":
            self.samples.append(kw["sample"].clone())
            self.timesteps.append(int(kw["timestep"]))
        return self.inner(func_name, **kw)


class _RecordingGuidance:
    def __init__(self, shift=0.05):
        self.inputs, self.outputs, self.shift = [], [], shift

    def apply(self, a_k):
        self.inputs.append(a_k.clone())
        out = (a_k - self.shift).clamp(-1, 1)
        self.outputs.append(out.clone())
        return out


@pytest.mark.parametrize("guide_steps", [3, 1])
def test_guidance_called_on_last_steps_after_scheduler_step(model, cond, guide_steps):
    rec = _RecordingModel(model)
    g = _RecordingGuidance()
    assert isinstance(g, Guidance)
    res = DiffusionSampler().sample(rec, cond, num_samples=4, generator=gen(5), guidance=g, guide_steps=guide_steps)
    assert len(g.inputs) == guide_steps
    assert rec.timesteps == list(range(9, -1, -1))
    assert res.guided_timesteps == list(range(guide_steps - 1, -1, -1))
    n = len(rec.timesteps)
    # guidance call j follows the scheduler step of iteration n - guide_steps + j; its output is
    # the network input of the next iteration, and the last output is the returned action.
    for j in range(guide_steps - 1):
        it = n - guide_steps + j
        assert torch.equal(g.outputs[j], rec.samples[it + 1])
        assert not torch.equal(g.inputs[j], rec.samples[it + 1])
    assert torch.equal(g.outputs[-1], res.actions_norm)
    # before the guided window, consecutive network inputs are untouched by guidance
    unguided = DiffusionSampler().sample(_RecordingModel(model), cond, num_samples=4, generator=gen(5))
    assert not torch.equal(unguided.actions_norm, res.actions_norm)


def test_zero_guide_steps_equals_unguided(model, cond):
    g = _RecordingGuidance()
    s = DiffusionSampler()
    a = s.sample(model, cond, num_samples=4, generator=gen(6), guidance=g, guide_steps=0)
    b = s.sample(model, cond, num_samples=4, generator=gen(6))
    assert g.inputs == [] and torch.equal(a.actions_norm, b.actions_norm)


class _GradGuidance:
    """Eq. 5 with F = mean lateral position (push paths towards -y)."""

    def __init__(self, eta=0.5):
        self.eta = eta
        self.calls = 0

    def apply(self, a_k):
        with torch.enable_grad():
            a = a_k.detach().clone().requires_grad_(True)
            cost = to_positions(a)[..., 1].mean()
            (grad,) = torch.autograd.grad(cost, a)
        self.calls += 1
        return (a.detach() - self.eta * grad).clamp(-1, 1)


def test_autograd_guidance_works_and_unguided_diagnostic(model, cond):
    s = DiffusionSampler()
    g = _GradGuidance()
    res = s.sample(model, cond, num_samples=8, generator=gen(7), guidance=g, return_unguided=True)
    assert g.calls == 3
    plain = s.sample(model, cond, num_samples=8, generator=gen(7))
    torch.testing.assert_close(res.unguided_actions_norm, plain.actions_norm)
    assert res.positions[..., 1].mean() < res.unguided_positions[..., 1].mean()
    assert res.actions_norm.abs().max() <= 1.0
    # also works when the caller runs everything under inference_mode
    with torch.inference_mode():
        c2 = encode(model, torch.randn(1, 12, 96, 96))
        res2 = s.sample(model, c2, num_samples=2, generator=gen(8), guidance=_GradGuidance())
    assert res2.actions_norm.shape == (2, 8, 2)


def test_precomputed_ddpm_step_is_bit_identical_to_diffusers():
    """Issue 5: the sampler's table-driven DDPM step equals ``DDPMScheduler.step`` bit for bit
    over a whole chain, noise draws included."""
    from odg.policy.sampler import DiffusionSampler

    s = DiffusionSampler()
    sch = s.scheduler
    assert s._steps.supported
    for seed in range(3):
        g1, g2 = torch.Generator().manual_seed(seed), torch.Generator().manual_seed(seed)
        a1 = torch.randn(8, 8, 2, generator=torch.Generator().manual_seed(100 + seed))
        a2 = a1.clone()
        for k in sch.timesteps:
            eps = torch.randn(8, 8, 2, generator=torch.Generator().manual_seed(int(k) + 10 * seed))
            a1 = sch.step(model_output=eps, timestep=k, sample=a1, generator=g1).prev_sample
            a2 = s._steps.step(eps, int(k), a2, g2)
            assert torch.equal(a1, a2)
        assert torch.equal(g1.get_state(), g2.get_state())
