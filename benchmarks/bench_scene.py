"""The control cycle on a BARN course against randobs, per method, interleaved in one process.

    python benchmarks/bench_scene.py [--methods mppi,odg_full,odg_plus_geo] [--worlds 0,123]
                                     [--scenes randobs:1] [--reference METHOD]
                                     [--rounds 3] [--budget 20] [--json PATH | --update-tracked]

The BARN issue's bar: a larger map must not slow the loop (median cycle on a course at most 1.5x
that on randobs, same method, side by side). Each round runs, for every method, one short episode
on ``env=randobs path=1`` and one on each ``env=barn env.world=K`` (``episode=barn``), alternating,
so that the machine's load hits both alike; ``episode.time_budget_s=--budget`` keeps each short
(the cycle's cost does not depend on how far the robot got). The figure per episode is the record's
``stage_ms.cycle`` (the sum of the medians of the robot-computer stages, ``odg/eval/timing.py``:
the simulator's render and physics are not in it); per (method, scene) the median over rounds, and
the ratio course / randobs per round, then its median. The simulator's stages (``render``,
``physics``) are printed beside it. Last line, for scripts:
``scene ratio_max=<x>`` (the largest median ratio over methods and worlds; n/a without a course).

``--scenes`` names the non-BARN scenes as ``env:path`` (the first is the base of the course ratio;
default ``randobs:1``), e.g. ``randobs_dynamic:2`` for a person and post-map obstacles; ``--worlds ""``
runs no course. ``--reference M`` adds, per scene, each method's cycle over M's (median of the
per-round ratios, the same round's episodes side by side): the people issue's bar is odg_people's
cycle at most 1.3x odg_plus_geo's,
``python benchmarks/bench_scene.py --methods odg_plus_geo,odg_people --reference odg_plus_geo
--worlds "" --scenes randobs:1,randobs:2,randobs_dynamic:2 --rounds 5``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from _results import add_json_argument, check_writable, write_results  # noqa: E402

SIM_STAGES = ("render", "physics")


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--methods", default="mppi,odg_full,odg_plus_geo")
    ap.add_argument("--worlds", default="0,123", help="BARN worlds (0-249)")
    ap.add_argument("--scenes", default="randobs:1", help="non-BARN scenes as env:path (the first is the base)")
    ap.add_argument("--reference", default=None, help="a method in --methods: print each method's cycle over this one's")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--budget", type=float, default=20.0, help="episode.time_budget_s (s of sim time)")
    add_json_argument(ap, __file__)
    args = ap.parse_args(argv)
    check_writable(args.json)
    os.environ.setdefault("WANDB_MODE", "disabled")
    from hydra import compose, initialize_config_dir

    import odg.config  # noqa: F401  (resolvers)
    import run as run_module
    from odg.cli import user_errors

    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    if args.reference is not None and args.reference not in methods:
        ap.error(f"--reference {args.reference} is not in --methods")
    scenes: dict[str, list[str]] = {}
    for spec in (x.strip() for x in args.scenes.split(",") if x.strip()):
        env, _, path = spec.partition(":")
        scenes[env if path in ("", "1") else f"{env}_p{path}"] = [f"env={env}", f"path={path or 1}"]
    if not scenes:
        ap.error("--scenes names no scene")
    base_scene = next(iter(scenes))
    for w in (int(x) for x in args.worlds.split(",") if x.strip()):
        scenes[f"barn_{w}"] = ["env=barn", f"env.world={w}", "episode=barn"]
    base = ["sweep_name=bench_scene", "resume=false", "plot=false", "logger=local", "seed=0"]
    stages: dict[tuple[str, str], list[dict]] = {(m, s): [] for m in methods for s in scenes}
    out = Path(tempfile.mkdtemp(prefix="odg_bench_scene_"))
    try:
        with user_errors(), initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
            for r in range(args.rounds):
                for m in methods:
                    for s, ov in scenes.items():
                        # episode=barn sets its own budget: override after it
                        cfg = compose("config", overrides=[*base, *ov, f"method={m}",
                                                           f"episode.time_budget_s={args.budget}"])
                        rec = run_module.run(cfg, out / f"{r}_{m}_{s}")
                        stages[(m, s)].append(rec["stage_ms"])
                        print(f"[scene] round {r + 1}/{args.rounds} {m:13s} {s:10s} "
                              f"cycle {rec['stage_ms']['cycle']:7.1f} ms  steps {rec['steps']}", flush=True)
    finally:
        shutil.rmtree(out, ignore_errors=True)

    figures: dict = {"methods": {}, "budget_s": args.budget, "rounds": args.rounds}
    ratio_max = 0.0
    print(f"\n{'method':13s} {'scene':10s} {'cycle ms':>9s} {'/ ' + base_scene:>9s} "
          + " ".join(f"{k + ' ms':>11s}" for k in SIM_STAGES))
    for m in methods:
        base_c = [st["cycle"] for st in stages[(m, base_scene)]]
        figures["methods"][m] = {}
        for s in scenes:
            cyc = [st["cycle"] for st in stages[(m, s)]]
            ratio = statistics.median(c / b for c, b in zip(cyc, base_c))
            sim = {k: statistics.median(st.get(k, float("nan")) for st in stages[(m, s)]) for k in SIM_STAGES}
            if s.startswith("barn_"):
                ratio_max = max(ratio_max, ratio)
            figures["methods"][m][s] = {"cycle_ms": statistics.median(cyc), f"ratio_to_{base_scene}": ratio,
                                        **{f"{k}_ms": v for k, v in sim.items()}}
            print(f"{m:13s} {s:10s} {statistics.median(cyc):9.1f} {ratio:9.2f} "
                  + " ".join(f"{v:11.1f}" for v in sim.values()))
    if args.reference is not None:
        print(f"\ncycle / {args.reference}'s (median of per-round ratios)")
        for m in methods:
            for s in scenes:
                ratio = statistics.median(a["cycle"] / b["cycle"]
                                          for a, b in zip(stages[(m, s)], stages[(args.reference, s)]))
                figures["methods"][m][s][f"ratio_to_{args.reference}"] = ratio
                print(f"{m:13s} {s:18s} {ratio:6.2f}")
    courses = any(s.startswith("barn_") for s in scenes)
    print(f"scene ratio_max={ratio_max:.2f}" if courses else "scene ratio_max=n/a (no course)")
    figures["ratio_max"] = ratio_max if courses else None
    write_results(args.json, __file__, figures, args=args, argv=argv)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
