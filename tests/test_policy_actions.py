"""Action normalisation (Eq. 3/4) and deployment preprocessing."""

import numpy as np
import torch

from odg.policy.actions import (
    ACTION_MAX,
    ACTION_MIN,
    get_delta,
    metres_per_unit,
    normalize_deltas,
    to_metres,
    to_positions,
    unnormalize,
)
from odg.policy.preprocess import IMAGENET_MEAN, IMAGENET_STD, transform_frames


def test_normalise_round_trip_and_bounds():
    lo, hi = np.array(ACTION_MIN), np.array(ACTION_MAX)
    np.testing.assert_allclose(normalize_deltas(lo), [-1, -1])
    np.testing.assert_allclose(normalize_deltas(hi), [1, 1])
    np.testing.assert_allclose(unnormalize(np.zeros(2)), (lo + hi) / 2)
    pos = np.cumsum(np.random.default_rng(0).uniform(-1, 3, size=(4, 8, 2)), axis=1)
    d = get_delta(pos)
    np.testing.assert_allclose(d[:, 0], pos[:, 0])
    np.testing.assert_allclose(to_positions(normalize_deltas(d)), pos, atol=1e-12)
    t = torch.as_tensor(pos, dtype=torch.float32)
    torch.testing.assert_close(to_positions(normalize_deltas(get_delta(t))), t)


def test_unnormalise_differentiable():
    a = torch.zeros(1, 8, 2, requires_grad=True)
    to_positions(a)[0, -1].sum().backward()
    # d p_T / d a_i = 1/2 (max - min) for each of the 8 steps
    expect = 0.5 * (torch.tensor(ACTION_MAX) - torch.tensor(ACTION_MIN))
    torch.testing.assert_close(a.grad[0], expect.expand(8, 2))


def test_metres():
    assert metres_per_unit(0.2, 4) == 0.05
    np.testing.assert_allclose(to_metres(np.ones(2), 0.05), [0.05, 0.05])


def test_transform_frames():
    rng = np.random.default_rng(0)
    frames = [rng.integers(0, 256, size=(120, 160, 3), dtype=np.uint8) for _ in range(4)]
    frames[0][:] = 255
    x = transform_frames(frames)
    assert x.shape == (1, 12, 96, 96) and x.dtype == torch.float32
    white = (1 - torch.tensor(IMAGENET_MEAN)) / torch.tensor(IMAGENET_STD)
    torch.testing.assert_close(x[0, :3, 10, 10], white)  # oldest frame first
    g = transform_frames(np.zeros((96, 96, 3), np.uint8))
    assert g.shape == (1, 3, 96, 96)
