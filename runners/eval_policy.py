"""Is the policy good enough? Unguided exploration and goal reaching in unseen rooms.

    python runners/eval_policy.py --rooms 20 --seconds 60 [--checkpoint PATH] [--out DIR] [--masked-goal-control]
    python runners/eval_policy.py --resummarize docs/results/policy_eval_v10   # summary + gates from the archive
    python runners/eval_policy.py --resummarize DIR --seed 10                # an archive made with --seed 10
    python runners/eval_policy.py --compare DIR_A DIR_B    # two checkpoints on the same goal trials: exact McNemar

The command line of :mod:`odg.training.policy_eval` (what is driven, measured and gated, and
what is written to ``--out``: its docstring).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from odg.cli import user_errors  # noqa: E402
from odg.config import policy_checkpoint  # noqa: E402
from odg.training import policy_eval as pe  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", default=str(policy_checkpoint()), help="default: policy=nomad_sim's")
    ap.add_argument("--rooms", type=int, default=20)
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--goal-trials", type=int, default=10)
    ap.add_argument("--goal-seconds", type=float, default=40.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--masked-goal-control", action="store_true",
                    help="also drive the goal trials with the goal masked (is the goal image used?)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default="outputs/policy_eval")
    ap.add_argument("--resummarize", metavar="DIR", help="only print the summary and gates of an archived run")
    ap.add_argument("--compare", nargs=2, metavar=("DIR_A", "DIR_B"),
                    help="only compare two archived runs' goal-conditioned passes, paired by trial seed")
    a = ap.parse_args(argv)
    with user_errors():
        if a.resummarize:
            return pe.resummarize(a.resummarize, a.seed)
        if a.compare:
            print(json.dumps(pe.compare(*a.compare, seed=a.seed)))
            return 0
        pe.evaluate(a.checkpoint, rooms=a.rooms, seconds=a.seconds, goal_trials=a.goal_trials,
                    goal_seconds=a.goal_seconds, seed=a.seed, masked_goal_control=a.masked_goal_control,
                    threads=a.threads, out=a.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
