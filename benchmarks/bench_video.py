"""What ``video=true`` (and ``logger=rerun``) cost: one short episode with the capture off and on.

    python benchmarks/bench_video.py [--repeats 3] [--budget 8] [--method odg_full] [--env randobs]
                                     [--json PATH | --update-tracked]

Same process, same policy and parts; each round runs the episode with the observer off and on
(the order alternates between rounds, so drift in a shared machine's load hits both) on a freshly
prepared scene and checks that both runs drove the same trajectory (the observer only looks).
Reported: the control loop's wall time off and on (``run_episode``'s own clock), the observer's
own cost per step (timed inside it, so a shared machine's noise does not hide it), then, for the
captured run, drawing the video (setup, per-frame render, encoding) and the Rerun recording.
Medians over ``--repeats``; the median of the per-round ratios is reported. ``--budget 8`` with
``episode.stop_radius=0`` makes every round 32 steps.

Last line, for scripts: ``ratio loop_on/off=<x> (loop+video)/loop=<y> render_ms_per_frame=<z>``.
Every printed figure also goes to ``--json`` (``benchmarks/_results.py``).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from _results import add_json_argument, check_writable, write_results  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--budget", type=float, default=8.0, help="episode.time_budget_s (s of sim time)")
    ap.add_argument("--method", default="odg_full")
    ap.add_argument("--env", default="randobs")
    add_json_argument(ap, __file__)
    args = ap.parse_args(argv)
    check_writable(args.json)

    from hydra import compose, initialize_config_dir

    from odg.render.episode_video import write_video
    from odg.config import CONF_DIR
    from odg.eval.capture import StreamCapture
    from odg.eval.episode import ignore_step, run_episode
    from odg.eval.report import build_record
    from odg.render.rerun_log import write_rrd
    from odg.factory import build_method, build_parts

    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"method={args.method}", f"env={args.env}",
                                                       f"episode.time_budget_s={args.budget}",
                                                       "episode.stop_radius=0.0"])
    parts = build_parts(cfg)

    def episode(capture):
        scene = parts.scene(1)
        try:
            res = run_episode(scene, build_method(cfg, parts), parts.settings, seed=0, observer=capture)
        finally:
            scene.world.close()
        return scene, res

    class TimedCapture(StreamCapture):
        """The observer with its own cost measured (what video=true adds inside the loop)."""

        seconds = 0.0

        def __call__(self, ob):
            t = time.perf_counter()
            super().__call__(ob)
            self.seconds += time.perf_counter() - t

    episode(ignore_step)  # warm-up: engine tracing, first renders
    print(f"[video cost: {args.method} on {args.env}, {args.budget:g} s budget, {args.repeats} rounds]")
    print(f"  {'round':>5s} {'steps':>5s} {'loop_off_s':>10s} {'loop_on_s':>9s} {'ratio':>6s} {'capture_ms':>10s} "
          f"{'video_s':>7s} "
          f"{'setup_s':>7s} {'ms/frame':>8s} {'encode_s':>8s} {'rrd_s':>6s}")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            out = {}
            for mode in (("off", "on") if r % 2 == 0 else ("on", "off")):
                cap = TimedCapture(bev=parts.bev, robot_radius=parts.robot.radius, rate_hz=parts.settings.rate_hz) \
                    if mode == "on" else ignore_step
                out[mode] = (*episode(cap), cap)
            (_, off, _), (scene, on, cap) = out["off"], out["on"]
            if not np.array_equal(off.trajectory, on.trajectory):
                raise SystemExit("the observer changed the episode: trajectories differ")
            rec = build_record(cfg, "bench", scene, on, wall_total_s=on.wall_time_s)
            streams = cap.streams()
            v = write_video(Path(tmp) / "episode.mp4", rec, scene.grid, streams)
            t = time.perf_counter()
            write_rrd(Path(tmp) / "episode.rrd", rec, scene.grid, streams)
            rrd_s = time.perf_counter() - t
            row = {"steps": on.steps, "loop_off_s": off.wall_time_s, "loop_on_s": on.wall_time_s,
                   "loop_ratio": on.wall_time_s / off.wall_time_s, "capture_ms_per_step": 1e3 * cap.seconds / on.steps,
                   "video_s": v.total_s, "video_setup_s": v.setup_s,
                   "render_ms_per_frame": v.render_ms_per_frame, "render_s": v.render_s,
                   "encode_s": v.total_s - v.setup_s - v.render_s, "rrd_s": rrd_s,
                   "loop_plus_video_ratio": (on.wall_time_s + v.total_s) / off.wall_time_s,
                   "cycle_ms_off": off.stage_ms.get("cycle"), "cycle_ms_on": on.stage_ms.get("cycle")}
            rows.append(row)
            print(f"  {r:5d} {row['steps']:5d} {row['loop_off_s']:10.2f} {row['loop_on_s']:9.2f} "
                  f"{row['loop_ratio']:6.3f} {row['capture_ms_per_step']:10.3f} {row['video_s']:7.2f} "
                  f"{row['video_setup_s']:7.2f} {row['render_ms_per_frame']:8.1f} {row['encode_s']:8.2f} {row['rrd_s']:6.2f}", flush=True)
    med = {k: float(np.median([row[k] for row in rows])) for k in rows[0] if rows[0][k] is not None}
    print(f"  median: loop off {med['loop_off_s']:.2f} s, on {med['loop_on_s']:.2f} s; control cycle (median "
          f"of its steps) off {med['cycle_ms_off']:.1f} ms, on {med['cycle_ms_on']:.1f} ms (observer "
          f"{med['capture_ms_per_step']:.3f} ms/step = {med['capture_ms_per_step'] / med['cycle_ms_on']:.2%} of a "
          f"{med['cycle_ms_on']:.0f} ms cycle); video {med['video_s']:.2f} s "
          f"({med['render_ms_per_frame']:.1f} ms/frame render, {med['video_setup_s']:.2f} s setup, "
          f"{med['encode_s']:.2f} s encode); rrd {med['rrd_s']:.2f} s")
    summary = (f"ratio loop_on/off={med['loop_ratio']:.3f} (loop+video)/loop={med['loop_plus_video_ratio']:.3f} "
               f"render_ms_per_frame={med['render_ms_per_frame']:.1f}")
    print(summary)
    write_results(args.json, __file__, {"rounds": rows, "median": med, "summary": summary}, args=args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
