"""Stable-Baselines3: the adapter over the batched env, checkers, training, save/load, configs."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import gymnasium as gym  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.env_checker import check_env as sb3_check_env  # noqa: E402
from stable_baselines3.common.vec_env.util import obs_space_info  # noqa: E402, F401

import coni_gym  # noqa: E402, F401
from agents import make_agent  # noqa: E402
from agents.sb3_features import N_FEATURES, policy_features  # noqa: E402
from agents.sb3_policy import CHECKPOINTS, SB3Policy  # noqa: E402
from coni_gym.benchmark import load_suite  # noqa: E402
from coni_gym.envs import HoverPointEnv, LandingEnv  # noqa: E402
from coni_gym.evaluation import make_env, run_episode  # noqa: E402
from coni_gym.rl.sb3 import SB3VecEnv  # noqa: E402
from coni_gym.rl.train import load_train_config, train  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def test_sb3_check_env_on_the_single_env():
    sb3_check_env(gym.make("coni_gym/HoverPoint-v0").unwrapped, warn=False)


def test_features_are_onboard_and_bounded():
    env = make_env("hover")
    obs, _ = env.reset(seed=0)
    f = policy_features(obs)
    assert f.shape == (N_FEATURES,) and f.dtype == np.float32
    np.testing.assert_allclose(f[0:3], obs[0:3] - obs[16:19], atol=1e-6)
    assert np.abs(policy_features(np.full(26, 1e6, np.float32))).max() <= 10


def test_adapter_terminal_observation_and_time_limit():
    venv = SB3VecEnv(HoverPointEnv, 3, max_episode_steps=10, noise="none")
    obs = venv.reset()
    assert obs.shape == (3, N_FEATURES)
    for _ in range(10):
        venv.step_async(np.zeros((3, 4), np.float32))
        obs, rew, done, infos = venv.step_wait()
    assert done.all()
    for info in infos:
        assert info["TimeLimit.truncated"] and info["terminal_observation"].shape == (N_FEATURES,)
        assert info["episode"]["l"] == 10 and "is_success" in info
    # the returned observation is the reset one
    np.testing.assert_allclose(obs[:, 0:3], 0.0, atol=0.1)


def test_ppo_round_trip_and_save_load(tmp_path):
    venv = SB3VecEnv(HoverPointEnv, 4)
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=0, verbose=0)
    model.learn(512)
    path = tmp_path / "model.zip"
    model.save(path)
    (tmp_path / "config.yaml").write_text("algo: ppo\naction_scale: 0.5\n")
    env = make_env("hover", max_episode_steps=30)
    a1 = SB3Policy(model, 0.5, env.unwrapped.core.hover_action)
    a2 = make_agent(str(path), env)
    obs, info = env.reset(seed=1)
    for _ in range(20):
        x, y = a1.act(obs, info), a2.act(obs, info)
        np.testing.assert_array_equal(x, y)
        obs, _, te, tr, info = env.step(x)
    assert run_episode(env, a2, seed=2)["steps"] == 30  # flies to the step limit


def test_training_writes_model_config_and_curve(tmp_path):
    cfg = load_train_config(None, algo="ppo", task="hover", timesteps=2048, num_envs=4,
                            algo_kwargs={"n_steps": 128, "batch_size": 256, "n_epochs": 1},
                            eval={"every_steps": 1024, "configs": [[1.0, 1.0, 0.5]],
                                  "max_episode_steps": 50})
    summary = train(cfg, tmp_path / "run", progress=False)
    for f in ("model.zip", "best_model.zip", "config.yaml", "curve.json", "curve.png",
              "summary.json", "coni_gym.json"):
        assert (tmp_path / "run" / f).exists(), f
    meta = json.loads((tmp_path / "run" / "coni_gym.json").read_text())
    assert meta == {"task": "hover", "algo": "ppo", "obs": "adapter", "vecnormalize": None,
                    "action_scale": 0.5, "features": "v1", "actions": "rates"}
    assert summary["timesteps"] >= 2048 and summary["steps_per_s"] > 0
    assert list((tmp_path / "run" / "tb").iterdir())  # TensorBoard event files


def test_gradient_updates_run_on_update_threads(tmp_path, monkeypatch):
    """Rollouts and evaluation on ``torch_threads``, the updates on ``update_threads``."""
    import torch
    from stable_baselines3 import PPO

    seen: list[int] = []
    real_train = PPO.train

    def train_spy(self, *a, **kw):  # the real update, noting its thread count
        seen.append(torch.get_num_threads())
        return real_train(self, *a, **kw)

    monkeypatch.setattr(PPO, "train", train_spy)
    threads0 = torch.get_num_threads()
    cfg = load_train_config(None, algo="ppo", task="hover", timesteps=1024, num_envs=4,
                            torch_threads=1, update_threads=2,
                            algo_kwargs={"n_steps": 128, "batch_size": 256, "n_epochs": 1},
                            eval={"every_steps": 10**6, "configs": [[1.0, 1.0, 0.5]],
                                  "max_episode_steps": 20})
    try:
        train(cfg, tmp_path / "run", progress=False)
        assert seen and set(seen) == {2}
        assert torch.get_num_threads() == 1  # back to torch_threads once training ends
    finally:
        torch.set_num_threads(threads0)
    with pytest.raises(ValueError, match="update_threads"):
        load_train_config(None, update_threads=0)


def test_bad_training_config_names_the_key(tmp_path):
    with pytest.raises(ValueError, match="unknown key.*learning_rat"):
        load_train_config(None, learning_rat=0.1)
    with pytest.raises(ValueError, match=r"algo_kwargs: unknown key\(s\) \['n_stepz'\]"):
        load_train_config(None, algo_kwargs={"n_stepz": 10})
    bad = tmp_path / "bad.yaml"
    bad.write_text("algo: ppo\ntimesteps: 10\nenv: {}\nevall: {}\n")
    with pytest.raises(ValueError, match="evall"):
        load_train_config(bad)


@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_off_policy_algorithms_run(tmp_path, algo):
    cfg = load_train_config(None, algo=algo, task="hover", timesteps=300, num_envs=2,
                            algo_kwargs={"learning_starts": 100, "batch_size": 64},
                            eval={"every_steps": 10_000, "configs": [[1.0, 1.0, 0.5]],
                                  "max_episode_steps": 30})
    summary = train(cfg, tmp_path / algo, progress=False)
    assert (tmp_path / algo / "model.zip").exists() and summary["steps_per_s"] > 0


SHIPPED = sorted(p.name for p in CHECKPOINTS.iterdir() if (p / "model.zip").exists())


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_checkpoints_load_and_act(name):
    meta = json.loads((CHECKPOINTS / name / "coni_gym.json").read_text())
    env = make_env(meta["task"], max_episode_steps=50)
    agent = make_agent(str(CHECKPOINTS / name / "model.zip"), env)
    obs, info = env.reset(seed=0)
    a = agent.act(obs, info)
    assert a.shape == (4,) and np.all(np.abs(a) <= 1)
    assert agent.obs == meta["obs"]
    if name.startswith(("ppo_", "sac_")):  # the registered names load the same checkpoint
        algo = name.split("_")[0]
        np.testing.assert_array_equal(make_agent(algo, env).act(obs, info), a)
    assert run_episode(env, agent, seed=1)["policy_fallbacks"] == 0


def test_shipped_checkpoints_have_config_curve_and_metadata():
    for name in SHIPPED:
        d = CHECKPOINTS / name
        meta = json.loads((d / "coni_gym.json").read_text())
        assert meta["task"] in ("hover", "landing", "orbit", "rings") and meta["obs"] in (
            "plain", "adapter"), name
        assert (d / "curve.json").exists(), name
        if meta["obs"] == "adapter":
            cfg = load_train_config(d / "config.yaml")
            assert cfg.task == meta["task"] and cfg.algo == meta["algo"], name
            # the shipped config is the checkpoint's own run, key for key (its seed included)
            shipped = load_train_config(ROOT / "configs" / "rl" / f"{cfg.algo}_{cfg.task}.yaml")
            assert dataclasses.asdict(shipped) == dataclasses.asdict(cfg), name
        if (d / "selection.json").exists():  # chosen on the validation suite, never the benchmark
            sel = json.loads((d / "selection.json").read_text())
            assert sel["suite"] == load_suite("validation").name and sel["applied"], name
            assert sel["chosen"] in {c["checkpoint"] for c in sel["candidates"]}, name


def test_v2_features_match_between_training_and_the_agent():
    """The lookahead the policy is trained on (batched) is what the agent computes (one env)."""
    from agents.sb3_features import FEATURE_SETS
    from coni_gym.envs import OrbitEnv

    venv = SB3VecEnv(OrbitEnv, 2, features="v2", noise="none")
    feats = venv.reset()
    assert feats.shape == (2, FEATURE_SETS["v2"].dim)
    env = make_env("orbit", noise="none")
    obs, info = env.reset(seed=0)
    single = FEATURE_SETS["v2"].from_obs(obs, info=info, env=env)
    np.testing.assert_allclose(feats[0], single, atol=1e-5)
    assert np.abs(single[27:]).max() > 0.05  # the orbit's reference moves
    for _ in range(5):
        venv.step_async(np.zeros((2, 4), np.float32))
        feats, *_ = venv.step_wait()
        obs, _, _, _, info = env.step(env.unwrapped.core.hover_action)
    np.testing.assert_allclose(feats[0], FEATURE_SETS["v2"].from_obs(obs, info=info, env=env),
                               atol=1e-4)


def test_v2w_features_see_the_errors_that_saturate_v2():
    """v2w is v2 followed by the position and velocity errors per 5 m and 5 m/s: a landing start
    at 7 m/s relative speed (omega r on a fast-turning deck) saturates v2's velocity error at
    4 m/s, but not v2w's wide one."""
    from agents.sb3_features import FEATURE_SETS
    from coni_gym.spec import OBS_FIELDS

    s = {k: slice(*v) for k, v in OBS_FIELDS.items()}
    obs = np.zeros(26)
    obs[s["rel_quat"]] = obs[s["ref_quat"]] = (1.0, 0.0, 0.0, 0.0)
    obs[s["imu_acc"]] = (0.0, 0.0, 9.81)
    la = np.zeros(9, np.float32)
    fast, faster = obs.copy(), obs.copy()
    fast[s["rel_vel"]] = (0.0, 4.5, 0.0)
    faster[s["rel_vel"]] = (0.0, 7.0, 0.0)
    faster[s["rel_pos"]] = (-3.0, 0.0, 0.0)
    v2, v2w = FEATURE_SETS["v2"], FEATURE_SETS["v2w"]
    a, b = v2.assemble(fast, lookahead=la), v2.assemble(faster, lookahead=la)
    assert a[4] == b[4] == 2.0  # v2's velocity error: saturated at 4 m/s
    w = v2w.assemble(faster, lookahead=la)
    assert w.shape == (v2w.dim,) == (42,)
    np.testing.assert_array_equal(w[:36], v2.assemble(faster, lookahead=la))
    np.testing.assert_allclose(w[36:], [-0.6, 0, 0, 0, 1.4, 0], atol=1e-6)
    assert v2w.assemble(fast, lookahead=la)[40] < w[40]


def test_v2n_frame_features_follow_the_relative_model():
    """v2n is v2 followed by v + Omega x p and the fictitious acceleration. For a landing start
    at rest in W beside a target turning at 1.8 rad/s, the first reads the vehicle's own velocity
    (not omega r), and the second is what the relative model (coni_gym.dynamics) subtracts from
    the thrust: at zero thrust and zero target acceleration, v_dot = -(features 39:42) * 10."""
    from agents.sb3_features import FEATURE_SETS
    from coni_gym.dynamics import relative_dynamics
    from coni_gym.spec import OBS_FIELDS

    s = {k: slice(*v) for k, v in OBS_FIELDS.items()}
    om = np.array([0.0, 0.0, 1.8])
    p, v_n = np.array([-3.9, 0.0, 2.0]), np.array([0.5, 0.0, 0.0])
    v = -(v_n + np.cross(om, p))  # at rest in W: the relative velocity of DESIGN's start
    obs = np.zeros(26)
    obs[s["rel_pos"]], obs[s["rel_vel"]], obs[s["imu_gyro"]] = p, v, om
    obs[s["rel_quat"]] = obs[s["ref_quat"]] = (1.0, 0.0, 0.0, 0.0)
    obs[s["imu_acc"]] = (0.0, 0.0, 9.81)
    la = np.zeros(9, np.float32)
    f = FEATURE_SETS["v2n"].assemble(obs, lookahead=la)
    assert f.shape == (FEATURE_SETS["v2n"].dim,) == (42,)
    np.testing.assert_array_equal(f[:36], FEATURE_SETS["v2"].assemble(obs, lookahead=la))
    np.testing.assert_allclose(f[36:39], -v_n / 5, atol=1e-6)
    x = np.concatenate([p, v, [1.0, 0.0, 0.0, 0.0]])
    x_dot = relative_dynamics(x, np.zeros(4), np.zeros(3), om)
    np.testing.assert_allclose(x_dot[3:6], -10 * f[39:42], rtol=1e-5, atol=1e-5)
    assert abs(f[39]) > 0.5  # the centripetal and Coriolis terms are metres per second squared
    integral = np.full(3, 0.01)
    h = FEATURE_SETS["v1in"].assemble(obs, integral=integral)  # hover's: v1, these, the integral
    with_integral = FEATURE_SETS["v1i"].assemble(obs, integral=integral)
    np.testing.assert_array_equal(
        h, np.concatenate([FEATURE_SETS["v1"].assemble(obs), f[36:], with_integral[27:]]))


@pytest.mark.parametrize("features", ["v1i", "v2i", "v1in"])
def test_v1i_error_integral_matches_between_training_and_the_agent(features):
    """The error integral the policy is trained on (batched, reset with each episode) is what
    the agent keeps (one env, reset by ``agent.reset()``), across an episode's end (``v2i``:
    the reference ahead too, on a landing plan that moves)."""
    from agents.sb3_features import FEATURE_SETS
    from agents.sb3_policy import SB3Policy
    from coni_gym.envs import HoverPointEnv

    # (no noise: the vector env draws its noise from another stream than the single env)
    hover = features in ("v1i", "v1in")
    kw = dict(noise="none", r=1.0 if hover else 3.0, target="circle",
              target_kwargs={"v": 1.0, "omega": 0.5}, max_episode_steps=30)
    task, cls = ("hover", HoverPointEnv) if hover else ("landing", LandingEnv)
    venv = SB3VecEnv(cls, 1, features=features, seed=5, **kw)
    feats = venv.reset()
    assert feats.shape == (1, FEATURE_SETS[features].dim)
    env = make_env(task, **kw)
    agent = SB3Policy(None, env=env, features=features,
                      hover_action=env.unwrapped.core.hover_action)
    obs, info = env.reset(seed=5)
    agent.reset()
    np.testing.assert_allclose(feats[0], agent.policy_input(obs, info), atol=1e-5)
    act = np.array([[0.3, 0.2, -0.1, 0.0]], np.float32)  # a tilt, so the error grows
    for k in range(45):  # through the end of the first episode (30 steps) and into the next
        venv.step_async(act)
        feats, _, done, infos = venv.step_wait()
        obs, _, te, tr, info = env.step(venv._actions[0])  # the same env action
        if te or tr:
            np.testing.assert_allclose(infos[0]["terminal_observation"],
                                       agent.policy_input(obs, info), atol=1e-4)
            obs, info = env.reset(seed=6)  # SB3VecEnv's next episode of env 0: seed 5 + 1
            agent.reset()
            assert done[0]
        np.testing.assert_allclose(feats[0], agent.policy_input(obs, info), atol=1e-4)
        if k == 25:
            assert np.abs(feats[0, -3:]).max() > 0.01  # the integral has built up
            if features == "v2i":
                assert np.abs(feats[0, 27:36]).max() > 0.01  # the landing plan moves
        if k == 30:
            assert np.abs(feats[0, -3:]).max() < 0.01  # and starts again from zero


def test_critic_reads_the_running_mean_error():
    """``critic_mean_error``: one more critic input, the episode's mean e_i over 0.30 m so far,
    also in the terminal observation, and zero again in the next episode."""
    from coni_gym.rl.sb3 import N_PRIVILEGED

    venv = SB3VecEnv(HoverPointEnv, 3, privileged=True, critic_mean_error=True,
                     max_episode_steps=25)
    assert venv.observation_space.shape == (N_FEATURES + N_PRIVILEGED + 1,)
    obs = venv.reset()
    assert np.all(obs[:, -1] == 0.0)
    for k in range(25):
        venv.step_async(np.zeros((3, 4), np.float32))
        obs, _, done, infos = venv.step_wait()
        if k == 10:
            mean = venv.runner.ep_sums[:, 0] / venv.runner.ep_steps / 0.30
            np.testing.assert_allclose(obs[:, -1], mean, rtol=1e-5)
            assert np.all(obs[:, -1] > 0.0)
    assert done.all()
    for i in range(3):
        final = infos[i]["terminal_observation"]
        np.testing.assert_allclose(final[-1], infos[i]["mean_tracking_error"] / 0.30, rtol=1e-5)
    assert np.all(obs[:, -1] == 0.0)  # the next episodes start from zero
    with pytest.raises(ValueError, match="critic_mean_error needs privileged"):
        SB3VecEnv(HoverPointEnv, 2, critic_mean_error=True)
    with pytest.raises(ValueError, match="critic_mean_error needs privileged"):
        load_train_config(None, critic_mean_error=True)
    with pytest.raises(ValueError, match="critic_mean_error.*must be bool"):
        load_train_config(None, privileged=True, critic_mean_error="yes")


def test_exploring_starts_perturb_training_starts_only():
    """``start_noise``: the chosen fraction of training episodes starts with the drone's velocity,
    tilt and rates perturbed (the relative truth follows the perturbed state); fraction 0 starts
    exactly as the task says, as the env itself always does."""
    from coni_gym.dynamics import quat_to_rot

    def starts(start_noise):
        venv = SB3VecEnv(HoverPointEnv, 40, seed=5, start_noise=start_noise, max_episode_steps=5)
        venv.reset()
        return venv, venv.runner.world.drone.copy(), venv.runner.rel.copy()

    _, drone0, rel0 = starts(None)
    assert np.all(drone0[:, 3:6] == 0.0)  # the task's start: at rest in W
    _, drone_f0, _ = starts({"fraction": 0.0, "vel": 2.0})
    np.testing.assert_array_equal(drone_f0, drone0)
    venv, drone, rel = starts({"fraction": 0.5, "vel": 2.0, "tilt": 0.4, "rate": 1.0})
    moved = np.linalg.norm(drone[:, 3:6], axis=1) > 0
    assert 8 <= moved.sum() <= 32  # about half of the 40 episodes
    np.testing.assert_array_equal(drone[~moved], drone0[~moved])
    np.testing.assert_array_equal(drone[:, 0:3], drone0[:, 0:3])  # the same start point
    tilt = np.degrees(np.arccos(np.clip(quat_to_rot(drone[moved, 6:10])[:, 2, 2], -1, 1)))
    assert tilt.max() > 5.0 and np.all(np.abs(np.linalg.norm(drone[:, 6:10], axis=1) - 1) < 1e-12)
    assert np.all(np.abs(drone[moved, 10:13]).max(axis=1) > 0)
    # the relative state (what the policy and the critic see) is that of the perturbed drone
    assert np.all(np.linalg.norm(rel[moved, 3:6] - rel0[moved, 3:6], axis=1) > 1e-3)
    # episodes that start later (autoreset) are perturbed too
    for _ in range(5):
        venv.step_async(np.zeros((40, 4), np.float32))
        _, _, done, _ = venv.step_wait()
    assert done.all()  # every env has just started its second episode, at rest or perturbed
    moved2 = np.linalg.norm(venv.runner.world.drone[:, 3:6], axis=1) > 0
    assert 8 <= moved2.sum() <= 32 and (moved2 != moved).any()
    with pytest.raises(ValueError, match="start_noise: unknown key.*valid: fraction, vel"):
        SB3VecEnv(HoverPointEnv, 2, start_noise={"velocity": 1.0})
    with pytest.raises(ValueError, match=r"start_noise.tilt must be a number in \[0, 1\]"):
        load_train_config(None, start_noise={"tilt": 3.0})


def test_oversampling_draws_the_hard_end_of_a_range():
    """``oversample``: about ``fraction`` of the episodes draw the key from ``[low, high]``, the
    rest from the whole range; while the curriculum's range ends below ``low`` it is unchanged;
    a key that is not randomised, or a bad setting, is refused by name."""
    def omegas(oversample, level=1.0, episodes=40):
        venv = SB3VecEnv(HoverPointEnv, 1, seed=3, oversample=oversample, max_episode_steps=1,
                         target="circle", randomize={"omega": [0.0, 2.0]})
        venv.set_curriculum(level, ("omega",))
        venv.reset()
        out = []
        for _ in range(episodes):  # every step ends an episode and starts one
            venv.step_async(np.zeros((1, 4), np.float32))
            venv.step_wait()
            out.append(venv.runner.target_profiles[0].kwargs["omega"])
        return np.array(out)

    plain = omegas(None)
    assert plain.min() < 0.5 and plain.max() > 1.5
    hard = omegas({"key": "omega", "low": 1.5, "fraction": 0.5})
    assert 0.6 < np.mean(hard >= 1.5) < 0.95  # half always, plus a quarter of the rest
    assert hard.min() < 1.5  # the rest still from the whole range
    assert np.all(omegas({"key": "omega", "low": 1.5, "fraction": 1.0}) >= 1.5)
    assert omegas({"key": "omega", "low": 1.5, "fraction": 1.0}, level=0.5).max() <= 1.0
    with pytest.raises(ValueError, match="oversample.key 'v' is not randomised"):
        SB3VecEnv(HoverPointEnv, 1, oversample={"key": "v", "low": 1.0, "fraction": 0.5},
                  randomize={"omega": [0.0, 2.0]})
    with pytest.raises(ValueError, match=r"oversample.fraction must be a number in \[0, 1\]"):
        load_train_config(None, oversample={"key": "omega", "low": 1.0, "fraction": 2})
    with pytest.raises(ValueError, match="oversample.key must be one of v, omega, r"):
        load_train_config(None, oversample={"key": "w", "low": 1.0, "fraction": 0.5})


def test_drills_cut_the_hard_episodes_short_as_truncations():
    """``oversample.seconds``: the hard episodes end after that many seconds as time-limit
    truncations (their last observation as the terminal one, no episode stats), the env
    starts a new episode in the same step, and the other episodes run their full length."""
    venv = SB3VecEnv(LandingEnv, 4, seed=2, privileged=True, features="v2i",
                     oversample={"key": "omega", "low": 1.2, "fraction": 0.5, "seconds": 0.1},
                     target="circle", randomize={"omega": [0.0, 2.0]}, noise="none",
                     max_episode_steps=25)
    obs = venv.reset()
    drills = plain = 0
    for _ in range(200):
        venv.step_async(np.zeros((4, 4), np.float32))
        was_drill, steps = venv._drill.copy(), venv.runner.steps.copy()
        nxt, _, done, infos = venv.step_wait()
        for i in np.flatnonzero(done):
            if infos[i].get("drill"):
                drills += 1
                assert was_drill[i] and steps[i] + 1 == 10  # 0.1 s at 100 Hz
                assert infos[i]["TimeLimit.truncated"] and "episode" not in infos[i]
                assert infos[i]["terminal_observation"].shape == obs.shape[1:]
                assert venv.runner.steps[i] == 0  # a new episode has started
                assert not np.array_equal(infos[i]["terminal_observation"], nxt[i])
                np.testing.assert_array_equal(nxt[i, 36:39], 0.0)  # its integral starts again
            elif "episode" in infos[i]:
                plain += 1
                assert not was_drill[i]
        obs = nxt
    assert drills > 5 and plain > 5
    # drills need the hard end drawn: none without oversampling's fraction
    venv = SB3VecEnv(LandingEnv, 2, seed=2, max_episode_steps=25, target="circle",
                     oversample={"key": "omega", "low": 1.2, "fraction": 0.0, "seconds": 0.1},
                     randomize={"omega": [0.0, 2.0]}, noise="none")
    venv.reset()
    for _ in range(60):
        venv.step_async(np.zeros((2, 4), np.float32))
        _, _, done, infos = venv.step_wait()
        assert not any(inf.get("drill") for inf in infos)
    with pytest.raises(ValueError, match=r"oversample.seconds must be a number in \[0.01"):
        load_train_config(None, oversample={"key": "omega", "low": 1.0, "fraction": 0.5,
                                            "seconds": 0})
    with pytest.raises(ValueError, match="optionally seconds"):
        load_train_config(None, oversample={"key": "omega", "low": 1.0, "fraction": 0.5,
                                            "length": 2})


def test_asymmetric_actor_ignores_the_privileged_part(tmp_path):
    from agents.sb3_policy import AsymmetricActorCriticPolicy
    from coni_gym.rl.sb3 import N_PRIVILEGED

    venv = SB3VecEnv(HoverPointEnv, 4, privileged=True, max_episode_steps=20)
    assert venv.observation_space.shape == (N_FEATURES + N_PRIVILEGED,)
    model = PPO(AsymmetricActorCriticPolicy, venv, n_steps=32, batch_size=64, n_epochs=1,
                seed=0, verbose=0, policy_kwargs={"n_actor": N_FEATURES})
    model.learn(128)
    x = venv.reset()[:1]
    y = x.copy()
    y[:, N_FEATURES:] = 3.0
    a1, _ = model.predict(x, deterministic=True)
    a2, _ = model.predict(y, deterministic=True)
    np.testing.assert_array_equal(a1, a2)
    import torch

    with torch.no_grad():
        v1 = model.policy.predict_values(torch.as_tensor(x))
        v2 = model.policy.predict_values(torch.as_tensor(y))
    assert not torch.allclose(v1, v2)  # the critic reads it
    model.save(tmp_path / "model.zip")
    (tmp_path / "coni_gym.json").write_text(
        f'{{"task": "hover", "obs": "adapter", "features": "v1", "actor_obs_dim": {N_FEATURES}}}')
    env = make_env("hover", max_episode_steps=30)
    agent = make_agent(str(tmp_path / "model.zip"), env)
    obs, info = env.reset(seed=0)
    assert agent.act(obs, info).shape == (4,)
    assert run_episode(env, agent, seed=1)["steps"] >= 1


def test_asymmetric_sac_actor_ignores_the_privileged_part(tmp_path):
    """SAC's asymmetric actor-critic: the actor reads the onboard features only (so the
    deployed policy needs no privileged input), both Q networks read all; a saved model loads
    through the project's loader with zeros for the privileged part."""
    import torch
    from stable_baselines3 import SAC

    from agents.sb3_policy import AsymmetricSACPolicy
    from coni_gym.rl.sb3 import N_PRIVILEGED

    venv = SB3VecEnv(HoverPointEnv, 4, privileged=True, max_episode_steps=20)
    model = SAC(AsymmetricSACPolicy, venv, learning_starts=16, batch_size=32, seed=0,
                verbose=0, policy_kwargs={"n_actor": N_FEATURES, "net_arch": [16, 16]})
    model.learn(64)
    assert model.actor.features_dim == N_FEATURES
    assert model.critic.features_extractor.features_dim == N_FEATURES + N_PRIVILEGED
    x = venv.reset()[:1]
    y = x.copy()
    y[:, N_FEATURES:] = 3.0
    np.testing.assert_array_equal(model.predict(x, deterministic=True)[0],
                                  model.predict(y, deterministic=True)[0])
    a = torch.zeros((1, 4))
    with torch.no_grad():
        q1 = model.critic(torch.as_tensor(x), a)[0]
        q2 = model.critic(torch.as_tensor(y), a)[0]
    assert not torch.allclose(q1, q2)  # the critics read it
    with pytest.raises(ValueError, match="share_features_extractor must be false"):
        SAC(AsymmetricSACPolicy, venv, policy_kwargs={"n_actor": N_FEATURES,
                                                      "share_features_extractor": True})
    model.save(tmp_path / "model.zip")
    (tmp_path / "coni_gym.json").write_text(json.dumps(
        {"task": "hover", "algo": "sac", "obs": "adapter", "features": "v1",
         "actor_obs_dim": N_FEATURES}))
    env = make_env("hover", max_episode_steps=30)
    agent = make_agent(str(tmp_path / "model.zip"), env)
    assert run_episode(env, agent, seed=1)["steps"] >= 1
    assert agent.fallbacks == 0


def test_shaping_curriculum_and_metadata(tmp_path):
    with pytest.raises(ValueError, match="shaping: unknown"):
        SB3VecEnv(HoverPointEnv, 2, shaping={"precisoin": 1.0})
    venv = SB3VecEnv(HoverPointEnv, 2, randomize={"r": [1.0, 3.0], "omega": [0.0, 2.0]})
    venv.set_curriculum(0.25)
    assert venv.task.r_range == (1.0, 1.5) and venv.runner._target_ranges["omega"] == (0.0, 0.5)
    venv.set_curriculum(1.0)
    assert venv.task.r_range == (1.0, 3.0)
    base = SB3VecEnv(HoverPointEnv, 2, noise="none")
    shaped = SB3VecEnv(HoverPointEnv, 2, noise="none", shaping={"precision": 2.0})
    base.reset(), shaped.reset()
    for v in (base, shaped):
        v.step_async(np.zeros((2, 4), np.float32))
    r0, r1 = base.step_wait()[1], shaped.step_wait()[1]
    assert np.all(r1 > r0 + 1.0)  # near the point: exp(-e/0.1) ~ 1, weight 2
    with pytest.raises(ValueError, match="needs algo ppo or sac, got 'td3'"):
        load_train_config(None, algo="td3", privileged=True)
    assert load_train_config(None, algo="sac", privileged=True).privileged
    with pytest.raises(ValueError, match="max_wall_minutes"):
        load_train_config(None, max_wall_minutes=0)


def test_curriculum_pace_steps_ignores_the_clock():
    """``pace: budget`` (the default) widens by the further of steps and wall time, so that a
    wall-time budget sees the whole curriculum; ``pace: steps`` by the steps only."""
    from coni_gym.rl.train import CurriculumConfig

    budget = CurriculumConfig(start=0.2, until=0.4)
    steps = CurriculumConfig(start=0.2, until=0.4, pace="steps")
    # 10 % of the steps done, 60 % of a 15-minute budget spent: a slow or loaded machine
    assert budget.progress(100, 1000, 540.0, 15.0) == 0.6
    assert steps.progress(100, 1000, 540.0, 15.0) == 0.1
    assert budget.progress(100, 1000, 540.0, None) == steps.progress(100, 1000, 1e9, 15.0)
    assert steps.level(steps.progress(100, 1000, 1e9, 15.0)) == pytest.approx(0.4)
    with pytest.raises(ValueError, match="curriculum.pace"):
        load_train_config(None, curriculum={"until": 0.4, "pace": "wall"})


def test_training_with_pace_steps_is_reproducible(tmp_path, monkeypatch):
    """Same seed and config, same policy to the bit (and the same learning curve), whatever the
    machine's speed: the curriculum's pace is the steps, not the clock. The second run's clock
    jumps by 5 of its 10 budget minutes early on (a machine loaded for a while): under
    ``pace: budget`` its curriculum would then be wide open at 10,000 steps."""
    import time

    import torch
    from stable_baselines3 import PPO

    kw = dict(algo="ppo", task="hover", timesteps=20_480, num_envs=8, seed=3,
              max_wall_minutes=10.0,
              env={"randomize": {"v": [0.0, 2.0], "omega": [0.0, 2.0]}},
              curriculum={"start": 0.2, "until": 0.5, "keys": ["v", "omega"], "pace": "steps"},
              algo_kwargs={"n_steps": 128, "batch_size": 512, "n_epochs": 1},
              eval={"every_steps": 10_240, "configs": [[1.0, 1.0, 0.5]], "max_episode_steps": 30})
    runs = [train(load_train_config(None, **kw), tmp_path / "a", progress=False)]
    real, calls = time.perf_counter, [0]

    def loaded_clock() -> float:
        calls[0] += 1
        return real() + (300.0 if calls[0] > 20 else 0.0)

    monkeypatch.setattr(time, "perf_counter", loaded_clock)
    runs.append(train(load_train_config(None, **kw), tmp_path / "b", progress=False))
    monkeypatch.undo()
    assert json.loads((tmp_path / "b" / "summary.json").read_text())["wall_time_s"] > 300
    curves = [json.loads((tmp_path / name / "curve.json").read_text()) for name in ("a", "b")]
    drop = lambda c: [{k: v for k, v in e.items() if "wall" not in k} for e in c]  # noqa: E731
    assert drop(curves[0]) == drop(curves[1]) and len(curves[0]) >= 2
    # widened at 10,000 steps (every 10k) by the steps' fraction, 10,000 / 20,480, alone
    assert curves[0][0]["curriculum"] == pytest.approx(0.2 + 0.8 * (10_000 / 20_480) / 0.5)
    pa, pb = (PPO.load(tmp_path / name / "model.zip", device="cpu").policy.state_dict()
              for name in ("a", "b"))
    assert all(torch.equal(pa[k], pb[k]) for k in pa)
    assert runs[0]["timesteps"] == runs[1]["timesteps"]


def test_a_run_that_never_widens_fully_says_why_it_has_no_best_checkpoint(tmp_path, capsys):
    """Only checkpoints at the full ranges compete for best_model.zip: a ``pace: steps`` run
    stopped before ``until`` of its steps has none, and says so."""
    cfg = load_train_config(None, algo="ppo", task="hover", timesteps=1024, num_envs=4,
                            env={"randomize": {"v": [0.0, 2.0]}},
                            curriculum={"start": 0.2, "until": 1.0, "keys": ["v"],
                                        "pace": "steps"},
                            algo_kwargs={"n_steps": 128, "batch_size": 256, "n_epochs": 1},
                            eval={"every_steps": 512, "configs": [[1.0, 1.0, 0.5]],
                                  "max_episode_steps": 20})
    summary = train(cfg, tmp_path / "run", progress=False)
    assert (tmp_path / "run" / "model.zip").exists()
    assert not (tmp_path / "run" / "best_model.zip").exists()
    assert summary["final"]["curriculum"] == pytest.approx(0.2) and summary["best"] is None
    assert json.loads((tmp_path / "run" / "summary.json").read_text())["best"] is None
    assert "no best_model.zip" in capsys.readouterr().err


def test_landing_plans_are_cached_by_rounded_range():
    from coni_gym.envs import LandingEnv

    venv = SB3VecEnv(LandingEnv, 3, randomize={"r": [3.0, 5.0]}, noise="none")
    venv.reset()
    task = venv.task
    for b in range(3):
        start = task.reference_at(np.array([b]), np.zeros(1))[0, 0]
        assert abs(-start / 0.05 - round(-start / 0.05)) < 1e-6  # on the 5 cm grid
        assert 3.0 - 0.025 <= -start <= 5.0 + 0.025
    # the drone starts on its (rounded) plan
    np.testing.assert_allclose(venv.runner.rel[:, 0:3], venv.runner.ref[:, 0:3], atol=1e-9)


def test_resume_continues_steps_curve_and_clock(tmp_path):
    kw = dict(algo="ppo", task="hover", num_envs=4,
              algo_kwargs={"n_steps": 128, "batch_size": 256, "n_epochs": 1},
              eval={"every_steps": 1024, "configs": [[1.0, 1.0, 0.5]], "max_episode_steps": 30})
    first = train(load_train_config(None, timesteps=1024, **kw), tmp_path / "a", progress=False)
    second = train(load_train_config(None, timesteps=1024, resume=str(tmp_path / "a"), **kw),
                   tmp_path / "b", progress=False)
    assert second["timesteps"] >= first["best"]["timesteps"] + 1024
    curve = json.loads((tmp_path / "b" / "curve.json").read_text())
    assert curve[0]["timesteps"] == first["best"]["timesteps"]  # the part resumed from
    assert curve[-1]["wall_s"] > curve[0]["wall_s"]
    assert load_train_config(tmp_path / "b" / "config.yaml").resume == str(tmp_path / "a")


def test_shipped_policy_idles_on_touchdown_and_rejects_unknown_options():
    """Like CoNi-MPC and the cascaded controller, an SB3 policy idles its motors once the
    landing gear's contact switch (info["touchdown"]) closes, unless told not to; an option it
    does not take is an error that names it, not silently ignored."""
    import gymnasium as gym
    import pytest

    from agents import make_agent

    env = gym.make("coni_gym/Landing-v0")
    obs, info = env.reset(seed=0)
    agent = make_agent("ppo", env)
    idle = agent.act(obs, {**info, "touchdown": True})
    assert idle.tolist() == [-1.0, 0.0, 0.0, 0.0]
    flying = make_agent("ppo", env, idle_on_touchdown=False).act(obs, {**info, "touchdown": True})
    assert flying.tolist() != idle.tolist()
    with pytest.raises(ValueError, match="unknown option.*gain"):
        make_agent("ppo", env, gain=2.0)


@pytest.mark.parametrize("idle", [True, False])
def test_training_env_idles_on_touchdown(idle):
    """In training, as in evaluation, the motors idle once the skids touch down: a policy that
    keeps pushing up after touchdown still ends ``landed``; without the idle it lifts off."""
    from coni_gym.envs.landing import LandingEnv
    from coni_gym.rl.sb3 import SB3VecEnv

    venv = SB3VecEnv(LandingEnv, 2, r=0.0, z0=0.06, noise="none", target="stationary",
                     idle_on_touchdown=idle)
    venv.reset()
    reasons = set()
    for _ in range(400):
        # down until touchdown (-1 thrust around hover), then full thrust up
        up = venv._touched[:, None] if idle else np.asarray(
            venv.runner.task.touchdown, bool)[:, None]
        act = np.where(up, [[1.0, 0.0, 0.0, 0.0]], [[-1.0, 0.0, 0.0, 0.0]]).astype(np.float32)
        _, _, done, infos = venv.step(act)
        for i in np.flatnonzero(done):
            reasons.add(infos[i]["termination_reason"])
        if done.all():
            break
    assert reasons == ({"landed"} if idle else reasons - {"landed"}) and reasons


def test_training_aids_train_but_the_evaluation_runs_the_tasks_rule(tmp_path):
    """``env.rim_contact: penalty`` reaches the training env (a rim contact does not end its
    episodes) while the in-run evaluation builds the task as it is scored (a contact ends it)."""
    from coni_gym.rl.train import _env_cls, _vec_env_kwargs, evaluation_env_kwargs

    path = tmp_path / "rings.yaml"
    path.write_text("algo: ppo\ntask: rings\nnum_envs: 2\n"
                    "env: {noise: none, rim_contact: penalty, reward_weights: {alive: 0.2}}\n")
    cfg = load_train_config(path)
    venv = SB3VecEnv(_env_cls(cfg.task), cfg.num_envs, seed=0, **_vec_env_kwargs(cfg))
    assert not venv.venv.runner.task.rim_contact_ends
    kw = evaluation_env_kwargs(cfg)
    assert "rim_contact" not in kw and kw["reward_weights"] == {"alive": 0.2}
    assert make_env("rings", **kw).unwrapped.runner.task.rim_contact_ends
