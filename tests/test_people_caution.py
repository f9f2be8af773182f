"""odg_people's caution (docs/safety.md): a person seen standing who walks on out of the 70 deg
view. The BEV marks tall obstacle points, the memory reports the tall obstacles off the overhead
map that the frame no longer observes, and the execution caps the speed near them."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from helpers_depth import forward_calibration, render_depth
from odg.control.controller import ControlInputs, GuidedPolicy
from odg.control.execution import Execution
from odg.errors import OdgError
from odg.guidance.base import NoGuidance
from odg.mapping.bev import BEVGrid, three_state, traversability_bev
from odg.mapping.camera import PinholeIntrinsics
from odg.mapping.grid import FREE, OCCUPIED, OccupancyGrid
from odg.mapping.obstacle_memory import ObstacleMemory
from odg.selection.traversability import Selection

RES, R = 0.05, 0.17
ONBOARD = PinholeIntrinsics.from_hfov(160, 120, 70)


def test_the_bev_lists_tall_cells_only_where_points_reach_tall_m_and_beyond_the_grid():
    cal = forward_calibration((0.1, 0.0, 0.25))
    person = (3.9, -0.2, 4.2, 0.2, 1.7)  # (x0, y0, x1, y1, height): a person's size, past the 3 m grid
    box = (1.8, 0.6, 2.1, 0.9, 0.6)  # a post-map box (0.4-0.8 m tall)
    depth = render_depth(ONBOARD, cal, [person, box])
    b = traversability_bev(depth, ONBOARD, cal, robot_radius=R, tall_m=1.0)
    tall = b.tall_xy
    assert len(tall) >= 4 and len(np.unique(tall, axis=0)) == len(tall)  # one entry per 5 cm cell
    assert ((tall[:, 0] > 3.85) & (tall[:, 0] < 4.0) & (np.abs(tall[:, 1]) < 0.25)).all()  # the person's face only
    cx, _ = b.cell_centres()
    assert (b.obstacle_raw & (cx < 2.5)).any()  # the box is an obstacle, never tall
    assert traversability_bev(depth, ONBOARD, cal, robot_radius=R).tall_xy is None  # off by default


def _frame(points_xy, tall: bool, fov: bool = True) -> BEVGrid:
    """A body-frame BEV (3 m ahead, 3 m to each side and behind) observing ``points_xy`` as
    obstacle cells (tall or not) inside a 70 deg view of open floor, or, ``fov=False``,
    observing nothing at all."""
    rows, cols = 120, 120
    origin = (-3.0, -3.0)
    bx = origin[0] + (np.arange(cols) + 0.5) * RES
    by = origin[1] + (np.arange(rows) + 0.5) * RES
    BX, BY = np.meshgrid(bx, by)
    view = fov & (BX > 0.3) & (np.abs(np.arctan2(BY, BX)) < math.radians(35))
    obst = np.zeros((rows, cols), bool)
    for x, y in points_xy:
        obst[int((y - origin[1]) / RES), int((x - origin[0]) / RES)] = True
    obst &= view
    floor = view & ~obst
    tall_xy = np.array([(x, y) for x, y in points_xy if tall and fov], dtype=np.float64).reshape(-1, 2)
    return BEVGrid(three_state(floor, obst, R, RES), RES, origin, floor=floor, obstacle_raw=obst, tall_xy=tall_xy)


PERSON = [(2.0, 0.9 + 0.05 * k) for k in range(5)]  # 2.0 m ahead, 0.9-1.1 m to the left: in view


def _hidden_after_turning(tall: bool, overhead: OccupancyGrid | None = None, points=PERSON, **kw) -> np.ndarray:
    """Hidden cells after seeing ``points`` (tall or not) and turning away, with the memory's ``kw``."""
    mem = ObstacleMemory(memory_s=10.0, size_m=12.0, margin=0.0, hidden=True, **kw)
    mem.reset((0.0, 0.0, 0.0))
    mem.set_map(overhead)
    seen = mem.update(_frame(points, tall), (0.0, 0.0, 0.0), 0.0, R)
    assert len(seen.hidden_xy) == 0  # observed this frame: not hidden
    turned = (0.0, 0.0, -math.radians(60))  # the robot turned right: the person is out of view
    return mem.update(_frame([], tall), turned, 0.25, R).hidden_xy


def test_the_memory_reports_a_tall_obstacle_that_left_the_view():
    hidden = _hidden_after_turning(tall=True)
    assert len(hidden) >= 3  # the 5 remembered cells, rasterised into the turned BEV
    c, s = math.cos(math.radians(60)), math.sin(math.radians(60))  # world -> body for yaw -60 deg
    want = np.array([[c * x - s * y, s * x + c * y] for x, y in PERSON])  # ~(0.1, 2.2): left, beside
    gap = np.hypot(*(hidden[:, None, :] - want[None, :, :]).transpose(2, 0, 1)).min(axis=1)
    assert (gap <= 1.5 * RES).all()


@pytest.mark.parametrize("tall_renew", [False, True])
def test_tall_renew_keeps_a_person_tall_while_seen_standing_from_close(tall_renew):
    """Seen tall once (from afar), then 11 s in view as an obstacle but no longer tall (too close
    for the camera to see 0.9 m up), then out of view: hidden only with ``tall_renew``."""
    mem = ObstacleMemory(memory_s=10.0, size_m=12.0, margin=0.0, hidden=True, hidden_s=10.0, tall_renew=tall_renew)
    mem.reset((0.0, 0.0, 0.0))
    mem.update(_frame(PERSON, True), (0.0, 0.0, 0.0), 0.0, R)
    for k in range(1, 45):
        mem.update(_frame(PERSON, False), (0.0, 0.0, 0.0), 0.25 * k, R)
    hidden = mem.update(_frame([], False), (0.0, 0.0, -math.radians(60)), 11.25, R).hidden_xy
    assert (len(hidden) >= 3) is tall_renew


def test_a_low_obstacle_or_one_on_the_overhead_map_is_not_hidden():
    assert len(_hidden_after_turning(tall=False)) == 0  # a box: remembered, but no person
    overhead = OccupancyGrid(np.full((120, 120), FREE, np.int8), (-3.0, -3.0), RES)
    overhead.grid[77:84, 98:103] = OCCUPIED  # y 0.85-1.2, x 1.9-2.15: where the person stands
    assert len(_hidden_after_turning(tall=True, overhead=overhead)) == 0  # furniture M already holds
    mem = ObstacleMemory(memory_s=10.0, size_m=12.0, margin=0.0)
    mem.reset((0.0, 0.0, 0.0))
    assert mem.update(_frame(PERSON, True), (0.0, 0.0, 0.0), 0.0, R).hidden_xy is None  # off by default


def test_caution_needs_enough_hidden_cells_near_and_not_behind():
    ex = Execution(caution_v=0.1, caution_m=2.0, caution_deg=110.0, caution_min_cells=3)
    side = np.array([[0.2, -1.0 - 0.05 * k] for k in range(3)])
    assert ex.cautious(side)
    assert not ex.cautious(side[:2])  # too few cells (noise)
    assert not ex.cautious(side * 2.0)  # beyond caution_m
    assert not ex.cautious(np.array([[-1.2, 0.3 + 0.05 * k] for k in range(3)]))  # behind: 166 deg
    assert not ex.cautious(None) and not Execution().cautious(side)  # nothing reported; off by default
    with pytest.raises(OdgError, match="execution.caution_v must be >= 0"):
        Execution(caution_v=-0.1)
    with pytest.raises(OdgError, match="caution_deg in"):
        Execution(caution_v=0.1, caution_deg=200.0)


class _StraightPolicy:
    """A test double of the policy runner: every sample heads 1 m straight ahead."""

    metres_per_unit = 1.0

    def reset(self):
        pass

    def observe(self, rgb):
        pass

    def act(self, gen, guide, steps):
        return SimpleNamespace(positions_m=np.tile(np.linspace(0.25, 2.0, 8)[None, :, None] * [1.0, 0.0], (8, 1, 1)))


class _Clock:
    def __call__(self, name):
        from contextlib import nullcontext
        return nullcontext()


@pytest.mark.parametrize("hidden, v_max", [(np.zeros((0, 2)), 0.31), (np.array([[0.3, -1.0], [0.3, -1.05], [0.35, -1.0]]), 0.1)])
def test_the_policy_runs_slow_beside_hidden_cells_and_logs_it(hidden, v_max):
    ex = Execution(sample="aligned", heading="selected", caution_v=0.1)
    ctl = GuidedPolicy(_StraightPolicy(), NoGuidance(), ex, max_v=0.31, max_w=1.9)
    sel = Selection(np.array([1.0, 0.0]), 0.0, np.ones(1, bool), np.zeros(1), np.zeros(1), False)
    bev = SimpleNamespace(movers_xy=None, hidden_xy=hidden)
    cmd = ctl.act(ControlInputs(np.zeros(3), np.array([3.0, 0.0]), np.array([1.0, 0.0]), sel, None, bev, 0.25), _Clock())
    assert cmd.v == pytest.approx(v_max)
    assert cmd.log == {"caution": bool(len(hidden))}


def test_look_around_turns_once_on_the_spot_before_driving():
    ex = Execution(sample="aligned", heading="selected", look_around=True)
    ctl = GuidedPolicy(_StraightPolicy(), NoGuidance(), ex, max_v=0.31, max_w=1.9)
    sel = Selection(np.array([1.0, 0.0]), 0.0, np.ones(1, bool), np.zeros(1), np.zeros(1), False)
    inputs = ControlInputs(np.zeros(3), np.array([3.0, 0.0]), np.array([1.0, 0.0]), sel, None, None, 0.25)
    for _ in range(2):  # a reset starts the turn again
        ctl.reset(0)
        cmds = [ctl.act(inputs, _Clock()) for _ in range(16)]
        n = ex.look_steps(1.9, 0.25)
        assert n == 14 and n * 1.9 * 0.25 >= 2 * math.pi  # one full turn
        assert all(c.v == 0.0 and c.w == 1.9 and c.log["look_around"] for c in cmds[:n])
        assert all(c.v == pytest.approx(0.31) and not c.log["look_around"] for c in cmds[n:])
    assert Execution().look_steps(1.9, 0.25) == 0


def test_a_tall_wall_that_the_overhead_map_holds_as_unknown_is_not_hidden():
    """The overhead camera sees the room's walls edge-on: M holds them UNKNOWN, not OCCUPIED."""
    from odg.mapping.grid import UNKNOWN

    overhead = OccupancyGrid(np.full((120, 120), FREE, np.int8), (-3.0, -3.0), RES)
    overhead.grid[79:82, :] = UNKNOWN  # a wall along y = 0.95-1.1 m
    assert len(_hidden_after_turning(tall=True, overhead=overhead)) == 0
    far = OccupancyGrid(np.full((20, 20), FREE, np.int8), (-3.0, -3.0), RES)  # the person is off this M
    assert len(_hidden_after_turning(tall=True, overhead=far)) == 0


def _hidden_with(points, **kw) -> np.ndarray:
    """Hidden cells after seeing tall ``points`` and turning away, with a free M all round (a
    wall of M's along y = 1.35-1.45 m) and the memory's ``kw``."""
    from odg.mapping.grid import UNKNOWN

    overhead = OccupancyGrid(np.full((120, 120), FREE, np.int8), (-3.0, -3.0), RES)
    overhead.grid[87:89, :] = UNKNOWN
    return _hidden_after_turning(True, overhead, points, **kw)


# M's wall seen 0.4 m off M (a pose error), in fragments: every other cell of 1.5 m
SHIFTED_WALL = [(1.5 + 0.1 * k, 1.0) for k in range(15)]


def test_hidden_max_m_drops_a_wall_shifted_off_the_map_and_keeps_a_person():
    assert len(_hidden_with(SHIFTED_WALL)) >= 5  # without it: a phantom person, the caution acts
    assert len(_hidden_with(SHIFTED_WALL, hidden_max_m=1.0)) == 0
    person = _hidden_with(PERSON, hidden_max_m=1.0)
    assert len(person) >= 3 and len(person) == len(_hidden_with(PERSON))
    short = _hidden_with(SHIFTED_WALL[:3], hidden_max_m=1.0)  # 0.2 m of it: as small as a person
    line = [(2.6, -0.1 + 0.05 * k) for k in range(30)]  # 1.5 m, in view, then hidden
    assert len(_hidden_with(line)) >= 10
    both = _hidden_with(SHIFTED_WALL[:3] + line, hidden_max_m=1.0)
    assert len(short) >= 2 and np.array_equal(both, short)  # the 1.5 m group goes, the 0.2 m one stays
    with pytest.raises(ValueError):
        ObstacleMemory(hidden=True, hidden_max_m=0.0)


def test_structure_m_widens_what_counts_as_the_map_s_walls():
    near_wall = [(1.8 + 0.05 * k, 1.15) for k in range(5)]  # 0.2 m from M's wall (y = 1.35): 4 cells
    assert len(_hidden_with(near_wall)) >= 3  # beyond the default two cells: a person
    assert len(_hidden_with(near_wall, structure_m=0.25)) == 0
    assert len(_hidden_with(PERSON, structure_m=0.15)) == len(_hidden_with(PERSON))  # 0.25 m and more from it


def test_the_bev_tells_a_person_cut_off_by_the_view_from_a_low_box():
    """clip_rows: within ~2 m the camera cannot see tall_m up; a person's cells are cut off by the
    image's upper edge, a low box's top is in view (low), and nothing is listed by default."""
    cal = forward_calibration((0.1, 0.0, 0.25), pitch_down_deg=10.0)
    person = (1.3, -0.2, 1.6, 0.2, 1.7)  # 1.2 m ahead of the camera: the view's top there ~0.63 m
    box = (1.3, 0.7, 1.6, 1.0, 0.3)  # a low post-map box beside the person
    depth = render_depth(ONBOARD, cal, [person, box])
    b = traversability_bev(depth, ONBOARD, cal, robot_radius=R, tall_m=0.9, clip_rows=1)
    assert len(b.tall_xy) == 0  # the person's top is above the view: never tall from here
    clipped, low = b.clipped_xy, b.low_xy
    assert len(clipped) >= 4 and ((clipped[:, 0] > 1.25) & (clipped[:, 0] < 1.4) & (np.abs(clipped[:, 1]) < 0.25)).all()
    assert len(low) >= 4 and (low[:, 1] > 0.6).all()  # the box's face only, none of the person's
    assert not (np.hypot(*(clipped[:, None] - low[None]).transpose(2, 0, 1)) < 0.07).any()
    plain = traversability_bev(depth, ONBOARD, cal, robot_radius=R, tall_m=0.9)
    assert plain.clipped_xy is None and plain.low_xy is None and np.array_equal(plain.states, b.states)


def _clip_frame(points_xy, clipped: bool, fov: bool = True) -> BEVGrid:
    """:func:`_frame` with nothing tall and ``points_xy`` listed as cut off (or as seen low)."""
    b = _frame(points_xy, tall=False, fov=fov)
    xy = np.array(points_xy if fov else [], dtype=np.float64).reshape(-1, 2)
    b.clipped_xy, b.low_xy = (xy, np.zeros((0, 2))) if clipped else (np.zeros((0, 2)), xy)
    return b


def _hidden_clip(frames) -> np.ndarray:
    """Hidden cells after the frames ``(points, clipped)`` seen in turn, then turning away."""
    mem = ObstacleMemory(memory_s=10.0, size_m=12.0, margin=0.0, hidden=True)
    mem.reset((0.0, 0.0, 0.0))
    for k, (points, clipped) in enumerate(frames):
        assert len(mem.update(_clip_frame(points, clipped), (0.0, 0.0, 0.0), 0.25 * k, R).hidden_xy) == 0
    turned = (0.0, 0.0, -math.radians(60))
    return mem.update(_clip_frame([], False), turned, 0.25 * len(frames), R).hidden_xy


def test_a_cut_off_obstacle_never_seen_low_is_hidden_like_a_tall_one():
    person = _hidden_clip([(PERSON, True)])
    assert len(person) == len(_hidden_after_turning(tall=True)) >= 3  # as if seen tall
    assert len(_hidden_clip([(PERSON, False)])) == 0  # its top seen, low: a box
    assert len(_hidden_clip([(PERSON, False), (PERSON, True)])) == 0  # seen low from afar, then cut off up close
    assert len(_hidden_clip([(PERSON, True), (PERSON, False)])) == 0  # low seen since: a box after all
    assert len(_hidden_after_turning(tall=False)) == 0  # without the lists (clip_rows 0): nothing
