"""Deployment-time NoMaD: context of frames -> guided trajectory samples in metres.

Same computation as NoMaD's ``explore.py`` (context of C+1 frames at the policy rate, goal
masked, 10 DDPM steps on ``num_samples`` samples), with two shortcuts that do not change the result:

* each frame is encoded by the observation encoder once, when it arrives, and its token is kept
  for the next C cycles (the per-frame encoder has no cross-frame state);
* in exploration mode the goal encoder is skipped: the goal token is hidden from attention by
  the key-padding mask and dropped by the pooling mask, so its value cannot change the output
  (a zero token stands in; ``tests/test_policy_runtime.py`` proves the equality).

The networks run through an inference engine (:mod:`odg.policy.engine`, ``policy.engine``).

Thread policy: ``threads`` sets torch's intra-op threads for the process. The configs use 1:
these tensors are too small for intra-op parallelism to pay (measured in
``benchmarks/bench_step.py --threads 2``), and parallelism comes from the launcher running one
episode per core instead.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np
import torch

from odg.policy.actions import metres_per_unit as _mpu
from odg.policy.engine import NoMaDEngine, make_engine
from odg.policy.preprocess import frame_to_tensor
from odg.policy.sampler import DiffusionSampler, SampleResult


@dataclass
class PolicyOutput:
    positions_m: np.ndarray  # (S, T, 2) waypoints in metres, body frame
    result: SampleResult


class PolicyRunner:
    """Holds a NoMaD model, its sampler and the frame-token cache of one episode."""

    def __init__(self, model: torch.nn.Module, num_samples: int = 8, num_diffusion_iters: int = 10,
                 max_v: float = 0.31, rate_hz: float = 4.0, threads: int | None = None, engine: "str | NoMaDEngine" = "fast"):
        if threads:
            torch.set_num_threads(int(threads))
        self.model = model.eval()
        self.sampler = DiffusionSampler(num_diffusion_iters=num_diffusion_iters, num_samples=num_samples)
        if isinstance(engine, NoMaDEngine):  # a prebuilt engine (cached across episodes)
            if engine.model is not self.model:
                raise ValueError("PolicyRunner: the engine was built for another model")
            self.engine = engine
        else:
            self.engine = make_engine(self.model, engine, num_samples=num_samples, horizon=self.sampler.horizon,
                                      action_dim=self.sampler.action_dim)
        self.num_samples = num_samples
        self.metres_per_unit = _mpu(max_v, rate_hz)
        self.context_size = model.vision_encoder.context_size
        self._tokens: deque[torch.Tensor] = deque(maxlen=self.context_size + 1)

    def reset(self) -> None:
        self._tokens.clear()

    @torch.no_grad()
    def observe(self, rgb: np.ndarray) -> None:
        """Encode a new frame once and push its token; the first frame fills the context
        (NoMaD's deployment waits for a full queue; a still robot sees the same frame)."""
        x = frame_to_tensor(rgb).unsqueeze(0)
        tok = self.engine.encode_frame(x)[0]
        if not self._tokens:
            for _ in range(self.context_size):
                self._tokens.append(tok)
        self._tokens.append(tok)

    @torch.no_grad()
    def context(self) -> torch.Tensor:
        """Goal-masked context vector c_t (1, D) from the cached tokens."""
        obs = torch.stack(list(self._tokens), 0).unsqueeze(0)  # (1, C+1, D)
        goal = torch.zeros((1, 1, obs.shape[-1]), dtype=obs.dtype)
        return self.engine.fuse(obs, goal, torch.ones(1, dtype=torch.long))

    def act(self, generator: torch.Generator, guidance=None, guide_steps: int = 0,
            return_unguided: bool = False) -> PolicyOutput:
        cond = self.context()
        res = self.sampler.sample(self.engine, cond, num_samples=self.num_samples, generator=generator,
                                  guidance=guidance, guide_steps=guide_steps if guidance is not None else 0,
                                  return_unguided=return_unguided)
        pos = (res.positions * self.metres_per_unit).numpy().astype(np.float64)
        return PolicyOutput(positions_m=pos, result=res)
