"""Agents: controllers and policy loaders sharing ``reset(seed=None)`` / ``act(obs, info)``."""

from agents.base import Agent, obs_field
from agents.cascaded import Cascaded, CascadedConfig
from agents.coni_mpc import ConiMPC

AGENT_NAMES = ("cascaded", "coni-mpc")


def make_agent(name: str, env, **overrides):  # noqa: ANN001, ANN201
    """Build an agent by name for ``env``."""
    if name == "cascaded":
        return Cascaded.for_env(env, **overrides)
    if name == "coni-mpc":
        return ConiMPC.for_env(env, **overrides)
    raise ValueError(f"unknown agent {name!r}; valid: {', '.join(AGENT_NAMES)}")


__all__ = ["Agent", "Cascaded", "CascadedConfig", "ConiMPC", "make_agent", "obs_field",
           "AGENT_NAMES"]
