"""runners/eval_policy.py: the gates read the summary as the issue states them, and the goal
trials' masked control really drives with the goal masked (and the goal-conditioned trials not)."""

from __future__ import annotations

from pathlib import Path

import pytest

from conftest import load_runner

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def ep():
    return load_runner("eval_policy")


def test_gates_hold_only_on_the_right_side_of_each_threshold(ep):
    good = {"nomad_contact_fraction": 0.15, "nomad_endpoint_spread_m": 0.30, "goal_reached_count": 7,
            "nomad_distance_per_min_m": 10.0}
    assert all(g["holds"] for g in ep.check_gates(good).values())
    for key, bad in (("nomad_contact_fraction", 0.151), ("nomad_endpoint_spread_m", 0.299),
                     ("goal_reached_count", 6), ("nomad_distance_per_min_m", 9.9)):
        gates = ep.check_gates({**good, key: bad})
        assert [k for k, g in gates.items() if not g["holds"]] == [key]


@pytest.mark.parametrize("use_goal", [True, False])
def test_goal_trial_control_masks_the_goal(ep, monkeypatch, use_goal):
    from odg.policy.checkpoint import load_nomad
    from odg.policy.runtime import PolicyRunner
    from odg.sim.world import RobotSpec

    seen = []
    real = ep.encode

    def spy(model, obs, goal=None):
        seen.append(goal is None)
        return real(model, obs, goal)

    monkeypatch.setattr(ep, "encode", spy)
    robot = RobotSpec()
    runner = PolicyRunner(load_nomad(ROOT / "odg" / "assets" / "nomad_sim.pth"), max_v=robot.max_v, rate_hz=ep.RATE)
    res = ep.goal_reach(runner, 500, 3, robot, use_goal=use_goal)
    assert res is not None and 2.0 <= res["start_dist_m"] <= 3.0
    assert res["best_dist_m"] <= res["start_dist_m"] + 0.31 * 3 / ep.RATE + 1e-6  # 3 steps at <= max_v
    assert seen == [not use_goal] * 3
