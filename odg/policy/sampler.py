"""DDPM action sampling for NoMaD, with an optional gradient-guidance hook.

Unguided sampling is the official deployment loop (``deployment/src/navigate.py``):
``DDPMScheduler(num_train_timesteps=10, beta_schedule="squaredcos_cap_v2", clip_sample=True,
prediction_type="epsilon")``, 10 inference steps k = 9, ..., 0, epsilon predicted by
``model("noise_pred_net", ...)`` and ``a_{k-1} = scheduler.step(eps, k, a_k).prev_sample``.
Here the initial noise and the per-step DDPM noise come from a caller-supplied
``torch.Generator``, so a seed fully determines the samples.

Guidance placement (NaviDiffusor-style, Eq. 5): on each of the last ``guide_steps`` denoising
iterations (timesteps k = guide_steps-1, ..., 0), *after* ``scheduler.step`` has produced the
next sample, the sampler calls ``a = guidance.apply(a)``, which must return
``clip(a - eta * grad F(a), -1, 1)``. The guided sample is what the network sees on the next
iteration, and the output of the call on the final iteration (k = 0) is the returned action.

Gradient mode: the network and the scheduler run under ``torch.no_grad()``. ``apply`` is
called outside it (and outside any caller's ``inference_mode``) on a fresh clone, so a guidance
object can do ``with torch.enable_grad(): a = a_k.detach().clone().requires_grad_(True)`` and
back-propagate its cost; it must return a tensor of the same shape (it is detached afterwards).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Protocol, runtime_checkable

import torch

from odg.policy.actions import to_positions

__all__ = ["Guidance", "SampleResult", "DiffusionSampler", "encode"]


@runtime_checkable
class Guidance(Protocol):
    """A guidance cost F on normalised actions; ``apply`` implements Eq. 5:
    a_k <- clip(a_k - eta * grad_a F(a_k), -1, 1). ``a_k`` is (S, T, 2); compute the gradient
    inside your own ``torch.enable_grad()`` on ``a_k.detach().clone().requires_grad_(True)``."""

    def apply(self, a_k: torch.Tensor) -> torch.Tensor: ...


@dataclass
class SampleResult:
    """Sampled action chunks.

    actions_norm: (S, T, 2) final normalised deltas in [-1, 1].
    positions:    (S, T, 2) waypoints in NoMaD units (Eq. 3 then Eq. 4 cumsum); multiply by
                  ``actions.metres_per_unit(max_v, frame_rate)`` for metres.
    guided_timesteps: scheduler timesteps after whose step guidance was applied.
    unguided_actions_norm / unguided_positions: same initial and per-step noise without
                  guidance (only with ``return_unguided=True`` and a guidance object).
    """

    actions_norm: torch.Tensor
    positions: torch.Tensor
    guided_timesteps: list[int] = field(default_factory=list)
    unguided_actions_norm: Optional[torch.Tensor] = None
    unguided_positions: Optional[torch.Tensor] = None


@torch.no_grad()
def encode(model: torch.nn.Module, obs_img: torch.Tensor, goal_img: torch.Tensor | None = None) -> torch.Tensor:
    """Context vector c_t (B, D) from stacked frames (B, 3*(C+1), H, W).

    ``goal_img=None`` -> exploration mode: goal masked (mask = 1) with an all-zero goal image;
    otherwise goal-conditioned (mask = 0).
    """
    b, _, h, w = obs_img.shape
    if goal_img is None:
        goal_img = torch.zeros((b, 3, h, w), dtype=obs_img.dtype, device=obs_img.device)
        mask = torch.ones(b, dtype=torch.long, device=obs_img.device)
    else:
        if goal_img.shape[0] != b:
            goal_img = goal_img.expand(b, -1, -1, -1)
        mask = torch.zeros(b, dtype=torch.long, device=obs_img.device)
    return model("vision_encoder", obs_img=obs_img, goal_img=goal_img, input_goal_mask=mask)


class _DDPMSteps:
    """``DDPMScheduler.step`` for the configuration NoMaD uses (epsilon prediction, clipped x0,
    ``fixed_small`` variance), with the per-timestep scalars computed once, by the scheduler's
    own arithmetic, instead of on every call. The tensor operations are the scheduler's, in its
    order, so the result is bit-identical (``tests/test_policy_sampler.py``); it saves ~0.1 ms of
    Python per step. ``supported`` is False for any other configuration (then the scheduler's
    own ``step`` runs)."""

    def __init__(self, scheduler) -> None:
        cfg = scheduler.config
        self.supported = (cfg.prediction_type == "epsilon" and cfg.variance_type == "fixed_small"
                          and not cfg.thresholding and bool(cfg.clip_sample))
        self.clip = float(cfg.clip_sample_range) if self.supported else 1.0
        self.table: dict[int, tuple] = {}
        if not self.supported:
            return
        for t in scheduler.timesteps:
            prev_t = scheduler.previous_timestep(t)
            alpha_prod_t = scheduler.alphas_cumprod[t]
            alpha_prod_t_prev = scheduler.alphas_cumprod[prev_t] if prev_t >= 0 else scheduler.one
            beta_prod_t = 1 - alpha_prod_t
            beta_prod_t_prev = 1 - alpha_prod_t_prev
            current_alpha_t = alpha_prod_t / alpha_prod_t_prev
            current_beta_t = 1 - current_alpha_t
            c_x0 = (alpha_prod_t_prev ** (0.5) * current_beta_t) / beta_prod_t
            c_xt = current_alpha_t ** (0.5) * beta_prod_t_prev / beta_prod_t
            std = scheduler._get_variance(t) ** 0.5 if t > 0 else None
            self.table[int(t)] = (beta_prod_t ** (0.5), alpha_prod_t ** (0.5), c_x0, c_xt, std)

    def step(self, eps: torch.Tensor, t: int, sample: torch.Tensor, generator) -> torch.Tensor:
        sqrt_beta, sqrt_alpha, c_x0, c_xt, std = self.table[t]
        x0 = ((sample - sqrt_beta * eps) / sqrt_alpha).clamp(-self.clip, self.clip)
        prev = c_x0 * x0 + c_xt * sample
        if std is not None:
            gen_device = generator.device if isinstance(generator, torch.Generator) else eps.device
            noise = torch.randn(eps.shape, generator=generator, device=gen_device, dtype=eps.dtype).to(eps.device)
            prev = prev + std * noise
        return prev


class DiffusionSampler:
    """Official NoMaD DDPM sampler (10 steps, horizon 8, 8 samples) with Eq. 5 guidance hook."""

    def __init__(
        self,
        num_diffusion_iters: int = 10,
        num_samples: int = 8,
        horizon: int = 8,
        action_dim: int = 2,
    ) -> None:
        self.num_diffusion_iters = num_diffusion_iters
        self.num_samples = num_samples
        self.horizon = horizon
        self.action_dim = action_dim
        from diffusers import DDPMScheduler  # imported here: it costs ~1 s, and errors should not wait for it

        self.scheduler = DDPMScheduler(
            num_train_timesteps=num_diffusion_iters,
            beta_schedule="squaredcos_cap_v2",
            clip_sample=True,
            prediction_type="epsilon",
        )
        self.scheduler.set_timesteps(num_diffusion_iters)
        self._steps = _DDPMSteps(self.scheduler)

    def _chain(
        self,
        model: torch.nn.Module,
        cond: torch.Tensor,
        generator: torch.Generator,
        guidance: Guidance | None,
        guide_steps: int,
    ) -> tuple[torch.Tensor, list[int]]:
        device = cond.device
        shape = (cond.shape[0], self.horizon, self.action_dim)
        gen_device = generator.device if isinstance(generator, torch.Generator) else torch.device("cpu")
        a = torch.randn(shape, generator=generator, device=gen_device, dtype=cond.dtype).to(device)
        self.scheduler.set_timesteps(self.num_diffusion_iters)
        timesteps = list(self.scheduler.timesteps)
        first_guided = len(timesteps) - guide_steps
        guided: list[int] = []
        for i, k in enumerate(timesteps):
            with torch.no_grad():
                eps = model("noise_pred_net", sample=a, timestep=k, global_cond=cond)
                if self._steps.supported and int(k) in self._steps.table:
                    a = self._steps.step(eps, int(k), a, generator)
                else:
                    a = self.scheduler.step(model_output=eps, timestep=k, sample=a, generator=generator).prev_sample
            if guidance is not None and i >= first_guided:
                with torch.inference_mode(False):
                    out = guidance.apply(a.clone())
                if out.shape != a.shape:
                    raise ValueError(f"guidance.apply returned shape {tuple(out.shape)}, expected {tuple(a.shape)}")
                a = out.detach()
                guided.append(int(k))
        return a, guided

    def sample(
        self,
        model: torch.nn.Module,
        obs_cond: torch.Tensor,
        num_samples: int | None = None,
        generator: torch.Generator | None = None,
        guidance: Guidance | None = None,
        guide_steps: int = 3,
        return_unguided: bool = False,
    ) -> SampleResult:
        """Draw ``num_samples`` action chunks per context vector.

        obs_cond: (D,), (1, D) or (B, D); each row is repeated ``num_samples`` times
        (``repeat_interleave``), so S = B * num_samples rows ordered by condition.
        generator: source of all randomness (a fresh unseeded one if None).
        guidance: optional :class:`Guidance`; applied after the scheduler step of the last
        ``guide_steps`` iterations (see module docstring). ``guide_steps`` is clamped to
        [0, num_diffusion_iters].
        """
        n = self.num_samples if num_samples is None else int(num_samples)
        if obs_cond.dim() == 1:
            obs_cond = obs_cond.unsqueeze(0)
        cond = obs_cond.detach().clone().repeat_interleave(n, dim=0)
        if generator is None:
            generator = torch.Generator()
            generator.seed()
        guide_steps = max(0, min(int(guide_steps), self.num_diffusion_iters))

        unguided = None
        if return_unguided and guidance is not None:
            g2 = torch.Generator(device=generator.device)
            g2.set_state(generator.get_state())
            unguided, _ = self._chain(model, cond, g2, None, 0)

        a, guided = self._chain(model, cond, generator, guidance, guide_steps)
        # The last DDPM step returns the clipped x0 prediction and Eq. 5 clips, so this clamp
        # is a no-op unless a guidance object forgets its clip.
        a = a.clamp(-1.0, 1.0)
        res = SampleResult(actions_norm=a, positions=to_positions(a), guided_timesteps=guided)
        if unguided is not None:
            unguided = unguided.clamp(-1.0, 1.0)
            res.unguided_actions_norm = unguided
            res.unguided_positions = to_positions(unguided)
        return res
