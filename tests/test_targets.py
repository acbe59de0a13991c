"""Target profiles: exact kinematics (checked by differentiation), bounds, errors."""

import numpy as np
import pytest

from coni_gym.dynamics import quat_conj, quat_mul
from coni_gym.targets import ScriptedTarget, make_target

DT = 1e-4


def _traj(name, **kw):
    t = np.arange(0, 6.0, DT)
    return t, make_target(name, **kw).trajectory(t, np.random.default_rng(3))


@pytest.mark.parametrize("name,kw", [
    ("circle", {"v": 1.0, "omega": 0.5}),
    ("s-shape", {"v": 1.5, "omega": 1.0, "period": 4.0}),
    ("random", {"v": 2.0, "omega": 1.0}),
    ("deck", {"v": 1.0, "omega": 0.5, "roll_deg": 10, "pitch_deg": 7, "heave": 0.2, "period": 2}),
    ("deck", {"base": "s-shape"}),
])
def test_derivatives_are_consistent(name, kw):
    t, s = _traj(name, **kw)
    d = lambda x: np.gradient(x, DT, axis=0)  # noqa: E731
    np.testing.assert_allclose(d(s[:, 0:3])[5:-5], s[5:-5, 3:6], atol=1e-6)
    np.testing.assert_allclose(d(s[:, 3:6])[5:-5], s[5:-5, 6:9], atol=1e-5)
    # body rates: q' = 1/2 q (x) [0, Omega]
    q, qd = s[:, 9:13], d(s[:, 9:13])
    om = 2.0 * quat_mul(quat_conj(q), qd)
    np.testing.assert_allclose(om[5:-5, 1:4], s[5:-5, 13:16], atol=1e-6)
    np.testing.assert_allclose(d(s[:, 13:16])[5:-5], s[5:-5, 16:19], atol=1e-5)
    # a unicycle: planar velocity along the target's own heading
    if name != "deck":
        yaw = 2 * np.arctan2(s[:, 12], s[:, 9])
        speed = np.hypot(s[:, 3], s[:, 4])
        np.testing.assert_allclose(s[:, 3], speed * np.cos(yaw), atol=1e-9)


def test_circle_radius_is_v_over_omega():
    _, s = _traj("circle", v=1.0, omega=0.5)
    center = np.array([0.0, 2.0])
    np.testing.assert_allclose(np.linalg.norm(s[:, 0:2] - center, axis=1), 2.0, atol=1e-9)


def test_random_is_bounded_seeded_and_varied():
    prof = make_target("random", v=1.5, omega=0.8)
    t = np.arange(0, 60, 0.01)
    a = prof.trajectory(t, np.random.default_rng(0))
    b = prof.trajectory(t, np.random.default_rng(0))
    c = prof.trajectory(t, np.random.default_rng(1))
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    speed = np.hypot(a[:, 3], a[:, 4])
    assert speed.max() <= 1.5 + 1e-9 and speed.min() >= -1e-9
    assert np.abs(a[:, 15]).max() <= 0.8 + 1e-9
    assert np.linalg.norm(a[:, 6:9], axis=1).max() < 1.5 * 0.5 + 1.5 * 0.8 + 1e-6


def test_stationary_at_rest():
    _, s = _traj("stationary")
    np.testing.assert_array_equal(s[:, 3:9], 0.0)


def test_scripted_arrays_and_callable():
    t = np.linspace(0, 10, 50)
    pos = np.column_stack([t, np.sin(0.3 * t)])
    prof = ScriptedTarget(t=t, pos=pos)
    s = prof.trajectory(np.array([0.0, 5.0, 12.0]))
    np.testing.assert_allclose(s[1, 0:2], [5.0, np.sin(1.5)], atol=1e-4)
    np.testing.assert_array_equal(s[2, 3:6], 0.0)  # stops after its last sample
    fn_prof = make_target("scripted", fn=lambda tq: np.tile(s[1], (len(tq), 1)))
    np.testing.assert_array_equal(fn_prof.trajectory(np.zeros(3))[2], s[1])
    bad = make_target("scripted", fn=lambda tq: np.zeros((len(tq), 3)))
    with pytest.raises(ValueError, match="shape"):
        bad.trajectory(np.zeros(2))


def test_errors_name_the_valid_choices():
    with pytest.raises(ValueError, match="circle.*s-shape.*random.*deck"):
        make_target("spiral")
    with pytest.raises(TypeError, match="takes: v, omega"):
        make_target("circle", speed=1.0)
    with pytest.raises(TypeError, match="no parameters"):
        make_target("stationary", v=1.0)
    with pytest.raises(ValueError, match="finite"):
        make_target("circle", v=float("nan"))
