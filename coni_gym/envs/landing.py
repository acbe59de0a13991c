"""Landing-v0: the paper's fixed-plan scheme, landing on the moving target."""

from __future__ import annotations

from typing import Any

import numpy as np

from coni_gym.envs.base import ConiEnv
from coni_gym.envs.core import parse_randomize
from coni_gym.tasks.landing import LandingTask


class LandingEnv(ConiEnv):
    """Land on the pad (the N origin, top of the target) along one pre-computed minimum-jerk plan
    from ``(-r, 0, z0)`` (default r = 4 m, z0 = 2 m; r in [3, 5] is the paper's study).

    Observation and action: as ``HoverPointEnv`` (26 floats; the reference fields follow the
    plan). The plan passes over the pad at 0.5 m and ends with the skids on it moving down at
    ``touchdown_speed`` (0.2 m/s), so touchdown happens at a definite time.

    Success: touchdown on the pad, skids within its 0.40 m x 0.40 m footprint, relative vertical
    speed <= 0.5 m/s, tilt <= 15 deg. Touching the target anywhere else, or the ground, is a crash.
    Reward: HoverPoint's terms plus ``+10`` for a good touchdown (``reward_task``); a bad one
    costs the crash penalty. Episode: the plan's duration plus 2 s at most (12.4 s for r = 4).
    ``episode_metrics`` adds ``touchdown``, ``touchdown_speed`` (m/s), ``touchdown_offset`` (m,
    horizontal distance from the pad centre) and ``touchdown_tilt_deg``.
    """

    def __init__(self, r: float = 4.0, z0: float = 2.0, target: Any = "circle",
                 target_kwargs: dict[str, Any] | None = None, noise: Any = "paper",
                 sim_profile: Any = "ideal", randomize: bool | dict[str, Any] | None = None,
                 max_episode_steps: int | None = None, render_mode: str | None = None,
                 max_vel: float = 1.0, max_acc: float = 1.0, touchdown_speed: float = 0.2,
                 **kwargs: Any) -> None:
        task = self.build_task(1, kwargs.get("g", 9.81), randomize, r=r, z0=z0, max_vel=max_vel,
                               max_acc=max_acc, touchdown_speed=touchdown_speed)
        super().__init__(task, target=target, target_kwargs=target_kwargs, noise=noise,
                         sim_profile=sim_profile, randomize=randomize,
                         max_episode_steps=max_episode_steps, render_mode=render_mode, **kwargs)

    @staticmethod
    def build_task(num_envs: int, g: float, randomize: Any = None, r: float = 4.0,
                   z0: float = 2.0, max_vel: float = 1.0, max_acc: float = 1.0,
                   touchdown_speed: float = 0.2) -> LandingTask:
        return LandingTask(num_envs, g, r=r, z0=z0, r_range=parse_randomize(randomize).get("r"),
                           max_vel=max_vel, max_acc=max_acc, touchdown_speed=touchdown_speed)

    def task_metrics(self, metrics: dict[str, Any]) -> dict[str, Any]:
        rel = self.core.rel[0]
        touched = metrics["termination_reason"] == "touchdown"
        tilt = float(np.degrees(np.arccos(np.clip(1 - 2 * (rel[7] ** 2 + rel[8] ** 2), -1, 1))))
        return {"touchdown": touched,
                "touchdown_speed": float(-rel[5]) if touched else None,
                "touchdown_offset": float(np.hypot(rel[0], rel[1])) if touched else None,
                "touchdown_tilt_deg": tilt if touched else None}

