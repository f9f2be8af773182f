"""Benchmark figures as JSON, so the README's numbers are copied from (and checked against) a file.

Every script in ``benchmarks/`` takes ``--json PATH`` (default ``benchmarks/out/<script>.json``, an
untracked folder; ``--update-tracked`` writes the tracked ``benchmarks/results/<script>.json`` that
the docs quote instead; see :func:`add_json_argument`) and, at the end of a run, calls :func:`write_results`, which writes

    {"script": "bench_step.py", "date_utc": "2026-12-13T10:00:00+00:00", "git_commit": "27b7918",
     "machine": {"processor": .., "cpu_model": .., "cpu_count": .., "cpus_usable": .., ...},
     "argv": [...], "args": {...}, "figures": {...}}

atomically (a temp file in the same folder, then ``os.replace``): a reader never sees half a file
and an interrupted run leaves the previous file in place. The scripts write it after their last
printed line (their stdout is unchanged; one ``[json] ...`` note goes to stderr) and call
:func:`check_writable` first, so a bad ``--json`` fails at the start, not after the run.

``figures`` holds every number the script prints, with its unit in the key name (``cycle_ms``,
``wall_s``, ``rss_mb``; ratios and fractions are named as such). Non-finite floats (NaN, inf) are
written as ``null``.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import sys
import tempfile
from pathlib import Path
from typing import Any

from odg.eval.provenance import cpu_flags, cpu_model, git, package_version
from odg.eval.records import write_json_atomic

BENCH_DIR = Path(__file__).resolve().parent
ROOT = BENCH_DIR.parent
RESULTS_DIR = BENCH_DIR / "results"  # tracked: the figures the docs quote
OUT_DIR = BENCH_DIR / "out"  # untracked (.gitignore): where a run writes unless asked otherwise


def default_path(script: str | Path) -> Path:
    """``benchmarks/out/<script name without .py>.json``."""
    return OUT_DIR / f"{Path(script).stem}.json"


def tracked_path(script: str | Path) -> Path:
    """``benchmarks/results/<script name without .py>.json``: the figures the docs quote."""
    return RESULTS_DIR / f"{Path(script).stem}.json"


def add_json_argument(ap: argparse.ArgumentParser, script: str | Path) -> None:
    """The ``--json PATH`` and ``--update-tracked`` options shared by all benchmark scripts: a run
    writes to the untracked ``benchmarks/out/`` unless asked to replace the tracked figures."""
    default, tracked = default_path(script), tracked_path(script)
    shown = default.relative_to(ROOT) if default.is_relative_to(ROOT) else default
    ap.add_argument("--json", type=Path, default=default, metavar="PATH",
                    help=f"write the figures printed by this run to PATH as JSON (default: {shown})")
    ap.add_argument("--update-tracked", dest="json", action="store_const", const=tracked,
                    help=f"write them to the tracked {tracked.relative_to(ROOT)} that the docs quote")


def check_writable(path: str | Path) -> None:
    """Fail now, not after a long run, when ``path``'s folder cannot be created or written."""
    path = Path(path)
    if path.is_dir():
        raise SystemExit(f"--json {path}: is a directory")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path.parent):
            pass
    except OSError as e:
        raise SystemExit(f"--json {path}: cannot write there ({e})") from None


def git_commit() -> str | None:
    """``git rev-parse --short HEAD`` of the repository, or None (no git, not a checkout)."""
    return git("rev-parse", "--short", "HEAD") or None


#: the /proc/cpuinfo flags that decide which float kernels ATen and oneDNN dispatch to
ISA_FLAGS = ("avx2", "fma", "avx512f", "avx512_vnni", "avx512_bf16", "avx512_fp16", "amx_tile", "amx_bf16")


def cpu_isa() -> dict[str, Any]:
    """The CPU's instruction set as the policy's kernels see it: ATen's dispatch capability
    (``torch.backends.cpu.get_cpu_capability()``: DEFAULT, AVX2, AVX512) and the relevant
    /proc/cpuinfo flags (None where not Linux)."""
    try:
        import torch

        capability = torch.backends.cpu.get_cpu_capability()
    except Exception:  # noqa: BLE001 - a machine without torch still gets its flags
        capability = None
    have = cpu_flags()
    return {"aten_cpu_capability": capability,
            "isa_flags": None if have is None else [f for f in ISA_FLAGS if f in have]}


def machine() -> dict[str, Any]:
    """What ran the benchmark: CPU, core counts, OS, Python and the numeric libraries' versions."""
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = None
    return {
        "processor": platform.processor() or None,
        "cpu_model": cpu_model(),
        "cpu_count": os.cpu_count(),
        "cpus_usable": usable,
        "machine": platform.machine() or None,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "torch": package_version("torch"),
        "numpy": package_version("numpy"),
        **cpu_isa(),
    }


def _plain(x: Any) -> Any:
    """JSON-ready copy: numpy scalars/arrays to Python numbers/lists, paths to str, NaN/inf to None."""
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, set)):
        return [_plain(v) for v in x]
    if isinstance(x, Path):
        return str(x)
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return x
    if isinstance(x, int):
        return int(x)
    if isinstance(x, float):
        return float(x) if math.isfinite(x) else None
    if hasattr(x, "tolist"):  # numpy scalar or array (numpy is not imported here)
        return _plain(x.tolist())
    return str(x)


def write_results(path: str | Path, script: str | Path, figures: dict[str, Any], *,
                  args: argparse.Namespace | dict | None = None, argv: list[str] | None = None) -> Path:
    """Write one run's figures with its provenance to ``path``, atomically; returns the path.

    ``argv``: the command-line arguments as given (default ``sys.argv[1:]``); ``args``: the parsed
    options (argparse namespace or dict), defaults included."""
    path = Path(path)
    if isinstance(args, argparse.Namespace):
        args = vars(args)
    doc = {
        "script": Path(script).name,
        "date_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "git_commit": git_commit(),
        "machine": machine(),
        "argv": list(sys.argv[1:] if argv is None else argv),
        "args": args or {},
        "figures": figures,
    }
    json.dumps(_plain(doc), allow_nan=False)  # refuse NaN/inf before anything is written
    write_json_atomic(path, _plain(doc))  # the records' writer: temp file, fsync, rename
    print(f"[json] figures written to {path}", file=sys.stderr, flush=True)
    return path
