"""Procedurally generated offices (seeded), for policy training data and held-out benchmarks.

Rooms of random size hold tables with chairs, boxes, cabinets against the walls and bins,
placed by rejection sampling with a clearance that leaves corridors for the robot. The
generator works in disjoint seed ranges per purpose (:data:`SEED_OFFSETS`) so that a training
room can never be an evaluation room; none of them can reproduce the hand-made ``noobs`` /
``randobs`` office (different room sizes are drawn, and the generator is checked against it in
the tests).
"""

from __future__ import annotations

import math

import numpy as np

from odg.sim.layout import Layout, Obstacle, PathSpec, PostMapObstacles, RandomObstacles, Room

SEED_OFFSETS = {"train": 1_000_000, "val": 2_000_000, "eval": 3_000_000}


def _overlaps(o: Obstacle, placed: list[Obstacle], gap: float) -> bool:
    return any(
        math.hypot(o.center[0] - p.center[0], o.center[1] - p.center[1]) < o.bounding_radius() + p.bounding_radius() + gap
        for p in placed
    )


def _inside(o: Obstacle, W: float, D: float, margin: float) -> bool:
    fp = o.footprint()
    return bool(fp.min(0)[0] >= margin and fp.min(0)[1] >= margin and fp.max(0)[0] <= W - margin and fp.max(0)[1] <= D - margin)


def generate_office(
    seed: int,
    split: str = "train",
    size_range: tuple[tuple[float, float], tuple[float, float]] = ((6.0, 11.0), (4.0, 7.5)),
    density: float = 0.16,
    corridor: float = 0.6,
    num_post_map: int = 0,
) -> Layout:
    """A random office. ``density`` is the expected furniture count per m²; ``corridor`` the
    minimum gap between the bounding circles of two items (≥ robot diameter + margin)."""
    rng = np.random.default_rng(SEED_OFFSETS[split] + int(seed))
    W = float(np.round(rng.uniform(*size_range[0]), 2))
    D = float(np.round(rng.uniform(*size_range[1]), 2))
    target = int(rng.poisson(density * W * D)) + 2
    placed: list[Obstacle] = []
    for _ in range(target * 30):
        if len(placed) >= target:
            break
        kind = rng.choice(["table", "table", "box", "cabinet", "bin", "chair"])
        yaw = float(rng.choice([0.0, 90.0, float(rng.uniform(0, 180))], p=[0.45, 0.35, 0.2]))
        if kind == "cabinet":  # against a wall
            sx, sy = float(rng.uniform(0.4, 0.6)), float(rng.uniform(0.8, 1.6))
            side = int(rng.integers(4))
            if side in (0, 1):
                c = (sx / 2 + 0.02 if side == 0 else W - sx / 2 - 0.02, float(rng.uniform(sy / 2, D - sy / 2)))
                o = Obstacle("cabinet", c, float(rng.uniform(0.9, 1.9)), size=(sx, sy))
            else:
                c = (float(rng.uniform(sy / 2, W - sy / 2)), sx / 2 + 0.02 if side == 2 else D - sx / 2 - 0.02)
                o = Obstacle("cabinet", c, float(rng.uniform(0.9, 1.9)), size=(sy, sx))
        else:
            c = (float(rng.uniform(0.3, W - 0.3)), float(rng.uniform(0.3, D - 0.3)))
            if kind == "table":
                o = Obstacle("table", c, float(rng.uniform(0.7, 0.8)), size=(float(rng.uniform(0.9, 1.8)), float(rng.uniform(0.6, 0.9))), yaw_deg=yaw)
            elif kind == "chair":
                s = float(rng.uniform(0.4, 0.5))
                o = Obstacle("chair", c, float(rng.uniform(0.8, 1.0)), size=(s, s), yaw_deg=float(rng.uniform(0, 360)))
            elif kind == "box":
                o = Obstacle("box", c, float(rng.uniform(0.3, 1.0)), size=(float(rng.uniform(0.3, 0.8)), float(rng.uniform(0.3, 0.8))), yaw_deg=yaw)
            else:
                o = Obstacle("bin", c, float(rng.uniform(0.3, 0.6)), radius=float(rng.uniform(0.12, 0.22)))
        margin = 0.0 if o.kind == "cabinet" else 0.45
        if not _inside(o, W, D, 0.0 if o.kind == "cabinet" else margin) or _overlaps(o, placed, corridor):
            continue
        placed.append(o)
        if o.kind == "table" and rng.random() < 0.7:  # a chair pushed in at one long side
            side = 1 if rng.random() < 0.5 else -1
            a = math.radians(o.yaw_deg)
            off = side * (o.size[1] / 2 + 0.15)
            ch = Obstacle("chair", (o.center[0] - math.sin(a) * off, o.center[1] + math.cos(a) * off),
                          0.9, size=(0.45, 0.45), yaw_deg=o.yaw_deg + (90 if side > 0 else -90))
            if _inside(ch, W, D, 0.3) and not _overlaps(ch, placed[:-1], corridor):
                placed.append(ch)
    return Layout(
        name=f"procgen_{split}_{seed}",
        room=Room(size=(W, D), wall_height=2.5, wall_thickness=0.1),
        furniture=tuple(placed),
        paths=(PathSpec(start=(0.5, 0.5, 0.0), goal=(W - 0.5, D - 0.5)),),  # placeholders; see free_points
        post_map_obstacles=PostMapObstacles(random=RandomObstacles(count=num_post_map, seed=int(seed))),
        source=f"procgen(seed={seed}, split={split})",
    )
