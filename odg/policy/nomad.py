"""NoMaD (Sridhar et al., 2024): goal-masked ViNT encoder + diffusion policy + distance head.

The module tree mirrors the official ``visualnav-transformer`` code key for key
(``train/vint_train/models/nomad/{nomad,nomad_vint}.py``) so the released ``nomad.pth`` loads
with ``strict=True`` into ``NoMaD()`` built with default arguments.

Full-size (official) model: 645 state-dict keys, 19,049,675 parameters.

The same tree can be shrunk for our own simulator checkpoints with ``width_coefficient`` /
``depth_coefficient`` (EfficientNet compound-scaling overrides), ``obs_encoding_size``,
the transformer sizes and the U-Net ``down_dims``.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Sequence

import torch
from efficientnet_pytorch import EfficientNet
from torch import nn

from odg.policy.unet1d import ConditionalUnet1D

__all__ = [
    "NoMaD",
    "NoMaD_ViNT",
    "DenseNetwork",
    "PositionalEncoding",
    "replace_bn_with_gn",
    "build_nomad",
    "FULL_SIZE_ARCH",
]

#: Architecture kwargs of the official NoMaD release (``train/config/nomad.yaml``).
FULL_SIZE_ARCH: dict[str, Any] = {
    "encoder": "efficientnet-b0",
    "width_coefficient": None,
    "depth_coefficient": None,
    "obs_encoding_size": 256,
    "context_size": 3,
    "mha_num_attention_heads": 4,
    "mha_num_attention_layers": 4,
    "mha_ff_dim_factor": 4,
    "down_dims": (64, 128, 256),
    "image_size": 96,
}


# --------------------------------------------------------------------------------------------
# GroupNorm replacement (official ``replace_bn_with_gn`` / ``replace_submodules``)
# --------------------------------------------------------------------------------------------
def _gn_groups(num_channels: int, features_per_group: int) -> int:
    """``C // features_per_group`` as in the official code; for the scaled-down variants (where
    that is 0 or does not divide C) the largest divisor of C not above it (at least 1)."""
    g = max(1, num_channels // features_per_group)
    while num_channels % g:
        g -= 1
    return g


def replace_submodules(
    root_module: nn.Module,
    predicate: Callable[[nn.Module], bool],
    func: Callable[[nn.Module], nn.Module],
) -> nn.Module:
    """Replace every submodule selected by ``predicate`` with ``func(module)``, keeping names."""
    if predicate(root_module):
        return func(root_module)
    targets = [name.split(".") for name, m in root_module.named_modules(remove_duplicate=True) if predicate(m)]
    for *parent, k in targets:
        parent_module = root_module.get_submodule(".".join(parent)) if parent else root_module
        if isinstance(parent_module, nn.Sequential):
            parent_module[int(k)] = func(parent_module[int(k)])
        else:
            setattr(parent_module, k, func(getattr(parent_module, k)))
    assert not any(predicate(m) for m in root_module.modules())
    return root_module


def replace_bn_with_gn(root_module: nn.Module, features_per_group: int = 16) -> nn.Module:
    """Replace every BatchNorm2d(C) by GroupNorm(C // features_per_group, C) (names kept)."""
    return replace_submodules(
        root_module,
        predicate=lambda m: isinstance(m, nn.BatchNorm2d),
        func=lambda m: nn.GroupNorm(_gn_groups(m.num_features, features_per_group), m.num_features),
    )


# --------------------------------------------------------------------------------------------
class PositionalEncoding(nn.Module):
    """Fixed sinusoidal positional encoding; buffer ``pos_enc`` of shape (1, max_seq_len, d_model)."""

    def __init__(self, d_model: int, max_seq_len: int = 6) -> None:
        super().__init__()
        pos_enc = torch.zeros(max_seq_len, d_model)
        pos = torch.arange(0, max_seq_len, dtype=torch.float).unsqueeze(1)
        div_term = torch.exp(torch.arange(0, d_model, 2).float() * (-math.log(10000.0) / d_model))
        pos_enc[:, 0::2] = torch.sin(pos * div_term)
        pos_enc[:, 1::2] = torch.cos(pos * div_term)
        self.register_buffer("pos_enc", pos_enc.unsqueeze(0))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x + self.pos_enc[:, : x.shape[1], :]


def _efficientnet(name: str, in_channels: int, width: float | None, depth: float | None) -> EfficientNet:
    overrides = {}
    if width is not None:
        overrides["width_coefficient"] = float(width)
    if depth is not None:
        overrides["depth_coefficient"] = float(depth)
    net = EfficientNet.from_name(name, in_channels=in_channels, **overrides)
    return replace_bn_with_gn(net)


class NoMaD_ViNT(nn.Module):  # noqa: N801 (official name)
    """Goal-maskable ViNT observation/goal encoder of NoMaD (paper Sec. III-A).

    Inputs: ``obs_img`` (B, 3*(context_size+1), H, W), oldest frame first, ImageNet-normalised;
    ``goal_img`` (B, 3, H, W); ``input_goal_mask`` (B,) long/bool, 1 = goal masked (exploration).
    Tokens are ``[o_{t-C}, ..., o_t, obsgoal]``; the goal token is removed from attention with a
    key-padding mask and from the mean pooling (remaining tokens rescaled by (C+2)/(C+1)).
    Output: context vector c_t of shape (B, obs_encoding_size).
    """

    def __init__(
        self,
        context_size: int = 3,
        obs_encoder: str = "efficientnet-b0",
        obs_encoding_size: int = 256,
        mha_num_attention_heads: int = 4,
        mha_num_attention_layers: int = 4,
        mha_ff_dim_factor: int = 4,
        width_coefficient: float | None = None,
        depth_coefficient: float | None = None,
    ) -> None:
        super().__init__()
        if obs_encoder.split("-")[0] != "efficientnet":
            raise NotImplementedError(f"unsupported obs encoder {obs_encoder!r}")
        self.obs_encoding_size = obs_encoding_size
        self.goal_encoding_size = obs_encoding_size
        self.context_size = context_size

        self.obs_encoder = _efficientnet(obs_encoder, 3, width_coefficient, depth_coefficient)
        self.num_obs_features = self.obs_encoder._fc.in_features
        self.obs_encoder_type = "efficientnet"
        # Official: goal encoder is always efficientnet-b0 (same name as obs encoder there).
        self.goal_encoder = _efficientnet(obs_encoder, 6, width_coefficient, depth_coefficient)
        self.num_goal_features = self.goal_encoder._fc.in_features

        self.compress_obs_enc = (
            nn.Linear(self.num_obs_features, obs_encoding_size)
            if self.num_obs_features != obs_encoding_size else nn.Identity()
        )
        self.compress_goal_enc = (
            nn.Linear(self.num_goal_features, obs_encoding_size)
            if self.num_goal_features != obs_encoding_size else nn.Identity()
        )

        self.positional_encoding = PositionalEncoding(obs_encoding_size, max_seq_len=context_size + 2)
        self.sa_layer = nn.TransformerEncoderLayer(
            d_model=obs_encoding_size,
            nhead=mha_num_attention_heads,
            dim_feedforward=mha_ff_dim_factor * obs_encoding_size,
            activation="gelu",
            batch_first=True,
            norm_first=True,
        )
        # Deep-copies sa_layer: keys sa_layer.* and sa_encoder.layers.{i}.* both exist (official).
        # enable_nested_tensor=False only silences the warning: torch disables it for norm_first.
        self.sa_encoder = nn.TransformerEncoder(
            self.sa_layer, num_layers=mha_num_attention_layers, enable_nested_tensor=False
        )

        # Goal masks (plain tensors, not buffers, as in the official code; 0 = keep, 1 = mask).
        n_tok = context_size + 2
        self.goal_mask = torch.zeros((1, n_tok), dtype=torch.bool)
        self.goal_mask[:, -1] = True
        self.no_mask = torch.zeros((1, n_tok), dtype=torch.bool)
        self.all_masks = torch.cat([self.no_mask, self.goal_mask], dim=0)
        self.avg_pool_mask = torch.cat(
            [1 - self.no_mask.float(), (1 - self.goal_mask.float()) * (n_tok / (n_tok - 1))], dim=0
        )

    # -- pieces (split so per-frame observation features could be cached at deployment) --------
    @staticmethod
    def _pooled_features(net: EfficientNet, x: torch.Tensor) -> torch.Tensor:
        f = net.extract_features(x)
        f = net._avg_pooling(f)
        if net._global_params.include_top:
            f = f.flatten(start_dim=1)
            f = net._dropout(f)
        return f

    def encode_obs_frames(self, frames: torch.Tensor) -> torch.Tensor:
        """Per-frame observation tokens: (N, 3, H, W) -> (N, obs_encoding_size)."""
        return self.compress_obs_enc(self._pooled_features(self.obs_encoder, frames))

    def encode_obsgoal(self, current_frame: torch.Tensor, goal_img: torch.Tensor) -> torch.Tensor:
        """Goal token from cat(current frame, goal) on channels: -> (B, 1, obs_encoding_size)."""
        obsgoal = torch.cat([current_frame, goal_img], dim=1)
        enc = self.compress_goal_enc(self._pooled_features(self.goal_encoder, obsgoal))
        if enc.dim() == 2:
            enc = enc.unsqueeze(1)
        return enc

    def fuse(
        self, obs_tokens: torch.Tensor, goal_token: torch.Tensor, input_goal_mask: torch.Tensor | None
    ) -> torch.Tensor:
        """Transformer over ``[obs_tokens (B, C+1, D), goal_token (B, 1, D)]`` -> (B, D)."""
        device = obs_tokens.device
        tokens = torch.cat((obs_tokens, goal_token), dim=1)
        if input_goal_mask is not None:
            idx = input_goal_mask.to(device).long().reshape(-1)
            src_key_padding_mask = torch.index_select(self.all_masks.to(device), 0, idx)
        else:
            src_key_padding_mask = None
        tokens = self.positional_encoding(tokens)
        out = self.sa_encoder(tokens, src_key_padding_mask=src_key_padding_mask)
        if src_key_padding_mask is not None:
            avg_mask = torch.index_select(self.avg_pool_mask.to(device), 0, idx).unsqueeze(-1)
            out = out * avg_mask
        return torch.mean(out, dim=1)

    def forward(
        self, obs_img: torch.Tensor, goal_img: torch.Tensor, input_goal_mask: torch.Tensor | None = None
    ) -> torch.Tensor:
        c = self.context_size
        goal_token = self.encode_obsgoal(obs_img[:, 3 * c:, :, :], goal_img)
        # Frames split by 3 channels and stacked on the batch axis (frame-major), as official.
        frames = torch.cat(torch.split(obs_img, 3, dim=1), dim=0)
        obs_enc = self.encode_obs_frames(frames)
        obs_enc = obs_enc.reshape((c + 1, -1, self.obs_encoding_size)).transpose(0, 1)
        return self.fuse(obs_enc, goal_token, input_goal_mask)


class DenseNetwork(nn.Module):
    """Temporal-distance head: Linear(D, D/4)-ReLU-Linear(D/4, D/16)-ReLU-Linear(D/16, 1)."""

    def __init__(self, embedding_dim: int) -> None:
        super().__init__()
        self.embedding_dim = embedding_dim
        self.network = nn.Sequential(
            nn.Linear(embedding_dim, embedding_dim // 4),
            nn.ReLU(),
            nn.Linear(embedding_dim // 4, embedding_dim // 16),
            nn.ReLU(),
            nn.Linear(embedding_dim // 16, 1),
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.network(x.reshape((-1, self.embedding_dim)))


class NoMaD(nn.Module):
    """NoMaD: ``vision_encoder`` (NoMaD_ViNT), ``noise_pred_net`` (ConditionalUnet1D),
    ``dist_pred_net`` (DenseNetwork), dispatched by name exactly as the official model::

        c = model("vision_encoder", obs_img=..., goal_img=..., input_goal_mask=...)
        eps = model("noise_pred_net", sample=..., timestep=..., global_cond=c)
        d = model("dist_pred_net", obsgoal_cond=c)

    Defaults build the full-size official architecture (19,049,675 parameters). ``arch_kwargs``
    holds the constructor arguments (JSON-serialisable) for checkpoint sidecars.
    """

    def __init__(
        self,
        encoder: str = "efficientnet-b0",
        width_coefficient: float | None = None,
        depth_coefficient: float | None = None,
        obs_encoding_size: int = 256,
        context_size: int = 3,
        mha_num_attention_heads: int = 4,
        mha_num_attention_layers: int = 4,
        mha_ff_dim_factor: int = 4,
        down_dims: Sequence[int] = (64, 128, 256),
        image_size: int = 96,
        action_dim: int = 2,
        cond_predict_scale: bool = False,
    ) -> None:
        super().__init__()
        self.vision_encoder = NoMaD_ViNT(
            context_size=context_size,
            obs_encoder=encoder,
            obs_encoding_size=obs_encoding_size,
            mha_num_attention_heads=mha_num_attention_heads,
            mha_num_attention_layers=mha_num_attention_layers,
            mha_ff_dim_factor=mha_ff_dim_factor,
            width_coefficient=width_coefficient,
            depth_coefficient=depth_coefficient,
        )
        self.noise_pred_net = ConditionalUnet1D(
            input_dim=action_dim,
            global_cond_dim=obs_encoding_size,
            down_dims=list(down_dims),
            cond_predict_scale=cond_predict_scale,
        )
        self.dist_pred_net = DenseNetwork(embedding_dim=obs_encoding_size)
        # image_size is not passed to EfficientNet: the official model keeps the B0 default
        # (224) for its static "same" padding, which gives identical padding for 96x96 inputs.
        self.arch_kwargs: dict[str, Any] = {
            "encoder": encoder,
            "width_coefficient": width_coefficient,
            "depth_coefficient": depth_coefficient,
            "obs_encoding_size": int(obs_encoding_size),
            "context_size": int(context_size),
            "mha_num_attention_heads": int(mha_num_attention_heads),
            "mha_num_attention_layers": int(mha_num_attention_layers),
            "mha_ff_dim_factor": int(mha_ff_dim_factor),
            "down_dims": [int(d) for d in down_dims],
            "image_size": int(image_size),
            "action_dim": int(action_dim),
            "cond_predict_scale": bool(cond_predict_scale),
        }

    @property
    def context_size(self) -> int:
        return self.vision_encoder.context_size

    @property
    def encoding_size(self) -> int:
        return self.vision_encoder.obs_encoding_size

    def forward(self, func_name: str, **kwargs: Any) -> torch.Tensor:
        if func_name == "vision_encoder":
            return self.vision_encoder(
                kwargs["obs_img"], kwargs["goal_img"], input_goal_mask=kwargs["input_goal_mask"]
            )
        if func_name == "noise_pred_net":
            return self.noise_pred_net(
                sample=kwargs["sample"], timestep=kwargs["timestep"], global_cond=kwargs["global_cond"]
            )
        if func_name == "dist_pred_net":
            return self.dist_pred_net(kwargs["obsgoal_cond"])
        raise NotImplementedError(func_name)


def build_nomad(**arch: Any) -> NoMaD:
    """Build a NoMaD from (possibly partial) architecture kwargs; missing ones = full size.

    Unknown keys are ignored so older/newer sidecars still load.
    """
    import inspect as _inspect

    allowed = set(_inspect.signature(NoMaD.__init__).parameters) - {"self"}
    kwargs = {k: v for k, v in arch.items() if k in allowed}
    if "down_dims" in kwargs and kwargs["down_dims"] is not None:
        kwargs["down_dims"] = tuple(kwargs["down_dims"])
    return NoMaD(**kwargs)
