"""The native vector env: same physics as the single env, seeding, autoreset, noise statistics."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import coni_gym  # noqa: F401
from coni_gym.envs.vector import ConiVectorEnv

ID = "coni_gym/HoverPoint-v0"


def _make_vec(n, **kw):
    return gym.make_vec(ID, num_envs=n, vectorization_mode="vector_entry_point", **kw)


def test_make_vec_builds_the_native_env():
    for env_id in ("coni_gym/HoverPoint-v0", "coni_gym/Landing-v0", "coni_gym/Orbit-v0",
                   "coni_gym/RingCrossing-v0"):
        env = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point")
        assert isinstance(env, ConiVectorEnv)
        obs, info = env.reset(seed=0)
        assert obs.shape == (3, 26) and obs.dtype == np.float32
        obs, rew, te, tr, info = env.step(np.zeros((3, 4), np.float32))
        assert rew.shape == (3,) and te.shape == (3,) and info["tracking_error"].shape == (3,)


@pytest.mark.parametrize("kwargs", [
    {"target": "random", "randomize": {"r": [0.5, 1.5]}},
    {"target": "deck", "sim_profile": "realistic"},
])
def test_env_i_reproduces_the_single_env_seeded_s_plus_i(kwargs):
    n, seed, steps = 4, 11, 150
    vec = _make_vec(n, noise="none", **kwargs)
    obs_v, _ = vec.reset(seed=seed)
    singles = [gym.make(ID, noise="none", **kwargs) for _ in range(n)]
    obs_s = [e.reset(seed=seed + i)[0] for i, e in enumerate(singles)]
    np.testing.assert_array_equal(obs_v, np.array(obs_s))
    rng = np.random.default_rng(0)
    for _ in range(steps):
        hover = vec.core.hover_action
        a = (hover + 0.02 * rng.standard_normal((n, 4))).astype(np.float32)
        obs_v, rew_v, te_v, _, _ = vec.step(a)
        for i, e in enumerate(singles):
            o, r, te, _, _ = e.step(a[i])
            np.testing.assert_array_equal(obs_v[i], o)
            assert rew_v[i] == np.float32(r) and te_v[i] == te


def test_noise_statistics_match_the_single_env():
    sig = {"pos": 0.05, "vel": 0.02, "att": 0.03, "acc": 0.04, "gyro": 0.01}
    vec = _make_vec(64, noise=sig, target="stationary")
    vec.reset(seed=0)
    errs = []
    for _ in range(60):
        vec.step(np.tile(vec.core.hover_action, (64, 1)).astype(np.float32))
        errs.append(np.concatenate([vec.core.est[:, 0:6] - vec.core.rel[:, 0:6],
                                    vec.core.imu_raw - vec.core.world.imu_exact], axis=1))
    std = np.concatenate(errs).std(axis=0)
    expected = np.repeat([sig["pos"], sig["vel"], sig["acc"], sig["gyro"]], 3)
    np.testing.assert_allclose(std, expected, rtol=0.05)


def _crash_actions(n):
    return np.tile([-1.0, 0, 0, 0], (n, 1)).astype(np.float32)  # T = 2 m/s^2: falls


def test_next_step_autoreset():
    vec = _make_vec(2, noise="none", target="stationary")
    vec.reset(seed=0)
    for _k in range(400):
        obs, rew, te, tr, info = vec.step(_crash_actions(2))
        if te.any():
            break
    assert te.all() and info["_episode_metrics"].all()
    assert info["episode_metrics"]["failed"].all() and not info["is_success"].any()
    first = obs.copy()
    obs, rew, te, tr, info = vec.step(_crash_actions(2))  # the reset step: action ignored
    assert not te.any() and np.all(rew == 0)
    assert not np.array_equal(obs, first)
    np.testing.assert_allclose(obs[:, 0:3], [[-1.0, 0, 2.0]] * 2, atol=1e-9)
    assert np.all(vec.core.steps == 0)


def test_same_step_autoreset_and_final_obs():
    vec = _make_vec(2, noise="none", target="stationary", autoreset_mode=AutoresetMode.SAME_STEP)
    vec.reset(seed=0)
    for _ in range(400):
        obs, rew, te, tr, info = vec.step(_crash_actions(2))
        if te.any():
            break
    assert te.all() and info["_final_obs"].all()
    assert info["final_obs"][0, 2] < 0.5  # on the ground
    np.testing.assert_allclose(obs[:, 0:3], [[-1.0, 0, 2.0]] * 2, atol=1e-9)


def test_truncation_inside_and_partial_reset():
    vec = _make_vec(3, noise="none", max_episode_steps=5)
    vec.reset(seed=0)
    hover = np.tile(vec.core.hover_action, (3, 1)).astype(np.float32)
    for _k in range(5):
        _, _, te, tr, info = vec.step(hover)
    assert tr.all() and not te.any() and info["episode_metrics"]["success"].all()
    vec.reset(seed=1)
    for _ in range(3):
        vec.step(hover)
    vec.reset(options={"reset_mask": np.array([True, False, False])})
    assert list(vec.core.steps) == [0, 3, 3]


def test_per_env_targets_and_bad_input():
    vec = ConiVectorEnv(coni_gym.envs.HoverPointEnv, num_envs=2, target=["circle", "stationary"])
    vec.reset(seed=0)
    assert vec.core.target_profiles[1].name == "stationary"
    with pytest.raises(ValueError, match="one profile per env"):
        ConiVectorEnv(coni_gym.envs.HoverPointEnv, num_envs=3, target=["circle"])
    with pytest.raises(ValueError, match=r"shape \(2, 4\)"):
        vec.step(np.zeros((3, 4)))
    with pytest.raises(ValueError, match=r"env\(s\) \[1\]"):
        vec.step(np.array([[0, 0, 0, 0], [np.nan, 0, 0, 0]]))
    with pytest.raises(TypeError, match="unknown keyword"):
        ConiVectorEnv(coni_gym.envs.HoverPointEnv, num_envs=2, radius=3.0)


def test_parallel_build_gives_the_same_rows():
    # 512 envs use the parallel kernels: each row must match the serial single env
    vec = _make_vec(512, noise="none", target="deck")
    obs_v, _ = vec.reset(seed=3)
    single = gym.make(ID, noise="none", target="deck")
    single.reset(seed=3 + 300)
    a = np.tile(vec.core.hover_action, (512, 1)).astype(np.float32)
    for _ in range(50):
        obs_v, *_ = vec.step(a)
        o, *_ = single.step(a[300])
    np.testing.assert_array_equal(obs_v[300], o)


_NOISE_SCRIPT = """
import sys
import numpy as np
import gymnasium as gym
import coni_gym  # noqa: F401
vec = gym.make_vec("coni_gym/HoverPoint-v0", num_envs=600, vectorization_mode="vector_entry_point",
                   noise="paper")
vec.reset(seed=5)
a = np.tile(vec.core.hover_action, (600, 1)).astype(np.float32)
for _ in range(20):
    obs, *_ = vec.step(a)
np.save(sys.argv[1], obs)
"""


@pytest.mark.slow
def test_large_batch_noise_does_not_depend_on_the_thread_count(tmp_path):
    # a large batch draws its normals from per-row streams on several threads: the same seed must give
    # the same numbers with one numba thread as with all of them
    import os
    import subprocess
    import sys

    script = tmp_path / "noise.py"
    script.write_text(_NOISE_SCRIPT)
    outs = []
    for threads in ("1", str(max(2, os.cpu_count() or 2))):
        out = tmp_path / f"obs{threads}.npy"
        env = dict(os.environ, NUMBA_NUM_THREADS=threads)
        p = subprocess.run([sys.executable, str(script), str(out)], env=env,
                           capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr[-2000:]
        outs.append(np.load(out))
    np.testing.assert_array_equal(outs[0], outs[1])
    # and the rows' noise differs (each row its own draws), so the check is not vacuous
    assert np.abs(outs[0][0] - outs[0][1]).max() > 0


def test_fused_world_step_equals_the_separate_kernels():
    # World.step's one-pass kernel (drone, target, truth per row) against the three kernels it
    # fuses, run on a copy of the same state: the same numbers (to rounding: the compiler may
    # order a sum differently in the fused loop)
    from coni_gym.sensors import relative_truth
    from coni_gym.sim.quadrotor import integrate_drones
    from coni_gym.targets import step_targets

    vec = _make_vec(8, noise="paper", target="deck", sim_profile="realistic")
    vec.reset(seed=2)
    rng = np.random.default_rng(0)
    for _ in range(30):
        vec.step(rng.uniform(-0.3, 0.3, (8, 4)).astype(np.float32))
    w = vec.core.world
    cmd = vec.core.cmd.copy()
    act = np.ones(8, np.bool_)
    act[3] = False
    copies = {k: getattr(w, k).copy() for k in ("drone", "target_state", "t", "steps",
                                                "target_xy", "rel", "imu_exact")}
    before = w.drone.copy()
    w.step(cmd, act)
    c = copies
    integrate_drones(c["drone"], cmd, w.drone_params, w.g, w.dt, w.n_substeps, act,
                     c["target_state"], w._contact)
    step_targets(w.target_params, c["t"], c["steps"], w.dt, c["target_xy"], c["target_state"],
                 act)
    rel, imu = c["rel"], c["imu_exact"]
    rows = np.flatnonzero(act)
    r2, i2 = np.empty((rows.size, 10)), np.empty((rows.size, 6))
    relative_truth(c["drone"][rows], c["target_state"][rows], w.g, r2, i2)
    rel[rows], imu[rows] = r2, i2
    for k, v in c.items():
        np.testing.assert_allclose(getattr(w, k), v, rtol=1e-13, atol=1e-14, err_msg=k)
    assert not np.array_equal(w.drone, before)  # the drones moved


def test_large_batch_with_one_noise_generator_per_row():
    # the sweeps' stand-in generator (one generator per row) on a batch large enough for the
    # parallel kernels: each row still equals the same episode run alone
    from coni_gym.experiments.batch import PerEnvNoise

    n = 600
    vec = _make_vec(n, noise="paper", target="deck")
    runner = vec.core
    gens = [np.random.default_rng(1000 + b) for b in range(n)]
    noise = PerEnvNoise(gens)
    runner.reset(np.arange(n), gens, noise)
    single = gym.make(ID, noise="paper", target="deck").unwrapped.runner
    g7 = np.random.default_rng(1000 + 7)
    single.reset(np.zeros(1, np.int64), [g7], g7)
    a = np.tile(runner.hover_action, (n, 1))
    for _ in range(20):
        runner.step(a, noise)
        single.step(a[:1], g7)
    np.testing.assert_allclose(runner.obs[7], single.obs[0], rtol=1e-6, atol=1e-7)
    assert not np.allclose(runner.obs[7], runner.obs[8])
