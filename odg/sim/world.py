"""PyBullet world built from a :class:`~odg.sim.layout.Layout` (the only pybullet user).

The world runs headless (``DIRECT``) and renders with TinyRenderer, which is fast for the small
frames used here (160x120 in a few ms). Walls and furniture are static bodies; post-map
obstacles are light movable bodies the robot can push; the robot is a cylinder driven by
velocity commands through the physics engine, and every contact of it with anything but the
floor counts as a collision.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from odg.sim._quiet import bullet_client, pybullet as p, pybullet_data

from odg.mapping.camera import FloorCalibration, PinholeIntrinsics, calibration_from_pose
from odg.sim.layout import ROUND_KINDS, Layout, Obstacle, OverheadCameraSpec

DEFAULT_COLORS = {
    "table": (0.55, 0.35, 0.2),
    "chair": (0.15, 0.25, 0.6),
    "bin": (0.2, 0.55, 0.25),
    "box": (0.8, 0.55, 0.15),
    "cabinet": (0.5, 0.5, 0.55),
}
WALL_COLOR = (0.85, 0.83, 0.78)


CLEARANCE_PROBE_M = 1.0  # closest-approach queries look this far (beyond: inf)
MOVER_PROBE_M = 5.0  # ... and this far for moving obstacles (odg/sim/movers.py)


@dataclass(frozen=True)
class BodyInfo:
    """What a body is: ``name`` (``wall_2``, ``table_0``, ``post_map_1:box``), ``kind``
    (``wall`` | ``furniture`` | ``post_map_obstacle`` | ``moving_obstacle``) and its index within
    that kind (a moving obstacle is ``moving_0:person``)."""

    name: str
    kind: str
    index: int


@dataclass(frozen=True)
class DepthFrame:
    """A depth image (metres, planar z) with the camera model that produced it."""

    depth: np.ndarray
    intrinsics: PinholeIntrinsics
    calibration: FloorCalibration


@dataclass(frozen=True)
class OnboardFrame:
    rgb: np.ndarray  # (H, W, 3) uint8
    depth: DepthFrame  # calibration in the robot body frame


@dataclass(frozen=True)
class OnboardCameraSpec:
    """OAK-D-like forward camera: mounted at the front of the body, pitched slightly down so
    the floor close ahead is in view of the traversability map."""

    width: int = 160
    height: int = 120
    hfov_deg: float = 70.0
    mount_xyz: tuple[float, float, float] = (0.18, 0.0, 0.25)
    pitch_deg: float = 10.0
    near: float = 0.05
    far: float = 12.0


@dataclass(frozen=True)
class RobotSpec:
    """Differential drive body (default: the TurtleBot 4).

    ``radius`` is the disc the stack plans, inflates and checks with (planner, BEV, replanner,
    the true-scene raster of l). ``footprint`` (length along x, width; m) makes the simulated body
    a box of that size instead of the ``radius`` cylinder, so contacts are the box's: the disc is
    then a planning parameter, not the body (conf/robot/jackal_box.yaml)."""

    radius: float = 0.17
    height: float = 0.35
    mass: float = 3.3
    max_v: float = 0.31
    max_w: float = 1.9
    footprint: tuple[float, float] | None = None

    def __post_init__(self):
        if self.footprint is not None:  # Hydra passes a ListConfig; keep the spec hashable
            object.__setattr__(self, "footprint", tuple(float(v) for v in self.footprint))


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


# optical axes (x right, y down, z forward) expressed in a frame whose x is "forward"
_BODY_FROM_OPTICAL = np.array([[0.0, 0, 1], [-1, 0, 0], [0, -1, 0]])
# optical axes of a camera looking straight down with image "up" = world +y
_DOWN_FROM_OPTICAL = np.array([[1.0, 0, 0], [0, -1, 0], [0, 0, -1]])


def overhead_pose(spec: OverheadCameraSpec, room_size: tuple[float, float],
                  max_height: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Camera centre (x, y, H) and R_world_from_optical of an overhead camera. A spec without a
    height is placed high enough that its view covers the whole room, up to the top of the
    tallest furniture (``max_height``) at the walls, with a 5 % margin."""
    intr = PinholeIntrinsics.from_hfov(spec.width, spec.height_px, spec.hfov_deg)
    xy = spec.position if spec.position is not None else (room_size[0] / 2, room_size[1] / 2)
    R = _rot_x(math.radians(spec.tilt_deg[0])) @ _rot_y(math.radians(spec.tilt_deg[1])) @ _DOWN_FROM_OPTICAL
    if spec.height is not None:
        H = spec.height
    else:
        half_w = max(xy[0], room_size[0] - xy[0])
        half_d = max(xy[1], room_size[1] - xy[1])
        tan_h = (spec.width / 2) / intr.fx
        tan_v = (spec.height_px / 2) / intr.fy
        H = 1.05 * max(half_w / tan_h, half_d / tan_v) + max_height + 0.1
        H += 1.0 * max(abs(spec.tilt_deg[0]), abs(spec.tilt_deg[1])) / 10.0
    return np.array([xy[0], xy[1], H]), R


def layout_overhead_pose(layout: Layout, index: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """:func:`overhead_pose` of a layout's overhead camera ``index`` (auto height sees the top
    of its tallest furniture)."""
    top = max([f.height for f in layout.furniture], default=0.0)
    return overhead_pose(layout.overhead_cameras[index], layout.room.size, max_height=top)


class World:
    """A PyBullet scene of one layout. Use as a context manager or call :meth:`close`."""

    def __init__(
        self,
        layout: Layout,
        robot: RobotSpec = RobotSpec(),
        onboard: OnboardCameraSpec = OnboardCameraSpec(),
        physics_hz: float = 60.0,
        randomize_colors: np.random.Generator | None = None,
    ):
        self.layout = layout
        self.robot_spec = robot
        self.onboard_spec = onboard
        self.physics_dt = 1.0 / physics_hz
        self._rng_colors = randomize_colors
        self.bc = bullet_client()
        self.bc.setAdditionalSearchPath(pybullet_data.getDataPath())
        self.bc.setGravity(0, 0, -9.81)
        self.bc.setTimeStep(self.physics_dt)
        self.floor = self.bc.loadURDF("plane.urdf", useFixedBase=True)
        self.static_bodies: list[int] = []
        self.movable_bodies: list[int] = []
        self.post_map_groups: list[list[int]] = []  # body ids of each post-map obstacle, in order
        self._post_map_group_of: dict[int, int] = {}  # body id -> its index in post_map_groups
        self.bodies: dict[int, BodyInfo] = {}  # every body the robot can touch: name and kind
        self.robot_id: int | None = None
        self.movers: list = []  # (Mover, body id) of each moving obstacle (odg/sim/movers.py)
        self.time_s = 0.0  # physics time stepped so far (the movers' clock)
        self._build_walls()
        for i, f in enumerate(layout.furniture):
            ids = self._add_obstacle(f, mass=0.0)
            self.static_bodies += ids
            self.bodies.update({b: BodyInfo(f"{f.kind}_{i}", "furniture", i) for b in ids})
        self._onboard_intr = PinholeIntrinsics.from_hfov(onboard.width, onboard.height, onboard.hfov_deg)
        R_body = _rot_y(math.radians(onboard.pitch_deg)) @ _BODY_FROM_OPTICAL
        self._onboard_R_body = R_body
        self._onboard_calib = calibration_from_pose(np.array(onboard.mount_xyz), R_body)
        self._onboard_proj = self.bc.computeProjectionMatrixFOV(
            fov=self._onboard_intr.vfov_deg, aspect=onboard.width / onboard.height,
            nearVal=onboard.near, farVal=onboard.far,
        )

    # ------------------------------------------------------------------ construction
    def _color(self, kind: str, given) -> tuple[float, float, float, float]:
        if given is not None:
            return (*given, 1.0)
        if self._rng_colors is not None:
            return (*self._rng_colors.uniform(0.1, 0.95, 3), 1.0)
        return (*DEFAULT_COLORS.get(kind, (0.6, 0.6, 0.6)), 1.0)

    def _box(self, center_xyz, half_extents, yaw: float, rgba, mass: float) -> int:
        col = self.bc.createCollisionShape(p.GEOM_BOX, halfExtents=list(half_extents))
        vis = self.bc.createVisualShape(p.GEOM_BOX, halfExtents=list(half_extents), rgbaColor=list(rgba))
        orn = self.bc.getQuaternionFromEuler([0, 0, yaw])
        return self.bc.createMultiBody(mass, col, vis, list(center_xyz), orn)

    def _build_walls(self) -> None:
        W, D = self.layout.room.size
        t, h = self.layout.room.wall_thickness, self.layout.room.wall_height
        rgba = self._color("wall", None) if self._rng_colors is not None else (*WALL_COLOR, 1.0)
        for cx, cy, hx, hy in (
            (W / 2, -t / 2, W / 2 + t, t / 2), (W / 2, D + t / 2, W / 2 + t, t / 2),
            (-t / 2, D / 2, t / 2, D / 2), (W + t / 2, D / 2, t / 2, D / 2),
        ):
            b = self._box((cx, cy, h / 2), (hx, hy, h / 2), 0.0, rgba, 0.0)
            self.bodies[b] = BodyInfo(f"wall_{len(self.static_bodies)}", "wall", len(self.static_bodies))
            self.static_bodies.append(b)

    def _add_obstacle(self, o: Obstacle, mass: float) -> list[int]:
        """Bodies of one obstacle. Tables and chairs are tops on legs, so the floor beneath
        is visible to the onboard camera but hidden from above."""
        rgba = self._color(o.kind, o.color)
        yaw = math.radians(o.yaw_deg)
        cx, cy = o.center
        if o.kind in ROUND_KINDS:
            col = self.bc.createCollisionShape(p.GEOM_CYLINDER, radius=o.radius, height=o.height)
            vis = self.bc.createVisualShape(p.GEOM_CYLINDER, radius=o.radius, length=o.height, rgbaColor=list(rgba))
            return [self.bc.createMultiBody(mass, col, vis, [cx, cy, o.height / 2])]
        hx, hy = o.size[0] / 2, o.size[1] / 2
        if o.kind in ("box", "cabinet"):
            return [self._box((cx, cy, o.height / 2), (hx, hy, o.height / 2), yaw, rgba, mass)]
        Rz = _rot_z(yaw)[:2, :2]
        top_t = 0.04
        seat_h = o.height if o.kind == "table" else min(0.45, o.height * 0.5)
        parts = [((0.0, 0.0, seat_h - top_t / 2), (hx, hy, top_t / 2))]
        leg = 0.025
        for sx in (-1, 1):
            for sy in (-1, 1):
                parts.append(((sx * (hx - leg), sy * (hy - leg), (seat_h - top_t) / 2), (leg, leg, (seat_h - top_t) / 2)))
        if o.kind == "chair" and o.height > seat_h + 0.05:
            back_h = o.height - seat_h
            parts.append(((-(hx - 0.02), 0.0, seat_h + back_h / 2), (0.02, hy, back_h / 2)))
        ids = []
        for (lx, ly, lz), half in parts:
            wx, wy = Rz @ np.array([lx, ly]) + np.array([cx, cy])
            ids.append(self._box((wx, wy, lz), half, yaw, rgba, mass / len(parts)))
        return ids

    def add_post_map_obstacles(self, obstacles: list[Obstacle], mass: float = 1.5) -> None:
        """Add light movable obstacles after the overhead capture (unknown to map and planner)."""
        for o in obstacles:
            ids = self._add_obstacle(o, mass=mass)
            for i in ids:
                self.bc.changeDynamics(i, -1, lateralFriction=0.6)
            k = len(self.post_map_groups)
            self.bodies.update({b: BodyInfo(f"post_map_{k}:{o.kind}", "post_map_obstacle", k) for b in ids})
            self.movable_bodies += ids
            self._post_map_group_of.update({b: k for b in ids})
            self.post_map_groups.append(ids)

    def add_movers(self, crossings: list) -> None:
        """Add kinematic moving obstacles (:class:`~odg.sim.movers.Crossing`) after the overhead
        capture: mass-0 bodies whose pose :meth:`step` sets before every physics sub-step from
        their schedule (:class:`~odg.sim.movers.Mover`), so they never yield to the robot."""
        from odg.sim.movers import KIND, Mover

        for c in crossings:
            rgba = self._color("person", None) if self._rng_colors is not None else (0.25, 0.3, 0.75, 1.0)
            if c.shape == "box":
                b = self._box((*c.start_xy, c.height / 2), (c.radius, c.radius, c.height / 2), c.yaw, rgba, 0.0)
            else:
                col = self.bc.createCollisionShape(p.GEOM_CYLINDER, radius=c.radius, height=c.height)
                vis = self.bc.createVisualShape(p.GEOM_CYLINDER, radius=c.radius, length=c.height, rgbaColor=list(rgba))
                b = self.bc.createMultiBody(0.0, col, vis, [*c.start_xy, c.height / 2],
                                            self.bc.getQuaternionFromEuler([0, 0, c.yaw]))
            self.bodies[b] = BodyInfo(c.name, KIND, c.index)
            self.movers.append((Mover(c, self.robot_spec.max_v), b))

    def _move_movers(self, t_s: float, robot_xy) -> None:
        for m, b in self.movers:
            x, y = m.update(t_s, robot_xy)
            self.bc.resetBasePositionAndOrientation(
                b, [x, y, m.crossing.height / 2], self.bc.getQuaternionFromEuler([0, 0, m.crossing.yaw]))

    def mover_records(self) -> list[dict]:
        """:meth:`~odg.sim.movers.Mover.record` of every moving obstacle (empty without them)."""
        return [m.record() for m, _ in self.movers]

    def mover_discs(self, t_s: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(K, 2) floor position of each moving obstacle at time ``t_s`` (default: now; a time
        already stepped is exact, the schedules being deterministic once seen) and (K,) radii."""
        t = self.time_s if t_s is None else float(t_s)
        xy = np.array([m.position(t) for m, _ in self.movers], dtype=np.float64).reshape(-1, 2)
        return xy, np.array([m.crossing.radius for m, _ in self.movers], dtype=np.float64)

    def post_map_positions(self) -> np.ndarray:
        """(K, 2) current floor position of each post-map obstacle (its first body's base)."""
        return np.array([self.bc.getBasePositionAndOrientation(g[0])[0][:2] for g in self.post_map_groups],
                        dtype=np.float64).reshape(-1, 2)

    def post_map_clearance(self, within: float = CLEARANCE_PROBE_M) -> np.ndarray:
        """(K,) distance from the robot's body to each post-map obstacle (any of its parts),
        from the true scene; ``inf`` beyond ``within`` metres; negative when penetrating."""
        out = np.full(len(self.post_map_groups), np.inf)
        if not self.post_map_groups:
            return out
        # Only bodies whose broadphase box overlaps the robot's grown by ``within`` can be that close
        # (one query instead of one distance query per body: env=barn_unmapped has 50-200 of them,
        # queried on every physics sub-step); the distances are the same calls as before.
        lo, hi = self.bc.getAABB(self.robot_id)
        near = self.bc.getOverlappingObjects([a - within for a in lo], [a + within for a in hi]) or ()
        for b in dict.fromkeys(b for b, _ in near):
            k = self._post_map_group_of.get(b)
            if k is None:
                continue
            for c in self.bc.getClosestPoints(self.robot_id, b, within):
                out[k] = min(out[k], float(c[8]))
        return out

    # ------------------------------------------------------------------ cameras
    def _render(self, eye: np.ndarray, R_world_from_optical: np.ndarray, intr: PinholeIntrinsics,
                near: float, far: float, proj=None, rgb: bool = False):
        target = eye + R_world_from_optical[:, 2]
        up = -R_world_from_optical[:, 1]
        view = self.bc.computeViewMatrix(eye.tolist(), target.tolist(), up.tolist())
        if proj is None:
            proj = self.bc.computeProjectionMatrixFOV(
                fov=intr.vfov_deg, aspect=intr.width / intr.height, nearVal=near, farVal=far)
        _, _, img, zbuf, _ = self.bc.getCameraImage(
            intr.width, intr.height, view, proj, renderer=p.ER_TINY_RENDERER,
            flags=p.ER_NO_SEGMENTATION_MASK, shadow=0,
        )
        zbuf = np.asarray(zbuf, dtype=np.float64).reshape(intr.height, intr.width)
        depth = far * near / (far - (far - near) * zbuf)
        depth[zbuf >= 1.0 - 1e-7] = np.inf  # nothing hit
        out_rgb = None
        if rgb:
            out_rgb = np.asarray(img, dtype=np.uint8).reshape(intr.height, intr.width, 4)[..., :3].copy()
        return depth.astype(np.float32), out_rgb

    def capture_overhead(self, index: int = 0) -> DepthFrame:
        """Depth frame of overhead camera ``index`` with its calibration (world planar frame)."""
        spec = self.layout.overhead_cameras[index]
        pos, R = layout_overhead_pose(self.layout, index)
        intr = PinholeIntrinsics.from_hfov(spec.width, spec.height_px, spec.hfov_deg)
        depth, _ = self._render(pos, R, intr, near=0.1, far=max(12.0, pos[2] * 2.5))
        return DepthFrame(depth, intr, calibration_from_pose(pos, R))

    def onboard_frame(self) -> OnboardFrame:
        """RGB-D frame of the robot's forward camera; its calibration is in the body frame."""
        x, y, yaw = self.true_pose()
        Rz = _rot_z(yaw)
        eye = np.array([x, y, 0.0]) + Rz @ np.array(self.onboard_spec.mount_xyz)
        depth, rgb = self._render(eye, Rz @ self._onboard_R_body, self._onboard_intr,
                                  self.onboard_spec.near, self.onboard_spec.far, self._onboard_proj, rgb=True)
        return OnboardFrame(rgb=rgb, depth=DepthFrame(depth, self._onboard_intr, self._onboard_calib))

    # ------------------------------------------------------------------ robot
    def spawn_robot(self, x: float, y: float, yaw: float) -> None:
        r, rgba = self.robot_spec, [0.1, 0.1, 0.1, 1]
        if r.footprint is None:
            col = self.bc.createCollisionShape(p.GEOM_CYLINDER, radius=r.radius, height=r.height)
            vis = self.bc.createVisualShape(p.GEOM_CYLINDER, radius=r.radius, length=r.height, rgbaColor=rgba)
        else:
            half = [r.footprint[0] / 2, r.footprint[1] / 2, r.height / 2]
            col = self.bc.createCollisionShape(p.GEOM_BOX, halfExtents=half)
            vis = self.bc.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba)
        self.robot_id = self.bc.createMultiBody(
            r.mass, col, vis, [x, y, r.height / 2 + 0.002], self.bc.getQuaternionFromEuler([0, 0, yaw]))
        self.bc.changeDynamics(self.robot_id, -1, lateralFriction=0.0, spinningFriction=0.0, rollingFriction=0.0)

    def set_pose(self, x: float, y: float, yaw: float) -> None:
        """Teleport the robot (kinematic data collection; episodes drive with :meth:`step`)."""
        self.bc.resetBasePositionAndOrientation(
            self.robot_id, [x, y, self.robot_spec.height / 2 + 0.002], self.bc.getQuaternionFromEuler([0, 0, yaw]))

    def true_pose(self) -> np.ndarray:
        pos, orn = self.bc.getBasePositionAndOrientation(self.robot_id)
        yaw = self.bc.getEulerFromQuaternion(orn)[2]
        return np.array([pos[0], pos[1], yaw])

    def step(self, v: float, w: float, duration: float, hold: tuple[float, float, float] | None = None) -> "StepResult":
        """Drive the robot with (v, w) for ``duration`` seconds of physics (``hold = (v0, w0, s)``:
        the previous command (v0, w0) still runs for the first ``s`` seconds, a command latency).

        The commanded body velocity is imposed on every physics step (an ideal velocity
        controller); the contact solver then resolves collisions, so a light obstacle is pushed
        and a wall stops the robot. Returns the body-frame odometry increments of each physics
        step and the obstacle bodies touched.
        """
        n = max(1, int(round(duration / self.physics_dt)))
        contacts: dict[int, ContactSample] = {}
        contact_substeps = 0
        clearance = np.full(len(self.post_map_groups), np.inf)
        increments = np.zeros((n, 3))
        prev = self.true_pose()
        h = self.robot_spec.height / 2 + 0.002
        n_hold = 0 if hold is None else int(round(hold[2] / self.physics_dt))
        for k in range(n):
            yaw = prev[2]
            vk, wk = (hold[0], hold[1]) if k < n_hold else (v, w)
            self.bc.resetBaseVelocity(self.robot_id, [vk * math.cos(yaw), vk * math.sin(yaw), 0.0], [0.0, 0.0, wk])
            if self.movers:  # where their schedules put them at the end of this sub-step
                self._move_movers(self.time_s + self.physics_dt, prev[:2])
            self.bc.stepSimulation()
            self.time_s += self.physics_dt
            pos, orn = self.bc.getBasePositionAndOrientation(self.robot_id)
            roll, pitch, yaw_new = self.bc.getEulerFromQuaternion(orn)
            if abs(roll) > 1e-3 or abs(pitch) > 1e-3 or abs(pos[2] - h) > 1e-3:
                self.bc.resetBasePositionAndOrientation(
                    self.robot_id, [pos[0], pos[1], h], self.bc.getQuaternionFromEuler([0, 0, yaw_new]))
            here: dict[int, tuple[float, float, tuple[float, float]]] = {}  # body -> this sub-step's maxima
            for c in self.bc.getContactPoints(bodyA=self.robot_id):
                if c[2] != self.floor:
                    b, pen, force = int(c[2]), max(0.0, -float(c[8])), float(c[9])
                    p0, f0, pt = here.get(b, (0.0, 0.0, (float(c[5][0]), float(c[5][1]))))
                    here[b] = (max(p0, pen), max(f0, force), pt)
            for b, (pen, force, pt) in here.items():
                prev_c = contacts.get(b)
                contacts[b] = ContactSample(k, 1, pen, force, pt) if prev_c is None else replace(
                    prev_c, substeps=prev_c.substeps + 1, max_penetration_m=max(prev_c.max_penetration_m, pen),
                    max_normal_force_n=max(prev_c.max_normal_force_n, force))
            contact_substeps += int(bool(here))
            if self.post_map_groups:
                clearance = np.minimum(clearance, self.post_map_clearance())
            for m, b in self.movers:
                for c in self.bc.getClosestPoints(self.robot_id, b, MOVER_PROBE_M):
                    m.min_clearance_m = min(m.min_clearance_m, float(c[8]))
            cur = np.array([pos[0], pos[1], yaw_new])
            d = cur[:2] - prev[:2]
            c_, s_ = math.cos(prev[2]), math.sin(prev[2])
            increments[k] = (c_ * d[0] + s_ * d[1], -s_ * d[0] + c_ * d[1], _wrap(cur[2] - prev[2]))
            prev = cur
        return StepResult(increments=increments, contacts=contacts,
                          contact_time_s=contact_substeps * self.physics_dt, post_map_clearance_m=clearance)

    def close(self) -> None:
        if self.bc is not None:
            self.bc.disconnect()
            self.bc = None

    def __enter__(self) -> "World":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


@dataclass(frozen=True)
class ContactSample:
    """The robot's contact with one body during one :meth:`World.step`: the first physics
    sub-step in contact, how many sub-steps, the largest penetration depth and normal force seen
    (PyBullet's contact distance and normal force), and the first contact point (world x, y)."""

    first_substep: int
    substeps: int
    max_penetration_m: float
    max_normal_force_n: float
    point_xy: tuple[float, float]


@dataclass(frozen=True)
class StepResult:
    increments: np.ndarray  # (n, 3) body-frame (dx, dy, dyaw) per physics step
    contacts: dict = field(default_factory=dict)  # body id -> ContactSample
    contact_time_s: float = 0.0  # time in contact with anything but the floor
    post_map_clearance_m: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (K,) min over the step

    @property
    def touched(self) -> frozenset:
        """Bodies (other than the floor) the robot touched during the step."""
        return frozenset(self.contacts)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi
