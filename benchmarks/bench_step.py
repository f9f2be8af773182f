"""Control-cycle latency against a faithful replica of NoMaD's official exploration step.

    python benchmarks/bench_step.py [--repeats 30] [--threads 1] [--checkpoint PATH]

The replica follows visualnav-transformer ``deployment/src/explore.py``: every cycle it
re-encodes all 4 context frames and a (random) goal image through ``vision_encoder`` with the goal
masked, repeats the context for 8 samples and runs 10 DDPM steps. Our cycle (``PolicyRunner``)
encodes only the newest frame (tokens of the previous 3 are kept), skips the goal encoder when the
goal is masked, and runs the same sampler; guidance variants add their cost gradient in the last
3 steps. Both run on the same model and inputs; the benchmark asserts that, for the same noise,
the two give the same trajectories. Medians over ``--repeats`` cycles, all measured side by side.

Last line, for scripts: ``ratio cycle/official=<x> guidance_overhead=<y>``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from odg.guidance.base import GuidanceTarget  # noqa: E402
from odg.guidance.direction import DirectionGuidance  # noqa: E402
from odg.guidance.goal import GoalGuidance  # noqa: E402
from odg.policy.actions import to_positions  # noqa: E402
from odg.policy.checkpoint import load_nomad  # noqa: E402
from odg.policy.nomad import build_nomad  # noqa: E402
from odg.policy.preprocess import transform_frames  # noqa: E402
from odg.policy.runtime import PolicyRunner  # noqa: E402


@torch.no_grad()
def official_explore_step(model, sampler, context_frames, generator, num_samples=8):
    """NoMaD explore.py, one cycle (random fake goal, goal masked, 10 DDPM steps)."""
    obs_images = transform_frames(context_frames)
    fake_goal = torch.randn((1, 3, 96, 96))
    mask = torch.ones(1).long()
    obs_cond = model("vision_encoder", obs_img=obs_images, goal_img=fake_goal, input_goal_mask=mask)
    obs_cond = obs_cond.repeat(num_samples, 1)
    naction = torch.randn((num_samples, 8, 2), generator=generator)
    sched = sampler.scheduler
    sched.set_timesteps(10)
    for k in sched.timesteps[:]:
        noise_pred = model("noise_pred_net", sample=naction, timestep=k, global_cond=obs_cond)
        naction = sched.step(model_output=noise_pred, timestep=k, sample=naction, generator=generator).prev_sample
    return to_positions(naction)


def _median_ms(fn, repeats):
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return float(np.median(ts) * 1e3)


def bench(model, label, repeats, frames):
    runner = PolicyRunner(model)
    for f in frames[:4]:
        runner.observe(f)
    target = GuidanceTarget(direction=np.array([0.6, 0.8]), waypoint=np.array([1.0, 1.0]), metres_per_unit=runner.metres_per_unit)
    dg, gg = DirectionGuidance(), GoalGuidance()
    # equality: same noise -> same trajectories
    off = official_explore_step(model, runner.sampler, frames[:4], torch.Generator().manual_seed(7))
    ours = runner.act(torch.Generator().manual_seed(7)).result.positions
    assert torch.allclose(off, ours, atol=1e-4), float((off - ours).abs().max())
    g = torch.Generator().manual_seed(0)
    i = [4]

    def cycle(guid=None, steps=0):
        runner.observe(frames[i[0] % len(frames)])
        i[0] += 1
        runner.act(g, guid, steps)

    res = {
        "official_step": _median_ms(lambda: official_explore_step(model, runner.sampler, frames[:4], g), repeats),
        "encode": _median_ms(lambda: runner.observe(frames[0]), repeats),
        "sample_unguided": _median_ms(lambda: runner.act(g), repeats),
        "sample_direction": _median_ms(lambda: runner.act(g, dg.bind(target), dg.guide_steps), repeats),
        "sample_goal": _median_ms(lambda: runner.act(g, gg.bind(target), gg.guide_steps), repeats),
        "cycle_unguided": _median_ms(cycle, repeats),
        "cycle_direction": _median_ms(lambda: cycle(dg.bind(target), dg.guide_steps), repeats),
    }
    print(f"\n[{label}]")
    for k, v in res.items():
        print(f"  {k:18s} {v:8.2f} ms")
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--checkpoint", default=str(ROOT / "odg/assets/nomad_sim.pth"))
    a = ap.parse_args(argv)
    torch.set_num_threads(a.threads)
    rng = np.random.default_rng(0)
    frames = [rng.integers(0, 255, (120, 160, 3), dtype=np.uint8) for _ in range(8)]
    print(f"torch {torch.__version__}, {a.threads} thread(s), {a.repeats} repeats")
    full = bench(build_nomad().eval(), "full-size NoMaD (random weights)", a.repeats, frames)
    sim = bench(load_nomad(a.checkpoint), "shipped sim checkpoint", a.repeats, frames)
    ratio = full["cycle_direction"] / full["official_step"]
    overhead = max(full["sample_direction"], full["sample_goal"]) / full["sample_unguided"] - 1.0
    print(f"\nsim checkpoint: cycle/official = {sim['cycle_direction'] / sim['official_step']:.3f}")
    print(f"ratio cycle/official={ratio:.3f} guidance_overhead={overhead:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
