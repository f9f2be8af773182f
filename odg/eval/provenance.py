"""Where an episode record was made: code commit, library versions, CPU and torch threads.

A rerun of the same config on the same commit, libraries and CPU gives the same trajectory; a
change in any of them can change the float rounding of the policy's convolutions, and the
closed loop amplifies a last-bit difference into a different run within a few steps. Records
carry this block (not in the config hash, so resuming is unaffected) so that a replay that does
not match its archive can be attributed to what differs, and :func:`differences` lists it.
"""

from __future__ import annotations

import functools
import platform
import subprocess
from importlib import metadata
from pathlib import Path

#: the distributions whose arithmetic reaches a trajectory (policy, physics, sensing, planning)
PACKAGES = ("torch", "numpy", "pybullet", "diffusers", "efficientnet_pytorch", "opencv-python-headless",
            "opencv-python", "shapely", "scipy")
_ROOT = Path(__file__).resolve().parents[2]


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(_ROOT), *args], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _versions() -> dict[str, str]:
    out = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return out


@functools.lru_cache(maxsize=1)
def _static() -> dict:
    commit = _git("rev-parse", "HEAD")
    status = _git("status", "--porcelain", "--untracked-files=no", "--", "odg", "conf", "run.py")
    return {"commit": commit,
            "dirty": None if status is None else bool(status),  # tracked code or config edited since commit
            "python": platform.python_version(),
            "packages": _versions(),
            "cpu": _cpu_model()}


def provenance() -> dict:
    """The record's ``provenance`` block. Torch facts are read now (threads can be set per episode)."""
    import torch

    return {**_static(),
            "torch_threads": int(torch.get_num_threads()),
            "torch_cpu_capability": str(torch.backends.cpu.get_cpu_capability())}


def _flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def differences(before: list[dict], after: list[dict]) -> dict[str, tuple[list, list]]:
    """Provenance keys whose values differ between two sets of records: key -> (values before,
    values after), each sorted and distinct; a record without the block counts as ``None``
    for every key ("not recorded"). Also listed: a key with more than one value on one side."""
    sides = []
    for records in (before, after):
        flat = [_flat(r.get("provenance") or {}) for r in records]
        sides.append(flat)
    keys = sorted({k for side in sides for f in side for k in f})
    out = {}
    for k in keys:
        vals = [sorted({str(f.get(k)) for f in side}) for side in sides]
        if vals[0] != vals[1] or len(vals[0]) > 1:
            out[k] = (vals[0], vals[1])
    return out
