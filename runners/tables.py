"""Paper Tables 1 and 2 from a sweep directory.

    python runners/tables.py multirun/paper [--out DIR]

(Re)writes ``<sweep_dir>/results.csv`` from the complete ``episode.json`` records below the sweep
dir, then writes ``table_<env>.md`` / ``table_<env>.tex`` per env (``noobs`` -> Table 1,
``randobs`` -> Table 2) and ``summary.txt`` into the sweep dir (or ``--out``), and prints the
Markdown tables and the summary.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from odg.cli import user_errors  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir", type=Path, help="multirun sweep directory holding episode dirs")
    ap.add_argument("--out", type=Path, default=None, help="output dir (default: the sweep dir)")
    ap.add_argument("--wandb", action="store_true",
                    help="also log results.csv as a wandb table (offline unless WANDB_MODE=online)")
    args = ap.parse_args(argv)
    with user_errors():
        from odg.eval.results import load_sweep_records, records_to_frame, write_results_csv
        from odg.eval.tables import all_tables, summary_text

        sweep = args.sweep_dir
        records = load_sweep_records(sweep)
        csv = write_results_csv(sweep, records)
        df = records_to_frame(records)
        out = args.out or sweep
        out.mkdir(parents=True, exist_ok=True)
        for env, (md, tex) in all_tables(df).items():
            (out / f"table_{env}.md").write_text(md)
            (out / f"table_{env}.tex").write_text(tex)
            print(md)
        summary = summary_text(df)
        (out / "summary.txt").write_text(summary)
        print(summary, end="")
        print(f"[tables] {len(df)} episodes -> {csv}; tables and summary.txt in {out}")
        if args.wandb:
            _log_wandb(df, sweep)
    return 0


def _log_wandb(df, sweep: Path) -> None:
    """One wandb run per sweep holding the per-episode results table."""
    import os

    try:
        import wandb

        run = wandb.init(project="odg", name=f"sweep-{sweep.name}", job_type="summary", dir=str(sweep),
                         mode=os.environ.get("WANDB_MODE", "offline"), reinit="finish_previous")
        run.log({"results": wandb.Table(dataframe=df)})
        run.finish()
    except Exception as e:  # noqa: BLE001 - tables are already written locally
        print(f"warning: wandb unavailable ({type(e).__name__}); tables stay local", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
