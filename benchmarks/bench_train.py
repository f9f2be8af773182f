"""One training step, today's recipe against the v1 checkpoint's, interleaved in one run.

    python benchmarks/bench_train.py [--steps 10] [--batch 32] [--threads 2] [--dataset PATH]

Both recipes build the same model (the shipped size, width/depth 0.35) from the same seed and
train on the same batches (from ``--dataset`` when it exists, else random frames and poses):
``eager`` is plain eager PyTorch in NCHW with efficientnet_pytorch's memory-efficient swish (as
``nomad_sim_v1`` was trained); ``fast`` is :func:`odg.training.train_common.prepare_model`. A step is
batch building + forward + backward + AdamW. First the losses of both on one batch with equal
weights are compared (the recipe must not change the loss), then steps alternate between the
two and the medians after ``--warmup`` steps are compared. The last line reads
``train_step_s=<fast> baseline_step_s=<eager> speedup=<eager/fast>``.
"""

from __future__ import annotations

import argparse
import copy
import sys
import time
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _results import add_json_argument, check_writable, write_results  # noqa: E402
from diffusers import DDPMScheduler  # noqa: E402

from odg.training.dataset import SampleSpec, TrajectoryDataset  # noqa: E402
from odg.policy.nomad import build_nomad  # noqa: E402
from odg.training.train import TrainConfig, _losses  # noqa: E402
from odg.training.train_common import prepare_model  # noqa: E402


def _dataset(path: str | None) -> tuple[TrajectoryDataset, str]:
    if path and Path(path).is_file():
        d = np.load(path)
        labels = d["labels"] if "labels" in d.files else None
        return TrajectoryDataset(d["frames"], d["poses"], d["traj_ids"], SampleSpec(), labels=labels), path
    rng = np.random.default_rng(0)
    n = 2000
    frames = rng.integers(0, 255, (n, 96, 96, 3), dtype=np.uint8)
    poses = np.cumsum(rng.normal(0, 0.05, (n, 3)), 0).astype(np.float32)
    return TrajectoryDataset(frames, poses, np.repeat(np.arange(20), 100), SampleSpec()), "random frames"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=10, help="timed steps per recipe")
    ap.add_argument("--warmup", type=int, default=2)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--dataset", default=str(ROOT / "data/sim_dataset_v2.npz"))
    add_json_argument(ap, __file__)
    a = ap.parse_args(argv)
    check_writable(a.json)
    torch.set_num_threads(a.threads)
    ds, source = _dataset(a.dataset)
    noise = DDPMScheduler(num_train_timesteps=10, beta_schedule="squaredcos_cap_v2", clip_sample=True,
                          prediction_type="epsilon")
    torch.manual_seed(0)
    base = build_nomad(**TrainConfig().arch)
    recipes = {}
    for name in ("eager", "fast"):
        cfg = TrainConfig(recipe=name, batch_size=a.batch)
        model = prepare_model(copy.deepcopy(base), name).train()
        recipes[name] = (cfg, model, torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay))

    # the same loss: equal weights, the same batch and noise, dropout off
    rng = np.random.default_rng(1)
    batch = ds.batch(rng.integers(0, len(ds), a.batch), rng)
    losses = {}
    for name, (cfg, model, _) in recipes.items():
        model.eval()
        with torch.no_grad():
            losses[name] = float(_losses(model, noise, batch, cfg, torch.Generator().manual_seed(0))[0])
        model.train()
    diff = abs(losses["fast"] - losses["eager"])
    print(f"[bench_train] {source}: {len(ds)} samples; loss eager={losses['eager']:.6f} fast={losses['fast']:.6f} "
          f"|diff|={diff:.2e}", flush=True)

    times: dict[str, list[float]] = {n: [] for n in recipes}
    gens = {n: torch.Generator().manual_seed(0) for n in recipes}
    rngs = {n: np.random.default_rng(2) for n in recipes}
    for k in range(a.warmup + a.steps):
        for name, (cfg, model, opt) in recipes.items():
            t0 = time.perf_counter()
            b = ds.batch(rngs[name].integers(0, len(ds), a.batch), rngs[name])
            loss = _losses(model, noise, b, cfg, gens[name])[0]
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            times[name].append(time.perf_counter() - t0)
        print(f"[bench_train] step {k + 1}/{a.warmup + a.steps}: eager {times['eager'][-1]:.3f} s, "
              f"fast {times['fast'][-1]:.3f} s", flush=True)
    med = {n: float(np.median(t[a.warmup:])) for n, t in times.items()}
    speedup = med["eager"] / med["fast"]
    print(f"train_step_s={med['fast']:.3f} baseline_step_s={med['eager']:.3f} speedup={speedup:.2f}")
    write_results(a.json, __file__, {"train_step_s": med["fast"], "baseline_step_s": med["eager"],
                                     "speedup_ratio": speedup, "loss_eager": losses["eager"],
                                     "loss_fast": losses["fast"], "loss_abs_diff": diff, "batch": a.batch,
                                     "data": source}, args=a, argv=argv)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
