"""People seen as people (docs/safety.md): dynamic cells from the onboard BEV alone, tracked at
constant velocity, and the discs a mover will sweep written into the BEV."""

from __future__ import annotations

import math

import numpy as np
import pytest

from odg.mapping.bev import OBSTACLE, BEVGrid, three_state
from odg.mapping.mover_tracking import MoverTracker, cluster_points
from odg.mapping.obstacle_memory import ObstacleMemory

RES, R, MARGIN = 0.05, 0.17, 0.05


def _arc(centre, radius=0.25, robot=(0.0, 0.0)):
    """The points of a disc's near half that a robot at ``robot`` sees (one every ~RES)."""
    c = np.asarray(centre, dtype=np.float64)
    facing = math.atan2(robot[1] - c[1], robot[0] - c[0])
    a = facing + np.linspace(-math.pi / 2, math.pi / 2, int(math.pi * radius / RES) + 1)
    return c + radius * np.stack([np.cos(a), np.sin(a)], axis=-1)


def test_clusters_are_single_linkage():
    pts = np.array([[0, 0], [0.1, 0], [0.2, 0], [1.0, 1.0], [1.05, 1.0]])
    got = sorted(sorted(c.tolist()) for c in cluster_points(pts, 0.15))
    assert got == [[0, 1, 2], [3, 4]]
    assert cluster_points(np.zeros((0, 2)), 0.15) == []


def test_a_walking_person_is_tracked_at_its_speed_and_predicted_ahead():
    tr = MoverTracker()
    for k in range(8):
        t = 0.25 * k
        tr.update(_arc((1.0 + 0.5 * t, 2.0), robot=(0.0, 0.0)), t)
    (m,) = tr.movers()
    assert m.v == pytest.approx([0.5, 0.0], abs=0.08)
    (centres, radius), = tr.predicted_centres(1.75)
    assert centres[0] == pytest.approx(m.xy, abs=1e-9)
    assert centres[-1][0] == pytest.approx(m.xy[0] + 2.0 * m.v[0], abs=1e-9)  # 2 s ahead
    assert 0.15 <= radius <= 0.4


def test_a_static_cluster_jittering_by_a_cell_is_no_mover():
    rng = np.random.default_rng(0)
    tr = MoverTracker()
    for k in range(12):
        tr.update(_arc((2.0, 1.0)) + rng.integers(-1, 2, size=2) * RES, 0.25 * k)
    assert tr.tracks and not tr.movers()


def test_a_track_unseen_for_max_age_is_dropped_and_a_far_cluster_starts_a_new_one():
    tr = MoverTracker(max_age_s=0.5)
    tr.update(_arc((1.0, 1.0)), 0.0)
    tr.update(_arc((3.0, 3.0)), 0.25)  # beyond the gate: a second track
    assert [t.id for t in tr.tracks] == [0, 1]
    tr.update(np.zeros((0, 2)), 1.0)
    assert tr.tracks == []


def test_bad_parameters_are_one_line():
    with pytest.raises(ValueError, match="movers.window_s must be > 0"):
        MoverTracker(window_s=0.0)
    with pytest.raises(ValueError, match="movers.gate_m must be > 0"):
        MoverTracker(gate_m=0)


def _frame(robot_pose, person_xy, extent=(3.0, 3.0, 3.0)) -> BEVGrid:
    """A BEV of open floor ahead of a robot with a person (a 0.25 m disc) at ``person_xy``."""
    fwd, half, back = extent
    rows, cols = int(round(2 * half / RES)), int(round((fwd + back) / RES))
    origin = (-back, -half)
    BX, BY = np.meshgrid(origin[0] + (np.arange(cols) + 0.5) * RES, origin[1] + (np.arange(rows) + 0.5) * RES)
    x, y, yaw = robot_pose
    wx, wy = x + math.cos(yaw) * BX - math.sin(yaw) * BY, y + math.sin(yaw) * BX + math.cos(yaw) * BY
    ahead = (BX > 0.3) & (np.hypot(BX, BY) < fwd) & (np.abs(np.arctan2(BY, BX)) < math.radians(35))
    d = np.hypot(wx - person_xy[0], wy - person_xy[1])
    obstacle = ahead & (np.abs(d - 0.25) < RES * 0.75)
    floor = ahead & (d > 0.25 + RES)
    return BEVGrid(three_state(floor, obstacle, R + MARGIN, RES), RES, origin, floor=floor, obstacle_raw=obstacle)


@pytest.mark.parametrize("quiet_s", [None, 2.0])
def test_memory_tracks_a_crossing_person_and_blocks_where_they_will_be(quiet_s):
    """A robot at rest facing +x; a person crosses 1.5 m ahead from y = -0.8 toward +y at 0.5 m/s
    (with ``quiet_s`` too: the floor a person steps onto held no obstacle before)."""
    pose = (0.0, 0.0, 0.0)
    results = {}
    for movers in (None, {"quiet_s": quiet_s}):
        mem = ObstacleMemory(memory_s=10.0, size_m=12.0, margin=MARGIN, movers=movers)
        mem.reset(pose)
        for k in range(7):
            t = 0.25 * k
            bev = mem.update(_frame(pose, (1.5, -0.8 + 0.5 * t)), pose, t, R)
        results[movers is None] = bev
        if movers is not None:
            (m,) = mem.movers.movers()
            assert m.v == pytest.approx([0.0, 0.5], abs=0.1)
            assert len(mem.dynamic_xy) > 0
    ahead = np.array([[1.5, 0.7]])  # the person is at y ~ 0.0 now; 1.4 s later at 0.7
    assert results[True].lookup(ahead)[0] != OBSTACLE  # without tracking: only where they are and were
    assert results[False].lookup(ahead)[0] == OBSTACLE


def _flicker(robot_pose, k: int) -> BEVGrid:
    """A static disc 1.5 m ahead whose visible face falls one cell farther out every other frame
    (a face point leaving its edge cell and coming back as the viewpoint moves)."""
    bev = _frame(robot_pose, (1.5, 0.0))
    if k % 2:
        bev = _frame(robot_pose, (1.5, 0.0))
        bx, by = bev.cell_centres()
        d = np.hypot(bx - 1.5, by)
        ahead = bev.floor | bev.obstacle_raw
        obstacle, floor = ahead & (np.abs(d - 0.30) < RES * 0.75), ahead & (d > 0.30 + RES)
        bev = BEVGrid(three_state(floor, obstacle, R + MARGIN, RES), RES, bev.origin_xy, floor=floor,
                      obstacle_raw=obstacle)
    return bev


def test_quiet_s_drops_the_flickering_edge_of_a_static_obstacle():
    pose = (0.0, 0.0, 0.0)
    counts = {}
    for quiet_s in (None, 2.0):
        mem = ObstacleMemory(memory_s=10.0, size_m=12.0, margin=MARGIN, movers={"quiet_s": quiet_s})
        mem.reset(pose)
        counts[quiet_s] = []
        for k in range(8):
            mem.update(_flicker(pose, k), pose, 0.25 * k, R)
            counts[quiet_s].append(len(mem.dynamic_xy))
    assert counts[None][1] > 0 and counts[2.0][1] == counts[None][1]  # the first flip: never an obstacle before
    assert min(counts[None][3::2]) > 0  # without quiet_s the edge reads as dynamic at every return
    assert max(counts[2.0][2:]) == 0
    with pytest.raises(ValueError, match="movers.quiet_s must be > 0"):
        MoverTracker(quiet_s=0.0)


def test_yield_waits_only_without_a_heading_and_with_a_mover_near():
    from odg.control.execution import Execution
    from odg.errors import OdgError

    ex = Execution(sample="aligned", heading="selected", yield_m=1.0)
    near, far = np.array([[0.8, 0.2]]), np.array([[2.5, 0.0]])
    assert ex.yields(True, near)
    assert not ex.yields(False, near)  # a heading exists: take it
    assert not ex.yields(True, far) and not ex.yields(True, np.zeros((0, 2))) and not ex.yields(True, None)
    assert not Execution().yields(True, near)  # off by default
    with pytest.raises(OdgError, match="execution.yield_m must be > 0"):
        Execution(yield_m=0.0)


def test_memory_bev_carries_the_movers_in_the_body_frame():
    pose = (0.0, 0.0, math.pi / 2)  # facing +y: body x = world y
    mem = ObstacleMemory(memory_s=10.0, size_m=12.0, margin=MARGIN, movers={})
    mem.reset(pose)
    for k in range(7):
        t = 0.25 * k
        bev = mem.update(_frame(pose, (-0.8 + 0.5 * t, 1.5)), pose, t, R)  # crossing 1.5 m ahead toward +x
    (xy,) = bev.movers_xy
    assert xy[0] == pytest.approx(1.5, abs=0.15)  # ahead
    assert xy[1] == pytest.approx(-(-0.8 + 0.5 * 1.5), abs=0.2)  # world +x is body -y
    plain = ObstacleMemory(memory_s=10.0, size_m=12.0, margin=MARGIN)
    plain.reset(pose)
    assert plain.update(_frame(pose, (0.0, 1.5)), pose, 0.0, R).movers_xy is None
