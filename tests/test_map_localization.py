"""The pose matched against the overhead map M (odg/mapping/map_localization.py): the field, a
known offset recovered, a direction the scene does not constrain left alone, what M never saw
ignored, and the default (dead reckoning) adding nothing to a record or its hash."""

from __future__ import annotations

import math

import numpy as np
import pytest

from odg.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from odg.mapping.map_localization import MapLocalizer, edge_field

RES = 0.05


def _room() -> OccupancyGrid:
    """A 6 x 4 m room (walls one cell thick; UNKNOWN beyond) with a 1 x 0.6 m table."""
    g = np.full((100, 140), UNKNOWN, np.int8)  # origin (-1, -1): x in [-1, 6), y in [-1, 4)
    g[20:80, 20:120] = FREE  # the floor: x in [0, 5), y in [0, 3)
    g[19, 19:121] = g[80, 19:121] = OCCUPIED
    g[19:81, 19] = g[19:81, 120] = OCCUPIED
    g[50:62, 80:100] = OCCUPIED  # the table: x in [3, 4), y in [1.5, 2.1)
    return OccupancyGrid(g, (-1.0, -1.0), RES)


def _scan(grid: OccupancyGrid, pose, max_range: float = 4.0, fov_deg: float = 120.0, extra=()) -> np.ndarray:
    """The points a depth camera at ``pose`` would see of ``grid``'s structure (or of the discs
    ``extra``, 0.15 m), body frame: ray-cast at 0.5 deg, the first cell that is not FREE."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    hits = []
    for a in np.radians(np.arange(-fov_deg / 2, fov_deg / 2 + 1e-9, 0.5)):
        for r in np.arange(0.3, max_range, RES / 4):
            b = np.array([r * math.cos(a), r * math.sin(a)])
            w = np.array([pose[0] + c * b[0] - s * b[1], pose[1] + s * b[0] + c * b[1]])
            row, col = grid.world_to_cell(w)
            if any(np.hypot(*(w - np.asarray(e))) < 0.15 for e in extra) or not (
                    0 <= row < grid.shape[0] and 0 <= col < grid.shape[1]) or grid.grid[row, col] != FREE:
                hits.append(b)
                break
    return np.unique(np.round(np.asarray(hits) / (RES / 2)), axis=0) * (RES / 2)


def test_the_field_is_one_on_the_faces_and_falls_off_either_side():
    g = _room()
    f = edge_field(g, 0.05)
    assert f[19, 50] == 1.0 and f[50, 80] == 1.0  # the wall's face, the table's edge
    assert f[55, 90] < 1e-3 and f[21, 50] == pytest.approx(math.exp(-0.5 * 4), rel=1e-3)  # inside the table; 2 cells off the wall
    assert f[10, 50] < 1e-3  # beyond the wall, in UNKNOWN


@pytest.mark.parametrize("err", [(0.12, -0.08, 2.0), (-0.2, 0.1, -3.0), (0.0, 0.15, 0.0)])
def test_a_known_offset_is_recovered(err):
    g = _room()
    true = np.array([1.0, 1.2, 0.3])
    odom = true - np.array([err[0], err[1], math.radians(err[2])])
    loc = MapLocalizer(min_gain=0.0)
    loc.reset(odom, g)
    fixed = loc.correct_scan(_scan(g, true), odom, 0.0)
    assert fixed is not None
    assert np.hypot(*(fixed[:2] - true[:2])) < RES and abs(math.degrees(fixed[2] - true[2])) < 1.0  # within a cell of M
    assert loc.events[-1].score_after > loc.events[-1].score_before


def test_the_true_pose_is_not_moved_and_neither_is_a_direction_no_face_constrains():
    g = _room()
    loc = MapLocalizer()
    loc.reset(None, g)
    true = np.array([1.0, 1.2, 0.3])
    fixed = loc.correct_scan(_scan(g, true), true, 0.0)  # nothing much better than where it is:
    assert fixed is None or (np.hypot(*(fixed[:2] - true[:2])) < RES / 2 and abs(fixed[2] - true[2]) <= math.radians(1.0))
    # facing the long wall from 1.5 m with a narrow view: only the distance to it is seen
    true = np.array([2.5, 1.5, -math.pi / 2])
    odom = true + np.array([0.15, 0.1, 0.0])  # 0.15 m along the wall, 0.1 m off it
    loc2 = MapLocalizer(min_gain=0.0, min_points=10)
    loc2.reset(None, g)
    fixed = loc2.correct_scan(_scan(g, true, max_range=1.7, fov_deg=30.0), odom, 0.0)
    assert fixed is not None and abs(fixed[1] - true[1]) < 0.03  # the distance to the wall: corrected
    assert abs(fixed[0] - odom[0]) < 0.03  # along it: left where odometry put it (the prior)


def test_an_obstacle_m_never_saw_does_not_pull_the_pose():
    g = _room()
    true = np.array([1.0, 1.2, 0.0])
    box = [(2.0 + 0.05 * i, 1.0 + 0.05 * j) for i in range(5) for j in range(8)]  # a 0.25 x 0.4 m box 1 m ahead
    scan = _scan(g, true, extra=box)
    loc = MapLocalizer()
    loc.reset(None, g)
    fixed = loc.correct_scan(scan, true, 0.0)  # no pull beyond M's own sub-cell fit (a box 1 m off could pull 0.1-0.3 m)
    assert fixed is None or (np.hypot(*(fixed[:2] - true[:2])) < RES / 2 and abs(fixed[2] - true[2]) <= math.radians(1.0))
    ungated = MapLocalizer(max_dist_m=None)
    ungated.reset(None, g)
    assert len(loc.explained(scan, true)) < len(scan) == len(ungated.explained(scan, true))  # the gate leaves the box out


def test_too_few_points_or_no_map_mean_no_match_and_every_period_th_cycle_is_matched():
    g = _room()
    loc = MapLocalizer(period=4)
    loc.reset(None, None)
    assert loc.correct(None, np.zeros(3), 0.0) is None  # no map: nothing to match (the frame is not read)
    loc.reset(None, g)
    assert loc.correct_scan(np.zeros((3, 2)), np.array([1.0, 1.0, 0.0]), 0.0) is None
    calls = []
    loc.scan = lambda frame: calls.append(frame) or np.zeros((0, 2))
    for k in range(9):
        loc.correct(k, np.array([1.0, 1.0, 0.0]), 0.25 * k)
    assert calls == [0, 4, 8]
    with pytest.raises(ValueError, match="localizer.gain"):
        MapLocalizer(gain=0.0)


def test_the_default_is_dead_reckoning_and_adds_nothing_to_the_hash():
    from hydra import compose, initialize_config_dir
    from omegaconf import open_dict

    from conftest import ROOT
    from odg.config import config_hash
    from odg.factory import build_parts

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        base = compose("config", overrides=["method=odg_plus_geo", "env=randobs"])
        on = compose("config", overrides=["method=odg_plus_geo", "env=randobs", "localizer=map"])
    assert not base.localizer and build_parts(base).localizer is None
    no_group = base.copy()
    with open_dict(no_group):
        del no_group["localizer"]
    assert config_hash(base) == config_hash(no_group) != config_hash(on)
    loc = build_parts(on).localizer
    assert isinstance(loc, MapLocalizer) and loc.z_high == 0.85 and loc.z_max == 2.0


def test_an_episode_records_each_match_and_moves_its_odometry_by_it(tiny_conf_dir, tiny_checkpoint, tmp_path):
    from hydra import compose, initialize_config_dir

    import run as run_module
    from conftest import ROOT

    common = [f"hydra.searchpath=[file://{tiny_conf_dir}]", "env=tiny", f"policy.checkpoint={tiny_checkpoint}",
              "episode.time_budget_s=2.0", "method=odg_plus_geo", "episode.odometry_noise.trans_frac_std=0.3"]
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        dead = run_module.run(compose("config", overrides=common), tmp_path / "dead")
        fixed = run_module.run(compose("config", overrides=common + ["localizer=map", "localizer.period=1",
                                                                     "localizer.min_points=5"]), tmp_path / "map")
    assert "localized" not in dead["log"] and "localize" not in dead["stage_ms"] and "localize" in fixed["stage_ms"]
    marks = fixed["log"]["localized"]
    assert len(marks) == fixed["steps"] and any(marks)  # one entry per cycle; at least one correction
    assert fixed["trajectory"][0] == dead["trajectory"][0]
    # the first cycle's correction is applied before the cycle acts: its odometry after the step
    # is the corrected pose plus the step's motion, so the first record differs from dead reckoning's
    k = next(i for i, m in enumerate(marks) if m)
    assert fixed["odometry"][: k + 1] == dead["odometry"][: k + 1] and fixed["odometry"][k + 1] != dead["odometry"][k + 1]
