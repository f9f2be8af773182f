"""Deployment shortcuts are exact: cached per-frame tokens and the skipped goal encoder give the
official vision_encoder output, and the sampled trajectories match the official explore step."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from odg.policy.nomad import build_nomad
from odg.policy.preprocess import transform_frames
from odg.policy.runtime import PolicyRunner

import importlib.util
from conftest import ROOT

_spec = importlib.util.spec_from_file_location("bench_step", ROOT / "benchmarks" / "bench_step.py")
bench_step = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench_step)


def _model():
    torch.manual_seed(0)
    return build_nomad(width_coefficient=0.1, depth_coefficient=0.1, mha_num_attention_layers=2).eval()


def _frames(n=6):
    rng = np.random.default_rng(1)
    return [rng.integers(0, 255, (120, 160, 3), dtype=np.uint8) for _ in range(n)]


def test_cached_context_equals_official_encoder():
    model, frames = _model(), _frames()
    runner = PolicyRunner(model)
    for f in frames:
        runner.observe(f)
    ours = runner.context()
    with torch.no_grad():
        goal = torch.randn(1, 3, 96, 96)  # any goal image: it is masked
        official = model("vision_encoder", obs_img=transform_frames(frames[-4:]), goal_img=goal,
                         input_goal_mask=torch.ones(1, dtype=torch.long))
    assert torch.allclose(ours, official, atol=1e-5), float((ours - official).abs().max())


def test_masked_goal_token_value_is_irrelevant():
    model, frames = _model(), _frames(4)
    obs = transform_frames(frames)
    with torch.no_grad():
        a = model("vision_encoder", obs_img=obs, goal_img=torch.zeros(1, 3, 96, 96), input_goal_mask=torch.ones(1).long())
        b = model("vision_encoder", obs_img=obs, goal_img=torch.randn(1, 3, 96, 96) * 5, input_goal_mask=torch.ones(1).long())
        c = model("vision_encoder", obs_img=obs, goal_img=torch.randn(1, 3, 96, 96), input_goal_mask=torch.zeros(1).long())
    assert torch.equal(a, b)
    assert not torch.allclose(a, c)


@pytest.mark.parametrize("engine", ["fast", "exact", "eager"])
def test_runner_samples_equal_official_explore_step(engine):
    """Issue 5: our cycle gives the official explore.py trajectories for the same noise (to float
    rounding: the official encoder batches the 4 frames), and repeats itself exactly."""
    model, frames = _model(), _frames(4)
    runner = PolicyRunner(model, engine=engine)
    for f in frames:
        runner.observe(f)
    ours = runner.act(torch.Generator().manual_seed(5)).result.positions
    official = bench_step.official_explore_step(model, runner.sampler, frames, torch.Generator().manual_seed(5))
    assert torch.allclose(ours, official, atol=1e-5, rtol=1e-5), float((ours - official).abs().max())
    again = runner.act(torch.Generator().manual_seed(5)).result.positions
    assert torch.equal(ours, again)
