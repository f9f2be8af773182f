"""Goal-pose pretraining of the goal encoder (:mod:`odg.training.goal_pose`); resumable.

    python runners/pretrain_goal.py [key=value ...]                  # e.g. steps=3000 max_minutes=20
    python runners/pretrain_goal.py freeze_encoder=true steps=1500 out_dir=checkpoints/goal_pose_probe_v5
        # the head only: a linear probe of what init_from's goal token says about the goal's pose

Keys: the fields of ``GoalPretrainConfig`` (defaults: v5 data, warm start from nomad_sim_v5).
Prints validation R² of the goal pose every ``val_every`` steps; appends a summary to
``out_dir/goal_pose.jsonl`` and (not frozen) exports the full NoMaD state dict to ``export``,
the ``init_from`` of a fine-tune with ``runners/train_policy.py``.
"""

from __future__ import annotations

import sys
from dataclasses import fields
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from omegaconf import OmegaConf  # noqa: E402

from odg.cli import user_errors  # noqa: E402
from odg.errors import OdgError  # noqa: E402
from odg.training.goal_pose import GoalPretrainConfig, pretrain  # noqa: E402


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    with user_errors():
        known = {f.name for f in fields(GoalPretrainConfig)}
        over = OmegaConf.from_dotlist(argv)
        bad = sorted(set(over) - known)
        if bad:
            raise OdgError(f"unknown key(s) {', '.join(bad)}; known: {', '.join(sorted(known))}")
        cfg = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(GoalPretrainConfig), over))
        for p in (cfg.dataset, cfg.init_from):
            if not Path(p).exists():
                raise OdgError(f"{p} not found")
        pretrain(cfg)
    return 0


if __name__ == "__main__":
    sys.exit(main())
