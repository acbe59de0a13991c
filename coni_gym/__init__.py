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

ENV_IDS = {"hover": "coni_gym/HoverPoint-v0", "landing": "coni_gym/Landing-v0",
           "orbit": "coni_gym/Orbit-v0", "rings": "coni_gym/RingCrossing-v0"}
# registered episode lengths (steps of 10 ms) for the default parameters: 15 s; the plan plus
# 2 s for landing (r = 4) and rings; two laps of the orbit (tests check them against the tasks)
MAX_EPISODE_STEPS = {"hover": 1500, "landing": 1240, "orbit": 1600, "rings": 1386}
_ENTRY = {"hover": "hover:HoverPointEnv", "landing": "landing:LandingEnv",
          "orbit": "orbit:OrbitEnv", "rings": "rings:RingCrossingEnv"}

for _task, _id in ENV_IDS.items():
    if _id not in gym.registry:
        gym.register(id=_id, entry_point=f"coni_gym.envs.{_ENTRY[_task]}",
                     vector_entry_point=f"coni_gym.envs.vector:make_{_task}_vec",
                     max_episode_steps=MAX_EPISODE_STEPS[_task])


def evaluate(*args, **kwargs):  # noqa: ANN002, ANN003 - documented in coni_gym.evaluation
    """Run episodes and return the paper's metrics; see :func:`coni_gym.evaluation.evaluate`."""
    from coni_gym.evaluation import evaluate as _evaluate

    return _evaluate(*args, **kwargs)


__all__ = ["ENV_IDS", "MAX_EPISODE_STEPS", "evaluate", "__version__"]
