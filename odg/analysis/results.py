"""Collect episode records of a sweep directory (or its archive) into one results table.

A Hydra multirun writes one subdirectory per episode (any depth below the sweep dir) holding an
``episode.json``; only final records (``"complete": true``) are used. :func:`collect_records`
lives in :mod:`odg.analysis.archive` (re-exported here), which also writes and reads a sweep's
``records.jsonl.gz``.
"""

from __future__ import annotations

import math
import os
import tempfile
import warnings
from pathlib import Path

import pandas as pd

from odg.analysis.archive import collect_records  # lives there; also importable from here
from odg.config import NON_RESULT_KEYS, drop_neutral
from odg.labels import ordered_envs, ordered_methods

COLUMNS: tuple[str, ...] = (
    "method", "env", "path", "seed", "success", "closeness_m", "collided", "collisions", "spl",
    "path_length_m", "shortest_path_m", "steps", "sim_time_s", "wall_time_s", "replans",
    "spl_collision_free", "impacts", "contact_time_s", "obstacle_displacement_m", "min_clearance_m",
)
_DTYPES = {
    "method": str, "env": str, "path": "Int64", "seed": "Int64", "success": bool,
    "closeness_m": float, "collided": bool, "collisions": "Int64", "spl": float,
    "path_length_m": float, "shortest_path_m": float, "steps": "Int64", "sim_time_s": float,
    "wall_time_s": float, "replans": "Int64",
    "spl_collision_free": float, "impacts": "Int64", "contact_time_s": float, "obstacle_displacement_m": float,
    "min_clearance_m": float,
}


def sort_frame(df: pd.DataFrame) -> pd.DataFrame:
    """Sort by env (paper order), method (paper order), path, seed."""
    if df.empty:
        return df.reset_index(drop=True)
    env_rank = {e: i for i, e in enumerate(ordered_envs(df["env"]))}
    meth_rank = {m: i for i, m in enumerate(ordered_methods(df["method"]))}
    key = pd.DataFrame({
        "e": df["env"].map(env_rank), "m": df["method"].map(meth_rank),
        "p": df["path"], "s": df["seed"],
    })
    return df.loc[key.sort_values(["e", "m", "p", "s"], kind="stable").index].reset_index(drop=True)


def env_seed_of(record: dict):
    """``config.env.seed`` of an episode record (a generated env's layout seed), or None."""
    env = (record.get("config") or {}).get("env") if isinstance(record.get("config"), dict) else None
    seed = env.get("seed") if isinstance(env, dict) else None
    return seed if isinstance(seed, int) and not isinstance(seed, bool) else None


def episode_key(record: dict) -> tuple:
    """What names one episode of a record set: (method, env, layout seed, path, seed)."""
    return record["method"], record["env"], env_seed_of(record), record["path"], record["seed"]


#: config keys that define the *method* (or do not change the episode): everything else in an
#: episode's config is its condition, which paired comparisons must hold equal. A dotted key is a
#: sub-node: the onboard BEV (``mapper.bev``) is the method's local perception (odg_plus_geo
#: centres its window), the overhead mapping beside it is the condition's.
_METHOD_KEYS = ("method", "guidance", "selector", "replanner", "execution", "memory", "local_planner",
                "mapper.bev") + NON_RESULT_KEYS


def _without(node: dict, keys) -> dict:
    """``node`` without ``keys`` (dotted: a nested key), copying only the dicts it changes."""
    out = dict(node)
    for key in keys:
        head, _, rest = key.partition(".")
        if rest and isinstance(out.get(head), dict):
            out[head] = _without(out[head], [rest])
        elif not rest:
            out.pop(head, None)
    return out


def condition_of(record: dict) -> str:
    """Hash of an episode's config without the method-defining keys (:data:`_METHOD_KEYS`): two
    methods' episodes pair iff their conditions match (env, path, seed, episode rules, odometry
    noise, policy, ... are all in it, so episodes of two checkpoints never pair in one table).
    The onboard BEV (``mapper.bev``) counts as the method's; the overhead mapping does not. The
    checkpoint counts by its file name: its absolute path names the clone a sweep ran in (the
    records do not hold the weights' digest that :func:`odg.config.config_hash` uses)."""
    import hashlib
    import json

    cfg = record.get("config") if isinstance(record.get("config"), dict) else {}
    node = drop_neutral(_without(cfg, _METHOD_KEYS))  # a group added later, at its default, is no condition
    pol = node.get("policy")
    if isinstance(pol, dict) and isinstance(pol.get("checkpoint"), str):
        node["policy"] = {**pol, "checkpoint": Path(pol["checkpoint"]).name}
    return hashlib.sha256(json.dumps(node, sort_keys=True, default=str).encode()).hexdigest()[:12]


def records_to_frame(records: list[dict], with_env_seed: bool = False) -> pd.DataFrame:
    """One row per episode with the scalar columns :data:`COLUMNS` (missing values NaN/NA),
    sorted as :func:`sort_frame`; ``with_env_seed`` adds ``env_seed`` (:func:`env_seed_of`, NA
    for hand-made envs), the key that pairs episodes of generated layouts across methods."""
    rows = [{c: r.get(c) for c in COLUMNS} for r in records]
    df = pd.DataFrame(rows, columns=list(COLUMNS))
    if any("obstacles_reseeded" in r for r in records):  # scene re-drawn per episode (stats clusters)
        df["obstacles_reseeded"] = [r.get("obstacles_reseeded") is True for r in records]
    if any("moving_collisions" in r for r in records):  # moving obstacles (odg/sim/movers.py); NaN elsewhere
        df["moving_collided"] = [float(r["moving_collisions"] > 0) if "moving_collisions" in r else math.nan
                                 for r in records]
        df["min_moving_clearance_m"] = [math.nan if r.get("min_moving_clearance_m") is None
                                        else float(r["min_moving_clearance_m"]) for r in records]
    if any("barn_score" in r for r in records):  # BARN courses (odg/eval/report.py::barn_fields); NaN elsewhere
        df["barn_score"] = [math.nan if r.get("barn_score") is None else float(r["barn_score"]) for r in records]
    if with_env_seed:
        df["env_seed"] = pd.array([env_seed_of(r) for r in records], dtype="Int64")
        df["condition"] = [condition_of(r) for r in records]
    for c, t in _DTYPES.items():
        if c not in df.columns:
            continue
        if t is bool:
            df[c] = df[c].fillna(False).astype(bool)
        elif t is float:
            df[c] = pd.to_numeric(df[c], errors="coerce").astype(float)
        elif t is str:
            df[c] = df[c].astype(str)
        else:
            df[c] = pd.to_numeric(df[c], errors="coerce").astype(t)
    return sort_frame(df)


def write_results_csv(sweep_dir: str | Path, records: list[dict] | None = None) -> Path:
    """(Re)write ``<sweep_dir>/results.csv`` from the sweep's records, atomically; returns its path.

    ``records`` defaults to :func:`collect_records` of ``sweep_dir``.
    """
    sweep_dir = Path(sweep_dir)
    if records is None:
        records = collect_records(sweep_dir)
    df = records_to_frame(records)
    out = sweep_dir / "results.csv"
    fd, tmp = tempfile.mkstemp(prefix=".results.", suffix=".csv.tmp", dir=sweep_dir)
    try:
        with os.fdopen(fd, "w", newline="") as f:
            df.to_csv(f, index=False)
        os.replace(tmp, out)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return out


def read_results_csv(path: str | Path) -> pd.DataFrame:
    """Read a ``results.csv`` written by :func:`write_results_csv` (sorted as :func:`sort_frame`)."""
    df = pd.read_csv(path)
    for c in ("success", "collided"):
        if c in df and df[c].dtype != bool:
            df[c] = df[c].astype(str).str.lower().isin(("true", "1", "1.0"))
    for c in ("method", "env"):
        if c in df:
            df[c] = df[c].astype(str)
    return sort_frame(df)


def report_dir(records: str | Path, out: str | Path | None = None) -> Path:
    """Where a runner writes what it made of ``records`` (a sweep dir or its archive): ``out``,
    else the sweep dir itself or the archive's folder; made if missing."""
    records = Path(records)
    d = Path(out) if out is not None else (records.parent if records.is_file() else records)
    d.mkdir(parents=True, exist_ok=True)
    return d


def load_sweep_records(sweep_dir: str | Path) -> list[dict]:
    """Complete records of a sweep for the runners, from a sweep directory or its archive file
    (``records.jsonl.gz``, :func:`odg.analysis.archive.load_archive`): skipped files reported on
    stderr, and a one-line :class:`~odg.errors.OdgError` for a missing path, an unreadable archive
    or no records."""
    import sys

    from odg.analysis.archive import load_archive
    from odg.errors import OdgError

    sweep = Path(sweep_dir)
    if sweep.is_file():
        try:
            records = load_archive(sweep)
        except (OSError, EOFError, ValueError) as e:
            raise OdgError(f"{sweep} is not a readable records archive ({type(e).__name__}: {e})") from None
        if not records:
            raise OdgError(f"no records in archive {sweep}")
        return records
    if not sweep.is_dir():
        raise OdgError(f"sweep directory or records archive {sweep} does not exist")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        records = collect_records(sweep)
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    if not records:
        raise OdgError(f"no complete episode.json records below {sweep}")
    return records
