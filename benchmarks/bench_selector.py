"""Per-frame cost of the direction selectors, side by side on the same BEVs in one process.

    python benchmarks/bench_selector.py [--frames 200] [--repeats 5]

Frames: random clutter (8 boxes) in a robot-centred 6 x 6 m BEV (odg_plus_geo's window) with an
unknown 70° shadow behind the robot, and a waypoint 2-4 m away. Each repeat times every selector
on every frame in turn (interleaved, so a load change hits all alike); the medians over repeats
of the per-frame mean are printed, then ``ratio_geodesic_over_graded``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _results import add_json_argument, check_writable, write_results  # noqa: E402

from odg.mapping.bev import FREE, OBSTACLE, UNKNOWN, BEVGrid  # noqa: E402
from odg.selection.geodesic import GeodesicSelector  # noqa: E402
from odg.selection.graded import GradedTraversabilitySelector  # noqa: E402
from odg.selection.traversability import TraversabilitySelector  # noqa: E402


def frames(n: int, seed: int = 0) -> list[tuple[BEVGrid, np.ndarray]]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        b = BEVGrid(np.full((120, 120), FREE, np.int8), 0.05, (-3.0, -3.0))
        x, y = b.cell_centres()
        b.states[(x < 0) & (np.abs(np.arctan2(y, -x)) < np.radians(35))] = UNKNOWN
        for _ in range(8):
            cx, cy, h = rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5), rng.uniform(0.15, 0.4)
            if np.hypot(cx, cy) > 0.6:
                b.states[(np.abs(x - cx) < h + 0.22) & (np.abs(y - cy) < h + 0.22)] = OBSTACLE
        a = rng.uniform(-np.pi, np.pi)
        out.append((b, rng.uniform(2.0, 4.0) * np.array([np.cos(a), np.sin(a)])))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=5)
    add_json_argument(ap, __file__)
    a = ap.parse_args(argv)
    check_writable(a.json)
    data = frames(a.frames)
    sels = {"traversability": TraversabilitySelector(), "graded": GradedTraversabilitySelector(side_switch_deg=45),
            "geodesic": GeodesicSelector(rail_offset=0.08)}
    ms: dict[str, list[float]] = {k: [] for k in sels}
    for _ in range(a.repeats):
        for name, sel in sels.items():
            t0 = time.perf_counter()
            for b, wp in data:
                d = wp / np.linalg.norm(wp)
                sel.select(b, d, waypoint=wp) if getattr(sel, "uses_waypoint", False) else sel.select(b, d)
            ms[name].append((time.perf_counter() - t0) * 1e3 / len(data))
    med = {k: float(np.median(v)) for k, v in ms.items()}
    for k, v in med.items():
        print(f"{k:15s} {v:7.3f} ms/frame")
    ratio = med["geodesic"] / med["graded"]
    print(f"ratio_geodesic_over_graded={ratio:.2f}")
    write_results(a.json, __file__, {**{f"{k}_ms": v for k, v in med.items()}, "ratio_geodesic_over_graded": ratio},
                  args=a, argv=argv)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
