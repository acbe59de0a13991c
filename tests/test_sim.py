"""Truth simulator: integration accuracy, hover equilibrium, profiles and randomisation."""

import numpy as np
import pytest

from agents.cascaded import Cascaded, CascadedConfig
from coni_gym.sim.contact import ContactConfig
from coni_gym.sim.profiles import draw_dynamics, make_sim_profile
from coni_gym.sim.quadrotor import DRONE_PARAM_DIM, hover_state, integrate_drones
from coni_gym.spec import ActionLimits

G = 9.81
NO_CONTACT = ContactConfig(enabled=False).as_array()


def _far(n):
    """Targets far from the drones (the contact model is off in these tests anyway)."""
    tgt = np.zeros((n, 19))
    tgt[:, 0], tgt[:, 9] = 1e4, 1.0
    return tgt


def _fly(n_sub, prm, start, seconds=15.0, dt=0.01):
    """15 s of manoeuvring flight: the cascaded controller (in W, target at rest) chasing a
    figure-8 of 3 m x 2 m at up to about 3 m/s with climbs, integrated with ``n_sub`` sub-steps.
    Closed loop, as flown, so integration errors are not amplified by open-loop drift."""
    ctrl = Cascaded(config=CascadedConfig(max_tilt_deg=45.0))  # the flight this test was sized on
    state = hover_state(start, G)
    cmd = np.zeros((len(start), 4))
    obs = np.zeros(26)
    for k in range(int(round(seconds / dt))):
        t = k * dt
        for b in range(len(start)):
            ref = start[b] + [3 * np.sin(1.2 * t), 2 * np.sin(2.4 * t), 0.8 * np.sin(0.7 * t)]
            ref_v = [3.6 * np.cos(1.2 * t), 4.8 * np.cos(2.4 * t), 0.56 * np.cos(0.7 * t)]
            obs[0:10] = state[b, 0:10]
            obs[10:16] = [0, 0, G, 0, 0, 0]
            obs[16:19], obs[19:22], obs[22:26] = ref, ref_v, [1, 0, 0, 0]
            cmd[b] = ActionLimits().to_command(ctrl.act(obs))
        integrate_drones(state, cmd, prm, G, dt, n_sub, np.ones(len(state), np.bool_),
                         _far(len(state)), NO_CONTACT)
    return state


@pytest.mark.parametrize("profile", ["ideal", "realistic"])
def test_two_substeps_within_1e4_m_of_ten_times_finer(profile):
    prm, _, wind = draw_dynamics(make_sim_profile(profile), False, np.random.default_rng(0))
    prm = np.tile(prm, (2, 1))
    prm[:, 6:9] = wind + np.array([1.0, -0.5, 0.0])  # some wind so drag acts
    start = np.array([[0.0, 0.0, 2.0], [30.0, -25.0, 2.0]])  # also far from the origin
    coarse = _fly(2, prm, start)
    assert np.all(np.abs(coarse[:, 10:13]).max(axis=0) > 0.5), "the flight must manoeuvre"
    fine = _fly(20, prm, start)
    err = np.linalg.norm(coarse[:, 0:3] - fine[:, 0:3], axis=1)
    travelled = np.linalg.norm(fine[:, 0:3] - start, axis=1)
    assert np.all(travelled > 0.5), travelled
    assert np.all(err < 1e-4), err
    # one sub-step of 10 ms is visibly worse: the test can tell accuracy apart
    assert np.max(np.linalg.norm(_fly(1, prm, start)[:, 0:3] - fine[:, 0:3], axis=1)) > np.max(err)


def test_hover_thrust_zero_rates_holds_position():
    state = hover_state(np.array([[1.0, 2.0, 3.0]]), G)
    prm = np.zeros((1, DRONE_PARAM_DIM))
    prm[0, 2] = 1.0
    cmd = np.array([[G, 0.0, 0.0, 0.0]])
    for _ in range(1000):
        integrate_drones(state, cmd, prm, G, 0.01, 2, np.ones(1, np.bool_), _far(1), NO_CONTACT)
    np.testing.assert_allclose(state[0, 0:3], [1.0, 2.0, 3.0], atol=1e-10)
    np.testing.assert_allclose(state[0, 3:6], 0.0, atol=1e-10)


def test_rate_lag_is_first_order():
    prm = np.zeros((1, DRONE_PARAM_DIM))
    prm[0, 0], prm[0, 2] = 0.03, 1.0
    state = hover_state(np.zeros((1, 3)), G)
    integrate_drones(state, np.array([[G, 1.0, 0.0, 0.0]]), prm, G, 0.03, 3, np.ones(1, np.bool_),
                     _far(1), NO_CONTACT)
    np.testing.assert_allclose(state[0, 10], 1.0 - np.exp(-1.0), rtol=1e-12)


def test_unknown_profile_and_bad_values():
    with pytest.raises(ValueError, match="ideal, realistic"):
        make_sim_profile("bumpy")
    with pytest.raises(ValueError, match="unknown key"):
        make_sim_profile({"tau_rat": 0.1})
    with pytest.raises(ValueError, match="dropout"):
        make_sim_profile({"dropout": 1.5})


def test_randomisation_only_when_asked():
    prof = make_sim_profile("realistic")
    a = draw_dynamics(prof, False, np.random.default_rng(0))[0]
    b = draw_dynamics(prof, False, np.random.default_rng(1))[0]
    np.testing.assert_array_equal(a, b)
    c = draw_dynamics(prof, True, np.random.default_rng(0))[0]
    d = draw_dynamics(prof, True, np.random.default_rng(1))[0]
    assert not np.array_equal(c, d)
    lo, hi = prof.randomize["thrust_gain"]
    assert lo <= c[2] <= hi
