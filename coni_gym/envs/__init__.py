"""Gymnasium environments: thin shells composing the truth simulator, sensors and a task."""

from coni_gym.envs.base import ConiEnv
from coni_gym.envs.core import OBS_DIM, OBS_FIELDS, ActionLimits, SimCore
from coni_gym.envs.hover import HoverPointEnv
from coni_gym.envs.landing import LandingEnv
from coni_gym.envs.orbit import OrbitEnv
from coni_gym.envs.rings import RingCrossingEnv

__all__ = ["ConiEnv", "HoverPointEnv", "LandingEnv", "OrbitEnv", "RingCrossingEnv", "SimCore",
           "ActionLimits", "OBS_FIELDS", "OBS_DIM"]
