"""A sweep's records as one compact file anyone can re-check: ``records.jsonl.gz``.

One JSON object per complete episode (gzip-compressed JSON lines, key order as recorded): every
field of the ``episode.json`` record — scalar results, method / env / path / seed, start / goal,
planned path, post-map obstacles, ``contacts`` and any other list or dict field, ``config`` and
``config_hash`` — except the per-step ``log``; ``trajectory`` and ``odometry`` are rounded to
1 mm / 0.001 rad. The episode directory is kept relative to the sweep dir as ``episode_dir``.
Non-finite floats are written as Python's JSON does (``NaN``, ``Infinity``) so a reload rebuilds
the same results frame. The gzip header carries no time stamp: the same records give the same
bytes.

:func:`collect_records` reads a sweep directory (re-exported by :mod:`odg.analysis.results`).
"""

from __future__ import annotations

import gzip
import io
import json
import os
import tempfile
import warnings
from pathlib import Path

ARCHIVE_NAME = "records.jsonl.gz"
#: fields left out of the archive (``_dir`` is stored relative, as ``episode_dir``)
DROPPED = ("log", "_dir")
#: pose lists rounded to :data:`DECIMALS` (1 mm, 0.001 rad)
ROUNDED = ("trajectory", "odometry")
DECIMALS = 3


def collect_records(sweep_dir: str | Path) -> list[dict]:
    """All complete ``episode.json`` records below ``sweep_dir`` (recursive), sorted by path.

    Records that fail to parse, are not JSON objects, or lack ``"complete": true`` are skipped with
    one warning giving their count. Each returned dict gets ``_dir`` (its episode directory, str).
    """
    sweep_dir = Path(sweep_dir)
    records, skipped = [], 0
    for p in sorted(sweep_dir.rglob("episode.json")):
        try:
            rec = json.loads(p.read_text())
        except (OSError, ValueError):
            skipped += 1
            continue
        if not isinstance(rec, dict) or rec.get("complete") is not True:
            skipped += 1
            continue
        rec["_dir"] = str(p.parent)
        records.append(rec)
    if skipped:
        warnings.warn(f"{skipped} episode.json file(s) below {sweep_dir} skipped "
                      "(unreadable or not complete)", stacklevel=2)
    return records


def _round(x, dec: int = DECIMALS):
    if isinstance(x, float):
        return round(x, dec)
    if isinstance(x, (list, tuple)):
        return [_round(v, dec) for v in x]
    return x


def compact_record(rec: dict, root: str | Path | None = None) -> dict:
    """The archived form of one record: :data:`DROPPED` fields removed, :data:`ROUNDED` rounded,
    ``episode_dir`` = ``_dir`` relative to ``root`` (POSIX; absent without ``_dir``)."""
    out = {k: (_round(v) if k in ROUNDED else v) for k, v in rec.items() if k not in DROPPED}
    if rec.get("_dir") is not None:
        d = Path(rec["_dir"])
        out["episode_dir"] = Path(os.path.relpath(d, root)).as_posix() if root is not None else d.name
    return out


def _jsonable(o):
    if hasattr(o, "tolist"):  # numpy arrays and scalars
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def write_archive(sweep_dir_or_records, out_path: str | Path, root: str | Path | None = None) -> Path:
    """Write ``out_path`` (gzip JSON lines, atomically) from a sweep directory (its complete
    records, :func:`collect_records`) or a list of record dicts; returns the path. ``root``: the
    dir ``episode_dir`` is relative to (default: the sweep dir, or the records' common parent)."""
    if isinstance(sweep_dir_or_records, (str, os.PathLike)):
        root = sweep_dir_or_records if root is None else root
        records = collect_records(sweep_dir_or_records)
    else:
        records = list(sweep_dir_or_records)
        dirs = [r["_dir"] for r in records if r.get("_dir") is not None]
        if root is None and dirs:
            root = os.path.commonpath(dirs) if len(set(dirs)) > 1 else str(Path(dirs[0]).parent)
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    with gzip.GzipFile(filename="", mode="wb", fileobj=buf, mtime=0) as gz:
        for r in records:
            gz.write((json.dumps(compact_record(r, root), separators=(",", ":"), default=_jsonable) + "\n").encode())
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(buf.getvalue())
        os.replace(tmp, out)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return out


def load_archive(path: str | Path) -> list[dict]:
    """The records of an archive written by :func:`write_archive`, in order; each gets ``_dir``
    (the archive's folder joined with ``episode_dir``, which need not exist any more)."""
    path = Path(path)
    records = []
    with gzip.open(path, "rt", encoding="utf-8") as f:
        for line in f:
            if line.strip():
                rec = json.loads(line)
                if "episode_dir" in rec:
                    rec["_dir"] = str(path.parent / rec["episode_dir"])
                records.append(rec)
    return records
