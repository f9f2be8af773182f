"""Bad input: one line on stderr naming the bad file/field/value, a non-zero exit, no traceback
(a traceback only with HYDRA_FULL_ERROR=1 or ODG_DEBUG=1), and nothing lost.

End to end through ``run.py`` for everything a user types or points at; the depth-frame and
selector cases call the mapping functions and the selector directly (their inputs are frames,
not files).
"""

from __future__ import annotations

import copy
import os
import shutil
import subprocess
import sys
import warnings

import numpy as np
import pytest
import yaml

from conftest import ROOT, TINY_ENV, run_cli

# ----------------------------------------------------------------------------- helpers


def one_line_error(r, *needles: str) -> str:
    """Assert the run failed with exactly one ``error: ...`` line naming every needle."""
    assert r.returncode != 0, (r.returncode, r.stdout[-2000:], r.stderr[-2000:])
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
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
    r = run_cli(["run.py", f"{group}=bogus", f"hydra.run.dir={tmp_path}"])
    line = one_line_error(r, f"unknown {group} 'bogus'", "choose one of")
    assert not (tmp_path / ".hydra").exists()  # refused before Hydra made anything
    assert line


def test_unknown_choice_in_a_sweep_list(tmp_path):
    r = run_cli(["run.py", "-m", "method=nomad,odg_fulll", f"hydra.sweep.dir={tmp_path / 's'}"])
    one_line_error(r, "unknown method 'odg_fulll'", "odg_full")
    assert not (tmp_path / "s").exists()


# ----------------------------------------------------------------------------- layouts


@pytest.mark.parametrize("case", list(BAD_LAYOUTS))
def test_bad_layout(case, bad_conf_dir, tiny_checkpoint, tmp_path):
    args = _args(bad_conf_dir, tiny_checkpoint, tmp_path)
    args[2] = f"env={case}"
    r = run_cli(args)
    one_line_error(r, str(bad_conf_dir / "env" / f"{case}.yaml"), *BAD_LAYOUTS[case][1])
    assert not (tmp_path / "run" / "episode.json").exists()


def test_bad_layout_traceback_on_request(bad_conf_dir, tiny_checkpoint, tmp_path):
    args = _args(bad_conf_dir, tiny_checkpoint, tmp_path)
    args[2] = "env=wrong_type"
    env = dict(os.environ, WANDB_MODE="disabled", ODG_DEBUG="1")
    env.pop("HYDRA_FULL_ERROR", None)
    r = subprocess.run([sys.executable, *args], cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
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
    r = run_cli(_args(tiny_conf_dir, ckpt, tmp_path))
    one_line_error(r, "checkpoint not found", str(ckpt))


def test_truncated_checkpoint(tiny_conf_dir, bad_checkpoints, tmp_path):
    r = run_cli(_args(tiny_conf_dir, bad_checkpoints["truncated"], tmp_path))
    one_line_error(r, str(bad_checkpoints["truncated"]), "corrupt or truncated")


def test_checkpoint_of_another_architecture(tiny_conf_dir, bad_checkpoints, tmp_path):
    r = run_cli(_args(tiny_conf_dir, bad_checkpoints["other_arch"], tmp_path))
    n_unexp = len(bad_checkpoints["unexpected"])
    one_line_error(r, str(bad_checkpoints["other_arch"]), "does not match the architecture",
                   f"{len(bad_checkpoints['missing'])} missing", f"{n_unexp} unexpected",
                   bad_checkpoints["unexpected"][0])


# ----------------------------------------------------------------------------- episode settings


def test_bad_budget_cli(tiny_conf_dir, tiny_checkpoint, tmp_path):
    # one end to end (each costs a torch import); zero/negative budget and rate in-process below
    r = run_cli(_args(tiny_conf_dir, tiny_checkpoint, tmp_path, "episode.time_budget_s=0"))
    one_line_error(r, "episode.time_budget_s", "must be > 0", "got 0")
    assert not (tmp_path / "run" / "episode.json").exists()


@pytest.mark.parametrize("kw,field", [({"time_budget_s": -1.0}, "time_budget_s"), ({"rate_hz": 0.0}, "rate_hz"),
                                      ({"time_budget_s": 0.0}, "time_budget_s"), ({"rate_hz": -4.0}, "rate_hz")])
def test_bad_budget_or_rate_settings(kw, field):
    from odg.errors import OdgError
    from odg.eval.episode import EpisodeSettings

    with pytest.raises(OdgError, match=f"episode.{field} must be > 0") as ei:
        EpisodeSettings(**kw)
    assert "\n" not in str(ei.value)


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
    r = run_cli(args)
    one_line_error(r, f"output dir {target}", f"{blocker} is not a directory", f"hydra.{key}.dir=")


def test_output_dir_not_writable_traceback_on_request(tiny_conf_dir, tiny_checkpoint, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a dir")
    args = _args(tiny_conf_dir, tiny_checkpoint, tmp_path)[:-1] + [f"hydra.run.dir={blocker / 'runs'}"]
    env = dict(os.environ, WANDB_MODE="disabled", HYDRA_FULL_ERROR="1")
    r = subprocess.run([sys.executable, *args], cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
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
        (on, ni, nc, traversability_bev, OBSTACLE, {}),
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
    empty = traversability_bev(np.full_like(on, np.nan), ni, nc)  # onboard: all UNKNOWN, no error
    assert (empty.states == UNKNOWN).all()


def test_no_admissible_heading_falls_back():
    from odg.mapping.bev import OBSTACLE, BEVGrid
    from odg.selection.traversability import TraversabilitySelector

    grid = BEVGrid(np.full((120, 70), OBSTACLE, np.int8), 0.05, (-0.5, -3.0))
    sel = TraversabilitySelector().select(grid, np.array([1.0, 0.0]))
    assert sel.fallback is True and not sel.admissible.any()
    assert np.isfinite(sel.direction).all() and np.isclose(np.linalg.norm(sel.direction), 1.0)
