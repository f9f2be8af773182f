"""TorchScript helpers shared by the inference engines (:mod:`odg.policy.engine`,
:mod:`odg.policy.fast_unet`): trace + freeze, and a wrapper that runs the trace only for the
shapes it was traced for."""

from __future__ import annotations

import warnings
from typing import Callable

import torch
from torch import nn

__all__ = ["Specialised", "trace_frozen"]


def trace_frozen(module: nn.Module, example: tuple) -> torch.jit.ScriptModule:
    """TorchScript trace (for the ``example`` shapes) + freeze of an eval-mode module."""
    with torch.no_grad(), warnings.catch_warnings():
        warnings.simplefilter("ignore", torch.jit.TracerWarning)
        traced = torch.jit.trace(module.eval(), example, check_trace=False)
    return torch.jit.freeze(traced)


class Specialised:
    """``module`` traced for the tensors in ``example``; a call whose tensors match them in
    shape and dtype (with grad off) runs the trace, any other call ``eager`` (same arguments)."""

    def __init__(self, module: nn.Module, example: tuple, eager: Callable) -> None:
        self.eager = eager
        self.signature = [(tuple(x.shape), x.dtype) for x in example]
        self.traced = trace_frozen(module, example)

    def __call__(self, *args):
        if (not torch.is_grad_enabled() and len(args) == len(self.signature)
                and all(torch.is_tensor(a) and (tuple(a.shape), a.dtype) == sig for a, sig in zip(args, self.signature))):
            return self.traced(*args)
        return self.eager(*args)
