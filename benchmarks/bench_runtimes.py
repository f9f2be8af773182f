"""The U-Net's forward (one denoising step, 8 samples) on other inference runtimes, beside the
fast engine's TorchScript trace, side by side.

    python benchmarks/bench_runtimes.py [--repeats 300] [--json PATH]

The fast engine's core (:class:`odg.policy.fast_unet._Core`: the U-Net as GEMMs) is exported
with ``torch.onnx.export(dynamo=True)`` (the TorchScript exporter cannot export ``unfold``) and
run by ONNX Runtime's CPU provider at three graph-optimisation levels and by OpenVINO's CPU plugin
(f32, ``odg.policy.openvino_unet``), one thread each; the official conv graph (the eager
``ConditionalUnet1D``) is exported and run the same way. The network after its FiLM GEMM (what
the OpenVINO engine runs per denoising step) is timed both exported and built channels last
(``odg.policy.openvino_graph``, the engine's graph). Calls
are interleaved round-robin (``bench_step._interleaved``), so a machine that slows down slows
every entry alike; ratios are against the fast core. Needs ``onnxruntime`` and ``onnxscript``
(``pip install onnxruntime onnxscript``; not dependencies of odg); OpenVINO's entries run where
``openvino`` is installed. Figures and the choice:
docs/performance.md.
"""

from __future__ import annotations

import argparse
import importlib.util
import io
import platform
import sys
import warnings
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _results import add_json_argument, check_writable, cpu_isa, write_results  # noqa: E402
from bench_step import _interleaved  # noqa: E402
from odg.config import policy_checkpoint  # noqa: E402
from odg.eval.provenance import cpu_model  # noqa: E402
from odg.policy.checkpoint import load_nomad  # noqa: E402
from odg.policy.fast_unet import GemmUnet1D  # noqa: E402


class _Official(torch.nn.Module):
    def __init__(self, unet):
        super().__init__()
        self.unet = unet

    def forward(self, sample, timestep, cond):
        return self.unet(sample, timestep, global_cond=cond)


class _Body(torch.nn.Module):
    def __init__(self, core):
        super().__init__()
        self.core = core

    def forward(self, sample, film):
        return self.core.body(sample, film)


def _onnx(module, args, names, dynamo: bool) -> bytes:
    f = io.BytesIO()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(module, args, f, input_names=names, output_names=["eps"], dynamo=dynamo,
                          **({"opset_version": 18} if dynamo else {"opset_version": 17}))
    return f.getvalue()


def _session(model: bytes, level: str):
    import onnxruntime as ort

    so = ort.SessionOptions()
    so.intra_op_num_threads = 1
    so.inter_op_num_threads = 1
    so.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    so.graph_optimization_level = getattr(ort.GraphOptimizationLevel, level)
    return ort.InferenceSession(model, so, providers=["CPUExecutionProvider"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=300)
    ap.add_argument("--checkpoint", default=str(policy_checkpoint()))
    add_json_argument(ap, __file__)
    a = ap.parse_args(sys.argv[1:] if argv is None else argv)
    check_writable(a.json)
    import onnxruntime as ort

    torch.set_num_threads(1)
    isa = cpu_isa()
    print(f"CPU {cpu_model() or platform.processor() or '?'} (ATen {isa['aten_cpu_capability']}; "
          f"{' '.join(isa['isa_flags'] or []) or 'flags unknown'}); torch {torch.__version__}, "
          f"onnxruntime {ort.__version__}, 1 thread")
    model = load_nomad(a.checkpoint).eval()
    gemm = GemmUnet1D(model.noise_pred_net)
    d = model.vision_encoder.obs_encoding_size
    g = torch.Generator().manual_seed(0)
    x, cond = torch.randn(8, 8, 2, generator=g), torch.randn(1, d, generator=g)
    temb, t = gemm._step_embedding(5), torch.tensor(5)
    with torch.no_grad():
        ref = model.noise_pred_net(x, t, global_cond=cond.expand(8, -1)).numpy()
    core = {"sample": x.numpy(), "temb": temb.numpy(), "cond": cond.numpy()}
    official = {"sample": x.numpy(), "timestep": t.numpy(), "cond": cond.expand(8, -1).contiguous().numpy()}
    gemm_onnx = _onnx(gemm.core, (x, temb, cond), list(core), dynamo=True)
    conv_onnx = _onnx(_Official(model.noise_pred_net), (x, t, cond.expand(8, -1)), list(official), dynamo=False)
    entries = {"fast (TorchScript GEMMs)": (lambda: gemm.traced(x, temb, cond), lambda: gemm.traced(x, temb, cond).numpy())}
    for level in ("ORT_ENABLE_BASIC", "ORT_ENABLE_EXTENDED", "ORT_ENABLE_ALL"):
        s = _session(gemm_onnx, level)
        entries[f"onnxruntime GEMMs {level[11:].lower()}"] = (lambda s=s: s.run(None, core), lambda s=s: s.run(None, core)[0])
    s = _session(conv_onnx, "ORT_ENABLE_ALL")
    entries["onnxruntime official convs all"] = (lambda: s.run(None, official), lambda: s.run(None, official)[0])
    versions = {"onnxruntime": ort.__version__}
    if importlib.util.find_spec("openvino") is not None:
        import openvino

        from odg.policy.openvino_graph import body_model
        from odg.policy.openvino_unet import openvino_model

        versions["openvino"] = openvino.__version__
        for name, graph, feed in (("openvino GEMMs", gemm_onnx, core), ("openvino official convs", conv_onnx, official)):
            req = openvino_model(graph).create_infer_request()
            entries[name] = (lambda r=req, f=feed: r.infer(f), lambda r=req, f=feed: np.array(r.infer(f)[0]))
        # the network after its FiLM GEMM (what the engine runs per denoising step): the GEMM
        # graph exported through ONNX against the one built channels last (odg.policy.openvino_graph)
        film = gemm.core.film(temb, cond)
        body_feed = {"sample": x.numpy(), "film": film.numpy()}
        body_onnx = _onnx(_Body(gemm.core), (x, film), list(body_feed), dynamo=True)
        for name, graph in (("openvino body, exported", body_onnx),
                            ("openvino body, built (the engine)", body_model(gemm.core, *x.shape[:2]))):
            req = openvino_model(graph).create_infer_request()
            entries[name] = (lambda r=req: r.infer(body_feed), lambda r=req: np.array(r.infer(body_feed)[0]))
    with torch.no_grad():
        diffs = {k: float(np.abs(out() - ref).max()) for k, (_, out) in entries.items()}
        ms = _interleaved({k: fn for k, (fn, _) in entries.items()}, a.repeats)
    base = ms["fast (TorchScript GEMMs)"]
    print(f"\none U-Net forward (8 samples), median of {a.repeats} interleaved calls (the 'body' entries: "
          "the network after its FiLM GEMM, which the engines compute once per context)")
    print(f"  {'runtime':40s} {'ms':>8s} {'/ fast':>7s}  max|diff| vs eager")
    for k in entries:
        print(f"  {k:40s} {ms[k]:8.3f} {ms[k] / base:7.3f}  {diffs[k]:.1e}")
    write_results(a.json, __file__, {**versions, "repeats": a.repeats,
                                     "ms": {k: ms[k] for k in entries}, "ratio_vs_fast": {k: ms[k] / base for k in entries},
                                     "max_abs_diff_vs_eager": diffs}, args=a, argv=argv)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
