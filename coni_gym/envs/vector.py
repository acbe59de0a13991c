"""Natively batched Gymnasium vector environments: the same :class:`SimCore` as the single env
with ``num_envs`` rows, so there is no second implementation of anything.

``gymnasium.make_vec("coni_gym/HoverPoint-v0", num_envs=n, vectorization_mode="vector_entry_point")``
builds one. Seeding follows ``SyncVectorEnv``: ``reset(seed=s)`` seeds env i with ``s + i`` (its
per-episode draws: random targets, randomised r, v, omega or dynamics). The sensor noise of all
envs is drawn at once from one generator (per-env generators cost too much at 4096 envs), so with
noise off env i reproduces the single env seeded ``s + i`` step for step, and with noise on the
noise statistics are the same.

Autoreset: ``NEXT_STEP`` (Gymnasium's default: the step after an episode's end resets that env and
ignores its action) or ``SAME_STEP`` (reset at once; the last observation is in
``info["final_obs"]`` with the mask ``info["_final_obs"]``). Truncation is handled inside at
``max_episode_steps``.

``info`` (arrays over envs): ``t``, ``tracking_error``, ``tracking_error_true``, ``is_success``
(the episode so far; final at its end), ``reward_*``; when episodes end,
``episode_metrics`` (a dict of arrays, valid where ``_episode_metrics`` is True).
"""

from __future__ import annotations

import inspect
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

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
    RewardWeights,
    SimCore,
)
from coni_gym.envs.episode import EpisodeStats

_CORE_KWARGS = ("target", "target_kwargs", "noise", "sim_profile", "randomize", "g",
                "n_substeps")
_REWARD_COLS = {"reward_alive": M_R_ALIVE, "reward_tracking": M_R_TRACK,
                "reward_velocity": M_R_VEL, "reward_effort": M_R_EFFORT,
                "reward_crash": M_R_CRASH, "reward_task": M_R_TASK}


class ConiVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` copies of a coni-gym task stepped together (see the module docstring).

    Args:
        env_cls: the single env's class (its ``build_task`` makes the task for all envs).
        num_envs: number of envs.
        autoreset_mode: ``NEXT_STEP`` (default) or ``SAME_STEP``.
        max_episode_steps: truncation length; the single env's default when None.
        target: a profile name or object for all envs, or a list with one per env (then
            ``target_kwargs`` may be a list too).
        **kwargs: the single env's keyword arguments (task, noise, sim_profile, randomize...).
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, env_cls: type, num_envs: int = 1,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 max_episode_steps: int | None = None, render_mode: str | None = None,
                 reward_weights: dict[str, float] | None = None, **kwargs: Any) -> None:
        if render_mode is not None:
            raise ValueError("the vector envs do not render; use the single env's render_mode")
        mode = AutoresetMode(autoreset_mode)
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"autoreset_mode must be NEXT_STEP or SAME_STEP, got {mode}")
        task_params = [p for p in inspect.signature(env_cls.build_task).parameters
                       if p not in ("num_envs", "g", "randomize")]
        unknown = sorted(set(kwargs) - set(task_params) - set(_CORE_KWARGS))
        if unknown:
            raise TypeError(f"{env_cls.__name__} vector env got unknown keyword(s) {unknown}; "
                            f"it takes {sorted(task_params + list(_CORE_KWARGS))}")
        task_kwargs = {k: kwargs.pop(k) for k in task_params if k in kwargs}
        g = kwargs.get("g", 9.81)
        self.task = env_cls.build_task(num_envs, g, kwargs.get("randomize"), **task_kwargs)
        self.core = SimCore(self.task, num_envs=num_envs,
                            reward=RewardWeights(**(reward_weights or {})), **kwargs)
        self.num_envs = num_envs
        self.autoreset_mode = mode
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.render_mode = None
        self.dt = self.core.dt
        self.limits = self.core.limits
        self.single_observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS_DIM,), np.float32)
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space,
                                                              num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        if max_episode_steps is None:
            dur = self.task.duration(0)
            margin = getattr(env_cls, "plan_margin_s", 2.0)
            max_episode_steps = (1500 if dur is None
                                 else int(np.ceil(round((dur + margin) / self.dt, 6))))
        if not isinstance(max_episode_steps, int | np.integer) or max_episode_steps < 1:
            raise ValueError(f"max_episode_steps must be an integer >= 1, got {max_episode_steps}")
        self.max_episode_steps = int(max_episode_steps)
        self.stats = EpisodeStats(num_envs)
        self._rngs: list[np.random.Generator] = [np.random.default_rng() for _ in range(num_envs)]
        self._noise_rng = np.random.default_rng()
        self._needs_reset = np.zeros(num_envs, dtype=np.bool_)
        self._act = np.zeros((num_envs, 4))
        self._all = np.arange(num_envs)

    # -- API ---------------------------------------------------------------------------------
    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset all envs, or those in ``options["reset_mask"]``. ``seed``: int (env i gets
        ``seed + i``) or a list with one seed (or None) per env."""
        mask = None if options is None else options.get("reset_mask")
        envs = self._all if mask is None else np.flatnonzero(np.asarray(mask, dtype=bool))
        if seed is not None:
            seeds = ([seed + i for i in range(self.num_envs)] if isinstance(seed, int | np.integer)
                     else list(seed))
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: need one per env ({self.num_envs}), got {len(seeds)}")
            for i in envs:
                if seeds[i] is not None:
                    self._rngs[i] = np.random.default_rng(seeds[i])
            first = next((s for s in seeds if s is not None), None)
            if first is not None:
                self._noise_rng = np.random.default_rng(np.random.SeedSequence(first)
                                                        .spawn(1)[0])
        self._reset(envs)
        self._needs_reset[envs] = False
        return self.core.obs.copy(), self._info(None)

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                          dict[str, Any]]:
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, 4):
            raise ValueError(f"actions must have shape ({self.num_envs}, 4), got {a.shape}")
        if not np.isfinite(a).all():
            bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
            raise ValueError(f"actions contain NaN or inf in env(s) {bad[:10].tolist()}")
        core = self.core
        self._act[:] = a
        restart = self._needs_reset.copy() if self.autoreset_mode == AutoresetMode.NEXT_STEP \
            else np.zeros(self.num_envs, np.bool_)
        active = ~restart
        core.step(self._act, self._noise_rng, active)
        self.stats.add(core.metrics, active)
        terminated = active & (core.metrics[:, M_TERM] != TERM_NONE)
        truncated = active & ~terminated & (self.stats.steps >= self.max_episode_steps)
        reward = np.where(active, core.metrics[:, M_REWARD], 0.0).astype(np.float32)
        done = terminated | truncated
        ended = np.flatnonzero(done)
        summary = (self.stats.summary(ended, terminated[ended], core) if ended.size else None)
        final_obs = None
        if self.autoreset_mode == AutoresetMode.SAME_STEP and ended.size:
            final_obs = core.obs.copy()
            self._reset(ended)
        elif restart.any():
            self._reset(np.flatnonzero(restart))
        self._needs_reset = done.copy()
        info = self._info((ended, summary))
        if final_obs is not None:
            info["final_obs"], info["_final_obs"] = final_obs, done
        return core.obs.copy(), reward, terminated, truncated, info

    # -- helpers -----------------------------------------------------------------------------
    def _reset(self, envs: np.ndarray) -> None:
        self.core.reset_envs(envs, [self._rngs[i] for i in envs], self._noise_rng)
        self.stats.reset(envs)

    def _info(self, ended: tuple[np.ndarray, dict[str, np.ndarray] | None] | None,
              ) -> dict[str, Any]:
        m = self.core.metrics
        n = np.maximum(self.stats.steps, 1)
        every = np.ones(self.num_envs, np.bool_)
        info: dict[str, Any] = {
            "t": self.core.t.copy(), "_t": every,
            "tracking_error": m[:, M_ERR_EST].copy(), "_tracking_error": every,
            "tracking_error_true": m[:, M_ERR_TRUE].copy(), "_tracking_error_true": every,
            "is_success": self.stats.sums[:, 0] / n <= 0.30, "_is_success": every,
        }
        for name, col in _REWARD_COLS.items():
            info[name], info[f"_{name}"] = m[:, col].copy(), every
        if ended is not None and ended[1] is not None:
            idx, summary = ended
            mask = np.zeros(self.num_envs, np.bool_)
            mask[idx] = True
            full = {k: np.zeros(self.num_envs, dtype=v.dtype) for k, v in summary.items()}
            for k, v in summary.items():
                full[k][idx] = v
            info["episode_metrics"], info["_episode_metrics"] = full, mask
            info["is_success"][idx] = summary["success"]
        return info


def _vector_entry(env_cls_path: str):  # noqa: ANN202
    """A ``vector_entry_point`` for ``gymnasium.make_vec`` that builds :class:`ConiVectorEnv`."""

    def make(num_envs: int = 1, **kwargs: Any) -> ConiVectorEnv:
        import importlib

        mod, cls = env_cls_path.split(":")
        return ConiVectorEnv(getattr(importlib.import_module(mod), cls), num_envs=num_envs,
                             **kwargs)

    return make


make_hover_vec = _vector_entry("coni_gym.envs.hover:HoverPointEnv")
make_landing_vec = _vector_entry("coni_gym.envs.landing:LandingEnv")
make_orbit_vec = _vector_entry("coni_gym.envs.orbit:OrbitEnv")
make_rings_vec = _vector_entry("coni_gym.envs.rings:RingCrossingEnv")
