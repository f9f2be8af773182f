"""Sensor models (odg/sensors): the stereo/ToF depth noise, the overhead calibration error, the
drive's latency and slip, their presets, and the ideal default changing nothing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from conftest import ROOT
from odg.errors import OdgError
from odg.mapping.camera import FloorCalibration, PinholeIntrinsics
from odg.sensors import ActuationError, CalibrationError, Sensors, StereoDepthNoise
from odg.sensors.actuation import encoder_increments
from odg.sensors.calibration_error import misregistration, perturbed
from odg.sensors.depth_noise import depth_sigma, stereo_depth


def _cfg(*overrides):
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def test_depth_sigma_is_the_disparity_formula_and_tof_adds_in_quadrature():
    n = StereoDepthNoise(baseline_m=0.075, disparity_std_px=0.043)
    assert depth_sigma(4.0, 114.3, n) == pytest.approx(16 * 0.043 / (114.3 * 0.075))
    assert depth_sigma(4.0, 114.3, n) == pytest.approx(0.02 * 4.0, rel=0.01)  # the OAK-D spec: 2 % at 4 m
    tof = StereoDepthNoise(range_std_m=0.017)
    assert depth_sigma(np.array([1.0, 5.0]), 320.0, tof) == pytest.approx([0.017, 0.017])
    both = StereoDepthNoise(disparity_std_px=0.043, range_std_m=0.01)
    assert depth_sigma(4.0, 114.3, both) == pytest.approx(math.hypot(depth_sigma(4.0, 114.3, n), 0.01))


def test_stereo_noise_statistics_match_the_model():
    rng = np.random.default_rng(0)
    z = np.full((200, 300), 3.0, dtype=np.float32)
    n = StereoDepthNoise(disparity_std_px=0.05)
    out, invalid = stereo_depth(z, 114.3, n, rng)
    assert invalid == 0.0
    assert out.mean() == pytest.approx(3.0, abs=1e-3)
    assert out.std() == pytest.approx(float(depth_sigma(3.0, 114.3, n)), rel=0.02)


def test_holes_no_return_ranges_patches_and_edges():
    rng = np.random.default_rng(1)
    z = np.full((120, 160), 2.0, dtype=np.float32)
    z[:, :10] = 0.1  # nearer than the minimum range
    z[:, 10:20] = 20.0  # beyond the maximum range
    z[:, 20:30] = np.inf  # nothing hit
    z[:, 80:] = 4.0  # a depth edge at column 80
    out, invalid = stereo_depth(z, 114.3, StereoDepthNoise(min_range_m=0.2, max_range_m=12.0, edge_dropout=1.0), rng)
    assert (out[:, :30] == 0).all()
    assert (out[:, 79:81] == 0).all() and (out[:, 40:78] == 2.0).all() and (out[:, 82:] == 4.0).all()
    assert invalid == pytest.approx(float(np.mean(out == 0)))
    flat = np.full((400, 400), 2.0, dtype=np.float32)
    out, invalid = stereo_depth(flat, 114.3, StereoDepthNoise(lowtex_dropout=0.3, patch_px=8), np.random.default_rng(2))
    assert invalid == pytest.approx(0.3, abs=0.05)
    holes = (out == 0).reshape(50, 8, 50, 8)  # whole 8-px patches, never single pixels
    assert (holes.all(axis=(1, 3)) == holes.any(axis=(1, 3))).all()


def test_speckle_lands_nearer_and_the_draws_are_seeded():
    z = np.full((100, 100), 3.0, dtype=np.float32)
    n = StereoDepthNoise(speckle=0.1, min_range_m=0.2, disparity_std_px=0.02)
    a, _ = stereo_depth(z, 114.3, n, np.random.default_rng(5))
    b, _ = stereo_depth(z, 114.3, n, np.random.default_rng(5))
    assert np.array_equal(a, b)
    ideal = stereo_depth(z, 114.3, StereoDepthNoise(speckle=0.1, min_range_m=0.2), np.random.default_rng(5))[0]
    speckled = ideal < 3.0
    assert speckled.mean() == pytest.approx(0.1, abs=0.02) and (ideal[speckled] >= 0.2).all()


def test_calibration_error_misregisters_the_floor_by_the_drawn_offset():
    intr = PinholeIntrinsics.from_hfov(160, 120, 90.0)
    calib = FloorCalibration(np.diag([1.0, -1.0, -1.0]) @ np.diag([1.0, -1.0, -1.0]), 3.0, (2.0, 2.0))
    depth = np.full((120, 160), 3.0, dtype=np.float32)  # the floor, seen straight down
    same, err = perturbed(calib, CalibrationError(), np.random.default_rng(0))
    assert err == [0.0] * 6 and np.array_equal(same.R_floor, calib.R_floor) and same.H_cam == calib.H_cam
    shifted = FloorCalibration(calib.R_floor, 3.0, (2.03, 2.0))
    m = misregistration(depth, intr, calib, shifted)
    assert m["planar_mean_m"] == pytest.approx(0.03) and m["planar_max_m"] == pytest.approx(0.03)
    assert m["height_max_m"] == pytest.approx(0.0, abs=1e-5)
    believed, err = perturbed(calib, CalibrationError(0.02, 0.3), np.random.default_rng(0))
    assert believed.H_cam == pytest.approx(3.0 + err[2]) and believed.origin_xy[0] == pytest.approx(2.0 + err[0])
    tilt = math.degrees(math.acos(np.clip((np.trace(believed.R_floor.T @ calib.R_floor) - 1) / 2, -1, 1)))
    assert tilt == pytest.approx(math.sqrt(sum(e * e for e in err[3:])), rel=0.05)


def test_encoders_do_not_see_the_slip():
    inc = np.array([[0.01, 0.0, 0.02], [0.02, 0.001, -0.01]])
    enc = encoder_increments(inc * [0.9, 0.9, 1.1], (0.9, 1.1))
    assert enc == pytest.approx(inc)
    with pytest.raises(OdgError, match="latency_periods"):
        ActuationError(latency_periods=1.5)


def test_latency_holds_the_previous_command():
    from odg.sim.layout import layout_from_cfg
    from odg.sim.world import World

    layout = layout_from_cfg(_cfg("env=noobs").env)
    with World(layout) as w:
        w.spawn_robot(1.0, 1.0, 0.0)
        r0 = w.step(0.3, 0.0, 0.25)
        w.set_pose(1.0, 1.0, 0.0)
        r1 = w.step(0.3, 0.0, 0.25, hold=(0.0, 0.0, 0.125))
    d0, d1 = r0.increments[:, 0].sum(), r1.increments[:, 0].sum()
    assert d0 == pytest.approx(0.075, rel=0.05) and d1 == pytest.approx(d0 / 2, rel=0.1)
    assert np.abs(r1.increments[:7, 0]).max() < 1e-3  # the first half period: the old command (stop)


def test_presets_compose_and_the_ideal_default_adds_nothing_to_the_hash():
    from odg.config import config_hash
    from odg.factory import build_parts

    base = _cfg("method=odg_full", "env=randobs")
    assert base.sensors == {"_target_": "odg.sensors.Sensors"}
    assert config_hash(base) == config_hash(_cfg("method=odg_full", "env=randobs", "sensors=ideal"))
    from omegaconf import open_dict

    no_group = base.copy()
    with open_dict(no_group):
        del no_group["sensors"]
    assert config_hash(base) == config_hash(no_group)  # the hash records made before the group carry
    real = build_parts(_cfg("method=odg_full", "env=randobs", "sensors=realistic")).sensors
    assert real.onboard is not None and real.overhead is not None and real.calibration and real.actuation
    assert real.onboard.disparity_std_px == pytest.approx(0.043)
    double = build_parts(_cfg("method=odg_full", "env=randobs", "sensors=realistic", "sensors.scale=2")).sensors
    assert double.onboard.disparity_std_px == pytest.approx(0.086) and double.actuation.latency_periods == 1.0
    zero = build_parts(_cfg("method=odg_full", "env=randobs", "sensors=realistic", "sensors.scale=0")).sensors
    assert zero.ideal and zero.episode(3).record() == {}
    for factor in ("onboard", "overhead", "calibration", "actuation"):
        s = build_parts(_cfg("env=randobs", f"sensors={factor}")).sensors
        assert [k for k in ("onboard", "overhead", "calibration", "actuation") if getattr(s, k) is not None] == [factor]
    with pytest.raises(OdgError, match="sensors.onboard"):
        Sensors(onboard={"no_such_level": 1})


def test_one_factors_draws_do_not_depend_on_another():
    z = np.full((60, 80), 2.0, dtype=np.float32)
    noise = StereoDepthNoise(disparity_std_px=0.05)
    from odg.sim.world import DepthFrame, OnboardFrame

    intr = PinholeIntrinsics.from_hfov(80, 60, 70.0)
    frame = OnboardFrame(np.zeros((60, 80, 3), np.uint8), DepthFrame(z, intr, FloorCalibration(np.eye(3) @ np.diag([1.0, -1.0, -1.0]) @ np.diag([1.0, -1.0, -1.0]), 0.25)))
    a = Sensors(onboard=noise).episode(7).onboard_frame(frame).depth.depth
    b = Sensors(onboard=noise, actuation=ActuationError(0.5, 0.05, 0.05)).episode(7).onboard_frame(frame).depth.depth
    c = Sensors(onboard=noise).episode(8).onboard_frame(frame).depth.depth
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_scale_zero_episode_is_the_ideal_episode(tiny_conf_dir, tiny_checkpoint, tmp_path):
    import run as run_module

    common = [f"hydra.searchpath=[file://{tiny_conf_dir}]", "env=tiny", f"policy.checkpoint={tiny_checkpoint}",
              "episode.time_budget_s=1.0", "method=odg_full"]
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        ideal = run_module.run(compose("config", overrides=common), tmp_path / "ideal")
        zero = run_module.run(compose("config", overrides=common + ["sensors=realistic", "sensors.scale=0"]), tmp_path / "zero")
        real = run_module.run(compose("config", overrides=common + ["sensors=realistic"]), tmp_path / "real")
    assert "sensors" not in ideal and "sensors" not in zero
    assert zero["trajectory"] == ideal["trajectory"] and zero["odometry"] == ideal["odometry"]
    assert real["trajectory"] != ideal["trajectory"]
    s = real["sensors"]
    assert set(s["levels"]) == {"onboard", "overhead", "calibration", "actuation"}
    assert s["overhead"][0]["misregistration"]["planar_mean_m"] > 0 and 0 < s["onboard_invalid_frac"]["mean"] < 1
    assert s["speed_factor"]["v_std"] > 0


def test_a_sensed_map_without_a_path_is_a_recorded_failure(tiny_conf_dir, tiny_checkpoint, tmp_path):
    import run as run_module

    common = [f"hydra.searchpath=[file://{tiny_conf_dir}]", "env=tiny", f"policy.checkpoint={tiny_checkpoint}",
              "episode.time_budget_s=1.0", "method=odg_full", "sensors=overhead", "sensors.scale=4"]
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        rec = run_module.run(compose("config", overrides=common), tmp_path / "noisy")
    assert rec["failure"]["stage"] == "map" and "path" in rec["failure"]["error"]
    assert rec["steps"] == 0 and not rec["success"] and rec["planned_path"] == []
    assert rec["closeness_m"] == pytest.approx(2.0) and rec["sensors"]["overhead"][0]["invalid_frac"] >= 0


def test_the_cameras_median_filter_removes_isolated_false_returns():
    z = np.full((120, 160), 3.0, dtype=np.float32)
    raw = StereoDepthNoise(speckle=0.01, min_range_m=0.2)
    a, _ = stereo_depth(z, 114.3, raw, np.random.default_rng(4))
    b, _ = stereo_depth(z, 114.3, StereoDepthNoise(speckle=0.01, min_range_m=0.2, median_px=5), np.random.default_rng(4))
    assert (a < 2.9).mean() > 0.005 and (b < 2.9).sum() == 0
    with pytest.raises(OdgError, match="median_px"):
        StereoDepthNoise(median_px=7)


def test_an_unplanned_episode_saves_the_sensed_map(tiny_conf_dir, tiny_checkpoint, tmp_path):
    import run as run_module
    from odg.mapping.grid import OCCUPIED, OccupancyGrid

    common = [f"hydra.searchpath=[file://{tiny_conf_dir}]", "env=tiny", f"policy.checkpoint={tiny_checkpoint}",
              "episode.time_budget_s=1.0", "method=odg_full", "plot=false"]
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        run_module.run(compose("config", overrides=common), tmp_path / "ideal")
        run_module.run(compose("config", overrides=common + ["sensors=overhead", "sensors.scale=4"]), tmp_path / "noisy")
    ideal, noisy = (OccupancyGrid.load_npz(tmp_path / d / "map.npz") for d in ("ideal", "noisy"))
    assert (noisy.grid == OCCUPIED).sum() > (ideal.grid == OCCUPIED).sum()


def test_sensor_error_changes_the_robots_map_and_plan_not_the_world():
    """The post-map obstacles sit on the routes planned on the ideal map whatever the sensors:
    erring sensors change what the robot perceives and the plan it follows, never its scene."""
    from odg.factory import build_parts

    scenes = {}
    for name, extra in (("ideal", ()), ("real", ("sensors=realistic",))):
        scenes[name] = build_parts(_cfg("method=odg_full", "env=randobs", *extra)).scene(1, episode_seed=0)
        scenes[name].world.close()
    ideal, real = scenes["ideal"], scenes["real"]
    assert len(ideal.post_map) == len(real.post_map) > 0
    for a, b in zip(ideal.post_map, real.post_map):
        assert np.array_equal(a.footprint(), b.footprint())
    assert all(np.array_equal(a, b) for a, b in zip(ideal.planned, real.planned))
    assert not np.array_equal(ideal.grid.grid, real.grid.grid)  # the robot's map is the sensed one
    assert ideal.shortest_path_m == real.shortest_path_m


def test_a_noise_cell_under_the_robot_at_the_start_does_not_void_the_episode():
    """randobs seed 7's draws put a sensed cell 0.09 m from path 2's start, inside the robot's
    margin: the sensed plan clears exactly that footprint (the true scene shows the start free)
    and the episode runs instead of failing at the map stage."""
    from odg.factory import build_parts
    from odg.planning.global_planner import footprint_cleared

    cfg = _cfg("method=odg_full", "env=randobs", "sensors=realistic", "seed=7")
    scene = build_parts(cfg).scene(2, episode_seed=7)
    scene.world.close()
    start = scene.layout.path(2).start[:2]
    radius = cfg.robot.radius
    assert footprint_cleared(scene.grid, start, radius) is not scene.grid  # the map itself keeps the cell
    assert np.allclose(scene.segmentation.points[0], start)
