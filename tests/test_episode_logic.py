"""One episode logic: the single env and the vector env agree on success, termination reasons
and episode metrics for the same seed and actions, for every task (they share one runner)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import coni_gym
from agents.cascaded import Cascaded
from agents.coni_mpc import ConiMPC

TASKS = ("hover", "landing", "orbit", "rings")


def _single_run(task, seed, steps, **kw):
    """A cascaded flight (with a wobble) in the single env; its actions and its infos."""
    env = gym.make(coni_gym.ENV_IDS[task], noise="none", **kw)
    obs, info = env.reset(seed=seed)
    # the cascaded PD clips a rim on the ring course (0.15 m mean error); CoNi-MPC passes all
    agent = ConiMPC.for_env(env) if task == "rings" else Cascaded.for_env(env)
    agent.reset()
    actions, infos = [], []
    for k in range(steps):
        # a wobble in flight (none on the ring course, nor once landed)
        calm = task == "rings" or info.get("touchdown", False)
        wobble = 0.0 if calm else 0.05 * np.sin(0.1 * k + np.arange(4))
        a = agent.act(obs, info) + wobble
        obs, _, term, trunc, info = env.step(a)
        actions.append(a)
        infos.append(info)
        if term or trunc:
            break
    return np.array(actions), infos


def _vector_replay(task, seed, actions, **kw):
    vec = gym.make_vec(coni_gym.ENV_IDS[task], num_envs=2, vectorization_mode="vector_entry_point",
                       noise="none", **kw)
    vec.reset(seed=seed)  # env 0 gets the seed, env 1 seed + 1
    infos = []
    for a in actions:
        _, _, term, trunc, info = vec.step(np.stack([a, np.zeros(4)]))
        infos.append(info)
        if term[0] or trunc[0]:
            break
    return infos


def _compare(single, vector):
    assert len(single) == len(vector)
    for s, v in zip(single, vector, strict=True):
        assert s["is_success"] == bool(v["is_success"][0])
        assert s["termination_reason"] == v["termination_reason"][0]
        np.testing.assert_array_equal(s["rel_state"], v["rel_state"][0])
    s, v = single[-1], vector[-1]
    assert v["_episode_metrics"][0]
    for key, val in s["episode_metrics"].items():
        got = v["episode_metrics"][key][0]
        if val is None:
            assert np.isnan(got), key
        elif isinstance(val, float):
            assert got == pytest.approx(val, rel=1e-12, abs=1e-12), key
        else:
            assert got == val, key


@pytest.mark.parametrize("task", TASKS)
def test_single_and_vector_agree_per_task(task):
    kw = {"max_episode_steps": 400} if task in ("hover", "orbit") else {}
    actions, single = _single_run(task, 3, 2000, **kw)
    vector = _vector_replay(task, 3, actions, **kw)
    _compare(single, vector)
    m = single[-1]["episode_metrics"]
    if task == "landing":
        assert m["touchdown"] and m["success"] and single[-1]["termination_reason"] == "landed"
        assert 0.0 < m["touchdown_speed"] <= 0.5
    if task == "rings":
        assert m["rings_passed"] == 4 and m["success"]


def test_a_touchdown_too_fast_fails_in_both():
    """Idle motors 8 cm over the pad: the drone drops onto it at about 1.1 m/s; a touchdown,
    but no success, and no bonus."""
    kw = {"r": 0.0, "z0": 0.12}
    idle = np.array([-1.0, 0.0, 0.0, 0.0])
    env = gym.make("coni_gym/Landing-v0", noise="none", target="stationary", **kw)
    env.reset(seed=0)
    single = []
    while True:
        _, reward, term, trunc, info = env.step(idle)
        single.append(info)
        if term or trunc:
            break
    m = info["episode_metrics"]
    assert info["termination_reason"] == "landed" and m["touchdown"] and m["settled"]
    assert m["touchdown_speed"] > 0.5 and not m["success"] and not info["is_success"]
    assert info["reward_task"] == 0.0
    vector = _vector_replay("landing", 0, [idle] * len(single), target="stationary", **kw)
    _compare(single, vector)


def test_vector_env_task_metrics_and_info_keys():
    """The vector env's info has the single env's keys, and its episode metrics the task's."""
    single = gym.make("coni_gym/RingCrossing-v0")
    _, s_info = single.reset(seed=0)
    vec = gym.make_vec("coni_gym/RingCrossing-v0", num_envs=3,
                       vectorization_mode="vector_entry_point", max_episode_steps=5)
    _, v_info = vec.reset(seed=0)
    assert set(s_info) - {"episode_metrics"} <= set(v_info)  # that one when episodes end
    hover = np.tile(vec.unwrapped.runner.hover_action, (3, 1))
    for _ in range(5):
        _, _, _, trunc, v_info = vec.step(hover)
    assert trunc.all() and v_info["_episode_metrics"].all()
    em = v_info["episode_metrics"]
    assert list(em["rings_passed"]) == [0, 0, 0] and list(em["steps"]) == [5, 5, 5]
    assert not em["success"].any()


@pytest.mark.parametrize("task", TASKS)
def test_batched_episode_metrics_are_the_per_env_ones(task):
    """The vector env reports its ended episodes' metrics from one batched call: the same
    values, key for key, as the per-env (single-env) form of the same definition."""
    vec = gym.make_vec(coni_gym.ENV_IDS[task], num_envs=6, vectorization_mode="vector_entry_point",
                       noise="paper", max_episode_steps=60)
    vec.reset(seed=5)
    runner = vec.unwrapped.runner
    rng = np.random.default_rng(0)
    for _ in range(30):  # random actions: some episodes crash, none is truncated yet
        vec.step(rng.uniform(-1, 1, (6, 4)))
    rows = np.arange(6)
    batch = runner.episode_metrics_rows(rows)
    for b in rows:
        one = runner.episode_metrics(int(b))
        assert list(one) == list(batch), "the same keys in the same order"
        for key, val in one.items():
            got = batch[key][b]
            if val is None:
                assert np.isnan(got), key
            else:
                assert got == val and type(val)(got) == val, key
