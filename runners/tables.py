"""Paper Tables 1 and 2 from a sweep directory (and tables with confidence intervals).

    python runners/tables.py multirun/paper [--out DIR] [--archive]
    python runners/tables.py multirun/procgen --ci     # force the CI tables (--no-ci: never)
    python runners/tables.py docs/results/procgen/records.jsonl.gz   # every table from an archive
    python runners/tables.py docs/results/paper_n10/records.jsonl.gz --env-prefix randobs \
        --methods odg_noca,odg_full --out DIR                          # the tables of a subset

(Re)writes ``results.csv`` from the complete ``episode.json`` records below the sweep dir, then
``table_<env>.md`` / ``table_<env>.tex`` per env (``noobs`` -> Table 1, ``randobs`` -> Table 2)
and ``summary.txt``, all into the sweep dir or, with ``--out DIR``, all into DIR (nothing is
written beside the input then), and prints the Markdown tables and the summary. Generated
layouts (``procgen_0``, ``procgen_1``, ...) are pooled into one table per family
(``table_procgen.*``).

It may run while the sweep is going: when the sweep dir's ``multirun.yaml`` names jobs that have
no record yet, it first prints a progress table (done / expected / failed per method, env, path)
and each Markdown table ends with a note that the sweep is incomplete
(``odg/analysis/sweep_progress.py``).

With ``--ci``, or by default when every (method, env, path) cell holds n >= 5 episodes, it also
writes ``table_ci.md/.tex`` (per method ``mean [95 % bootstrap CI]`` of SR, Clo., CR, SPL over
all episodes, and per env when there are several) and ``table_paired.md/.tex`` (``odg_full``
minus each other method over the same episodes: cluster-bootstrap CI, exact McNemar /
permutation p and Holm-adjusted p); CIs resample layouts (or (env, path) scenes), not episodes;
see ``odg/analysis/stats.py`` and ``odg/analysis/pvalues.py``.

The input may be a records archive (``records.jsonl.gz``, ``odg/analysis/archive.py``) instead of
a sweep dir: outputs then go next to it, or into ``--out``. ``--archive`` (on a sweep dir) also
writes ``records.jsonl.gz`` next to the tables, from which this runner rebuilds every table.

``--env-prefix`` and ``--methods`` keep only the records of those envs (name prefix) and methods
before anything is written: the tables of one part of a sweep from the sweep's own archive
(``docs/results/paper_n10/randobs/`` is made so, see ``docs/results/README.md``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from odg.cli import user_errors  # noqa: E402
from odg.errors import OdgError  # noqa: E402

AUTO_CI_N = 5  # the CI tables are written by default from this many episodes per cell


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir", type=Path,
                    help="multirun sweep directory holding episode dirs, or its records.jsonl.gz archive")
    ap.add_argument("--out", type=Path, default=None, help="output dir (default: the sweep dir)")
    ap.add_argument("--ci", action=argparse.BooleanOptionalAction, default=None,
                    help=f"write the confidence-interval and paired tables (default: when n >= {AUTO_CI_N} per cell)")
    ap.add_argument("--paired", action=argparse.BooleanOptionalAction, default=True,
                    help="with the CI tables, also the paired tables (--no-paired: only table_ci; the paired "
                         "tables' permutation tests take most of the time)")
    ap.add_argument("--archive", action="store_true",
                    help="also write records.jsonl.gz (all records, per-step log dropped) next to the tables")
    ap.add_argument("--reference", action="append", default=[], metavar="METHOD",
                    help="also write table_paired_<METHOD>.md/.tex: METHOD minus every other method on the same "
                         "episodes (repeatable; table_paired.md stays odg_full's)")
    ap.add_argument("--env-prefix", default="", metavar="PREFIX",
                    help="only the records of envs whose name starts with PREFIX (e.g. randobs)")
    ap.add_argument("--methods", default=None, metavar="A,B,...",
                    help="only the records of these methods (comma-separated)")
    ap.add_argument("--with", dest="also", action="append", default=[], type=Path, metavar="RECORDS",
                    help="also the records of this sweep dir or archive (repeatable: e.g. a block's other seed, "
                         "archived apart); an episode in two inputs is an error")
    ap.add_argument("--wandb", action="store_true",
                    help="also log results.csv as a wandb table (offline unless WANDB_MODE=online)")
    args = ap.parse_args(argv)
    with user_errors():
        from odg.analysis.results import load_sweep_records, records_to_frame, write_results_csv
        from odg.analysis.stats import min_cell_count, with_families
        from odg.analysis.tables import all_tables, summary_text

        try:
            records = load_sweep_records(args.sweep_dir)
        except OdgError:
            _print_progress(args.sweep_dir)  # a sweep that has no record yet: still say what it expects
            raise
        records = _with_more(records, args.also)
        subset = bool(args.env_prefix) or args.methods is not None or bool(args.also)
        if subset:  # a part of the sweep: its progress against the whole sweep would say "incomplete"
            records, progress = _select(records, args.env_prefix, args.methods), None
        else:
            progress = _print_progress(args.sweep_dir, records)  # a sweep still running: each cell so far
        from_archive = args.sweep_dir.is_file()
        sweep = args.sweep_dir.parent if from_archive else args.sweep_dir
        out = args.out or sweep
        out.mkdir(parents=True, exist_ok=True)
        csv = write_results_csv(out, records)  # everything goes to --out, nothing beside the input
        df = records_to_frame(records)
        pooled = with_families(df).drop(columns="layout")  # procgen_0..29 -> procgen; noobs stays
        for env, (md, tex) in all_tables(pooled).items():
            if progress is not None and not progress.complete:
                from odg.analysis.sweep_progress import incomplete_note

                md += incomplete_note(progress)
            (out / f"table_{env}.md").write_text(md)
            (out / f"table_{env}.tex").write_text(tex)
            print(md)
        summary = summary_text(pooled)
        (out / "summary.txt").write_text(summary)
        print(summary, end="")
        n_cell = min_cell_count(df)
        if args.ci or (args.ci is None and n_cell >= AUTO_CI_N):
            _write_ci_tables(records_to_frame(records, with_env_seed=True), out, args.reference, args.paired)
        if args.archive and from_archive:
            print("[tables] the input is an archive already: --archive ignored")
        elif args.archive:
            from odg.analysis.archive import ARCHIVE_NAME, write_archive

            print(f"[tables] records archive -> {write_archive(records, out / ARCHIVE_NAME, root=sweep)}")
        print(f"[tables] {len(df)} episodes -> {csv}; tables and summary.txt in {out}")
        if args.wandb:
            _log_wandb(df, sweep)
    return 0


def _with_more(records: list[dict], more: list[Path]) -> list[dict]:
    """``records`` and those of each of ``more`` (sweep dirs or archives); one line naming the
    episode when an episode (``odg.analysis.results.episode_key``) is in two of them."""
    from odg.analysis.results import episode_key, load_sweep_records

    seen = {episode_key(r) for r in records}
    out = list(records)
    for src in more:
        for r in load_sweep_records(src):
            k = episode_key(r)
            if k in seen:
                raise OdgError(f"--with {src}: episode {r['method']} {r['env']} path={r['path']} seed={r['seed']} "
                               "is in an input already")
            seen.add(k)
            out.append(r)
    return out


def _select(records: list[dict], env_prefix: str = "", methods: str | None = None) -> list[dict]:
    """The records of envs named ``env_prefix...`` and of ``methods`` (comma-separated; None: all)."""
    keep = None if methods is None else {m.strip() for m in methods.split(",") if m.strip()}
    out = [r for r in records if str(r.get("env", "")).startswith(env_prefix)
           and (keep is None or r.get("method") in keep)]
    if not out:
        raise OdgError(f"no record left after --env-prefix {env_prefix!r} --methods {methods!r}")
    return out


def _print_progress(sweep_dir: Path, records=None):
    """Print the per-cell progress table of a sweep dir whose sweep config (``multirun.yaml``) is
    known and not finished (a one-line note when it is); returns its :class:`SweepCells` or None."""
    if not sweep_dir.is_dir():
        return None
    from odg.analysis.sweep_progress import progress_markdown, sweep_cells

    progress = sweep_cells(sweep_dir, records)
    if progress is None:
        return None
    if progress.complete:
        print(f"[tables] sweep complete: {progress.done}/{progress.expected} episodes")
    else:
        print(progress_markdown(progress))
    return progress


def _write_ci_tables(df, out: Path, references=(), paired: bool = True) -> None:
    """table_ci.md/.tex and (``paired``) table_paired.md/.tex (paired ones only with odg_full
    present), and table_paired_<ref>.md/.tex for each other reference method asked for."""
    from odg.analysis.tables_ci import ci_latex, ci_markdown, paired_latex, paired_markdown

    md = ci_markdown(df)
    (out / "table_ci.md").write_text(md)
    (out / "table_ci.tex").write_text(ci_latex(df))
    print(md)
    if not paired:
        return
    pmd = paired_markdown(df)
    if pmd:
        (out / "table_paired.md").write_text(pmd)
        (out / "table_paired.tex").write_text(paired_latex(df))
        print(pmd)
    else:
        print("[tables] no odg_full episodes: no paired comparison")
    for ref in references:
        pmd = paired_markdown(df, ref)
        if not pmd:
            raise OdgError(f"--reference {ref}: no episodes of that method")
        (out / f"table_paired_{ref}.md").write_text(pmd)
        (out / f"table_paired_{ref}.tex").write_text(paired_latex(df, ref))
        print(pmd)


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
