"""Global planner and true shortest path (§3.1), RDP segmentation (§3.2), waypoint tracking."""

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import LineString, Point, box
from shapely.ops import unary_union

from odg.errors import PlanningError
from odg.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from odg.planning.global_planner import PlannedPath, footprint_cleared, inflated_costmap, plan_path, shortest_path_length
from odg.planning.segment import Segmentation, rdp_indices, segment_headings, segment_path
from odg.planning.waypoints import ActiveWaypointTracker, body_direction

RES = 0.05
ROOM = (9.2, 5.2)
R = 0.17


def room_grid(rects=(), unknown=(), walls=True) -> OccupancyGrid:
    """9.2 x 5.2 m room at 0.05 m; ``rects`` (xmin, ymin, xmax, ymax) occupied (cells whose centre
    is inside), one-cell perimeter wall."""
    rows, cols = int(round(ROOM[1] / RES)), int(round(ROOM[0] / RES))
    g = np.full((rows, cols), FREE, np.int8)
    x = (np.arange(cols) + 0.5) * RES
    y = (np.arange(rows) + 0.5) * RES
    for val, rs in ((OCCUPIED, rects), (UNKNOWN, unknown)):
        for x0, y0, x1, y1 in rs:
            g[((y >= y0) & (y <= y1))[:, None] & ((x >= x0) & (x <= x1))[None, :]] = val
    if walls:
        g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = OCCUPIED
    return OccupancyGrid(g, (0.0, 0.0), RES)


def cell_polygons(grid: OccupancyGrid, value=OCCUPIED):
    """Exact union of the cells holding ``value``."""
    r, c = np.nonzero(grid.grid == value)
    return unary_union([box(cc * RES, rr * RES, (cc + 1) * RES, (rr + 1) * RES) for rr, cc in zip(r, c)])


def visibility_shortest(start, goal, obstacles) -> float:
    """Exact shortest path among polygonal ``obstacles`` (visibility graph over their vertices)."""
    polys = list(getattr(obstacles, "geoms", [obstacles]))
    nodes = [tuple(start), tuple(goal)] + [v for p in polys for v in list(p.exterior.coords)[:-1]]
    shrunk = unary_union([p.buffer(-1e-7, join_style="mitre") for p in polys])
    n = len(nodes)
    w = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1, n):
            seg = LineString([nodes[i], nodes[j]])
            if not seg.intersects(shrunk):
                w[i, j] = w[j, i] = seg.length
    return float(dijkstra(csr_matrix(w), indices=0)[1])


def clearance(points, obstacles) -> float:
    return min(obstacles.distance(LineString(points)), obstacles.distance(Point(points[0])))


# ----------------------------------------------------------------------------- plan_path
def test_empty_room_straight_line():
    g = room_grid()
    start, goal = (1.0, 1.0), (8.0, 4.2)
    p = plan_path(g, start, goal, robot_radius=R)
    assert isinstance(p, PlannedPath)
    np.testing.assert_array_equal(p.points[0], start)
    np.testing.assert_array_equal(p.points[-1], goal)
    exact = float(np.hypot(7.0, 3.2))
    assert abs(p.length_m - exact) <= 0.03 * exact
    assert p.length_m < 1.005 * exact  # string pulling removes the 8-connected staircase (+7 %)
    steps = np.hypot(*np.diff(p.points, axis=0).T)
    assert steps.max() <= RES + 1e-9
    assert p.cost >= p.length_m - 1e-6


def test_wall_with_gap_straight_through():
    wall = [(4.5, 0.0, 4.7, 2.2), (4.5, 3.2, 4.7, 5.2)]  # 1 m gap y in [2.2, 3.2]
    g = room_grid(wall)
    p = plan_path(g, (1.0, 1.1), (8.0, 4.3), robot_radius=R)  # the straight line crosses the gap at y ~ 2.7
    exact = float(np.hypot(7.0, 3.2))
    assert abs(p.length_m - exact) <= 0.03 * exact
    assert clearance(p.points, cell_polygons(g)) >= R


def test_wall_with_gap_detour_near_optimal_and_collision_free():
    wall = [(4.5, 0.0, 4.7, 3.6), (4.5, 4.6, 4.7, 5.2)]  # gap y in [3.6, 4.6]
    g = room_grid(wall)
    start, goal = (1.0, 1.0), (8.0, 1.0)
    p = plan_path(g, start, goal, inflation_radius=0.45, robot_radius=R)
    assert clearance(p.points, cell_polygons(g)) >= R
    # (the wall pieces extended beyond the room stand for the perimeter walls)
    wall_poly = unary_union([box(4.5, -20, 4.7, 3.6), box(4.5, 4.6, 4.7, 20)])
    # geometric optimum for a disk of radius R: a lower bound
    assert p.length_m >= visibility_shortest(start, goal, wall_poly.buffer(R, quad_segs=8))
    # the Nav2 cost is flat beyond the inflation radius, so the cost-optimal path rounds the corner
    # at that clearance: it is the optimum for a disk of radius inflation_radius (measured +0.6 %;
    # +5 % over the R-disk optimum on this map)
    exact = visibility_shortest(start, goal, wall_poly.buffer(0.45, quad_segs=8))
    assert abs(p.length_m - exact) <= 0.03 * exact
    # with a small inflation radius it approaches the R-disk optimum
    q = plan_path(g, start, goal, inflation_radius=0.2, robot_radius=R)
    assert q.length_m <= 1.03 * visibility_shortest(start, goal, wall_poly.buffer(R, quad_segs=8))
    assert clearance(q.points, cell_polygons(g)) >= R


def test_path_keeps_clearance_among_furniture():
    furniture = [(1.3, 1.05, 2.7, 1.75), (1.8, 1.9, 2.25, 2.35), (5.0, 3.0, 5.6, 4.2), (6.5, 0.8, 7.5, 1.6)]
    g = room_grid(furniture)
    p = plan_path(g, (0.8, 0.8), (8.3, 4.4), robot_radius=R)
    assert clearance(p.points, cell_polygons(g)) >= R


def test_errors_name_the_coordinates():
    g = room_grid([(4.0, 1.5, 5.0, 2.5)], unknown=[(7.0, 4.0, 7.5, 4.5)])
    with pytest.raises(PlanningError, match=r"start \(4\.50, 2\.00\).*obstacle.*0\.00 m < robot_radius"):
        plan_path(g, (4.5, 2.0), (8.0, 1.0), robot_radius=R)
    with pytest.raises(PlanningError, match=r"goal \(4\.50, 2\.60\).*nearest obstacle.*0\.\d\d m"):
        plan_path(g, (1.0, 1.0), (4.5, 2.6), robot_radius=R)  # 0.1 m from the box: inside the robot margin
    with pytest.raises(PlanningError, match=r"goal \(9\.50, 1\.00\) is outside the map"):
        plan_path(g, (1.0, 1.0), (9.5, 1.0), robot_radius=R)
    with pytest.raises(PlanningError, match=r"start \(-1\.00, 1\.00\) is outside"):
        plan_path(g, (-1.0, 1.0), (8.0, 1.0), robot_radius=R)
    with pytest.raises(PlanningError, match="unknown"):
        plan_path(g, (1.0, 1.0), (7.25, 4.25), robot_radius=R)
    walled = room_grid([(4.5, 0.0, 4.7, 5.2)])
    with pytest.raises(PlanningError, match=r"goal \(8\.00, 1\.00\) is unreachable from start \(1\.00, 1\.00\)"):
        plan_path(walled, (1.0, 1.0), (8.0, 1.0), robot_radius=R)
    narrow = room_grid([(4.5, 0.0, 4.7, 2.5), (4.5, 2.75, 4.7, 5.2)])  # 0.25 m gap < 2 R
    with pytest.raises(PlanningError, match="unreachable"):
        plan_path(narrow, (1.0, 1.0), (8.0, 1.0), robot_radius=R)


def test_unknown_lethal_switch_and_start_clearing():
    band = [(4.5, 0.0, 4.7, 5.2)]
    g = room_grid(unknown=band)
    with pytest.raises(PlanningError, match="unreachable"):
        plan_path(g, (1.0, 1.0), (8.0, 1.0), robot_radius=R)
    p = plan_path(g, (1.0, 1.0), (8.0, 1.0), unknown_is_lethal=False, robot_radius=R)
    assert abs(p.length_m - 7.0) < 0.05
    robot_blob = room_grid([(0.85, 0.85, 1.15, 1.15)])  # the robot itself seen by the overhead camera
    with pytest.raises(PlanningError, match="start"):
        plan_path(robot_blob, (1.0, 1.0), (8.0, 1.0), robot_radius=R)
    p = plan_path(robot_blob, (1.0, 1.0), (8.0, 1.0), clear_start_radius=0.3, robot_radius=R)
    np.testing.assert_array_equal(p.points[0], (1.0, 1.0))


def test_footprint_clearing_frees_exactly_the_cells_that_make_the_start_lethal():
    """A sensed cell under the robot's margin at the start (randobs seed 7's draws: 0.09 m < r)
    is cleared by the costmap's own lethal test; a start already clear plans cell for cell as
    before; a true obstacle farther out, or at the goal, still counts."""
    g = room_grid([(4.5, 0.0, 4.7, 3.0)])
    before = plan_path(g, (1.0, 1.0), (8.0, 1.0), robot_radius=R)
    assert footprint_cleared(g, (1.0, 1.0), R) is g
    after = plan_path(g, (1.0, 1.0), (8.0, 1.0), robot_radius=R, clear_footprint=True)
    np.testing.assert_array_equal(before.points, after.points)
    noisy = g.grid.copy()
    r, c = g.world_to_cell(np.array([1.09, 1.0]))  # one noise cell 0.09 m from the start
    noisy[r, c] = OCCUPIED
    far_r, far_c = g.world_to_cell(np.array([1.0, 1.5]))  # one 0.5 m away: outside the margin
    noisy[far_r, far_c] = OCCUPIED
    ng = OccupancyGrid(noisy, g.origin_xy, g.resolution)
    with pytest.raises(PlanningError, match="start .* inside an obstacle or its robot margin"):
        plan_path(ng, (1.0, 1.0), (8.0, 1.0), robot_radius=R)
    cleared = footprint_cleared(ng, (1.0, 1.0), R)
    changed = np.argwhere(cleared.grid != ng.grid)
    assert changed.tolist() == [[int(r), int(c)]] and cleared.grid[far_r, far_c] == OCCUPIED
    assert np.isfinite(inflated_costmap(cleared, R).cost[g.world_to_cell(np.array([1.0, 1.0]))])
    p = plan_path(ng, (1.0, 1.0), (8.0, 1.0), robot_radius=R, clear_footprint=True)
    np.testing.assert_array_equal(p.points[0], (1.0, 1.0))
    with pytest.raises(PlanningError, match="goal"):  # only the start is the robot's
        plan_path(ng, (8.0, 1.0), (1.0, 1.0), robot_radius=R, clear_footprint=True)


# ----------------------------------------------------------------------------- shortest path
def test_shortest_path_length_matches_exact_around_rectangle():
    rows, cols = 104, 184
    free = np.ones((rows, cols), bool)
    rect = (3.0, 1.0, 6.0, 4.0)  # aligned to cell edges: the blocked cells are exactly the rectangle
    free[int(rect[1] / RES) : int(rect[3] / RES), int(rect[0] / RES) : int(rect[2] / RES)] = False
    for start, goal in [((1.0, 2.5), (8.0, 2.0)), ((0.5, 0.3), (8.7, 4.9)), ((2.0, 4.6), (7.3, 0.4))]:
        exact = visibility_shortest(start, goal, box(*rect))
        ell = shortest_path_length(free, RES, (0.0, 0.0), start, goal)
        assert abs(ell - exact) <= 0.01 * exact, (start, goal, ell, exact)
    # open space: exactly the Euclidean distance, not the 8-connected length
    ell = shortest_path_length(np.ones((104, 184), bool), RES, (0.0, 0.0), (0.3, 0.3), (8.9, 3.9))
    assert abs(ell - np.hypot(8.6, 3.6)) < 1e-3


def test_shortest_path_length_errors():
    free = np.ones((20, 20), bool)
    free[:, 10] = False
    with pytest.raises(PlanningError, match="unreachable"):
        shortest_path_length(free, 0.1, (0.0, 0.0), (0.25, 0.25), (1.75, 0.25))
    with pytest.raises(PlanningError, match=r"start \(1\.05, 0\.25\)"):
        shortest_path_length(free, 0.1, (0.0, 0.0), (1.05, 0.25), (0.25, 0.25))
    with pytest.raises(PlanningError, match="goal"):
        shortest_path_length(free, 0.1, (0.0, 0.0), (0.25, 0.25), (5.0, 0.25))


# ----------------------------------------------------------------------------- RDP
def test_rdp_equals_shapely_on_random_polylines():
    rng = np.random.default_rng(7)
    for _ in range(40):
        n = int(rng.integers(3, 80))
        pts = np.cumsum(rng.normal(size=(n, 2)), axis=0)
        eps = float(rng.uniform(0.05, 2.0))
        idx = rdp_indices(pts, eps)
        assert idx[0] == 0 and idx[-1] == n - 1 and np.all(np.diff(idx) > 0)
        ref = np.asarray(LineString(pts).simplify(eps, preserve_topology=False).coords)
        np.testing.assert_allclose(pts[idx], ref)


def test_rdp_on_l_shaped_dense_path_and_headings():
    leg1 = np.stack([np.linspace(0, 3, 61), np.zeros(61)], 1)
    leg2 = np.stack([np.full(41, 3.0), np.linspace(0, 2, 41)], 1)[1:]
    pts = np.concatenate([leg1, leg2]) + np.random.default_rng(0).normal(scale=0.01, size=(101, 2))
    seg = segment_path(pts)
    assert isinstance(seg, Segmentation)
    np.testing.assert_array_equal(seg.breakpoints, [0, 60, 100])
    np.testing.assert_allclose(seg.headings, [0.0, np.pi / 2], atol=0.02)
    np.testing.assert_allclose(np.linalg.norm(seg.directions, axis=1), 1.0)
    theta, dirs = segment_headings(np.array([[0, 0], [1, 1], [1, 0], [0, 0]]), np.array([0, 1, 2, 3]))
    np.testing.assert_allclose(theta, [np.pi / 4, -np.pi / 2, np.pi])
    np.testing.assert_allclose(dirs, [[np.sqrt(0.5), np.sqrt(0.5)], [0, -1], [-1, 0]], atol=1e-12)
    assert list(rdp_indices(np.zeros((2, 2)))) == [0, 1]


def test_planned_path_segments_into_few_breakpoints():
    g = room_grid([(4.5, 0.0, 4.7, 3.6), (4.5, 4.6, 4.7, 5.2)])
    p = plan_path(g, (1.0, 1.0), (8.0, 1.0), robot_radius=R)
    seg = segment_path(p.points)
    assert 3 <= len(seg.breakpoints) <= 6
    assert seg.headings[0] > 0.3 and seg.headings[-1] < -0.3


# ----------------------------------------------------------------------------- waypoints
def _l_path():
    leg1 = np.stack([np.linspace(0, 3, 61), np.zeros(61)], 1)
    leg2 = np.stack([np.full(41, 3.0), np.linspace(0, 2, 41)], 1)[1:]
    return np.concatenate([leg1, leg2]), np.array([0, 60, 100])


def test_tracker_switches_at_corner_and_keeps_goal():
    pts, bp = _l_path()
    tr = ActiveWaypointTracker(pts, bp, switch_radius=0.4)
    wp, k = tr.update((0.0, 0.0))
    np.testing.assert_array_equal(wp, (3.0, 0.0))
    assert k == 0
    wp, k = tr.update((2.5, 0.1))  # 0.51 m from the corner, projection before it
    assert k == 0
    wp, k = tr.update((2.7, 0.0))  # within 0.4 m of the corner
    np.testing.assert_array_equal(wp, (3.0, 2.0))
    assert k == 1
    wp, k = tr.update((0.0, 0.0))  # going back never re-activates a passed waypoint
    assert k == 1
    wp, k = tr.update((3.0, 2.0))
    assert k == 1 and np.allclose(wp, (3.0, 2.0))  # the goal stays active


def test_tracker_switches_when_projection_passes_breakpoint():
    pts, bp = _l_path()
    tr = ActiveWaypointTracker(pts, bp, switch_radius=0.1)
    tr.update((2.0, 0.0))
    assert tr.segment_index == 0
    wp, k = tr.update((3.6, 0.5))  # cut the corner wide: 0.78 m away, but past it along the path
    assert k == 1 and np.allclose(wp, (3.0, 2.0))


def test_body_direction():
    np.testing.assert_allclose(body_direction((0, 0, 0), (2, 0)), (1, 0))
    np.testing.assert_allclose(body_direction((1, 1, np.pi / 2), (1, 3)), (1, 0), atol=1e-12)
    np.testing.assert_allclose(body_direction((1, 1, np.pi / 2), (2, 1)), (0, -1), atol=1e-12)
    np.testing.assert_allclose(body_direction((0, 0, np.pi), (-1, -1)), np.array([1, 1]) / np.sqrt(2), atol=1e-12)
    np.testing.assert_allclose(body_direction((0, 0, 0.3), (0, 0)), (1, 0))


def test_tracker_survives_progress_at_the_end_and_wandering_off():
    """Regression: a robot at or past the last path point once made the projection window empty."""
    from odg.planning.waypoints import ActiveWaypointTracker

    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    t = ActiveWaypointTracker(pts, np.array([0, 2]))
    for xy in ([2.5, 0.0], [5.0, 3.0], [-3.0, 0.0], [2.0, 0.0]):
        active, seg = t.update(xy)
        assert np.allclose(active, [2.0, 0.0]) and seg == 0
