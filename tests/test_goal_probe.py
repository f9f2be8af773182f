"""The open-loop goal probe scores what it says: a policy whose endpoint follows its goal view
hits every conditioned alternative; one that ignores the goal hits exactly as often as masked."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import torch

import odg.training.goal_probe as gp
from odg.training.dataset import SampleSpec, TrajectoryDataset
from odg.policy.preprocess import IMAGENET_MEAN, IMAGENET_STD

K, T, N = 3, 8, 12
MPU = 0.31 / 4
# alternative a's label: straight, left, right; its last waypoint 1.2 m out at angle (0, +60, -60) deg
ANGLES = np.deg2rad([0.0, 60.0, -60.0])


def _dataset(missing_view_at: int | None = None) -> TrajectoryDataset:
    frames = np.zeros((N, 96, 96, 3), np.uint8)
    poses = np.zeros((N, 3))
    s = np.linspace(0.15, 1.2, T)
    alt = np.stack([np.stack([s * np.cos(a), s * np.sin(a)], -1) for a in ANGLES])  # (K, T, 2)
    alt_labels = np.broadcast_to(alt, (N, K, T, 2)).astype(np.float32).copy()
    views = np.stack([np.full((96, 96, 3), 40 * (a + 1), np.uint8) for a in range(K)])  # view a: pixel 40(a+1)
    idx = np.tile(np.arange(K), (N, 1))
    if missing_view_at is not None:
        idx[:, missing_view_at] = -1
    return TrajectoryDataset(frames, poses, np.zeros(N, int), SampleSpec(metres_per_unit=MPU, pad_start=True,
                             goal_alternatives=1.0), labels=alt_labels[:, 0], alt_labels=alt_labels,
                             alt_goal_frames=views, alt_goal_idx=idx, alt_goal_steps=np.full((N, K), 10.0))


def _view_of(goal_img: torch.Tensor) -> int:
    """Which alternative's view a normalised goal image is (its pixel value 40(a+1))."""
    px = float(goal_img[0, 0, 0]) * IMAGENET_STD[0] + IMAGENET_MEAN[0]
    return int(round(px * 255 / 40)) - 1


class _Policy:
    """Test double for encode + sampler: the endpoint of alternative ``follow(view)``, or, with the
    goal masked, a point halfway out along alternative 2 (the right route)."""

    def __init__(self, follow):
        self.follow = follow

    def encode(self, model, obs, goal):
        if goal is None:
            return torch.full((1, 1), -1.0)
        return torch.tensor([[float(self.follow(_view_of(g)))] for g in goal])

    def sample(self, model, cond, num_samples, generator):
        rows = []
        for c in cond[:, 0].tolist():
            a, r = (2, 0.6) if c < 0 else (int(c), 1.2)
            end = r * np.array([np.cos(ANGLES[a]), np.sin(ANGLES[a])])
            rows += [np.linspace(0, 1, T)[:, None] * end / MPU] * num_samples
        return SimpleNamespace(positions=torch.tensor(np.stack(rows), dtype=torch.float32))


def _probe(monkeypatch, follow, ds=None):
    pol = _Policy(follow)
    monkeypatch.setattr(gp, "encode", pol.encode)
    ds = ds or _dataset()
    return [r for k in range(4) for r in gp.probe_view(None, pol, ds, k, torch.Generator(), num_samples=2)]


def test_a_goal_reading_policy_hits_every_alternative(monkeypatch):
    recs = _probe(monkeypatch, follow=lambda a: a)
    assert len(recs) == 4 * K and {r.alt for r in recs} == {0, 1, 2}
    assert all(r.hit_goal and r.dist_goal_m == pytest.approx(0.0, abs=1e-5) for r in recs)
    assert [r.hit_masked for r in recs[:K]] == [False, False, True]
    assert recs[2].dist_masked_m == pytest.approx(0.6, abs=1e-5)
    s = gp.summarize_probe(recs)
    assert s["hit_rate_goal"] == 1.0 and s["hit_rate_masked"] == pytest.approx(1 / 3)
    assert s["chance"] == pytest.approx(1 / 3) and s["views"] == 4
    assert s["views_better"] == 4 and s["views_worse"] == 0 and s["sign_test_p"] == pytest.approx(2 / 2**4)
    assert [r.bearing_deg for r in recs[:K]] == pytest.approx([0.0, 60.0, -60.0], abs=1e-3)
    # ahead (within the camera's half field of view, 35 deg): only the straight route
    assert s["pairs_ahead"] == 4 and s["hit_rate_goal_ahead"] == 1.0 and s["hit_rate_masked_ahead"] == 0.0


def test_a_goal_blind_policy_is_scored_at_its_masked_rate(monkeypatch):
    recs = _probe(monkeypatch, follow=lambda a: 1)  # always the left route, whatever the goal
    assert [r.hit_goal for r in recs[:K]] == [False, True, False]
    s = gp.summarize_probe(recs)
    assert s["hit_rate_goal"] == pytest.approx(1 / 3) and s["views_better"] == 0 and s["views_worse"] == 0
    assert np.isnan(s["sign_test_p"])
    assert s["hit_rate_goal_ahead"] == 0.0  # the straight route is never taken


def test_views_with_fewer_than_two_goal_views_are_skipped(monkeypatch):
    recs = _probe(monkeypatch, follow=lambda a: a, ds=_dataset(missing_view_at=2))
    assert {r.alt for r in recs} == {0, 1} and all(r.n_alternatives == 2 for r in recs)
    ds = _dataset()
    ds.alt_goal_idx[:, 1:] = -1
    assert _probe(monkeypatch, follow=lambda a: a, ds=ds) == []


def _npz(path, goal_views: bool = True):
    rng = np.random.default_rng(0)
    n = 40
    arrays = dict(frames=rng.integers(0, 255, (n, 96, 96, 3), dtype=np.uint8), poses=np.zeros((n, 3)),
                  traj_ids=np.repeat([0, 1], n // 2), labels=np.cumsum(np.full((n, T, 2), 0.05), 1).astype(np.float32))
    s = np.linspace(0.15, 1.2, T)
    alt = np.stack([np.stack([s * np.cos(a), s * np.sin(a)], -1) for a in ANGLES])
    arrays["alt_labels"] = np.broadcast_to(alt, (n, K, T, 2)).astype(np.float32).copy()
    if goal_views:
        arrays.update(alt_goal_frames=rng.integers(0, 255, (n * K, 96, 96, 3), dtype=np.uint8),
                      alt_goal_idx=np.arange(n * K).reshape(n, K), alt_goal_steps=np.full((n, K), 12.0))
    np.savez(path, **arrays)
    return path


def test_probe_runner_gives_every_checkpoint_the_same_views_and_noise(tiny_checkpoint, tmp_path):
    """Two copies of one checkpoint score identically (same views, same noise); the archive holds
    per checkpoint its summary and records, and the views come from the held-out trajectory."""
    import json
    import shutil

    from conftest import load_runner

    twin = tmp_path / "twin.pth"
    shutil.copy(tiny_checkpoint, twin)
    shutil.copy(str(tiny_checkpoint) + ".json", str(twin) + ".json")
    data = _npz(tmp_path / "d.npz")
    rc = load_runner("probe_goal").main(["--checkpoint", str(tiny_checkpoint), str(twin), "--dataset", str(data),
                                         "--views", "3", "--out", str(tmp_path / "out")])
    assert rc == 0
    rep = json.loads((tmp_path / "out" / "goal_probe.json").read_text())
    a, b = rep[str(tiny_checkpoint)], rep[str(twin)]
    assert a["summary"]["views"] == 3 and a["summary"]["pairs"] == 3 * K
    assert a["records"] == b["records"]
    from odg.training.train_common import _split

    _, val = _split(np.repeat([0, 1], 20), 0.05, 0)
    val_rows = set(np.flatnonzero(np.isin(np.repeat([0, 1], 20), val)).tolist())
    assert {r["row"] for r in a["records"]} <= val_rows

    # --resummarize rebuilds each summary from the archived records alone
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert load_runner("probe_goal").main(["--resummarize", str(tmp_path / "out")]) == 0
    assert buf.getvalue().count(f"views                  {a['summary']['views']}") == 2
    assert f"sign_test_p            {a['summary']['sign_test_p']:.3f}" in buf.getvalue()


def test_probe_runner_needs_goal_views(tiny_checkpoint, tmp_path):
    from conftest import run_main

    data = _npz(tmp_path / "v4.npz", goal_views=False)
    r = run_main(["runners/probe_goal.py", "--checkpoint", str(tiny_checkpoint), "--dataset", str(data)])
    assert r.returncode != 0 and "has no alternative goal views" in r.stderr and "Traceback" not in r.stderr
    r = run_main(["runners/probe_goal.py", "--dataset", str(tmp_path / "none.npz")])
    assert r.returncode != 0 and "not found" in r.stderr and "Traceback" not in r.stderr


def test_ahead_is_the_onboard_cameras_half_field_of_view():
    from odg.sim.world import OnboardCameraSpec

    assert gp.AHEAD_DEG == OnboardCameraSpec().hfov_deg / 2
