"""Why did the robot touch an obstacle the map never saw? A breakdown from episode records.

For every contact event with a post-map obstacle, the ``window`` control steps before its onset
are examined from the record alone (true poses, the obstacle's footprint, the per-step log of
the selector and the executed waypoint) and the camera's geometry in the record's config:

* **in view** at a step: some point of the obstacle's footprint outline (on an edge facing the
  camera: a convex obstacle hides its far side), at some height in the
  BEV obstacle band (``mapper.bev.z_min`` up to the obstacle's top), lies inside the onboard
  camera's frustum (horizontal and vertical field of view) beyond the depth gate ``D_MIN`` and
  inside the BEV grid (3 m ahead, ±3 m);
* the selector's offset φ (0: it kept d̂), its fallback flag, and the executed waypoint's
  heading against the selected direction.

Each collision gets one cause, the first that applies:

1. ``never_seen``: not in view at any step of the window;
2. ``lost_to_side`` / ``lost_in_gate``: in view earlier in the window but not at the last
   ``recent`` steps: it left the field of view sideways / came closer than the depth gate
   (a memoryless selector then forgets it);
3. ``no_admissible_heading``: in view at the end, and the selector fell back;
4. ``selector_kept_heading``: in view at the end, and the selector did not deviate;
5. ``controller_did_not_follow``: the selector deviated, but the executed waypoint pointed more
   than ``follow_tol_deg`` away from the selected direction at most of the last steps;
6. ``deviation_too_small``: the selector deviated and the controller followed it, and still the
   body touched (a side swipe, or a turn begun too late).

Two flags are counted beside the cause (not exclusive): ``flip_flop`` (the selected side of d̂,
the sign of φ, changed at least twice in the window: the per-frame selector alternating between
the two sides of the obstacle) and ``hidden_at_onset`` (the obstacle was not in view at the
step the contact began: beside the robot or inside the depth gate).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import numpy as np

from odg.mapping.backproject import D_MIN
from odg.mapping.camera import PinholeIntrinsics

CAUSES = ("never_seen", "lost_to_side", "lost_in_gate", "no_admissible_heading", "selector_kept_heading",
          "controller_did_not_follow", "deviation_too_small")


@dataclass(frozen=True)
class Camera:
    hfov_deg: float = 70.0
    width: int = 160
    height: int = 120
    mount_xyz: tuple[float, float, float] = (0.18, 0.0, 0.25)
    pitch_deg: float = 10.0
    bev_forward: float = 3.0
    bev_half_width: float = 3.0
    z_min: float = 0.1
    d_min: float = D_MIN

    @property
    def vfov_deg(self) -> float:
        return PinholeIntrinsics.from_hfov(self.width, self.height, self.hfov_deg).vfov_deg

    def top_height(self, pose, centre_xy, radius: float) -> float:
        """Height (m) of the image's upper edge above the floor at the near surface of a disc
        (``centre_xy``, ``radius``) seen from robot ``pose``: the highest point the camera can see there."""
        x, y, yaw = pose
        cam = np.array([x + self.mount_xyz[0] * math.cos(yaw), y + self.mount_xyz[0] * math.sin(yaw)])
        dist = max(0.0, float(np.hypot(*(np.asarray(centre_xy, dtype=np.float64) - cam))) - radius)
        return float(self.mount_xyz[2] + dist * math.tan(math.radians(self.vfov_deg / 2 - self.pitch_deg)))

    @classmethod
    def from_config(cls, cfg: dict) -> "Camera":
        cam, bev = cfg.get("camera", {}), (cfg.get("mapper", {}) or {}).get("bev", {})
        ext = bev.get("extent") or (3.0, 3.0, 0.5)
        return cls(hfov_deg=float(cam.get("hfov_deg", 70.0)), width=int(cam.get("width", 160)),
                   height=int(cam.get("height", 120)), mount_xyz=tuple(cam.get("mount_xyz", (0.18, 0.0, 0.25))),
                   pitch_deg=float(cam.get("pitch_deg", 10.0)), bev_forward=float(ext[0]),
                   bev_half_width=float(ext[1]), z_min=float(bev.get("z_min", 0.1)))


def _outline(footprint: np.ndarray, eye_xy, spacing: float = 0.02) -> np.ndarray:
    """Points every ``spacing`` metres along the edges of the convex polygon ``footprint`` (K, 2)
    that face ``eye_xy`` (the others are hidden behind the obstacle itself); (0, 2) if none."""
    fp = np.asarray(footprint, dtype=np.float64)
    centre = fp.mean(axis=0)
    pts = [np.zeros((0, 2))]
    for a, b in zip(fp, np.roll(fp, -1, axis=0)):
        e = b - a
        normal = np.array([e[1], -e[0]])
        if normal @ ((a + b) / 2 - centre) < 0:
            normal = -normal  # outward
        if normal @ (np.asarray(eye_xy) - (a + b) / 2) <= 0:
            continue  # the edge faces away from the camera
        n = max(1, int(math.ceil(np.hypot(*e) / spacing)))
        pts.append(a + e * np.linspace(0, 1, n + 1)[:, None])
    return np.concatenate(pts)


def visibility(pose, footprint: np.ndarray, top: float, cam: Camera) -> str:
    """``in_view``, ``side`` (outside the horizontal FOV), ``gate`` (in the FOV but closer than
    the depth gate) or ``far`` (beyond the BEV grid / above or below the frustum)."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    eye = np.array([x + c * cam.mount_xyz[0] - s * cam.mount_xyz[1], y + s * cam.mount_xyz[0] + c * cam.mount_xyz[1]])
    rel = _outline(footprint, eye) - np.array([x, y])
    bx, by = c * rel[:, 0] + s * rel[:, 1], -s * rel[:, 0] + c * rel[:, 1]  # body frame
    in_grid = (bx <= cam.bev_forward) & (np.abs(by) <= cam.bev_half_width)
    cx, cy = bx - cam.mount_xyz[0], by - cam.mount_xyz[1]
    bearing = np.degrees(np.arctan2(cy, cx))
    in_h = (cx > 0) & (np.abs(bearing) <= cam.hfov_deg / 2)
    heights = np.linspace(cam.z_min, max(cam.z_min, top), 6)
    pitch = math.radians(cam.pitch_deg)
    half_v = math.radians(cam.vfov_deg) / 2
    best = "side"
    for h in heights:
        dz = h - cam.mount_xyz[2]
        # optical-axis depth and elevation relative to the pitched axis
        depth = cx * math.cos(pitch) - dz * math.sin(pitch)
        elev = np.arctan2(dz, np.hypot(cx, cy)) + pitch
        in_v = np.abs(elev) <= half_v
        seen = in_h & in_v & in_grid & (depth > cam.d_min)
        if seen.any():
            return "in_view"
        if (in_h & in_v & (depth <= cam.d_min)).any():
            best = "gate"
        elif best == "side" and (in_h & ~in_grid).any():
            best = "far"
    return best


def _angle(v) -> float:
    return math.atan2(v[1], v[0])


def _diff_deg(a: float, b: float) -> float:
    return abs(math.degrees((a - b + math.pi) % (2 * math.pi) - math.pi))


@dataclass
class CollisionCase:
    episode: str
    body: str
    step: int
    cause: str
    views: list  # visibility at each window step, oldest first
    phi_deg: list
    fallback: list
    follow_err_deg: list  # executed waypoint heading minus selected direction, degrees
    flip_flop: bool = False
    hidden_at_onset: bool = False

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def classify(record: dict, window: int = 8, recent: int = 2, follow_tol_deg: float = 15.0) -> list[CollisionCase]:
    """One :class:`CollisionCase` per post-map-obstacle contact event of ``record`` (onsets only:
    a contact that continues is not a new case)."""
    events = [e for e in record.get("contacts", []) if e.get("kind") == "post_map_obstacle"]
    if not events:
        return []
    log = record.get("log") or {}
    if not log.get("direction"):
        raise ValueError("record has no per-step log; rerun the episode to classify its collisions")
    cam = Camera.from_config(record.get("config", {}))
    traj = np.asarray(record["trajectory"], dtype=np.float64)
    fps = [np.asarray(f) for f in record["post_map_obstacles"]]
    tops = _obstacle_heights(record, len(fps))
    direction = np.asarray(log["direction"], dtype=np.float64)
    waypoint = np.asarray(log["waypoint"], dtype=np.float64)
    phi = log.get("phi_deg") or [None] * len(direction)
    fb = log.get("fallback") or [False] * len(direction)
    name = f"{record.get('method')} {record.get('env')} p{record.get('path')} s{record.get('seed')}"
    out = []
    for e in events:
        onset = int(e["step"])  # 1-based step in which the contact began; its pose is traj[onset-1]
        steps = list(range(max(1, onset - window + 1), onset + 1))
        fp, top = fps[e["index"]], tops[e["index"]]
        views = [visibility(traj[s - 1], fp, top, cam) for s in steps]
        ph = [phi[s - 1] for s in steps]
        fbs = [bool(fb[s - 1]) for s in steps]
        err = [_diff_deg(_angle(waypoint[s - 1]), _angle(direction[s - 1])) for s in steps]
        last = views[-recent:]
        if all(v != "in_view" for v in views):
            cause = "never_seen"
        elif all(v != "in_view" for v in last):
            cause = "lost_in_gate" if last[-1] == "gate" else "lost_to_side"
        elif any(fbs[-recent:]):
            cause = "no_admissible_heading"
        elif all((p or 0.0) == 0.0 for p in ph[-recent:]):
            cause = "selector_kept_heading"
        elif sum(x > follow_tol_deg for x in err[-recent:]) > recent / 2:
            cause = "controller_did_not_follow"
        else:
            cause = "deviation_too_small"
        signs = [int(np.sign(p)) for p in ph if p]
        flips = sum(a != b for a, b in zip(signs, signs[1:]))
        out.append(CollisionCase(name, e["body"], onset, cause, views, ph, fbs, [round(x, 1) for x in err],
                                 flip_flop=flips >= 2, hidden_at_onset=views[-1] != "in_view"))
    return out


def _obstacle_heights(record: dict, n: int) -> list[float]:
    h = record.get("post_map_heights")
    if h and len(h) == n:
        return [float(v) for v in h]
    return [0.8] * n  # the band's top is what matters only for the vertical FOV; the generator's max


def breakdown(records: list[dict], **kw) -> tuple[Counter, list[CollisionCase]]:
    """Counts of each cause over all records (every cause present) and the cases."""
    cases = [c for r in records for c in classify(r, **kw)]
    counts = Counter({k: 0 for k in CAUSES})
    counts.update(c.cause for c in cases)
    return counts, cases
