"""Orbit: a circle around the target in N (the paper's Fig. 1 and its outdoor experiment)."""

from __future__ import annotations

import numpy as np

from coni_gym.tasks.fixed_plan import PLAN_CIRCLE, FixedPlanTask


class OrbitTask(FixedPlanTask):
    """Fly ``(-R cos th, -R sin th, h)``, ``th = 2 pi t / period`` (counter-clockwise seen from
    above), a whole number of ``laps``; flatness attitude and rates for a target at rest."""

    name = "orbit"

    def __init__(self, num_envs: int, g: float, radius: float = 1.5, height: float = 1.5,
                 period: float = 8.0, laps: int = 2) -> None:
        super().__init__(num_envs, g, PLAN_CIRCLE)
        for name, val in (("radius", radius), ("height", height), ("period", period)):
            if not np.isfinite(val) or val <= 0:
                raise ValueError(f"Orbit: {name!r} must be a finite number > 0, got {val!r}")
        if not isinstance(laps, int) or laps < 1:
            raise ValueError(f"Orbit: 'laps' must be an integer >= 1, got {laps!r}")
        if radius < 0.5:
            raise ValueError("Orbit: 'radius' must be >= 0.5 m to clear the target body")
        self.circle[:] = (radius, height, period)
        self.laps = laps

    def duration(self, env: int = 0) -> float:
        return float(self.laps * self.circle[env, 2])
