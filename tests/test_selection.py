"""Traversability direction selector (Eq. 7) and the pass-through selector."""

import numpy as np
from helpers_depth import forward_calibration, render_depth

from odg.mapping.bev import FREE, OBSTACLE, UNKNOWN, BEVGrid, traversability_bev
from odg.mapping.camera import PinholeIntrinsics
from odg.selection.passthrough import PassThroughSelector
from odg.selection.traversability import Selection, TraversabilitySelector

RES = 0.05
R = 0.17  # the robot radius (conf/robot/turtlebot4.yaml)
ORIGIN = (-0.5, -3.0)


def bev(fill=FREE) -> BEVGrid:
    return BEVGrid(np.full((120, 70), fill, np.int8), RES, ORIGIN)


def paint(b: BEVGrid, x0, y0, x1, y1, value):
    c0, c1 = int(round((x0 - ORIGIN[0]) / RES)), int(round((x1 - ORIGIN[0]) / RES))
    r0, r1 = int(round((y0 - ORIGIN[1]) / RES)), int(round((y1 - ORIGIN[1]) / RES))
    b.states[r0:r1, c0:c1] = value
    return b


def ray_clear(b: BEVGrid, direction, near=1.2, rail=0.15) -> bool:
    u = np.asarray(direction) / np.linalg.norm(direction)
    n = np.array([-u[1], u[0]])
    s = np.arange(1, int(near / RES) + 1) * RES
    pts = np.concatenate([s[:, None] * u + o * n for o in (0.0, rail, -rail)])
    return not (b.lookup(pts) == OBSTACLE).any()


def test_clear_returns_desired_direction_unchanged():
    sel = TraversabilitySelector()
    for d in ([1.0, 0.0], [0.6, 0.8], [2.0, -1.0]):
        s = sel.select(bev(), np.array(d))
        assert isinstance(s, Selection) and not s.fallback
        assert s.phi_deg == 0.0
        np.testing.assert_allclose(s.direction, np.array(d) / np.linalg.norm(d), atol=1e-12)
        assert s.admissible.shape == (37,) and s.admissible.all()
        np.testing.assert_allclose(np.degrees(s.headings_rad[[0, -1]] - np.arctan2(d[1], d[0])), [-90, 90])


def test_blocked_ahead_picks_smallest_admissible_deviation():
    b = paint(bev(), 0.6, -0.4, 1.0, 0.4, OBSTACLE)
    s = TraversabilitySelector().select(b, [1.0, 0.0])
    assert not s.fallback and s.phi_deg != 0.0
    phi = np.linspace(-90, 90, 37)
    assert s.admissible[phi == s.phi_deg][0]
    assert not s.admissible[np.abs(phi) < abs(s.phi_deg)].any()
    assert ray_clear(b, s.direction)
    assert not ray_clear(b, [1.0, 0.0])
    np.testing.assert_allclose(np.linalg.norm(s.direction), 1.0)


def test_one_cell_sliver_gap_rejected_by_rails():
    b = paint(bev(), 0.8, -0.6, 1.0, 0.6, OBSTACLE)
    b.states[60, :] = np.where(b.states[60, :] == OBSTACLE, FREE, b.states[60, :])  # y in [0, 0.05)
    d = [1.0, 0.0]
    centre = np.arange(1, 25)[:, None] * RES * np.array([1.0, 0.0])
    assert not (b.lookup(centre) == OBSTACLE).any()  # the centreline alone would pass
    s = TraversabilitySelector().select(b, d)
    assert not s.admissible[18]  # phi = 0 rejected by the side rails
    assert abs(s.phi_deg) > 0 and ray_clear(b, s.direction)


def test_unknown_scored_below_verified_free():
    b = paint(bev(), 0.6, -0.4, 1.0, 0.4, OBSTACLE)
    b.states[60:, :][b.states[60:, :] == FREE] = UNKNOWN  # left half unobserved
    s = TraversabilitySelector().select(b, [1.0, 0.0])
    phi = np.linspace(-90, 90, 37)
    mirror = np.flatnonzero(phi == -s.phi_deg)[0]
    assert s.phi_deg < 0  # the verified-free right side wins over the mirror-image unknown side
    assert s.admissible[mirror] and s.costs[mirror] > s.costs[phi == s.phi_deg][0]
    # the unknown weight: rho = 1 costs 25 degrees
    all_unknown = TraversabilitySelector().select(bev(UNKNOWN), [1.0, 0.0])
    assert all_unknown.phi_deg == 0.0 and np.isclose(all_unknown.costs[18], 25.0)


def test_unknown_ahead_vs_free_at_small_deviation():
    b = paint(bev(UNKNOWN), 0.0, -3.0, 3.0, -0.05, FREE)  # only the right side verified
    s = TraversabilitySelector(num_headings=19).select(b, [1.0, 0.0])  # 10 degree steps
    assert s.phi_deg == -10.0  # J(-10) = 10 + 25 rho(small) < J(0) = 25


def test_no_admissible_heading_falls_back_to_longest_free_ray():
    b = bev(OBSTACLE)
    yy, xx = np.mgrid[0:120, 0:70]
    x = ORIGIN[0] + (xx + 0.5) * RES
    y = ORIGIN[1] + (yy + 0.5) * RES
    b.states[np.hypot(x, y) < 0.5] = FREE
    a = np.radians(40)
    along, perp = x * np.cos(a) + y * np.sin(a), -x * np.sin(a) + y * np.cos(a)
    b.states[(along > 0) & (along < 0.9) & (np.abs(perp) < 0.25)] = FREE
    s = TraversabilitySelector().select(b, [1.0, 0.0])
    assert s.fallback and not s.admissible.any() and np.isinf(s.costs).all()
    assert abs(s.phi_deg - 40.0) <= 10.0
    # everything blocked right at the robot: still no crash, a unit vector comes back
    s = TraversabilitySelector().select(bev(OBSTACLE), [0.0, 1.0])
    assert s.fallback and np.isclose(np.linalg.norm(s.direction), 1.0)


def test_passthrough_same_interface():
    s = PassThroughSelector().select(paint(bev(), 0.6, -0.4, 1.0, 0.4, OBSTACLE), np.array([3.0, 4.0]))
    assert isinstance(s, Selection) and not s.fallback and s.phi_deg == 0.0
    np.testing.assert_allclose(s.direction, [0.6, 0.8])
    s2 = PassThroughSelector().select(None, [0.0, 0.0])
    np.testing.assert_allclose(s2.direction, [1.0, 0.0])


def test_selector_on_rendered_onboard_depth_avoids_box():
    intr = PinholeIntrinsics.from_hfov(160, 120, 70)
    cal = forward_calibration((0.1, 0.0, 0.25))
    depth = render_depth(intr, cal, [(0.9, -0.35, 1.2, 0.25, 0.5)])
    b = traversability_bev(depth, intr, cal, robot_radius=R)
    s = TraversabilitySelector().select(b, [1.0, 0.0])
    assert s.phi_deg != 0.0 and not s.fallback and ray_clear(b, s.direction)
    assert s.phi_deg > 0  # the box extends further to the right: the left detour is shorter
