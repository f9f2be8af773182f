"""Seeded placement of post-map obstacles on the planned paths (docs/architecture.md §3, paper §4.1).

The placement is a property of the environment (its ``random.seed``), not of the episode seed,
so every method and seed meets the same obstacles. Each obstacle sits on one path's planned
route (round robin over the layout's paths), away from every start and goal, and is kept only if
every start-goal pair stays reachable on the true scene, so it blocks a route without sealing
the room. Pure numpy: the caller passes the planned routes and a reachability test.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from odg.errors import LayoutError
from odg.planning.segment import rdp_indices
from odg.sim.layout import Layout, Obstacle, point_obstacle_distance

PALETTE = ((0.85, 0.2, 0.2), (0.9, 0.6, 0.1), (0.6, 0.2, 0.7), (0.1, 0.6, 0.7))


def point_at_fraction(path: np.ndarray, u: float, tangent_window_m: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The point at arc-length fraction ``u`` of ``path`` and the unit tangent there: of its own
    segment (``tangent_window_m`` 0, as the post-map placement always did) or of the chord over
    ± ``tangent_window_m`` of route (a grid path's single steps zig-zag)."""
    seg = np.diff(path, axis=0)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(seg, axis=1))])
    target = u * s[-1]
    i = int(np.clip(np.searchsorted(s, target) - 1, 0, len(seg) - 1))
    t = 0.0 if s[i + 1] == s[i] else (target - s[i]) / (s[i + 1] - s[i])
    if tangent_window_m <= 0:
        return path[i] + t * seg[i], seg[i] / max(np.linalg.norm(seg[i]), 1e-9)
    a = path[int(np.clip(np.searchsorted(s, target - tangent_window_m), 0, len(path) - 1))]
    b = path[int(np.clip(np.searchsorted(s, target + tangent_window_m), 0, len(path) - 1))]
    tan = b - a if np.linalg.norm(b - a) > 1e-9 else seg[i]
    return path[i] + t * seg[i], tan / max(float(np.linalg.norm(tan)), 1e-12)


def route_corners(route: np.ndarray) -> np.ndarray:
    """The interior corners (K, 2) of a planned route: its Douglas-Peucker breakpoints (the
    segmenter's default tolerance, conf/segmenter/rdp.yaml) other than the start and the goal."""
    idx = rdp_indices(np.asarray(route, dtype=np.float64))
    return np.asarray(route, dtype=np.float64)[idx[1:-1]].reshape(-1, 2)


def place_random_obstacles(
    layout: Layout,
    planned_paths: Sequence[np.ndarray],
    all_reachable: Callable[[list[Obstacle]], bool],
    max_tries: int = 200,
) -> list[Obstacle]:
    """Obstacles of ``layout.post_map_obstacles.random`` placed on the planned routes."""
    spec = layout.post_map_obstacles.random
    if spec.count == 0:
        return []
    rng = np.random.default_rng(spec.seed)
    endpoints = [p.start[:2] for p in layout.paths] + [p.goal for p in layout.paths]
    placed: list[Obstacle] = []
    for k in range(spec.count):
        route = np.asarray(planned_paths[k % len(planned_paths)], dtype=np.float64)
        for _ in range(max_tries):
            size = float(rng.uniform(*spec.size_range))
            height = float(rng.uniform(*spec.height_range))
            if spec.near_path and spec.placement == "corner" and len(corners := route_corners(route)):
                c = corners[int(rng.integers(len(corners)))]
                c = c + rng.normal(0.0, spec.lateral_offset, size=2)
            elif spec.near_path:
                c, tangent = point_at_fraction(route, float(rng.uniform(0.3, 0.7)))
                normal = np.array([-tangent[1], tangent[0]])
                c = c + normal * rng.normal(0.0, spec.lateral_offset)
            else:
                c = rng.uniform([0.3, 0.3], np.asarray(layout.room.size) - 0.3)
            if rng.random() < 0.25:
                o = Obstacle("bin", (float(c[0]), float(c[1])), height, radius=size / 2, color=PALETTE[k % 4])
            else:
                o = Obstacle("box", (float(c[0]), float(c[1])), height, size=(size, size),
                             yaw_deg=float(rng.uniform(0, 90)), color=PALETTE[k % 4])
            fp = o.footprint()
            if fp.min() < 0.05 or np.any(fp.max(0) > np.asarray(layout.room.size) - 0.05):
                continue
            if any(point_obstacle_distance(e, o) < spec.min_clearance_to_start_goal for e in endpoints):
                continue
            others = list(layout.furniture) + list(layout.post_map_obstacles.fixed) + placed
            if any(np.hypot(*(np.subtract(o.center, f.center))) < o.bounding_radius() + f.bounding_radius() + 0.05 for f in others):
                continue
            if not all_reachable(list(layout.post_map_obstacles.fixed) + placed + [o]):
                continue
            placed.append(o)
            break
        else:
            raise LayoutError(
                f"{layout.source}: post_map_obstacles.random: could not place obstacle {k + 1} of {spec.count} "
                f"without sealing a route; lower count or min_clearance_to_start_goal"
            )
    return placed
