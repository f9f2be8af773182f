"""bench_protocol compares a run with the current archive of the paper protocol (a records
archive, a results.csv or a sweep dir on either side), not with a superseded results.csv."""

from __future__ import annotations

import gzip
import json

from conftest import ROOT

ARCHIVE = ROOT / "docs" / "results" / "paper" / "records.jsonl.gz"


def _bench():
    import importlib.util
    import sys

    sys.path.insert(0, str(ROOT / "benchmarks"))
    spec = importlib.util.spec_from_file_location("bench_protocol", ROOT / "benchmarks" / "bench_protocol.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_default_reference_is_the_current_archive():
    ref = _bench().DEFAULT_REFERENCE
    assert ref == ARCHIVE and ref.is_file()
    index = (ROOT / "docs" / "results" / "README.md").read_text()
    assert "| `paper/` | `paper` | v10 |" in index  # the archive of the shipped policy


def test_compare_counts_identical_episodes_across_formats(tmp_path, capsys):
    mod = _bench()
    out = mod.compare(ROOT / "docs" / "results" / "paper" / "results.csv", ARCHIVE)
    assert out["common_episodes"] == 72
    assert all(c["identical_episodes"] == 72 for c in out["columns"].values())
    # a sweep dir whose records differ in one episode's success and closeness
    recs = [json.loads(line) for line in gzip.open(ARCHIVE, "rt")]
    sweep = tmp_path / "sweep"
    for i, rec in enumerate(recs):
        if i == 0:
            rec["success"] = not rec["success"]
            rec["closeness_m"] += 0.5
        rec["complete"] = True
        d = sweep / f"ep{i:02d}"
        d.mkdir(parents=True)
        (d / "episode.json").write_text(json.dumps(rec))
    out = mod.compare(sweep, ARCHIVE)
    assert out["columns"]["success"]["identical_episodes"] == 71
    assert out["columns"]["closeness_m"]["max_abs_diff"] == 0.5
    assert out["columns"]["steps"]["identical_episodes"] == 72
    assert "72 common episodes" in capsys.readouterr().out


def test_figures_per_slice_and_engine():
    """Efficiency pairs a run with the 1-worker run of its own slice and engine; the summary is
    the paper slice's first engine at the most workers, whatever order the slices ran in."""
    mod = _bench()
    runs = [{"slice": sl, "engine": e, "workers": n, "wall_s": w, "episodes": mod.SLICES[sl][1], "episodes_counted": mod.SLICES[sl][1]}
            for sl, e, n, w in [("procgen", "fast", 1, 100.0), ("procgen", "fast", 2, 60.0),
                                ("paper", "fast", 1, 300.0), ("paper", "fast", 2, 200.0),
                                ("paper", "onnx", 1, 240.0), ("paper", "onnx", 2, 150.0)]]
    fig = mod.protocol_figures(runs, [])
    eff = {(r["slice"], r["engine"], r["workers"]): r["parallel_efficiency"] for r in fig["runs"]}
    assert eff[("paper", "onnx", 2)] == 240.0 / (2 * 150.0)
    assert eff[("procgen", "fast", 2)] == 100.0 / (2 * 60.0)
    assert fig["summary"] == {"protocol_wall_s": 200.0, "workers": 2, "parallel_efficiency": 0.75}
    assert fig["runs"][0]["episodes_per_min"] == 36 / 100.0 * 60
    assert fig["engines"] == ["fast", "onnx"] and list(fig["slices"]) == ["procgen", "paper"]
    json.dumps(fig)  # what write_results stores
