"""The counted causes of contacts with people (odg/analysis/mover_contacts.py) on records made by
hand: the mover's schedule as the simulator runs it, and each cause from the geometry it names."""

from __future__ import annotations

import math

import numpy as np
import pytest

from odg.analysis.mover_contacts import CAUSES, KIND, breakdown, classify, mover_position
from odg.sim.movers import KIND as SIM_KIND
from odg.sim.movers import Crossing, Mover

DT = 0.25
TRACKER = {"memory": {"movers": {}}}  # the tracker at its defaults (ObstacleMemory(movers={}))


def _record(mover: dict, *, v: float = 0.3, config: dict | None = None, log: dict | None = None, onset: int = 8):
    """Ten steps along +x from the origin at ``v``; one contact with ``mover`` at step ``onset``."""
    traj = [[v * DT * k, 0.0, 0.0] for k in range(11)]
    rec = {"method": "m", "env": "e", "path": 1, "seed": 0, "steps": 10, "sim_time_s": 10 * DT,
           "trajectory": traj, "config": config or {}, "moving_obstacles": [mover],
           "contacts": [{"kind": "moving_obstacle", "index": 0, "body": "moving_0:person", "step": onset,
                         "point_xy": mover_position(mover, (onset - 1) * DT).tolist()}]}
    if log is not None:
        rec["log"] = log
    return rec


def _mover(start, end, speed=1.0, start_t=0.0, radius=0.25):
    return {"index": 0, "start_xy": list(start), "end_xy": list(end), "speed": speed, "start_t_s": start_t,
            "radius": radius, "height": 1.7}


def test_position_follows_the_simulators_schedule():
    assert KIND == SIM_KIND  # the contact kind the simulator records
    c = Crossing(0, (2.0, 0.0), (2.0, -1.5), (2.0, 1.5), 0.8, 1.0, 0.5, 0.0)
    m = Mover(c, robot_max_v=0.31)
    m.update(0.0, (1.5, 0.0))  # within the trigger distance: the walk is scheduled
    rec = m.record()
    for t in (0.0, 0.5, 1.3, 2.0, 5.0, 9.0):
        np.testing.assert_allclose(mover_position(rec, t), m.position(t), atol=1e-9)
    never = dict(rec, start_t_s=None)  # never triggered: it stands at its start
    np.testing.assert_allclose(mover_position(never, 3.0), c.start_xy)


def test_a_person_walking_in_beside_the_robot_was_never_seen():
    # walks along the robot's left flank toward it, always outside the 70 deg view
    mover = _mover((0.5, 2.0), (0.5, 0.3), speed=0.5)
    (case,) = classify(_record(mover))
    assert case.cause == "never_seen"
    assert case.hidden_at_onset and case.from_side_or_rear
    assert all(v == "side" for v in case.views)
    assert case.caution_in_window is None  # no per-step caution log
    late = {"caution": [False] * 6 + [True] + [False] * 3}  # step 7: inside the window (steps 1-8)
    assert classify(_record(mover, log=late))[0].caution_in_window is True
    after = {"caution": [False] * 8 + [True] * 2}  # only after the onset
    assert classify(_record(mover, log=after))[0].caution_in_window is False


def test_a_person_ahead_is_seen_and_the_cause_is_the_tracker():
    ahead = _mover((2.0, 0.0), (2.0, 0.0), speed=0.0, start_t=None)  # standing 2 m ahead
    (no_tracker,) = classify(_record(ahead))
    assert no_tracker.cause == "seen_no_tracker" and no_tracker.tracked is None
    assert not no_tracker.from_side_or_rear and no_tracker.robot_speed_mps == pytest.approx(0.3)

    (unknown,) = classify(_record(ahead, config=TRACKER))  # an archive: no per-step log
    assert unknown.cause == "seen_tracking_unknown"

    # the tracker's confirmed movers, body frame, odometry = true pose: 2 m ahead less what the robot drove
    on_it = {"movers": [[[2.0 - 0.3 * DT * k, 0.0]] for k in range(10)], "direction": [[1.0, 0.0]] * 10}
    (tracked,) = classify(_record(ahead, config=TRACKER, log=on_it))
    assert tracked.cause == "tracked_robot_moving" and all(tracked.tracked)

    elsewhere = {"movers": [[[2.0, 3.0]] for _ in range(10)]}
    (missed,) = classify(_record(ahead, config=TRACKER, log=elsewhere))
    assert missed.cause == "seen_not_tracked" and not any(missed.tracked)

    standing = {"movers": [[[2.0, 0.0]] for _ in range(10)]}
    (stopped,) = classify(_record(ahead, v=0.0, config=TRACKER, log=standing))
    assert stopped.cause == "tracked_robot_stopped" and stopped.robot_speed_mps == 0.0


def test_a_person_seen_earlier_is_tall_only_from_far_enough():
    """The image's upper edge (camera 0.25 m up, pitched 10 deg down, 27.7 deg half vfov) reaches
    0.9 m at ~2.0 m from the camera: a person standing 3 m ahead shows as tall, one at 2.2 m not."""
    cfg = {"mapper": {"bev": {"tall_m": 0.9}}}
    far = _mover((3.0, 0.0), (3.0, 0.0), speed=0.0, start_t=None)
    near = _mover((2.2, 0.0), (2.2, 0.0), speed=0.0, start_t=None)
    (f,) = classify(_record(far, config=cfg, onset=10), window=2)
    (n,) = classify(_record(near, config=cfg, onset=10), window=2)
    assert f.seen_before_window and f.tall_before_window is True
    assert n.seen_before_window and n.tall_before_window is False
    assert classify(_record(far, onset=10), window=2)[0].tall_before_window is None  # no tall_m
    from odg.analysis.collision_causes import Camera
    assert Camera().top_height((0.0, 0.0, 0.0), (2.0 + 0.18 + 0.25, 0.0), 0.25) == pytest.approx(0.25 + 2.0 * math.tan(math.radians(27.72 - 10)), abs=2e-3)


def test_breakdown_counts_every_cause():
    beside = _mover((0.5, 2.0), (0.5, 0.3), speed=0.5)
    ahead = _mover((2.0, 0.0), (2.0, 0.0), speed=0.0, start_t=None)
    counts, cases = breakdown([_record(beside), _record(ahead), {"contacts": []}])
    assert list(counts) == list(CAUSES) and len(cases) == 2
    assert counts["never_seen"] == 1 and counts["seen_no_tracker"] == 1 and sum(counts.values()) == 2


def test_a_person_predicted_out_of_view_is_counted_beside_never_seen():
    """A person walking into the flank of a robot that stood still, the tracker holding them while
    hidden: never_seen by the view, predicted in the window, the robot stopped at the onset."""
    from conftest import load_runner

    runner = load_runner("mover_contacts")
    beside = _mover((0.0, 2.0), (0.0, 0.3), speed=0.5)
    held = {"movers": [[mover_position(beside, k * DT).tolist()] for k in range(10)]}
    stood = _record(beside, v=0.0, config=TRACKER, log=held)
    (case,) = classify(stood)
    assert case.cause == "never_seen" and all(case.tracked) and case.robot_speed_mps == 0.0
    lines = runner.summary_markdown([stood]).splitlines()
    row = next(line for line in lines if line.startswith("| m |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    header = next(line for line in lines if line.startswith("| method"))
    col = dict(zip([c.strip() for c in header.strip("|").split("|")], cells))
    assert col["never_seen, predicted in window"] == "1" and col["robot stopped at onset"] == "1"
    nolog = _record(beside, v=0.0, config=TRACKER)  # an archive: no per-step log
    row = next(line for line in runner.summary_markdown([nolog]).splitlines() if line.startswith("| m |"))
    assert dict(zip(col, [c.strip() for c in row.strip("|").split("|")]))["never_seen, predicted in window"] == "–"
