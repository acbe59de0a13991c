"""A Stable-Baselines3 ``VecEnv`` over the native batched env (no per-env Python copies).

What it adds to the env for training (all optional, all off by default):

* ``features``: the policy's fixed features (``v1``: 27 from the observation; ``v2``: 36, with the
  task's reference ahead; ``v1i``: 30, v1 and a leaky integral of the position error kept per
  episode; ``v2i``: 39, v2 and that integral; ``v2w``: 42, v2 and the errors on a wider scale;
  ``v2n``: 42, v2 and the non-inertial frame's velocity and fictitious acceleration; ``v1in``:
  36, v1, those and the integral), see
  :mod:`agents.sb3_features`; actions (``actions``) are a change around hover, of the thrust
  and body rates (``rates``) or of a specific force turned into them by a fixed attitude loop
  (``thrust_vector``).
* ``privileged``: an asymmetric actor-critic's observation, ``[features, truth]``: the critic
  (training only) also reads :func:`privileged_state` (true errors, the target's rates, the
  drone's rates and thrust, episode time, task progress); the actor reads the features only.
  With ``critic_mean_error`` the critic also reads the episode's running mean e_i (the
  estimate's, over the paper's 0.30 m failure threshold): the success rule, and so the landing
  bonus, depends on that mean, which no single state shows; with it the critic's state is
  Markov for the reward it predicts.
* ``shaping``: extra reward terms for training only, from the truth:
  ``precision * exp(-e_true / precision_scale)`` (a sharp kernel for the last centimetres)
  and ``progress * (e_prev - gamma e_true)`` (potential-based: pays for getting closer,
  charges for drifting, zero potential at a termination so it changes no optimal policy), and
  ``touchdown_bonus`` once on a successful landing (the episode ends at touchdown, so without
  it hovering above the pad earns more than landing: the bonus should exceed the discounted
  value of staying in the air, about ``(alive + tracking + precision) / (1 - gamma)``).
* plans cached by ``r`` rounded to ``plan_cache_step`` (5 cm) for the fixed-plan tasks with a
  randomised ``r`` (landing): re-planning at every reset otherwise dominates training.
* ``idle_on_touchdown`` (on by default): once an env's skids have touched the pad
  (``info["touchdown"]``, the landing gear's contact switch) its motors idle whatever the policy
  says, as the evaluated agent (:class:`agents.sb3_policy.SB3Policy`) and the MPCs do; the
  policy trains in the closed loop it is scored in.
* ``start_noise`` (exploring starts): a ``fraction`` of the episodes start with the drone's
  world velocity, attitude and body rates perturbed (``vel``: std of each horizontal velocity
  component, m/s, a third of it vertically; ``tilt``: std of a tilt about a random horizontal
  axis, rad; ``rate``: std of each body rate, rad/s), so the policy also learns to recover from
  errors larger than the tasks' own starts (RLtools' "Learning to Fly in Seconds" starts from
  random states for the same reason). The episodes it is scored on start as the task says.
* a curriculum: :meth:`SB3VecEnv.set_curriculum` narrows the randomised ``v``, ``omega`` and
  ``r`` ranges to a fraction of their width (``low + level * (high - low)``).
* ``oversample`` (the hard end of a range): a ``fraction`` of the episodes draw the randomised
  ``key`` (``v``, ``omega`` or ``r``) from ``[low, high]`` instead of the curriculum's whole
  range ``[lo, high]`` (while the curriculum's ``high`` is still below ``low``, from its whole
  range), so the configurations where a policy fails (a landing at omega >= 1.4) come up more
  often than a uniform draw gives them. The choice is made once per control step for the
  episodes that start in it, from its own random stream. With ``seconds``, those episodes are
  drills: each is cut after ``seconds`` of flight (a time-limit truncation, so PPO bootstraps
  its value there) and a new episode starts. A landing that starts at rest in W beside a
  target turning fast has its hard part in the first two seconds; drills give that part more
  of the samples without more hard landings (an oversampled landing policy learned to hover
  over the pad instead).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env import VecEnv

from agents.sb3_features import (
    ACTION_KINDS,
    FEATURE_SETS,
    env_action,
    error_integral_step,
    task_lookahead,
)
from coni_gym.dynamics import quat_mul
from coni_gym.envs.vector import ConiVectorEnv
from coni_gym.spec import DRONE_QUAT, DRONE_RATE, DRONE_VEL, FAILURE_THRESHOLD, IDLE_ACTION

#: entries of :func:`privileged_state`
N_PRIVILEGED = 21
#: ``start_noise`` keys and their accepted ranges (fraction of episodes; m/s; rad; rad/s)
START_NOISE_RANGES = {"fraction": (0.0, 1.0), "vel": (0.0, 10.0), "tilt": (0.0, 1.0),
                      "rate": (0.0, 10.0)}
#: the exploring starts' own random stream (the episodes' draws stay those of their seeds)
START_NOISE_STREAM = 0x5747
#: the oversampling's own random stream
OVERSAMPLE_STREAM = 0x0F5A
#: the ranges a randomised key may be oversampled in
OVERSAMPLE_KEYS = ("v", "omega", "r")


def _number_in(name: str, x: Any, lo: float, hi: float) -> float:
    """``x`` as a float if it is a number in ``[lo, hi]``; else a ValueError naming ``name``."""
    if isinstance(x, bool) or not isinstance(x, int | float) or not lo <= x <= hi:
        raise ValueError(f"{name} must be a number in [{lo:g}, {hi:g}], got {x!r}")
    return float(x)


def check_start_noise(start_noise: dict[str, float] | None) -> dict[str, float]:
    """``start_noise`` with every key present (``fraction`` 1 and the stds 0 where not
    given), each checked against :data:`START_NOISE_RANGES`; ``{}`` when off."""
    if not start_noise:
        return {}
    if not isinstance(start_noise, dict):
        raise ValueError(f"start_noise must be a mapping of {', '.join(START_NOISE_RANGES)}, "
                         f"got {start_noise!r}")
    bad = sorted(set(start_noise) - set(START_NOISE_RANGES))
    if bad:
        raise ValueError(f"start_noise: unknown key(s) {bad}; valid: "
                         f"{', '.join(START_NOISE_RANGES)}")
    return {k: _number_in(f"start_noise.{k}", start_noise.get(k, 1.0 if k == "fraction" else 0.0),
                          lo, hi) for k, (lo, hi) in START_NOISE_RANGES.items()}


def check_oversample(oversample: dict[str, Any] | None) -> dict[str, Any]:
    """``oversample`` checked (``key`` one of :data:`OVERSAMPLE_KEYS`, ``low`` a finite number,
    ``fraction`` in [0, 1], ``seconds`` (optional, drills) in [0.01, 1e4]); ``{}`` when off."""
    if not oversample:
        return {}
    keys = set(oversample) if isinstance(oversample, dict) else set()
    if not isinstance(oversample, dict) or not {"key", "low", "fraction"} <= keys <= \
            {"key", "low", "fraction", "seconds"}:
        raise ValueError(f"oversample must be a mapping with key, low and fraction (and "
                         f"optionally seconds), got {oversample!r}")
    key = oversample["key"]
    if key not in OVERSAMPLE_KEYS:
        raise ValueError(f"oversample.key must be one of {', '.join(OVERSAMPLE_KEYS)}, got "
                         f"{key!r}")
    out = {"key": key, "low": _number_in("oversample.low", oversample["low"], -1e6, 1e6),
           "fraction": _number_in("oversample.fraction", oversample["fraction"], 0.0, 1.0)}
    if "seconds" in oversample:
        out["seconds"] = _number_in("oversample.seconds", oversample["seconds"], 0.01, 1e4)
    return out


def privileged_state(rel: np.ndarray, ref: np.ndarray, target_omega: np.ndarray,
                     target_beta: np.ndarray, body_rate: np.ndarray, thrust: np.ndarray,
                     time_frac: np.ndarray, progress: np.ndarray, g: float) -> np.ndarray:
    """The critic's privileged truth ``(B, 21)``: true position and velocity errors, true
    attitude error (vector part of ``q_ref^-1 q``), the target's rate and rate change, the
    drone's body rates and thrust, the episode's elapsed fraction and the task's progress."""
    p, v, q = rel[:, 0:3], rel[:, 3:6], rel[:, 6:10]
    pr, vr, qr = ref[:, 0:3], ref[:, 3:6], ref[:, 6:10]
    w, x, y, z = q.T
    rw, rx, ry, rz = qr.T
    ew = rw * w + rx * x + ry * y + rz * z
    sgn = np.where(ew < 0, -1.0, 1.0)
    att = 2 * sgn[:, None] * np.stack([rw * x - rx * w - ry * z + rz * y,
                                       rw * y + rx * z - ry * w - rz * x,
                                       rw * z - rx * y + ry * x - rz * w], axis=1)
    out = np.concatenate([np.clip(p - pr, -2, 2), np.clip((v - vr) / 2, -2, 2), att,
                          target_omega, target_beta / 2, body_rate / 3,
                          (thrust[:, None] - g) / 5, time_frac[:, None], progress[:, None]],
                         axis=1)
    return np.clip(out, -10, 10).astype(np.float32)


def _cached_plans(plan: Any, step: float) -> Any:
    """``plan(r)`` with ``r`` rounded to ``step`` and the plans kept: a randomised range makes
    a fixed-plan task re-plan at every reset (a minimum-jerk fit, 0.1-0.3 s each here), which
    otherwise costs more than the training itself; training only."""
    cache: dict[float, Any] = {}

    def cached(r: float) -> Any:
        key = round(round(float(r) / step) * step, 6)
        if key not in cache:
            cache[key] = plan(key)
        return cache[key]

    return cached


class SB3VecEnv(VecEnv):
    """SB3 view of a :class:`ConiVectorEnv`: policy features in, policy actions out (see
    :mod:`agents.sb3_features`), SB3's autoreset with ``terminal_observation``,
    ``TimeLimit.truncated``, ``is_success`` and ``episode`` (``r``, ``l``) in the infos of envs
    whose episode ended. See the module docstring for ``features``, ``privileged`` and
    ``shaping``."""

    def __init__(self, env_cls: type, num_envs: int, action_scale: float = 0.5, seed: int = 0,
                 features: str = "v1", privileged: bool = False,
                 shaping: dict[str, float] | None = None, plan_cache_step: float = 0.05,
                 idle_on_touchdown: bool = True, critic_mean_error: bool = False,
                 start_noise: dict[str, float] | None = None,
                 oversample: dict[str, Any] | None = None, actions: str = "rates",
                 **env_kwargs: Any) -> None:
        if features not in FEATURE_SETS:
            raise ValueError(f"features must be one of {sorted(FEATURE_SETS)}, got {features!r}")
        if actions not in ACTION_KINDS:
            raise ValueError(f"actions must be one of {ACTION_KINDS}, got {actions!r}")
        self.actions = actions
        shaping = dict(shaping or {})
        self.gamma = float(shaping.pop("gamma", 0.99))
        valid = ("precision", "precision_scale", "progress", "touchdown_bonus")
        bad = sorted(set(shaping) - set(valid))
        if bad:
            raise ValueError(f"shaping: unknown key(s) {bad}; valid: {', '.join(valid)}")
        self.start_noise = check_start_noise(start_noise)
        self.venv = ConiVectorEnv(env_cls, num_envs=num_envs,
                                  autoreset_mode=AutoresetMode.SAME_STEP, **env_kwargs)
        self.runner = self.venv.core
        if self.start_noise:
            self._start_rng = np.random.default_rng([seed, START_NOISE_STREAM])
            self.runner.world.start_perturbation = self._perturb_starts
        self.task = self.venv.task
        self.action_scale = action_scale
        self.hover_action = self.runner.hover_action.copy()
        self.limits = self.runner.limits
        self.g = self.runner.g
        self._last_obs: np.ndarray | None = None  # the raw observation the next action answers
        self.features = features
        self.n_features = FEATURE_SETS[features].dim
        self.privileged = bool(privileged)
        if critic_mean_error and not self.privileged:
            raise ValueError("critic_mean_error needs privileged=True (it is a critic input)")
        self.critic_mean_error = bool(critic_mean_error)
        self.shaping = shaping
        dim = self.n_features + (N_PRIVILEGED + self.critic_mean_error if self.privileged else 0)
        obs_space = gym.spaces.Box(-10.0, 10.0, (dim,), np.float32)
        act_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)
        super().__init__(num_envs, obs_space, act_space)
        self._seed = seed
        self._actions = np.zeros((num_envs, 4), np.float32)
        self._envs = np.arange(num_envs)
        self._prev_err = np.zeros(num_envs)
        # feature sets v1i, v2i: each env's error integral this episode (None: the set has none)
        self._integral = np.zeros((num_envs, 3)) if FEATURE_SETS[features].integral else None
        self.idle_on_touchdown = bool(idle_on_touchdown)
        self._touched = np.zeros(num_envs, bool)
        # the full randomised ranges, for the curriculum
        self._full_ranges = {k: tuple(v) for k, v in self.runner._target_ranges.items()}
        if getattr(self.task, "r_range", None) is not None:
            self._full_ranges["r"] = tuple(self.task.r_range)
        self.curriculum_level = 1.0
        self._ranges = dict(self._full_ranges)  # the curriculum's ranges now
        self.oversample = check_oversample(oversample)
        if self.oversample and self.oversample["key"] not in self._full_ranges:
            raise ValueError(f"oversample.key {self.oversample['key']!r} is not randomised "
                             f"(env.randomize has {sorted(self._full_ranges) or 'none'})")
        self._oversample_rng = np.random.default_rng([seed, OVERSAMPLE_STREAM])
        self._hard_now = False  # this step's draw: the episodes that start in it are hard
        # drills (oversample.seconds): which episodes are drills, and their length in steps
        self._drill = np.zeros(num_envs, bool)
        self._drill_steps = (max(1, int(round(self.oversample["seconds"] / self.runner.dt)))
                             if "seconds" in self.oversample else 0)
        if plan_cache_step and getattr(self.task, "r_range", None) is not None and \
                hasattr(self.task, "_plan"):
            self.task._plan = _cached_plans(self.task._plan, plan_cache_step)

    def _perturb_starts(self, drone: np.ndarray, envs: np.ndarray) -> None:
        """Exploring starts: perturb a ``fraction`` of the starting drones ``drone[envs]``."""
        sn, rng = self.start_noise, self._start_rng
        rows = envs[rng.random(envs.size) < sn["fraction"]]
        n = rows.size
        if n == 0:
            return
        drone[rows, DRONE_VEL:DRONE_VEL + 3] += rng.normal(0.0, 1.0, (n, 3)) * \
            (sn["vel"] * np.array([1.0, 1.0, 1.0 / 3.0]))
        angle = rng.normal(0.0, sn["tilt"], n)
        axis = rng.uniform(0.0, 2 * np.pi, n)
        tilt = np.stack([np.cos(angle / 2), np.sin(angle / 2) * np.cos(axis),
                         np.sin(angle / 2) * np.sin(axis), np.zeros(n)], axis=1)
        drone[rows, DRONE_QUAT:DRONE_QUAT + 4] = quat_mul(tilt, drone[rows, DRONE_QUAT:DRONE_QUAT + 4])
        drone[rows, DRONE_RATE:DRONE_RATE + 3] += rng.normal(0.0, sn["rate"], (n, 3))

    # -- curriculum --------------------------------------------------------------------------
    def set_curriculum(self, level: float, keys: tuple[str, ...] = ("v", "omega", "r")) -> None:
        """Randomised ranges ``[low, low + level (high - low)]`` for the episodes that start
        from now on (``level`` in [0, 1]; 1: the full ranges)."""
        level = float(min(1.0, max(0.0, level)))
        self.curriculum_level = level
        for k, (lo, hi) in self._full_ranges.items():
            if k not in keys:
                continue
            self._ranges[k] = (lo, lo + level * (hi - lo))
            self._set_range(k, self._ranges[k])

    def _set_range(self, key: str, rng: tuple[float, float]) -> None:
        """The range the episodes starting from now on draw ``key`` from."""
        if key == "r":
            self.task.r_range = rng
        else:
            self.runner._target_ranges[key] = rng

    def _draw_oversampling(self) -> None:
        """This step's range of the oversampled key (see the module docstring)."""
        k, low = self.oversample["key"], self.oversample["low"]
        lo, hi = self._ranges[k]
        hard = hi > low and self._oversample_rng.random() < self.oversample["fraction"]
        self._hard_now = bool(hard)
        self._set_range(k, (max(lo, low), hi) if hard else (lo, hi))

    # -- observations --------------------------------------------------------------------------
    def _features(self, obs: np.ndarray, t: np.ndarray,
                  integral: np.ndarray | None = None) -> np.ndarray:
        fs = FEATURE_SETS[self.features]
        la = (task_lookahead(self.task, self._envs, t, obs[:, 16:26].astype(np.float64))
              if fs.lookahead else None)
        return fs.assemble(obs, self.g, la, integral)

    def _advance_integral(self, obs: np.ndarray) -> np.ndarray | None:
        """The error integrals once ``obs`` is observed (v1i, v2i; None for the other sets)."""
        if self._integral is None:
            return None
        return error_integral_step(self._integral, obs, self.runner.dt)

    def _progress(self) -> np.ndarray:
        passed = getattr(self.task, "passed", None)
        return passed / 4.0 if passed is not None else np.zeros(self.num_envs)

    def _priv_now(self) -> np.ndarray:
        r = self.runner
        priv = privileged_state(r.rel, r.ref, r.target_state[:, 13:16], r.target_state[:, 16:19],
                                r.drone[:, 10:13], r.drone[:, 13],
                                r.steps / r.max_episode_steps, self._progress(), self.g)
        return self._with_mean_error(priv, r.mean_error_so_far()) if self.critic_mean_error \
            else priv

    def _with_mean_error(self, priv: np.ndarray, mean_err: np.ndarray) -> np.ndarray:
        """``priv`` and, with ``critic_mean_error``, the mean e_i so far over the threshold."""
        if not self.critic_mean_error:
            return priv
        col = np.clip(np.asarray(mean_err, np.float64) / FAILURE_THRESHOLD, 0.0, 10.0)
        return np.concatenate([priv, col[:, None].astype(np.float32)], axis=1)

    def _observe(self, obs: np.ndarray, t: np.ndarray, priv: np.ndarray | None,
                 integral: np.ndarray | None = None) -> np.ndarray:
        f = self._features(obs, t, integral)
        return f if priv is None else np.concatenate([f, priv], axis=1)

    # -- VecEnv ------------------------------------------------------------------------------------
    def reset(self) -> np.ndarray:
        obs, _ = self.venv.reset(seed=self._seed)
        self._last_obs = obs
        self._touched[:] = False
        self._seed += self.num_envs  # a later reset() draws new episodes
        self._prev_err = np.linalg.norm(self.runner.rel[:, 0:3] - self.runner.ref[:, 0:3], axis=1)
        if self._integral is not None:
            self._integral[:] = 0.0
            self._integral = self._advance_integral(obs)
        return self._observe(obs, self.runner.t, self._priv_now() if self.privileged else None,
                             self._integral)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = env_action(self.actions, actions, self._last_obs, self.hover_action,
                                   self.limits, self.g, self.action_scale)
        if self.idle_on_touchdown and self._touched.any():
            self._actions[self._touched] = IDLE_ACTION
        if self.oversample:  # for the episodes that start in this step
            self._draw_oversampling()

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, reward, term, trunc, info = self.venv.step(self._actions)
        done = term | trunc
        if "touchdown" in info:
            self._touched = np.asarray(info["touchdown"], bool) & ~done
        err = np.asarray(info["tracking_error_true"], dtype=np.float64)
        reward = np.asarray(reward, dtype=np.float32)
        if self.shaping:
            extra = np.zeros(self.num_envs)
            if self.shaping.get("precision"):
                extra += self.shaping["precision"] * np.exp(
                    -err / self.shaping.get("precision_scale", 0.1))
            if self.shaping.get("progress"):
                # potential-based (Ng et al. 1999), potential -w e_true, zero at a termination:
                # it pays for closing in and charges for drifting, without changing which
                # policy is optimal (so crashing never pays, as without it)
                nxt = np.where(term, 0.0, self.gamma * err)
                extra += self.shaping["progress"] * (self._prev_err - nxt)
            reward = (reward + extra).astype(np.float32)
        self._prev_err = err
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        priv = self._priv_now() if self.privileged else None
        if done.any():
            ended = np.flatnonzero(done)
            final_priv = None
            if self.privileged:  # the final state is in info (computed before the reset)
                wd, wt = info["world"]["drone"], info["world"]["target"]
                t_final = np.asarray(info["t"])
                final_priv = self._with_mean_error(privileged_state(
                    np.asarray(info["rel_state"]), np.asarray(info["ref"]), wt["omega"],
                    wt["beta"], wd["body_rate"], np.asarray(wd["thrust"]),
                    np.round(t_final / self.runner.dt) / self.runner.max_episode_steps,
                    self._final_progress(info), self.g),
                    info["episode_metrics"]["mean_tracking_error"])
            t_final = np.asarray(info["t"], dtype=np.float64)
            final = self._observe(info["final_obs"], t_final, final_priv,
                                  self._advance_integral(info["final_obs"]))
            em = info["episode_metrics"]
            if self.shaping.get("touchdown_bonus") and "touchdown" in em:
                landed = done & em["success"].astype(bool) & em["touchdown"].astype(bool)
                reward = (reward + self.shaping["touchdown_bonus"] * landed).astype(np.float32)
            for i in ended:
                infos[i] = {
                    "terminal_observation": final[i],
                    "TimeLimit.truncated": bool(trunc[i] and not term[i]),
                    "is_success": bool(em["success"][i]),
                    "episode": {"r": float(em["return"][i]), "l": int(em["steps"][i])},
                    "mean_tracking_error": float(em["mean_tracking_error"][i]),
                    "mean_tracking_error_true": float(em["mean_tracking_error_true"][i]),
                    "termination_reason": str(em["termination_reason"][i]),
                }
            self._restart(ended)
            self._drill[ended] = self._drill_steps > 0 and self._hard_now
        self._last_obs = obs
        self._integral = self._advance_integral(obs)
        out = self._observe(obs, self.runner.t, priv, self._integral)
        if self._drill_steps:
            cut = self._drill & ~done & (self.runner.steps >= self._drill_steps)
            if cut.any():
                out = self._end_drills(cut, out, done, infos)
        return out, reward, done, infos

    def _restart(self, rows: np.ndarray) -> None:
        """The shaping and feature state of episodes that start now in ``rows``: each from its
        own reset error (and a zero error integral)."""
        self._prev_err[rows] = np.linalg.norm(
            self.runner.rel[rows, 0:3] - self.runner.ref[rows, 0:3], axis=1)
        if self._integral is not None:
            self._integral[rows] = 0.0

    def _end_drills(self, cut: np.ndarray, out: np.ndarray, done: np.ndarray,
                    infos: list[dict[str, Any]]) -> np.ndarray:
        """Truncate the drills ``cut`` (their time is up): this step's observation becomes
        their terminal one, and each starts a new episode (drawn as any that starts now).
        ``done`` and ``infos`` are updated in place; the new observation is returned."""
        rows = np.flatnonzero(cut)
        for i in rows:
            infos[i] = {"terminal_observation": out[i].copy(), "TimeLimit.truncated": True,
                        "drill": True}  # (no "episode": drills stay out of the episode stats)
        done[rows] = True
        obs, _ = self.venv.reset(options={"reset_mask": cut})
        self._last_obs = obs
        self._touched[rows] = False
        self._restart(rows)
        if self._integral is not None:
            self._integral[rows] = self._advance_integral(obs)[rows]
        self._drill[rows] = self._hard_now
        priv = self._priv_now() if self.privileged else None
        return self._observe(obs, self.runner.t, priv, self._integral)

    def _final_progress(self, info: dict[str, Any]) -> np.ndarray:
        passed = info.get("rings_passed")
        return np.asarray(passed, dtype=np.float64) / 4.0 if passed is not None \
            else np.zeros(self.num_envs)

    def close(self) -> None:
        self.venv.close()

    def seed(self, seed: int | None = None) -> list[int | None]:
        if seed is not None:
            self._seed = seed
        return [None if seed is None else seed + i for i in range(self.num_envs)]

    # SB3's VecEnv interface for attribute access; the batched env has one set of attributes
    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        n = len(self._get_indices(indices))
        return [getattr(self.venv, attr_name)] * n

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *args: Any, indices: Any = None,
                   **kwargs: Any) -> list[Any]:
        return [getattr(self.venv, method_name)(*args, **kwargs)]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False] * len(self._get_indices(indices))

    def _get_indices(self, indices: Any) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        return [indices] if isinstance(indices, int) else list(indices)
