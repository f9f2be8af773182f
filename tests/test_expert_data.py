"""Training data v2 (DART expert demonstrations) and the fast training recipe: the expert drives
as the deployment PD does, its labels correct back to the route, the noisy robot never touches
anything, clutter lies on routes the expert plans around, near starts face an obstacle, labels
reach the loss, and the fast recipe leaves the loss unchanged."""

from __future__ import annotations

import copy
import math
from dataclasses import replace

import numpy as np
import pytest
import torch
from diffusers import DDPMScheduler

from odg.control.pd import pd_control
from odg.errors import OdgError
from odg.planning.global_planner import inflated_costmap, plan_path
from odg.policy.actions import get_delta, normalize_deltas
from odg.policy.checkpoint import load_nomad, save_nomad
from odg.training.dataset import SampleSpec, TrajectoryDataset
from odg.training.expert_data import (
    ExpertDataConfig,
    _near_start,
    add_clutter,
    expert_command,
    expert_rollout,
    integrate,
    record_room_expert,
    sector_goals,
)
from odg.policy.nomad import build_nomad
from odg.training.train import TrainConfig, _losses
from odg.training.train_common import prepare_model
from odg.sim.groundtruth import scene_grid
from odg.sim.procgen import generate_office
from odg.sim.world import RobotSpec
from tests.test_training import true_clearance

ROBOT = RobotSpec()
DT = 0.25
STRAIGHT = np.stack([np.linspace(0, 4, 81), np.zeros(81)], 1)


def test_expert_command_is_the_deployment_pd_law():
    # a path straight ahead: full speed, no turn (the PD saturates at max_v, as at deployment)
    assert expert_command(np.array([0.0, 0.0, 0.0]), STRAIGHT, 0.4, ROBOT.max_v, ROBOT, DT) == pytest.approx(
        (ROBOT.max_v, 0.0))
    # off to the right of the path, heading along it: the PD command toward the look-ahead point
    pose = np.array([1.0, -0.2, 0.0])
    v, w = expert_command(pose, STRAIGHT, 0.4, ROBOT.max_v, ROBOT, DT)
    tgt = STRAIGHT[np.argmin(np.linalg.norm(STRAIGHT - pose[:2], axis=1)) + 8]
    assert (v, w) == pytest.approx(pd_control(tgt - pose[:2], dt=DT, max_v=ROBOT.max_v, max_w=ROBOT.max_w))
    assert w > 0.5  # turns left, back toward the path
    # the path behind: turn on the spot at full rate, no forward motion
    v, w = expert_command(np.array([0.0, 0.0, math.pi]), STRAIGHT, 0.4, ROBOT.max_v, ROBOT, DT)
    assert v == 0.0 and abs(w) == ROBOT.max_w
    # a speed cap below max_v is respected
    assert expert_command(np.array([0.0, 0.0, 0.0]), STRAIGHT, 0.4, 0.2, ROBOT, DT)[0] == pytest.approx(0.2)


def test_label_is_the_noise_free_expert_continuation_and_corrects_back():
    pose = np.array([0.5, 0.25, 0.4])  # perturbed: left of the path and heading away from it
    lab = expert_rollout(pose, STRAIGHT, 0.4, ROBOT.max_v, ROBOT, DT, 8, 5)
    p = pose.copy()
    for k in range(8):  # the label equals driving the expert without noise, in the robot frame
        p = integrate(p, *expert_command(p, STRAIGHT, 0.4, ROBOT.max_v, ROBOT, DT), DT, 5)
        c, s = math.cos(pose[2]), math.sin(pose[2])
        d = p[:2] - pose[:2]
        assert lab[k] == pytest.approx([c * d[0] + s * d[1], -s * d[0] + c * d[1]], abs=1e-9)
    # DART: the rollout returns toward the route (|y| in the world frame shrinks)
    assert abs(p[1]) < 0.5 * abs(pose[1])
    # at full speed the 8-step label is about 8 * max_v * dt long
    assert np.linalg.norm(np.diff(np.vstack([[0, 0], lab]), axis=0), axis=1).sum() == pytest.approx(
        8 * ROBOT.max_v * DT, rel=0.1)


def test_clutter_lies_on_routes_the_expert_plans_around():
    base = generate_office(3)
    lay, pairs = add_clutter(base, np.random.default_rng(3), ExpertDataConfig(clutter=(3, 3)))
    added = lay.furniture[len(base.furniture):]
    assert len(added) == len(pairs) >= 2
    g0, g1 = scene_grid(base), scene_grid(lay)
    for o, (a, b) in zip(added, pairs):
        route = plan_path(g0, a, b, robot_radius=ROBOT.radius).points  # the route it was put on, before it existed
        assert np.min(np.linalg.norm(route - np.asarray(o.center), axis=1)) < 0.6
        around = plan_path(g1, a, b, robot_radius=ROBOT.radius).points  # the expert's plan knows it
        assert true_clearance(lay, around).min() > ROBOT.radius


def test_near_start_faces_an_obstacle_close_by():
    lay = generate_office(5)
    g = scene_grid(lay)
    clear = inflated_costmap(g, robot_radius=ROBOT.radius).clearance_m
    rng = np.random.default_rng(0)
    cfg = ExpertDataConfig()
    for _ in range(10):
        pose = _near_start(clear, g.origin_xy, g.resolution, rng, cfg)
        c0 = true_clearance(lay, pose[None, :2])[0]
        assert ROBOT.radius < c0 < 0.40
        ahead = pose[:2] + 0.15 * np.array([math.cos(pose[2]), math.sin(pose[2])])
        assert true_clearance(lay, ahead[None])[0] < c0  # facing it: clearance falls straight ahead


def test_alternative_goal_clearance_admits_goals_as_close_as_the_trials_and_defaults_to_v5():
    """alt_goal_clearance: every sector goal keeps that clearance (true polygons, not the raster),
    some lie under the default 0.3 m; None draws exactly what the v5 data drew (= clearance)."""
    lay = generate_office(5)
    g = scene_grid(lay)
    clear = inflated_costmap(g, robot_radius=ROBOT.radius).clearance_m
    poses = [np.array([x, y, a]) for x, y, a in np.random.default_rng(1).uniform([0.5, 0.5, -3], [5, 5, 3], (40, 3))]

    def goals(cfg):
        rng = np.random.default_rng(3)
        return [q for p in poses for q in sector_goals(p, clear, g.origin_xy, g.resolution, rng, cfg)]

    base = ExpertDataConfig(alt_goals=5, alt_fov_deg=270)
    v5 = goals(base)
    same = goals(replace(base, alt_goal_clearance=base.clearance))
    assert [None if q is None else q.tolist() for q in v5] == [None if q is None else q.tolist() for q in same]
    near = np.array([q for q in goals(replace(base, alt_goal_clearance=0.18)) if q is not None])
    c = true_clearance(lay, near)
    assert c.min() > 0.18 - g.resolution and (c < 0.3 - g.resolution).sum() >= 5
    assert true_clearance(lay, np.array([q for q in v5 if q is not None])).min() > 0.3 - g.resolution


@pytest.fixture(scope="module")
def room():
    cfg = ExpertDataConfig(starts_per_room=2, goals_per_start=2, max_steps_per_traj=30, noise_prob=1.0)
    return record_room_expert(7, cfg), cfg


def test_recorded_room_shapes_and_the_noisy_robot_never_touches(room):
    d, cfg = room
    n = len(d["frames"])
    assert n > 40 and d["frames"].shape == (n, 96, 96, 3) and d["labels"].shape == (n, 8, 2)
    assert np.isfinite(d["labels"]).all() and d["frames"].std() > 10
    assert len(np.unique(d["traj_ids"])) >= 3
    layout, _ = add_clutter(generate_office(7), np.random.default_rng(7), cfg)
    assert true_clearance(layout, d["poses"][:, :2].astype(float)).min() > ROBOT.radius - 0.01
    # DART: the executed motion differs from the labels (noise) but stays close to them
    steps = d["poses"][1:, :2] - d["poses"][:-1, :2]
    same = d["traj_ids"][1:] == d["traj_ids"][:-1]
    th = d["poses"][:-1, 2]
    body = np.stack([np.cos(th) * steps[:, 0] + np.sin(th) * steps[:, 1],
                     -np.sin(th) * steps[:, 0] + np.cos(th) * steps[:, 1]], 1)[same]
    err = np.linalg.norm(body - d["labels"][:-1, 0][same], axis=1)
    assert 1e-4 < err.mean() < 0.05


def test_several_goals_per_start_share_the_first_view(room):
    d, _ = room
    starts = np.r_[0, np.flatnonzero(np.diff(d["traj_ids"])) + 1]
    first = d["poses"][starts]
    same = [(i, j) for i in range(len(starts)) for j in range(i + 1, len(starts)) if np.allclose(first[i], first[j])]
    assert same, "no two trajectories leave from the same start"
    i, j = same[0]
    assert np.array_equal(d["frames"][starts[i]], d["frames"][starts[j]])


def test_expert_data_is_train_split_only():
    with pytest.raises(OdgError, match="train split"):
        record_room_expert(0, ExpertDataConfig(), split="eval")


def test_dataset_uses_the_stored_labels(room):
    d, _ = room
    spec = SampleSpec()
    ds = TrajectoryDataset(d["frames"], d["poses"], d["traj_ids"], spec, labels=d["labels"])
    t = ds.index[:5]
    want = normalize_deltas(get_delta(d["labels"][t].astype(np.float64) / spec.metres_per_unit))
    assert np.allclose(ds.actions(t), want, atol=1e-6)
    plain = TrajectoryDataset(d["frames"], d["poses"], d["traj_ids"], spec)
    assert not np.allclose(plain.actions(t), ds.actions(t), atol=1e-3)  # noisy motion != expert label


def test_fast_recipe_keeps_the_loss_and_exports_plain_weights(room, tmp_path):
    d, _ = room
    ds = TrajectoryDataset(d["frames"], d["poses"], d["traj_ids"], SampleSpec(), labels=d["labels"])
    rng = np.random.default_rng(0)
    batch = ds.batch(rng.integers(0, len(ds), 4), rng)
    noise = DDPMScheduler(num_train_timesteps=10, beta_schedule="squaredcos_cap_v2", clip_sample=True)
    torch.manual_seed(0)
    base = build_nomad(width_coefficient=0.1, depth_coefficient=0.1, mha_num_attention_layers=1).eval()
    losses, grads = {}, {}
    for recipe in ("eager", "fast"):
        m = prepare_model(copy.deepcopy(base), recipe)
        loss = _losses(m, noise, batch, TrainConfig(recipe=recipe), torch.Generator().manual_seed(0))[0]
        loss.backward()
        losses[recipe] = float(loss.detach())
        grads[recipe] = torch.cat([p.grad.flatten() for p in m.parameters() if p.grad is not None])
        if recipe == "fast":
            assert m.vision_encoder.obs_encoder._conv_stem.weight.is_contiguous(memory_format=torch.channels_last)
            path = save_nomad(m, tmp_path / "fast.pth")
    assert losses["fast"] == pytest.approx(losses["eager"], rel=1e-5)
    assert torch.allclose(grads["fast"], grads["eager"], rtol=1e-3, atol=1e-6)
    sd = torch.load(path, map_location="cpu")
    assert all(v.is_contiguous() for v in sd.values())
    loaded = load_nomad(path)  # strict load into the plain model
    assert torch.equal(loaded.state_dict()["vision_encoder.obs_encoder._conv_stem.weight"],
                       base.state_dict()["vision_encoder.obs_encoder._conv_stem.weight"])
    with pytest.raises(ValueError, match="recipe"):
        prepare_model(base, "compiled")


@pytest.fixture(scope="module")
def room_alt(room):
    _, cfg = room
    return record_room_expert(7, replace(cfg, alt_goals=3, alt_goal_frames=True))


def test_alternative_labels_keep_v2_data_and_fan_out_collision_free(room, room_alt):
    """v4 data: the same frames, poses and labels as v2's (its own random stream), plus per step
    K rollouts toward sector goals right / ahead / left of the heading, clear of the true scene."""
    d, cfg = room
    a = room_alt
    for k in ("frames", "poses", "labels", "traj_ids"):
        assert np.array_equal(a[k], d[k]), k
    al = a["alt_labels"]
    assert al.shape == (len(d["frames"]), 3, 8, 2)
    ok = np.isfinite(al).all(axis=(2, 3))
    assert 0.5 < ok.mean() <= 1.0
    # sector 0 lies right of the heading (negative body y), sector 2 left: the routes part that way
    end = al[:, :, -1]
    assert np.nanmean(end[:, 0, 1]) < np.nanmean(end[:, 1, 1]) < np.nanmean(end[:, 2, 1])
    # each alternative is the expert's rollout along a route planned on the true scene: off obstacles
    layout, _ = add_clutter(generate_office(7), np.random.default_rng(7), cfg)
    th = d["poses"][:, 2].astype(float)[:, None]
    x, y = al[..., 0], al[..., 1]
    wx = d["poses"][:, 0:1, None] + np.cos(th)[..., None] * x - np.sin(th)[..., None] * y
    wy = d["poses"][:, 1:2, None] + np.sin(th)[..., None] * x + np.cos(th)[..., None] * y
    pts = np.stack([wx[ok], wy[ok]], -1).reshape(-1, 2)[::7]
    assert true_clearance(layout, pts.astype(float)).min() > ROBOT.radius - 0.03
    # and the fan is wider than one label: the endpoints of a step's routes differ
    spread = np.nanmean(np.linalg.norm(end[:, 0] - end[:, 2], axis=-1))
    assert spread > 0.15


def test_goal_masked_samples_draw_among_own_and_finite_alternatives():
    """explore_alternatives: a goal-masked sample's label is its own or one of its finite
    alternatives, uniformly; a goal-conditioned or negative sample keeps its own."""
    n, rng = 60, np.random.default_rng(0)
    frames = rng.integers(0, 255, (n, 96, 96, 3), dtype=np.uint8)
    poses = np.zeros((n, 3))
    tids = np.repeat([0, 1], n // 2)
    own = np.zeros((n, 8, 2), np.float32)
    own[..., 0] = np.arange(1, 9) * 0.05  # straight ahead
    alt = np.full((n, 3, 8, 2), np.nan, np.float32)
    for k, side in ((0, -1.0), (2, 1.0)):  # alternative 1 is missing (no route)
        alt[:, k, :, 0] = np.arange(1, 9) * 0.05
        alt[:, k, :, 1] = side * np.arange(1, 9) * 0.03
    spec = SampleSpec(explore_alternatives=True)
    ds = TrajectoryDataset(frames, poses, tids, spec, labels=own, alt_labels=alt)
    with pytest.raises(ValueError, match="alt_labels"):
        TrajectoryDataset(frames, poses, tids, spec, labels=own)
    ref = {name: normalize_deltas(get_delta(lab.astype(np.float64) / spec.metres_per_unit))
           for name, lab in (("own", own[0]), ("right", alt[0, 0]), ("left", alt[0, 2]))}
    counts = {"own": 0, "right": 0, "left": 0}
    for s in range(40):
        b = ds.batch(np.arange(len(ds)), np.random.default_rng(s))
        for act, masked, keep in zip(b["actions"].numpy(), b["goal_mask"].numpy(), b["action_mask"].numpy()):
            hit = [name for name, r in ref.items() if np.allclose(act, r, atol=1e-5)]
            assert len(hit) == 1  # never the missing alternative's NaNs
            if not masked or not keep:
                assert hit == ["own"]
            else:
                counts[hit[0]] += 1
    total = sum(counts.values())
    assert all(abs(c / total - 1 / 3) < 0.05 for c in counts.values()), counts


def test_alternative_goal_views_are_rendered_at_the_routes_ends(room, room_alt):
    """v5 data: each re-plan renders the view at each alternative route's end (the goal image a
    goal-conditioned sample gets), held with its index for the steps until the next re-plan, and
    the route length left in steps; the step frames stay v2's."""
    d, cfg = room
    a = room_alt
    gi, gs, gf = a["alt_goal_idx"], a["alt_goal_steps"], a["alt_goal_frames"]
    assert gi.shape == gs.shape == (len(d["frames"]), 3) and gf.shape[1:] == (96, 96, 3)
    assert gi.max() == len(gf) - 1 and gi.min() >= -1
    assert np.isfinite(a["alt_labels"][gi >= 0]).all() and np.isfinite(gs[gi >= 0]).all()
    assert len(np.unique(gi[gi >= 0])) == len(gf)  # every view belongs to some step
    # a goal view is not the step's own view, and the views of one re-plan differ
    first = np.flatnonzero((gi >= 0).all(1))[0]
    views = gf[gi[first]].astype(int)
    assert np.abs(views[0] - views[1]).mean() > 2 and np.abs(views[0] - a["frames"][first]).mean() > 2
    # re-plans every alt_replan_every steps: one index per block of a trajectory's steps
    tid = a["traj_ids"]
    starts = np.flatnonzero(np.r_[True, tid[1:] != tid[:-1]])
    step_in = np.arange(len(tid)) - np.repeat(starts, np.diff(np.r_[starts, len(tid)]))
    same = (step_in % cfg.alt_replan_every != 0)
    assert np.array_equal(gi[same], gi[np.flatnonzero(same) - 1])
    # at a re-plan the goal lies 1.5-3 m away: the route is at least that long, at <= max_v per step
    at = (step_in % cfg.alt_replan_every == 0)[:, None] & (gi >= 0)
    step_m = ROBOT.max_v * DT
    assert gs[at].min() >= (cfg.alt_range[0] - 0.1) / step_m
    assert np.median(gs[at]) * cfg.speed_frac[0] * step_m < 2 * cfg.alt_range[1]


def test_goal_conditioned_samples_take_alternative_goal_views():
    """goal_alternatives = p: a share p of the goal-conditioned, non-negative samples with an
    alternative take its goal view, its label and its route length as distance; goal-masked
    samples are untouched (own labels here, explore_alternatives off)."""
    n, rng = 60, np.random.default_rng(0)
    frames = rng.integers(0, 255, (n, 96, 96, 3), dtype=np.uint8)
    poses, tids = np.zeros((n, 3)), np.repeat([0, 1], n // 2)
    own = np.zeros((n, 8, 2), np.float32)
    own[..., 0] = np.arange(1, 9) * 0.05
    alt = np.full((n, 3, 8, 2), np.nan, np.float32)
    for k, side in ((0, -1.0), (2, 1.0)):
        alt[:, k, :, 0] = np.arange(1, 9) * 0.05
        alt[:, k, :, 1] = side * np.arange(1, 9) * 0.03
    views = np.stack([np.full((96, 96, 3), 10 + 40 * k, np.uint8) for k in range(2)])
    gidx = np.tile([0, -1, 1], (n, 1))  # alternative 1 has no route, hence no view
    gidx[:5] = -1  # and the first steps none at all
    gsteps = np.tile([33.4, np.nan, 57.0], (n, 1)).astype(np.float32)
    spec = SampleSpec(goal_alternatives=1.0, max_dist=40)
    with pytest.raises(ValueError, match="alt_goal_frames"):
        TrajectoryDataset(frames, poses, tids, spec, labels=own, alt_labels=alt)
    ds = TrajectoryDataset(frames, poses, tids, spec, labels=own, alt_labels=alt, alt_goal_frames=views,
                           alt_goal_idx=gidx, alt_goal_steps=gsteps)
    ref = {name: normalize_deltas(get_delta(lab.astype(np.float64) / spec.metres_per_unit))
           for name, lab in (("own", own[0]), ("right", alt[0, 0]), ("left", alt[0, 2]))}
    seen = {"right": 0, "left": 0}
    for s in range(20):
        b = ds.batch(np.arange(len(ds)), np.random.default_rng(s))
        t = ds.index
        for i in range(len(t)):
            act, goal = b["actions"][i].numpy(), b["goal"][i].numpy()
            hit = [name for name, r in ref.items() if np.allclose(act, r, atol=1e-5)]
            assert len(hit) == 1
            cond = b["goal_mask"][i] == 0 and b["action_mask"][i] == 1
            if not cond or t[i] < 5:  # masked, negative, or no alternative view: as before
                assert hit == ["own"]
                continue
            assert hit[0] in seen  # p = 1: always an alternative where one exists
            seen[hit[0]] += 1
            k = {"right": 0, "left": 1}[hit[0]]
            assert (goal == views[k]).all()
            assert float(b["distance"][i]) == {"right": 33.0, "left": 40.0}[hit[0]]  # rounded, clipped
    assert abs(seen["right"] / sum(seen.values()) - 0.5) < 0.07, seen
    half = TrajectoryDataset(frames, poses, tids, replace(spec, goal_alternatives=0.5), labels=own, alt_labels=alt,
                             alt_goal_frames=views, alt_goal_idx=gidx, alt_goal_steps=gsteps)
    b = half.batch(np.arange(len(half)), np.random.default_rng(1))
    cond = ((b["goal_mask"] == 0) & (b["action_mask"] == 1)).numpy() & (half.index >= 5)
    took = np.array([(b["goal"][i].numpy() == views[0]).all() or (b["goal"][i].numpy() == views[1]).all()
                     for i in range(len(half))])
    assert not took[~cond].any() and 0.25 < took[cond].mean() < 0.75
