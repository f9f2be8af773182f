"""PyBullet world (odg/sim/world.py): contacts, pushing, odometry, overhead mapping vs ground truth,
onboard frames and their BEV."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from odg.eval.episode import build_map
from odg.mapping.bev import OBSTACLE, FREE as BEV_FREE, traversability_bev
from odg.mapping.grid import OCCUPIED
from odg.mapping.overhead import overhead_occupancy
from odg.sim.groundtruth import footprint_mask, scene_grid
from odg.sim.layout import Obstacle, load_layout_file, parse_layout
from odg.sim.odometry import Odometry
from odg.mapping.camera import PinholeIntrinsics
from odg.sim.world import World, layout_overhead_pose

ROOT = Path(__file__).resolve().parents[1]

TINY = {
    "name": "tiny3",
    "room": {"size": [3.0, 3.0], "wall_height": 1.5},
    "furniture": [{"kind": "box", "center": [1.5, 1.5], "size": [0.4, 0.4], "height": 0.5}],
    "paths": [{"start": [0.5, 0.5, 0], "goal": [2.5, 2.5]}],
}


@pytest.fixture()
def world():
    w = World(parse_layout(TINY, source="tiny3"))
    yield w
    w.close()


def test_robot_stopped_by_fixed_box(world):
    # box spans x in [1.3, 1.7] at y = 1.5; robot r = 0.17 driven straight at it
    world.spawn_robot(0.7, 1.5, 0.0)
    touched = set()
    for _ in range(12):  # 3 s at 0.3 m/s would carry it 0.9 m, through the box
        res = world.step(0.3, 0.0, 0.25)
        touched |= res.touched
    box_ids = set(world.static_bodies[4:])  # the first four static bodies are the walls
    assert touched & box_ids, f"no contact with the box recorded: {touched}"
    x, y, _ = world.true_pose()
    assert x < 1.3 - 0.17 + 0.03, f"robot passed into the box: x = {x:.3f}"
    assert x > 1.3 - 0.17 - 0.1, f"robot stopped too early: x = {x:.3f}"
    assert abs(y - 1.5) < 0.05


def test_robot_pushes_light_post_map_obstacle(world):
    world.spawn_robot(0.4, 0.6, 0.0)
    obst = Obstacle("box", (1.0, 0.6), 0.4, size=(0.3, 0.3))
    world.add_post_map_obstacles([obst])
    oid = world.movable_bodies[0]
    before = np.array(world.bc.getBasePositionAndOrientation(oid)[0])
    touched = set()
    for _ in range(12):
        touched |= world.step(0.3, 0.0, 0.25).touched
    after = np.array(world.bc.getBasePositionAndOrientation(oid)[0])
    assert oid in touched
    assert after[0] - before[0] > 0.2, f"obstacle moved only {after[0] - before[0]:.3f} m"
    assert world.true_pose()[0] > 0.4 + 0.5  # the robot kept going while pushing


def test_forward_motion_and_odometry(world):
    start = np.array([0.5, 2.5, 0.0])
    world.spawn_robot(*start)
    odo = Odometry(start)
    res = world.step(0.3, 0.0, 1.0)
    assert not res.touched
    odo.integrate(res.increments)
    pose = world.true_pose()
    moved = math.hypot(*(pose[:2] - start[:2]))
    assert moved == pytest.approx(0.3, abs=0.02)
    assert np.hypot(*(odo.pose[:2] - pose[:2])) < 0.01
    # a turning arc too
    res = world.step(0.2, 0.8, 1.0)
    odo.integrate(res.increments)
    pose = world.true_pose()
    assert np.hypot(*(odo.pose[:2] - pose[:2])) < 0.01
    assert abs((odo.pose[2] - pose[2] + math.pi) % (2 * math.pi) - math.pi) < math.radians(1)
    assert abs(pose[2]) == pytest.approx(0.8, abs=0.08)


def top_in_view(layout, obstacle, cam: int = 0) -> bool:
    """Whether the top face of ``obstacle`` projects wholly into overhead camera ``cam``'s image."""
    spec = layout.overhead_cameras[cam]
    pos, R = layout_overhead_pose(layout, cam)
    intr = PinholeIntrinsics.from_hfov(spec.width, spec.height_px, spec.hfov_deg)
    fp = obstacle.footprint()
    X = np.column_stack([fp, np.full(len(fp), obstacle.height)])
    q = (X - pos) @ R  # optical-frame coordinates (R maps optical -> world)
    u = intr.fx * q[:, 0] / q[:, 2] + intr.cx
    v = intr.fy * q[:, 1] / q[:, 2] + intr.cy
    return bool(np.all(q[:, 2] > 0) and np.all((u >= 0) & (u <= intr.width) & (v >= 0) & (v <= intr.height)))


def _occupied_iou(layout, rim: float = 0.15, only_in_view: bool = True) -> float:
    with World(layout) as w:
        _, grid = build_map(w, overhead_occupancy)
    truth = scene_grid(layout)
    W, D = layout.room.size
    res = grid.resolution
    xs = np.arange(rim + res / 2, W - rim, res)
    ys = np.arange(rim + res / 2, D - rim, res)
    pts = np.stack(np.meshgrid(xs, ys), -1).reshape(-1, 2)
    r, c = grid.world_to_cell(pts)
    rt, ct = truth.world_to_cell(pts)
    m = grid.grid[r, c] == OCCUPIED
    t = truth.grid[rt, ct] == OCCUPIED
    if only_in_view:  # leave out furniture whose top the camera cannot see (a camera placed by hand may not)
        hidden = [o for o in layout.furniture if not top_in_view(layout, o)]
        if hidden:
            drop = footprint_mask(hidden, truth.grid.shape, truth.origin_xy, truth.resolution)[rt, ct]
            m, t = m[~drop], t[~drop]
    assert t.sum() > 100
    return float((m & t).sum() / (m | t).sum())


NOOBS = load_layout_file(ROOT / "conf" / "env" / "noobs.yaml")


def test_overhead_map_matches_ground_truth():
    # from straight above, tables and chairs are occupied over their whole footprint
    iou = _occupied_iou(NOOBS, only_in_view=False)
    assert iou >= 0.85, iou


def test_overhead_map_with_a_high_camera_sees_everything():
    node = yaml.safe_load((ROOT / "conf" / "env" / "noobs.yaml").read_text())
    node["overhead_camera"] = {"height": 7.0}
    lay = parse_layout(node, source="noobs_high")
    assert all(top_in_view(lay, o) for o in lay.furniture)
    assert _occupied_iou(lay, only_in_view=False) >= 0.85


def test_auto_overhead_camera_sees_every_furniture_top():
    hidden = [(o.kind, o.center) for o in NOOBS.furniture if not top_in_view(NOOBS, o)]
    assert not hidden, f"tops outside the auto overhead camera's view: {hidden}"


def test_overhead_map_tilted_camera():
    node = yaml.safe_load((ROOT / "conf" / "env" / "noobs.yaml").read_text())
    node["overhead_camera"] = {"tilt_deg": [10, 0]}  # auto height
    lay = parse_layout(node, source="noobs_tilted")
    assert lay.overhead_cameras[0].tilt_deg == (10.0, 0.0)
    iou = _occupied_iou(lay)
    assert iou >= 0.85, iou


def test_onboard_frame_and_bev_of_box_ahead():
    node = dict(TINY, furniture=[{"kind": "box", "center": [1.7, 1.5], "size": [0.4, 0.4], "height": 0.5}])
    with World(parse_layout(node, source="tiny3_bev")) as w:
        w.spawn_robot(0.5, 1.5, 0.0)  # the box's near face is 1.0 m ahead of the robot centre
        f = w.onboard_frame()
    assert f.rgb.shape == (120, 160, 3) and f.rgb.dtype == np.uint8
    assert f.depth.depth.shape == (120, 160)
    assert np.isfinite(f.depth.depth).mean() > 0.95
    assert f.rgb.std() > 5  # not a blank image
    bev = traversability_bev(f.depth.depth, f.depth.intrinsics, f.depth.calibration, robot_radius=0.17)
    # the centre line (body y = 0) ahead of the robot
    xs = np.arange(0.3, 2.0, bev.resolution) + bev.resolution / 2
    states = bev.lookup(np.stack([xs, np.zeros_like(xs)], 1))
    first_obst = xs[np.argmax(states == OBSTACLE)]
    assert (states == OBSTACLE).any()
    # the face at 1.0 m, inflated by robot radius + margin (0.22 m)
    assert 0.7 <= first_obst <= 1.05, first_obst
    assert (states[(xs > 0.55) & (xs < 0.7)] == BEV_FREE).any()  # floor in front is free
    # off to the side at 1 m ahead: the box is only 0.4 m wide
    side = bev.lookup(np.array([[1.1, 0.6], [1.1, -0.6]]))
    assert not (side == OBSTACLE).any()
