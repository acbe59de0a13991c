"""Gymnasium environments: thin shells composing the truth simulator, sensors and a task."""

from coni_gym.envs.base import ConiEnv
from coni_gym.envs.core import OBS_DIM, OBS_FIELDS, ActionLimits, SimCore
from coni_gym.envs.hover import HoverPointEnv

__all__ = ["ConiEnv", "HoverPointEnv", "SimCore", "ActionLimits", "OBS_FIELDS", "OBS_DIM"]
