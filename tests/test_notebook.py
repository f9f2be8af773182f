"""notebooks/analysis.py (jupytext percent script) runs on a results.csv and saves summary.png."""

from __future__ import annotations

import runpy
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "notebooks" / "analysis.py"


def _results(d: Path) -> None:
    rows = []
    for env in ("noobs", "randobs"):
        for i, m in enumerate(("nomad", "navidiffusor", "odg_noca", "odg_full", "extra")):
            for path in (1, 2, 3):
                for seed in range(2):
                    rows.append(dict(method=m, env=env, path=path, seed=seed, success=i >= 2,
                                     closeness_m=1.0 / (i + 1), collided=i < 2, collisions=int(i < 2),
                                     spl=0.9 * (i >= 2), path_length_m=5.0, shortest_path_m=4.5,
                                     steps=50, sim_time_s=5.0, wall_time_s=1.0))
    pd.DataFrame(rows).to_csv(d / "results.csv", index=False)


def test_notebook_runs(tmp_path, monkeypatch, capsys):
    _results(tmp_path)
    monkeypatch.setenv("ODG_SWEEP_DIR", str(tmp_path))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    ns = runpy.run_path(str(NOTEBOOK), run_name="__main__")
    assert (tmp_path / "summary.png").is_file() and (tmp_path / "summary.png").stat().st_size > 5000
    out = capsys.readouterr().out
    assert "closeness ratio nomad/odg_full = 4.0x" in out
    assert "ODG-NoMaD (full)" in out
    assert len(ns["df"]) == 2 * 5 * 3 * 2


def test_notebook_is_jupytext_percent():
    import jupytext

    nb = jupytext.read(NOTEBOOK)
    kinds = [c.cell_type for c in nb.cells]
    assert "markdown" in kinds and kinds.count("code") >= 3
