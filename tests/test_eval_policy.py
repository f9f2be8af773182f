"""odg.training.policy_eval (and its command line, runners/eval_policy.py): the gates read the
summary as the issue states them, the summary is what the records say (and rebuilds from an
archive), and the goal trials' masked control really drives with the goal masked (and the
goal-conditioned trials not)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from conftest import load_runner

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def ep():
    import odg.training.policy_eval as ep

    return ep


@pytest.fixture(scope="module")
def cli():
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
    runner = PolicyRunner(load_nomad(ROOT / "odg" / "assets" / "nomad_sim_v10.pth"), max_v=robot.max_v, rate_hz=ep.RATE)
    res = ep.goal_reach(runner, 500, 3, robot, use_goal=use_goal)
    assert res is not None and 2.0 <= res["start_dist_m"] <= 3.0
    assert res["best_dist_m"] <= res["start_dist_m"] + 0.31 * 3 / ep.RATE + 1e-6  # 3 steps at <= max_v
    assert seen == [not use_goal] * 3
    traj = np.array(res["trajectory_xy"])
    assert res["steps"] == 3 and traj.shape == (4, 2) and 0 <= res["contact_steps"] <= 3
    assert abs(np.linalg.norm(traj[-1] - res["goal_xy"]) - res["final_dist_m"]) < 0.01  # 2-decimal rounding
    assert res["path_m"] >= res["start_dist_m"] - 0.1  # a planned route is no shorter than the straight line (grid cells)
    setup = ep.goal_trial_setup(500)
    assert res["seed"] == 500 and res["goal_xy"] == setup["goal"].round(2).tolist()
    assert res["goal_view_depth_m"] == ep.goal_view_depth(setup["grid"], setup["goal"], setup["goal_yaw"])
    from tests.test_training import true_clearance  # exact polygons, not the raster

    assert res["goal_clearance_m"] == setup["goal_clearance_m"]
    c = true_clearance(setup["layout"], setup["goal"][None])[0]
    assert abs(setup["goal_clearance_m"] - c) <= 1.5 * setup["grid"].resolution, (setup["goal_clearance_m"], c)


def _room(collisions, contact_steps, contact_s, dist, spread=0.2):
    return {"collisions": collisions, "contact_steps": contact_steps, "contact_time_s": contact_s,
            "distance_m": dist, "spread_m": spread}


def test_summary_and_paired_sign_test_from_the_records(ep, cli, tmp_path, capsys):
    """summarize: per-minute and per-step rates of the rooms, goal counts, and the masked control
    paired by trial (exact sign test over untied pairs); --resummarize prints it from an archive."""
    rows = [{"room": k, "nomad": _room(2, 24, 6.0, 15.0, 0.3 + 0.1 * k), "random": _room(4, 120, 30.0, 12.0),
             "expert": _room(0, 0, 0.0, 18.0)} for k in range(2)]
    trial = lambda best, final: {"start_dist_m": 2.5, "best_dist_m": best, "final_dist_m": final,  # noqa: E731
                                 "success": final <= 0.5}
    goals = [trial(0.3, 0.3), trial(0.4, 1.0), trial(0.9, 2.0), trial(1.0, 3.0), trial(0.2, 0.2), trial(2.0, 4.0)]
    masked = [trial(0.6, 0.9), trial(0.3, 1.5), trial(1.2, 2.5), trial(0.9, 3.5), trial(0.8, 0.8), trial(1.0, 4.0)]
    s = ep.summarize(rows, goals, masked, seconds=60.0, checkpoint="x.pth", threads=2)
    assert s["nomad_collisions_per_min"] == 2.0 and s["nomad_contact_fraction"] == 24 / 240
    assert s["nomad_contact_time_fraction"] == 0.1 and s["random_distance_per_min_m"] == 12.0
    assert abs(s["nomad_endpoint_spread_m"] - 0.35) < 1e-12
    assert s["goal_reached_count"] == 3 and s["goal_masked_reached_count"] == 1
    assert s["goal_success_rate"] == 2 / 6 and abs(s["goal_masked_mean_final_dist_m"] - 2.2) < 1e-12
    # 5 untied pairs (the last ties at 4.0 m), all 5 closer goal-conditioned: p = 2 / 2**5
    assert s["goal_closer_than_masked_count"] == 5 and abs(s["goal_closer_than_masked_p"] - 0.0625) < 1e-12
    # reached (best <= 0.5): trials 1 and 5 conditioned only, trial 2 in both -> exact McNemar p = 2 / 2**2
    assert (s["goal_reached_only_conditioned"], s["goal_reached_only_masked"]) == (2, 0)
    assert abs(s["goal_reached_mcnemar_p"] - 0.5) < 1e-12
    # success (final <= 0.5): trials 1 and 5 conditioned only, none masked only -> p = 2 / 2**2
    assert (s["goal_success_only_conditioned"], s["goal_success_only_masked"]) == (2, 0)
    assert abs(s["goal_success_mcnemar_p"] - 0.5) < 1e-12
    (tmp_path / "policy_eval.json").write_text(json.dumps(
        {"summary": {**s, "threads": None}, "rooms": rows, "goals": goals, "goals_masked": masked}))
    assert cli.main(["--resummarize", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "goal_closer_than_masked_p      0.062" in out and "gate goal_reached_count >= 7: 3.000 FAILS" in out

    # --rooms 0 (the goal trials only): exploration figures are NaN, the goal figures the same
    import math

    g = ep.summarize([], goals, masked, seconds=60.0, checkpoint="x.pth", threads=2)
    assert math.isnan(g["nomad_contact_fraction"]) and math.isnan(g["nomad_endpoint_spread_m"])
    assert {k: v for k, v in g.items() if k.startswith("goal_")} == {k: v for k, v in s.items() if k.startswith("goal_")}


def test_goal_view_depth_is_the_free_distance_ahead_to_an_obstacle_or_the_edge(ep):
    from odg.mapping.grid import OccupancyGrid

    occ = np.zeros((20, 20), np.int8)
    occ[:, 15] = 1  # a wall at x in [1.5, 1.6) m
    g = OccupancyGrid(grid=occ, origin_xy=(0.0, 0.0), resolution=0.1)
    assert abs(ep.goal_view_depth(g, (0.55, 1.05), 0.0) - 0.95) <= 0.02  # east: the wall
    assert abs(ep.goal_view_depth(g, (0.55, 1.05), np.pi) - 0.55) <= 0.02  # west: the map's edge
    assert abs(ep.goal_view_depth(g, (0.55, 0.05), np.pi / 2) - 1.95) <= 0.02  # north, along the wall


def test_passes_split_by_goal_view_with_fisher_exact_test(ep):
    from scipy.stats import fisher_exact

    t = lambda best, depth: {"start_dist_m": 2.5, "best_dist_m": best, "final_dist_m": best,  # noqa: E731
                             "success": best <= 0.5, "goal_view_depth_m": depth}
    goals = [t(0.3, 0.2), t(0.9, 0.5), t(1.2, 0.8), t(0.3, 2.0), t(0.4, 3.0), t(0.2, 1.0), t(1.5, 4.0)]
    masked = [t(0.9, 0.2), t(0.9, 0.5), t(0.4, 0.8), t(0.9, 2.0), t(0.3, 3.0), t(0.9, 1.0), t(0.9, 4.0)]
    s = ep.summarize([], goals, masked, seconds=60.0, checkpoint="x.pth", threads=1)
    # near (< 1 m): trials 0-2, one passes conditioned, one masked; open (1 m counts as open): 3 of 4 and 1 of 4
    assert s["goal_view_near_trials"] == 3
    assert (s["goal_reached_view_near"], s["goal_reached_view_open"]) == (1, 3)
    assert (s["goal_masked_reached_view_near"], s["goal_masked_reached_view_open"]) == (1, 1)
    assert s["goal_view_fisher_p"] == fisher_exact([[1, 2], [3, 1]]).pvalue
    assert "goal_view_near_trials" not in ep.summarize([], [{k: v for k, v in g.items() if k != "goal_view_depth_m"}
                                                            for g in goals], [], 60.0, "x.pth", 1)
    # the same split by the goal's clearance (< 0.3 m, the data's goal clearance, is near)
    for g, c in zip(goals, (0.2, 0.5, 0.25, 0.29, 0.3, 1.0, 0.1)):
        g["goal_clearance_m"] = c
    s = ep.summarize([], goals, masked, seconds=60.0, checkpoint="x.pth", threads=1)
    assert s["goal_clear_near_trials"] == 4  # trials 0, 2, 3, 6
    assert (s["goal_reached_clear_near"], s["goal_reached_clear_open"]) == (2, 2)
    assert s["goal_clear_fisher_p"] == fisher_exact([[2, 2], [2, 1]]).pvalue
    assert s["goal_view_fisher_p"] == fisher_exact([[1, 2], [3, 1]]).pvalue  # unchanged


def test_compare_pairs_two_runs_by_trial_seed_with_exact_mcnemar(ep, cli, tmp_path, capsys):
    from scipy.stats import binomtest

    def archive(name, bests, seeds):
        d = tmp_path / name
        d.mkdir()
        goals = [{"seed": s, "best_dist_m": b} for s, b in zip(seeds, bests)]
        (d / "policy_eval.json").write_text(json.dumps({"goals": goals}))
        return str(d)

    a = archive("a", [0.3, 0.2, 0.9, 0.4, 0.1, 0.6], [500, 501, 502, 503, 504, 505])
    b = archive("b", [0.9, 0.8, 0.3, 0.9, 0.2, 0.9, 0.1], [505, 504, 503, 502, 501, 500, 506])  # order differs, 506 unpaired
    r = ep.compare(a, b)
    # pairs by seed: 500 (pass, fail) 501 (pass, pass) 502 (fail, fail) 503 (pass, pass) 504 (pass, fail) 505 (fail, fail)
    assert (r["trials"], r["a_passes"], r["b_passes"], r["only_a"], r["only_b"]) == (6, 4, 2, 2, 0)
    assert r["mcnemar_p"] == binomtest(2, 2).pvalue == 0.5
    assert cli.main(["--compare", a, b]) == 0 and json.loads(capsys.readouterr().out)["only_a"] == 2
