"""Latency of the geometric stages (median over repeats, ms) on synthetic analytic depth frames.

    python benchmarks/bench_geometry.py [--repeats 100] [--json PATH | --update-tracked]

Stages and targets: overhead mapping of a 640x480 frame (<= 10 ms), global planning on the
9.2 x 5.2 m room grid at 0.05 m (<= 10 ms), RDP segmentation of the planned path (<= 1 ms),
onboard BEV grid + direction selection of a 160x120 frame (<= 5 ms). ``--repeats`` below 50 is
raised to 50. The printed figures also go to ``--json`` (``benchmarks/_results.py``):
``figures.stages.<stage>.median_ms`` with its ``target_ms``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import add_json_argument, check_writable, write_results  # noqa: E402
from helpers_depth import ROOM_BOXES, down_calibration, forward_calibration, render_depth, room_walls  # noqa: E402

from odg.mapping.bev import traversability_bev  # noqa: E402
from odg.mapping.camera import PinholeIntrinsics  # noqa: E402
from odg.mapping.overhead import overhead_occupancy  # noqa: E402
from odg.planning.global_planner import plan_path  # noqa: E402
from odg.planning.segment import rdp_indices  # noqa: E402
from odg.selection.traversability import TraversabilitySelector  # noqa: E402
from odg.sim.world import RobotSpec  # noqa: E402


def median_ms(fn, repeats: int) -> float:
    fn()  # warm caches
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts) * 1e3)


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else list(argv)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=100)
    add_json_argument(ap, __file__)
    a = ap.parse_args(argv)
    check_writable(a.json)
    n = max(50, a.repeats)

    over = PinholeIntrinsics.from_hfov(640, 480, 90)
    cal = down_calibration((4.6, 2.6, 6.0), tilt_x_deg=10.0)
    depth = render_depth(over, cal, ROOM_BOXES + room_walls())
    room = (0.0, 0.0, 9.2, 5.2)
    grid = overhead_occupancy(depth, over, cal, bounds=room)
    start, goal = (0.8, 0.8), (8.3, 4.4)
    # unknown_is_lethal=False: the start (0.8, 0.8) of the layouts lies 0.05 m from the table's
    # occlusion shadow, which is lethal with the default
    plan = lambda: plan_path(grid, start, goal, robot_radius=RobotSpec().radius, unknown_is_lethal=False)  # noqa: E731
    path = plan()

    onboard = PinholeIntrinsics.from_hfov(160, 120, 70)
    ocal = forward_calibration((0.1, 0.0, 0.25))
    odepth = render_depth(onboard, ocal, [(0.9, -0.35, 1.2, 0.25, 0.5), (1.8, 0.4, 2.2, 1.0, 0.8)])
    sel = TraversabilitySelector()
    d_hat = np.array([1.0, 0.0])

    rows = [  # (JSON key, printed name, callable, target ms, extra JSON fields)
        ("overhead_mapping", "overhead mapping 640x480", lambda: overhead_occupancy(depth, over, cal, bounds=room),
         10.0, {"frame_px": [640, 480]}),
        ("global_planning", f"global planning {grid.shape[1]}x{grid.shape[0]} cells", plan, 10.0,
         {"grid_cells": [int(grid.shape[1]), int(grid.shape[0])]}),
        ("rdp", f"RDP on {len(path.points)}-point path", lambda: rdp_indices(path.points, 0.15), 1.0,
         {"path_points": len(path.points)}),
        ("bev_selection", "BEV + selection 160x120",
         lambda: sel.select(traversability_bev(odepth, onboard, ocal, robot_radius=RobotSpec().radius), d_hat), 5.0, {"frame_px": [160, 120]}),
    ]
    print(f"median over {n} repeats")
    stages = {}
    for key, name, fn, target, extra in rows:
        ms = median_ms(fn, n)
        stages[key] = {"label": name, "median_ms": ms, "target_ms": target, "within_target": ms <= target, **extra}
        print(f"  {name:<36s} {ms:7.2f} ms   (target <= {target:g} ms){'' if ms <= target else '  OVER'}")
    write_results(a.json, __file__, {"repeats": n, "stages": stages}, args=a, argv=argv)


if __name__ == "__main__":
    main()
