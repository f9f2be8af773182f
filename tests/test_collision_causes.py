"""The collision-cause breakdown on synthetic records with a known geometry."""

from __future__ import annotations

import numpy as np
import pytest

from odg.analysis.collision_causes import Camera, breakdown, classify, visibility

BOX = np.array([[2.0, -0.2], [2.4, -0.2], [2.4, 0.2], [2.0, 0.2]])


@pytest.mark.parametrize("pose,want", [((0.0, 0.0, 0.0), "in_view"),  # 2 m straight ahead
                                       ((0.0, 0.0, np.pi), "side"),  # behind the robot
                                       ((0.0, 0.0, np.pi / 2), "side"),  # 90 deg to the right
                                       ((1.65, 0.0, 0.0), "gate")])  # face 0.17 m from the camera
def test_visibility_of_a_box(pose, want):
    assert visibility(pose, BOX, 0.5, Camera()) == want


def _record(poses, phi, direction_deg, waypoint_deg, onset):
    n = len(poses) - 1
    rad = np.radians
    return {"method": "m", "env": "e", "path": 1, "seed": 0, "config": {}, "trajectory": [list(p) for p in poses],
            "post_map_obstacles": [BOX.tolist()], "post_map_heights": [0.5],
            "contacts": [{"kind": "post_map_obstacle", "index": 0, "body": "post_map_0:box", "step": onset}],
            "log": {"phi_deg": phi, "fallback": [False] * n,
                    "direction": [[np.cos(rad(a)), np.sin(rad(a))] for a in direction_deg],
                    "waypoint": [[np.cos(rad(a)), np.sin(rad(a))] for a in waypoint_deg]}}


def test_a_selector_that_kept_the_heading_into_a_visible_box():
    poses = [(0.2 * k, 0.0, 0.0) for k in range(11)]
    rec = _record(poses, [0.0] * 10, [0.0] * 10, [0.0] * 10, onset=6)  # pose 5: x = 1.0, box in view
    (case,) = classify(rec)
    assert case.cause == "selector_kept_heading" and not case.flip_flop and not case.hidden_at_onset


def test_a_flip_flopping_selector_and_a_controller_that_did_not_follow():
    poses = [(0.2 * k, 0.0, 0.0) for k in range(11)]
    phi = [30.0, -30.0, 30.0, -30.0, 30.0, -30.0, 30.0, -30.0, 30.0, -30.0]
    rec = _record(poses, phi, phi, [0.0] * 10, onset=7)
    (case,) = classify(rec)
    assert case.flip_flop and case.cause == "controller_did_not_follow"
    rec = _record(poses, phi, phi, phi, onset=7)  # the controller followed every swing
    assert classify(rec)[0].cause == "deviation_too_small"


def test_an_obstacle_that_left_the_view_to_the_side():
    # approaching, then turned 90 deg left just before contact: the box is beside the robot
    poses = [(0.2 * k, 0.0, 0.0) for k in range(8)] + [(1.5, 0.0, np.pi / 2)] * 3
    rec = _record(poses, [0.0] * 10, [0.0] * 10, [0.0] * 10, onset=10)
    (case,) = classify(rec)
    assert case.cause == "lost_to_side" and case.hidden_at_onset
    counts, cases = breakdown([rec, rec])
    assert counts["lost_to_side"] == 2 and sum(counts.values()) == 2 and len(cases) == 2


def test_a_record_without_log_is_refused():
    rec = _record([(0, 0, 0), (0.1, 0, 0)], [0.0], [0.0], [0.0], onset=1)
    rec["log"] = {}
    with pytest.raises(ValueError, match="per-step log"):
        classify(rec)
