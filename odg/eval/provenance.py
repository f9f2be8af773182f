"""Where an episode record was made: code commit, library versions, CPU and torch threads.

A rerun of the same config on the same commit, libraries and CPU gives the same trajectory; a
change in any of them can change the float rounding somewhere in the loop (likeliest in the
policy's kernels, whose code path depends on the CPU's instruction set), and the closed loop amplifies a last-bit difference into a different run within a few steps. Records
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


def git(*args: str) -> str | None:
    """``git <args>`` in this checkout, its stripped stdout; None without git or a checkout (an
    installed copy inside some other repository does not report that repository's commit)."""
    if not (_ROOT / ".git").exists():
        return None
    try:
        out = subprocess.run(["git", "-C", str(_ROOT), *args], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def _cpuinfo(field: str) -> str | None:
    """The first /proc/cpuinfo line's value for ``field``; None where there is none (not Linux)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith(field):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


def cpu_model() -> str | None:
    """The CPU's ``model name`` from /proc/cpuinfo; None where there is none (not Linux)."""
    return _cpuinfo("model name") or None


def cpu_flags() -> set[str] | None:
    """The CPU's instruction-set ``flags`` from /proc/cpuinfo; None where there are none."""
    flags = _cpuinfo("flags")
    return None if flags is None else set(flags.split())


def package_version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


@functools.lru_cache(maxsize=1)
def _static() -> dict:
    status = git("status", "--porcelain", "--untracked-files=no", "--", "odg", "conf", "run.py")
    versions = {name: package_version(name) for name in PACKAGES}
    return {"commit": git("rev-parse", "HEAD"),
            "dirty": None if status is None else bool(status),  # tracked code or config edited since commit
            "python": platform.python_version(),
            "packages": {k: v for k, v in versions.items() if v is not None},
            "cpu": cpu_model() or platform.processor() or platform.machine()}


def provenance() -> dict:
    """The record's ``provenance`` block. Torch facts are read now (threads can be set per episode)."""
    import torch

    from odg.numerics_env import current

    return {**_static(),
            "torch_threads": int(torch.get_num_threads()),
            "torch_cpu_capability": str(torch.backends.cpu.get_cpu_capability()),
            "numerics_env": current()}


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
    sides = [[_flat(r.get("provenance") or {}) for r in records] for records in (before, after)]
    keys = sorted({k for side in sides for f in side for k in f})
    out = {}
    for k in keys:
        vals = [sorted({str(f.get(k)) for f in side}) for side in sides]
        if vals[0] != vals[1] or len(vals[0]) > 1:
            out[k] = (vals[0], vals[1])
    return out
