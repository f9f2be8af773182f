"""The fast engine's U-Net (:mod:`odg.policy.fast_unet`, the U-Net as GEMMs) run by ONNX Runtime
(``policy.engine=onnx``): the same graph, exported once per model with ``torch.onnx.export``
(the dynamo exporter: the TorchScript one cannot export ``unfold``), executed by ONNX Runtime's
CPU provider on one thread. Measured side by side in ``benchmarks/bench_runtimes.py``
(docs/performance.md). Equal to the eager model to float rounding, as the fast engine is.
ONNX Runtime is optional: ``pip install onnxruntime onnxscript``.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import logging
import os
import warnings
from pathlib import Path

import numpy as np
import torch

from odg.errors import OdgError
from odg.policy.fast_unet import GemmUnet1D

__all__ = ["OnnxUnet1D", "exported", "onnx_session"]


def onnx_session(model_bytes: bytes, threads: int = 1):
    """An ONNX Runtime CPU session on ``threads`` intra-op threads, sequential, basic graph
    optimisations (the higher levels measured no faster on this graph)."""
    import onnxruntime as ort

    so = ort.SessionOptions()
    so.intra_op_num_threads = int(threads)
    so.inter_op_num_threads = 1
    so.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    so.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_BASIC
    so.log_severity_level = 3
    return ort.InferenceSession(model_bytes, so, providers=["CPUExecutionProvider"])


class _OrtCall:
    def __init__(self, session) -> None:
        self.session = session

    def __call__(self, sample: torch.Tensor, temb: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        out = self.session.run(None, {"sample": sample.numpy(), "temb": temb.numpy(), "cond": cond.numpy()})[0]
        return torch.from_numpy(np.ascontiguousarray(out))


class OnnxUnet1D(GemmUnet1D):
    """:class:`GemmUnet1D` whose deployment-shape call runs in ONNX Runtime (other shapes and
    grad-enabled calls as in the parent)."""

    def __init__(self, unet, num_samples: int = 8, horizon: int = 8) -> None:
        try:
            import onnxruntime  # noqa: F401
            import onnxscript  # noqa: F401
        except ImportError as e:
            raise OdgError(f"policy.engine=onnx needs ONNX Runtime: pip install onnxruntime onnxscript ({e.name} missing)") from None
        super().__init__(unet, num_samples=num_samples, horizon=horizon)

    def _deployment(self, example: tuple) -> _OrtCall:
        return _OrtCall(onnx_session(exported(self.core, example, ["sample", "temb", "cond"])))


def _cache_dir() -> Path:
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "odg" / "onnx"


def exported(core: torch.nn.Module, example: tuple, names: list[str]) -> bytes:
    """The ONNX graph of ``core`` for ``example``'s shapes (inputs ``names``, output ``eps``),
    cached on disk by the digest of its weights, shapes, input names and the torch version (the
    export takes ~15-40 s; every sweep worker would pay it once per process)."""
    h = hashlib.sha256(f"{torch.__version__}|{[tuple(x.shape) for x in example]}|{names}".encode())
    for k, v in core.state_dict().items():
        h.update(k.encode())
        h.update(v.detach().contiguous().numpy().tobytes())
    path = _cache_dir() / f"unet_{h.hexdigest()[:24]}.onnx"
    if path.is_file():
        return path.read_bytes()
    f = io.BytesIO()
    quiet = logging.getLogger("torch.onnx")
    level = quiet.level
    quiet.setLevel(logging.ERROR)
    try:
        with warnings.catch_warnings(), torch.no_grad(), contextlib.redirect_stdout(io.StringIO()):
            warnings.simplefilter("ignore")
            torch.onnx.export(core, example, f, input_names=list(names), output_names=["eps"],
                              dynamo=True, opset_version=18, verbose=False)
    finally:
        quiet.setLevel(level)
    data = f.getvalue()
    try:  # a read-only home only loses the cache
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except OSError:
        pass
    return data
