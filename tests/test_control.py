"""NoMaD deployment PD law."""

import numpy as np
import pytest

from odg.control.pd import pd_control


def test_forward_and_speed_clip():
    assert pd_control([0.05, 0.0]) == pytest.approx((0.2, 0.0))
    assert pd_control([1.0, 0.0]) == pytest.approx((0.31, 0.0))
    assert pd_control([0.05, 0.0], dt=0.5, max_v=1.0) == pytest.approx((0.1, 0.0))


def test_left_and_right_turns_and_rate_clip():
    v, w = pd_control([0.05, 0.01])
    assert v == pytest.approx(0.2) and w == pytest.approx(np.arctan(0.2) / 0.25)
    v, w = pd_control([0.05, -0.01])
    assert w == pytest.approx(-np.arctan(0.2) / 0.25)
    assert pd_control([0.05, 0.05]) == pytest.approx((0.2, 1.9))  # atan(1)/0.25 = 3.14 -> 1.9


def test_behind_and_sideways_turn_in_place():
    v, w = pd_control([-0.1, 0.02])  # behind: v clipped to 0; w = atan(dy/dx)/dt as NoMaD does
    assert v == 0.0 and w == pytest.approx(np.arctan(-0.2) / 0.25)
    assert pd_control([0.0, 0.3]) == pytest.approx((0.0, 1.9))  # pi/(2 dt) = 6.28 -> max_w
    assert pd_control([0.0, -0.3], max_w=10.0) == pytest.approx((0.0, -2 * np.pi))
    assert pd_control([0.0, 0.0]) == (0.0, 0.0)


def test_heading_waypoint_and_bad_input():
    assert pd_control([0.0, 0.0, 0.0, 1.0], max_w=10.0) == pytest.approx((0.0, (np.pi / 2) / 0.25))
    with pytest.raises(ValueError, match="2 or 4"):
        pd_control([1.0, 2.0, 3.0])
