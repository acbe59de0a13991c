"""The single Gymnasium environment shell around the batched core (``num_envs = 1``)."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from coni_gym.envs.core import (
    M_ERR_EST,
    M_ERR_TRUE,
    M_R_ALIVE,
    M_R_CRASH,
    M_R_EFFORT,
    M_R_TASK,
    M_R_TRACK,
    M_R_VEL,
    M_REWARD,
    M_TERM,
    OBS_DIM,
    TERM_NONE,
    TERM_REASONS,
    ActionLimits,
    RewardWeights,
    SimCore,
)
from coni_gym.envs.episode import FAILURE_THRESHOLD, EpisodeStats, summary_dict
from coni_gym.tasks.base import Task

__all__ = ["ConiEnv", "FAILURE_THRESHOLD", "DEFAULT_MAX_STEPS"]
DEFAULT_MAX_STEPS = 1500


class ConiEnv(gym.Env):
    """Base of the coni-gym tasks: the quadrotor controlled in the frame N of a moving target.

    Subclasses build their :class:`~coni_gym.tasks.base.Task` and may refine the episode
    summary; physics, sensors, reward and termination live in :mod:`coni_gym.envs.core`.
    """

    metadata = {"render_modes": ["rgb_array", "rerun"], "render_fps": 100}

    def __init__(
        self,
        task: Task,
        target: Any = "circle",
        target_kwargs: dict[str, Any] | None = None,
        noise: Any = "paper",
        sim_profile: Any = "ideal",
        randomize: bool | dict[str, Any] | None = None,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        g: float = 9.81,
        n_substeps: int = 2,
        reward_weights: dict[str, float] | None = None,
        rerun_path: str | None = None,
        rerun_stream: Any = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unknown render_mode {render_mode!r}; valid: None, "
                             f"{', '.join(self.metadata['render_modes'])}")
        self.render_mode = render_mode
        if render_mode != "rerun" and (rerun_path is not None or rerun_stream is not None):
            raise ValueError("rerun_path / rerun_stream need render_mode='rerun'")
        self._rerun_path = rerun_path or ("coni-gym-recording.rrd" if rerun_stream is None
                                          else None)
        self._rerun_stream = rerun_stream
        self._recorder: Any = None
        self._episodes_recorded = 0
        self.core = SimCore(
            task, num_envs=1, target=target, target_kwargs=target_kwargs, noise=noise,
            sim_profile=sim_profile, randomize=randomize, g=g, n_substeps=n_substeps,
            reward=RewardWeights(**(reward_weights or {})),
        )
        self.task = task
        self.limits: ActionLimits = self.core.limits
        self.dt = self.core.dt
        self._max_steps_arg = max_episode_steps
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS_DIM,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)
        self._act = np.zeros((1, 4))
        self._ep = EpisodeStats(1)
        self._env0 = np.zeros(1, dtype=np.int64)
        self._history: list[np.ndarray] = []

    # -- Gymnasium API ---------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None,
              ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.core.reset_envs(self._env0, [self.np_random], self.np_random)
        self._ep.reset(self._env0)
        self._history = []
        info = self._info()
        if self.render_mode == "rerun":
            self._start_recording()
            self._recorder.record(self, info)
        return self.core.obs[0].copy(), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply ``action`` (normalised, ``[-1, 1]^4``; values outside are clipped) for 10 ms."""
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (4,):
            raise ValueError(f"action must have shape (4,), got {a.shape}")
        if not math.isfinite(a.sum()) and not np.isfinite(a).all():
            raise ValueError(f"action contains NaN or inf: {a.tolist()}")
        self._act[0] = a
        core = self.core
        core.step(self._act, self.np_random)
        m = core.metrics[0]
        terminated = m[M_TERM] != TERM_NONE
        self._ep.add(core.metrics)
        truncated = bool(not terminated and self._ep.steps[0] >= self.max_episode_steps)
        info = self._info()
        # ``gym.make``'s TimeLimit may end the episode without telling the env, so the success
        # of the episode so far is in every step's info; it is final at the episode's end.
        if terminated or truncated:
            info["episode_metrics"] = self.episode_metrics(terminated)
            info["is_success"] = info["episode_metrics"]["success"]
        else:
            info["is_success"] = self.success_so_far()
        if self._recorder is not None:
            self._recorder.record(self, info)
        elif self.render_mode == "rgb_array":
            self._history.append(np.concatenate([core.drone[0, :3], core.target_state[0, :3],
                                                 core.rel[0, :3], core.ref[0, :3]]))
        return core.obs[0].copy(), float(m[M_REWARD]), bool(terminated), truncated, info

    @property
    def max_episode_steps(self) -> int:
        """The env's own step limit (``gym.make``'s ``max_episode_steps`` goes to TimeLimit)."""
        return self._max_steps_arg or self.default_max_steps()

    def default_max_steps(self) -> int:
        """1500 steps (15 s); tasks with a plan: its duration plus 2 s."""
        dur = self.task.duration(0)
        if dur is None:
            return DEFAULT_MAX_STEPS
        return int(math.ceil(round((dur + self.plan_margin_s) / self.dt, 6)))

    plan_margin_s = 2.0

    # -- episode summary ---------------------------------------------------------------------
    def episode_metrics(self, terminated: bool) -> dict[str, Any]:
        """The paper's metrics for the episode so far (DESIGN.md, metrics), plus the task's."""
        summary = self._ep.summary(self._env0, np.array([bool(terminated)]), self.core)
        out = summary_dict(summary, 0, self.dt)
        out.update(self.task_metrics(out))
        return out

    def task_metrics(self, metrics: dict[str, Any]) -> dict[str, Any]:
        """Task-specific episode metrics (touchdown speed, rings passed, ...)."""
        return {}

    def success_so_far(self) -> bool:
        """Would the episode succeed if it ended now (untruncated)?"""
        if type(self.task).success is Task.success:  # the common case, without arrays
            return bool(self._ep.sums[0, 0] <= FAILURE_THRESHOLD * max(int(self._ep.steps[0]), 1))
        term = np.array([TERM_NONE])
        failed = self._ep.failed(self._env0, np.zeros(1, np.bool_), term)
        return bool(self.task.success(self._env0, failed, term, self.core)[0])

    # -- info ----------------------------------------------------------------------------------
    def _info(self) -> dict[str, Any]:
        c = self.core
        m = c.metrics[0]
        rel, est = c.rel[0].copy(), c.est[0].copy()
        imu, raw = c.imu_filt[0].copy(), c.imu_raw[0].copy()
        d, ts = c.drone[0].copy(), c.target_state[0].copy()
        info = {
            "t": float(c.t[0]),
            "tracking_error": float(m[M_ERR_EST]),
            "tracking_error_true": float(m[M_ERR_TRUE]),
            "rel_state": rel,
            "rel_state_est": est,
            "imu": {"acc": imu[0:3], "gyro": imu[3:6]},
            "imu_raw": {"acc": raw[0:3], "gyro": raw[3:6]},
            "ref": c.ref[0].copy(),
            "command": c.cmd[0].copy(),
            "reward_alive": float(m[M_R_ALIVE]),
            "reward_tracking": float(m[M_R_TRACK]),
            "reward_velocity": float(m[M_R_VEL]),
            "reward_effort": float(m[M_R_EFFORT]),
            "reward_crash": float(m[M_R_CRASH]),
            "reward_task": float(m[M_R_TASK]),
            "world": {
                "drone": {"pos": d[0:3], "vel": d[3:6], "quat": d[6:10], "body_rate": d[10:13],
                          "thrust": float(d[13])},
                "target": {"pos": ts[0:3], "vel": ts[3:6], "acc": ts[6:9], "quat": ts[9:13],
                           "omega": ts[13:16], "beta": ts[16:19]},
            },
        }
        if m[M_TERM] != TERM_NONE:
            info["termination_reason"] = TERM_REASONS[int(m[M_TERM])]
        self.task_info(info)
        return info

    def task_info(self, info: dict[str, Any]) -> None:
        """Add task-specific per-step entries to ``info``."""

    # -- rendering -----------------------------------------------------------------------------
    def _start_recording(self) -> None:
        from pathlib import Path

        from coni_gym.viz.recorder import EpisodeRecorder

        if self._recorder is not None:
            self._recorder.close()
        k = self._episodes_recorded
        if self._rerun_stream is not None:
            self._recorder = EpisodeRecorder(stream=self._rerun_stream)
        else:
            path = Path(self._rerun_path)
            if k:  # one file per episode: name.rrd, name-ep1.rrd, ...
                path = path.with_name(f"{path.stem}-ep{k}{path.suffix}")
            self._recorder = EpisodeRecorder(path, recording_name=f"episode {k}")
        self._episodes_recorded += 1

    def close(self) -> None:
        if self._recorder is not None:
            self._recorder.close()
            self._recorder = None
        super().close()

    def render(self) -> np.ndarray | None:
        """``rgb_array``: a frame of both views (top views of W and N); ``rerun``: the episode
        is being recorded at every step already, so nothing to do (returns None)."""
        if self.render_mode != "rgb_array":
            return None
        from coni_gym.viz.frames import render_frame

        return render_frame(np.array(self._history).reshape(-1, 12), self.task)
