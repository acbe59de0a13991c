"""Contact in the truth simulator and a landing that has to stay landed (issue 14)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from coni_gym.sim.contact import ContactConfig, make_contact

IDLE = np.array([-1.0, 0.0, 0.0, 0.0])  # T_min, no body rates: motors idle
DECK = {"v": 1.0, "omega": 0.5, "roll_deg": 5.0, "pitch_deg": 10.0, "heave": 0.1,
        "period": 6.0}
#: the same deck pitching, rolling and heaving in place (a drone dropped from rest matches it)
DECK_IN_PLACE = {**DECK, "v": 0.0, "omega": 0.0}


def _drop(z0, target="stationary", target_kwargs=None, **kw):
    """Start above the pad at ``z0`` (skids z0 - 0.04 above it) and idle to the episode's end."""
    env = gym.make("coni_gym/Landing-v0", r=0.0, z0=z0, noise="none", target=target,
                   target_kwargs=target_kwargs, **kw)
    env.reset(seed=0)
    zs, infos = [], []
    while True:
        _, _, term, trunc, info = env.step(IDLE)
        zs.append(info["rel_state"][2])
        infos.append(info)
        if term or trunc:
            return np.array(zs), infos


def test_soft_drop_rests_without_bounce_and_little_compression():
    zs, infos = _drop(0.05)  # skids 1 cm above the pad: 0.4 m/s at contact
    m = infos[-1]["episode_metrics"]
    assert infos[-1]["termination_reason"] == "landed" and m["success"] and m["settled"]
    first = next(i for i, x in enumerate(infos) if x["touchdown"])
    after = zs[first:]
    # static compression of a resting drone with idle motors <= 1 cm (1.3 mm by design)
    assert 0.04 - after[-1] == pytest.approx((9.81 - 2.0) / (4 * 1500.0), rel=0.05)
    # no bounce: once down, the skids never lift more than 1 mm off the pad
    assert after.max() < 0.04 + 1e-3
    assert m["time_on_pad_s"] == pytest.approx(1.0, abs=0.02)


def test_idle_drone_stays_on_a_pitching_heaving_deck():
    """Dropped onto a deck pitching 10 deg, rolling 5 deg and heaving 0.1 m, motors idle for
    ten seconds (a long settle window): it stays on, resting, barely sliding."""
    zs, infos = _drop(0.06, target="deck", target_kwargs=DECK_IN_PLACE, settle_s=10.0)
    m = infos[-1]["episode_metrics"]
    assert infos[-1]["termination_reason"] == "landed", infos[-1]["termination_reason"]
    assert m["success"] and m["settled"] and m["touchdown_tilt_deg"] <= 15.0
    assert m["time_on_pad_s"] == pytest.approx(10.0, abs=0.05)
    assert np.linalg.norm(infos[-1]["rel_state"][3:6]) < 0.1  # resting on it
    assert np.hypot(*infos[-1]["rel_state"][0:2]) < 0.1  # it did not slide away
    assert zs[-500:].min() > 0.04 - 0.01  # compression stays below 1 cm


def test_landed_drone_stays_on_a_driving_pitching_deck():
    """CoNi-MPC lands on a deck that drives a circle at 1 m/s while it pitches and heaves;
    after touchdown the motors idle: it rests on the pad through the settle window."""
    from agents.coni_mpc import ConiMPC

    env = gym.make("coni_gym/Landing-v0", target="deck", target_kwargs=DECK, noise="none")
    obs, info = env.reset(seed=0)
    agent = ConiMPC.for_env(env)
    agent.reset()
    while True:
        a = IDLE if info["touchdown"] else agent.act(obs, info)
        obs, _, term, trunc, info = env.step(a)
        if term or trunc:
            break
    m = info["episode_metrics"]
    assert info["termination_reason"] == "landed" and m["success"] and m["settled"]
    assert m["touchdown_speed"] <= 0.5 and m["touchdown_lateral_speed"] <= 0.3
    assert m["time_on_pad_s"] == pytest.approx(1.0, abs=0.02)


def _rel_yaw(rel_state):
    qw, qx, qy, qz = rel_state[6:10]
    return np.arctan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))


def test_idle_drone_turns_with_a_deck_turning_at_one_rad_per_s():
    """Landed on a car circling at (v, omega) = (1, 1): with idle motors the skids' friction
    holds the drone to the pad, so it turns with the deck instead of grinding round on it
    (the rate loop has no authority at idle thrust; ``contact.hold_thrust``)."""
    from agents.coni_mpc import ConiMPC

    env = gym.make("coni_gym/Landing-v0", r=1.0, target="circle", noise="none",
                   target_kwargs={"v": 1.0, "omega": 1.0}, settle_s=2.0)
    obs, info = env.reset(seed=0)
    agent = ConiMPC.for_env(env)
    agent.reset()
    yaws, speeds = [], []
    while True:
        obs, _, term, trunc, info = env.step(agent.act(obs, info))
        if info["touchdown"]:
            yaws.append(_rel_yaw(info["rel_state"]))
            speeds.append(np.linalg.norm(info["rel_state"][3:6]))
        if term or trunc:
            break
    assert info["termination_reason"] == "landed" and info["episode_metrics"]["success"]
    # after the first 0.2 s on the pad: no turning relative to it, no sliding
    assert np.ptp(yaws[20:]) < np.radians(1.0)
    assert max(speeds[20:]) < 0.02


def test_a_touchdown_too_fast_is_no_success_and_an_impact_is_a_crash():
    # skids 8 cm above the pad: about 1.1 m/s at contact, above the 0.5 m/s limit
    _, infos = _drop(0.12)
    m = infos[-1]["episode_metrics"]
    assert m["touchdown"] and m["touchdown_speed"] > 0.5 and not m["success"]
    # 31 cm: 2.2 m/s, above the 1.5 m/s crash speed: the episode ends at the impact
    _, infos = _drop(0.35)
    m = infos[-1]["episode_metrics"]
    assert infos[-1]["termination_reason"] == "target" and m["failed"] and not m["success"]
    assert m["touchdown_speed"] > 1.5 and m["steps"] < 40


def test_bounce_or_slide_off_fails():
    """A drone that leaves the pad again (full thrust right after touchdown) fails."""
    env = gym.make("coni_gym/Landing-v0", r=0.0, z0=0.06, noise="none", target="stationary")
    env.reset(seed=0)
    touched = False
    while True:
        a = np.array([0.2, 0.0, 0.0, 0.0]) if touched else IDLE
        _, _, term, trunc, info = env.step(a)
        touched |= info["touchdown"]
        if term or trunc:
            break
    assert info["termination_reason"] in ("unsettled", "out_of_bounds")
    assert not info["episode_metrics"]["success"] and info["episode_metrics"]["failed"]


def test_contact_parameters_are_validated_and_loaded():
    c = make_contact()
    assert c.skid_stiffness == 1500.0 and c.enabled
    with pytest.raises(ValueError, match="skid_stiffness"):
        make_contact({"skid_stiffness": -1.0})
    with pytest.raises(ValueError, match="friction"):
        gym.make("coni_gym/Landing-v0", contact={"friction": float("nan")})
    assert ContactConfig(enabled=False).as_array()[0] == 0.0


def test_hover_that_touches_the_pad_is_a_crash():
    env = gym.make("coni_gym/HoverPoint-v0", r=0.0, z=0.06, noise="none", target="stationary")
    env.reset(seed=0)
    while True:
        _, _, term, trunc, info = env.step(IDLE)
        if term or trunc:
            break
    assert info["termination_reason"] == "touchdown" and info["episode_metrics"]["failed"]
    assert info["reward_crash"] == -10.0
