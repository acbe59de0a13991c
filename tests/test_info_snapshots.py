"""The info's arrays are recycled only when no one holds them (coni_gym.envs.runner.InfoSnapshots):
what a caller keeps never changes, and a loop that drops its infos reuses the same arrays."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import coni_gym  # noqa: F401  (registers the ids)
from coni_gym.envs.runner import INFO_SNAPSHOTS

_ARRAYS = (("rel_state",), ("rel_state_est",), ("imu", "acc"), ("ref",), ("command",),
           ("world", "drone", "pos"), ("world", "target", "beta"))


def _get(info, path):
    for k in path:
        info = info[k]
    return info


def _steps(env, n, rng):
    out = []
    for _ in range(n):
        *_, info = env.step(rng.uniform(-0.3, 0.3, 4).astype(np.float32))
        out.append(info)
    return out


def _env():
    env = gym.make("coni_gym/HoverPoint-v0", noise="paper")
    env.reset(seed=0)
    return env


@pytest.mark.parametrize("path", _ARRAYS)
def test_a_kept_array_never_changes(path):
    env, rng = _env(), np.random.default_rng(0)
    kept = _get(_steps(env, 1, rng)[0], path)
    value = kept.copy()
    for _ in range(3 * INFO_SNAPSHOTS):
        _steps(env, 1, rng)  # each info dropped at once
    np.testing.assert_array_equal(kept, value)


def test_kept_infos_and_views_of_them_never_change():
    env, rng = _env(), np.random.default_rng(1)
    infos = _steps(env, 2 * INFO_SNAPSHOTS, rng)  # all kept: every one its own arrays
    copies = [{p: _get(i, p).copy() for p in _ARRAYS} for i in infos]
    derived = _get(_steps(env, 1, rng)[0], ("rel_state",))[:3]  # a view of a view, its info gone
    derived_value = derived.copy()
    _steps(env, 3 * INFO_SNAPSHOTS, rng)
    for info, c in zip(infos, copies, strict=True):
        for p in _ARRAYS:
            np.testing.assert_array_equal(_get(info, p), c[p])
    np.testing.assert_array_equal(derived, derived_value)
    ids = {id(_get(i, ("rel_state",))) for i in infos}
    assert len(ids) == len(infos)


def test_a_loop_that_drops_its_infos_reuses_the_arrays():
    env, rng = _env(), np.random.default_rng(2)
    seen = set()
    for _ in range(20):
        info = _steps(env, 1, rng)[0]  # the last info held while the next step runs
        seen.add(id(info["rel_state"]))
        # the values are this step's (the truth row the env holds now)
        np.testing.assert_array_equal(info["rel_state"], env.unwrapped.runner.rel[0])
    assert len(seen) <= 2


def test_vector_info_arrays_are_recycled_the_same_way():
    env = gym.make_vec("coni_gym/HoverPoint-v0", num_envs=3, vectorization_mode="vector_entry_point",
                       noise="paper")
    env.reset(seed=0)
    act = np.zeros((3, 4), dtype=np.float32)
    kept = env.step(act)[4]["world"]["drone"]["pos"]
    value = kept.copy()
    seen = set()
    for _ in range(10):
        info = env.step(act)[4]
        seen.add(id(info["world"]["drone"]["pos"]))
    np.testing.assert_array_equal(kept, value)
    assert len(seen) <= 2
    np.testing.assert_array_equal(info["world"]["drone"]["pos"], env.unwrapped.runner.drone[:, 0:3])
