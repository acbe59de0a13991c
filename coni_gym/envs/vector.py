"""Natively batched Gymnasium vector environments: the same episode runner as the single env,
with ``num_envs`` rows, so there is no second implementation of anything.

``gymnasium.make_vec("coni_gym/HoverPoint-v0", num_envs=n, vectorization_mode="vector_entry_point",
autoreset_mode=...)`` builds one (Gymnasium refuses ``vector_kwargs`` for every
``vector_entry_point`` env, so the vector env's own arguments are plain keywords). Seeding
follows ``SyncVectorEnv``: ``reset(seed=s)`` seeds env i with ``s + i`` (its per-episode draws:
random targets, randomised r, v, omega or dynamics). The sensor noise of all envs is drawn at
once from one generator (per-env generators cost too much at 4096 envs), so with noise off env i
reproduces the single env seeded ``s + i`` step for step, and with noise on the noise statistics
are the same.

Autoreset: ``NEXT_STEP`` (Gymnasium's default: the step after an episode's end resets that env and
ignores its action) or ``SAME_STEP`` (reset at once; the last observation is in
``info["final_obs"]`` with the mask ``info["_final_obs"]``). Truncation is handled inside at
``max_episode_steps`` (the task's own length by default).

``info`` has the single env's keys as arrays over envs (each with its ``_key`` mask); when
episodes end, ``episode_metrics`` (a dict of arrays, valid where ``_episode_metrics`` is True).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode

from coni_gym.envs.base import check_render_mode, task_from_kwargs
from coni_gym.envs.runner import COMMON_KWARGS, EpisodeRunner
from coni_gym.spec import OBS_DIM, TERM_REASONS, observation_bounds, observation_structure

_REASONS = np.array(TERM_REASONS, dtype=object)


class ConiVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` copies of a coni-gym task stepped together (see the module docstring).

    Args:
        env_cls: the single env's class (its ``task_cls`` is the task of all envs).
        num_envs: number of envs.
        autoreset_mode: ``NEXT_STEP`` (default) or ``SAME_STEP`` (enum or its string value).
        max_episode_steps: truncation length; the task's own length when None.
        render_mode: ``"rgb_array"``: ``render()`` returns a frame of env 0 (as a 1-tuple).
        target: a profile name or object for all envs, or a list with one per env (then
            ``target_kwargs`` may be a list too).
        **kwargs: the single env's keyword arguments (task, noise, sim_profile, randomize...).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 100,
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, env_cls: type, num_envs: int = 1,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 max_episode_steps: int | None = None, render_mode: str | None = None,
                 **kwargs: Any) -> None:
        check_render_mode(render_mode, [m for m in env_cls.metadata["render_modes"]
                                        if m == "rgb_array"])
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError as err:
            raise ValueError(f"autoreset_mode must be 'NextStep' or 'SameStep' (AutoresetMode), "
                             f"got {autoreset_mode!r}") from err
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"autoreset_mode must be NEXT_STEP or SAME_STEP, got {mode}")
        task_params = list(env_cls.task_cls.Config.__dataclass_fields__) + ["r"]
        unknown = sorted(set(kwargs) - set(task_params) - set(COMMON_KWARGS))
        if unknown:
            raise TypeError(f"{env_cls.__name__} vector env got unknown keyword(s) {unknown}; "
                            f"it takes {sorted(set(task_params) | set(COMMON_KWARGS))}")
        task_kwargs = {k: kwargs.pop(k) for k in task_params if k in kwargs}
        self.task = task_from_kwargs(env_cls.task_cls, num_envs, kwargs.get("g", 9.81),
                                     kwargs.get("randomize"), env_cls.r_alias, **task_kwargs)
        self.runner = EpisodeRunner(self.task, num_envs=num_envs,
                                    max_episode_steps=max_episode_steps, **kwargs)
        self.num_envs = num_envs
        self.autoreset_mode = mode
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.render_mode = render_mode
        self.dt = self.runner.dt
        self.limits = self.runner.limits
        low, high = observation_bounds()
        self.single_observation_space = gym.spaces.Box(low, high, (OBS_DIM,), np.float32)
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space,
                                                              num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self._rngs: list[np.random.Generator] = [np.random.default_rng() for _ in range(num_envs)]
        self._noise_rng = np.random.default_rng()
        self._needs_reset = np.zeros(num_envs, dtype=np.bool_)
        self._act = np.zeros((num_envs, 4))
        self._all = np.arange(num_envs)
        self._frames: Any = None  # coni_gym.viz.frames.FrameRenderer, for rgb_array

    @property
    def core(self) -> EpisodeRunner:
        return self.runner

    @property
    def max_episode_steps(self) -> int:
        return self.runner.max_episode_steps

    @property
    def observation_structure(self) -> dict[str, int]:
        return observation_structure()

    # -- API ---------------------------------------------------------------------------------
    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset all envs, or those where ``options["reset_mask"]`` (bool array of shape
        ``(num_envs,)``) is True. ``seed``: int (env i gets ``seed + i``) or a list with one
        seed (or None) per env."""
        mask = None if options is None else options.get("reset_mask")
        if mask is None:
            envs = self._all
        else:
            m = np.asarray(mask)
            if m.dtype != np.bool_ or m.shape != (self.num_envs,):
                raise ValueError(f"options['reset_mask'] must be a bool array of shape "
                                 f"({self.num_envs},), got dtype {m.dtype}, shape {m.shape}")
            envs = np.flatnonzero(m)
        if seed is not None:
            if isinstance(seed, int | np.integer):
                seeds: list[Any] = [int(seed) + i for i in range(self.num_envs)]
            elif isinstance(seed, list | tuple):
                seeds = list(seed)
            else:
                raise ValueError(f"seed must be an int, a list of one per env, or None; got "
                                 f"{seed!r}")
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: need one per env ({self.num_envs}), got {len(seeds)}")
            for s in seeds:
                if s is not None and not (isinstance(s, int | np.integer) and s >= 0):
                    raise ValueError(f"seed: each must be a non-negative integer or None, got "
                                     f"{s!r}")
            for i in envs:
                if seeds[i] is not None:
                    self._rngs[i] = np.random.default_rng(seeds[i])
            first = next((s for s in seeds if s is not None), None)
            if first is not None:
                self._noise_rng = np.random.default_rng(np.random.SeedSequence(first)
                                                        .spawn(1)[0])
        self._reset(envs)
        self._needs_reset[envs] = False
        if self.render_mode == "rgb_array" and 0 in envs:
            if self._frames is None:
                from coni_gym.viz.frames import FrameRenderer

                self._frames = FrameRenderer(self)  # env 0
            self._frames.reset()
            self._frames.observe()
        return self.runner.obs.copy(), self._info(None)

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                          dict[str, Any]]:
        if not (type(actions) is np.ndarray and actions.shape == (self.num_envs, 4)
                and actions.dtype.kind == "f"):  # (a float array needs no conversion first)
            actions = np.asarray(actions, dtype=np.float64)
            if actions.shape != (self.num_envs, 4):
                raise ValueError(f"actions must have shape ({self.num_envs}, 4), got "
                                 f"{actions.shape}")
        a = self._act
        a[:] = actions
        with np.errstate(over="ignore"):  # (a sum of huge finite actions may overflow)
            finite = math.isfinite(a.sum())
        if not finite and not np.isfinite(a).all():  # (the sum: the fast test)
            bad = np.flatnonzero(~np.isfinite(a).all(axis=1))
            raise ValueError(f"actions contain NaN or inf in env(s) {bad[:10].tolist()}")
        runner = self.runner
        restart = self._needs_reset.copy() if self.autoreset_mode == AutoresetMode.NEXT_STEP \
            else np.zeros(self.num_envs, np.bool_)
        active = ~restart
        reward, terminated, truncated = runner.step(self._act, self._noise_rng, active)
        reward, terminated, truncated = reward.astype(np.float32), terminated.copy(), \
            truncated.copy()
        done = terminated | truncated
        ended = np.flatnonzero(done)
        info = self._info(ended)
        if self._frames is not None and active[0]:
            self._frames.observe()
        if self.autoreset_mode == AutoresetMode.SAME_STEP and ended.size:
            info["final_obs"], info["_final_obs"] = runner.obs.copy(), done
            self._reset(ended)
        elif restart.any():
            self._reset(np.flatnonzero(restart))
            if self._frames is not None and restart[0]:
                self._frames.reset()
                self._frames.observe()
        self._needs_reset = done.copy()
        return runner.obs.copy(), reward, terminated, truncated, info

    def render(self) -> tuple[np.ndarray, ...] | None:
        """``rgb_array``: a frame of env 0's flight so far, as a 1-tuple; None otherwise."""
        if self.render_mode != "rgb_array" or self._frames is None:
            return None
        return (self._frames.render(),)

    # -- the VectorEnv attribute API ----------------------------------------------------------------
    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        """``getattr(env, name)(*args, **kwargs)`` (or the attribute) for each env; the envs
        share one object, so each entry is the same result."""
        attr = getattr(self, name)
        value = attr(*args, **kwargs) if callable(attr) else attr
        return (value,) * self.num_envs

    def get_attr(self, name: str) -> tuple[Any, ...]:
        return self.call(name)

    def set_attr(self, name: str, values: Any) -> None:
        """Set an attribute shared by all envs; per-env values must all be equal."""
        if isinstance(values, list | tuple):
            if len(values) != self.num_envs:
                raise ValueError(f"set_attr: need one value per env ({self.num_envs}), got "
                                 f"{len(values)}")
            if any(v is not values[0] and v != values[0] for v in values[1:]):
                raise ValueError("set_attr: the envs of a native vector env share their "
                                 "attributes, so all values must be equal")
            values = values[0]
        setattr(self, name, values)

    # -- helpers -----------------------------------------------------------------------------
    def _reset(self, envs: np.ndarray) -> None:
        self.runner.reset(envs, [self._rngs[i] for i in envs], self._noise_rng)

    def _info(self, ended: np.ndarray | None) -> dict[str, Any]:
        runner = self.runner
        every = np.ones(self.num_envs, np.bool_)
        info: dict[str, Any] = {}
        for k, v in runner.info().items():
            info[k], info[_mask_key(k)] = v, every
        info["is_success"], info["_is_success"] = runner.success_so_far(), every
        if ended is not None and ended.size:
            # the ended rows' metrics at once, by the single env's definition; each spread
            # over all envs (blank where no episode ended)
            full: dict[str, np.ndarray] = {}
            for k, vals in runner.episode_metrics_rows(ended).items():
                kind = vals.dtype.kind
                if kind == "O":
                    arr = np.full(self.num_envs, "", dtype=object)
                elif kind == "b":
                    arr = np.zeros(self.num_envs, dtype=np.bool_)
                elif kind in "iu":
                    arr = np.zeros(self.num_envs, dtype=np.int64)
                else:
                    arr = np.full(self.num_envs, np.nan)
                arr[ended] = vals
                full[k] = arr
            mask = np.zeros(self.num_envs, np.bool_)
            mask[ended] = True
            info["episode_metrics"], info["_episode_metrics"] = full, mask
            info["is_success"][ended] = full["success"][ended]
        return info


@functools.cache
def _mask_key(key: str) -> str:
    """Gymnasium's name for the mask of a vector info entry (made once per key)."""
    return f"_{key}"


def _vector_entry(env_cls_path: str) -> Callable[..., ConiVectorEnv]:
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
