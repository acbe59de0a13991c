"""Tasks: the reference in the target frame N, initial point, success. One class per task."""

from coni_gym.tasks.base import Task
from coni_gym.tasks.hover import HoverTask

__all__ = ["Task", "HoverTask"]
