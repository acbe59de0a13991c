"""Minimum-jerk trajectories: waypoints, boundary conditions, C4, optimality, scaling, flatness."""

import numpy as np
import pytest

from coni_gym.dynamics import quat_conj, quat_mul, quat_to_rot
from coni_gym.trajectory import MinJerkTrajectory, flat_state, ppoly_eval

WPS = np.array([[0.0, 0.0, 1.0], [1.0, 0.5, 1.5], [2.0, -0.5, 1.2], [2.5, 0.0, 0.5]])
DUR = np.array([1.5, 1.0, 2.0])


def _traj():
    return MinJerkTrajectory(WPS, DUR, start_vel=[0.2, 0, 0], start_acc=[0, 0.1, 0],
                             end_vel=[0, 0, -0.2], end_acc=0.0)


def test_waypoints_and_boundary_conditions():
    tr = _traj()
    assert tr.duration == pytest.approx(4.5)
    np.testing.assert_allclose(tr.sample(tr.breaks)["pos"], WPS, atol=1e-12)
    s0, s1 = tr.sample(0.0), tr.sample(tr.duration - 1e-12)
    np.testing.assert_allclose(s0["vel"], [0.2, 0, 0], atol=1e-9)
    np.testing.assert_allclose(s0["acc"], [0, 0.1, 0], atol=1e-9)
    np.testing.assert_allclose(s1["vel"], [0, 0, -0.2], atol=1e-9)
    np.testing.assert_allclose(s1["acc"], 0.0, atol=1e-8)
    assert tr.sample(np.array([0.0, 1.0])) ["pos"].shape == (2, 3)
    assert tr.sample(0.3)["jerk"].shape == (3,)
    # after the end: the last point, at rest
    late = tr.sample(10.0)
    np.testing.assert_allclose(late["pos"], WPS[-1], atol=1e-12)
    np.testing.assert_array_equal(late["vel"], 0.0)


def _derivs(coeffs, s):
    """All derivatives 0..4 of one piece's quintic at local time s."""
    out = []
    c = coeffs
    for d in range(5):
        powers = np.arange(5, -1, -1)
        val = 0.0
        for k, pw in enumerate(powers):
            if pw >= d:
                f = np.prod(np.arange(pw, pw - d, -1)) if d else 1.0
                val = val + f * c[k] * s ** (pw - d)
        out.append(val)
    return np.array(out)


def test_c4_continuity_at_the_waypoints():
    tr = _traj()
    for i in range(1, len(DUR)):
        left = _derivs(tr.coeffs[i - 1], tr.breaks[i] - tr.breaks[i - 1])
        right = _derivs(tr.coeffs[i], 0.0)
        np.testing.assert_allclose(left, right, atol=1e-8, rtol=1e-8)


def test_jerk_integral_not_beaten_by_perturbed_splines():
    """Adding eps s^3 (h - s)^3 on a piece keeps the waypoints, the boundary conditions and C2
    (so the function stays admissible); MINCO's optimum must not be beaten by any such change."""
    tr = _traj()
    ts = np.linspace(0, tr.duration, 6001)
    jerk = tr.sample(ts)["jerk"]
    best = float(np.trapezoid(np.sum(jerk * jerk, axis=1), ts))
    assert best == pytest.approx(tr.jerk_integral(6001), rel=1e-9)
    rng = np.random.default_rng(0)
    for _ in range(10):
        j = jerk.copy()
        for i in range(len(DUR)):
            lo, hi = tr.breaks[i], tr.breaks[i + 1]
            m = (ts >= lo) & (ts < hi)
            s, h = ts[m] - lo, hi - lo
            d3 = -120 * s ** 3 + 180 * h * s ** 2 - 72 * h * h * s + 6 * h ** 3  # third derivative
            j[m] += np.outer(d3, rng.normal(scale=0.05, size=3))
        assert float(np.trapezoid(np.sum(j * j, axis=1), ts)) > best


def test_scaling_meets_limits_tightly():
    tr = MinJerkTrajectory(WPS, DUR)
    sc = tr.scaled(max_vel=0.8, max_acc=0.6)
    v, a = sc.peak()
    assert v <= 0.8 + 1e-9 and a <= 0.6 + 1e-9
    assert v > 0.8 * 0.99 or a > 0.6 * 0.99  # the smallest common factor: one limit is active
    np.testing.assert_allclose(sc.durations / DUR, sc.durations[0] / DUR[0])
    np.testing.assert_allclose(sc.sample(sc.breaks)["pos"], WPS, atol=1e-12)


def test_bad_arguments():
    with pytest.raises(ValueError, match="durations must have 3"):
        MinJerkTrajectory(WPS, [1.0, 2.0])
    with pytest.raises(ValueError, match=r"shape \(M >= 2, 3\)"):
        MinJerkTrajectory(WPS[:, :2], DUR)
    with pytest.raises(ValueError, match="> 0"):
        MinJerkTrajectory(WPS, [1.0, -1.0, 1.0])


def test_flatness_thrust_direction_and_rates():
    tr = _traj()
    g = 9.81
    ts = np.linspace(0.2, 4.3, 400)
    xs, us = np.empty((ts.size, 10)), np.empty((ts.size, 4))
    pvaj = np.empty((4, 3))
    for i, t in enumerate(ts):
        ppoly_eval(tr.breaks, tr.coeffs, t, pvaj)
        flat_state(pvaj, 0.0, 0.0, g, xs[i], us[i])
    acc = tr.sample(ts)["acc"]
    force = acc + [0, 0, g]
    rot = quat_to_rot(xs[:, 6:10])
    np.testing.assert_allclose(rot[:, :, 2] * us[:, :1], force, atol=1e-9)  # R e_z T = a + g
    # yaw held at 0: y_B is perpendicular to the heading x_C = e_x
    np.testing.assert_allclose(rot[:, 0, 1], 0.0, atol=1e-9)
    # body rates agree with the quaternion's derivative: w = 2 q* q'
    dq = np.gradient(xs[:, 6:10], ts, axis=0)
    w = 2.0 * quat_mul(quat_conj(xs[:, 6:10]), dq)[:, 1:4]
    np.testing.assert_allclose(w[2:-2], us[2:-2, 1:4], atol=2e-3)
