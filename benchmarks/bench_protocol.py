"""Whole-protocol wall time: the paper's 72 episodes with the joblib launcher at 1 and 2 workers.

    python benchmarks/bench_protocol.py [--workers 1,2] [--no-scaling] [--out benchmarks/out/protocol]
                                        [--reference docs/results/paper/records.jsonl.gz]
                                        [--json PATH | --update-tracked] [-- extra run.py overrides]

Each worker count runs ``python run.py -m +sweep=paper hydra/launcher=joblib
hydra.launcher.n_jobs=N`` into a fresh sweep dir (exactly what a user runs, trajectory plots
included) and reports wall time, episodes per minute and parallel efficiency
``T(1) / (N * T(N))``. The records of every run are compared with ``--reference``: the current
archive of the paper protocol (``docs/results/paper/records.jsonl.gz``, the shipped policy) by
default, or any ``results.csv`` or records archive: per metric column, how many of the 72
episodes are identical and the largest difference. The archive was made on one machine; another
CPU may differ in the last bits of the policy's float kernels, which the closed loop amplifies
(docs/performance.md).

Then, unless ``--no-scaling``, how the cost of one episode grows with the policy's number of
samples (1, 8, 32) and the onboard camera resolution (96x96, 160x120, 320x240): the same
60-step odg_full episode on randobs in-process, with the median per-stage latency of its
control cycles, so a user can see which stage scales with what.

Last line, for scripts: ``protocol_wall_s=<s> workers=<N> efficiency=<e>`` (the largest N).
Every printed figure also goes to ``--json`` (``benchmarks/_results.py``): ``figures.runs`` (per
worker count: wall time, episodes, episodes/min, efficiency, the comparison with the reference),
``figures.scaling`` (per case: episode wall time and per-stage medians) and ``figures.summary``
(the last line).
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


def run_protocol(workers: int, out: Path, extra: list[str]) -> tuple[float, int]:
    """Wall time (s) and the number of ``[episode]`` lines of one sweep."""
    sweep = out / f"workers{workers}"
    if sweep.exists():
        shutil.rmtree(sweep)  # fresh: a resumed sweep would skip every episode
    cmd = [sys.executable, "run.py", "-m", "+sweep=paper", "hydra/launcher=joblib",
           f"hydra.launcher.n_jobs={workers}", f"hydra.sweep.dir={sweep}", *extra]
    env = dict(os.environ, WANDB_MODE="disabled")
    print(f"\n$ {' '.join(cmd[1:])}", flush=True)
    t = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-3000:] + proc.stderr[-3000:])
        raise SystemExit(f"protocol run with {workers} worker(s) failed (exit {proc.returncode})")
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
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "out" / "protocol")
    ap.add_argument("--reference", type=Path, default=DEFAULT_REFERENCE)
    ap.add_argument("--no-scaling", action="store_true")
    add_json_argument(ap, __file__)
    a = ap.parse_args(argv)
    check_writable(a.json)
    workers = sorted({int(w) for w in a.workers.split(",")})
    a.out.mkdir(parents=True, exist_ok=True)
    print(f"paper protocol (72 episodes), {os.cpu_count()} CPUs, workers {workers}, extra overrides {extra or 'none'}")
    walls, counts, comparisons = {}, {}, {}
    for n in workers:
        walls[n], counts[n] = run_protocol(n, a.out, extra)
        comparisons[n] = compare(a.out / f"workers{n}", a.reference.resolve())
    n_max = max(workers)
    t1 = walls.get(1)
    print("\n  workers  wall_s  episodes/min  efficiency")
    for n in workers:
        eff = t1 / (n * walls[n]) if t1 else float("nan")
        print(f"  {n:7d} {walls[n]:7.1f} {72 / walls[n] * 60:13.1f} {eff:11.2f}")
    scale = None if a.no_scaling else scaling()
    eff = t1 / (n_max * walls[n_max]) if t1 else float("nan")
    print(f"protocol_wall_s={walls[n_max]:.1f} workers={n_max} efficiency={eff:.2f}")
    write_results(a.json, __file__, protocol_figures(walls, counts, comparisons, scale, extra), args=a, argv=full_argv)
    return 0


def protocol_figures(walls: dict, counts: dict, comparisons: dict, scale: list | None, extra: list[str]) -> dict:
    """The JSON ``figures`` of a run: what the tables above print, units in the key names
    (``episodes_per_min`` as in the table: 72 episodes / wall time; efficiency ``T(1) / (N T(N))``,
    null without a 1-worker run)."""
    t1, n_max = walls.get(1), max(walls)
    runs = {}
    for n in sorted(walls):
        runs[str(n)] = {
            "workers": n,
            "wall_s": walls[n],
            "wall_min": walls[n] / 60,
            "episodes_counted": counts[n],
            "episodes_per_min": 72 / walls[n] * 60,
            "episodes_counted_per_min": counts[n] / walls[n] * 60,
            "parallel_efficiency": t1 / (n * walls[n]) if t1 else None,
            "vs_reference": comparisons.get(n),
        }
    return {
        "episodes": 72,
        "cpu_count": os.cpu_count(),
        "workers": sorted(walls),
        "extra_overrides": extra,
        "runs": runs,
        "scaling": scale,
        "summary": {  # the last printed line
            "protocol_wall_s": walls[n_max],
            "workers": n_max,
            "parallel_efficiency": t1 / (n_max * walls[n_max]) if t1 else None,
        },
    }


if __name__ == "__main__":
    raise SystemExit(main())
