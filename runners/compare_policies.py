"""The same sweep under two policies, paired by episode: what a checkpoint swap changed.

    python runners/compare_policies.py BEFORE AFTER [--labels v1 v10] [--env-prefix randobs] [--out FILE]

BEFORE and AFTER are sweep dirs or their ``records.jsonl.gz`` archives (e.g. an archive made with
``policy=nomad_sim_v1`` and the same sweep rerun with the default policy). Prints, and writes to
``--out`` (Markdown), one row per method present in both: SR, closeness, CR and SPL before and
after, the paired difference and its p (raw and Holm over the table); see
``odg/analysis/policy_compare.py`` for the tests and the unit of replication.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from odg.cli import user_errors  # noqa: E402


def provenance_note(loaded: tuple[list[dict], list[dict]], labels: tuple[str, str]) -> str:
    """What else differed between the two runs besides the policy (records' ``provenance``):
    each is a possible cause of a difference the table gives to the checkpoint."""
    from odg.eval.provenance import differences

    if not any(r.get("provenance") for side in loaded for r in side):
        return ("\nNeither run recorded its provenance (commit, libraries, CPU: records made before "
                "odg/eval/provenance.py): a difference may also come from those.\n")
    diff = differences(*loaded)
    if not diff:
        return "\nBoth runs: one commit, the same libraries and CPU (records' `provenance`).\n"
    lines = ["\nBesides the policy the two runs differ in (records' `provenance`; None: not recorded):\n"]
    for k, (b, c) in diff.items():
        lines.append(f"- `{k}`: {labels[0]} {', '.join(b)}; {labels[1]} {', '.join(c)}\n")
    return "".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    ap.add_argument("--labels", nargs=2, default=("before", "after"), metavar=("BEFORE", "AFTER"))
    ap.add_argument("--env-prefix", default="", help="only envs whose name starts with this (e.g. randobs)")
    ap.add_argument("--out", type=Path, default=None, help="also write the table here (Markdown)")
    a = ap.parse_args(argv)
    with user_errors():
        from odg.analysis.policy_compare import agreement_markdown, compare_policies, deltas_markdown, replay_agreement
        from odg.analysis.results import _without, load_sweep_records, records_to_frame
        from odg.errors import OdgError

        frames, loaded = [], []
        for p in (a.before, a.after):  # the policy is what differs: out of the condition hash, the rest stays in
            records = [dict(r, config=_without(r.get("config") or {}, ["policy"])) for r in load_sweep_records(p)
                       if str(r["env"]).startswith(a.env_prefix)]
            if not records:
                raise OdgError(f"{p}: no episode with an env starting {a.env_prefix!r}")
            loaded.append(records)
            frames.append(records_to_frame(records, with_env_seed=True))
        deltas, cond_diff = compare_policies(*frames)
        if not deltas:
            raise OdgError(f"{a.before} and {a.after} share no method")
        md = deltas_markdown(deltas, tuple(a.labels))
        if cond_diff:
            md += (f"\n{cond_diff} matched pairs differ in a config key besides the method's and the policy "
                   "(their condition hash), e.g. a key added between the two runs; they are paired all the same.\n")
        md += agreement_markdown(replay_agreement(*loaded), tuple(a.labels))
        md += provenance_note(tuple(loaded), tuple(a.labels))
        print(md, end="")
        if a.out:
            a.out.parent.mkdir(parents=True, exist_ok=True)
            a.out.write_text(md)
            print(f"[compare] -> {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
