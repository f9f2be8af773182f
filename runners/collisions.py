"""What was hit and why: contact summary and the cause breakdown of post-map collisions.

    python runners/collisions.py multirun/paper_n10 [--out DIR] [--env-prefix randobs]

Reads the complete ``episode.json`` records of a sweep (the per-step log is needed, so a sweep
dir, not an archive) and writes ``collisions.md`` and ``collision_causes.json`` (one entry per
contact with a post-map obstacle: its cause and the 8 steps before it) into ``--out`` (default:
the sweep dir). Causes are defined in ``odg/analysis/collision_causes.py``.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from odg.cli import user_errors  # noqa: E402


def summary_markdown(records: list[dict]) -> tuple[str, list]:
    """``collisions.md`` text and the classified post-map collision cases of ``records``."""
    import numpy as np

    from odg.analysis.collision_causes import CAUSES, breakdown
    from odg.labels import ordered_methods

    by_method = defaultdict(list)
    for r in records:
        by_method[r["method"]].append(r)
    methods = ordered_methods(list(by_method))
    head = ("| method | n | CR | SPL | SPL, no contact | post-map collisions | impacts / grazes | wall | furniture "
            "| contact time [s] | min clearance [m] (median) | pushed [m] (mean) |")
    lines = ["## Contacts", "", head, "|" + "---|" * 12]
    for m in methods:
        rs = by_method[m]
        kinds = defaultdict(int)
        for r in rs:
            for k, v in (r.get("collisions_by_kind") or {}).items():
                kinds[k] += v
        imp = sum(int(r.get("impacts", 0)) for r in rs)
        gr = sum(int(r.get("grazes", 0)) for r in rs)
        clear = [r["min_clearance_m"] for r in rs if r.get("min_clearance_m") is not None]
        lines.append(
            f"| {m} | {len(rs)} | {np.mean([bool(r['collided']) for r in rs]):.2f} "
            f"| {np.mean([r['spl'] for r in rs]):.3f} | {np.mean([r.get('spl_collision_free', np.nan) for r in rs]):.3f} "
            f"| {kinds['post_map_obstacle']} "
            f"| {imp} / {gr} | {kinds['wall']} | {kinds['furniture']} "
            f"| {np.mean([r.get('contact_time_s', 0.0) for r in rs]):.2f} "
            f"| {np.median(clear) if clear else float('nan'):.3f} "
            f"| {np.mean([r.get('obstacle_displacement_m', 0.0) for r in rs]):.3f} |")
    lines += ["", "## Causes of post-map collisions (contact onsets; one cause each)", "",
              "| method | " + " | ".join(CAUSES) + " | total | flip-flop | hidden at onset |",
              "|" + "---|" * (len(CAUSES) + 4)]
    cases_all = []
    for m in methods:
        counts, cases = breakdown(by_method[m])
        cases_all += cases
        lines.append(f"| {m} | " + " | ".join(str(counts[c]) for c in CAUSES) + f" | {sum(counts.values())} "
                     f"| {sum(c.flip_flop for c in cases)} | {sum(c.hidden_at_onset for c in cases)} |")
    lines += ["", "SPL, no contact = SPL x (the run touched nothing): SPL's shortest path treats the pushable "
              "post-map obstacles as fixed, so a run that shoves one aside can score SPL = 1. "
              "Contact counts are onsets per body (a continued contact is one); CR is the paper's (any "
              "contact). Impact: penetration >= 5 mm, normal force >= 20 N or the body pushed >= 2 cm "
              "(odg/eval/contacts.py); otherwise a graze. Causes and flags: odg/analysis/collision_causes.py "
              "(flip-flop: the selected side of d̂ changed >= 2 times in the 8 steps before contact; hidden at "
              "onset: the obstacle was beside the robot or inside the 0.3 m depth gate when the contact began)."]
    return "\n".join(lines) + "\n", cases_all


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir", type=Path)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--env-prefix", default="", help="only envs whose name starts with this")
    args = ap.parse_args(argv)
    with user_errors():
        from odg.analysis.results import load_sweep_records, report_dir
        from odg.errors import OdgError

        records = [r for r in load_sweep_records(args.sweep_dir) if str(r["env"]).startswith(args.env_prefix)]
        if not records:
            raise OdgError(f"{args.sweep_dir}: no records with env starting {args.env_prefix!r}")
        if not any(r.get("log", {}).get("direction") for r in records) and any(r.get("contacts") for r in records):
            raise OdgError(f"{args.sweep_dir}: records carry no per-step log (an archive?); run on the sweep dir")
        text, cases = summary_markdown(records)
        out = report_dir(args.sweep_dir, args.out)
        (out / "collisions.md").write_text(text)
        (out / "collision_causes.json").write_text(json.dumps([c.to_dict() for c in cases], indent=1))
        print(text)
        print(f"[collisions] {len(records)} records, {len(cases)} post-map collisions -> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
