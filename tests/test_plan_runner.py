"""runners/plan.py end to end (in this process, conftest ``run_main``; the one-line errors also in a
fresh interpreter, as a user runs it) and its figure helpers."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from conftest import run_cli, run_main
from odg.mapping.grid import OccupancyGrid

ROOT = Path(__file__).resolve().parents[1]
PLAN = str(ROOT / "runners" / "plan.py")
PATH_KEYS = {"start", "goal", "dense_path", "breakpoints", "headings_deg", "length_m"}

USER_ENV = """\
name: {name}
room: {{size: [3.0, 3.0], wall_height: 1.5}}
furniture:
  - {{kind: box, center: [1.5, 1.5], size: [0.6, 0.6], height: 0.5}}
paths:
  - {{start: [0.5, 1.5, 0], goal: [{gx}, {gy}]}}
  - {{start: [0.5, 0.5, 0], goal: [2.5, 0.5]}}
"""


def _run(*args: str, run=run_main) -> subprocess.CompletedProcess:
    return run([PLAN, *args], cwd=ROOT, env={"HYDRA_FULL_ERROR": None})


def _check_outputs(out: Path, n_paths: int) -> list[dict]:
    for f in ("map.npz", "paths.json", "map.png", "segments.png"):
        assert (out / f).is_file() and (out / f).stat().st_size > 0, f
    for f in ("map.png", "segments.png"):
        assert (out / f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with np.load(out / "map.npz") as z:
        assert {"grid", "origin_xy", "resolution"} <= set(z.files)
    grid = OccupancyGrid.load_npz(out / "map.npz")
    paths = json.loads((out / "paths.json").read_text())
    assert isinstance(paths, list) and len(paths) == n_paths
    for p in paths:
        assert PATH_KEYS <= set(p)
        pts = np.asarray(p["dense_path"], dtype=float)
        assert pts.ndim == 2 and pts.shape[1] == 2
        np.testing.assert_allclose(pts[0], p["start"][:2], atol=1e-9)
        np.testing.assert_allclose(pts[-1], p["goal"], atol=1e-9)
        bp = p["breakpoints"]
        assert bp[0] == 0 and bp[-1] == len(pts) - 1 and bp == sorted(bp)
        assert len(p["headings_deg"]) == len(bp) - 1
        corners = pts[bp]
        d = np.diff(corners, axis=0)
        np.testing.assert_allclose(np.degrees(np.arctan2(d[:, 1], d[:, 0])), p["headings_deg"], atol=1e-6)
        assert p["length_m"] == pytest.approx(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum(), rel=1e-6)
        assert np.all(grid.contains(pts))
    return paths


def test_plan_noobs(tmp_path):
    out = tmp_path / "plan"
    r = _run("env=noobs", f"hydra.run.dir={out}")
    assert r.returncode == 0, r.stderr
    paths = _check_outputs(out, 3)
    lines = [ln for ln in r.stdout.splitlines() if ln.startswith("path ")]
    assert len(lines) == 3
    assert lines[0].startswith("path 1: length ") and " segments, headings [" in lines[0]
    # path 1 is the short direct route, path 3 the long multi-segment one
    assert len(paths[0]["headings_deg"]) == 1 and abs(paths[0]["headings_deg"][0]) < 5
    assert len(paths[2]["headings_deg"]) >= 2
    assert paths[2]["length_m"] > paths[0]["length_m"]


def test_plan_user_layout_outside_repo(tmp_path):
    conf = tmp_path / "userconf"
    (conf / "env").mkdir(parents=True)
    (conf / "env" / "myroom.yaml").write_text(USER_ENV.format(name="myroom", gx=2.5, gy=1.5))
    out = tmp_path / "plan"
    r = _run(f"hydra.searchpath=[file://{conf}]", "env=myroom", f"hydra.run.dir={out}")
    assert r.returncode == 0, r.stderr
    paths = _check_outputs(out, 2)
    # the first route goes around the box: more than one segment, longer than the straight line
    assert len(paths[0]["headings_deg"]) >= 2 and paths[0]["length_m"] > 2.0 + 0.1


def _error_line(r: subprocess.CompletedProcess) -> str:
    assert r.returncode != 0
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("error:"), r.stderr
    assert "Traceback" not in r.stderr
    return lines[0]


def test_goal_inside_furniture_is_one_line_error(tmp_path):
    conf = tmp_path / "userconf"
    (conf / "env").mkdir(parents=True)
    f = conf / "env" / "badgoal.yaml"
    f.write_text(USER_ENV.format(name="badgoal", gx=1.5, gy=1.5))
    r = _run(f"hydra.searchpath=[file://{conf}]", "env=badgoal", f"hydra.run.dir={tmp_path / 'out'}")
    line = _error_line(r)
    assert "paths[0].goal" in line and str(f) in line


@pytest.mark.cli
def test_unknown_env_and_malformed_yaml_are_one_line_errors(tmp_path):
    conf = tmp_path / "userconf"
    (conf / "env").mkdir(parents=True)
    (conf / "env" / "broken.yaml").write_text("name: broken\nroom: {size: [3, 3]\n")
    line = _error_line(_run("env=no_such_env", f"hydra.run.dir={tmp_path / 'a'}", run=run_cli))
    assert "no_such_env" in line and "noobs" in line
    line = _error_line(_run(f"hydra.searchpath=[file://{conf}]", "env=broken", f"hydra.run.dir={tmp_path / 'b'}",
                            run=run_cli))
    assert "broken.yaml" in line and "line" in line


# ------------------------------------------------------------------------- figure helpers (in-process)


def test_figure_helpers():
    from matplotlib.figure import Figure

    from odg.planning.report import grid_display, map_figure, segments_figure
    from odg.planning.segment import segment_path

    g = np.zeros((40, 60), dtype=np.int8)
    g[10:20, 20:30] = 1
    g[:, :3] = -1
    grid = OccupancyGrid(g, (-0.1, -0.1), 0.05)
    disp = grid_display(grid)
    assert disp[15, 25] == 0 and disp[0, 0] == 1 and disp[30, 50] == 2
    depth = np.full((30, 40), 4.0, dtype=np.float32)
    depth[0, 0] = np.inf
    fig = map_figure(depth, grid)
    assert isinstance(fig, Figure) and len(fig.axes) == 3  # depth, its colourbar, grid
    assert any("depth [m]" in ax.get_ylabel() for ax in fig.axes)
    pts = np.array([[0.2, 0.2], [1.0, 0.2], [1.0, 1.5]])
    pts = np.concatenate([np.linspace(pts[0], pts[1], 17), np.linspace(pts[1], pts[2], 27)[1:]])
    seg = segment_path(pts)
    fig = segments_figure(grid, [seg])
    texts = [t.get_text() for t in fig.axes[0].texts if t.get_text()]  # arrows are empty annotations
    assert texts == ["θ_1=0°", "θ_2=90°"]
