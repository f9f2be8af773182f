"""A sweep you can follow: the progress counts from job status files, the job total from the
sweeper's params, the ETA line, the worker-side outcome of a job (done / skipped / failed), a real
2-episode multirun's final line, and runners/tables.py on a sweep that is still running.

Records are real ones (docs/results/archive/v1/paper/records.jsonl.gz) written with the real record writer."""

from __future__ import annotations

import importlib.util
import io
import json
import pickle

import pytest
import yaml
from omegaconf import OmegaConf

from conftest import ROOT
from odg.analysis.archive import collect_records, load_archive
from odg.analysis.sweep_progress import (STATUS_NAME, Progress, count_progress, eta_seconds, format_duration,
                                         jobs_of_config, progress_line, sweep_cells, sweep_jobs)
from odg.callbacks import SweepProgress
from odg.eval.records import write_json_atomic
from odg.analysis.sweep_monitor import SweepMonitor

BASIC = "hydra._internal.core_plugins.basic_sweeper.BasicSweeper"


@pytest.fixture(scope="module")
def real_records() -> dict:
    """(method, env, path, seed) -> a real archived record (noobs, path 1)."""
    out = {}
    for r in load_archive(ROOT / "docs" / "results" / "archive" / "v1" / "paper" / "records.jsonl.gz"):
        if r["env"] == "noobs" and r["path"] == 1:
            out.setdefault((r["method"], r["seed"]), {k: v for k, v in r.items() if k not in ("_dir", "episode_dir")})
    return out


def _status(d, status, session):
    write_json_atomic(d / STATUS_NAME, {"status": status, "session": session})


def test_count_progress_counts_one_sessions_outcomes(tmp_path):
    sweep = tmp_path / "sweep"
    for i, st in enumerate(["done"] * 3 + ["skipped"] * 2 + ["failed"]):
        _status(sweep / f"job{i}", st, "s1")
    _status(sweep / "old", "done", "s0")  # an earlier session into the same sweep dir
    (sweep / "bad").mkdir()
    (sweep / "bad" / STATUS_NAME).write_text('{"status": "do')  # half-written: ignored
    (sweep / "job0" / f".{STATUS_NAME}.x1.tmp").write_text("{}")  # a writer's temp file: not counted
    (sweep / "job9").mkdir()  # a job still running: no status yet
    assert count_progress(sweep, "s1", total=8) == Progress(done=3, failed=1, skipped=2, total=8)
    assert count_progress(sweep, "s1").finished == 6
    assert count_progress(sweep) == Progress(done=4, failed=1, skipped=2)  # every session
    cache: dict = {}
    assert count_progress(sweep, "s1", cache=cache).done == 3
    _status(sweep / "job9", "done", "s1")
    _status(sweep / "job5", "done", "s1")  # rewritten: the cache sees the new mtime
    assert count_progress(sweep, "s1", cache=cache) == Progress(done=5, failed=0, skipped=2)


def test_eta_and_line_formatting():
    assert [format_duration(s) for s in (0, 59.6, 75, 3725, -3)] == ["00:00", "01:00", "01:15", "1:02:05", "00:00"]
    p = Progress(done=2, failed=0, skipped=10, total=22)
    assert eta_seconds(p, 60.0) == 300.0  # 10 left at 30 s per episode run; skipped ones are not in the rate
    assert progress_line(p, 60.0) == "[sweep] 12/22 episodes (done 2, failed 0, skipped 10) elapsed 01:00 ETA 05:00"
    assert progress_line(Progress(skipped=3, total=5), 4.0).endswith("ETA ?")  # nothing run yet
    # the rate from the first ended episode on, without the start-up: 2 more in 60 s -> 7 left in 210 s
    assert eta_seconds(Progress(done=3, total=10), 100.0, first_done=(40.0, 1)) == 210.0
    assert eta_seconds(Progress(done=1, total=10), 100.0, first_done=(100.0, 1)) == 900.0  # no second one yet
    assert progress_line(Progress(done=3), 4.0).startswith("[sweep] 3 episodes (")  # total unknown
    assert progress_line(Progress(done=1, failed=1, total=2), 9.0).endswith("elapsed 00:09 ETA 00:00")


def test_total_from_sweeper_params_and_command_line():
    params = {"method": "nomad,navidiffusor,odg_noca,odg_full", "env": "noobs,randobs", "path": "1,2,3",
              "seed": "0,1,2"}
    assert len(sweep_jobs([], params)) == 72
    jobs = sweep_jobs(["+sweep=paper", "seed=0,1", "plot=false"], params)  # the command line wins for seed
    assert len(jobs) == 48 and all("+sweep=paper" in j and "plot=False" in j for j in jobs)  # Hydra's spelling
    assert jobs[0] == ["method=nomad", "env=noobs", "path=1", "seed=0", "+sweep=paper", "plot=False"]
    assert len(sweep_jobs(["env=procgen", "env.seed=range(0,30)", "path=1,2,3"])) == 90
    hydra = {"sweeper": {"_target_": BASIC, "params": params}, "overrides": {"task": ["seed=7"]}}
    assert len(jobs_of_config(hydra)) == 24
    assert jobs_of_config({**hydra, "sweeper": {"_target_": "hydra_plugins.x.OptunaSweeper"}}) is None
    assert jobs_of_config({**hydra, "overrides": {"task": ["seed=glob(*)"]}}) is None  # needs Hydra's loader


def test_total_of_a_shipped_sweep_config():
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("config", overrides=["+sweep=paper"], return_hydra_config=True)
    assert len(jobs_of_config(cfg.hydra)) == 72
    hydra = OmegaConf.to_container(cfg.hydra, resolve=False)
    hydra["overrides"]["task"].append("path=1,2")  # compose takes no sweep; a multirun's command line does
    assert len(jobs_of_config(hydra)) == 48


def _job_config(d):
    return OmegaConf.create({"hydra": {"mode": "MULTIRUN", "runtime": {"output_dir": str(d)}}})


def _end_job(cb, d, rec_cfg, status="COMPLETED", write=None):
    from hydra.core.utils import JobReturn, JobStatus

    cfg = _job_config(d)
    cb.on_job_start(config=cfg)
    if write is not None:
        write_json_atomic(d / "episode.json", write)
    cb.on_job_end(config=cfg, job_return=JobReturn(status=getattr(JobStatus, status), cfg=rec_cfg))
    return json.loads((d / STATUS_NAME).read_text())


def test_job_outcome_written_by_the_worker(tmp_path, real_records):
    rec = real_records[("odg_full", 0)]
    cfg = OmegaConf.create(rec["config"])  # hashes to rec["config_hash"]
    cb = SweepProgress()
    cb._session = "s1"
    assert _end_job(cb, tmp_path / "a", cfg, write=rec) == {"status": "done", "session": "s1"}
    assert _end_job(cb, tmp_path / "a", cfg)["status"] == "skipped"  # resumed: record untouched
    assert _end_job(cb, tmp_path / "a", cfg, write=rec)["status"] == "done"  # resume=false: rewritten
    assert _end_job(cb, tmp_path / "b", cfg)["status"] == "failed"  # returned, but no record (error line)
    assert _end_job(cb, tmp_path / "a", cfg, status="FAILED")["status"] == "failed"  # an exception
    other = OmegaConf.create(real_records[("odg_full", 1)]["config"])
    assert _end_job(cb, tmp_path / "a", other)["status"] == "failed"  # a stale record of another config
    single = tmp_path / "single"
    cb.on_job_end(config=OmegaConf.create({"hydra": {"mode": "RUN", "runtime": {"output_dir": str(single)}}}))
    assert not (single / STATUS_NAME).exists()  # a single run writes no status


def test_callback_pickles_without_its_thread(tmp_path):
    """joblib and submitit send the callbacks to their workers after on_multirun_start."""
    cb = SweepProgress(poll_s=0.05)
    cfg = OmegaConf.create({"hydra": {"sweep": {"dir": str(tmp_path)}, "sweeper": {"_target_": BASIC, "params": None},
                                      "overrides": {"task": ["seed=0,1,2"]}}})
    cb.on_multirun_start(config=cfg)
    try:
        clone = pickle.loads(pickle.dumps(cb))
        assert clone._session == cb._session and clone._monitor is None and cb._monitor.total == 3
    finally:
        cb._monitor.stream = io.StringIO()
        cb.on_multirun_end(config=cfg)


def test_monitor_lines_in_log_and_terminal_mode(tmp_path):
    log = io.StringIO()
    m = SweepMonitor(tmp_path, "s", total=2, stream=log, poll_s=0.01, log_every_s=1e6).start()
    _status(tmp_path / "a", "done", "s")
    _status(tmp_path / "b", "skipped", "s")
    import time

    time.sleep(0.1)  # several polls: in log mode no line until log_every_s passed
    m.stop()
    m.stop()  # once only
    lines = log.getvalue().splitlines()
    assert lines[0].startswith("[sweep] 0/2 episodes") and len(lines) == 2
    assert lines[1].startswith("[sweep] 2/2 episodes (done 1, failed 0, skipped 1)") and lines[1].endswith("ETA 00:00")
    term = io.StringIO()
    t = SweepMonitor(tmp_path, "s", total=4, stream=term, poll_s=0.01, tty=True).start()
    time.sleep(0.05)
    t.stop()
    out = term.getvalue()
    assert out.startswith("\r\033[K[sweep] 2/4") and out.endswith("\n") and out.count("\n") == 1
    assert out.count("\r\033[K") >= 3  # redrawn in place at every poll


def test_real_multirun_prints_one_final_progress_line(tiny_multirun):
    sweep, r = tiny_multirun.dir, tiny_multirun.result  # run.py -m ... method=nomad,odg_full (conftest)
    assert r.returncode == 0, r.stderr[-3000:]
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("[sweep] ")]
    assert lines[0].startswith("[sweep] 0/2 episodes")
    assert lines[-1].startswith("[sweep] 2/2 episodes (done 2, failed 0, skipped 0) elapsed ")
    for m in ("nomad", "odg_full"):  # workers' own lines, on stdout
        assert r.stdout.count(f"[episode] {m} tiny path=1 seed=0") == 1, r.stdout
    cells = sweep_cells(sweep)  # the multirun.yaml Hydra wrote: one cell per method, complete
    assert [(c.method, c.env, c.path, c.done, c.expected) for c in cells.cells] == [("nomad", "tiny", "1", 1, 1),
                                                                                 ("odg_full", "tiny", "1", 1, 1)]
    statuses = sorted(json.loads(p.read_text())["status"] for p in sweep.glob(f"*/{STATUS_NAME}"))
    assert statuses == ["done", "done"]  # (a rerun says skipped: test_job_outcome_written_by_the_worker)


def _tables_main():
    spec = importlib.util.spec_from_file_location("tables_runner", ROOT / "runners" / "tables.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.main


def test_tables_on_a_sweep_still_running(tmp_path, real_records, capsys):
    sweep = tmp_path / "sweep"
    task = ["method=nomad,odg_full,odg_noca", "env=noobs", "seed=0,1"]
    sweep.mkdir()
    OmegaConf.save(OmegaConf.create({"hydra": {"sweeper": {"_target_": BASIC, "params": None},
                                               "overrides": {"task": task},
                                               "runtime": {"choices": {"method": "odg_full", "env": "noobs"}}},
                                     "path": 1}), sweep / "multirun.yaml")

    def job(method, seed):
        d = sweep / f"env=noobs,method={method},seed={seed}"
        (d / ".hydra").mkdir(parents=True)
        (d / ".hydra" / "overrides.yaml").write_text(yaml.safe_dump([f"method={method}", "env=noobs", f"seed={seed}"]))
        return d

    nomad = [job("nomad", seed) for seed in (0, 1)]
    with pytest.raises(SystemExit) as e:  # no record yet: one error line, after the progress table
        _tables_main()([str(sweep), "--out", str(tmp_path / "out")])
    assert e.value.code == 2 and capsys.readouterr().out.startswith("Sweep progress: 0/6 episodes have a record\n")
    for seed, d in enumerate(nomad):
        write_json_atomic(d / "episode.json", real_records[("nomad", seed)])
    d = job("odg_full", 0)  # running: only its writer's temp file so far
    (d / ".episode.json.k2j3.tmp").write_text(json.dumps(real_records[("odg_full", 0)])[:500])
    d = job("odg_full", 1)  # killed mid-write by an older writer: a truncated record
    (d / "episode.json").write_text(json.dumps(real_records[("odg_full", 1)])[:800])
    _status(job("odg_noca", 0), "failed", "s")
    assert _tables_main()([str(sweep), "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert out.startswith("Sweep progress: 2/6 episodes have a record, 1 failed\n")
    assert "| nomad | noobs | 1 | 2 | 2 | 0 |" in out
    assert "| odg_full | noobs | 1 | 0 | 2 | 0 |" in out
    assert "| odg_noca | noobs | 1 | 0 | 2 | 1 |" in out
    with pytest.warns(UserWarning, match="1 episode.json file"):  # the truncated one
        records = collect_records(sweep)
    assert sweep_cells(sweep) == sweep_cells(sweep, records)  # records read here or passed in
    md = (tmp_path / "out" / "table_noobs.md").read_text()
    assert "NoMaD (exploration)" in md and "n = 2" in md
    assert md.rstrip().endswith("*Sweep incomplete: 2 of 6 episodes have a record (2 of 3 cells short); "
                                "the means are over the episodes so far.*")
