"""Episode records: JSON written atomically, found again by config hash on a rerun.

No record holds a NaN or inf metric: :func:`check_record` refuses one before it is written (the
config schema, :mod:`odg.schema`, keeps bad values from reaching an episode; this is the last
line of defence), and :func:`load_complete_record` treats an older such record as unfinished.
Only top-level numbers are checked (the metrics, counts and times); nested diagnostics may hold
inf with a meaning (a per-step clearance that was never within range) and are left alone.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from odg.errors import OdgError

RECORD_NAME = "episode.json"


def _default(o: Any):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, np.bool_):
        return bool(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def nonfinite_fields(rec: dict) -> list[str]:
    """Top-level numeric fields of a record whose value is NaN or inf (booleans and None pass)."""
    bad = []
    for k, v in rec.items():
        if isinstance(v, (bool, np.bool_)) or v is None:
            continue
        if isinstance(v, (int, float, np.integer, np.floating)) and not math.isfinite(float(v)):
            bad.append(k)
    return bad


def check_record(rec: dict, name: str = RECORD_NAME) -> None:
    """Refuse (raise :class:`OdgError` naming the field) a record with a NaN or inf metric."""
    bad = nonfinite_fields(rec)
    if bad:
        what = ", ".join(f"{k}={float(rec[k])!r}" for k in bad)
        raise OdgError(f"{name} not written: {what} is not a finite number; a NaN or inf metric is a "
                       "broken episode, not a result (rerun with ODG_DEBUG=1 and check the config)")


def remove_stale_temps(run_dir: str | Path, name: str = RECORD_NAME) -> list[Path]:
    """Delete ``.<name>.*.tmp`` files (made by :func:`write_json_atomic`) that a writer killed
    before its rename left in ``run_dir``; returns what was removed. Call it before an episode
    runs in ``run_dir`` (nothing else writes there then)."""
    removed = []
    d = Path(run_dir)
    if not d.is_dir():
        return removed
    for p in d.glob(f".{name}.*.tmp"):
        try:
            if p.is_file() and not p.is_symlink():
                p.unlink()
                removed.append(p)
        except OSError:
            pass  # someone else removed it, or no permission: the writer does not need it gone
    return removed


def write_json_atomic(path: str | Path, obj: Any) -> Path:
    """Write ``obj`` as JSON to a temp file in the same folder, fsync, then rename over ``path``:
    a reader (or a rerun after a kill) sees either the old file or the complete new one."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(obj, f, default=_default, indent=1)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)
    return path


def _fsync_dir(folder: Path) -> None:
    """Make the rename itself durable (best effort: not every OS/filesystem allows it)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def load_complete_record(run_dir: str | Path, config_hash: str | tuple[str, ...]) -> dict | None:
    """The record in ``run_dir`` if it is complete and made from the same config (its hash, or
    any of a tuple of hashes: :func:`odg.config.result_hashes`), else None (a missing,
    half-written, corrupt or stale record, or one with a NaN or inf metric, means: run the
    episode)."""
    accepted = (config_hash,) if isinstance(config_hash, str) else tuple(config_hash)
    p = Path(run_dir) / RECORD_NAME
    try:
        rec = json.loads(p.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(rec, dict) or rec.get("complete") is not True or rec.get("config_hash") not in accepted:
        return None
    if nonfinite_fields(rec):  # written before records were checked: not a result, run it again
        return None
    return rec
