"""runners/sensitivity.py on a synthetic ``+sweep=guidance`` sweep: the csv and every heatmap cell
hold the means of the records put in, on the right (w, eta) cell, per method."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pandas as pd
import pytest

from conftest import ROOT, load_runner, run_main

WS, ETAS = (0.01, 0.05, 0.2), (0.25, 1.0, 4.0)
METHODS = ("odg_full", "odg_noca")
RUNS = [(env, path, seed) for env in ("noobs", "randobs") for path in (1, 2) for seed in (0, 1)]  # 8 per cell


def _cell_value(m: int, i: int, j: int, run: int) -> dict:
    """Metrics of run ``run`` of method m at (WS[i], ETAS[j]): distinct per cell, varying per run."""
    success = run < 2 + i + j  # 2..6 of 8 runs succeed
    collided = run < i  # 0..2 of 8
    return {"success": bool(success), "collided": bool(collided),
            "spl": round(0.1 * (1 + m) + 0.01 * i + 0.001 * j + 0.0001 * run, 6) if success else 0.0,
            "closeness_m": round(1.0 + m + 0.1 * i + 0.01 * j + 0.001 * run, 6)}


def _record(method, w, eta, env, path, seed, metrics, guided=True) -> dict:
    guidance = ({"_target_": "odg.guidance.direction.DirectionGuidance", "weight": w, "step_size": eta,
                 "guide_steps": 3, "eps": 1e-3, "autograd": False} if guided
                else {"_target_": "odg.guidance.base.NoGuidance", "autograd": False})
    return {"method": method, "env": env, "path": path, "seed": seed, "complete": True,
            "config": {"method": {"name": method}, "guidance": guidance, "seed": seed}, **metrics}


@pytest.fixture()
def sweep(tmp_path):
    """3 x 3 (w, eta) x 8 runs for two methods, plus an unguided nomad record (no w, eta: left
    out) and an incomplete record (skipped). Returns the dir and the expected per-cell means."""
    d = tmp_path / "guidance"
    expected, k = [], 0
    for (m, method), (i, w), (j, eta) in itertools.product(enumerate(METHODS), enumerate(WS), enumerate(ETAS)):
        vals = [_cell_value(m, i, j, run) for run in range(len(RUNS))]
        for run, (env, path, seed) in enumerate(RUNS):
            ep = d / f"guidance.step_size={eta},guidance.weight={w},method={method},env={env},path={path},seed={seed}"
            ep.mkdir(parents=True)
            (ep / "episode.json").write_text(json.dumps(_record(method, w, eta, env, path, seed, vals[run])))
            k += 1
        expected.append({"method": method, "w": w, "eta": eta, "n": len(RUNS),
                         "SR": np.mean([v["success"] for v in vals]), "SPL": np.mean([v["spl"] for v in vals]),
                         "CR": np.mean([v["collided"] for v in vals]),
                         "Clo": np.mean([v["closeness_m"] for v in vals])})
    for name, rec in (("nomad", _record("nomad", None, None, "noobs", 1, 0, _cell_value(0, 0, 0, 0), guided=False)),
                      ("partial", {**_record("odg_full", 0.05, 1.0, "noobs", 1, 9, _cell_value(0, 0, 0, 0)),
                                   "complete": False})):
        (d / name).mkdir()
        (d / name / "episode.json").write_text(json.dumps(rec))
    return d, pd.DataFrame(expected)


def test_sensitivity_csv_holds_the_cell_means(sweep):
    d, want = sweep
    r = run_main([str(ROOT / "runners" / "sensitivity.py"), str(d)], cwd=ROOT, env={"MPLBACKEND": "Agg"})
    assert r.returncode == 0, r.stderr
    assert "1 episode.json file(s)" in r.stderr  # the incomplete record
    assert f"[sensitivity] {d / 'sensitivity.png'}" in r.stdout
    assert (d / "sensitivity.png").stat().st_size > 20000
    got = pd.read_csv(d / "sensitivity.csv")
    assert list(got.columns) == ["method", "w", "eta", "n", "SR", "SPL", "CR", "Clo"]
    assert len(got) == len(METHODS) * len(WS) * len(ETAS)  # the unguided nomad record is left out
    assert set(got.method) == set(METHODS)
    merged = want.merge(got, on=["method", "w", "eta"], suffixes=("_want", "_got"), validate="1:1")
    assert len(merged) == len(want)
    for col in ("n", "SR", "SPL", "CR", "Clo"):
        np.testing.assert_allclose(merged[f"{col}_got"], merged[f"{col}_want"], rtol=0, atol=1e-9, err_msg=col)
    # spot check by hand: odg_noca at w = 0.2, eta = 4.0 -> 6 of 8 successes, 2 of 8 collisions
    cell = got[(got.method == "odg_noca") & (got.w == 0.2) & (got.eta == 4.0)].iloc[0]
    assert (cell.SR, cell.CR) == (0.75, 0.25)
    assert cell.Clo == pytest.approx(2.0 + 0.2 + 0.02 + 0.0035)


def test_sensitivity_heatmaps_show_the_cell_means(sweep, monkeypatch):
    """Every heatmap (method x metric) has w on rows, eta on columns, and each cell's colour
    value and printed number are that cell's mean."""
    from matplotlib.figure import Figure

    d, want = sweep
    figs = []
    real_savefig = Figure.savefig
    monkeypatch.setattr(Figure, "savefig", lambda self, *a, **k: (figs.append(self), real_savefig(self, *a, **k))[1])
    assert load_runner("sensitivity").main([str(d)]) == 0
    (fig,) = figs
    heat = [ax for ax in fig.axes if ax.images]
    assert len(heat) == len(METHODS) * 4
    titles = {"SR": "SR", "SPL": "SPL", "CR": "CR", "Clo": "closeness [m]"}
    for ax in heat:
        method, metric = ax.get_title().split(": ")
        col = {v: k for k, v in titles.items()}[metric]
        assert [t.get_text() for t in ax.get_yticklabels()] == [f"{w:g}" for w in WS]
        assert [t.get_text() for t in ax.get_xticklabels()] == [f"{e:g}" for e in ETAS]
        img = np.asarray(ax.images[0].get_array())
        texts = {(round(t.get_position()[1]), round(t.get_position()[0])): t.get_text() for t in ax.texts}
        for i, w in enumerate(WS):
            for j, eta in enumerate(ETAS):
                v = want[(want.method == method) & (want.w == w) & (want.eta == eta)][col].item()
                assert img[i, j] == pytest.approx(v, abs=1e-9), (method, col, w, eta)
                assert texts[(i, j)] == f"{v:.2f}", (method, col, w, eta)
    assert {ax.get_title().split(": ")[0] for ax in heat} == set(METHODS)
