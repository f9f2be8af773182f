"""Whole-protocol wall time: the paper's 72 episodes (and a procgen slice) with the joblib launcher,
per inference engine, at 1 and 2 workers.

    python benchmarks/bench_protocol.py [--workers 1,2] [--engines fast[,onnx,exact,eager]]
                                        [--slices paper[,procgen]] [--no-scaling] [--out benchmarks/out/protocol]
                                        [--reference docs/results/paper/records.jsonl.gz]
                                        [--json PATH | --update-tracked] [-- extra run.py overrides]

Each slice x engine x worker count runs ``python run.py -m <slice's sweep> policy.engine=E
hydra/launcher=joblib hydra.launcher.n_jobs=N`` into a fresh sweep dir (exactly what a user runs,
trajectory plots included) and reports wall time, episodes per minute and parallel efficiency
``T(1) / (N * T(N))``. The slices (``SLICES``): ``paper`` = ``+sweep=paper`` (72 episodes);
``procgen`` = ``+sweep=procgen`` on eval offices 0-1 (6 methods x 2 offices x 3 paths = 36
episodes). The engines run in the order given, side by side in one invocation, so their
episodes/min are comparable (the machine's speed varies 2-3x between machines).

The records of every run are compared with the slice's reference: the current archive
(``docs/results/paper/records.jsonl.gz`` for the paper slice, or ``--reference``: any
``results.csv`` or records archive; ``docs/results/procgen/records.jsonl.gz`` for the procgen
slice) and, for every engine after the first, the first engine's run of the same slice and worker
count: per metric column, how many episodes are identical and the largest difference. The
archive was made on one machine; another CPU may differ in the last bits of the policy's float
kernels, which the closed loop amplifies (docs/performance.md). For the paired tests between two
engines' runs, ``python runners/compare_policies.py <out>/paper_fast_workers2 <out>/paper_onnx_workers2``.

Then, unless ``--no-scaling``, how the cost of one episode grows with the policy's number of
samples (1, 8, 32) and the onboard camera resolution (96x96, 160x120, 320x240): the same
60-step odg_full episode on randobs in-process, with the median per-stage latency of its
control cycles, so a user can see which stage scales with what.

Last line, for scripts: ``protocol_wall_s=<s> workers=<N> efficiency=<e>`` (the paper slice, the
first engine, the largest N). Every printed figure also goes to ``--json``
(``benchmarks/_results.py``): ``figures.runs`` (per slice/engine/worker count: wall time,
episodes, episodes/min, efficiency, the comparisons), ``figures.scaling`` (per case: episode wall
time and per-stage medians) and ``figures.summary`` (the last line).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from _results import add_json_argument, check_writable, write_results  # noqa: E402

#: the paper protocol's current archive (the shipped policy; docs/results/README.md)
DEFAULT_REFERENCE = ROOT / "docs" / "results" / "paper" / "records.jsonl.gz"
METRICS = ["success", "closeness_m", "collided", "collisions", "spl", "path_length_m", "steps"]
#: slice -> (run.py overrides, expected episodes, the current archive that holds the same episodes)
SLICES = {
    "paper": (["+sweep=paper"], 72, DEFAULT_REFERENCE),
    # two eval offices of the 30: a command-line sweep of a key in the sweep file's params replaces
    # its values there (Hydra's basic sweeper, the later override of a key wins)
    "procgen": (["+sweep=procgen", "env.seed=0,1"], 36,
                ROOT / "docs" / "results" / "procgen" / "records.jsonl.gz"),
}


def sweep_dir(out: Path, slice_: str, engine: str, workers: int) -> Path:
    return out / f"{slice_}_{engine}_workers{workers}"


def run_protocol(workers: int, out: Path, extra: list[str], slice_: str = "paper", engine: str = "fast") -> tuple[float, int]:
    """Wall time (s) and the number of ``[episode]`` lines of one sweep."""
    sweep = sweep_dir(out, slice_, engine, workers)
    if sweep.exists():
        shutil.rmtree(sweep)  # fresh: a resumed sweep would skip every episode
    cmd = [sys.executable, "run.py", "-m", *SLICES[slice_][0], f"policy.engine={engine}", "hydra/launcher=joblib",
           f"hydra.launcher.n_jobs={workers}", f"hydra.sweep.dir={sweep}", *extra]
    env = dict(os.environ, WANDB_MODE="disabled")
    print(f"\n$ {' '.join(cmd[1:])}", flush=True)
    t = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-3000:] + proc.stderr[-3000:])
        raise SystemExit(f"{slice_} run with engine {engine}, {workers} worker(s) failed (exit {proc.returncode})")
    n = sum(1 for line in proc.stdout.splitlines() if line.startswith("[episode]"))
    print(f"  {n} episodes in {wall:.1f} s ({n / wall * 60:.1f} episodes/min)", flush=True)
    return wall, n


def _frame(path: Path):
    """The metric table of a ``results.csv``, a records archive (``*.jsonl.gz``) or a sweep dir."""
    import pandas as pd

    from odg.analysis.archive import collect_records, load_archive

    if path.is_dir():
        return pd.DataFrame(collect_records(path))
    if path.name.endswith(".jsonl.gz"):
        return pd.DataFrame(load_archive(path))
    return pd.read_csv(path)


def compare(new_results: Path, reference: Path) -> dict | None:
    """Print (and return) how many episodes of ``new_results`` (a sweep dir, a ``results.csv``
    or an archive) match ``reference`` per metric column; None without a reference."""
    import numpy as np

    if not reference.exists():
        print(f"  (no reference {reference}: comparison skipped)")
        return None
    key = ["method", "env", "path", "seed"]
    new = _frame(new_results).set_index(key).sort_index()
    ref = _frame(reference).set_index(key).sort_index()
    common = new.index.intersection(ref.index)
    reference = reference.resolve()
    shown = reference.relative_to(ROOT) if reference.is_relative_to(ROOT) else reference
    print(f"  vs {shown}: {len(common)} common episodes")
    out = {"reference": str(shown), "common_episodes": len(common), "columns": {}}
    for col in METRICS:
        a, b = new.loc[common, col], ref.loc[common, col]
        same = int((a == b).sum())
        diff = np.abs(a.astype(float) - b.astype(float)).max()
        print(f"    {col:14s} identical in {same:3d}/{len(common)}   max |diff| {diff:.4g}")
        out["columns"][col] = {"identical_episodes": same, "max_abs_diff": float(diff)}
    by = lambda d: d.groupby(level=[0, 1])[["success", "closeness_m", "collided", "spl"]].mean()  # noqa: E731
    delta = (by(new.loc[common]) - by(ref.loc[common])).abs().max()
    print("    table cells (mean per method x env), largest change: "
          + ", ".join(f"{k} {v:.3f}" for k, v in delta.items()))
    out["table_cells_max_abs_change"] = {k: float(v) for k, v in delta.items()}
    return out


def scaling() -> list[dict]:
    """Per-episode cost against num_samples and onboard resolution (in-process, 60 steps); returns
    one dict of the printed figures per case."""
    import numpy as np
    from hydra import compose, initialize_config_dir

    from odg.config import CONF_DIR
    from odg.factory import build_method, build_parts
    from odg.eval.episode import run_episode

    base = ["method=odg_full", "env=randobs", "path=1", "episode.time_budget_s=15", "episode.stop_radius=0.0"]
    cases = [("num_samples", f"policy.num_samples={k}", k) for k in (1, 8, 32)]
    cases += [("resolution", f"camera.width={w},camera.height={h}", f"{w}x{h}") for w, h in ((96, 96), (160, 120), (320, 240))]
    print("\n[scaling: one 60-step odg_full episode on randobs, median ms per control cycle]")
    rows = []
    print(f"  {'knob':12s} {'value':>8s} {'episode_s':>9s} {'render':>7s} {'bev+sel':>7s} {'encode':>7s} {'sample':>7s} "
          f"{'physics':>7s} {'cycle':>7s}")
    for knob, override, value in cases:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose(config_name="config", overrides=base + override.split(","))
        parts = build_parts(cfg)
        method = build_method(cfg, parts)
        scene = parts.scene(1)
        try:
            t = time.perf_counter()
            res = run_episode(scene, method, parts.settings, seed=0)
            wall = time.perf_counter() - t
        finally:
            scene.world.close()
        s = res.stage_ms
        print(f"  {knob:12s} {str(value):>8s} {wall:9.2f} {s['render']:7.2f} {s['bev_select']:7.2f} {s['encode']:7.2f} "
              f"{s['sample']:7.2f} {s['physics']:7.2f} {s['cycle']:7.2f}   ({res.steps} steps)", flush=True)
        assert np.isfinite(wall)
        rows.append({"knob": knob, "value": value, "override": override, "episode_s": wall,
                     **{f"{k}_ms": s[k] for k in ("render", "bev_select", "encode", "sample", "physics", "cycle")},
                     "steps": res.steps})
    return rows


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    full_argv, extra = list(argv), []
    if "--" in argv:
        i = argv.index("--")
        argv, extra = argv[:i], argv[i + 1:]
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--engines", default="fast", help="policy.engine values, comma-separated, run side by side")
    ap.add_argument("--slices", default="paper", help=f"comma-separated, of {', '.join(SLICES)}")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "out" / "protocol")
    ap.add_argument("--reference", type=Path, default=DEFAULT_REFERENCE, help="the paper slice's reference")
    ap.add_argument("--no-scaling", action="store_true")
    add_json_argument(ap, __file__)
    a = ap.parse_args(argv)
    check_writable(a.json)
    workers = sorted({int(w) for w in a.workers.split(",")})
    engines = [e for e in a.engines.split(",") if e]
    slices = [s for s in a.slices.split(",") if s]
    unknown = sorted(set(slices) - set(SLICES))
    if unknown:
        ap.error(f"unknown slice {unknown[0]!r}: choose from {', '.join(SLICES)}")
    a.out.mkdir(parents=True, exist_ok=True)
    print(f"{os.cpu_count()} CPUs, slices {slices}, engines {engines}, workers {workers}, "
          f"extra overrides {extra or 'none'}")
    runs = []
    for sl in slices:
        _, expected, reference = SLICES[sl]
        reference = a.reference if sl == "paper" else reference
        for engine in engines:
            for n in workers:
                wall, count = run_protocol(n, a.out, extra, sl, engine)
                here = sweep_dir(a.out, sl, engine, n)
                run = {"slice": sl, "engine": engine, "workers": n, "wall_s": wall, "episodes": expected,
                       "episodes_counted": count, "sweep_dir": str(here), "vs_reference": compare(here, reference)}
                if engine != engines[0]:
                    run["vs_" + engines[0]] = compare(here, sweep_dir(a.out, sl, engines[0], n))
                runs.append(run)
    figures = protocol_figures(runs, extra)
    print("\n  slice    engine  workers  wall_s  episodes/min  efficiency")
    for r in figures["runs"]:
        eff = r["parallel_efficiency"]
        print(f"  {r['slice']:8s} {r['engine']:7s} {r['workers']:7d} {r['wall_s']:7.1f} {r['episodes_per_min']:13.1f} "
              f"{eff if eff is not None else float('nan'):11.2f}")
    figures["scaling"] = None if a.no_scaling else scaling()
    last = figures["summary"]
    eff = last["parallel_efficiency"]
    print(f"protocol_wall_s={last['protocol_wall_s']:.1f} workers={last['workers']} "
          f"efficiency={eff if eff is not None else float('nan'):.2f}")
    write_results(a.json, __file__, figures, args=a, argv=full_argv)
    return 0


def protocol_figures(runs: list[dict], extra: list[str]) -> dict:
    """The JSON ``figures`` of a run: what the tables above print, units in the key names
    (``episodes_per_min``: the episodes the run printed / wall time, the slice's ``episodes`` unless
    extra overrides changed the sweep; efficiency ``T(1) / (N T(N))`` of the
    same slice and engine, null without its 1-worker run). ``summary``: the paper slice (else the
    first), its first engine, the largest worker count. ``scaling`` is None here: main fills it
    in after the table is printed (the scaling runs take minutes)."""
    t1 = {(r["slice"], r["engine"]): r["wall_s"] for r in runs if r["workers"] == 1}
    out = []
    for r in runs:
        t = t1.get((r["slice"], r["engine"]))
        out.append({**r, "wall_min": r["wall_s"] / 60,
                    "episodes_per_min": r["episodes_counted"] / r["wall_s"] * 60,
                    "parallel_efficiency": t / (r["workers"] * r["wall_s"]) if t else None})
    first = "paper" if any(r["slice"] == "paper" for r in out) else out[0]["slice"]
    last = max((r for r in out if r["slice"] == first and r["engine"] == out[0]["engine"]), key=lambda r: r["workers"])
    return {
        "cpu_count": os.cpu_count(),
        "slices": {k: {"overrides": SLICES[k][0], "episodes": SLICES[k][1]} for k in dict.fromkeys(r["slice"] for r in runs)},
        "engines": list(dict.fromkeys(r["engine"] for r in runs)),
        "workers": sorted({r["workers"] for r in runs}),
        "extra_overrides": extra,
        "runs": out,
        "scaling": None,
        "summary": {  # the last printed line
            "protocol_wall_s": last["wall_s"],
            "workers": last["workers"],
            "parallel_efficiency": last["parallel_efficiency"],
        },
    }


if __name__ == "__main__":
    raise SystemExit(main())
