"""Odometry noise means what its parameters say, at any physics rate (odg/sim/odometry.py).

Model (module docstring): per-episode systematic errors drawn once from the seed, so after ``d``
metres straight the translation error std is ``trans_frac_std * d`` and the heading error std
``yaw_drift_std * d``, and after turning ``a`` radians in place the heading error std is
``rot_frac_std * a``, however the motion is cut into increments.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from odg.sim.odometry import Odometry, OdometryNoise

N_RUNS = 400
K = 0.1
DIST, SPEED = 2.0, 0.3  # 2 m straight at 0.3 m/s
TURN, OMEGA = 2 * math.pi, 1.0  # one full in-place turn at 1 rad/s


def straight(rate_hz: float) -> np.ndarray:
    n = int(round(DIST / SPEED * rate_hz))
    return np.tile([DIST / n, 0.0, 0.0], (n, 1))


def turn(rate_hz: float) -> np.ndarray:
    n = int(round(TURN / OMEGA * rate_hz))
    return np.tile([0.0, 0.0, TURN / n], (n, 1))


def wrap(a):
    return (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi


def final_errors(increments: np.ndarray, noise: OdometryNoise, start=(0.0, 0.0, 0.0)):
    """(along-track error, lateral error, heading error) of the final pose over N_RUNS seeds.
    The true motion of ``increments`` (straight along x or in place) ends at ``truth``."""
    start = np.asarray(start, float)
    exact = Odometry(start).integrate(increments)
    out = []
    for seed in range(N_RUNS):
        p = Odometry(start, noise, seed=seed).integrate(increments)
        d = p[:2] - exact[:2]
        c, s = math.cos(start[2]), math.sin(start[2])
        out.append((c * d[0] + s * d[1], -s * d[0] + c * d[1], wrap(p[2] - exact[2])))
    return np.array(out)


def pure_integration(start, increments):
    """Dead reckoning without noise, as the module did before the noise model changed."""
    x, y, th = np.asarray(start, dtype=np.float64)
    for dx, dy, dth in np.atleast_2d(increments):
        c, s_ = math.cos(th), math.sin(th)
        x += c * dx - s_ * dy
        y += s_ * dx + c * dy
        th = (th + dth + math.pi) % (2 * math.pi) - math.pi
    return np.array([x, y, th])


@pytest.mark.parametrize("rate_hz", [60.0, 120.0])
def test_translation_error_std_is_k_per_metre(rate_hz):
    err = final_errors(straight(rate_hz), OdometryNoise(trans_frac_std=K))
    assert np.std(err[:, 0]) == pytest.approx(K * DIST, rel=0.10)  # 0.2 m after 2 m at k = 0.1
    assert np.abs(err[:, 1]).max() < 1e-9 and np.abs(err[:, 2]).max() < 1e-12  # no heading error


@pytest.mark.parametrize("rate_hz", [60.0, 120.0])
def test_heading_drift_std_is_k_rad_per_metre(rate_hz):
    err = final_errors(straight(rate_hz), OdometryNoise(yaw_drift_std=K))
    assert np.std(err[:, 2]) == pytest.approx(K * DIST, rel=0.10)  # 0.2 rad = 11.5 deg after 2 m
    # the drifting heading bends the estimated track: lateral error ~ b d^2 / 2
    assert np.std(err[:, 1]) == pytest.approx(K * DIST**2 / 2, rel=0.10)


@pytest.mark.parametrize("rate_hz", [60.0, 120.0])
def test_rotation_error_std_is_k_per_radian_turned(rate_hz):
    err = final_errors(turn(rate_hz), OdometryNoise(rot_frac_std=K))
    assert np.std(err[:, 2]) == pytest.approx(K * TURN, rel=0.10)  # 0.63 rad after a full turn
    assert np.abs(err[:, :2]).max() < 1e-12  # turning in place: no translation error


def test_all_three_together_match_the_model():
    """Each seed's final pose is the model's closed form for its drawn errors (e_t, e_r, b):
    straight d metres from heading th0 -> heading th0 + b d, position (1 + e_t) times the arc of
    curvature b; a turn of a in place -> heading off by e_r a, position unchanged."""
    noise, start = OdometryNoise(K, K, K), np.array([1.0, 2.0, 0.7])
    inc_s, inc_t = straight(60.0), turn(60.0)
    for seed in range(50):
        odo = Odometry(start, noise, seed=seed)
        e_t, e_r, b = odo.scale_error, odo.rot_scale_error, odo.drift_rate
        p = odo.integrate(inc_s)
        fwd, left = math.sin(b * DIST) / b, (1 - math.cos(b * DIST)) / b
        c, s = math.cos(start[2]), math.sin(start[2])
        want = start[:2] + (1 + e_t) * np.array([c * fwd - s * left, s * fwd + c * left])
        np.testing.assert_allclose(p[:2], want, atol=1e-6)
        assert wrap(p[2] - start[2] - b * DIST) == pytest.approx(0.0, abs=1e-9)
        q = Odometry(start, noise, seed=seed).integrate(inc_t)
        np.testing.assert_allclose(q[:2], start[:2], atol=1e-12)
        assert wrap(q[2] - start[2] - e_r * TURN) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("motion", [straight, turn])
def test_error_does_not_depend_on_the_physics_rate(motion):
    noise = OdometryNoise(K, K, K)
    e60, e120 = final_errors(motion(60.0), noise), final_errors(motion(120.0), noise)
    i = 0 if motion is straight else 2
    assert np.std(e120[:, i]) == pytest.approx(np.std(e60[:, i]), rel=0.10)
    # stronger: the same seed gives the same final error, whatever the increments (up to the
    # midpoint rule's O(1/n^2) residual on the position: < 1e-6 m here)
    np.testing.assert_allclose(e120, e60, atol=1e-6)


def test_error_does_not_depend_on_how_the_motion_is_cut():
    """An arc (v, w constant) cut into 40 even vs 300 uneven increments: the same final pose, up
    to the midpoint rule's second-order residual (2e-5 m after 1.2 m, 0.03 % of the ~6 cm error
    std at k = 0.05; the per-step model this replaced differed by the whole error)."""
    rng = np.random.default_rng(7)
    v, w, T = 0.3, 0.5, 4.0

    def arc(cuts):
        t = np.concatenate([[0.0], np.sort(cuts), [T]])
        dt = np.diff(t)
        dth = w * dt
        chord = 2 * v / w * np.sin(dth / 2)  # exact body-frame increment of an arc segment
        return np.column_stack([chord * np.cos(dth / 2), chord * np.sin(dth / 2), dth])

    even, uneven = arc(np.linspace(0, T, 41)[1:-1]), arc(rng.uniform(0, T, 299))
    noise = OdometryNoise(0.05, 0.05, 0.05)
    for seed in range(20):
        a = Odometry((0.0, 0.0, 0.0), noise, seed).integrate(even)
        b = Odometry((0.0, 0.0, 0.0), noise, seed).integrate(uneven)
        np.testing.assert_allclose(a, b, atol=1e-4)


def test_zero_noise_is_pure_integration_bit_identical():
    rng = np.random.default_rng(0)
    inc = np.column_stack([rng.uniform(0, 0.006, 500), rng.normal(0, 1e-4, 500), rng.normal(0, 0.02, 500)])
    start = (0.5, 2.5, 3.0)
    for seed in (0, 1, 123):
        odo = Odometry(start, OdometryNoise(), seed=seed)
        for chunk in np.array_split(inc, 7):
            odo.integrate(chunk)
        assert np.array_equal(odo.pose, pure_integration(start, inc))
        assert (odo.scale_error, odo.rot_scale_error, odo.drift_rate) == (0.0, 0.0, 0.0)


def test_noise_is_seeded_and_drawn_once():
    noise = OdometryNoise(K, K, K)
    a, b, c = (Odometry((0, 0, 0), noise, seed=s) for s in (5, 5, 6))
    assert (a.scale_error, a.rot_scale_error, a.drift_rate) == (b.scale_error, b.rot_scale_error, b.drift_rate)
    assert a.scale_error != c.scale_error
    inc = straight(60.0)
    # integrating in chunks (as an episode does, one control step at a time) = in one go
    for chunk in np.array_split(inc, 27):
        a.integrate(chunk)
    np.testing.assert_allclose(a.pose, b.integrate(inc), atol=1e-12)
