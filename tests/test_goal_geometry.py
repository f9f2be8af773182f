"""runners/goal_geometry.py: the trial goals' values are odg.training.policy_eval's, every recorded frame is an
own-route goal view, and the alternatives' goals keep the clearance their rule asks for."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import ROOT  # noqa: F401  (puts the repository on sys.path)


@pytest.fixture(scope="module")
def tiny_data(tmp_path_factory):
    from odg.training.expert_data import ExpertDataConfig, record_room_expert

    d = record_room_expert(7, ExpertDataConfig(starts_per_room=1, goals_per_start=1, max_steps_per_traj=12))
    path = tmp_path_factory.mktemp("geo") / "tiny.npz"
    np.savez(path, frames=d["frames"], poses=d["poses"], traj_ids=d["traj_ids"], room_seeds=np.array([7]))
    return path, d


def test_goal_geometry_values(tiny_data):
    import sys

    sys.path.insert(0, str(ROOT / "runners"))
    import goal_geometry as gg

    import odg.training.policy_eval as ep

    path, d = tiny_data
    res = gg.measure(str(path), trials=2, rooms=1, views=4, alt_goal_clearance=None)
    for t in res["per_trial"]:
        st = ep.goal_trial_setup(t["seed"])
        assert t["goal_clearance_m"] == st["goal_clearance_m"]
        assert t["goal_view_depth_m"] == ep.goal_view_depth(st["grid"], st["goal"], st["goal_yaw"])
    assert res["trials"]["n"] == 2 and res["data_own_route_goal_frames"]["n"] == len(d["frames"])
    alt = res["data_alternative_goals"]
    assert alt["n"] > 0 and alt["share_clear_near"] == 0.0  # the v5 rule: 0.3 m, the near threshold
    near = gg.measure(str(path), trials=0, rooms=1, views=4, alt_goal_clearance=0.18)["data_alternative_goals"]
    assert near["clearance_q10_50_90_m"][0] >= 0.18 - 0.05  # within a grid cell of the rule
