"""How d̂_trav reaches the controller (conf/execution), the obstacle memory, the graded selector."""

from __future__ import annotations

import math

import numpy as np
import pytest

from odg.control.execution import Execution
from odg.mapping.bev import FREE, OBSTACLE, UNKNOWN, BEVGrid, three_state
from odg.mapping.obstacle_memory import ObstacleMemory
from odg.selection.graded import GradedTraversabilitySelector
from odg.selection.traversability import TraversabilitySelector

RES = 0.05


def _fan(angles_deg, length=0.3):
    """(S, T=8, 2) samples, each straight along its angle, waypoints every length/8."""
    a = np.radians(np.asarray(angles_deg, dtype=np.float64))
    steps = np.arange(1, 9)[None, :, None] * (length / 8)
    return steps * np.stack([np.cos(a), np.sin(a)], 1)[:, None, :]


def test_sample0_is_nomads_rule_and_aligned_takes_the_best_cosine():
    pos = _fan([-40, 10, 60, 30])
    d = np.array([math.cos(math.radians(35)), math.sin(math.radians(35))])
    k, wp, turn = Execution().waypoint(pos, d, deviated=True, waypoint_index=2)
    assert k == 0 and np.array_equal(wp, pos[0, 2]) and not turn
    k, wp, _ = Execution(sample="aligned").waypoint(pos, d, deviated=True, waypoint_index=2)
    assert k == 3 and np.array_equal(wp, pos[3, 2])


def test_selected_heading_points_the_waypoint_along_d_trav_only_when_the_selector_deviated():
    pos = _fan([0, 5])
    d = np.array([0.0, 1.0])  # the selector chose 90 deg left
    ex = Execution(sample="aligned", heading="selected")
    k, wp, _ = ex.waypoint(pos, d, deviated=True, waypoint_index=2)
    assert np.hypot(*wp) == pytest.approx(np.hypot(*pos[k, 2]))  # the policy's step length
    assert wp[0] == pytest.approx(0.0, abs=1e-12) and wp[1] > 0  # along d̂_trav
    k, wp, _ = ex.waypoint(pos, d, deviated=False, waypoint_index=2)
    assert np.array_equal(wp, pos[k, 2])  # clear path: the sample's own waypoint


def test_turn_in_place_flag_beyond_the_threshold():
    pos = _fan([0])
    ex = Execution(sample="aligned", heading="selected", turn_in_place_deg=45.0)
    for deg, want in ((30, False), (60, True), (-60, True)):
        d = np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])
        assert ex.waypoint(pos, d, deviated=True, waypoint_index=2)[2] is want


def test_unknown_rules_are_one_line_errors():
    from odg.errors import OdgError

    with pytest.raises(OdgError, match="execution.sample"):
        Execution(sample="best")
    with pytest.raises(OdgError, match="execution.heading"):
        Execution(heading="trav")


def _bev(obstacle_cells=(), floor_everywhere=False, shape=(120, 70), origin=(-0.5, -3.0)):
    floor = np.full(shape, floor_everywhere)
    obst = np.zeros(shape, dtype=bool)
    for x, y in obstacle_cells:  # body-frame metres
        obst[int((y - origin[1]) / RES), int((x - origin[0]) / RES)] = True
    floor &= ~obst
    return BEVGrid(three_state(floor, obst, 0.22, RES), RES, origin, floor=floor, obstacle_raw=obst)


def test_memory_keeps_an_obstacle_that_left_the_view_at_its_place_in_the_new_body_frame():
    mem = ObstacleMemory(memory_s=10.0)
    pose = np.array([2.0, 1.0, 0.0])
    out = mem.update(_bev([(1.0, 0.0)]), pose, 0.0, robot_radius=0.17)
    assert out.lookup(np.array([1.0, 0.0])) == OBSTACLE
    # turn 90 deg left on the spot: the obstacle (world (3, 1)) is now on the right, at body (0, -1)
    pose2 = np.array([2.0, 1.0, math.pi / 2])
    empty = _bev()
    assert empty.lookup(np.array([0.0, -1.0])) == UNKNOWN  # the paper's per-frame BEV forgot it
    out = mem.update(empty, pose2, 1.0, robot_radius=0.17)
    assert out.lookup(np.array([0.0, -1.0])) == OBSTACLE
    assert out.lookup(np.array([0.0, -1.0 + 0.2])) == OBSTACLE  # re-inflated by r + margin
    assert out.lookup(np.array([1.0, 0.0])) == UNKNOWN  # nothing there
    # forgotten after memory_s
    assert mem.update(_bev(), pose2, 11.5, robot_radius=0.17).lookup(np.array([0.0, -1.0])) == UNKNOWN


def test_memory_clears_where_the_floor_is_seen_again():
    mem = ObstacleMemory(memory_s=10.0)
    pose = np.array([0.0, 0.0, 0.0])
    mem.update(_bev([(1.0, 0.5)]), pose, 0.0, robot_radius=0.17)
    out = mem.update(_bev(floor_everywhere=True), pose, 0.25, robot_radius=0.17)  # pushed away
    assert out.lookup(np.array([1.0, 0.5])) == FREE
    assert mem.update(_bev(), pose, 0.5, robot_radius=0.17).lookup(np.array([1.0, 0.5])) == FREE  # remembered floor


def _ring(radius):
    a = np.radians(np.arange(-120, 121, 2))
    return [(radius * math.cos(t), radius * math.sin(t)) for t in a]


def test_graded_selector_admits_at_a_shorter_range_where_the_paper_falls_back():
    bev = _bev(_ring(1.0), floor_everywhere=True)
    d = np.array([1.0, 0.0])
    paper = TraversabilitySelector().select(bev, d)
    assert paper.fallback  # an inflated obstacle within 1.2 m on every heading of the fan
    g = GradedTraversabilitySelector(shorter_ranges=(0.9, 0.6, 0.4))
    s = g.select(bev, d)
    assert not s.fallback and g.last_range == 0.6 and s.phi_deg == 0.0
    clear = _bev(floor_everywhere=True)
    s = g.select(clear, d)  # a clear frame: the paper's rule decides, unchanged
    assert g.last_range == 1.2 and s.phi_deg == TraversabilitySelector().select(clear, d).phi_deg == 0.0


def test_side_switch_cost_keeps_the_side_the_selector_chose():
    d = np.array([1.0, 0.0])
    # an obstacle ahead at 0.8 m reaching further right (-y) than left: the left is the cheaper side
    bev = _bev([(0.8, y) for y in np.arange(-0.35, 0.151, 0.05)], floor_everywhere=True)
    mirrored = _bev([(0.8, -y) for y in np.arange(-0.35, 0.151, 0.05)], floor_everywhere=True)
    paper = TraversabilitySelector()
    assert paper.select(bev, d).phi_deg > 0 and paper.select(mirrored, d).phi_deg < 0  # per frame: flips
    g = GradedTraversabilitySelector(side_switch_deg=45.0)
    assert g.select(bev, d).phi_deg > 0
    assert g.select(mirrored, d).phi_deg > 0  # kept its side: the switch costs 45 deg more
    g.select(_bev(floor_everywhere=True), d)  # d̂ clear again: the side is forgotten
    assert g.select(mirrored, d).phi_deg < 0
    g.reset()
    assert g._side == 0
