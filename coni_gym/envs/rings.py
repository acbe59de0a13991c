"""RingCrossing-v0: a figure-8 through four rings fixed to the four sides of the target."""

from __future__ import annotations

from typing import Any

from coni_gym.envs.base import ConiEnv
from coni_gym.tasks.rings import RingTask


class RingCrossingEnv(ConiEnv):
    """Pass four rings (front, left, right, back; 0.40 m inner diameter, twice the drone's
    width) fixed to the target, in that order, along one pre-computed figure-8 (paper Fig. 11).

    ``r`` (the range of every task) sets the rings' distance from the target's centre
    (``ring_distance``, 1.0 m). Observation and action: as ``HoverPointEnv``. The drone starts
    at rest 0.8 m above the target's centre, at least 0.5 m from every rim. Reward:
    HoverPoint's terms plus ``+5`` per ring passed in order (``reward_task``). Touching a rim
    (the drone a 0.12 m sphere, the rim a torus) ends the episode as a crash. Success: all four
    passed in order, no contact, mean e_i <= 0.30 m. ``info`` has ``rings_passed`` and
    ``ring_collision`` every step.
    """

    def __init__(self, r: float | None = None, ring_distance: float = 1.0,
                 ring_height: float = 0.8,
                 target: Any = "circle", target_kwargs: dict[str, Any] | None = None,
                 noise: Any = "paper", sim_profile: Any = "ideal",
                 randomize: bool | dict[str, Any] | None = None,
                 max_episode_steps: int | None = None, render_mode: str | None = None,
                 max_vel: float = 1.0, max_acc: float = 1.5, **kwargs: Any) -> None:
        task = self.build_task(1, kwargs.get("g", 9.81), randomize, r=r,
                               ring_distance=ring_distance,
                               ring_height=ring_height, max_vel=max_vel, max_acc=max_acc)
        super().__init__(task, target=target, target_kwargs=target_kwargs, noise=noise,
                         sim_profile=sim_profile, randomize=randomize,
                         max_episode_steps=max_episode_steps, render_mode=render_mode, **kwargs)

    @staticmethod
    def build_task(num_envs: int, g: float, randomize: Any = None, r: float | None = None,
                   ring_distance: float = 1.0, ring_height: float = 0.8, max_vel: float = 1.0,
                   max_acc: float = 1.5) -> RingTask:
        """``r``, the range of every task, is the rings' distance from the target's centre."""
        return RingTask(num_envs, g, ring_distance=ring_distance if r is None else r,
                        ring_height=ring_height, max_vel=max_vel, max_acc=max_acc)

    def task_info(self, info: dict[str, Any]) -> None:
        info["rings_passed"] = int(self.task.passed[0])
        info["ring_collision"] = bool(self.task.collided[0])

    def task_metrics(self, metrics: dict[str, Any]) -> dict[str, Any]:
        return {"rings_passed": int(self.task.passed[0]),
                "ring_collision": bool(self.task.collided[0])}

