"""NoMaD's 1-D U-Net (``ConditionalUnet1D``) at inference, rewritten as a few large GEMMs.

Same function as the eager module (weights are read from it; equality to float rounding,
max |diff| ~1e-6 on the predicted noise, is asserted in ``tests/test_policy_engine.py``), but
laid out for a CPU on tiny tensors (8 samples x 8 steps x 2):

* every Conv1d is ``unfold`` + one ``addmm`` over (samples x time) rows, or, on sequences no
  longer than the kernel, one block-Toeplitz GEMM that skips the zero padding; the transposed
  upsampling conv is one GEMM and two shifted adds. oneDNN's direct convolution reaches ~25
  GFLOPS on a sequence 2 steps long, the GEMM about 3x that;
* the FiLM condition (Mish + Linear per residual block) depends only on the timestep and the
  context, not on the noisy sample, so the 16 block linears are one GEMM on the *distinct*
  context rows (1 row in deployment instead of 8 identical ones);
* the timestep embedding (sinusoid + MLP) is computed once per timestep value and cached;
* the whole forward is traced with TorchScript for the deployment shape.

Summation order differs from oneDNN's, so results differ in the last bits; ``engine.py`` keeps
a bit-exact path (``policy.engine=exact``) for users who need bitwise replays of old runs.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from odg.policy.tracing import trace_frozen
from odg.policy.unet1d import ConditionalResidualBlock1D, ConditionalUnet1D, Conv1dBlock

__all__ = ["GemmUnet1D"]

DENSE_MAX_LEN = 4  # dense block-Toeplitz up to this length (measured: as fast as 8, fewer FLOPs)


def _conv_weight(conv: nn.Conv1d) -> tuple[torch.Tensor, torch.Tensor]:
    """(Co, Ci, k) -> (k*Ci, Co) matching ``_unfold``'s (tap, channel) column order."""
    w = conv.weight.detach()
    co, ci, k = w.shape
    return w.permute(2, 1, 0).reshape(k * ci, co).contiguous(), conv.bias.detach().clone()


def _unfold(x: torch.Tensor, k: int, stride: int, pad: int) -> torch.Tensor:
    """(B, C, T) -> (B*T_out, k*C) rows of the receptive fields (tap-major columns)."""
    b, c, _ = x.shape
    xp = F.pad(x, (pad, pad)) if pad else x
    cols = xp.unfold(2, k, stride)  # (B, C, T_out, k)
    t_out = cols.shape[2]
    return cols.permute(0, 2, 3, 1).reshape(b * t_out, k * c), t_out


class _Conv(nn.Module):
    """Conv1d as GEMMs; input and output (B, C, T).

    For a sequence no longer than the kernel (``length <= k``: NoMaD's deepest level is 2 steps
    long, its kernel 3 taps) the convolution is one dense (T*Ci) x (T*Co) block-Toeplitz matrix
    applied to each sample's flattened sequence: T^2 block products instead of the k*T of
    ``unfold``, none of them on zero padding. Otherwise ``unfold`` + ``addmm`` over
    (samples x time) rows.
    """

    def __init__(self, conv: nn.Conv1d, length: int | None = None) -> None:
        super().__init__()
        self.k, self.stride, self.pad = conv.kernel_size[0], conv.stride[0], conv.padding[0]
        self.dense = (length is not None and self.stride == 1 and conv.dilation == (1,) and conv.groups == 1
                      and length <= DENSE_MAX_LEN and self.k > 1)
        if self.dense:
            ci, t = conv.in_channels, int(length)
            # rows (ci, t) and columns (co, t_out): (B, C, T) tensors flatten and unflatten as views;
            # the matrix is the conv's response to each unit input (1.0 * w: exact weights)
            with torch.no_grad():
                basis = torch.eye(t * ci, dtype=conv.weight.dtype, device=conv.weight.device).reshape(t * ci, ci, t)
                resp = F.conv1d(basis, conv.weight.detach(), None, padding=self.pad)  # (ci*t, co, t_out)
            self.t_out = resp.shape[2]
            self.register_buffer("w", resp.reshape(t * ci, -1).contiguous())  # (ci*t, co*t_out)
            self.register_buffer("b", conv.bias.detach().repeat_interleave(self.t_out).clone())
        else:
            w, b = _conv_weight(conv)
            self.register_buffer("w", w)
            self.register_buffer("b", b)
            self.t_out = 0

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        bsz = x.shape[0]
        if self.dense:
            y = torch.addmm(self.b, x.reshape(bsz, -1), self.w)
            return y.reshape(bsz, -1, self.t_out)
        if self.k == 1 and self.stride == 1 and self.pad == 0:
            rows, t_out = x.transpose(1, 2).reshape(-1, x.shape[1]), x.shape[2]
        else:
            rows, t_out = _unfold(x, self.k, self.stride, self.pad)
        y = torch.addmm(self.b, rows, self.w)
        return y.reshape(bsz, t_out, -1).transpose(1, 2)


def _input_lengths(unet: nn.Module, horizon: int) -> dict[int, int]:
    """Sequence length entering every Conv1d of ``unet`` for a ``horizon``-step chunk."""
    lengths: dict[int, int] = {}

    def record(_module, inputs) -> None:  # returns None: a value would replace the input
        lengths.setdefault(id(_module), int(inputs[0].shape[-1]))

    hooks = [m.register_forward_pre_hook(record) for m in unet.modules() if isinstance(m, nn.Conv1d)]
    try:
        p = next(unet.parameters())
        cond_dim = unet.down_modules[0][0].cond_encoder[1].in_features - unet.diffusion_step_encoder[-1].out_features
        with torch.no_grad():
            unet(torch.zeros(1, horizon, unet.final_conv[1].out_channels, dtype=p.dtype, device=p.device),
                 0, global_cond=torch.zeros(1, cond_dim, dtype=p.dtype, device=p.device))
    finally:
        for h in hooks:
            h.remove()
    return lengths


class _Upsample(nn.Module):
    """ConvTranspose1d(k=4, stride 2, padding 1) as one GEMM + two shifted adds, (B, C, T) ->
    (B, C, 2T): out[2m] = W1 x[m] + W3 x[m-1], out[2m+1] = W2 x[m] + W0 x[m+1]."""

    def __init__(self, conv: nn.ConvTranspose1d) -> None:
        super().__init__()
        w = conv.weight.detach()  # (Ci, Co, 4)
        self.register_buffer("w", w.permute(0, 2, 1).reshape(w.shape[0], -1).contiguous())  # (Ci, 4*Co)
        self.register_buffer("b", conv.bias.detach().clone())
        self.co = w.shape[1]

    @staticmethod
    def supports(conv: nn.Module) -> bool:
        return (isinstance(conv, nn.ConvTranspose1d) and conv.kernel_size == (4,) and conv.stride == (2,)
                and conv.padding == (1,) and conv.output_padding == (0,) and conv.dilation == (1,)
                and conv.groups == 1 and conv.bias is not None)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        bsz, ci, t = x.shape
        y = torch.mm(x.transpose(1, 2).reshape(-1, ci), self.w).reshape(bsz, t, 4, self.co)
        even = y[:, :, 1] + self.b
        even[:, 1:] += y[:, :-1, 3]
        odd = y[:, :, 2] + self.b
        odd[:, :-1] += y[:, 1:, 0]
        return torch.stack((even, odd), dim=2).reshape(bsz, 2 * t, self.co).transpose(1, 2)


class _ConvGnMish(nn.Module):
    def __init__(self, blk: Conv1dBlock, lengths: dict[int, int]) -> None:
        super().__init__()
        self.conv = _Conv(blk.block[0], lengths.get(id(blk.block[0])))
        gn: nn.GroupNorm = blk.block[1]
        self.groups, self.eps = gn.num_groups, gn.eps
        self.register_buffer("gw", gn.weight.detach().clone())
        self.register_buffer("gb", gn.bias.detach().clone())

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = F.group_norm(self.conv(x), self.groups, self.gw, self.gb, self.eps)
        # Mish by its definition: ATen's fused mish kernel is not vectorised on this CPU and
        # takes ~17 us on 4k elements, the three vectorised ops ~11 us.
        return y * torch.tanh(F.softplus(y))


class _ResBlock(nn.Module):
    def __init__(self, blk: ConditionalResidualBlock1D, lengths: dict[int, int]) -> None:
        super().__init__()
        self.b0, self.b1 = _ConvGnMish(blk.blocks[0], lengths), _ConvGnMish(blk.blocks[1], lengths)
        self.res = _Conv(blk.residual_conv) if isinstance(blk.residual_conv, nn.Conv1d) else None
        self.scale = blk.cond_predict_scale
        self.out_channels = blk.out_channels

    def forward(self, x: torch.Tensor, film: torch.Tensor) -> torch.Tensor:
        """film: (U, C or 2C) with U = 1 (shared) or B."""
        out = self.b0(x)
        if self.scale:
            f = film.reshape(film.shape[0], 2, self.out_channels, 1)
            out = f[:, 0] * out + f[:, 1]
        else:
            out = out + film.unsqueeze(-1)
        out = self.b1(out)
        return out + (self.res(x) if self.res is not None else x)


class _Core(nn.Module):
    """Traceable forward: (sample (B,T,A), step embedding (1,Dt), distinct conditions (U,Dc))."""

    def __init__(self, unet: ConditionalUnet1D, horizon: int) -> None:
        super().__init__()
        lengths = _input_lengths(unet, horizon)
        self.down = nn.ModuleList()
        self.down_sample = nn.ModuleList()
        for r1, r2, ds in unet.down_modules:
            self.down.append(nn.ModuleList([_ResBlock(r1, lengths), _ResBlock(r2, lengths)]))
            self.down_sample.append(_Conv(ds.conv) if not isinstance(ds, nn.Identity) else nn.Identity())
        self.mid = nn.ModuleList([_ResBlock(m, lengths) for m in unet.mid_modules])
        self.up = nn.ModuleList()
        self.up_sample = nn.ModuleList()
        for r1, r2, us in unet.up_modules:
            self.up.append(nn.ModuleList([_ResBlock(r1, lengths), _ResBlock(r2, lengths)]))
            if isinstance(us, nn.Identity):
                self.up_sample.append(nn.Identity())
            else:
                self.up_sample.append(_Upsample(us.conv) if _Upsample.supports(us.conv) else us.conv)
        self.final_block = _ConvGnMish(unet.final_conv[0], lengths)
        self.final_proj = _Conv(unet.final_conv[1])

        blocks = [b for pair in unet.down_modules for b in pair[:2]] + list(unet.mid_modules) + \
                 [b for pair in unet.up_modules for b in pair[:2]]
        lins = [b.cond_encoder[1] for b in blocks]
        self.register_buffer("film_w", torch.cat([lin.weight.detach() for lin in lins], 0).t().contiguous())
        self.register_buffer("film_b", torch.cat([lin.bias.detach() for lin in lins], 0).clone())
        self.film_sizes = [lin.out_features for lin in lins]

    def forward(self, sample: torch.Tensor, temb: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        return self.body(sample, self.film(temb.expand(cond.shape[0], -1), cond))

    def film(self, temb: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        """Every block's FiLM condition, one GEMM: rows of step embeddings (N, Dt) and contexts
        (N, Dc) -> (N, sum of the blocks' FiLM widths)."""
        return torch.addmm(self.film_b, F.mish(torch.cat([temb, cond], dim=-1)), self.film_w)

    def body(self, sample: torch.Tensor, film: torch.Tensor) -> torch.Tensor:
        """The network after its FiLM GEMM: ``film`` (U, sum of the blocks' FiLM widths)."""
        film = film.split(self.film_sizes, dim=1)
        x = sample.transpose(1, 2)
        i = 0
        skips = []
        for blocks, ds in zip(self.down, self.down_sample):
            x = blocks[0](x, film[i])
            x = blocks[1](x, film[i + 1])
            i += 2
            skips.append(x)
            x = ds(x)
        for m in self.mid:
            x = m(x, film[i])
            i += 1
        for blocks, us in zip(self.up, self.up_sample):
            x = torch.cat((x, skips.pop()), dim=1)
            x = blocks[0](x, film[i])
            x = blocks[1](x, film[i + 1])
            i += 2
            x = us(x)
        x = self.final_proj(self.final_block(x))
        return x.transpose(1, 2)


class GemmUnet1D:
    """Callable ``(sample, timestep, global_cond) -> eps`` for a ConditionalUnet1D.

    ``global_cond`` rows that are all equal (deployment: one context repeated for every sample)
    are reduced to one row before the FiLM GEMM. The deployment shape is traced; other shapes
    run the same code untraced. Grad-enabled calls go to the eager module (training).
    """

    def __init__(self, unet: ConditionalUnet1D, num_samples: int = 8, horizon: int = 8) -> None:
        if unet.local_cond_encoder is not None:
            raise NotImplementedError("local conditioning")
        self.eager = unet
        self.step_encoder = unet.diffusion_step_encoder
        with torch.no_grad():
            self.core = _Core(unet, horizon).eval()
        p = next(unet.parameters())
        self._dtype, self._device = p.dtype, p.device
        self._temb: dict[int, torch.Tensor] = {}
        action_dim = unet.final_conv[1].out_channels
        cond_dim = unet.down_modules[0][0].cond_encoder[1].in_features - self._step_embedding(0).shape[1]
        ex = (torch.zeros(num_samples, horizon, action_dim, dtype=p.dtype, device=p.device),
              self._step_embedding(0), torch.zeros(1, cond_dim, dtype=p.dtype, device=p.device))
        self._traced_shape = tuple(ex[0].shape)
        self.traced = self._deployment(ex)

    def _deployment(self, example: tuple):
        """The call ``(sample, temb, cond) -> eps`` of the deployment shape (``example``): the core
        traced. A runtime engine returns its own (:mod:`odg.policy.onnx_unet`)."""
        return trace_frozen(self.core, example)

    def _deployed(self, sample: torch.Tensor, k: int, cond: torch.Tensor) -> torch.Tensor:
        """eps at the deployment shape with one context row (what a sampling step calls)."""
        return self.traced(sample, self._step_embedding(k), cond)

    @torch.no_grad()
    def _step_embedding(self, k: int) -> torch.Tensor:
        if k not in self._temb:
            t = torch.tensor([k], dtype=torch.long, device=self._device)
            self._temb[k] = self.step_encoder(t)
        return self._temb[k]

    def __call__(self, sample: torch.Tensor, timestep, global_cond: torch.Tensor) -> torch.Tensor:
        if torch.is_grad_enabled():
            return self.eager(sample, timestep, global_cond=global_cond)
        if torch.is_tensor(timestep) and timestep.numel() != 1:
            return self.eager(sample, timestep, global_cond=global_cond)
        cond = global_cond
        if cond.shape[0] > 1 and bool((cond == cond[:1]).all()):
            cond = cond[:1]
        if tuple(sample.shape) == self._traced_shape and cond.shape[0] == 1:
            return self._deployed(sample, int(timestep), cond)
        if cond.shape[0] not in (1, sample.shape[0]):
            return self.eager(sample, timestep, global_cond=global_cond)
        return self.core(sample, self._step_embedding(int(timestep)), cond)
