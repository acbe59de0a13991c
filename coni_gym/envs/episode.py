"""Per-episode statistics of ``num_envs`` envs (the paper's metrics), shared by both env kinds."""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from coni_gym.envs.core import (
    M_EFFORT,
    M_ERR_EST,
    M_ERR_TRUE,
    M_REWARD,
    M_TERM,
    TERM_NONE,
    TERM_REASONS,
    TERM_TOUCHDOWN,
)

FAILURE_THRESHOLD = 0.30  # m, mean e_i above which an episode is a tracking failure (paper)


@njit(cache=True)
def _accumulate(metrics, active, steps, sums):
    for b in range(metrics.shape[0]):
        if active[b]:
            steps[b] += 1
            sums[b, 0] += metrics[b, M_ERR_EST]
            sums[b, 1] += metrics[b, M_ERR_TRUE]
            sums[b, 2] += metrics[b, M_EFFORT]
            sums[b, 3] += metrics[b, M_REWARD]


class EpisodeStats:
    """Running sums per env; :meth:`summary` gives the episode metrics of some envs."""

    def __init__(self, num_envs: int) -> None:
        self.steps = np.zeros(num_envs, dtype=np.int64)
        self.sums = np.zeros((num_envs, 4))  # e_i (estimate), e_i (true), effort, return
        self._all = np.ones(num_envs, dtype=np.bool_)

    @property
    def sum_err(self) -> np.ndarray:
        return self.sums[:, 0]

    def reset(self, envs: np.ndarray | slice) -> None:
        self.steps[envs] = 0
        self.sums[envs] = 0.0

    def add(self, metrics: np.ndarray, active: np.ndarray | None = None) -> None:
        _accumulate(metrics, self._all if active is None else active, self.steps, self.sums)

    def failed(self, envs: np.ndarray, terminated: np.ndarray, term: np.ndarray) -> np.ndarray:
        """Terminated early (a touchdown excepted) or mean e_i above 0.30 m."""
        n = np.maximum(self.steps[envs], 1)
        return (terminated & (term != TERM_TOUCHDOWN)) | (self.sums[envs, 0] / n
                                                          > FAILURE_THRESHOLD)

    def summary(self, envs: np.ndarray, terminated: np.ndarray, core: Any) -> dict[str, np.ndarray]:
        """Metrics arrays for ``envs`` whose episodes end now (``terminated`` per env)."""
        n = np.maximum(self.steps[envs], 1)
        term = np.where(terminated, core.metrics[envs, M_TERM], TERM_NONE).astype(np.int64)
        failed = self.failed(envs, terminated, term)
        return {
            "steps": self.steps[envs].copy(),
            "mean_tracking_error": self.sums[envs, 0] / n,
            "mean_tracking_error_true": self.sums[envs, 1] / n,
            "control_effort": self.sums[envs, 2] / n,
            "return": self.sums[envs, 3].copy(),
            "terminated": terminated.copy(),
            "termination_code": term,
            "failed": failed,
            "success": core.task.success(envs, failed, term, core),
        }


def summary_dict(summary: dict[str, np.ndarray], i: int, dt: float) -> dict[str, Any]:
    """One env's summary as plain Python values (JSON-ready)."""
    out: dict[str, Any] = {k: v[i].item() for k, v in summary.items()
                           if k != "termination_code"}
    out["duration_s"] = out["steps"] * dt
    out["termination_reason"] = TERM_REASONS[int(summary["termination_code"][i])]
    return out
