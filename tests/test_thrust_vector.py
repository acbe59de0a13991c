"""The thrust-vector RL action: a specific force in N through the cascaded controller's
attitude loop (agents.attitude), in training (SB3VecEnv) and in the evaluated agent alike."""

import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402

from agents import make_agent  # noqa: E402
from agents.cascaded import Cascaded  # noqa: E402
from agents.sb3_features import (  # noqa: E402
    THRUST_VECTOR_MAX_TILT_DEG,
    THRUST_VECTOR_UNIT,
    thrust_vector_to_env_action,
)
from agents.sb3_policy import CheckpointError  # noqa: E402
from coni_gym.envs import HoverPointEnv, LandingEnv  # noqa: E402
from coni_gym.evaluation import make_env, run_episode  # noqa: E402
from coni_gym.rl.sb3 import SB3VecEnv  # noqa: E402
from coni_gym.rl.train import ConfigError, load_train_config, train  # noqa: E402
from coni_gym.spec import DRONE_QUAT, DRONE_VEL, obs_field  # noqa: E402


def _cascaded_force(obs: np.ndarray) -> np.ndarray:
    p, v = obs_field(obs, "rel_pos"), obs_field(obs, "rel_vel")
    acc, om = obs_field(obs, "imu_acc"), obs_field(obs, "imu_gyro")
    pr, vr = obs_field(obs, "ref_pos"), obs_field(obs, "ref_vel")
    return (np.array([6.0, 6.0, 8.0]) * (pr - p) + np.array([4.0, 4.0, 5.0]) * (vr - v)
            + 2 * np.cross(om, v) + np.cross(om, np.cross(om, p)) + acc)


def test_thrust_vector_action_is_the_cascaded_inner_loop():
    """The cascaded controller's force, given as a thrust-vector action, gives its action (one
    attitude loop for both), batched as for one observation; and the loop tilts no further
    than its limit."""
    env = make_env("landing", r=3.0, target="circle", target_kwargs={"v": 0.5, "omega": 0.3})
    casc = Cascaded.for_env(env)
    obs, info = env.reset(seed=2)
    g = env.unwrapped.core.g
    batch, want = [], []
    for _ in range(150):
        a = casc.act(obs, info)
        force = _cascaded_force(obs)
        tilt = np.degrees(np.arctan2(np.hypot(*force[:2]), force[2]))
        if force[2] > 0.5 * g and tilt < 45.0:  # neither controller's limit acts
            batch.append(obs)
            want.append(a)
        obs, _, term, trunc, info = env.step(a)
        if term or trunc:
            break
    assert len(batch) > 50
    batch, want = np.array(batch), np.array(want)
    force = np.array([_cascaded_force(o) for o in batch])
    a_tv = np.zeros((len(batch), 4))
    a_tv[:, 0:3] = (force - [0.0, 0.0, g]) / THRUST_VECTOR_UNIT
    got = thrust_vector_to_env_action(a_tv, batch, env.unwrapped.limits, g, 1.0)
    np.testing.assert_allclose(got, want, atol=1e-5)
    one = thrust_vector_to_env_action(a_tv[0], batch[0], env.unwrapped.limits, g, 1.0)
    np.testing.assert_allclose(one, got[0], atol=1e-7)
    # a force far sideways: the commanded attitude tilts to the limit, not beyond
    from agents.attitude import limit_thrust_vector

    f = limit_thrust_vector(np.array([[50.0, 0.0, 1.0]]), THRUST_VECTOR_MAX_TILT_DEG, 3.0)
    assert np.degrees(np.arctan2(f[0, 0], f[0, 2])) == pytest.approx(THRUST_VECTOR_MAX_TILT_DEG)


def test_zero_thrust_vector_action_holds_the_drone_level_in_the_world():
    """Action zero is hover (F = g e_z): the drone starts at rest in W and stays so, level,
    whatever the target does, while the rates action's zero would also hold it; each step's
    action answers that step's own observation (the training env keeps the raw one)."""
    venv = SB3VecEnv(LandingEnv, 4, features="v2n", actions="thrust_vector", seed=0,
                     target="circle", target_kwargs={"v": 1.0, "omega": 1.0},
                     max_episode_steps=200)
    venv.reset()
    for _ in range(150):
        _, _, done, _ = venv.step(np.zeros((4, 4), np.float32))
        assert not done.any()
    drone = venv.runner.drone
    assert np.abs(drone[:, DRONE_VEL:DRONE_VEL + 3]).max() < 0.3  # m/s in W
    # quaternion x, y: level within about 6 deg
    assert np.abs(drone[:, DRONE_QUAT + 1:DRONE_QUAT + 3]).max() < 0.05


def test_thrust_vector_checkpoint_trains_loads_and_acts(tmp_path):
    """A run with ``actions: thrust_vector`` stores it in its metadata; the evaluated agent
    reads it and maps actions exactly as training did."""
    cfg = load_train_config(None, algo="ppo", task="hover", timesteps=512, num_envs=4,
                            features="v1", actions="thrust_vector",
                            algo_kwargs={"n_steps": 64, "batch_size": 128, "n_epochs": 1},
                            eval={"every_steps": 512, "configs": [[1.0, 1.0, 0.5]],
                                  "max_episode_steps": 40})
    train(cfg, tmp_path / "run", progress=False)
    meta = json.loads((tmp_path / "run" / "coni_gym.json").read_text())
    assert meta["actions"] == "thrust_vector"
    env = make_env("hover", max_episode_steps=40)
    agent = make_agent(str(tmp_path / "run" / "model.zip"), env)
    assert agent.actions == "thrust_vector"
    obs, info = env.reset(seed=0)
    model = PPO.load(tmp_path / "run" / "model.zip", device="cpu")
    a, _ = model.predict(agent.policy_input(obs, info), deterministic=True)
    want = thrust_vector_to_env_action(a, obs, env.unwrapped.limits, env.unwrapped.core.g, 0.5)
    np.testing.assert_array_equal(agent.act(obs, info), want)
    m = run_episode(env, agent, seed=1)
    assert m["steps"] >= 1 and m["policy_fallbacks"] == 0
    # a checkpoint whose metadata names an unknown action kind is refused, naming the kinds
    (tmp_path / "run" / "coni_gym.json").write_text(json.dumps({**meta, "actions": "force"}))
    with pytest.raises(CheckpointError, match="unknown actions 'force'.*thrust_vector"):
        make_agent(str(tmp_path / "run" / "model.zip"), env)


def test_unknown_action_kind_is_refused_with_the_accepted_ones():
    with pytest.raises(ConfigError, match="actions must be one of .*'thrust_vector'.* got 'force'"):
        load_train_config(None, actions="force")
    with pytest.raises(ValueError, match="actions must be one of"):
        SB3VecEnv(HoverPointEnv, 2, actions="force")
