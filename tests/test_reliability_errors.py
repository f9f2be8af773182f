"""Bad input: one line on stderr naming the bad file/field/value, a non-zero exit, no traceback
(a traceback only with HYDRA_FULL_ERROR=1 or ODG_DEBUG=1), and nothing lost.

End to end through ``run.py`` for everything a user types or points at; the depth-frame and
selector cases call the mapping functions and the selector directly (their inputs are frames,
not files). ``run.py`` runs in this process (conftest ``run_main``: its argv, stdout/stderr,
warnings and exit code as a fresh interpreter would have them); the tests marked ``cli`` run it in
a fresh interpreter, as a user does (the exit code, the one line, a real traceback, joblib's
worker processes).
"""

from __future__ import annotations

import copy
import os
import shutil
import warnings

import numpy as np
import pytest
import yaml

from conftest import ROOT, TINY_ENV, run_cli, run_main

# ----------------------------------------------------------------------------- helpers


def one_line_error(r, *needles: str) -> str:
    """Assert the run failed with exactly one ``error: ...`` line naming every needle."""
    assert r.returncode != 0, (r.returncode, r.stdout[-2000:], r.stderr[-2000:])
    # a sweep's progress lines (odg/analysis/sweep_monitor.py) are not error output
    lines = [ln for ln in r.stderr.splitlines() if ln.strip() and not ln.startswith("[sweep] ")]
    assert len(lines) == 1, r.stderr
    line = lines[0]
    assert line.startswith("error: "), line
    assert "Traceback" not in r.stderr, r.stderr
    for n in needles:
        assert n in line, (n, line)
    return line


def _set(node, dotted: str, value):
    keys = dotted.split(".")
    d = node
    for k in keys[:-1]:
        d = d[int(k)] if isinstance(d, list) else d[k]
    last = int(keys[-1]) if isinstance(d, list) else keys[-1]
    if value is DELETE:
        del d[last]
    else:
        d[last] = value


DELETE = object()
BASE = yaml.safe_load(TINY_ENV)
# a low wall across the room: both goals stay in free space on the map, but behind it
WALL = {"kind": "box", "center": [2.0, 1.2], "size": [0.2, 2.4], "height": 0.5}

# name -> (edit of the tiny layout, needles the error line must hold besides the file name)
BAD_LAYOUTS = {
    "start_in_obstacle": (("paths.0.start", [1.5, 0.5, 0]), ["paths[0].start", "[1.5, 0.5]", "furniture[0]"]),
    "goal_in_obstacle": (("paths.0.goal", [1.5, 0.6]), ["paths[0].goal", "[1.5, 0.6]", "furniture[0]"]),
    "start_outside_room": (("paths.0.start", [-1.0, 1.4, 0]), ["paths[0].start", "[-1.0, 1.4]", "outside the room"]),
    "goal_outside_room": (("paths.0.goal", [5.0, 1.4]), ["paths[0].goal", "[5.0, 1.4]", "outside the room"]),
    "start_overlaps_furniture": (("paths.1.start", [1.15, 0.5, 0]), ["paths[1].start", "[1.15, 0.5]", "overlaps furniture[0]"]),
    "missing_field": (("room.size", DELETE), ["room.size", "missing required field"]),
    "missing_goal": (("paths.0.goal", DELETE), ["paths[0].goal", "missing required field"]),
    "wrong_type": (("furniture.0.height", "tall"), ["furniture[0].height", "expected a number", "'tall'"]),
    "negative_size": (("furniture.0.size", [-0.4, 0.4]), ["furniture[0].size[0]", "must be > 0", "-0.4"]),
    "zero_size": (("room.size", [0, 2.4]), ["room.size[0]", "must be > 0", "got 0"]),
    "furniture_outside_room": (("furniture.0.center", [3.1, 0.5]),
                               ["furniture[0]: box at [3.1, 0.5] lies (partly) outside the 3.0 x 2.4 m room"]),
    "unreachable_goal": (("furniture.1", WALL), ["path 1: goal (2.50, 1.40) is unreachable from start (0.50, 1.40)"]),
}


@pytest.fixture(scope="module")
def bad_conf_dir(tmp_path_factory):
    """A user config dir holding the tiny layout and one broken copy per case in BAD_LAYOUTS."""
    d = tmp_path_factory.mktemp("badconf")
    (d / "env").mkdir()
    (d / "env" / "tiny.yaml").write_text(TINY_ENV)
    for name, ((field, value), _) in BAD_LAYOUTS.items():
        node = copy.deepcopy(BASE)
        node["name"] = name
        if field == "furniture.1":
            node["furniture"].append(value)
        else:
            _set(node, field, value)
        (d / "env" / f"{name}.yaml").write_text(yaml.safe_dump(node, sort_keys=False))
    return d


def _cfg(conf_dir, ckpt, *overrides):
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose("config", overrides=[f"hydra.searchpath=[file://{conf_dir}]", "env=tiny",
                                            f"policy.checkpoint={ckpt}", *overrides])


def _args(conf_dir, ckpt, tmp_path, *extra):
    return ["run.py", f"hydra.searchpath=[file://{conf_dir}]", "env=tiny", f"policy.checkpoint={ckpt}",
            "episode.time_budget_s=0.5", f"hydra.run.dir={tmp_path / 'run'}", *extra]


# ----------------------------------------------------------------------------- config-group choices


@pytest.mark.parametrize("group", ["method", "env", "guidance", "selector", "policy"])
def test_unknown_group_choice(group, tmp_path):
    r = run_main(["run.py", f"{group}=bogus", f"hydra.run.dir={tmp_path}"])
    line = one_line_error(r, f"unknown {group} 'bogus'", "choose one of")
    assert not (tmp_path / ".hydra").exists()  # refused before Hydra made anything
    assert line


def test_unknown_choice_in_a_sweep_list(tmp_path):
    r = run_main(["run.py", "-m", "method=nomad,odg_fulll", f"hydra.sweep.dir={tmp_path / 's'}"])
    one_line_error(r, "unknown method 'odg_fulll'", "odg_full")
    assert not (tmp_path / "s").exists()


# ----------------------------------------------------------------------------- layouts


@pytest.mark.parametrize("case", list(BAD_LAYOUTS))
def test_bad_layout(case, bad_conf_dir, tiny_checkpoint, tmp_path):
    args = _args(bad_conf_dir, tiny_checkpoint, tmp_path)
    args[2] = f"env={case}"
    r = run_main(args)
    one_line_error(r, str(bad_conf_dir / "env" / f"{case}.yaml"), *BAD_LAYOUTS[case][1])
    assert not (tmp_path / "run" / "episode.json").exists()


def test_bad_layout_traceback_on_request(bad_conf_dir, tiny_checkpoint, tmp_path):
    args = _args(bad_conf_dir, tiny_checkpoint, tmp_path)
    args[2] = "env=wrong_type"
    r = run_main(args, env={"ODG_DEBUG": "1", "HYDRA_FULL_ERROR": None})
    assert r.returncode != 0
    assert "Traceback" in r.stderr and "LayoutError" in r.stderr and "furniture[0].height" in r.stderr


# ----------------------------------------------------------------------------- checkpoints


@pytest.fixture(scope="module")
def bad_checkpoints(tiny_checkpoint, tmp_path_factory):
    """A truncated copy of the tiny checkpoint, and one of another architecture (two attention
    layers) behind the tiny one's sidecar (which says one layer)."""
    import torch

    from odg.policy.checkpoint import diff_state_dict, load_state_dict_file, save_nomad, sidecar_path
    from odg.policy.nomad import build_nomad

    d = tmp_path_factory.mktemp("badckpt")
    blob = tiny_checkpoint.read_bytes()
    trunc = d / "truncated.pth"
    trunc.write_bytes(blob[: len(blob) // 2])
    shutil.copy(sidecar_path(tiny_checkpoint), sidecar_path(trunc))
    torch.manual_seed(1)
    other = build_nomad(width_coefficient=0.1, depth_coefficient=0.1, mha_num_attention_layers=2)
    arch = save_nomad(other, d / "other_arch.pth", half=True)
    shutil.copy(sidecar_path(tiny_checkpoint), sidecar_path(arch))
    ref = build_nomad(width_coefficient=0.1, depth_coefficient=0.1, mha_num_attention_layers=1)
    missing, unexpected, shaped = diff_state_dict(ref, load_state_dict_file(arch))
    assert unexpected and not shaped
    return {"truncated": trunc, "other_arch": arch, "missing": missing, "unexpected": unexpected}


def test_missing_checkpoint(tiny_conf_dir, tmp_path):
    ckpt = tmp_path / "nope" / "nomad.pth"
    r = run_main(_args(tiny_conf_dir, ckpt, tmp_path))
    one_line_error(r, "checkpoint not found", str(ckpt))


def test_truncated_checkpoint(tiny_conf_dir, bad_checkpoints, tmp_path):
    r = run_main(_args(tiny_conf_dir, bad_checkpoints["truncated"], tmp_path))
    one_line_error(r, str(bad_checkpoints["truncated"]), "corrupt or truncated")


def test_checkpoint_of_another_architecture(tiny_conf_dir, bad_checkpoints, tmp_path):
    r = run_main(_args(tiny_conf_dir, bad_checkpoints["other_arch"], tmp_path))
    n_unexp = len(bad_checkpoints["unexpected"])
    one_line_error(r, str(bad_checkpoints["other_arch"]), "does not match the architecture",
                   f"{len(bad_checkpoints['missing'])} missing", f"{n_unexp} unexpected",
                   bad_checkpoints["unexpected"][0])


# ----------------------------------------------------------------------------- episode settings


def test_bad_budget_cli(tiny_conf_dir, tiny_checkpoint, tmp_path):
    # one end to end through run.py; zero/negative budget and rate on EpisodeSettings below
    r = run_main(_args(tiny_conf_dir, tiny_checkpoint, tmp_path, "episode.time_budget_s=0"))
    one_line_error(r, "episode.time_budget_s=0", "must be > 0")  # odg/schema.py, before EpisodeSettings
    assert not (tmp_path / "run" / "episode.json").exists()


@pytest.mark.parametrize("kw,field", [({"time_budget_s": -1.0}, "time_budget_s"), ({"rate_hz": 0.0}, "rate_hz"),
                                      ({"time_budget_s": 0.0}, "time_budget_s"), ({"rate_hz": -4.0}, "rate_hz")])
def test_bad_budget_or_rate_settings(kw, field):
    from odg.errors import OdgError
    from odg.eval.episode import EpisodeSettings

    with pytest.raises(OdgError, match=f"episode.{field} must be > 0") as ei:
        EpisodeSettings(**kw)
    assert "\n" not in str(ei.value)


# ----------------------------------------------------------------------------- config values (odg/schema.py)

# the cases: python run.py method=odg_full env=randobs <override> -> this stderr line, exit 2
BAD_CONFIG = {
    "seed=-1": "error: seed=-1: must be an integer in [0, 2^32)",
    "policy.num_samples=0": "error: policy.num_samples=0: must be an integer >= 1",
    "robot.max_v=0": "error: robot.max_v=0: must be > 0 (m/s)",
    "camera.width=0": "error: camera.width=0: must be an integer >= 1 (px)",
    "guidance.weight=nan": "error: guidance.weight=nan: must be a finite number >= 0",
    "mapper.resolution=-0.05": ("error: unknown key mapper.resolution; did you mean mapper.overhead.resolution or "
                                "mapper.bev.resolution?"),
}


def _bad_config_value(run, override, tmp_path):
    r = run(["run.py", "method=odg_full", "env=randobs", override, f"hydra.run.dir={tmp_path / 'run'}"])
    line = one_line_error(r, override.split("=")[0])
    assert r.returncode == 2
    assert line == BAD_CONFIG[override]
    assert not (tmp_path / "run" / "episode.json").exists()
    if "unknown key" in line:
        assert not (tmp_path / "run").exists()  # refused before Hydra composed or made anything


@pytest.mark.parametrize("override", list(BAD_CONFIG))
def test_bad_config_value(override, tmp_path):
    _bad_config_value(run_main, override, tmp_path)


@pytest.mark.cli
@pytest.mark.parametrize("override", ["robot.max_v=0", "mapper.resolution=-0.05"])  # odg/schema.py; odg/cli.py
def test_bad_config_value_in_a_fresh_interpreter(override, tmp_path):
    """What a user types, as a user runs it: exit 2 and the one line, before and after Hydra composes."""
    _bad_config_value(run_cli, override, tmp_path)


def test_several_bad_config_values_one_line_each(tmp_path):
    r = run_main(["run.py", "seed=-1", "robot.max_v=0", f"hydra.run.dir={tmp_path / 'run'}"])
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert sorted(ln for ln in r.stderr.splitlines() if ln.strip()) == [
        "error: robot.max_v=0: must be > 0 (m/s)", "error: seed=-1: must be an integer in [0, 2^32)"]


@pytest.mark.parametrize("var", ["ODG_DEBUG", "HYDRA_FULL_ERROR"])
def test_bad_config_value_traceback_on_request(var, tmp_path):
    r = run_main(["run.py", "robot.max_v=0", f"hydra.run.dir={tmp_path / 'run'}"], env={var: "1"})
    assert r.returncode != 0
    assert "Traceback" in r.stderr and "ConfigError" in r.stderr and "robot.max_v=0: must be > 0 (m/s)" in r.stderr


@pytest.mark.parametrize("launcher", ["basic", pytest.param("joblib", marks=[pytest.mark.cli, pytest.mark.slow])])
def test_sweep_with_a_bad_cell_runs_the_others(launcher, tiny_conf_dir, tiny_checkpoint, tmp_path):
    """The bad cell (first in the sweep) fails with one line naming the cell; the good one runs,
    its record and results.csv are written, and the sweep exits 2 at its end (joblib: the cells
    run in worker processes, the sweep in a fresh interpreter)."""
    import csv
    import json

    sweep = tmp_path / "sweep"
    extra = ["hydra/launcher=joblib", "hydra.launcher.n_jobs=2"] if launcher == "joblib" else []
    run = run_cli if launcher == "joblib" else run_main
    r = run(["run.py", "-m", f"hydra.searchpath=[file://{tiny_conf_dir}]", "env=tiny",
                 f"policy.checkpoint={tiny_checkpoint}", "episode.time_budget_s=0.5", "plot=false",
                 f"hydra.sweep.dir={sweep}", "seed=-1,0", *extra])
    assert r.returncode == 2, (r.stdout[-2000:], r.stderr[-2000:])
    line = one_line_error(r, "seed=-1: must be an integer in [0, 2^32)")
    assert line.startswith("error: [") and "seed=-1]" in line  # names the cell
    recs = [json.loads(p.read_text()) for p in sweep.glob("*/episode.json")]
    assert [rec["seed"] for rec in recs] == [0] and recs[0]["complete"] is True
    with open(sweep / "results.csv") as f:
        assert [row["seed"] for row in csv.DictReader(f)] == ["0"]
    assert "[sweep] 1 cell(s) failed" in r.stdout
    assert "[sweep] 2/2 episodes (done 1, failed 1, skipped 0)" in r.stderr  # the sweep's progress line


# ----------------------------------------------------------------------------- records


def test_record_with_a_nonfinite_metric_is_refused(tmp_path):
    from odg.errors import OdgError
    from odg.eval.records import check_record, load_complete_record, write_json_atomic

    rec = {"method": "m", "success": False, "closeness_m": float("nan"), "spl": 0.5, "steps": 3,
           "min_clearance_m": None, "log": {"clearance_m": [float("inf")]}}  # nested: a diagnostic
    with pytest.raises(OdgError) as ei:
        check_record(rec)
    assert "closeness_m=nan" in str(ei.value) and "episode.json not written" in str(ei.value)
    assert "\n" not in str(ei.value)
    with pytest.raises(OdgError, match="spl=inf"):
        check_record({**rec, "closeness_m": 1.0, "spl": float("inf")})
    check_record({**rec, "closeness_m": 1.0})
    # a record with a NaN metric written before this check is not a finished episode
    write_json_atomic(tmp_path / "episode.json", {**rec, "complete": True, "config_hash": "h"})
    assert load_complete_record(tmp_path, "h") is None
    write_json_atomic(tmp_path / "episode.json", {**rec, "closeness_m": 1.0, "complete": True, "config_hash": "h"})
    assert load_complete_record(tmp_path, "h")["closeness_m"] == 1.0


def test_remove_stale_temps(tmp_path):
    import tempfile
    from pathlib import Path

    from odg.eval.records import remove_stale_temps, write_json_atomic

    stale = []
    for _ in range(2):  # what write_json_atomic leaves when killed before its rename
        fd, name = tempfile.mkstemp(prefix=".episode.json.", suffix=".tmp", dir=tmp_path)
        os.close(fd)
        stale.append(Path(name))
    write_json_atomic(tmp_path / "episode.json", {"complete": True})
    keep = [tmp_path / "episode.json", tmp_path / ".map.tmp.npz", tmp_path / "other.tmp", tmp_path / ".x.json.a.tmp"]
    for p in keep[1:]:
        p.write_text("")
    assert sorted(remove_stale_temps(tmp_path)) == sorted(stale)
    assert not any(p.exists() for p in stale) and all(p.exists() for p in keep)
    assert remove_stale_temps(tmp_path / "missing") == []


def test_stale_temp_removed_when_the_episode_runs(tiny_conf_dir, tiny_checkpoint, tmp_path):
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / ".episode.json.k1ll3d.tmp").write_text('{"complete": tr')
    r = run_main(_args(tiny_conf_dir, tiny_checkpoint, tmp_path, "plot=false"))
    assert r.returncode == 0, r.stderr[-2000:]
    assert (run_dir / "episode.json").exists() and not list(run_dir.glob(".episode.json.*.tmp"))


# ----------------------------------------------------------------------------- output dir


@pytest.mark.parametrize("multirun", [False, True])
def test_output_dir_not_writable(multirun, tiny_conf_dir, tiny_checkpoint, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a dir")
    target = blocker / "runs"
    args = _args(tiny_conf_dir, tiny_checkpoint, tmp_path)[:-1]
    key = "sweep" if multirun else "run"
    args = (["run.py", "-m", *args[1:], f"hydra.sweep.dir={target}", "seed=0,1"] if multirun
            else [*args, f"hydra.run.dir={target}"])
    r = run_main(args)
    one_line_error(r, f"output dir {target}", f"{blocker} is not a directory", f"hydra.{key}.dir=")


@pytest.mark.cli
def test_output_dir_not_writable_traceback_on_request(tiny_conf_dir, tiny_checkpoint, tmp_path):
    """A fresh interpreter's own traceback (Hydra fails creating the run dir, before run.py's code)."""
    blocker = tmp_path / "a_file"
    blocker.write_text("not a dir")
    args = _args(tiny_conf_dir, tiny_checkpoint, tmp_path)[:-1] + [f"hydra.run.dir={blocker / 'runs'}"]
    r = run_cli(args, env={"HYDRA_FULL_ERROR": "1"})
    assert r.returncode != 0
    assert "Traceback" in r.stderr and "NotADirectoryError" in r.stderr


def test_output_dir_check_leaves_interpolated_and_fresh_dirs_alone(tmp_path):
    from odg.cli import check_output_dir

    conf = ROOT / "conf"
    assert check_output_dir([], conf) is None  # outputs/${now:...}: relative to a writable cwd
    assert check_output_dir(["-m"], conf) is None
    assert check_output_dir([f"hydra.run.dir={tmp_path}/new/deeper/${{now:%H}}"], conf) is None
    (tmp_path / "f").write_text("")
    msg = check_output_dir([f"hydra.run.dir={tmp_path}/f/${{now:%H}}_x"], conf)
    assert msg is not None and f"{tmp_path / 'f'} is not a directory" in msg


# ----------------------------------------------------------------------------- wandb unavailable


def test_wandb_unavailable_goes_on_offline_and_says_so_once(tiny_conf_dir, tiny_checkpoint, tmp_path,
                                                            monkeypatch, capsys):
    import wandb

    import odg.eval.wandb_log as wl
    import run as run_module

    def broken_init(*a, **k):
        raise RuntimeError("wandb backend could not start: network unreachable")

    monkeypatch.setattr(wandb, "init", broken_init)
    monkeypatch.setattr(wl, "_warned", False)
    monkeypatch.setenv("WANDB_MODE", "offline")
    for seed in (0, 1):
        cfg = _cfg(tiny_conf_dir, tiny_checkpoint, "logger=wandb", "episode.time_budget_s=0.5", f"seed={seed}")
        rec = run_module.run(cfg, tmp_path / f"s{seed}")
        assert rec["complete"] and (tmp_path / f"s{seed}" / "episode.json").exists()
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(err) == 1, err
    assert err[0].startswith("warning: wandb unavailable") and "network unreachable" in err[0]
    assert "records stay local" in err[0]


# ----------------------------------------------------------------------------- depth frames


def _scene_frames():
    from helpers_depth import down_calibration, forward_calibration, render_depth

    from odg.mapping.camera import PinholeIntrinsics

    over_i = PinholeIntrinsics.from_hfov(160, 120, 90)
    over_c = down_calibration((1.5, 1.2, 3.0))
    over = render_depth(over_i, over_c, [(1.0, 0.8, 1.6, 1.4, 0.6)])
    on_i = PinholeIntrinsics.from_hfov(160, 120, 70)
    on_c = forward_calibration((0.1, 0.0, 0.25))
    on = render_depth(on_i, on_c, [(1.4, -0.3, 1.7, 0.3, 0.5)])
    return (over, over_i, over_c), (on, on_i, on_c)


BOUNDS = (0.0, 0.0, 3.0, 2.4)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, 0.0, -1.0, "mixed"])
def test_invalid_depth_pixels_are_ignored(bad):
    from odg.mapping.bev import OBSTACLE, traversability_bev
    from odg.mapping.grid import OCCUPIED
    from odg.mapping.overhead import overhead_occupancy

    (over, oi, oc), (on, ni, nc) = _scene_frames()
    rng = np.random.default_rng(0)
    for depth, intr, cal, fn, occ_state, kw in (
        (over, oi, oc, overhead_occupancy, OCCUPIED, {"bounds": BOUNDS}),
        (on, ni, nc, traversability_bev, OBSTACLE, {"robot_radius": 0.17}),
    ):
        mask = rng.random(depth.shape) < 0.2
        vals = (rng.choice(np.array([np.nan, np.inf, 0.0, -3.0], np.float32), mask.sum()) if bad == "mixed"
                else np.float32(bad))
        noisy = depth.copy()
        noisy[mask] = vals
        gated = depth.copy()
        gated[mask] = 1e6  # beyond the depth gate: what "ignored" means
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # not even a RuntimeWarning
            clean = fn(depth, intr, cal, **kw)
            got = fn(noisy, intr, cal, **kw)
            ref = fn(gated, intr, cal, **kw)
        states = lambda g: g.grid if hasattr(g, "grid") else g.states  # noqa: E731
        np.testing.assert_array_equal(states(got), states(ref))  # invalid == out-of-gate pixels
        occ_clean, occ_got = states(clean) == occ_state, states(got) == occ_state
        assert occ_clean.sum() > 0 and occ_got.sum() > 0.5 * occ_clean.sum()
        assert not (occ_got & ~occ_clean).any()  # removing pixels never adds an obstacle


def test_all_invalid_frames():
    from odg.errors import DepthError
    from odg.mapping.bev import UNKNOWN, traversability_bev
    from odg.mapping.overhead import overhead_occupancy

    (over, oi, oc), (on, ni, nc) = _scene_frames()
    dead = np.full_like(over, np.nan)
    dead[::2] = 0.0
    dead[1::4] = np.inf
    with pytest.raises(DepthError) as ei:
        overhead_occupancy(dead, oi, oc, bounds=BOUNDS)
    msg = str(ei.value)
    assert "\n" not in msg and "no valid pixel" in msg and "overhead camera" in msg
    empty = traversability_bev(np.full_like(on, np.nan), ni, nc, robot_radius=0.17)  # onboard: all UNKNOWN, no error
    assert (empty.states == UNKNOWN).all()


def test_no_admissible_heading_falls_back():
    from odg.mapping.bev import OBSTACLE, BEVGrid
    from odg.selection.traversability import TraversabilitySelector

    grid = BEVGrid(np.full((120, 70), OBSTACLE, np.int8), 0.05, (-0.5, -3.0))
    sel = TraversabilitySelector().select(grid, np.array([1.0, 0.0]))
    assert sel.fallback is True and not sel.admissible.any()
    assert np.isfinite(sel.direction).all() and np.isclose(np.linalg.norm(sel.direction), 1.0)
