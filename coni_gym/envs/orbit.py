"""Orbit-v0: a circle around the moving target, in its frame."""

from __future__ import annotations

from typing import Any

from coni_gym.envs.base import ConiEnv
from coni_gym.tasks.orbit import OrbitTask


class OrbitEnv(ConiEnv):
    """Circle the target in N: ``(-R cos th, -R sin th, h)``, ``th = 2 pi t / period`` with
    ``radius`` R = 1.5 m (``r``, the range of every task, sets it too), ``height`` h = 1.5 m,
    ``period`` 8 s, for a whole number of ``laps`` (2 by default: the episode is 16 s). From the
    target's camera the drone traces a clean circle; in W the same flight is the paper's Fig. 1
    tangle.

    Observation, action and reward: as ``HoverPointEnv``, the reference fields following the
    circle (flatness attitude for a target at rest). Success: not failed (no early termination,
    mean e_i <= 0.30 m).
    """

    def __init__(self, r: float | None = None, radius: float = 1.5, height: float = 1.5,
                 period: float = 8.0,
                 laps: int = 2, target: Any = "circle",
                 target_kwargs: dict[str, Any] | None = None, noise: Any = "paper",
                 sim_profile: Any = "ideal", randomize: bool | dict[str, Any] | None = None,
                 max_episode_steps: int | None = None, render_mode: str | None = None,
                 **kwargs: Any) -> None:
        task = self.build_task(1, kwargs.get("g", 9.81), randomize, r=r, radius=radius,
                               height=height, period=period, laps=laps)
        super().__init__(task, target=target, target_kwargs=target_kwargs, noise=noise,
                         sim_profile=sim_profile, randomize=randomize,
                         max_episode_steps=max_episode_steps, render_mode=render_mode, **kwargs)

    plan_margin_s = 0.0  # whole laps

    @staticmethod
    def build_task(num_envs: int, g: float, randomize: Any = None, r: float | None = None,
                   radius: float = 1.5, height: float = 1.5, period: float = 8.0,
                   laps: int = 2) -> OrbitTask:
        """``r``, the range of every task, is the orbit's radius here (it overrides ``radius``)."""
        return OrbitTask(num_envs, g, radius=radius if r is None else r, height=height,
                         period=period, laps=laps)
