"""Why the robot touched a person: the counted causes of contacts with movers.

    python runners/mover_contacts.py docs/results/dynamic/records.jsonl.gz [--out DIR]

Reads a sweep dir or a records archive (the tracker's per-step log is only in a sweep dir's
records) and writes ``mover_contacts.md`` into ``--out`` (default: beside the records): per
method, each contact onset with a mover by its cause, and the flags beside it. Causes are
defined in ``odg/analysis/mover_contacts.py``.
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from odg.cli import user_errors  # noqa: E402


def summary_markdown(records: list[dict]) -> str:
    """``mover_contacts.md``: one row per method with movers in its episodes."""
    import numpy as np

    from odg.analysis.mover_contacts import CAUSES, STOPPED_MPS, breakdown
    from odg.labels import ordered_methods

    by_method = defaultdict(list)
    for r in records:
        if r.get("moving_obstacles"):
            by_method[r["method"]].append(r)
    lines = ["## Contacts with people (contact onsets; one cause each)", "",
             "| method | episodes | with a contact | contacts | " + " | ".join(CAUSES)
             + " | never_seen, in view earlier | never_seen, predicted in window | in view earlier, top past tall_m "
             "| from side or rear | hidden at onset | caution in window | robot stopped at onset "
             "| robot speed at onset [m/s] (median) |",
             "|" + "---|" * (len(CAUSES) + 12)]
    for m in ordered_methods(list(by_method)):
        rs = by_method[m]
        counts, cases = breakdown(rs)
        speed = np.median([c.robot_speed_mps for c in cases]) if cases else float("nan")
        logged = [c.caution_in_window for c in cases if c.caution_in_window is not None]
        caution = sum(logged) if logged else "–"  # no caution log: the method has no caution, or an archive
        talls = [c.tall_before_window for c in cases if c.tall_before_window is not None]
        tall = sum(talls) if talls else "–"  # the method has no tall_m
        hidden = [c for c in cases if c.cause == "never_seen"]
        predicted = "–" if any(c.tracked is None for c in hidden) else sum(any(c.tracked) for c in hidden)
        stopped = sum(c.robot_speed_mps < STOPPED_MPS for c in cases)
        lines.append(f"| {m} | {len(rs)} | {sum(1 for r in rs if r.get('moving_collisions'))} | {len(cases)} | "
                     + " | ".join(str(counts[c]) for c in CAUSES)
                     + f" | {sum(c.cause == 'never_seen' and c.seen_before_window for c in cases)} | {predicted}"
                     f" | {tall} | {sum(c.from_side_or_rear for c in cases)} | {sum(c.hidden_at_onset for c in cases)} "
                     f"| {caution} | {stopped} | {speed:.2f} |")
    lines += ["", "In view: the mover's disc inside the onboard camera's frustum, beyond the depth gate and "
              "inside the BEV grid, at some step of the 8 before the onset (from the true pose and the "
              "mover's schedule in the record). Tracked: a confirmed track of the method's tracker within "
              "0.5 m of the mover (the per-step log; archives carry none). From side or rear: the contact "
              "point outside the camera's horizontal field of view at the onset. Caution in window: odg_people's "
              "speed cap on at some step of the 8 (the per-step log). Top past tall_m: in view earlier from far "
              "enough that the image's upper edge at the person's near surface reached the method's "
              "mapper.bev.tall_m (the BEV could list it as tall). In view earlier: in view at "
              "some step between the episode's start and those 8 (a person seen, who then left the view). Predicted in "
              "window: a confirmed track near the mover at some step of the 8 while it was out of view (the "
              "tracker predicting it; the per-step log, '–' without one). Robot speed: its true "
              f"speed over the step before; stopped: below {STOPPED_MPS} m/s. Causes and flags: odg/analysis/mover_contacts.py."]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("records", type=Path, help="a sweep dir or a records.jsonl.gz archive")
    ap.add_argument("--out", type=Path, default=None)
    a = ap.parse_args(argv)
    with user_errors():
        from odg.analysis.results import load_sweep_records, report_dir
        from odg.errors import OdgError

        records = load_sweep_records(a.records)
        if not any(r.get("moving_obstacles") for r in records):
            raise OdgError(f"{a.records}: no episode with moving obstacles (an env like randobs_dynamic)")
        text = summary_markdown(records)
        out = report_dir(a.records, a.out)
        (out / "mover_contacts.md").write_text(text)
        print(text)
        print(f"[mover_contacts] {len(records)} records -> {out / 'mover_contacts.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
