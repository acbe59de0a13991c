"""coni-gym: a quadrotor controlled in the non-inertial frame of a moving ground vehicle.

``import coni_gym`` registers the Gymnasium ids (``coni_gym/HoverPoint-v0``, ...).
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

import gymnasium as gym

try:
    __version__ = version("coni-gym")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

ENV_IDS = {"hover": "coni_gym/HoverPoint-v0"}

if "coni_gym/HoverPoint-v0" not in gym.registry:
    gym.register(
        id="coni_gym/HoverPoint-v0",
        entry_point="coni_gym.envs.hover:HoverPointEnv",
        max_episode_steps=1500,
    )


def evaluate(*args, **kwargs):  # noqa: ANN002, ANN003 - documented in coni_gym.evaluation
    """Run episodes and return the paper's metrics; see :func:`coni_gym.evaluation.evaluate`."""
    from coni_gym.evaluation import evaluate as _evaluate

    return _evaluate(*args, **kwargs)


__all__ = ["ENV_IDS", "evaluate", "__version__"]
