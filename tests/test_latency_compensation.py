"""execution.compensate_latency: the waypoint seen from the pose the robot has when a late command
takes effect (odg/control/execution.py), off by default."""

import math

import numpy as np
import pytest

from odg.control.execution import Execution, body_ahead
from odg.control.pd import pd_control


def _unicycle(x, v, w, t, n=50):
    for _ in range(n):
        x = x + [v * math.cos(x[2]) * t / n, v * math.sin(x[2]) * t / n, w * t / n]
    return x


@pytest.mark.parametrize("v, w", [(0.31, 0.0), (0.0, 1.9), (0.31, 1.0), (0.2, -1.5)])
def test_body_ahead_is_the_point_in_the_frame_after_the_arc(v, w):
    h, p = 0.125, np.array([0.8, -0.3])
    x = _unicycle(np.zeros(3), v, w, h, n=2000)  # where the command in flight leaves the robot
    c, s = math.cos(x[2]), math.sin(x[2])
    rel = p - x[:2]
    expected = np.array([c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1]])
    np.testing.assert_allclose(body_ahead(p, v, w, h), expected, atol=1e-4)
    np.testing.assert_allclose(body_ahead(p, v, w, 0.0), p)


def _bearing_errors(compensate: bool, h: float = 0.125, dt: float = 0.25, steps: int = 16):
    """Turn towards a point 90 deg to the left and drive, the drive running the last command for
    ``h`` s of each period; the bearing error (deg) of the point after each period."""
    ex = Execution(sample="first", heading="sample", turn_in_place_deg=45.0, compensate_latency=compensate)
    x, sent, goal, out = np.zeros(3), (0.0, 0.0), np.array([0.0, 2.0]), []
    for _ in range(steps):
        c, s = math.cos(x[2]), math.sin(x[2])
        rel = goal - x[:2]
        wpb = np.array([c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1]])
        wpb = 0.21 * wpb / np.hypot(*wpb)
        samples = np.tile(wpb, (1, 3, 1)) * np.array([0.5, 1.0, 1.5])[None, :, None]
        _, wp, turn = ex.waypoint(samples, wpb, False, 1, ahead=(*sent, h))
        v, w = pd_control(wp, dt=dt, max_v=0.31, max_w=1.9)
        if turn:
            v, w = 0.0, math.copysign(1.9, wp[1])
        x = _unicycle(_unicycle(x, *sent, h), v, w, dt - h)
        sent = (v, w)
        out.append(math.degrees(math.atan2(goal[1] - x[1], goal[0] - x[0]) - x[2]))
    return np.abs(out)


def test_compensation_stops_the_turn_where_a_late_drive_overshoots():
    late, compensated = _bearing_errors(False), _bearing_errors(True)
    assert late[3:].max() > 10.0  # the turn on the spot at 1.9 rad/s runs 125 ms past the stop: 12.7 deg
    assert compensated[3:].max() < 4.0 and compensated[6:].max() < 0.5
    np.testing.assert_allclose(_bearing_errors(True, h=0.0), _bearing_errors(False, h=0.0))  # no latency: no change


def test_off_by_default_and_without_latency():
    samples = np.tile(np.array([0.2, 0.1]), (1, 3, 1))
    for ex, ahead in ((Execution(), (0.3, 1.9, 0.125)), (Execution(compensate_latency=True), (0.3, 1.9, 0.0))):
        _, wp, _ = ex.waypoint(samples, np.array([1.0, 0.0]), False, 1, ahead=ahead)
        np.testing.assert_array_equal(wp, samples[0, 1])
