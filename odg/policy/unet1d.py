"""1-D conditional U-Net noise-prediction network (Chi et al., *Diffusion Policy*, 2023).

Re-implemented from the Diffusion Policy description so that the module tree (and hence the
state-dict keys) matches ``diffusion_policy.model.diffusion.conditional_unet1d.ConditionalUnet1D``
as used by NoMaD: ``diffusion_step_encoder``, ``down_modules``, ``mid_modules``, ``up_modules``,
``final_conv``; each residual block has ``blocks.{0,1}.block.{0,1}`` (Conv1d, GroupNorm),
``cond_encoder.1`` (FiLM linear) and ``residual_conv`` (1x1 conv, only when channels change).

The network maps a noisy action chunk ``sample`` (B, T, input_dim), a diffusion step ``timestep``
and a global condition (B, global_cond_dim) to the predicted noise epsilon (B, T, input_dim).
"""

from __future__ import annotations

import math
from typing import Sequence, Union

import torch
from torch import nn

__all__ = [
    "SinusoidalPosEmb",
    "Conv1dBlock",
    "Downsample1d",
    "Upsample1d",
    "ConditionalResidualBlock1D",
    "ConditionalUnet1D",
]


class SinusoidalPosEmb(nn.Module):
    """Sinusoidal embedding of a (B,) diffusion step into (B, dim) (no parameters)."""

    def __init__(self, dim: int) -> None:
        super().__init__()
        self.dim = dim

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        half = self.dim // 2
        scale = math.log(10000) / (half - 1)
        freqs = torch.exp(torch.arange(half, device=x.device) * -scale)
        emb = x[:, None].float() * freqs[None, :]
        return torch.cat((emb.sin(), emb.cos()), dim=-1)


class Downsample1d(nn.Module):
    """Stride-2 temporal downsampling: Conv1d(dim, dim, 3, stride 2, padding 1)."""

    def __init__(self, dim: int) -> None:
        super().__init__()
        self.conv = nn.Conv1d(dim, dim, 3, 2, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.conv(x)


class Upsample1d(nn.Module):
    """Stride-2 temporal upsampling: ConvTranspose1d(dim, dim, 4, stride 2, padding 1)."""

    def __init__(self, dim: int) -> None:
        super().__init__()
        self.conv = nn.ConvTranspose1d(dim, dim, 4, 2, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.conv(x)


class Conv1dBlock(nn.Module):
    """Conv1d -> GroupNorm -> Mish (keys ``block.0`` conv, ``block.1`` norm)."""

    def __init__(self, inp_channels: int, out_channels: int, kernel_size: int, n_groups: int = 8) -> None:
        super().__init__()
        self.block = nn.Sequential(
            nn.Conv1d(inp_channels, out_channels, kernel_size, padding=kernel_size // 2),
            nn.GroupNorm(n_groups, out_channels),
            nn.Mish(),
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.block(x)


class _AddTrailingDim(nn.Module):
    """(B, C) -> (B, C, 1); stands in for einops ``Rearrange('batch t -> batch t 1')``."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x.unsqueeze(-1)


class ConditionalResidualBlock1D(nn.Module):
    """Two Conv1dBlocks with FiLM conditioning in between, plus a residual connection.

    With ``cond_predict_scale=False`` (NoMaD) the condition only adds a per-channel bias.
    """

    def __init__(
        self,
        in_channels: int,
        out_channels: int,
        cond_dim: int,
        kernel_size: int = 3,
        n_groups: int = 8,
        cond_predict_scale: bool = False,
    ) -> None:
        super().__init__()
        self.blocks = nn.ModuleList(
            [
                Conv1dBlock(in_channels, out_channels, kernel_size, n_groups=n_groups),
                Conv1dBlock(out_channels, out_channels, kernel_size, n_groups=n_groups),
            ]
        )
        cond_channels = out_channels * 2 if cond_predict_scale else out_channels
        self.cond_predict_scale = cond_predict_scale
        self.out_channels = out_channels
        self.cond_encoder = nn.Sequential(nn.Mish(), nn.Linear(cond_dim, cond_channels), _AddTrailingDim())
        self.residual_conv = (
            nn.Conv1d(in_channels, out_channels, 1) if in_channels != out_channels else nn.Identity()
        )

    def forward(self, x: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        """x: (B, in_channels, T), cond: (B, cond_dim) -> (B, out_channels, T)."""
        out = self.blocks[0](x)
        embed = self.cond_encoder(cond)
        if self.cond_predict_scale:
            embed = embed.reshape(embed.shape[0], 2, self.out_channels, 1)
            out = embed[:, 0] * out + embed[:, 1]
        else:
            out = out + embed
        out = self.blocks[1](out)
        return out + self.residual_conv(x)


class ConditionalUnet1D(nn.Module):
    """Diffusion Policy's 1-D temporal U-Net conditioned on a global vector (FiLM).

    Args:
        input_dim: action dimension (2 for NoMaD waypoints deltas).
        global_cond_dim: size of the observation/goal context vector (256).
        diffusion_step_embed_dim: size of the sinusoidal+MLP timestep embedding (256).
        down_dims: channel widths of the encoder levels (NoMaD: (64, 128, 256)).
        kernel_size, n_groups: conv kernel and GroupNorm groups (3, 8).
        cond_predict_scale: FiLM scale+bias if True, bias only if False (NoMaD: False).
    """

    def __init__(
        self,
        input_dim: int,
        local_cond_dim: int | None = None,
        global_cond_dim: int | None = None,
        diffusion_step_embed_dim: int = 256,
        down_dims: Sequence[int] = (256, 512, 1024),
        kernel_size: int = 3,
        n_groups: int = 8,
        cond_predict_scale: bool = False,
    ) -> None:
        super().__init__()
        if local_cond_dim is not None:
            raise NotImplementedError("local conditioning is not used by NoMaD")
        all_dims = [input_dim] + list(down_dims)
        start_dim = down_dims[0]
        dsed = diffusion_step_embed_dim
        diffusion_step_encoder = nn.Sequential(
            SinusoidalPosEmb(dsed),
            nn.Linear(dsed, dsed * 4),
            nn.Mish(),
            nn.Linear(dsed * 4, dsed),
        )
        cond_dim = dsed + (global_cond_dim or 0)
        in_out = list(zip(all_dims[:-1], all_dims[1:]))

        def block(i: int, o: int) -> ConditionalResidualBlock1D:
            return ConditionalResidualBlock1D(
                i, o, cond_dim=cond_dim, kernel_size=kernel_size, n_groups=n_groups,
                cond_predict_scale=cond_predict_scale,
            )

        mid_dim = all_dims[-1]
        self.mid_modules = nn.ModuleList([block(mid_dim, mid_dim), block(mid_dim, mid_dim)])

        down_modules = nn.ModuleList()
        for ind, (dim_in, dim_out) in enumerate(in_out):
            is_last = ind >= len(in_out) - 1
            down_modules.append(
                nn.ModuleList(
                    [block(dim_in, dim_out), block(dim_out, dim_out),
                     Downsample1d(dim_out) if not is_last else nn.Identity()]
                )
            )

        up_modules = nn.ModuleList()
        for ind, (dim_in, dim_out) in enumerate(reversed(in_out[1:])):
            is_last = ind >= len(in_out) - 1
            up_modules.append(
                nn.ModuleList(
                    [block(dim_out * 2, dim_in), block(dim_in, dim_in),
                     Upsample1d(dim_in) if not is_last else nn.Identity()]
                )
            )

        final_conv = nn.Sequential(
            Conv1dBlock(start_dim, start_dim, kernel_size=kernel_size),
            nn.Conv1d(start_dim, input_dim, 1),
        )

        # Same registration order as the reference (mid_modules first), so state-dict key
        # order matches the official checkpoint too.
        self.diffusion_step_encoder = diffusion_step_encoder
        self.local_cond_encoder = None
        self.up_modules = up_modules
        self.down_modules = down_modules
        self.final_conv = final_conv

    def forward(
        self,
        sample: torch.Tensor,
        timestep: Union[torch.Tensor, float, int],
        local_cond: torch.Tensor | None = None,
        global_cond: torch.Tensor | None = None,
        **kwargs,
    ) -> torch.Tensor:
        """sample (B, T, input_dim), timestep (B,) / scalar, global_cond (B, D) -> (B, T, input_dim)."""
        x = sample.transpose(1, 2)  # b t c -> b c t
        timesteps = timestep
        if not torch.is_tensor(timesteps):
            timesteps = torch.tensor([timesteps], dtype=torch.long, device=sample.device)
        elif timesteps.ndim == 0:
            timesteps = timesteps[None].to(sample.device)
        timesteps = timesteps.expand(sample.shape[0])

        global_feature = self.diffusion_step_encoder(timesteps)
        if global_cond is not None:
            global_feature = torch.cat([global_feature, global_cond], dim=-1)

        h = []
        for resnet, resnet2, downsample in self.down_modules:
            x = resnet(x, global_feature)
            x = resnet2(x, global_feature)
            h.append(x)
            x = downsample(x)
        for mid in self.mid_modules:
            x = mid(x, global_feature)
        for resnet, resnet2, upsample in self.up_modules:
            x = torch.cat((x, h.pop()), dim=1)
            x = resnet(x, global_feature)
            x = resnet2(x, global_feature)
            x = upsample(x)
        x = self.final_conv(x)
        return x.transpose(1, 2)
