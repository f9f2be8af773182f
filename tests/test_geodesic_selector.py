"""The geodesic selector (beyond the paper, odg/selection/geodesic.py): Eq. 7's hard rule on a
±180° fan, the admissible heading nearest to the waypoint by the obstacle-aware distance."""

import math

import numpy as np
import pytest

from odg.mapping.bev import FREE, OBSTACLE, BEVGrid
from odg.planning.waypoints import body_xy
from odg.selection.geodesic import GeodesicSelector
from odg.selection.traversability import TraversabilitySelector

RES = 0.05
HALF = 3.0  # a window centred on the robot, as odg_plus_geo's mapper.bev.extent


def world_bev(obstacles, pose) -> BEVGrid:
    """A centred BEV of world-frame obstacle rectangles seen from ``pose`` (x, y, yaw): every cell
    whose world position lies in a rectangle inflated by 0.22 m (robot radius + margin) is OBSTACLE."""
    n = int(round(2 * HALF / RES))
    b = BEVGrid(np.full((n, n), FREE, np.int8), RES, (-HALF, -HALF))
    bx, by = b.cell_centres()
    c, s = math.cos(pose[2]), math.sin(pose[2])
    wx, wy = pose[0] + c * bx - s * by, pose[1] + s * bx + c * by
    for x0, y0, x1, y1 in obstacles:
        dx = np.maximum(np.maximum(x0 - wx, wx - x1), 0)
        dy = np.maximum(np.maximum(y0 - wy, wy - y1), 0)
        b.states[np.hypot(dx, dy) <= 0.22] = OBSTACLE
    return b


def world_heading(pose, direction) -> float:
    return math.degrees(math.atan2(math.sin(pose[2] + math.atan2(direction[1], direction[0])),
                                   math.cos(pose[2] + math.atan2(direction[1], direction[0]))))


# a pocket open to the robot's back (-x): walls ahead (x = 0.5) and on both sides (y = ±0.6)
POCKET = [(0.5, -0.6, 0.6, 0.6), (-1.5, 0.6, 0.6, 0.7), (-1.5, -0.7, 0.6, -0.6)]


def test_clear_way_is_straight_to_the_waypoint():
    pose = np.array([0.0, 0.0, 0.0])
    s = GeodesicSelector().select(world_bev([], pose), [1.0, 0.0], waypoint=[2.0, 0.0])
    assert not s.fallback and s.phi_deg == 0.0


def test_pocket_leads_back_out_where_eq7_turns_inside():
    pose = np.array([0.0, 0.0, 0.0])
    wp = np.array([2.0, 0.0])  # beyond the pocket's end wall
    b = world_bev(POCKET, pose)
    eq7 = TraversabilitySelector().select(b, [1.0, 0.0])
    assert eq7.fallback  # nothing in the ±90° fan is clear for 1.2 m: Eq. 7 falls back
    geo = GeodesicSelector().select(b, [1.0, 0.0], waypoint=wp)
    assert not geo.fallback
    assert abs(geo.phi_deg) >= 150  # out of the open back of the pocket
    assert np.isfinite(geo.costs).sum() == geo.admissible.sum()


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_detour_goes_round_the_short_side(side):
    """A wall ahead reaching far to one side: the heading goes to the other (shorter) side."""
    pose = np.array([0.0, 0.0, 0.0])
    wall = (0.9, -2.5, 1.1, 0.4) if side > 0 else (0.9, -0.4, 1.1, 2.5)
    s = GeodesicSelector().select(world_bev([wall], pose), [1.0, 0.0], waypoint=[2.5, 0.0])
    assert not s.fallback and np.sign(s.phi_deg) == side and abs(s.phi_deg) < 90


def test_choice_does_not_depend_on_the_robot_turning_on_the_spot():
    """The same world heading from the same place, whatever the robot's yaw (centred window)."""
    wall = (0.9, -2.5, 1.1, 0.4)
    goal = np.array([2.5, 0.0])
    headings = []
    for yaw in np.radians([0, 40, 100, 170, -120, -60]):
        pose = np.array([0.0, 0.0, yaw])
        sel = GeodesicSelector(switch_margin_m=0.0)
        w = body_xy(pose, goal)
        s = sel.select(world_bev([wall], pose), w / np.linalg.norm(w), waypoint=w)
        headings.append(world_heading(pose, s.direction))
    assert max(headings) - min(headings) <= 10.0 + 1e-6  # two 5° candidates at most (rasterisation)


def test_hysteresis_keeps_last_heading_within_margin():
    pose = np.array([0.0, 0.0, 0.0])
    wall = (0.9, -1.0, 1.1, 1.0)  # symmetric: both sides equally long
    b = world_bev([wall], pose)
    sel = GeodesicSelector()
    first = sel.select(b, [1.0, 0.0], waypoint=[2.5, 0.0])
    mirrored = world_bev([wall], pose)
    mirrored.states = mirrored.states[::-1].copy()  # the same scene, left and right swapped
    again = sel.select(mirrored, [1.0, 0.0], waypoint=[2.5, 0.0])
    assert again.phi_deg == first.phi_deg  # the other side is not better by switch_margin_m
    sel.reset()
    fresh = sel.select(mirrored, [1.0, 0.0], waypoint=[2.5, 0.0])
    assert abs(fresh.phi_deg) == abs(first.phi_deg)


def test_without_a_waypoint_it_is_eq7_on_the_wider_fan():
    pose = np.array([0.0, 0.0, 0.0])
    b = world_bev([(0.6, -0.4, 1.0, 0.4)], pose)
    geo = GeodesicSelector().select(b, [1.0, 0.0])
    eq7 = TraversabilitySelector(num_headings=73, fan_deg=180, near_range=0.6).select(b, [1.0, 0.0])
    assert geo.phi_deg == eq7.phi_deg and geo.fallback == eq7.fallback


def test_the_episode_loop_passes_the_active_waypoint_and_the_robot_goes_round_a_box():
    """run_episode hands the selector the body-frame active waypoint (its
    direction is d̂), and with odg_plus_geo's parts (memory, centred BEV window, d̂_trav to the
    controller, turning on the spot) a straight-driving scripted policy goes round a post-map box
    on its path instead of into it."""
    from functools import partial

    from test_contacts import StraightPolicy, _layout, scripted

    from odg.mapping.bev import traversability_bev
    from odg.mapping.obstacle_memory import ObstacleMemory

    from odg.control.execution import Execution
    from odg.eval.episode import EpisodeSettings, prepare_scene, run_episode

    calls = []

    class Spy(GeodesicSelector):
        def select(self, bev, d_hat, waypoint=None):
            calls.append((np.asarray(d_hat, float), None if waypoint is None else np.asarray(waypoint, float)))
            return super().select(bev, d_hat, waypoint=waypoint)

    box = {"kind": "box", "center": [2.0, 1.0], "size": [0.3, 0.3], "height": 0.5}
    scene = prepare_scene(_layout([box]), 1)
    try:
        method = scripted(StraightPolicy(), Spy(rail_offset=0.08),
                          execution=Execution(sample="aligned", heading="selected", turn_in_place_deg=45.0),
                          bev=partial(traversability_bev, extent=(3.0, 3.0, 3.0)), memory=ObstacleMemory())
        res = run_episode(scene, method, EpisodeSettings(), seed=0)
    finally:
        scene.world.close()
    assert len(calls) == res.steps and all(w is not None for _, w in calls)
    for d, w in calls:
        np.testing.assert_allclose(w / np.linalg.norm(w), d, atol=1e-9)
    assert res.metrics.success and not res.metrics.collided
    assert np.abs(res.trajectory[:, 1] - 1.0).max() > 0.3  # it left the straight line round the box


# a gap ahead between two long blocks, 0.54 m wide: the 0.22 m inflation leaves the centre a
# 0.10 m channel, narrower than the rails' 0.16 m
GAP = [(0.3, 0.27, 1.0, 2.5), (0.3, -2.5, 1.0, -0.27)]


def test_narrow_tier_takes_the_gap_the_rails_refuse():
    pose = np.array([0.0, 0.0, 0.0])
    b, wp = world_bev(GAP, pose), [2.5, 0.0]
    rails = GeodesicSelector().select(b, [1.0, 0.0], waypoint=wp)
    assert not rails.fallback and abs(rails.phi_deg) >= 30  # round a block, or back
    narrow = GeodesicSelector(narrow_gain_m=0.3).select(b, [1.0, 0.0], waypoint=wp)
    assert not narrow.fallback and narrow.phi_deg == 0.0 and narrow.admissible[36]


def test_narrow_tier_changes_nothing_where_the_rails_are_clear():
    pose = np.array([0.0, 0.0, 0.0])
    for obstacles in ([], POCKET, [(0.9, -2.5, 1.1, 0.4)]):
        b = world_bev(obstacles, pose)
        a = GeodesicSelector().select(b, [1.0, 0.0], waypoint=[2.5, 0.0])
        n = GeodesicSelector(narrow_gain_m=0.3).select(b, [1.0, 0.0], waypoint=[2.5, 0.0])
        assert a.phi_deg == n.phi_deg and a.fallback == n.fallback


def test_narrow_tier_rejects_bad_values():
    with pytest.raises(ValueError):
        GeodesicSelector(narrow_gain_m=-0.1)


def test_narrow_selection_is_tracked_and_turned_to_first():
    """A narrow-tier heading is tracked (deviated) and, with narrow_turn_deg, turned to on the spot."""
    from odg.control.execution import Execution
    pose = np.array([0.0, 0.0, 0.0])
    s = GeodesicSelector(narrow_gain_m=0.3).select(world_bev(GAP, pose), [1.0, 0.0], waypoint=[2.5, 0.0])
    assert s.narrow and s.deviated
    ex = Execution(sample="aligned", heading="selected", turn_in_place_deg=45.0, narrow_turn_deg=10.0)
    samples = np.array([[[0.1, 0.0], [0.2, 0.0], [0.3, 0.0]]])
    off = np.array([np.cos(np.radians(20)), np.sin(np.radians(20))])  # 20° off the robot's heading
    assert ex.waypoint(samples, off, True, 2, narrow=True)[2]
    assert not ex.waypoint(samples, off, True, 2, narrow=False)[2]
    assert not Execution(sample="aligned", heading="selected", turn_in_place_deg=45.0).waypoint(
        samples, off, True, 2, narrow=True)[2]
