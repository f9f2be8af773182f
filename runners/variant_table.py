"""One method under config variants, side by side, per sensor setting (odg/analysis/variant_table.py).

    python runners/variant_table.py docs/results/localizer_val/records.jsonl.gz --key localizer._target_ \
        --key localizer.max_dist_m --key localizer.confirm_m [--with RECORDS ...] [--methods A,B] [--reference V1,V2] [--out DIR]

Writes ``variant_table.md`` into ``--out`` (default: beside the records): per method, env family
and sensor setting, each variant's SR and CR with CIs over layouts, SPL, the pose error at the end, and the
successes lost and gained against the variant with every key unset, or ``--reference`` (McNemar exact).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from odg.cli import user_errors  # noqa: E402
from odg.errors import OdgError  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("records", type=Path, help="sweep dir or records.jsonl.gz archive")
    ap.add_argument("--key", action="append", required=True, help="dotted config key that tells variants apart (repeatable)")
    ap.add_argument("--with", dest="also", action="append", default=[], type=Path, metavar="RECORDS",
                    help="more records (sweep dir or archive) to set beside them, e.g. the same episodes' reference runs")
    ap.add_argument("--methods", default=None, metavar="A,B,...", help="keep these methods only")
    ap.add_argument("--compared-only", action="store_true",
                    help="leave out the (method, env, sensors) groups with a single variant")
    ap.add_argument("--reference", default=None, metavar="V1,V2,...",
                    help="the keys' values of the variant each row is tested against, as the table prints them "
                         "(default: every key unset, 'none'); e.g. 1.0 for a method's own setting")
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args(argv)
    with user_errors():
        from odg.analysis.results import load_sweep_records, report_dir
        from odg.analysis.variant_table import variant_markdown, variant_rows

        records = [r for p in (a.records, *a.also) for r in load_sweep_records(p)]
        if a.methods:
            records = [r for r in records if r["method"] in a.methods.split(",")]
        reference = None if a.reference is None else tuple(a.reference.split(","))
        if reference is not None and len(reference) != len(a.key):
            raise OdgError(f"--reference gives {len(reference)} value(s) for {len(a.key)} --key(s)")
        rows = variant_rows(records, a.key, reference)
        if a.compared_only:
            from collections import Counter

            count = Counter((r["method"], r["env"], r["sensors"]) for r in rows)
            rows = [r for r in rows if count[(r["method"], r["env"], r["sensors"])] > 1]
        md = variant_markdown(rows)
        out = report_dir(a.records, a.out)
        (out / "variant_table.md").write_text(md)
        print(md)
        print(f"[variant_table] {out / 'variant_table.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
