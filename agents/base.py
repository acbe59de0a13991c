"""The interface every agent shares: ``reset(seed=None)`` and ``act(obs, info) -> action``."""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from coni_gym.envs.core import OBS_FIELDS


@runtime_checkable
class Agent(Protocol):
    """An agent maps the env's observation (and info) to the env's normalised action."""

    def reset(self, seed: int | None = None) -> None: ...

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray: ...


def obs_field(obs: np.ndarray, name: str) -> np.ndarray:
    """A named field of an observation (see :data:`coni_gym.envs.core.OBS_FIELDS`)."""
    lo, hi = OBS_FIELDS[name]
    return np.asarray(obs[..., lo:hi], dtype=float)
