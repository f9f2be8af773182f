"""runners/tables.py and runners/figures.py on a hand-made sweep directory (as ``python runners/...``,
in this process: conftest ``run_main``; the empty-sweep error also in a fresh interpreter)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import run_cli, run_main
from odg.mapping.grid import OccupancyGrid

ROOT = Path(__file__).resolve().parents[1]
METHODS = ("nomad", "navidiffusor", "odg_noca", "odg_full")


def _grid() -> OccupancyGrid:
    g = np.zeros((40, 50), dtype=np.int8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 1
    g[15:25, 20:23] = 1
    g[30:, 40:] = -1
    return OccupancyGrid(g, origin_xy=(-1.0, -0.5), resolution=0.1)


def _episode(method: str, env: str, path: int, seed: int) -> dict:
    start, goal = [0.0, 0.5, 0.0], [3.0, 3.0]
    plan = [[0.0, 0.5], [1.5, 0.5], [1.5, 3.0], [3.0, 3.0]]
    k = METHODS.index(method) if method in METHODS else 0
    end = np.array(goal) - (0.8 - 0.2 * k) * np.array([1.0, 0.2]) + 0.03 * seed
    t = np.linspace(0, 1, 20)[:, None]
    xy = (1 - t) * np.array(start[:2]) + t * end
    traj = np.column_stack([xy, np.zeros(len(xy))]).tolist()
    clo = float(np.hypot(*(end - goal)))
    return dict(
        method=method, env=env, path=path, seed=seed, success=clo < 0.5, closeness_m=clo,
        collided=k < 2, collisions=2 if k < 2 else 0, spl=0.9 if clo < 0.5 else 0.0,
        path_length_m=float(np.hypot(*np.diff(xy, axis=0).T).sum()), shortest_path_m=4.0,
        steps=19, sim_time_s=9.5, wall_time_s=1.2, trajectory=traj, planned_path=plan,
        breakpoints=[0, 1, 2, 3], start=start, goal=goal,
        post_map_obstacles=[[[2.0, 1.0], [2.4, 1.0], [2.4, 1.4], [2.0, 1.4]]] if env == "randobs" else [],
        complete=True, config_hash=f"h{seed}",
    )


@pytest.fixture()
def sweep(tmp_path) -> Path:
    d = tmp_path / "sweep"
    grid = _grid()
    i = 0
    for env in ("randobs", "noobs"):
        for path in (1, 2):
            for m in METHODS:
                for seed in (0, 1):
                    ep = d / str(i // 5) / f"job{i}" if i % 2 else d / f"job{i}"  # mixed depths
                    ep.mkdir(parents=True)
                    (ep / "episode.json").write_text(json.dumps(_episode(m, env, path, seed)))
                    grid.save_npz(ep / "map.npz")
                    i += 1
    bad = d / "broken"
    bad.mkdir()
    (bad / "episode.json").write_text("{not json")
    partial = d / "partial"
    partial.mkdir()
    (partial / "episode.json").write_text(json.dumps(dict(_episode("nomad", "noobs", 1, 9), complete=False)))
    return d


def _run(script: str, *args, run=run_main) -> subprocess.CompletedProcess:
    return run([str(ROOT / "runners" / script), *map(str, args)], cwd=ROOT, env={"MPLBACKEND": "Agg"})


def test_tables_runner(sweep):
    r = _run("tables.py", sweep)
    assert r.returncode == 0, r.stderr
    for name in ("results.csv", "table_noobs.md", "table_noobs.tex", "table_randobs.md",
                 "table_randobs.tex", "summary.txt"):
        assert (sweep / name).is_file(), name
    assert "2 episode.json file(s)" in r.stderr  # broken + incomplete skipped
    assert "closeness ratio nomad/odg_full = " in r.stdout and "ODG-NoMaD (full)" in r.stdout
    df = pd.read_csv(sweep / "results.csv")
    assert len(df) == 2 * 2 * 4 * 2
    assert list(df.columns[:4]) == ["method", "env", "path", "seed"]
    assert list(df["env"].unique()) == ["noobs", "randobs"]
    assert list(df.loc[df.env == "noobs", "method"].unique()) == list(METHODS)
    first = df.iloc[:4]
    assert first[["path", "seed"]].values.tolist() == [[1, 0], [1, 1], [2, 0], [2, 1]]
    assert not list(sweep.glob(".results.*"))  # temp file replaced
    tex = (sweep / "table_randobs.tex").read_text()
    assert r"\label{tab:env_randobs}" in tex and r"\cmidrule(lr){6-9}" in tex


def test_tables_runner_out_dir(sweep, tmp_path):
    out = tmp_path / "out"
    r = _run("tables.py", sweep, "--out", out)
    assert r.returncode == 0, r.stderr
    assert (out / "table_noobs.md").is_file() and (out / "summary.txt").is_file()
    assert (out / "results.csv").is_file() and not (sweep / "results.csv").exists()  # all into --out


def test_figures_runner(sweep):
    r = _run("figures.py", sweep)
    assert r.returncode == 0, r.stderr
    for env in ("noobs", "randobs"):
        for p in (1, 2):
            f = sweep / f"fig6_{env}_path{p}.png"
            assert f.is_file() and f.stat().st_size > 5000, f
    # the hand-made records have no per-step log: Figs. 5 and 7 are skipped, each said in one line
    assert not (sweep / "fig5_guidance_samples.png").exists() and not (sweep / "fig7_selection.png").exists()
    warn = [ln for ln in r.stderr.splitlines() if ln.startswith("warning: fig")]
    assert warn == [
        'warning: fig5 skipped: none of the 16 odg_noca/odg_full episode record(s) in env noobs/randobs has a '
        'per-step log (a non-empty "log" in episode.json); rerun those episodes with the current run.py',
        'warning: fig7 skipped: none of the 8 odg_full episode record(s) in env randobs/noobs has a '
        'per-step log (a non-empty "log" in episode.json); rerun those episodes with the current run.py',
    ], r.stderr
    assert r.stdout.count("[figures] ") == 4  # the four fig6 files, nothing claimed for 5 and 7


def _one_episode_sweep(d: Path, rec: dict) -> Path:
    (d / "job0").mkdir(parents=True)
    (d / "job0" / "episode.json").write_text(json.dumps(rec))
    _grid().save_npz(d / "job0" / "map.npz")
    return d


def test_figures_runner_names_why_fig5_and_fig7_are_missing(tmp_path):
    r = _run("figures.py", _one_episode_sweep(tmp_path / "nomad_only", _episode("nomad", "noobs", 1, 0)))
    assert r.returncode == 0, r.stderr
    assert "warning: fig5 skipped: the sweep has no odg_noca/odg_full episode\n" in r.stderr
    assert "warning: fig7 skipped: the sweep has no odg_full episode\n" in r.stderr
    r = _run("figures.py", _one_episode_sweep(tmp_path / "corridor", _episode("odg_full", "corridor", 1, 0)))
    assert "warning: fig7 skipped: the sweep has no odg_full episode in env randobs/noobs\n" in r.stderr
    # a log of zero steps is no log: nothing to replay (it used to crash Fig. 5's replay)
    rec = dict(_episode("odg_full", "randobs", 1, 0), log={"d_hat": [], "direction": []})
    r = _run("figures.py", _one_episode_sweep(tmp_path / "empty_log", rec))
    assert r.returncode == 0, r.stderr
    assert [ln.split(":")[1] for ln in r.stderr.splitlines() if ln.startswith("warning: fig")] == \
        [" fig5 skipped", " fig7 skipped"], r.stderr
    assert "none of the 1 odg_full episode record(s) in env randobs/noobs has a per-step log" in r.stderr


@pytest.mark.cli
@pytest.mark.parametrize("script", ["tables.py", "figures.py"])
def test_empty_sweep_exit_2(tmp_path, script):
    (tmp_path / "empty").mkdir()
    r = _run(script, tmp_path / "empty", run=run_cli)  # as a user runs it: a fresh interpreter
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")


def test_plot_episode(tmp_path):
    from odg.render.trajectories import plot_episode, save_episode_figure

    rec = _episode("odg_full", "randobs", 1, 0)
    fig = plot_episode(rec, _grid())
    assert "odg_full" in fig.axes[0].get_title()
    out = save_episode_figure(rec, None, tmp_path / "trajectory.png")
    assert out.is_file() and out.stat().st_size > 2000
