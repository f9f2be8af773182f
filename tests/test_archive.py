"""records.jsonl.gz: a sweep's records archived, reloaded, and every table rebuilt from it unchanged."""

from __future__ import annotations

import gzip
import importlib.util
import json
import math
from pathlib import Path

import pandas as pd
import pytest

from odg.analysis import archive as A
from odg.analysis import tables as T
from odg.analysis import tables_ci as TC
from odg.analysis.results import load_sweep_records, records_to_frame
from odg.errors import OdgError

ROOT = Path(__file__).resolve().parents[1]


def _record(method: str, layout: int, path: int, seed: int) -> dict:
    k = 0.1234567 * (layout + 1) + 0.01 * path + (0.3 if method == "nomad" else 0.0)
    return {
        "method": method, "env": f"procgen_{layout}", "path": path, "seed": seed,
        "success": method == "odg_full" or (layout + seed) % 3 == 0, "closeness_m": k,
        "collided": (layout * path + seed) % 4 == 0, "collisions": 1, "spl": math.nan if seed == 2 else 0.5 + k / 10,
        "path_length_m": 5.0 + k, "shortest_path_m": 4.5, "steps": 80 + seed, "sim_time_s": 20.0,
        "wall_time_s": 5.123456789, "replans": 0, "stage_ms": {"render": 6.3449},
        "start": [1.2, 3.6, 0.0], "goal": [3.9, 3.6],
        "trajectory": [[1.2, 3.6, 0.0], [1.2773984320788356, 3.601949032213313, 0.053949608780540524]],
        "odometry": [[1.2, 3.6, 0.0], [1.27739843, 3.60194903, 0.05394960878]],
        "planned_path": [[1.2, 3.6], [1.3499999999999999, 3.6]], "post_map_obstacles": [[[2.3, 3.2], [2.8, 3.3]]],
        "contacts": [{"t": 1.25, "body": "box_0", "post_map": True}], "replan_events": [],
        "log": {"d_hat": [[1.0, 0.0]] * 3},
        "config": {"env": {"name": f"procgen_{layout}", "seed": layout}, "method": {"name": method},
                   "path": path, "seed": seed},
        "config_hash": f"{layout}{path}{seed}{method}", "complete": True,
    }


def _sweep(d: Path, layouts: int = 4, seeds: int = 3) -> list[dict]:
    recs = []
    for m in ("nomad", "odg_full"):
        for k in range(layouts):
            for p in (1, 2, 3):
                for s in range(seeds):
                    r = _record(m, k, p, s)
                    ep = d / f"env.seed={k},env=procgen,method={m},path={p},seed={s}"
                    ep.mkdir(parents=True)
                    (ep / "episode.json").write_text(json.dumps(r))
                    recs.append(r)
    return recs


def test_archive_roundtrip_rebuilds_frame_and_tables(tmp_path):
    sweep = tmp_path / "sweep"
    _sweep(sweep)
    records = A.collect_records(sweep)
    out = A.write_archive(sweep, tmp_path / "records.jsonl.gz")
    back = A.load_archive(out)
    assert len(back) == len(records) == 2 * 4 * 3 * 3
    for env_seed in (False, True):
        pd.testing.assert_frame_equal(records_to_frame(back, env_seed), records_to_frame(records, env_seed))
    df, df2 = records_to_frame(records, True), records_to_frame(back, True)
    for f in (TC.ci_markdown, TC.ci_latex, TC.paired_markdown, TC.paired_latex):
        assert f(df2) == f(df)
    pooled = lambda x: records_to_frame(x).assign(env="procgen")  # noqa: E731
    assert T.all_tables(pooled(back)) == T.all_tables(pooled(records))
    # content: every field but the per-step log; poses rounded to 1 mm / 0.001 rad
    r0, b0 = records[0], back[0]
    assert "log" not in b0 and b0["trajectory"][1] == [1.277, 3.602, 0.054] and b0["odometry"][1] == [1.277, 3.602, 0.054]
    for k in set(r0) - {"log", "_dir", "trajectory", "odometry", "spl"}:
        assert b0[k] == r0[k], k
    assert math.isnan(back[2]["spl"])  # seed 2: NaN survives
    assert b0["episode_dir"] == Path(r0["_dir"]).name and b0["_dir"] == str(tmp_path / b0["episode_dir"])
    # deterministic bytes: no time stamp in the gzip header; re-archiving the reload changes nothing
    again = A.write_archive(back, tmp_path / "again.jsonl.gz")
    assert again.read_bytes() == out.read_bytes()
    with gzip.open(out, "rt") as f:
        assert len(f.readlines()) == len(records)


def test_loader_takes_a_dir_or_an_archive(tmp_path):
    sweep = tmp_path / "s"
    _sweep(sweep, layouts=2, seeds=1)
    arch = A.write_archive(sweep, sweep / A.ARCHIVE_NAME)
    assert records_to_frame(load_sweep_records(arch)).equals(records_to_frame(load_sweep_records(sweep)))
    with pytest.raises(OdgError, match="does not exist"):
        load_sweep_records(tmp_path / "missing.jsonl.gz")
    (tmp_path / "bad.jsonl.gz").write_bytes(b"not gzip")
    with pytest.raises(OdgError, match="not a readable records archive"):
        load_sweep_records(tmp_path / "bad.jsonl.gz")


def test_reseeded_obstacles_make_each_episode_a_cluster():
    recs = [dict(_record("odg_full", 0, 1, s), env="randobs", obstacles_reseeded=True) for s in range(3)]
    df = records_to_frame(recs)
    assert df["obstacles_reseeded"].tolist() == [True] * 3
    assert "obstacles_reseeded" not in records_to_frame([_record("odg_full", 0, 1, 0)])
    assert TC.ci_over(TC.scopes(df)["all"]) == "95 % percentile bootstrap over 3 reseeded episodes (3 episodes) per method"


def _runner():
    spec = importlib.util.spec_from_file_location("tables_runner", ROOT / "runners" / "tables.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_runner_archive_flag_and_tables_from_the_archive(tmp_path, capsys):
    run = _runner().main
    sweep = tmp_path / "sweep"
    _sweep(sweep)
    assert run([str(sweep), "--ci", "--archive", "--out", str(tmp_path / "a")]) == 0
    arch = tmp_path / "a" / A.ARCHIVE_NAME
    assert arch.is_file()
    assert run([str(arch), "--ci", "--out", str(tmp_path / "b")]) == 0
    names = sorted(p.name for p in (tmp_path / "a").iterdir() if p.name != A.ARCHIVE_NAME)
    assert "table_paired.md" in names and "table_procgen.tex" in names
    assert names == sorted(p.name for p in (tmp_path / "b").iterdir())
    for n in names:
        assert (tmp_path / "a" / n).read_text() == (tmp_path / "b" / n).read_text(), n
    # results.csv goes where the tables go (--out, compared above), never beside the input
    assert "results.csv" in names and not (sweep / "results.csv").exists()
    capsys.readouterr()
