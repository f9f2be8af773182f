"""SR and CR against each sensor error's level from a ``+sweep=robustness`` sweep.

    python run.py -m +sweep=robustness hydra/launcher=joblib hydra.launcher.n_jobs=2
    python runners/robustness_figure.py multirun/robustness --ideal docs/results/procgen/records.jsonl.gz [--out DIR]
    python runners/robustness_figure.py docs/results/randobs_realistic/records.jsonl.gz --ideal <ideal archive> ...

Writes ``robustness.png`` (SR and CR against the level of each factor, one line per method, 95 %
CIs over layouts; odg/analysis/robustness_sweep.py), ``robustness.md`` and ``robustness.csv``
into ``--out`` (default: the sweep dir, or the archive's folder). ``--ideal`` (repeatable): the
ideal-sensor records of the same episodes, level 0 of every curve. ``--with`` (repeatable): more
erring-sensor records (e.g. the all-factor runs of the same episodes beside a one-factor sweep).
``--by-factor``: the causes per factor, level and method, and a table of the successes per path.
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
    ap.add_argument("--ideal", type=Path, action="append", default=[], help="ideal-sensor sweep dir or archive (level 0)")
    ap.add_argument("--with", dest="also", type=Path, action="append", default=[],
                    help="more erring-sensor records (sweep dir or archive)")
    ap.add_argument("--by-factor", action="store_true", help="causes per factor and level; successes per path")
    ap.add_argument("--methods", default=None, help="comma-separated methods to keep (default: all)")
    ap.add_argument("--env", default=None, help="keep the episodes of this env only (e.g. randobs)")
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args(argv)
    from_archive = a.sweep_dir.is_file()
    with user_errors():
        from odg.analysis.results import load_sweep_records, report_dir
        from odg.analysis.robustness_sweep import aggregate, cause_table, figure, level_table, level_zero, path_table

        keep = set(a.methods.split(",")) if a.methods else None
        pick = (lambda rs: [r for r in rs if (keep is None or r.get("method") in keep)
                            and (a.env is None or r.get("env") == a.env)])
        ideal = [r for p in a.ideal for r in pick(load_sweep_records(p))]
        records = pick(load_sweep_records(a.sweep_dir)) + [r for p in a.also for r in pick(load_sweep_records(p))]
        agg = aggregate(records, ideal)
        out_dir = report_dir(a.sweep_dir, a.out)
        agg.to_csv(out_dir / "robustness.csv", index=False)
        causes = cause_table(records, by_factor=a.by_factor)
        if a.by_factor:
            causes += "\n\nSuccesses per path:\n\n" + path_table(level_zero(records, ideal) + records)
        (out_dir / "robustness.md").write_text(level_table(agg) + "\n\nWhy the erring-sensor episodes ended "
                                               "(odg/analysis/robustness_sweep.py::failure_cause):\n\n" + causes + "\n")
        name = a.sweep_dir.parent.name if from_archive else a.sweep_dir.name
        figure(agg, title=f"Sensor error ({name})").savefig(out_dir / "robustness.png", dpi=110)
        print(level_table(agg))
        print(causes)
        print(f"[robustness_figure] {out_dir / 'robustness.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
