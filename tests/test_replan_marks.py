"""How the replanner writes onboard obstacles into M (``replanner.marks``, odg/planning/replan.py):
``closing`` (odg_replan, odg_plus, odg_plus_geo) marks the remembered, inflated BEV deflated, and
over many frames grows a seen face toward the robot; ``seen`` (odg_safe) marks each frame's own
points at their cells and clears marks where the floor is seen again (docs/safety.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from odg.errors import OdgError
from odg.mapping.bev import OBSTACLE, BEVGrid, three_state
from odg.mapping.bev_to_grid import bev_seen_cells
from odg.mapping.grid import FREE, OCCUPIED, OccupancyGrid
from odg.mapping.obstacle_memory import ObstacleMemory
from odg.planning.global_planner import plan_path
from odg.planning.replan import OnboardReplanner
from odg.planning.segment import segment_path

RES = 0.05
R = 0.17  # conf/robot/turtlebot4.yaml
MARGIN = 0.05  # conf/mapper: bev.margin


def _grid(w=6.0, h=4.0) -> OccupancyGrid:
    return OccupancyGrid(np.full((int(round(h / RES)), int(round(w / RES))), FREE, np.int8), (0.0, 0.0), RES)


def _frame(pose, face_x: float, y_span=(1.0, 3.0), extent=(3.0, 3.0, 3.0)) -> BEVGrid:
    """The per-frame BEV (as odg.mapping.bev.traversability_bev builds it) of a robot at ``pose``
    facing a wall face at world x = ``face_x`` over ``y_span``: obstacle points on the face, floor
    seen up to it, nothing behind it."""
    fwd, half, back = extent
    rows, cols = int(round(2 * half / RES)), int(round((fwd + back) / RES))
    origin = (-back, -half)
    bx = origin[0] + (np.arange(cols) + 0.5) * RES
    by = origin[1] + (np.arange(rows) + 0.5) * RES
    BX, BY = np.meshgrid(bx, by)
    x, y, yaw = pose
    wx = x + math.cos(yaw) * BX - math.sin(yaw) * BY
    wy = y + math.sin(yaw) * BX + math.cos(yaw) * BY
    ahead = (BX > 0.3) & (np.hypot(BX, BY) < fwd) & (np.abs(np.arctan2(BY, BX)) < math.radians(35))
    in_span = (wy >= y_span[0]) & (wy <= y_span[1])
    obstacle = ahead & in_span & (np.abs(wx - face_x) < RES / 2)
    floor = ahead & (wx < face_x - RES / 2)
    return BEVGrid(three_state(floor, obstacle, R + MARGIN, RES), RES, origin, floor=floor, obstacle_raw=obstacle)


def _approach(face_x=4.0, n=40, seed=0):
    """Poses of a robot driving toward the face and weaving a little (odometry is exact)."""
    rng = np.random.default_rng(seed)
    xs = np.linspace(1.0, face_x - 0.8, n)
    return [(float(x), 2.0 + 0.15 * math.sin(k / 3.0), float(rng.uniform(-0.3, 0.3))) for k, x in enumerate(xs)]


def _replanner(grid, marks) -> OnboardReplanner:
    seg = segment_path(np.array([[0.5, 2.0], [5.5, 2.0]]))
    rp = OnboardReplanner(robot_radius=R, bev_margin=MARGIN, marks=marks,
                          mark_radius_m=0.05 if marks == "closing" else 0.0)
    rp.reset(grid, seg, (5.5, 2.0), lambda g, s, e, **k: plan_path(g, s, e, robot_radius=R, **k), segment_path)
    return rp


def _marked_x(rp) -> np.ndarray:
    xy = rp.onboard_obstacles_xy()
    return xy[:, 0]


def test_seen_cells_are_this_frames_points_at_their_cells():
    grid = _grid()
    bev = _frame((1.0, 2.0, 0.0), face_x=3.0)
    (orow, ocol), (frow, fcol) = bev_seen_cells(bev, (1.0, 2.0, 0.0), grid)
    x = grid.cell_to_world(orow, ocol)[:, 0]
    assert len(orow) > 10 and np.all(np.abs(x - 3.0) <= RES)  # on the face, to a cell
    assert not set(zip(orow.tolist(), ocol.tolist())) & set(zip(frow.tolist(), fcol.tolist()))
    assert grid.cell_to_world(frow, fcol)[:, 0].max() < 3.0


def test_a_memory_bev_gives_its_frames_own_layers_not_the_remembered_cells():
    mem = ObstacleMemory(memory_s=10.0, size_m=12.0)
    mem.reset((1.0, 2.0, 0.0))
    first = mem.update(_frame((1.0, 2.0, 0.0), face_x=3.0), (1.0, 2.0, 0.0), 0.0, R)
    # turned away: this frame sees nothing of the face, the memory still holds it
    away = (1.0, 2.0, math.pi)
    later = mem.update(_frame(away, face_x=3.0), away, 0.25, R)
    assert later.obstacle_raw.sum() == first.obstacle_raw.sum() > 0
    obstacle, _ = later.frame_layers()
    assert obstacle.sum() == 0
    (orow, _), _ = bev_seen_cells(later, away, _grid())
    assert len(orow) == 0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_closing_marks_grow_a_face_toward_the_robot_and_seen_marks_keep_its_size(seed):
    """The counted cause of the long detours (docs/safety.md): over an approach, ``closing``
    marks reach 0.1 m or more in front of a seen face; ``seen`` marks stay within a cell of it."""
    reach = {}
    for marks in ("closing", "seen"):
        grid = _grid()
        rp = _replanner(grid, marks)
        mem = ObstacleMemory(memory_s=10.0, size_m=12.0, margin=MARGIN)
        mem.reset(_approach(seed=seed)[0])
        for k, pose in enumerate(_approach(seed=seed)):
            rp.mark(mem.update(_frame(pose, face_x=4.0), pose, 0.25 * k, R), pose)
        marked = rp.updated_grid().grid != FREE
        xs = grid.cell_to_world(*np.nonzero(marked))[:, 0]
        reach[marks] = (4.0 - xs.min(), xs.max() - 4.0)  # in front of the face, behind it
    assert reach["closing"][0] >= 0.1
    assert reach["seen"][0] <= 1.5 * RES and reach["seen"][1] <= 1.5 * RES  # nothing behind was seen


def test_seen_marks_are_cleared_where_the_floor_is_seen_again():
    grid = _grid()
    rp = _replanner(grid, "seen")
    pose = (1.0, 2.0, 0.0)
    rp.mark(_frame(pose, face_x=2.5), pose)  # something stood at x = 2.5 (a person) ...
    assert len(_marked_x(rp)) > 10
    rp.mark(_frame(pose, face_x=3.5), pose)  # ... and is gone: floor seen through to x = 3.5
    x = _marked_x(rp)
    assert len(x) > 10 and np.all(np.abs(x - 3.5) <= RES)


def test_closing_marks_keep_what_was_seen():
    grid = _grid()
    rp = _replanner(grid, "closing")
    pose = (1.0, 2.0, 0.0)
    rp.mark(_frame(pose, face_x=2.5), pose)
    rp.mark(_frame(pose, face_x=3.5), pose)
    x = _marked_x(rp)
    assert np.any(np.abs(x - 2.5) <= RES) and np.any(np.abs(x - 3.5) <= RES)


def test_unknown_marks_mode_is_one_line():
    with pytest.raises(OdgError, match="replanner.marks must be one of closing, seen, got 'blob'"):
        OnboardReplanner(robot_radius=R, marks="blob")


def test_odg_safe_is_odg_plus_geo_with_seen_marks():
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from conftest import ROOT
    from odg.factory import build_parts

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        safe, geo = (compose("config", overrides=[f"method={m}"]) for m in ("odg_safe", "odg_plus_geo"))
    a, b = (OmegaConf.to_container(c, resolve=False) for c in (safe, geo))
    assert (a["replanner"].pop("marks"), a["replanner"].pop("mark_radius_m")) == ("seen", 0.0)
    assert (b["replanner"].pop("marks", "closing"), b["replanner"].pop("mark_radius_m")) == ("closing", 0.05)
    assert a["method"].pop("name") == "odg_safe" and b["method"].pop("name") == "odg_plus_geo"
    assert a["memory"].pop("static_map") is False and "static_map" not in b["memory"]  # chosen on val
    assert (a["mapper"]["bev"].pop("margin"), b["mapper"]["bev"].pop("margin")) == (0.025, 0.05)  # chosen on val
    assert a == b
    rp = build_parts(safe).replanner
    assert isinstance(rp, OnboardReplanner) and rp.marks == "seen" and rp.mark_radius_m == 0.0


@pytest.mark.parametrize("static_map", [False, True])
def test_static_map_puts_the_overhead_obstacles_into_every_bev_and_floor_does_not_clear_them(static_map):
    """A tabletop the overhead camera saw, with the floor under it seen by the onboard camera."""
    from odg.mapping.grid import OCCUPIED

    grid = _grid()
    g = grid.grid.copy()
    table = (slice(int(1.8 / RES), int(2.2 / RES)), slice(int(2.0 / RES), int(2.4 / RES)))  # y 1.8-2.2, x 2.0-2.4
    g[table] = OCCUPIED
    M = OccupancyGrid(g, grid.origin_xy, RES)
    mem = ObstacleMemory(memory_s=10.0, size_m=12.0, margin=MARGIN, static_map=static_map)
    pose = (1.0, 2.0, 0.0)
    mem.reset(pose)
    mem.set_map(M)
    bev = mem.update(_frame(pose, face_x=3.5), pose, 0.0, R)  # floor seen through x = 2.0-2.4
    centre = bev.lookup(np.array([[1.2, 0.0]]))[0]  # body (1.2, 0) = world (2.2, 2.0), the table's middle
    assert centre == (OBSTACLE if static_map else 0)
    assert bev.frame_layers()[0].sum() == _frame(pose, face_x=3.5).obstacle_raw.sum()  # the frame's own points only


@pytest.mark.parametrize("skip_dynamic", [False, True])
def test_skip_dynamic_leaves_what_walked_onto_seen_floor_unmarked(skip_dynamic):
    """A face steps onto floor seen before (a person walking in): cells that appeared on seen
    floor, which ``skip_dynamic`` keeps out of M; a face first seen where no floor was is marked."""
    grid = _grid()
    seg = segment_path(np.array([[0.5, 2.0], [5.5, 2.0]]))
    rp = OnboardReplanner(robot_radius=R, bev_margin=MARGIN, marks="seen", mark_radius_m=0.0,
                          skip_dynamic=skip_dynamic)
    rp.reset(grid, seg, (5.5, 2.0), lambda g, s, e, **k: plan_path(g, s, e, robot_radius=R, **k), segment_path)
    mem = ObstacleMemory(memory_s=10.0, size_m=12.0, margin=MARGIN, movers={"quiet_s": 1.0})
    pose = (1.0, 2.0, 0.0)
    mem.reset(pose)
    first = mem.update(_frame(pose, face_x=3.5), pose, 0.0, R)
    assert len(first.appeared_xy) == 0  # never floor there before
    rp.mark(first, pose)
    assert len(_marked_x(rp)) > 10
    moved = mem.update(_frame(pose, face_x=2.5), pose, 0.25, R)
    assert len(moved.appeared_xy) > 10
    rp.mark(moved, pose)
    near = np.abs(_marked_x(rp) - 2.5) <= RES
    assert bool(near.sum() > 10) is (not skip_dynamic)


@pytest.mark.parametrize("skip_tall", [False, True])
def test_skip_tall_leaves_a_person_seen_standing_out_of_M(skip_tall):
    """A face whose points reach tall_m (a person standing, BEVGrid.tall_xy): with ``skip_tall``
    its cells are not marked, and a mark made before it showed tall (seen from close) is cleared;
    a low face (a box) is marked either way."""
    grid = _grid()
    seg = segment_path(np.array([[0.5, 2.0], [5.5, 2.0]]))
    rp = OnboardReplanner(robot_radius=R, bev_margin=MARGIN, marks="seen", mark_radius_m=0.0,
                          skip_tall=skip_tall)
    rp.reset(grid, seg, (5.5, 2.0), lambda g, s, e, **k: plan_path(g, s, e, robot_radius=R, **k), segment_path)
    pose = (1.0, 2.0, 0.0)
    person = _frame(pose, face_x=3.5, y_span=(1.0, 1.5))
    rp.mark(person, pose)  # first seen without its top (no tall points): marked
    assert (np.abs(_marked_x(rp) - 3.5) <= RES).sum() > 5
    tall = np.stack(person.cell_centres(), axis=-1)[person.obstacle_raw]
    both = _frame(pose, face_x=3.5)  # the person (y 1.0-1.5) and a box beside it (y 1.5-3.0)
    mem = ObstacleMemory(memory_s=10.0, size_m=12.0, margin=MARGIN)
    mem.reset(pose)
    seen = mem.update(BEVGrid(both.states, RES, both.origin_xy, floor=both.floor, obstacle_raw=both.obstacle_raw,
                              tall_xy=tall), pose, 0.25, R)
    assert np.array_equal(seen.tall_xy, tall)  # the memory passes the frame's tall points on
    rp.mark(seen, pose)
    xy = rp.onboard_obstacles_xy()
    on_face = np.abs(xy[:, 0] - 3.5) <= RES
    person_marks = (on_face & (xy[:, 1] < 1.45)).sum()
    assert bool(person_marks == 0) is skip_tall
    assert (on_face & (xy[:, 1] > 1.65)).sum() > 10  # the box stays in M


@pytest.mark.parametrize("skip_structure", [False, True])
def test_skip_structure_leaves_M_s_own_walls_unmarked(skip_structure):
    """A face seen where M already holds a wall: with ``skip_structure`` nothing within two cells
    of the wall is marked (M has it); a face half a metre off the wall is marked either way."""
    grid = _grid()
    col = int(round(3.5 / RES))
    grid.grid[int(round(1.0 / RES)):int(round(2.0 / RES)), col:col + 2] = OCCUPIED  # a wall at x = 3.5, y 1-2
    seg = segment_path(np.array([[0.5, 2.0], [5.5, 2.0]]))
    rp = OnboardReplanner(robot_radius=R, bev_margin=MARGIN, marks="seen", mark_radius_m=0.0,
                          skip_structure=skip_structure)
    rp.reset(grid, seg, (5.5, 2.0), lambda g, s, e, **k: plan_path(g, s, e, robot_radius=R, **k), segment_path)
    pose = (1.0, 2.0, 0.0)
    rp.mark(_frame(pose, face_x=3.45, y_span=(1.0, 1.95)), pose)  # the wall's face, half a cell off
    rp.mark(_frame(pose, face_x=3.0, y_span=(2.5, 3.0)), pose)  # a box off the wall
    xy = rp.onboard_obstacles_xy()
    by_wall = (np.abs(xy[:, 0] - 3.45) <= 2 * RES) & (xy[:, 1] < 1.9)
    assert bool(by_wall.sum() == 0) is skip_structure
    assert ((np.abs(xy[:, 0] - 3.0) <= RES) & (xy[:, 1] > 2.5)).sum() > 5
