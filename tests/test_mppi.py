"""method=mppi: the MPPI local planner's model, cost and costmap, and one real episode."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from odg.config import CONF_DIR, config_hash
from odg.control.mppi import MPPIPlanner
from odg.mapping.bev import FREE, OBSTACLE, UNKNOWN, BEVGrid
from odg.mapping.bev_costmap import bev_costmap, goal_on_grid

RES, ORIGIN, SHAPE = 0.05, (-0.5, -3.0), (120, 70)  # the default BEV: 3 m ahead, 0.5 m back, +-3 m
BLOCK = (0.8, 1.4, -0.4, 0.4)  # world box (xmin, xmax, ymin, ymax) on the straight line to (3, 0)
INFLATE = 0.22  # robot radius + BEV margin


def _bev(pose=(0.0, 0.0, 0.0), block=None, fill=FREE) -> BEVGrid:
    """A body-frame BEV at ``pose`` of a world with one (inflated) box."""
    states = np.full(SHAPE, fill, np.int8)
    if block is not None:
        X, Y = BEVGrid(states, RES, ORIGIN).cell_centres()
        c, s = math.cos(pose[2]), math.sin(pose[2])
        wx, wy = pose[0] + c * X - s * Y, pose[1] + s * X + c * Y
        x0, x1, y0, y1 = block
        states[(wx > x0 - INFLATE) & (wx < x1 + INFLATE) & (wy > y0 - INFLATE) & (wy < y1 + INFLATE)] = OBSTACLE
    return BEVGrid(states, RES, ORIGIN)


def _drive(planner, goal, steps, block=None, dt=0.25):
    """Closed loop on the planner's own unicycle model; returns the poses (steps + 1, 3)."""
    pose = np.zeros(3)
    out = [pose.copy()]
    for _ in range(steps):
        lp = planner.plan(pose, goal, None, _bev(pose, block), dt)
        mid = pose[2] + 0.5 * lp.w * dt
        pose = pose + np.array([lp.v * dt * math.cos(mid), lp.v * dt * math.sin(mid), lp.w * dt])
        out.append(pose.copy())
    return np.array(out)


def _in_block(xy, block, pad=0.0):
    x0, x1, y0, y1 = block
    return (xy[..., 0] > x0 - pad) & (xy[..., 0] < x1 + pad) & (xy[..., 1] > y0 - pad) & (xy[..., 1] < y1 + pad)


def test_empty_bev_drives_straight_at_the_waypoint():
    p = MPPIPlanner()
    p.reset(0)
    poses = _drive(p, np.array([3.0, 0.0]), 16)
    assert poses[-1, 0] > 1.0  # 16 steps = 4 s: > 0.25 m/s on average (max_v 0.31)
    assert np.abs(poses[:, 1]).max() < 0.1 and np.abs(poses[:, 2]).max() < 0.2


def test_waypoint_behind_turns_toward_it_first():
    p = MPPIPlanner()
    p.reset(0)
    goal = np.array([-2.0, 0.3])  # behind-left: the short way round is left
    poses = _drive(p, goal, 10)
    assert (poses[1:4, 2] > 0).all()  # turns left from the first cycles on
    err = math.atan2(goal[1] - poses[-1, 1], goal[0] - poses[-1, 0]) - poses[-1, 2]
    assert abs(math.remainder(err, 2 * math.pi)) < math.radians(30)  # faces it after 2.5 s
    assert np.hypot(*poses[-1, :2]) < 0.6  # turned nearly on the spot (a 0.31 m/s arc would go 0.78 m)


def test_obstacle_on_the_line_is_driven_around_not_into():
    block = BLOCK
    p = MPPIPlanner()
    p.reset(0)
    lp = p.plan(np.zeros(3), np.array([3.0, 0.0]), None, _bev(block=block), 0.25)
    best = lp.rollouts_xy[0]  # the lowest-cost rollout of the first cycle
    assert not _in_block(best, block, INFLATE).any()  # avoids the inflated box
    assert np.abs(best[:, 1]).max() > 0.3 and best[-1, 0] > 0.5  # ... by going round it, not by stopping short
    poses = _drive(p, np.array([3.0, 0.0]), 40, block)
    assert not _in_block(poses[:, :2], block, 0.17).any()  # the robot body never enters the box
    assert poses[-1, 0] > block[1] + 0.3  # and it got past it


def test_commands_stay_within_the_robot_limits():
    p = MPPIPlanner(max_v=0.31, max_w=1.9)
    rng = np.random.default_rng(1)
    for k in range(12):
        p.reset(k)
        states = rng.choice([FREE, OBSTACLE, UNKNOWN], size=SHAPE, p=[0.6, 0.2, 0.2]).astype(np.int8)
        goal = rng.uniform(-3, 3, size=2)
        lp = p.plan(np.array([0.0, 0.0, rng.uniform(-3, 3)]), goal, None, BEVGrid(states, RES, ORIGIN), 0.25)
        assert 0.0 <= lp.v <= 0.31 and -1.9 <= lp.w <= 1.9
        assert lp.positions_m.shape == (1 + p.log_rollouts, p.horizon, 2) and np.isfinite(lp.positions_m).all()
    lp = p.plan(np.zeros(3), np.array([2.0, 0.0]), None, None, 0.25)  # no BEV: straight-line distance
    assert 0.0 <= lp.v <= 0.31


def test_deterministic_for_a_seed_and_leaves_the_global_rng_alone():
    def run(seed):
        p = MPPIPlanner()
        p.reset(seed)
        return [(lp.v, lp.w) for lp in (p.plan(np.zeros(3), np.array([2.0, 1.0]), None, _bev(block=BLOCK), 0.25)
                                         for _ in range(3))]

    torch.manual_seed(123)
    before = torch.get_rng_state()
    a, b, c = run(7), run(7), run(8)
    assert torch.equal(torch.get_rng_state(), before)
    assert a == b and a != c


def test_costmap_distance_goes_round_obstacles_and_clips_far_goals():
    assert np.allclose(goal_on_grid([6.0, 0.0], (-0.5, 3.0, -3.0, 3.0), 0.025), [2.975, 0.0])
    assert np.allclose(goal_on_grid([1.0, 1.0], (-0.5, 3.0, -3.0, 3.0), 0.025), [1.0, 1.0])
    wall = np.full(SHAPE, FREE, np.int8)
    wall[20:100, 30:34] = OBSTACLE  # a wall at x in [1.0, 1.2], y in [-2, 2]
    cm = bev_costmap(BEVGrid(wall, RES, ORIGIN), [2.0, 0.0])
    r, c = cm.index(np.array([0.0, 0.0]))
    assert cm.goal_dist[r, c] > 3.5  # round the wall's end (~2 m aside), not the 2 m straight line
    assert cm.cell_cost[cm.index(np.array([1.1, 0.0]))] == pytest.approx(100.0)  # w_collision
    r, c = cm.index(np.array([9.0, 9.0]))  # off the grid: clamped onto the unknown ring
    assert cm.cell_cost[r, c] == pytest.approx(0.05)
    far = bev_costmap(BEVGrid(np.full(SHAPE, FREE, np.int8), RES, ORIGIN), [7.0, 0.0])
    assert far.goal_dist[far.index(np.array([0.0, 0.0]))] == pytest.approx(7.0, abs=0.1)


def _cfg(*overrides):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(config_name="config", overrides=list(overrides))


def test_method_builds_the_planner_and_other_methods_keep_their_hash():
    from odg.factory import build_parts

    cfg = _cfg("method=mppi")
    assert cfg.local_planner._target_ == "odg.control.mppi.MPPIPlanner" and not cfg.guidance.get("weight")
    parts = build_parts(cfg)
    assert isinstance(parts.local_planner, MPPIPlanner) and parts.local_planner.max_v == cfg.robot.max_v
    full = _cfg("method=odg_full")
    assert build_parts(full).local_planner is None
    node = OmegaConf.to_container(full)
    del node["local_planner"]  # a record made before the group existed
    assert config_hash(OmegaConf.create(node)) == config_hash(full)


def test_real_episode_on_noobs_makes_progress_without_the_policy():
    from odg.eval.episode import run_episode
    from odg.factory import build_method, build_parts

    cfg = _cfg("method=mppi", "env=noobs", "path=1", "episode.time_budget_s=4")
    parts = build_parts(cfg)
    assert not parts.needs_policy
    scene = parts.scene(1)
    try:
        res = run_episode(scene, build_method(cfg, parts), parts.settings, seed=0)
    finally:
        scene.world.close()
    d0 = np.hypot(*(scene.start[:2] - scene.goal))
    d1 = np.hypot(*(res.trajectory[-1, :2] - scene.goal))
    assert res.steps == 16 and d0 - d1 > 0.8  # 4 s at <= 0.31 m/s: at most 1.24 m
    assert res.metrics.collisions == 0
    cmd = np.array(res.log["cmd"])
    assert (cmd[:, 0] >= 0).all() and (cmd[:, 0] <= cfg.robot.max_v + 1e-9).all()
    assert (np.abs(cmd[:, 1]) <= cfg.robot.max_w + 1e-9).all()
    assert "local_plan" in res.stage_ms and "sample" not in res.stage_ms
    assert res.stage_ms["cycle"] >= res.stage_ms["local_plan"]
    assert np.array(res.log["rollouts"]).shape == (16, 3, 12, 2)
