"""Soak: many short episodes in ONE process; resident memory must not grow without bound.

    python benchmarks/soak.py [--episodes 200] [--every 20] [--env noobs] [--budget 1.0]
                              [--checkpoint PATH] [--out DIR] [--max-growth-mb MB]
                              [--json PATH | --update-tracked]

Each episode is ``run.run(cfg, out_dir)`` with ``cfg`` composed by Hydra's compose API (as the
tests do), cycling methods, paths and seeds, each into its own run dir (records, map, PNG: the
whole per-episode path, figures included). Resident memory (psutil if installed, else VmRSS of
/proc/self/status) is printed after the first episode (the baseline: model, simulator and
matplotlib loaded) and every ``--every`` episodes. Last line, for scripts:

    soak episodes=200 rss_start_mb=.. rss_end_mb=.. growth_mb=..

``--max-growth-mb`` makes the exit status 1 when ``growth_mb`` exceeds it. Every printed figure
also goes to ``--json`` (``benchmarks/_results.py``), written at the end (also when the growth
check fails): ``figures.rss_before_mb``, ``figures.checkpoints`` (episode, rss_mb, growth_mb,
wall_s per printed line) and the last line's ``rss_start_mb`` / ``rss_end_mb`` / ``growth_mb``.
"""

from __future__ import annotations

import argparse
import gc
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from _results import add_json_argument, check_writable, write_results  # noqa: E402

METHODS = ("nomad", "navidiffusor", "odg_noca", "odg_full")


def rss_mb() -> float:
    gc.collect()
    try:
        import psutil

        return psutil.Process().memory_info().rss / 2**20
    except ImportError:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024  # kB
    return float("nan")


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--every", type=int, default=20, help="print RSS every N episodes")
    ap.add_argument("--env", default="noobs", help="an env config name (conf/env or --searchpath)")
    ap.add_argument("--searchpath", default=None, help="a user config dir for hydra.searchpath")
    ap.add_argument("--budget", type=float, default=1.0, help="episode.time_budget_s")
    ap.add_argument("--checkpoint", default=None, help="default: policy=nomad_sim's")
    ap.add_argument("--methods", default=",".join(METHODS), help="comma-separated, cycled")
    ap.add_argument("--no-plot", action="store_true", help="skip trajectory.png")
    ap.add_argument("--out", default=None, help="keep the run dirs here (default: a temp dir, removed)")
    ap.add_argument("--max-growth-mb", type=float, default=None)
    add_json_argument(ap, __file__)
    args = ap.parse_args(argv)
    if args.episodes < 1 or args.every < 1:
        ap.error("--episodes and --every must be >= 1")
    check_writable(args.json)

    import os

    os.environ.setdefault("WANDB_MODE", "disabled")
    from hydra import compose, initialize_config_dir

    import odg.config  # noqa: F401  (resolvers)
    import run as run_module
    from odg.cli import user_errors

    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    base = [f"env={args.env}", f"episode.time_budget_s={args.budget}", "sweep_name=soak", "resume=false",
            f"plot={'false' if args.no_plot else 'true'}", "logger=local"]
    if args.searchpath:
        base.insert(0, f"hydra.searchpath=[file://{Path(args.searchpath).resolve()}]")
    if args.checkpoint:
        base.append(f"policy.checkpoint={Path(args.checkpoint).resolve()}")
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="odg_soak_"))
    rss0 = rss_mb()
    print(f"[soak] before the first episode: rss_mb={rss0:.1f}", flush=True)
    t0 = time.perf_counter()
    start = end = rss0
    checkpoints = []  # one per printed [soak] episode= line
    try:
        with user_errors(), initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
            n_paths = len(compose("config", overrides=base).env.paths)
            for i in range(args.episodes):
                m, p, s = methods[i % len(methods)], 1 + (i // len(methods)) % n_paths, i
                cfg = compose("config", overrides=[*base, f"method={m}", f"path={p}", f"seed={s}"])
                rec = run_module.run(cfg, out / f"{i:04d}_{m}_p{p}_s{s}")
                assert rec["complete"], i
                done = i + 1
                if done == 1:
                    start = rss_mb()
                    print(f"[soak] episode=1 rss_mb={start:.1f} (baseline)", flush=True)
                    checkpoints.append({"episode": 1, "rss_mb": start, "growth_mb": 0.0,
                                        "wall_s": time.perf_counter() - t0, "baseline": True})
                if done % args.every == 0 or done == args.episodes:
                    end = rss_mb()
                    wall = time.perf_counter() - t0
                    print(f"[soak] episode={done} rss_mb={end:.1f} growth_mb={end - start:+.1f} "
                          f"wall_s={wall:.0f}", flush=True)
                    checkpoints.append({"episode": done, "rss_mb": end, "growth_mb": end - start,
                                        "wall_s": wall, "baseline": False})
    finally:
        if not args.out:
            shutil.rmtree(out, ignore_errors=True)
    growth = end - start
    wall = time.perf_counter() - t0
    print(f"soak episodes={args.episodes} rss_start_mb={start:.1f} rss_end_mb={end:.1f} growth_mb={growth:.1f}",
          flush=True)
    exceeded = args.max_growth_mb is not None and growth > args.max_growth_mb
    write_results(args.json, __file__, {
        "episodes": args.episodes,
        "methods": methods,
        "env": args.env,
        "episode_budget_s": args.budget,
        "rss_before_mb": rss0,
        "checkpoints": checkpoints,
        "rss_start_mb": start,
        "rss_end_mb": end,
        "growth_mb": growth,
        "wall_s": wall,
        "episodes_per_min": args.episodes / wall * 60 if wall > 0 else None,
        "max_growth_mb": args.max_growth_mb,
        "growth_exceeded": exceeded,
    }, args=args, argv=argv)
    if exceeded:
        print(f"error: resident memory grew by {growth:.1f} MB > --max-growth-mb {args.max_growth_mb}",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
