"""Inference engines for a NoMaD at deployment: how the two hot networks are executed.

``make_engine(model, name, ...)`` returns a :class:`NoMaDEngine` with the official call
convention (``engine("noise_pred_net", sample=..., timestep=..., global_cond=...)``) plus
``encode_frame``; everything else is delegated to the eager model. Engines (``policy.engine``):

* ``fast`` (default): the U-Net as a few GEMMs (:mod:`odg.policy.fast_unet`) and the frame
  encoder traced in the channels-last layout, the context transformer traced; equal to the eager model to float rounding
  (~1e-6 on the predicted noise, asserted in ``tests/test_policy_engine.py``);
* ``exact``: the networks traced with TorchScript and frozen: the same aten kernels in the
  same order as eager, minus the Python dispatch that dominates these small tensors, so the
  outputs are bit-identical (``torch.equal`` in ``tests/test_policy_engine.py``);
* ``eager``: the modules as they are (the reference);
* ``onnx``: ``fast`` with its U-Net run by ONNX Runtime (:mod:`odg.policy.onnx_unet`; optional
  dependency);
* ``openvino``: ``fast`` with its U-Net built from the same weights as an OpenVINO graph and run
  at f32 (:mod:`odg.policy.openvino_unet`, :mod:`odg.policy.openvino_graph`; optional dependency).

Measured and left alone (figures in ``benchmarks/README.md``): ``torch.jit.optimize_for_inference``
(conv/add fusion; not bit-exact, no faster here) and trimming kernel taps that only meet zero
padding (bit-exact, but NoMaD's 3-tap kernels at its 2-step deepest level use every tap).
"""

from __future__ import annotations

import copy

import torch
from torch import nn

from odg.errors import OdgError
from odg.policy.fast_unet import GemmUnet1D
from odg.policy.tracing import Specialised, trace_frozen

__all__ = ["ENGINES", "NoMaDEngine", "make_engine", "trace_frozen", "traced_noise_net", "traced_frame_encoder",
           "traced_fuse"]

ENGINES = ("fast", "exact", "eager", "onnx", "openvino")


class _ExplicitSwish(nn.Module):
    """``x * sigmoid(x)``, the op sequence of efficientnet_pytorch's memory-efficient Swish (a
    custom autograd Function, which TorchScript cannot trace); its ``set_swish(False)`` would
    switch to ``nn.SiLU``, a fused kernel whose last bits differ."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x * torch.sigmoid(x)


def _explicit_swish(net: nn.Module) -> nn.Module:
    for m in net.modules():
        if hasattr(m, "_swish"):
            m._swish = _ExplicitSwish()
    return net


class _UnetCall(nn.Module):
    def __init__(self, unet: nn.Module) -> None:
        super().__init__()
        self.unet = unet

    def forward(self, sample: torch.Tensor, timestep: torch.Tensor, global_cond: torch.Tensor) -> torch.Tensor:
        return self.unet(sample, timestep, global_cond=global_cond)


class _EncodeFrames(nn.Module):
    def __init__(self, vision_encoder: nn.Module, memory_format: torch.memory_format) -> None:
        super().__init__()
        self.ve = vision_encoder.to(memory_format=memory_format)
        self.memory_format = memory_format

    def forward(self, frames: torch.Tensor) -> torch.Tensor:
        return self.ve.encode_obs_frames(frames.contiguous(memory_format=self.memory_format))


class _Fuse(nn.Module):
    def __init__(self, vision_encoder: nn.Module) -> None:
        super().__init__()
        self.ve = vision_encoder

    def forward(self, obs: torch.Tensor, goal: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        return self.ve.fuse(obs, goal, mask)


def traced_noise_net(unet: nn.Module, num_samples: int, horizon: int, action_dim: int, cond_dim: int) -> Specialised:
    """``ConditionalUnet1D`` as ``f(sample, timestep, global_cond)``, traced for one shape
    (a 0-dim int64 timestep, as the scheduler gives)."""
    p = next(unet.parameters())
    ex = (torch.zeros(num_samples, horizon, action_dim, dtype=p.dtype, device=p.device),
          torch.tensor(0, dtype=torch.long, device=p.device),
          torch.zeros(num_samples, cond_dim, dtype=p.dtype, device=p.device))
    return Specialised(_UnetCall(copy.deepcopy(unet)), ex,
                        lambda sample, timestep, cond: unet(sample, timestep, global_cond=cond))


def traced_frame_encoder(vision_encoder: nn.Module, image_size: int, channels_last: bool = False) -> Specialised:
    """``vision_encoder.encode_obs_frames`` traced for one frame (1, 3, H, W).

    ``channels_last=True`` stores the convolution weights and activations NHWC, the layout
    oneDNN's kernels prefer (~5 % faster here, equal to float rounding, not bit-exact).
    """
    p = next(vision_encoder.parameters())
    fmt = torch.channels_last if channels_last else torch.contiguous_format
    ex = (torch.zeros(1, 3, image_size, image_size, dtype=p.dtype, device=p.device),)
    return Specialised(_EncodeFrames(_explicit_swish(copy.deepcopy(vision_encoder)), fmt), ex,
                        vision_encoder.encode_obs_frames)


def traced_fuse(vision_encoder: nn.Module) -> Specialised:
    """``vision_encoder.fuse`` (the 4-layer transformer over the context tokens) traced for one
    goal-masked context (1, C+1, D) + (1, 1, D); bit-identical, ~1.6 -> 1.0 ms full size."""
    p = next(vision_encoder.parameters())
    d, c = vision_encoder.obs_encoding_size, vision_encoder.context_size
    ex = (torch.zeros(1, c + 1, d, dtype=p.dtype, device=p.device),
          torch.zeros(1, 1, d, dtype=p.dtype, device=p.device),
          torch.ones(1, dtype=torch.long, device=p.device))
    return Specialised(_Fuse(copy.deepcopy(vision_encoder)), ex, vision_encoder.fuse)


class NoMaDEngine:
    """A NoMaD with the official call convention whose hot paths may run accelerated."""

    def __init__(self, model: nn.Module, noise_net=None, frame_encoder=None, fuser=None) -> None:
        self.model = model
        self.vision_encoder = model.vision_encoder
        self.noise_net = noise_net
        self.frame_encoder = frame_encoder
        self.fuser = fuser

    def __call__(self, func_name: str, **kwargs):
        if func_name == "noise_pred_net" and self.noise_net is not None:
            return self.noise_net(kwargs["sample"], kwargs["timestep"], kwargs["global_cond"])
        return self.model(func_name, **kwargs)

    def encode_frame(self, frames: torch.Tensor) -> torch.Tensor:
        """Per-frame observation tokens (N, 3, H, W) -> (N, D)."""
        if self.frame_encoder is not None:
            return self.frame_encoder(frames)
        return self.vision_encoder.encode_obs_frames(frames)

    def fuse(self, obs_tokens: torch.Tensor, goal_token: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        """Context vector from cached tokens (``vision_encoder.fuse``)."""
        if self.fuser is not None:
            return self.fuser(obs_tokens, goal_token, mask)
        return self.vision_encoder.fuse(obs_tokens, goal_token, mask)


def make_engine(model: nn.Module, name: str = "fast", num_samples: int = 8, horizon: int = 8,
                action_dim: int = 2, image_size: int = 96) -> NoMaDEngine:
    """Build engine ``name`` (one of :data:`ENGINES`) for an eval-mode NoMaD."""
    if name not in ENGINES:
        raise OdgError(f"policy.engine={name!r}: choose one of {', '.join(ENGINES)}")
    model = model.eval()
    if name == "eager":
        return NoMaDEngine(model)
    ve = model.vision_encoder
    encoder = traced_frame_encoder(ve, image_size, channels_last=(name in ("fast", "onnx", "openvino")))
    if name == "exact":
        unet = traced_noise_net(model.noise_pred_net, num_samples, horizon, action_dim, ve.obs_encoding_size)
    elif name == "onnx":
        from odg.policy.onnx_unet import OnnxUnet1D

        unet = OnnxUnet1D(model.noise_pred_net, num_samples=num_samples, horizon=horizon)
    elif name == "openvino":
        from odg.policy.openvino_unet import OpenVinoUnet1D

        unet = OpenVinoUnet1D(model.noise_pred_net, num_samples=num_samples, horizon=horizon)
    else:
        unet = GemmUnet1D(model.noise_pred_net, num_samples=num_samples, horizon=horizon)
    return NoMaDEngine(model, unet, encoder, traced_fuse(ve))
