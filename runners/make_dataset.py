"""Render the policy's training data in procedurally generated offices.

    python runners/make_dataset.py --rooms 64 --out data/sim_dataset.npz --workers 2

Rooms come from :func:`odg.sim.procgen.generate_office` with the ``train`` seed range (never an
evaluation layout). Output: one ``.npz`` with ``frames`` (N, 96, 96, 3) uint8, ``poses`` (N, 3)
and ``traj_ids`` (N,), plus the generator settings. Deterministic for a given ``--seed``.
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from odg.policy.datagen import DataGenConfig, record_room  # noqa: E402


def _one(args):
    seed, cfg = args
    import torch

    torch.set_num_threads(1)
    return seed, record_room(seed, cfg)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rooms", type=int, default=64)
    ap.add_argument("--seed", type=int, default=0, help="first room seed (train split)")
    ap.add_argument("--trajs-per-room", type=int, default=DataGenConfig.trajs_per_room)
    ap.add_argument("--steps", type=int, default=DataGenConfig.max_steps_per_traj)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="data/sim_dataset.npz")
    a = ap.parse_args(argv)
    cfg = DataGenConfig(trajs_per_room=a.trajs_per_room, max_steps_per_traj=a.steps)
    seeds = list(range(a.seed, a.seed + a.rooms))
    parts: dict[int, dict] = {}
    t0 = time.time()
    with ProcessPoolExecutor(a.workers) as ex:
        for k, (seed, d) in enumerate(ex.map(_one, [(s, cfg) for s in seeds])):
            parts[seed] = d
            n = sum(len(p["frames"]) for p in parts.values())
            print(f"[make_dataset] room {k + 1}/{len(seeds)} seed={seed} frames={len(d['frames'])} total={n} "
                  f"elapsed={time.time() - t0:.0f}s", flush=True)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    cat = {key: np.concatenate([parts[s][key] for s in seeds]) for key in ("frames", "poses", "traj_ids")}
    tmp = out.with_suffix(".tmp.npz")
    np.savez(tmp, **cat, rate_hz=cfg.rate_hz, room_seeds=np.array(seeds), config=str(asdict(cfg)))
    tmp.replace(out)
    print(f"[make_dataset] wrote {out}: {len(cat['frames'])} frames from {len(seeds)} rooms in {time.time() - t0:.0f}s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
