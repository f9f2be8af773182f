"""Does a checkpoint read its goal image? The open-loop probe of :mod:`odg.training.goal_probe`.

    python runners/probe_goal.py --checkpoint checkpoints/nomad_sim_v5.pth [more ...] [--views 150] [--out DIR]
    python runners/probe_goal.py --resummarize docs/results/goal_probe   # the summaries, from the archived records

On views drawn from the validation trajectories of the v5 data (conf/train.yaml's split, never
trained on): hit rate of the conditioned alternative with the goal image and with it masked,
chance, and the exact sign test over views; every checkpoint sees the same views and the same
noise. Writes ``goal_probe.json`` (per checkpoint path, a summary and the records) to ``--out``.
150 views (~600 view-alternative pairs) take ~2.5 min per checkpoint on 2 cores.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from odg.cli import user_errors  # noqa: E402
from odg.errors import OdgError  # noqa: E402


def _print(summ: dict) -> None:
    print("\n".join(f"{k:22s} {v:.3f}" if isinstance(v, float) else f"{k:22s} {v}" for k, v in summ.items()), flush=True)


def resummarize(path: str) -> int:
    """Recompute and print each checkpoint's summary of an archived ``goal_probe.json`` (or its
    folder) from its stored records: the README's probe table rebuilds with this."""
    from odg.training.goal_probe import ProbeRecord, summarize_probe

    p = Path(path)
    p = p / "goal_probe.json" if p.is_dir() else p
    if not p.exists():
        raise OdgError(f"{p} not found")
    for ckpt, entry in json.loads(p.read_text()).items():
        head = {k: entry["summary"][k] for k in ("checkpoint", "dataset", "threads")}
        _print({**head, **summarize_probe([ProbeRecord(**r) for r in entry["records"]])})
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", nargs="+", default=[str(ROOT / "checkpoints/nomad_sim_v5.pth")])
    ap.add_argument("--dataset", default=str(ROOT / "data/sim_dataset_v5.npz"))
    ap.add_argument("--views", type=int, default=150)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default="outputs/goal_probe")
    ap.add_argument("--resummarize", metavar="DIR", help="only print the summaries of an archived goal_probe.json")
    a = ap.parse_args(argv)
    with user_errors():
        if a.resummarize:
            return resummarize(a.resummarize)
        from odg.policy.checkpoint import load_nomad, read_sidecar
        from odg.training.dataset import SampleSpec, TrajectoryDataset
        from odg.training.goal_probe import probe_view, summarize_probe
        from odg.policy.sampler import DiffusionSampler
        from odg.training.train import TrainConfig
        from odg.training.train_common import _split

        torch.set_num_threads(a.threads)
        if not Path(a.dataset).exists():
            raise OdgError(f"dataset {a.dataset} not found; make it first: make dataset")
        data = np.load(a.dataset)
        if "alt_goal_frames" not in data.files:
            raise OdgError(f"{a.dataset} has no alternative goal views (v5 data: make_dataset.py --alt-goal-frames)")
        tids = data["traj_ids"]
        # the validation trajectories of the training split (conf/train.yaml keeps these defaults:
        # val_fraction 0.05, seed 0), the same for every probed checkpoint
        tc = TrainConfig()
        _, val_ids = _split(tids, tc.val_fraction, tc.seed)
        spec = SampleSpec(pad_start=True, goal_alternatives=1.0)  # metres_per_unit: max_v / rate, as trained
        ds = TrajectoryDataset(data["frames"], data["poses"], tids, spec, trajectories=val_ids, labels=data["labels"],
                               alt_labels=data["alt_labels"], alt_goal_frames=data["alt_goal_frames"],
                               alt_goal_idx=data["alt_goal_idx"], alt_goal_steps=data["alt_goal_steps"])
        order = np.random.default_rng(a.seed).permutation(len(ds.index))
        sampler, report = DiffusionSampler(), {}
        for ckpt in a.checkpoint:
            model = load_nomad(ckpt)
            if abs(read_sidecar(ckpt).get("metres_per_unit", spec.metres_per_unit) - spec.metres_per_unit) > 1e-9:
                raise OdgError(f"{ckpt}: metres_per_unit differs from the data's {spec.metres_per_unit}")
            gen = torch.Generator().manual_seed(a.seed)
            records, views = [], 0
            for k in order:
                rec = probe_view(model, sampler, ds, int(k), gen)
                if rec:
                    records += rec
                    views += 1
                    if views % 50 == 0:
                        print(f"[probe_goal] {Path(ckpt).name}: {views}/{a.views} views", flush=True)
                if views >= a.views:
                    break
            summ = {"checkpoint": ckpt, "dataset": a.dataset, "threads": a.threads, **summarize_probe(records)}
            _print(summ)
            report[ckpt] = {"summary": summ, "records": [asdict(r) for r in records]}
        out = Path(a.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "goal_probe.json").write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
