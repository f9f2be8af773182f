"""Hydra callbacks: aggregate a finished (or partly finished) sweep into results.csv; one progress
line for a whole sweep (:class:`SweepProgress`).

The sweep's glue, above both rooms it joins (as :mod:`odg.factory` is above the stages): a job's
outcome is judged by its record (:mod:`odg.eval.records`), the sweep is counted and tabulated by
:mod:`odg.analysis` (``conf/config.yaml`` names these classes under ``hydra.callbacks``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig


class WriteResultsCsv(Callback):
    """On multirun end, write ``<sweep dir>/results.csv`` from the complete records below it."""

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        import warnings

        from odg.analysis.results import collect_records, write_results_csv

        sweep = Path(config.hydra.sweep.dir)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            records = collect_records(sweep)
        if records:
            path = write_results_csv(sweep, records)
            print(f"[sweep] {len(records)} episode records -> {path}", flush=True)


class SweepProgress(Callback):
    """One progress line for a whole multirun, whatever the launcher (basic, joblib, submitit).

    In each job (the launcher's worker process) :meth:`on_job_end` writes the job's outcome into
    its run dir (:data:`odg.analysis.sweep_progress.STATUS_NAME`): ``done`` (a record written),
    ``skipped`` (its complete record was there already: resumed) or ``failed``. In the main
    process a :class:`odg.analysis.sweep_monitor.SweepMonitor` counts them and prints the line to
    stderr; the total is the basic sweeper's job count. Picklable without its thread, as the
    joblib and submitit launchers send the callbacks to their workers."""

    def __init__(self, poll_s: float = 2.0, log_every_s: float = 30.0) -> None:
        self.poll_s, self.log_every_s = poll_s, log_every_s
        self._session: str | None = None
        self._monitor = None
        self._before = None

    def __getstate__(self) -> dict:
        return {"poll_s": self.poll_s, "log_every_s": self.log_every_s, "_session": self._session,
                "_monitor": None, "_before": None}

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        import atexit
        import uuid

        from odg.analysis.sweep_progress import jobs_of_config
        from odg.analysis.sweep_monitor import SweepMonitor

        self._session = uuid.uuid4().hex
        jobs = jobs_of_config(config.hydra)
        self._monitor = SweepMonitor(config.hydra.sweep.dir, self._session, None if jobs is None else len(jobs),
                                     poll_s=self.poll_s, log_every_s=self.log_every_s).start()
        atexit.register(self._monitor.stop)  # the final line also when a job's exception ends the sweep

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        if self._monitor is not None:
            self._monitor.stop()

    def on_job_start(self, config: DictConfig, **kwargs: Any) -> None:
        self._before = _record_stamp(config) if _is_multirun(config) else None

    def on_job_end(self, config: DictConfig, job_return: Any = None, **kwargs: Any) -> None:
        if not _is_multirun(config):
            return
        from hydra.core.utils import JobStatus

        from odg.analysis.sweep_progress import STATUS_NAME
        from odg.eval.records import write_json_atomic

        out = Path(config.hydra.runtime.output_dir)
        failed = job_return is None or job_return.status != JobStatus.COMPLETED
        if failed or not _has_own_record(out, getattr(job_return, "cfg", None)):
            status = "failed"  # an exception, or a cell whose error line was printed (no record)
        elif self._before is not None and self._before == _record_stamp(config):
            status = "skipped"  # its record was there before the job and was not rewritten
        else:
            status = "done"
        try:
            write_json_atomic(out / STATUS_NAME, {"status": status, "session": self._session})
        except OSError:
            pass  # the sweep goes on; its progress line just misses this job


def _is_multirun(config: DictConfig) -> bool:
    return str(config.hydra.get("mode")) in ("MULTIRUN", "RunMode.MULTIRUN")


def _record_stamp(config: DictConfig):
    """(inode, size, mtime) of the job's episode.json, or None: unchanged over a job = not rewritten."""
    try:
        st = (Path(config.hydra.runtime.output_dir) / "episode.json").stat()
    except OSError:
        return None
    return (st.st_ino, st.st_size, st.st_mtime_ns)


def _has_own_record(out: Path, cfg) -> bool:
    """A complete record of this job's config (its hash) in ``out``; without ``cfg``, any complete one."""
    from odg.eval.records import load_complete_record

    if cfg is not None:
        try:
            from odg.config import result_hashes

            return load_complete_record(out, result_hashes(cfg)) is not None
        except Exception:  # noqa: BLE001 - a config that does not resolve here: fall back to the flag
            pass
    import json

    try:
        return json.loads((out / "episode.json").read_text()).get("complete") is True
    except (OSError, ValueError, AttributeError):
        return False
