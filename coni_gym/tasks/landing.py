"""Landing: the paper's fixed-plan scheme, from ``(-r, 0, z0)`` onto the pad at the N origin."""

from __future__ import annotations

import numpy as np

from coni_gym import geometry as geo
from coni_gym.tasks.fixed_plan import PLAN_PPOLY, FixedPlanTask
from coni_gym.trajectory import MinJerkTrajectory, durations_by_distance

#: touchdown limits (DESIGN.md): relative vertical speed and tilt
MAX_TOUCHDOWN_SPEED = 0.5  # m/s
MAX_TOUCHDOWN_TILT_DEG = 15.0


def landing_trajectory(r: float, z0: float = 2.0, approach_height: float = 0.5,
                       touchdown_speed: float = 0.2, max_vel: float = 1.0,
                       max_acc: float = 1.0) -> MinJerkTrajectory:
    """Minimum-jerk plan: start at rest at ``(-r, 0, z0)``, pass over the pad at
    ``approach_height``, end with the skids on the pad moving down at ``touchdown_speed``."""
    end = np.array([0.0, 0.0, geo.SKID_OFFSET])
    via = np.array([0.0, 0.0, approach_height])
    wps = np.array([[-r, 0.0, z0], via, end])
    traj = MinJerkTrajectory(wps, durations_by_distance(wps, 0.5),
                             end_vel=[0.0, 0.0, -touchdown_speed])
    return traj.scaled(max_vel, max_acc)


class LandingTask(FixedPlanTask):
    """Land on the moving target along one pre-computed plan (never re-planned)."""

    name = "landing"
    has_events = True

    def __init__(self, num_envs: int, g: float, r: float = 4.0, z0: float = 2.0,
                 r_range: tuple[float, float] | None = None, max_vel: float = 1.0,
                 max_acc: float = 1.0, touchdown_speed: float = 0.2,
                 success_bonus: float = 10.0) -> None:
        super().__init__(num_envs, g, PLAN_PPOLY, n_pieces=2)
        if not np.isfinite(r) or r < 0:
            raise ValueError(f"Landing: 'r' must be a finite number >= 0, got {r!r}")
        if not np.isfinite(z0) or z0 <= geo.SKID_OFFSET + 0.1:
            raise ValueError(f"Landing: 'z0' must be above the pad (> 0.14 m), got {z0!r}")
        self.r = np.full(num_envs, float(r))
        self.z0, self.r_range = float(z0), r_range
        self.resets_per_env = r_range is not None
        self.max_vel, self.max_acc, self.touchdown_speed = max_vel, max_acc, touchdown_speed
        self.success_bonus = success_bonus
        traj = self._plan(float(r))
        for b in range(num_envs):
            self.set_plan(b, traj)

    def _plan(self, r: float) -> MinJerkTrajectory:
        return landing_trajectory(r, self.z0, touchdown_speed=self.touchdown_speed,
                                  max_vel=self.max_vel, max_acc=self.max_acc)

    def reset_env(self, env: int, rng: np.random.Generator) -> None:
        if self.r_range is not None:
            self.r[env] = rng.uniform(*self.r_range)
            self.set_plan(env, self._plan(float(self.r[env])))

    def duration(self, env: int = 0) -> float:
        return float(self.breaks[env, -1])

    def success(self, envs: np.ndarray, failed: np.ndarray, term: np.ndarray,
                core) -> np.ndarray:  # noqa: ANN001
        """Touchdown on the pad, slow and level enough, and the plan tracked (not failed)."""
        from coni_gym.envs.core import TERM_TOUCHDOWN

        return ~failed & (term == TERM_TOUCHDOWN) & touchdown_ok(core.rel[envs])

    def events(self, core, active: np.ndarray) -> None:  # noqa: ANN001
        """A touchdown is a success when slow and level enough: bonus; otherwise a crash."""
        from coni_gym.envs.core import M_R_CRASH, M_R_TASK, M_REWARD, M_TERM, TERM_TOUCHDOWN

        touched = active & (core.metrics[:, M_TERM] == TERM_TOUCHDOWN)
        if not touched.any():
            return
        ok = touchdown_ok(core.rel[touched])
        m = core.metrics[touched]
        m[:, M_R_TASK] = np.where(ok, self.success_bonus, 0.0)
        m[:, M_R_CRASH] = np.where(ok, 0.0, -core.reward_weights.crash)
        m[:, M_REWARD] += m[:, M_R_TASK] + m[:, M_R_CRASH]
        core.metrics[touched] = m


def touchdown_ok(rel: np.ndarray) -> np.ndarray:
    """Relative vertical speed <= 0.5 m/s and tilt <= 15 deg (skids on the pad already)."""
    speed = -rel[..., 5]
    tilt = np.degrees(np.arccos(np.clip(1.0 - 2.0 * (rel[..., 7] ** 2 + rel[..., 8] ** 2),
                                        -1.0, 1.0)))
    return (speed <= MAX_TOUCHDOWN_SPEED) & (tilt <= MAX_TOUCHDOWN_TILT_DEG)
