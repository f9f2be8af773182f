"""Success rate and closeness against odometry noise from a ``+sweep=odometry_noise`` sweep.

    python run.py -m +sweep=odometry_noise hydra/launcher=joblib hydra.launcher.n_jobs=2
    python runners/odometry_figure.py multirun/odometry_noise [--out DIR]
    python runners/odometry_figure.py docs/results/odometry_noise/records.jsonl.gz --out DIR   # from the archive

Writes ``odometry_noise.png`` (SR and closeness against the noise level k, one line per method,
mean ± 1 standard error over all paths and seeds of a level; see odg/analysis/odometry_sweep.py) and
``odometry_noise.csv`` (the aggregate: method, noise_level, n, SR, SR_se, closeness_m,
closeness_se) into ``--out`` (default: the sweep dir, or the archive's folder).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from odg.cli import user_errors  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir", type=Path, help="sweep dir, or its records.jsonl.gz archive")
    ap.add_argument("--out", type=Path, default=None, help="output dir (default: the sweep dir or the archive's folder)")
    a = ap.parse_args(argv)
    from_archive = a.sweep_dir.is_file()
    out_dir = a.out or (a.sweep_dir.parent if from_archive else a.sweep_dir)
    with user_errors():
        from odg.analysis.odometry_sweep import aggregate, figure, level_table
        from odg.analysis.results import load_sweep_records

        agg = aggregate(load_sweep_records(a.sweep_dir))
        out_dir.mkdir(parents=True, exist_ok=True)
        agg.to_csv(out_dir / "odometry_noise.csv", index=False)
        out = out_dir / "odometry_noise.png"
        name = a.sweep_dir.parent.name if from_archive else a.sweep_dir.name  # the archive's folder names the sweep
        figure(agg, title=f"Odometry noise ({name})").savefig(out, dpi=110)
        print(level_table(agg))
        print(f"[odometry_figure] {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
