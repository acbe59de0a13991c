"""The cascaded baseline closes the loop on HoverPoint (reads the observation only)."""

import numpy as np
import pytest

import coni_gym
from agents import Agent, Cascaded
from coni_gym.evaluation import make_env, run_episode


def test_interface():
    env = make_env("hover")
    agent = Cascaded.for_env(env)
    assert isinstance(agent, Agent)
    obs, info = env.reset(seed=0)
    a = agent.act(obs, info)
    assert a.shape == (4,) and np.all(np.abs(a) <= 1)


def test_no_world_truth_needed():
    env = make_env("hover")
    agent = Cascaded.for_env(env)
    obs, info = env.reset(seed=0)
    blind = {k: v for k, v in info.items() if k != "world"}
    np.testing.assert_array_equal(agent.act(obs, blind), agent.act(obs, info))


@pytest.mark.slow
def test_issue_configuration_never_fails():
    res = coni_gym.evaluate(task="hover", agent="cascaded", target="circle", r=1.0, v=1.0,
                            omega=0.31, episodes=3, seed=0)
    assert res["failure_rate"] == 0.0 and res["success_rate"] == 1.0
    assert res["mean_tracking_error_true"] < 0.10
    assert len(res["episodes"]) == 3 and res["version"] == coni_gym.__version__
    assert res["config"]["target_kwargs"] == {"v": 1.0, "omega": 0.31}


@pytest.mark.slow
def test_feedforward_matters_on_a_fast_turning_target():
    env = make_env("hover", target_kwargs={"v": 1.5, "omega": 1.0}, noise="none")
    with_ff = run_episode(env, Cascaded.for_env(env), seed=0)
    without = run_episode(env, Cascaded.for_env(env, feedforward=False), seed=0)
    assert with_ff["mean_tracking_error_true"] < 0.5 * without["mean_tracking_error_true"]


@pytest.mark.slow
def test_realistic_profile_deck_target():
    res = coni_gym.evaluate(task="hover", agent="cascaded", target="deck",
                            sim_profile="realistic", episodes=1, seed=1)
    assert res["failure_rate"] == 0.0
