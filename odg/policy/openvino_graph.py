"""The fast engine's U-Net body (:meth:`odg.policy.fast_unet._Core.body`) built directly as an
OpenVINO graph, channels last.

The GEMM network keeps PyTorch's (batch, channels, time) layout, so its ONNX export carries a
transpose before and after every GEMM, and PyTorch's Mish (a thresholded softplus, a tanh and a
product) arrives as five nodes. Built here from the same weights with OpenVINO's own operations:

* every tensor is (samples, time, channels), the layout a GEMM wants, so no transposes;
* a Conv1d is a pad, ``k`` strided slices concatenated tap-major and one MatMul with the fast
  engine's (k*Ci, Co) weight; a sequence no longer than the kernel takes the fast engine's dense
  block-Toeplitz matrix with its rows and columns reordered to time-major;
* GroupNorm is one MVN over (time, channels of the group), Mish OpenVINO's Mish;
* the transposed upsampling conv is one MatMul and two shifted adds, as in the fast engine.

Same function as the fast core to float rounding (``tests/test_policy_engine.py``); the timing
against the exported graph is in ``benchmarks/bench_runtimes.py`` (docs/performance.md). No ONNX
export is needed, so the engine needs neither onnxscript nor the export's 15-40 s.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from odg.errors import OdgError

__all__ = ["body_model"]


def _ops():
    try:
        import openvino.opset13 as ops
    except ImportError:  # OpenVINO before 2025 kept the opsets under openvino.runtime
        import openvino.runtime.opset13 as ops
    return ops


def _const(a) -> object:
    t = a.detach().cpu().numpy() if torch.is_tensor(a) else np.asarray(a)
    return _ops().constant(np.ascontiguousarray(t))


def _i64(v) -> object:
    return _ops().constant(np.asarray(v, dtype=np.int64))


def _conv(x, conv, length: int):
    """A fast-engine ``_Conv`` on (B, T, Ci) of ``length`` steps -> (B, T_out, Co), T_out."""
    ops = _ops()
    if conv.dense:
        t_out = conv.t_out
        co = conv.b.numel() // t_out
        ci = conv.w.shape[0] // length
        # the fast engine's matrix has rows (ci, t) and columns (co, t_out): time-major here
        w = conv.w.reshape(ci, length, co, t_out).permute(1, 0, 3, 2).reshape(length * ci, t_out * co)
        b = conv.b.reshape(co, t_out).t().reshape(-1)
        y = ops.add(ops.matmul(ops.reshape(x, _i64([0, -1]), special_zero=True), _const(w), False, False), _const(b))
        return ops.reshape(y, _i64([0, t_out, co]), special_zero=True), t_out
    k, stride, pad = conv.k, conv.stride, conv.pad
    t_out = (length + 2 * pad - k) // stride + 1
    if k == 1 and stride == 1 and pad == 0:
        rows = x
    else:
        xp = ops.pad(x, _i64([0, pad, 0]), _i64([0, pad, 0]), "constant", ops.constant(np.float32(0))) if pad else x
        taps = [ops.slice(xp, _i64([j]), _i64([j + stride * (t_out - 1) + 1]), _i64([stride]), _i64([1]))
                for j in range(k)]
        rows = ops.concat(taps, axis=2)  # tap-major columns, as _conv_weight's rows
    return ops.add(ops.matmul(rows, _const(conv.w), False, False), _const(conv.b)), t_out


def _conv_gn_mish(x, blk, length: int):
    ops = _ops()
    y, t = _conv(x, blk.conv, length)
    c = blk.gw.numel()
    g = ops.reshape(y, _i64([0, t, blk.groups, c // blk.groups]), special_zero=True)
    g = ops.mvn(g, _i64([1, 3]), True, float(blk.eps), "inside_sqrt")
    y = ops.add(ops.multiply(ops.reshape(g, _i64([0, t, c]), special_zero=True), _const(blk.gw)), _const(blk.gb))
    return ops.mish(y), t


def _res_block(x, blk, film, length: int):
    ops = _ops()
    out, t = _conv_gn_mish(x, blk.b0, length)
    c = blk.out_channels
    if blk.scale:
        scale, bias = ops.split(film, 1, 2).outputs()
        out = ops.add(ops.multiply(ops.reshape(scale, _i64([1, 1, c]), False), out), ops.reshape(bias, _i64([1, 1, c]), False))
    else:
        out = ops.add(out, ops.reshape(film, _i64([1, 1, c]), False))
    out, t = _conv_gn_mish(out, blk.b1, t)
    res = _conv(x, blk.res, length)[0] if blk.res is not None else x
    return ops.add(out, res), t


def _upsample(x, up, length: int):
    """(B, T, Ci) -> (B, 2T, Co): out[2m] = W1 x[m] + W3 x[m-1], out[2m+1] = W2 x[m] + W0 x[m+1]."""
    ops = _ops()
    co = up.co
    y = ops.reshape(ops.matmul(x, _const(up.w), False, False), _i64([0, length, 4, co]), special_zero=True)
    tap = [ops.squeeze(ops.slice(y, _i64([j]), _i64([j + 1]), _i64([1]), _i64([2])), _i64([2])) for j in range(4)]
    zero = ops.constant(np.float32(0))
    b = _const(up.b)
    if length > 1:
        prev = ops.pad(ops.slice(tap[3], _i64([0]), _i64([length - 1]), _i64([1]), _i64([1])), _i64([0, 1, 0]), _i64([0, 0, 0]), "constant", zero)
        nxt = ops.pad(ops.slice(tap[0], _i64([1]), _i64([length]), _i64([1]), _i64([1])), _i64([0, 0, 0]), _i64([0, 1, 0]), "constant", zero)
        even, odd = ops.add(ops.add(tap[1], b), prev), ops.add(ops.add(tap[2], b), nxt)
    else:
        even, odd = ops.add(tap[1], b), ops.add(tap[2], b)
    pair = ops.concat([ops.unsqueeze(even, _i64([2])), ops.unsqueeze(odd, _i64([2]))], axis=2)
    return ops.reshape(pair, _i64([0, 2 * length, co]), special_zero=True), 2 * length


def body_model(core: nn.Module, num_samples: int, horizon: int):
    """``core.body`` as an ``openvino.Model`` with inputs ``sample`` (num_samples, horizon, A) and
    ``film`` (1, sum of the blocks' FiLM widths), output ``eps`` (num_samples, horizon, A)."""
    import openvino as ov

    from odg.policy.fast_unet import _Upsample

    if not all(isinstance(u, (_Upsample, nn.Identity)) for u in core.up_sample):
        raise OdgError("policy.engine=openvino: this U-Net's upsampling is not a ConvTranspose1d(k=4, stride 2, "
                       "padding 1) with a bias; use policy.engine=fast")
    ops = _ops()
    action_dim = core.final_proj.b.numel()
    sample = ops.parameter([num_samples, horizon, action_dim], np.float32, name="sample")
    film_in = ops.parameter([1, sum(core.film_sizes)], np.float32, name="film")
    for p, name in ((sample, "sample"), (film_in, "film")):
        p.output(0).get_tensor().set_names({name})
    film = ops.variadic_split(film_in, _i64(1), _i64(core.film_sizes)).outputs()
    x, t, i = sample.output(0), horizon, 0
    skips = []
    for blocks, ds in zip(core.down, core.down_sample):
        x, t = _res_block(x, blocks[0], film[i], t)
        x, t = _res_block(x, blocks[1], film[i + 1], t)
        i += 2
        skips.append((x, t))
        if not isinstance(ds, nn.Identity):
            x, t = _conv(x, ds, t)
    for m in core.mid:
        x, t = _res_block(x, m, film[i], t)
        i += 1
    for blocks, us in zip(core.up, core.up_sample):
        skip, _ = skips.pop()
        x = ops.concat([x, skip], axis=2)
        x, t = _res_block(x, blocks[0], film[i], t)
        x, t = _res_block(x, blocks[1], film[i + 1], t)
        i += 2
        if not isinstance(us, nn.Identity):
            x, t = _upsample(x, us, t)
    x, t = _conv_gn_mish(x, core.final_block, t)
    x, _ = _conv(x, core.final_proj, t)
    out = ops.result(x, name="eps")
    out.output(0).get_tensor().set_names({"eps"})
    return ov.Model([out], [sample, film_in], "odg_unet_body")
