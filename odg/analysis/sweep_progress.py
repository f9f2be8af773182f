"""Progress of a sweep, read from its files only (any launcher: the workers are other processes).

Each job of a multirun leaves :data:`STATUS_NAME` in its run dir when it ends
(:class:`odg.callbacks.SweepProgress`): ``{"status": "done" | "skipped" | "failed",
"session": ...}``, ``skipped`` = its complete record existed already (resumed). :func:`count_progress`
counts them for one session; :func:`progress_line` is the line the sweep prints. The number of
jobs is the basic sweeper's cartesian product of ``hydra.sweeper.params`` and the command line
(:func:`sweep_jobs`, Hydra's own splitting). :func:`sweep_cells` compares the records of a sweep
dir with the jobs of its ``multirun.yaml``, per (method, env, path) cell, for ``runners/tables.py``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

STATUS_NAME = ".odg_job.json"
STATUSES = ("done", "skipped", "failed")
SWEEP_CONFIG = "multirun.yaml"  # written by Hydra's basic sweeper into the sweep dir at its start
CELL_KEYS = ("method", "env", "path")


@dataclass(frozen=True)
class Progress:
    """Jobs of one sweep session that ended, by outcome; ``total`` None when unknown."""

    done: int = 0
    failed: int = 0
    skipped: int = 0
    total: int | None = None

    @property
    def finished(self) -> int:
        return self.done + self.failed + self.skipped


def sweep_jobs(task_overrides, params=None) -> list[list[str]]:
    """Every job's overrides, in launch order, as Hydra's basic sweeper makes them: ``params``
    (``hydra.sweeper.params``) first, then the command line's ``task_overrides``, the later one of
    a key winning, and the cartesian product of the comma-separated (or ``range``/``choice``)
    values. Raises what Hydra raises for a sweep it cannot expand here (``glob``)."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    args = [f"{k}={v}" for k, v in dict(params or {}).items()] + [str(o) for o in task_overrides]
    overrides = OverridesParser.create().parse_overrides(args)
    return [list(job) for job in BasicSweeper.split_arguments(overrides, None)[0]]


def jobs_of_config(hydra_cfg) -> list[list[str]] | None:
    """The job list of a multirun's ``hydra`` node (a dict or DictConfig), or None when its
    sweeper is not the basic one or its sweep cannot be expanded without Hydra's config loader."""
    try:
        sweeper = hydra_cfg.get("sweeper") or {}
        if not str(sweeper.get("_target_", "")).endswith("BasicSweeper"):
            return None
        task = (hydra_cfg.get("overrides") or {}).get("task") or []
        return sweep_jobs(list(task), sweeper.get("params"))
    except Exception:  # noqa: BLE001 - progress is informative only: unknown total, not a failure
        return None


def read_status(run_dir: str | Path) -> dict | None:
    """The :data:`STATUS_NAME` of a job's run dir, or None (missing, unreadable, or not a status)."""
    try:
        st = json.loads((Path(run_dir) / STATUS_NAME).read_text())
    except (OSError, ValueError):
        return None
    return st if isinstance(st, dict) and st.get("status") in STATUSES else None


def count_progress(sweep_dir: str | Path, session: str | None = None, total: int | None = None,
                   cache: dict | None = None) -> Progress:
    """Outcomes of the jobs below ``sweep_dir`` whose status file names ``session`` (all sessions
    when None). ``cache`` (a dict kept by the caller) skips re-reading unchanged status files."""
    counts = dict.fromkeys(STATUSES, 0)
    for p in Path(sweep_dir).rglob(STATUS_NAME):
        try:
            stamp = p.stat().st_mtime_ns
        except OSError:
            continue
        hit = cache.get(p) if cache is not None else None
        if hit is not None and hit[0] == stamp:
            st = hit[1]
        else:
            st = read_status(p.parent)
            if cache is not None:
                cache[p] = (stamp, st)
        if st is not None and (session is None or st.get("session") == session):
            counts[st["status"]] += 1
    return Progress(total=total, **counts)


def format_duration(seconds: float) -> str:
    """``MM:SS`` or ``H:MM:SS`` (tqdm's format)."""
    from tqdm import tqdm

    return tqdm.format_interval(max(0, int(round(seconds))))


def eta_seconds(p: Progress, elapsed_s: float, first_done: tuple[float, int] | None = None) -> float | None:
    """Time left at this session's rate of episodes actually run (skipped and failed ones are
    not in the rate); None while unknown (no total, or nothing run yet). ``first_done`` =
    (elapsed time, done count) when the first episodes ended: once more have ended since, the
    rate is taken from then on, without the start-up (imports, workers, first scene)."""
    if p.total is None:
        return None
    left = max(0, p.total - p.finished)
    if left == 0:
        return 0.0
    if p.done == 0 or elapsed_s <= 0:
        return None
    if first_done is not None and p.done > first_done[1] and elapsed_s > first_done[0]:
        return left * (elapsed_s - first_done[0]) / (p.done - first_done[1])
    return left * elapsed_s / p.done


def progress_line(p: Progress, elapsed_s: float, first_done: tuple[float, int] | None = None) -> str:
    """``[sweep] 37/72 episodes (done 30, failed 1, skipped 6) elapsed 05:12 ETA 12:30``."""
    n = f"{p.finished}/{p.total}" if p.total is not None else f"{p.finished}"
    eta = eta_seconds(p, elapsed_s, first_done)
    return (f"[sweep] {n} episodes (done {p.done}, failed {p.failed}, skipped {p.skipped}) "
            f"elapsed {format_duration(elapsed_s)} ETA {'?' if eta is None else format_duration(eta)}")


# ---- per-cell progress of a sweep dir (runners/tables.py) ------------------------------------------

@dataclass(frozen=True)
class CellProgress:
    """One (method, env, path) cell: jobs of the sweep config, jobs with a complete record, and
    jobs whose last run failed (no record)."""

    method: str
    env: str
    path: str
    expected: int
    done: int
    failed: int


@dataclass(frozen=True)
class SweepCells:
    cells: list[CellProgress]
    extra: int  # complete records of jobs that are not in the sweep config (an earlier run)

    @property
    def expected(self) -> int:
        return sum(c.expected for c in self.cells)

    @property
    def done(self) -> int:
        return sum(c.done for c in self.cells)

    @property
    def failed(self) -> int:
        return sum(c.failed for c in self.cells)

    @property
    def complete(self) -> bool:
        return self.done >= self.expected


def _cell_of(overrides, defaults: dict) -> tuple[str, str, str]:
    vals = dict(defaults)
    for o in overrides:
        k, sep, v = str(o).partition("=")
        k = k.lstrip("+~")
        if sep and k in CELL_KEYS:
            vals[k] = v
    return tuple(str(vals.get(k, "?")) for k in CELL_KEYS)


def _record_complete(run_dir: Path) -> bool:
    try:
        rec = json.loads((run_dir / "episode.json").read_text())
    except (OSError, ValueError):
        return False  # missing, or being written (a temp file is never named episode.json)
    return isinstance(rec, dict) and rec.get("complete") is True


def sweep_cells(sweep_dir: str | Path, records: list[dict] | None = None) -> SweepCells | None:
    """Per-cell counts of a sweep dir against the jobs of its ``multirun.yaml``; None when the
    sweep config is missing, unreadable or not expandable (then the expected counts are unknown).

    A job is matched to its run dir by its overrides (``.hydra/overrides.yaml``, which Hydra
    writes when the job starts), so a job counts once however its dir is named. ``records``: the
    complete records of the sweep dir (:func:`odg.analysis.archive.collect_records`) if already
    read; else each run dir's ``episode.json`` is read here."""
    import yaml
    from omegaconf import OmegaConf

    sweep = Path(sweep_dir)
    try:
        cfg = OmegaConf.to_container(OmegaConf.load(sweep / SWEEP_CONFIG), resolve=False)
    except Exception:  # noqa: BLE001 - no (or a broken) sweep config: no progress table
        return None
    hydra_cfg = cfg.get("hydra") or {}
    jobs = jobs_of_config(hydra_cfg)
    if not jobs:
        return None
    choices = (hydra_cfg.get("runtime") or {}).get("choices") or {}
    defaults = {"method": choices.get("method"), "env": choices.get("env"), "path": cfg.get("path")}
    job_cell = {frozenset(j): _cell_of(j, defaults) for j in jobs}
    record_dirs = None if records is None else {Path(r["_dir"]) for r in records if r.get("_dir")}
    seen: dict[frozenset, str] = {}
    extra = 0
    for ov in sweep.rglob("overrides.yaml"):
        if ov.parent.name != ".hydra":
            continue
        run_dir = ov.parent.parent
        try:
            key = frozenset(str(o) for o in (yaml.safe_load(ov.read_text()) or []))
        except (OSError, yaml.YAMLError, TypeError):
            continue
        if (run_dir in record_dirs) if record_dirs is not None else _record_complete(run_dir):
            if key in job_cell:
                seen[key] = "done"
            else:
                extra += 1
        elif key in job_cell and seen.get(key) != "done":
            st = read_status(run_dir)
            if st is not None and st["status"] == "failed":
                seen[key] = "failed"
    tally: dict[tuple, list[int]] = {}
    for key, cell in job_cell.items():
        t = tally.setdefault(cell, [0, 0, 0])
        t[0] += 1
        t[1] += seen.get(key) == "done"
        t[2] += seen.get(key) == "failed"
    from odg.labels import ordered_envs, ordered_methods

    m_rank = {m: i for i, m in enumerate(ordered_methods(c[0] for c in tally))}
    e_rank = {e: i for i, e in enumerate(ordered_envs(c[1] for c in tally))}
    order = sorted(tally, key=lambda c: (e_rank[c[1]], m_rank[c[0]], (len(c[2]), c[2])))
    return SweepCells([CellProgress(*c, *tally[c]) for c in order], extra)


def progress_markdown(sc: SweepCells) -> str:
    """The progress table (one row per cell) with a one-line header."""
    head = (f"Sweep progress: {sc.done}/{sc.expected} episodes have a record"
            + (f", {sc.failed} failed" if sc.failed else "")
            + (f" ({sc.extra} more records from outside this sweep config)" if sc.extra else "")
            + ("" if not sc.complete else " (complete)"))
    rows = ["| method | env | path | done | expected | failed |", "|---|---|---|---:|---:|---:|"]
    rows += [f"| {c.method} | {c.env} | {c.path} | {c.done} | {c.expected} | {c.failed} |" for c in sc.cells]
    return head + "\n\n" + "\n".join(rows) + "\n"


def incomplete_note(sc: SweepCells) -> str:
    """The line the tables of an unfinished sweep carry."""
    missing = sum(1 for c in sc.cells if c.done < c.expected)
    return (f"\n*Sweep incomplete: {sc.done} of {sc.expected} episodes have a record "
            f"({missing} of {len(sc.cells)} cells short); the means are over the episodes so far.*\n")
