"""NoMaD checkpoints in the official format: a plain ``torch.save(state_dict)`` file.

Our own checkpoints add a JSON sidecar ``<path>.json`` with the architecture kwargs (key
``"arch"``) and free-form metadata (action stats, metric waypoint spacing, data seed, ...).
Loading is always strict: a checkpoint that does not match the architecture raises
:class:`~odg.errors.CheckpointError` listing the missing, unexpected and mis-shaped keys; random
weights are never kept silently.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any, Mapping

import torch

from odg.errors import CheckpointError
from odg.policy.nomad import FULL_SIZE_ARCH, NoMaD, build_nomad

__all__ = [
    "save_nomad",
    "load_state_dict_file",
    "load_nomad",
    "read_sidecar",
    "sidecar_path",
    "diff_state_dict",
    "format_mismatch",
]

_WRAPPER_KEYS = ("state_dict", "model", "model_state_dict", "ema_model")


def sidecar_path(path: str | os.PathLike) -> Path:
    """``nomad.pth`` -> ``nomad.pth.json``."""
    return Path(str(path) + ".json")


def save_nomad(
    model: NoMaD,
    path: str | os.PathLike,
    metadata: Mapping[str, Any] | None = None,
    half: bool = False,
) -> Path:
    """Write ``model``'s state dict (official format) and the ``<path>.json`` sidecar.

    half=True stores floating-point tensors as fp16 (``load_nomad`` casts back to fp32).
    The sidecar holds ``{"arch": model.arch_kwargs, "dtype": ..., **metadata}``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    sd = {k: v.detach().cpu().contiguous() for k, v in model.state_dict().items()}  # plain NCHW, whatever the training layout
    if half:
        sd = {k: (v.half() if v.is_floating_point() else v) for k, v in sd.items()}
    tmp = path.with_name(path.name + ".tmp")
    torch.save(sd, tmp)
    os.replace(tmp, path)
    meta: dict[str, Any] = dict(metadata or {})
    meta["arch"] = dict(getattr(model, "arch_kwargs", FULL_SIZE_ARCH))
    meta["dtype"] = "float16" if half else "float32"
    sidecar_path(path).write_text(json.dumps(meta, indent=2, sort_keys=True, default=_json_default))
    return path


def _json_default(o: Any) -> Any:
    if hasattr(o, "tolist"):
        return o.tolist()
    if isinstance(o, (set, tuple)):
        return list(o)
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON-serialisable: {type(o).__name__}")


def read_sidecar(path: str | os.PathLike) -> dict[str, Any] | None:
    """The sidecar dict of checkpoint ``path``, or None if there is none."""
    sc = sidecar_path(path)
    if not sc.is_file():
        return None
    try:
        meta = json.loads(sc.read_text())
    except (OSError, ValueError) as e:
        raise CheckpointError(f"checkpoint sidecar {sc} is not valid JSON: {e}") from None
    if not isinstance(meta, dict):
        raise CheckpointError(f"checkpoint sidecar {sc} must hold a JSON object")
    return meta


def load_state_dict_file(path: str | os.PathLike) -> dict[str, torch.Tensor]:
    """Read a state dict: plain, or wrapped as {"model"|"state_dict": sd}; strips ``module.``."""
    path = Path(path)
    if not path.is_file():
        hint = (f" (a candidate of the training history: python runners/fetch_checkpoint.py {path.stem})"
                if re.fullmatch(r"nomad_sim_v\d+", path.stem) else "")
        raise CheckpointError(f"checkpoint not found: {path}{hint}")
    try:
        obj = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as e:  # noqa: BLE001 - any unpickling/zip failure means a bad file
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        if "unsupported global" in str(e).lower():  # weights_only refused a pickled class
            raise CheckpointError(
                f"checkpoint {path} holds pickled non-tensor objects; refusing an unsafe load "
                "(save a plain state dict)"
            ) from None
        msg = msg.split(". ")[0].rstrip(".")  # torch's first sentence; the rest is advice for its developers
        raise CheckpointError(
            f"checkpoint {path} is corrupt or truncated ({type(e).__name__}: {msg[:160]}); "
            "download or save it again"
        ) from None
    if isinstance(obj, Mapping) and not _is_state_dict(obj):
        for key in _WRAPPER_KEYS:
            if key in obj and isinstance(obj[key], Mapping):
                obj = obj[key]
                break
    if not isinstance(obj, Mapping) or not _is_state_dict(obj):
        raise CheckpointError(f"checkpoint {path} does not hold a state dict (got {type(obj).__name__})")
    sd = dict(obj)
    if sd and all(k.startswith("module.") for k in sd):
        sd = {k[len("module."):]: v for k, v in sd.items()}
    return sd


def _is_state_dict(obj: Mapping) -> bool:
    return len(obj) > 0 and all(isinstance(k, str) and isinstance(v, torch.Tensor) for k, v in obj.items())


def diff_state_dict(
    model: torch.nn.Module, sd: Mapping[str, torch.Tensor]
) -> tuple[list[str], list[str], list[tuple[str, tuple, tuple]]]:
    """(missing, unexpected, mis-shaped as (key, ckpt shape, model shape))."""
    ref = model.state_dict()
    missing = [k for k in ref if k not in sd]
    unexpected = [k for k in sd if k not in ref]
    shaped = [(k, tuple(sd[k].shape), tuple(ref[k].shape)) for k in ref if k in sd and sd[k].shape != ref[k].shape]
    return missing, unexpected, shaped


def format_mismatch(missing: list, unexpected: list, shaped: list, first: int = 3) -> str:
    """One-line summary, e.g. ``2 missing (a, b), 0 unexpected, 1 mis-shaped (k: ckpt (3,) vs model (4,))``."""

    def part(name: str, items: list[str]) -> str:
        if not items:
            return f"0 {name}"
        more = f", ... +{len(items) - first}" if len(items) > first else ""
        return f"{len(items)} {name} ({', '.join(items[:first])}{more})"

    shaped_s = [f"{k}: ckpt {tuple(a)} vs model {tuple(b)}" for k, a, b in shaped]
    return "; ".join([part("missing", missing), part("unexpected", unexpected), part("mis-shaped", shaped_s)])


def load_nomad(path: str | os.PathLike, device: str | torch.device = "cpu", **arch_overrides: Any) -> NoMaD:
    """Build NoMaD (sidecar arch if ``<path>.json`` exists, else full-size official, then
    ``arch_overrides``), load ``path`` strictly, cast to fp32, move to ``device``, eval mode."""
    sd = load_state_dict_file(path)
    meta = read_sidecar(path)
    arch = dict(FULL_SIZE_ARCH)
    if meta and isinstance(meta.get("arch"), Mapping):
        arch.update(meta["arch"])
    arch.update(arch_overrides)
    try:
        model = build_nomad(**arch)
    except Exception as e:  # noqa: BLE001
        raise CheckpointError(f"cannot build the architecture for {path}: {type(e).__name__}: {e}") from None
    load_into(model, sd, source=str(path))
    return model.to(device).eval()


def load_into(model: torch.nn.Module, sd: Mapping[str, torch.Tensor], source: str = "checkpoint") -> None:
    """Strictly load ``sd`` (fp16 tensors cast to the model's dtype) or raise CheckpointError."""
    missing, unexpected, shaped = diff_state_dict(model, sd)
    if missing or unexpected or shaped:
        raise CheckpointError(
            f"{source} does not match the architecture: {format_mismatch(missing, unexpected, shaped)}"
        )
    ref = model.state_dict()
    sd = {k: (v.to(ref[k].dtype) if v.is_floating_point() else v) for k, v in sd.items()}
    model.load_state_dict(sd, strict=True)
