"""Back-projection, occupancy grid, overhead mapping (§3.1) and BEV grid (§3.3.2)."""

import numpy as np
import pytest
from helpers_depth import box_mask, down_calibration, forward_calibration, render_depth, room_walls

from odg.errors import DepthError
from odg.mapping.backproject import backproject
from odg.mapping.bev import FREE as BFREE
from odg.mapping.bev import OBSTACLE, UNKNOWN as BUNKNOWN
from odg.mapping.bev import BEVGrid, traversability_bev
from odg.mapping.camera import PinholeIntrinsics
from odg.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from odg.mapping.overhead import overhead_occupancy

RES = 0.05
R = 0.17  # the robot radius (conf/robot/turtlebot4.yaml)
OVERHEAD = PinholeIntrinsics.from_hfov(640, 480, 90)
ONBOARD = PinholeIntrinsics.from_hfov(160, 120, 70)

# Boxes with edges through cell centres (half-cell offsets) so the true footprint is unambiguous
# at the cell level, spaced > 3 cells apart (a 3x3 closing legitimately bridges 2-cell gaps).
BOXES = [
    (1.325, 1.075, 2.725, 1.775, 0.75),  # table
    (2.075, 2.125, 2.525, 2.575, 0.9),  # chair
    (5.025, 3.025, 5.625, 4.225, 1.8),  # cabinet
    (7.975, 0.375, 8.275, 0.675, 0.4),  # bin
    (6.525, 0.825, 7.525, 1.625, 0.5),  # low box
]
# (camera xyz, tilt about x, tilt about y): straight down and tilted by 15 degrees, all boxes seen
POSES = [((4.6, 2.6, 6.0), 0.0, 0.0), ((4.6, 1.0, 6.0), 15.0, 0.0), ((6.2, 2.6, 6.0), 0.0, 15.0)]


def iou(a, b):
    return (a & b).sum() / (a | b).sum()


def _overhead(pose, boxes=BOXES, **kw):
    xyz, tx, ty = pose
    cal = down_calibration(xyz, tx, ty)
    depth = render_depth(OVERHEAD, cal, boxes)
    return depth, cal, overhead_occupancy(depth, OVERHEAD, cal, bounds=(0, 0, 9.2, 5.2), **kw)


# ----------------------------------------------------------------------------- backprojection
def test_backproject_straight_down_floor_and_box_heights():
    cal = down_calibration((4.6, 2.6, 6.0))
    depth = render_depth(OVERHEAD, cal, [(4.0, 2.0, 5.0, 3.0, 0.75)])
    pts = backproject(depth, OVERHEAD, cal)
    assert pts.shape == (640 * 480, 3)
    on_box = (np.abs(pts[:, 0] - 4.5) < 0.45) & (np.abs(pts[:, 1] - 2.5) < 0.45)
    np.testing.assert_allclose(pts[on_box, 2], 0.75, atol=1e-4)
    far = (np.abs(pts[:, 0] - 4.5) > 1.5) | (np.abs(pts[:, 1] - 2.5) > 1.5)
    np.testing.assert_allclose(pts[far, 2], 0.0, atol=1e-4)
    # image x -> +x, image y (down) -> -y: the top-left pixel maps to small x, large y
    assert pts[0, 0] < 4.6 and pts[0, 1] > 2.6


@pytest.mark.parametrize("tilt", [(15.0, 0.0), (0.0, -15.0), (10.0, 12.0)])
def test_backproject_tilted_floor_is_level(tilt):
    cal = down_calibration((4.6, 2.6, 5.0), *tilt)
    pts = backproject(render_depth(OVERHEAD, cal), OVERHEAD, cal)
    np.testing.assert_allclose(pts[:, 2], 0.0, atol=1e-4)


def test_backproject_drops_invalid_pixels_and_strides():
    cal = down_calibration((0.0, 0.0, 3.0))
    depth = np.full((480, 640), 3.0, dtype=np.float32)
    depth[0, :5] = [np.nan, np.inf, 0.0, -1.0, 0.2]  # NaN, inf, zero, negative, below d_min
    depth[1, :2] = [8.5, -np.inf]
    pts = backproject(depth, OVERHEAD, cal)
    assert pts.shape[0] == 640 * 480 - 7
    assert np.isfinite(pts).all()
    assert backproject(depth, OVERHEAD, cal, stride=4).shape[0] == 160 * 120 - 2  # (0,0), (0,4)
    with pytest.raises(ValueError, match="shape"):
        backproject(depth[:10], OVERHEAD, cal)


# ----------------------------------------------------------------------------- grid
def test_grid_coordinates_extent_and_npz(tmp_path):
    g = OccupancyGrid(np.zeros((4, 6), np.int8), origin_xy=(1.0, -2.0), resolution=0.5)
    assert g.shape == (4, 6)
    assert g.extent == (1.0, 4.0, -2.0, 0.0)
    r, c = g.world_to_cell(np.array([[1.01, -1.99], [3.99, -0.01], [2.3, -1.2]]))
    np.testing.assert_array_equal(r, [0, 3, 1])
    np.testing.assert_array_equal(c, [0, 5, 2])
    np.testing.assert_allclose(g.cell_to_world(r, c)[2], [2.25, -1.25])
    assert g.contains((1.0, -2.0)) and not g.contains((4.0, -1.0))
    np.testing.assert_array_equal(g.contains(np.array([[0.9, -1.0], [2.0, -1.0]])), [False, True])
    g.grid[1, 2] = OCCUPIED
    g.grid[0, 0] = UNKNOWN
    g.save_npz(tmp_path / "m.npz")
    with np.load(tmp_path / "m.npz") as f:
        assert set(f.files) == {"grid", "origin_xy", "resolution"}
    h = OccupancyGrid.load_npz(tmp_path / "m.npz")
    np.testing.assert_array_equal(h.grid, g.grid)
    assert h.grid.dtype == np.int8 and h.origin_xy == g.origin_xy and h.resolution == 0.5


# ----------------------------------------------------------------------------- overhead
@pytest.mark.parametrize("pose", POSES, ids=["straight", "tilt_x15", "tilt_y15"])
def test_overhead_iou_with_true_footprints(pose):
    _, _, g = _overhead(pose)
    assert g.shape == (104, 184) and g.origin_xy == (0.0, 0.0)
    truth = box_mask(g.shape, g.origin_xy, RES, BOXES)
    assert iou(g.grid == OCCUPIED, truth) >= 0.95  # measured 0.984: the opening clips corners
    # the open floor far from the boxes is free
    assert g.grid[5, 90] == FREE and g.grid[95, 20] == FREE


@pytest.mark.parametrize("pose", POSES[:2], ids=["straight", "tilt_x15"])
def test_overhead_generic_placement_within_one_cell(pose):
    """Boxes at arbitrary sub-cell offsets: every footprint cell is occupied and every occupied
    cell is within one cell of a footprint (the unavoidable half-covered boundary ring)."""
    boxes = [(1.31, 1.07, 2.71, 1.77, 0.75), (5.013, 3.041, 5.617, 4.236, 1.8), (6.52, 0.83, 7.52, 1.63, 0.5)]
    _, _, g = _overhead(pose, boxes)
    truth = box_mask(g.shape, g.origin_xy, RES, boxes)
    occ = g.grid == OCCUPIED
    assert (occ & truth).sum() >= 0.97 * truth.sum()
    grown = box_mask(g.shape, g.origin_xy, RES, [(a - RES, b - RES, c + RES, d + RES, h) for a, b, c, d, h in boxes])
    assert (occ & ~grown).sum() <= 0.01 * occ.sum()
    assert iou(occ, truth) >= 0.8


def test_overhead_default_bounds_snapped_and_walls_occupied():
    cal = down_calibration((4.6, 2.6, 6.0))
    depth = render_depth(OVERHEAD, cal, BOXES + room_walls())
    g = overhead_occupancy(depth, OVERHEAD, cal)
    ox, oy = g.origin_xy
    assert abs(ox / RES - round(ox / RES)) < 1e-6 and abs(oy / RES - round(oy / RES)) < 1e-6
    x0, x1, y0, y1 = g.extent  # the walls hide everything outside the room
    assert x0 <= 0 and x1 >= 9.2 and y0 <= 0 and y1 >= 5.2
    r, c = g.world_to_cell(np.array([[4.6, 2.6], [4.6, -0.02], [-0.02, 2.6]]))
    assert list(g.grid[r, c]) == [FREE, OCCUPIED, OCCUPIED]  # centre, south wall, west wall


def test_overhead_ignores_invalid_pixels():
    depth, cal, _ = _overhead(POSES[1])
    rng = np.random.default_rng(0)
    bad = rng.random(depth.shape) < 0.2
    depth[bad] = rng.choice(np.array([np.nan, np.inf, 0.0, -np.inf], dtype=np.float32), bad.sum())
    g = overhead_occupancy(depth, OVERHEAD, cal, bounds=(0, 0, 9.2, 5.2))
    assert iou(g.grid == OCCUPIED, box_mask(g.shape, g.origin_xy, RES, BOXES)) >= 0.85


def test_overhead_despeckles_isolated_points():
    speck = (3.0, 3.0, 3.04, 3.04, 0.5)  # 4 cm pole: at most a cell or two, removed by the opening
    _, _, g = _overhead(POSES[0], BOXES + [speck])
    r, c = g.world_to_cell(np.array([3.02, 3.02]))
    assert g.grid[r - 1 : r + 2, c - 1 : c + 2].max() < OCCUPIED
    assert iou(g.grid == OCCUPIED, box_mask(g.shape, g.origin_xy, RES, BOXES)) >= 0.85


def test_overhead_all_invalid_raises_depth_error():
    cal = down_calibration((4.6, 2.6, 6.0))
    depth = np.full((480, 640), np.nan, dtype=np.float32)
    depth[::2] = 0.0
    with pytest.raises(DepthError, match="no valid pixel"):
        overhead_occupancy(depth, OVERHEAD, cal)


# ----------------------------------------------------------------------------- BEV
def _bev(boxes, **kw):
    cal = forward_calibration((0.1, 0.0, 0.25))
    depth = render_depth(ONBOARD, cal, boxes)
    return depth, cal, traversability_bev(depth, ONBOARD, cal, **{"robot_radius": R, **kw})


def test_bev_geometry_and_states():
    box = (1.4, -0.3, 1.7, 0.3, 0.5)
    _, _, b = _bev([box])
    assert isinstance(b, BEVGrid) and b.shape == (120, 70) and b.origin_xy == (-0.5, -3.0)
    assert b.extent == (-0.5, 3.0, -3.0, 3.0)
    look = lambda x, y: int(b.lookup(np.array([x, y])))  # noqa: E731
    assert look(1.45, 0.0) == OBSTACLE  # observed face
    assert look(1.25, 0.0) == OBSTACLE  # inflated by robot radius + margin (0.22 m)
    assert look(1.45, 0.45) == OBSTACLE  # ... around the corner too
    assert look(1.05, 0.0) == BFREE  # observed floor in front of it
    assert look(0.9, 0.5) == BFREE and look(1.05, 0.6) == BFREE
    assert look(2.2, 0.0) == BUNKNOWN  # occlusion shadow
    assert look(0.0, 0.0) == BUNKNOWN  # under the robot / below the field of view
    assert look(1.0, 2.9) == BUNKNOWN  # outside the field of view
    assert look(10.0, 0.0) == BUNKNOWN  # off the grid


def test_bev_ignores_invalid_and_all_invalid_is_unknown():
    depth, cal, ref = _bev([(1.4, -0.3, 1.7, 0.3, 0.5)])
    noisy = depth.copy()
    noisy[::3, ::2] = np.nan
    noisy[1::7] = np.inf
    noisy[2::11] = 0.0
    b = traversability_bev(noisy, ONBOARD, cal, robot_radius=R)
    assert (b.states == OBSTACLE).sum() > 0.9 * (ref.states == OBSTACLE).sum()
    assert int(b.lookup(np.array([1.05, 0.0]))) == BFREE
    empty = traversability_bev(np.full_like(depth, np.nan), ONBOARD, cal, robot_radius=R)
    assert (empty.states == BUNKNOWN).all()


def test_bev_low_kerb_counts_as_floor():
    # a 5 cm slab is below tau_f = 0.08 m: floor, not obstacle
    _, _, b = _bev([(1.0, -0.3, 1.3, 0.3, 0.05)])
    assert (b.states == OBSTACLE).sum() == 0
    assert int(b.lookup(np.array([1.1, 0.0]))) == BFREE
