"""Replanning on onboard obstacle evidence (beyond the paper): BEV -> world cells, stall and
no-heading triggers, a detour around a newly marked obstacle, the no-op replanner, one episode."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from conftest import ROOT
from odg.config import config_hash
from odg.factory import build_parts
from odg.errors import OdgError
from odg.mapping.bev import FREE as BEV_FREE
from odg.mapping.bev import OBSTACLE, BEVGrid, inflation_kernel
from odg.mapping.bev_to_grid import bev_obstacle_cells
from odg.mapping.grid import FREE, OCCUPIED, OccupancyGrid
from odg.planning.global_planner import plan_path
from odg.planning.replan import NoReplanner, OnboardReplanner
from odg.planning.segment import segment_path

RES = 0.05
R = 0.17  # the robot radius (conf/robot/turtlebot4.yaml)


def free_room(w=4.0, h=2.4) -> OccupancyGrid:
    g = np.full((int(round(h / RES)), int(round(w / RES))), FREE, np.int8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = OCCUPIED
    return OccupancyGrid(g, (0.0, 0.0), RES)


def bev_with(cells_xy=(), inflate_m=0.0, extent=(3.0, 1.5, 0.5)) -> BEVGrid:
    """A BEV (body frame) FREE everywhere but OBSTACLE at the cells holding ``cells_xy``,
    dilated by ``inflate_m`` as traversability_bev does."""
    fwd, half, back = extent
    rows, cols = int(round(2 * half / RES)), int(round((fwd + back) / RES))
    origin = (-back, -half)
    obst = np.zeros((rows, cols), np.uint8)
    for x, y in cells_xy:
        obst[int(math.floor((y - origin[1]) / RES)), int(math.floor((x - origin[0]) / RES))] = 1
    if inflate_m > 0:
        obst = cv2.dilate(obst, inflation_kernel(inflate_m, RES))
    states = np.full((rows, cols), BEV_FREE, np.int8)
    states[obst.astype(bool)] = OBSTACLE
    return BEVGrid(states, RES, origin)


def straight(grid, a=(0.5, 1.2), b=(3.5, 1.2)):
    return segment_path(plan_path(grid, a, b, robot_radius=R).points)


# ------------------------------------------------------------------ BEV -> world cells
def test_obstacle_cell_lands_at_its_world_cell():
    grid = OccupancyGrid(np.zeros((120, 100), np.int8), (0.0, 0.0), RES)
    bev = bev_with([(1.01, 0.51)])  # body cell [1.0, 1.05) x [0.5, 0.55), centre (1.025, 0.525)
    rows, cols = bev_obstacle_cells(bev, (2.0, 3.0, math.pi / 2), grid)
    # yaw 90 deg: body x -> world +y, body y -> world -x: centre at (2 - 0.525, 3 + 1.025)
    assert list(zip(rows.tolist(), cols.tolist())) == [(80, 29)]
    assert grid.cell_to_world(rows, cols)[0] == pytest.approx([1.475, 4.025])


def test_deflation_undoes_the_bev_inflation_and_range_and_bounds_drop_cells():
    grid = OccupancyGrid(np.zeros((100, 100), np.int8), (0.0, 0.0), RES)
    pts = [(1.01, 0.01), (2.81, -0.49)]
    bev = bev_with(pts, inflate_m=0.22)
    assert (bev.states == OBSTACLE).sum() > 100  # inflated discs
    rows, cols = bev_obstacle_cells(bev, (1.0, 1.0, 0.0), grid, deflate_m=0.22)
    got = set(zip(rows.tolist(), cols.tolist()))
    assert got == {(20, 40), (10, 76)}  # (2.01, 1.01) and (3.81, 0.51): the points themselves
    rows, _ = bev_obstacle_cells(bev, (1.0, 1.0, 0.0), grid, deflate_m=0.22, max_range_m=2.0)
    assert rows.tolist() == [20]  # the far point (2.9 m away) is dropped
    rows, cols = bev_obstacle_cells(bev, (3.0, 1.0, 0.0), grid, deflate_m=0.22)
    assert (rows.tolist(), cols.tolist()) == ([20], [80])  # (5.81, 0.51) is off the 5 x 5 m grid


def test_rotated_bev_block_leaves_no_hole():
    grid = OccupancyGrid(np.zeros((100, 100), np.int8), (0.0, 0.0), RES)
    block = [(x, y) for x in np.arange(1.0, 1.5, RES) + 0.01 for y in np.arange(-0.25, 0.25, RES) + 0.01]
    rows, cols = bev_obstacle_cells(bev_with(block), (2.5, 2.5, math.radians(37)), grid)
    mask = np.zeros(grid.shape, bool)
    mask[rows, cols] = True
    filled = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8)).astype(bool)
    assert (filled & ~mask).sum() == 0  # nothing inside the rotated block stays unmarked
    assert 0.25 * 0.9 <= mask.sum() * RES**2 <= 0.25 * 1.4  # about its 0.5 x 0.5 m area


# ------------------------------------------------------------------ triggers
def _replanner(grid, seg, calls, **kw) -> OnboardReplanner:
    def planner(g, start, goal, **k):
        calls.append((np.asarray(start).copy(), k))
        return plan_path(g, start, goal, robot_radius=R, **k)

    rp = OnboardReplanner(**{"robot_radius": R, **kw})
    rp.reset(grid, seg, seg.points[-1], planner, segment_path)
    return rp


def test_stall_triggers_after_stall_s_and_not_before():
    grid = free_room()
    seg = straight(grid)
    calls = []
    rp = _replanner(grid, seg, calls, stall_s=3.0, min_progress_m=0.3, cooldown_s=2.0)
    pose = np.array([0.5, 1.2, 0.0])
    for k in range(12):  # 0 .. 2.75 s standing still
        assert rp.observe(pose, None, False, k * 0.25) is None
    assert not calls
    new = rp.observe(pose, None, False, 3.0)
    assert new is not None and len(calls) == 1 and rp.events[0].reason == "stall" and rp.events[0].ok
    assert rp.events[0].start_xy == pytest.approx((0.5, 1.2))
    # the clock restarts on the new path: no second attempt before another stall_s
    for k in range(1, 12):
        assert rp.observe(pose, None, False, 3.0 + k * 0.25) is None
    assert rp.observe(pose, None, False, 6.0) is not None and len(calls) == 2


def test_progress_keeps_the_stall_clock_at_bay():
    grid = free_room()
    seg = straight(grid)
    calls = []
    rp = _replanner(grid, seg, calls, stall_s=3.0, min_progress_m=0.3)
    for k in range(40):  # 0.15 m/s: 0.45 m per 3 s
        rp.observe(np.array([0.5 + 0.15 * k * 0.25, 1.2, 0.0]), None, False, k * 0.25)
    assert not calls
    slow = _replanner(grid, seg, calls, stall_s=3.0, min_progress_m=0.3)
    for k in range(14):  # 0.05 m/s: 0.15 m in 3 s
        slow.observe(np.array([0.5 + 0.05 * k * 0.25, 1.2, 0.0]), None, False, k * 0.25)
    assert len(calls) == 1 and slow.events[0].t_s == pytest.approx(3.0)


def test_no_heading_triggers_after_no_heading_s_of_consecutive_fallbacks():
    grid = free_room()
    seg = straight(grid)
    calls = []
    rp = _replanner(grid, seg, calls, stall_s=100.0, no_heading_s=1.0, cooldown_s=5.0)
    pose = np.array([0.5, 1.2, 0.0])
    seq = [True, True, True, False] + [True] * 4  # interrupted: the clock restarts at t = 1.0
    for k, fb in enumerate(seq):
        assert rp.observe(pose, None, fb, k * 0.25) is None
    assert rp.observe(pose, None, True, 2.0) is not None
    assert rp.events[-1].reason == "no_heading"
    for k in range(1, 20):  # cooldown 5 s: fallbacks keep coming but no attempt before t = 7
        assert rp.observe(pose, None, True, 2.0 + k * 0.25) is None
    assert rp.observe(pose, None, True, 7.0) is not None and len(calls) == 2


# ------------------------------------------------------------------ the replanned path
def test_replanning_goes_around_a_newly_marked_obstacle():
    grid = free_room()
    seg = straight(grid)
    assert np.abs(seg.points[:, 1] - 1.2).max() < 1e-6  # the old plan runs straight through
    calls = []
    rp = _replanner(grid, seg, calls, stall_s=1.0, robot_radius=R, bev_margin=0.05)
    wall = [(0.9 + dx, dy) for dx in (0.01, 0.06) for dy in np.arange(-0.6, 0.6, RES) + 0.01]
    bev = bev_with(wall, inflate_m=0.22)  # a 1.2 m wide board 0.9 m ahead, as the BEV shows it
    pose = np.array([1.0, 1.2, 0.0])
    new = None
    for k in range(5):
        new = rp.observe(pose, bev, False, k * 0.25) or new
    assert new is not None and rp.events[-1].ok and rp.events[-1].marked_cells > 40
    assert new.points[0] == pytest.approx(pose[:2]) and new.points[-1] == pytest.approx([3.5, 1.2])
    marked = rp.updated_grid()
    assert ((marked.grid == OCCUPIED) & (grid.grid == FREE)).sum() > 40
    board = np.nonzero((marked.grid == OCCUPIED) & (grid.grid == FREE))
    board_xy = marked.cell_to_world(*board)
    assert board_xy[:, 0].min() >= 1.85 and board_xy[:, 0].max() <= 2.05  # the board at x = 1.9 .. 2.0
    d = np.min(np.hypot(*(new.points[:, None, :] - board_xy[None]).transpose(2, 0, 1)), axis=1)
    assert d.min() >= R  # clear of the board by the robot radius
    assert np.abs(new.points[:, 1] - 1.2).max() > 0.6  # it goes around the board's end
    assert len(rp.onboard_obstacles_xy()) == ((rp._marks) & (grid.grid != OCCUPIED)).sum()


def test_unreachable_goal_keeps_the_old_path_and_retries_after_cooldown():
    grid = free_room()
    seg = straight(grid)
    calls = []
    rp = _replanner(grid, seg, calls, stall_s=1.0, cooldown_s=2.0)
    full = [(0.9 + dx, dy) for dx in (0.01, 0.06) for dy in np.arange(-1.5, 1.5, RES) + 0.01]
    bev = bev_with(full, inflate_m=0.22)  # a board across the whole room
    pose = np.array([1.0, 1.2, 0.0])
    out = [rp.observe(pose, bev, False, k * 0.25) for k in range(17)]  # 0 .. 4 s
    assert all(o is None for o in out)
    assert [e.t_s for e in rp.events] == [1.0, 3.0] and not any(e.ok for e in rp.events)
    assert "unreachable" in rp.events[0].error


def test_start_inside_a_marked_margin_is_cleared_for_the_retry():
    grid = free_room()
    seg = straight(grid)
    calls = []
    rp = _replanner(grid, seg, calls, stall_s=0.5, clear_start_m=0.3)
    bev = bev_with([(0.21, dy) for dy in np.arange(-0.3, 0.3, RES) + 0.01], inflate_m=0.22)  # 0.2 m ahead
    pose = np.array([1.0, 1.2, 0.0])
    new = None
    for k in range(3):
        new = rp.observe(pose, bev, False, k * 0.25) or new
    assert new is not None
    assert calls[-1][1] == {"clear_start_radius": 0.3} and "clear_start_radius" not in calls[0][1]


def _two_gaps() -> OccupancyGrid:
    """A 4 x 2.4 m room cut at x = 1.95..2.05 by a wall with two gaps: 0.55 m below, 0.45 m above."""
    grid = free_room()
    g = grid.grid.copy()
    g[int(0.6 / RES):int(1.9 / RES), int(1.95 / RES):int(2.05 / RES)] = OCCUPIED
    return OccupancyGrid(g, grid.origin_xy, RES)


@pytest.mark.parametrize("repeat_block_m", [None, 0.5])
def test_a_stall_repeated_at_one_place_closes_that_passage(repeat_block_m):
    grid = _two_gaps()
    seg = straight(grid)
    assert seg.points[:, 1].min() < 0.6  # the plan takes the wider gap, below
    calls = []
    rp = _replanner(grid, seg, calls, stall_s=1.0, cooldown_s=0.0, repeat_block_m=repeat_block_m)
    pose = np.array([1.5, 0.5, 0.0])  # stuck before the lower gap (the BEV refuses it, say)
    new = [rp.observe(pose, None, False, k * 0.25) for k in range(9)]  # stalls at 1 s and 2 s
    plans = [n for n in new if n is not None]
    assert len(plans) == 2 and [e.reason for e in rp.events] == ["stall", "stall"]
    assert plans[0].points[:, 1].min() < 0.6  # the first replan goes back through the same gap
    if repeat_block_m is None:
        assert plans[1].points[:, 1].max() < 1.9 and "blocked_cells" not in rp.events[1].to_dict()
    else:
        assert plans[1].points[:, 1].max() > 1.9  # the passage that failed twice is closed: above
        assert rp.events[0].blocked_cells == 0 and rp.events[1].to_dict()["blocked_cells"] > 0
        assert rp.onboard_obstacles_xy().shape == (0, 2)  # a closed passage is no seen obstacle


def _box(cx, cy, pose, half=0.05):
    """BEV obstacle points of a small box centred at world (cx, cy), seen from ``pose`` (yaw 0)."""
    return [(cx - pose[0] + dx, cy - pose[1] + dy) for dx in np.arange(-half, half, RES) + 0.01
            for dy in np.arange(-half, half, RES) + 0.01]


def test_a_route_blocked_ahead_triggers_a_replan_before_any_stall():
    grid = free_room()
    seg = straight(grid)
    pose = np.array([1.0, 1.2, 0.0])
    bev = bev_with(_box(2.5, 1.2, pose), inflate_m=0.22)  # a 0.1 m box on the route, 1.5 m ahead
    calls = []
    rp = _replanner(grid, seg, calls, stall_s=6.0, blocked_ahead_m=2.0)
    new = rp.observe(pose, bev, False, 0.0)
    assert new is not None and [e.reason for e in rp.events] == ["blocked"] and rp.events[0].ok
    box_xy = rp.onboard_obstacles_xy()
    d = np.hypot(*(new.points[:, None, :] - box_xy[None]).transpose(2, 0, 1)).min()
    assert d >= R  # the new route keeps the planner's clearance: it is not blocked itself
    assert not rp.route_blocked()
    off = _replanner(grid, seg, [], stall_s=6.0)  # off (the default): only the stall replans
    assert all(off.observe(pose, bev, False, k * 0.25) is None for k in range(24))
    assert off.observe(pose, bev, False, 6.0) is not None and off.events[0].reason == "stall"


def test_blocked_looks_only_blocked_ahead_m_along_the_route_and_within_the_robot_radius():
    grid = free_room()
    seg = straight(grid)
    pose = np.array([1.0, 1.2, 0.0])
    near = _replanner(grid, seg, [], stall_s=6.0, blocked_ahead_m=1.0, mark_radius_m=0.0)
    # the route is looked at from 0.8 to 1.8 m of its 3 m (x = 1.3 .. 2.3); the box (x = 2.45 ..
    # 2.55) is 0.175 m clear of the last route cell (centres 0.2 m apart), beyond the robot radius
    assert near.observe(pose, bev_with(_box(2.5, 1.2, pose), inflate_m=0.22), False, 0.0) is None
    moved = np.array([1.5, 1.2, 0.0])  # 0.5 m on, the box is inside the lookahead
    assert near.observe(moved, bev_with(_box(2.5, 1.2, moved), inflate_m=0.22), False, 0.25) is not None
    beside = _replanner(grid, seg, [], stall_s=6.0, blocked_ahead_m=3.0, mark_radius_m=0.0)
    bev = bev_with(_box(2.5, 1.2 + 0.3, pose), inflate_m=0.22)  # its edge 0.25 m beside the route
    assert all(beside.observe(pose, bev, False, k * 0.25) is None for k in range(8))
    assert not beside.route_blocked()


def test_odg_people_ahead_is_odg_people_with_the_blocked_trigger():
    from omegaconf import OmegaConf

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        ahead, people = (compose("config", overrides=[f"method={m}"]) for m in ("odg_people_ahead", "odg_people"))
    a, b = (OmegaConf.to_container(c, resolve=False) for c in (ahead, people))
    assert a["replanner"].pop("blocked_ahead_m") == 2.0 and "blocked_ahead_m" not in b["replanner"]  # chosen on val
    assert a["method"].pop("name") == "odg_people_ahead" and b["method"].pop("name") == "odg_people"
    assert a == b
    assert build_parts(ahead).replanner.blocked_ahead_m == 2.0 and build_parts(people).replanner.blocked_ahead_m is None


def test_bad_parameters_are_one_line():
    with pytest.raises(OdgError, match="replanner.repeat_block_m"):
        OnboardReplanner(repeat_block_m=0.0, robot_radius=R)
    with pytest.raises(OdgError, match="replanner.stall_s"):
        OnboardReplanner(stall_s=0, robot_radius=R)
    with pytest.raises(OdgError, match="replanner.blocked_ahead_m"):
        OnboardReplanner(blocked_ahead_m=0.0, robot_radius=R)
    with pytest.raises(OdgError, match="replanner.max_range_m"):
        OnboardReplanner(max_range_m=-1.0, robot_radius=R)


def test_no_replanner_never_replans():
    grid = free_room()
    seg = straight(grid)
    rp = NoReplanner()
    rp.reset(grid, seg, seg.points[-1], plan_path, segment_path)
    bev = bev_with([(0.9, 0.0)], inflate_m=0.22)
    assert not rp.needs_bev
    assert all(rp.observe(np.array([0.5, 1.2, 0.0]), bev, True, k * 0.25) is None for k in range(400))
    assert rp.events == [] and rp.onboard_obstacles_xy().shape == (0, 2)


# ------------------------------------------------------------------ config and a real episode
def _cfg(*overrides, searchpath=None):
    extra = [f"hydra.searchpath=[file://{searchpath}]"] if searchpath else []
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose("config", overrides=[*extra, *overrides])


def test_odg_replan_is_odg_full_plus_the_onboard_replanner():
    full, rep = _cfg("method=odg_full"), _cfg("method=odg_replan")
    assert rep.method.name == "odg_replan"
    assert rep.guidance == full.guidance and rep.selector == full.selector
    assert full.replanner._target_ == "odg.planning.replan.NoReplanner"
    parts = build_parts(rep)
    assert isinstance(parts.replanner, OnboardReplanner)
    assert parts.replanner.deflate_m == pytest.approx(rep.robot.radius + rep.mapper.bev.margin)
    assert isinstance(build_parts(full).replanner, NoReplanner)


def test_the_no_op_replanner_leaves_the_config_hash_alone():
    cfg = _cfg("method=odg_full")
    h = config_hash(cfg)
    from omegaconf import open_dict

    with open_dict(cfg):
        del cfg["replanner"]
    assert config_hash(cfg) == h  # records made before the group existed stay valid
    assert config_hash(_cfg("method=odg_full", "replanner=onboard")) != h


def test_short_odg_replan_episode(tiny_conf_dir, tiny_checkpoint, tmp_path):
    import run as run_module

    # stall_s 0.5 s with 0.3 m of progress asks for 0.6 m/s > max_v: every 0.5 s is a stall
    cfg = _cfg("env=tiny", f"policy.checkpoint={tiny_checkpoint}", "method=odg_replan", "episode.time_budget_s=2.0",
               "replanner.stall_s=0.5", "replanner.cooldown_s=0.5", searchpath=tiny_conf_dir)
    rec = run_module.run(cfg, tmp_path)
    assert rec["method"] == "odg_replan" and rec["steps"] == 8
    ev = rec["replan_events"]
    assert [e["t_s"] for e in ev] == pytest.approx([0.5, 1.0, 1.5])
    assert rec["replans"] == sum(e["ok"] for e in ev) >= 1
    ok = next(e for e in ev if e["ok"])
    assert ok["planned_path"][-1] == pytest.approx(rec["goal"])
    assert rec["stage_ms"]["replan"] >= 0 and (tmp_path / "trajectory.png").stat().st_size > 1000
