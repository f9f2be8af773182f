"""The fast engine's U-Net (:mod:`odg.policy.fast_unet`) run by OpenVINO (``policy.engine=openvino``).

* **The graph**: the fast engine's GEMM network after its FiLM GEMM (``_Core.body``), built from
  its weights as an OpenVINO graph in the layout a GEMM wants (:mod:`odg.policy.openvino_graph`:
  no transposes, OpenVINO's own MVN and Mish; measured 0.79x the time of the same network exported
  through ONNX), compiled by OpenVINO's CPU plugin on one thread.
* **The FiLM rows once per context**: every residual block's FiLM condition depends only on the
  timestep and the context, not on the noisy sample, so the rows of all ``FILM_STEPS`` timesteps
  are one GEMM when a new context arrives (once per control cycle), not one per denoising step.
  Those weights are 18 % of the U-Net's, and on a CPU these small forwards are bound by reading
  the weights (measured: the body alone is 0.23 ms of 3.5 ms faster). The set of rows is fixed
  (timesteps 0 .. FILM_STEPS-1, whatever was called before), so a record does not depend on which
  episodes a worker ran first.
* **No CPU pinning** (``_CONFIG``): pinned, two sweep workers run on one core.
* **f32 pinned**: OpenVINO's CPU default inference precision is bf16 wherever the CPU has it
  (AVX-512 bf16, AMX), which would move the predicted noise by ~1e-2 instead of float rounding's
  ~1e-6.

Equal to the eager model to float rounding (``tests/test_policy_engine.py``); measured side by
side with the other runtimes in ``benchmarks/bench_runtimes.py`` and ``bench_step.py``
(docs/performance.md). OpenVINO is optional: ``pip install openvino`` (the ``openvino`` extra).
"""

from __future__ import annotations

import numpy as np
import torch

from odg.errors import OdgError
from odg.policy.fast_unet import GemmUnet1D
from odg.policy.openvino_graph import body_model

__all__ = ["FILM_STEPS", "OpenVinoUnet1D", "openvino_model"]

FILM_STEPS = 10  # NoMaD's DDPM timesteps (conf/policy num_diffusion_iters): the FiLM rows precomputed per context

# f32 kept exact (no bf16 / fp16 down-conversion), one stream and one thread per process (a sweep
# runs one single-threaded episode per worker, as policy.threads=1 does for torch), and no CPU
# pinning: OpenVINO pins its thread to a core by default, every process to the same first core, so
# two sweep workers shared one core (measured: 71-72 ms per sampling in each of two processes
# pinned, 34-35 ms unpinned, on 2 cores)
_CONFIG = {"INFERENCE_PRECISION_HINT": "f32", "PERFORMANCE_HINT": "LATENCY", "NUM_STREAMS": 1, "ENABLE_CPU_PINNING": False}


def openvino_model(model, threads: int = 1):
    """``model`` (an ``openvino.Model``, or an ONNX graph's bytes) compiled for OpenVINO's CPU
    plugin on ``threads`` threads."""
    import openvino as ov

    core = ov.Core()
    if isinstance(model, bytes):
        model = core.read_model(model=model, weights=b"")
    return core.compile_model(model, "CPU", {**_CONFIG, "INFERENCE_NUM_THREADS": int(threads)})


class _OvCall:
    """One infer request, its input buffers bound once: each call copies the small inputs into the
    request's own tensors and runs it without argument dispatch (OpenVINO's dispatcher costs
    ~0.3 ms per call)."""

    def __init__(self, compiled, names: tuple[str, ...]) -> None:
        self.request = compiled.create_infer_request()
        self.inputs = [self.request.get_tensor(n).data for n in names]
        self.output = self.request.get_output_tensor(0)

    def __call__(self, *xs: torch.Tensor) -> torch.Tensor:
        for buf, x in zip(self.inputs, xs):
            np.copyto(buf, x.numpy())
        self.request.infer()
        # the output is the request's own buffer, overwritten by the next call: copy it out
        return torch.from_numpy(self.output.data.copy())


class OpenVinoUnet1D(GemmUnet1D):
    """:class:`GemmUnet1D` whose deployment-shape call (one context for every sample) runs the
    network after its FiLM GEMM in OpenVINO, with the FiLM rows computed once per context; other
    shapes, contexts and grad-enabled calls as in the parent."""

    def __init__(self, unet, num_samples: int = 8, horizon: int = 8) -> None:
        try:
            import openvino  # noqa: F401
        except ImportError:
            raise OdgError("policy.engine=openvino needs OpenVINO: pip install openvino") from None
        self._film_cond: torch.Tensor | None = None
        self._films: torch.Tensor | None = None
        super().__init__(unet, num_samples=num_samples, horizon=horizon)

    def _deployment(self, example: tuple) -> _OvCall:
        num_samples, horizon, _ = example[0].shape
        return _OvCall(openvino_model(body_model(self.core, num_samples, horizon)), ("sample", "film"))

    def _deployed(self, sample: torch.Tensor, k: int, cond: torch.Tensor) -> torch.Tensor:
        return self.traced(sample, self._film(k, cond))

    @torch.no_grad()
    def _film(self, k: int, cond: torch.Tensor) -> torch.Tensor:
        """FiLM row (1, W) of timestep ``k`` for the context ``cond`` (1, Dc)."""
        if not 0 <= k < FILM_STEPS:
            return self.core.film(self._step_embedding(k), cond)
        if self._film_cond is None or not torch.equal(cond, self._film_cond):
            temb = torch.cat([self._step_embedding(j) for j in range(FILM_STEPS)])
            self._films = self.core.film(temb, cond.expand(FILM_STEPS, -1))
            self._film_cond = cond.clone()
        return self._films[k:k + 1]
