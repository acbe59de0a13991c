"""The single Gymnasium environment: the episode runner with one row.

Everything an episode does (physics, sensors, reward, termination, success, metrics) is in
:class:`coni_gym.envs.runner.EpisodeRunner`, shared with the vector env; this shell validates
the action, picks row 0 and speaks Gymnasium's API.
"""

from __future__ import annotations

import importlib.util
import math
from typing import Any

import gymnasium as gym
import numpy as np

from coni_gym.envs.runner import EpisodeRunner
from coni_gym.spec import (
    FAILURE_THRESHOLD,
    OBS_DIM,
    TERM_REASONS,
    ActionLimits,
    observation_bounds,
    observation_structure,
)
from coni_gym.tasks.base import Task

__all__ = ["ConiEnv", "FAILURE_THRESHOLD", "available_render_modes"]

#: ``info_format``: "nested" (DESIGN.md's keys, with the dicts ``imu``, ``imu_raw``, ``world``,
#: ``episode_metrics``) or "flat" (the same values under flat keys, numbers only: for tools
#: that read every info key as a tensor, such as torchrl's batched GymEnv)
INFO_FORMATS = ("nested", "flat")


def flat_info(info: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """``info`` with nested dicts flattened (``world_drone_pos``, ``episode_metrics_success``),
    the termination reasons as their codes (``termination_code``) and None as NaN."""
    out: dict[str, Any] = {}
    for k, v in info.items():
        if isinstance(v, dict):
            out.update(flat_info(v, f"{prefix}{k}_"))
        elif k == "termination_reason":
            out[f"{prefix}termination_code"] = np.int64(TERM_REASONS.index(v))
        elif v is None:
            out[f"{prefix}{k}"] = np.float64(np.nan)
        else:
            out[f"{prefix}{k}"] = np.asarray(v)
    return out


#: render modes and the package each needs (the ``viz`` extra)
RENDER_MODE_PACKAGES = {"rgb_array": "matplotlib", "rerun": "rerun"}


def available_render_modes() -> list[str]:
    """The render modes whose dependencies import here."""
    return [m for m, pkg in RENDER_MODE_PACKAGES.items() if importlib.util.find_spec(pkg)]


def check_render_mode(render_mode: str | None, available: list[str]) -> None:
    if render_mode is None or render_mode in available:
        return
    if render_mode in RENDER_MODE_PACKAGES:
        raise ValueError(f"render_mode={render_mode!r} needs the package "
                         f"{RENDER_MODE_PACKAGES[render_mode]!r}: install coni-gym's 'viz' extra "
                         f"(pip install 'coni-gym[viz]')")
    raise ValueError(f"unknown render_mode {render_mode!r}; valid: None, "
                     f"{', '.join(RENDER_MODE_PACKAGES)}")


def task_from_kwargs(task_cls: type[Task], num_envs: int, g: float, randomize: Any,
                     r_alias: str | None, **task_kwargs: Any) -> Task:
    """Build ``task_cls`` from its config's keyword arguments; ``r``, the range every task
    takes, is the config field ``r_alias`` (e.g. the orbit's radius) when it is not ``r``."""
    if r_alias is not None and "r" in task_kwargs:
        r = task_kwargs.pop("r")
        if r is not None:
            task_kwargs[r_alias] = r
    return task_cls(num_envs, g, task_cls.Config(**task_kwargs), randomize=randomize)


class ConiEnv(gym.Env):
    """Base of the coni-gym tasks: the quadrotor controlled in the frame N of a moving target.

    Subclasses name their task class (``task_cls``) and document themselves; everything else
    is shared. See :class:`coni_gym.envs.hover.HoverPointEnv` for the full manual.
    """

    metadata = {"render_modes": available_render_modes(), "render_fps": 100}
    task_cls: type[Task] = Task
    #: the task config field that ``r`` (the range every task takes) sets; None: ``r`` itself
    r_alias: str | None = None

    def __init__(
        self,
        target: Any = "circle",
        target_kwargs: dict[str, Any] | None = None,
        noise: Any = None,
        sim_profile: Any = "ideal",
        randomize: bool | dict[str, Any] | None = None,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        g: float = 9.81,
        n_substeps: int = 2,
        reward_weights: dict[str, float] | None = None,
        action_limits: Any = None,
        contact: Any = None,
        rerun_path: str | None = None,
        rerun_stream: Any = None,
        info_format: str = "nested",
        imu_frame: str | None = None,
        **task_kwargs: Any,
    ) -> None:
        check_render_mode(render_mode, self.metadata["render_modes"])
        if info_format not in INFO_FORMATS:
            raise ValueError(f"info_format must be one of {INFO_FORMATS}, got {info_format!r}")
        self.info_format = info_format
        self.render_mode = render_mode
        if render_mode != "rerun" and (rerun_path is not None or rerun_stream is not None):
            raise ValueError("rerun_path / rerun_stream need render_mode='rerun'")
        if render_mode == "rerun" and rerun_path is None and rerun_stream is None:
            raise ValueError("render_mode='rerun' needs rerun_path='file.rrd' (one file per "
                             "episode) or rerun_stream=<a rerun RecordingStream>")
        self._rerun_path = rerun_path
        self._rerun_stream = rerun_stream
        self._recorder: Any = None
        self._episodes_recorded = 0
        self.task = task_from_kwargs(self.task_cls, 1, g, randomize, self.r_alias, **task_kwargs)
        self.runner = EpisodeRunner(
            self.task, num_envs=1, target=target, target_kwargs=target_kwargs, noise=noise,
            sim_profile=sim_profile, randomize=randomize, g=g, n_substeps=n_substeps,
            reward_weights=reward_weights, max_episode_steps=max_episode_steps,
            action_limits=action_limits, contact=contact, imu_frame=imu_frame)
        self._own_max_steps = self.runner.max_episode_steps
        self.limits: ActionLimits = self.runner.limits
        self.dt = self.runner.dt
        low, high = observation_bounds()
        self.observation_space = gym.spaces.Box(low, high, (OBS_DIM,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)
        self._act = np.zeros((1, 4))
        self._act_row = self._act[0]  # (a view made once: the step writes the action into it)
        self._env0 = np.zeros(1, dtype=np.int64)
        self._frames: Any = None  # coni_gym.viz.frames.FrameRenderer, for rgb_array

    # -- the public contracts --------------------------------------------------------------------
    @property
    def core(self) -> EpisodeRunner:
        """The episode runner (arrays of one row); kept under its old name for readers."""
        return self.runner

    @property
    def observation_structure(self) -> dict[str, int]:
        """Field name -> number of entries, in observation order (see :mod:`coni_gym.spec`)."""
        return observation_structure()

    def sensor_model(self) -> dict[str, Any]:
        """This episode's onboard sensor model, for agents that emulate other sensors (the
        world-frame MPC's absolute estimates): ``{"noise": {pos, vel, att, gyro}`` (sigmas),
        ``"latency_steps"`` (of the relative estimate), ``"imu_latency_steps"``,
        ``"dropout"``}``."""
        r = self.runner
        n = r.noise
        # before the first reset: the profile's nominal latencies
        lat = r.world.latency[0] if r.started[0] else r.world.nominal_latency
        return {"noise": {"pos": n.pos, "vel": n.vel, "att": n.att, "gyro": n.gyro},
                "latency_steps": int(lat[0]), "imu_latency_steps": int(lat[1]),
                "dropout": float(r.sim_profile.dropout)}

    @property
    def max_episode_steps(self) -> int:
        """The step limit: ``gym.make(id, max_episode_steps=N)``'s N, else the constructor's,
        else the task's own length (its plan plus a margin; whole laps for the orbit)."""
        spec_steps = getattr(self.spec, "max_episode_steps", None) if self.spec else None
        return int(spec_steps) if spec_steps else self._own_max_steps

    # -- Gymnasium API ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None,
              ) -> tuple[np.ndarray, dict[str, Any]]:
        if seed is not None and not (isinstance(seed, int | np.integer) and seed >= 0):
            raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
        super().reset(seed=seed)
        self.runner.max_episode_steps = self.max_episode_steps
        self.runner.reset(self._env0, [self.np_random], self.np_random)
        info = self._info()
        if self.render_mode == "rerun":
            self._start_recording()
            self._recorder.record(self, info)
        elif self.render_mode == "rgb_array":
            if self._frames is None:
                from coni_gym.viz.frames import FrameRenderer

                self._frames = FrameRenderer(self)
            self._frames.reset()
            self._frames.observe()
        return self.runner.obs[0].copy(), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply ``action`` (normalised, ``[-1, 1]^4``; finite values outside are clipped) for
        10 ms. NaN/inf or a wrong shape raise ``ValueError``; a step before ``reset()`` or after
        the episode's end raises ``RuntimeError``."""
        if type(action) is np.ndarray and action.shape == (4,) and action.dtype.kind == "f":
            a = action  # the common case, a float array as the action space makes (no copy)
        else:
            try:
                a = np.asarray(action, dtype=np.float64)
            except (TypeError, ValueError) as err:
                raise ValueError(f"action must be 4 numbers, got {action!r}") from err
            if a.shape != (4,):
                raise ValueError(f"action must have shape (4,), got {a.shape}")
        row = self._act_row
        row[:] = a
        # the fast test: a sum of Python floats (it overflows to inf without a warning; the
        # full test then tells a huge finite action from NaN or inf)
        if not math.isfinite(sum(row.tolist())) and not np.isfinite(row).all():
            raise ValueError(f"action contains NaN or inf: {row.tolist()}")
        runner = self.runner
        reward, terminated, truncated = runner.step(self._act, self.np_random)
        term, trunc = terminated.item(0), truncated.item(0)  # (Python bools)
        info = self._info()
        if self._recorder is not None:
            self._recorder.record(self, info)
        elif self._frames is not None:
            self._frames.observe()
        return runner.obs[0].copy(), reward.item(0), term, trunc, info

    def episode_metrics(self) -> dict[str, Any]:
        """The paper's metrics of the episode so far (DESIGN.md, metrics), plus the task's."""
        return self.runner.episode_metrics(0)

    # -- info ------------------------------------------------------------------------------------
    def _info(self) -> dict[str, Any]:
        info = self.runner.info(0)
        # the episode so far in every step's info, final at its end: a TimeLimit wrapper
        # (``gym.make(id, max_episode_steps=N)``) may end the episode without telling the env
        info["episode_metrics"] = self.runner.episode_metrics(0)
        info["is_success"] = info["episode_metrics"]["success"]
        return flat_info(info) if self.info_format == "flat" else info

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
        """``rgb_array``: a 640 x 480 frame (the world frame from above, the target frame from
        above and from the side, a caption with t and the error); ``rerun``: the episode is
        recorded at every step already, so nothing to do (returns None)."""
        if self.render_mode != "rgb_array" or self._frames is None:
            return None
        return self._frames.render()
