"""The one episode runner behind both env kinds: the single env is ``num_envs = 1``.

An :class:`EpisodeRunner` composes the truth (:class:`coni_gym.sim.world.World`), the onboard
sensors (:class:`coni_gym.sensors.Sensors`) and the task's batched hooks
(:class:`coni_gym.tasks.base.Task`), and keeps each env's episode statistics. One control step:

    normalised action -> clipped action and command -> world advanced -> measurements ->
    reference -> task.score (errors, reward terms, termination) -> observation -> statistics

and, for envs whose episode ends (terminated, or truncated at the episode length), the episode
metrics: the paper's (mean e_i from the estimate and the truth, failure) and the task's own.
Everything here works on arrays over envs; the Gymnasium shells only pick rows.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit, prange

from coni_gym._jit import batched
from coni_gym.sensors import Sensors, resolve_noise
from coni_gym.sim.contact import make_contact
from coni_gym.sim.profiles import make_sim_profile
from coni_gym.sim.world import World
from coni_gym.spec import (
    CONTROL_DT,
    GRAVITY,
    M_EFFORT,
    M_ERR_EST,
    M_ERR_TRUE,
    M_REWARD,
    M_TERM,
    N_METRICS,
    OBS_DIM,
    OBS_IMU,
    OBS_REF,
    OBS_REL,
    REL_DIM,
    REWARD_TERMS,
    TERM_NONE,
    TERM_REASONS,
    ActionLimits,
    RewardWeights,
    actions_to_commands,
    check_number,
    observation_bounds,
)
from coni_gym.targets import TargetProfile, make_target
from coni_gym.tasks.base import Task, parse_randomize

#: the keyword arguments every env takes besides its task's (DESIGN.md, public surface)
COMMON_KWARGS = ("target", "target_kwargs", "noise", "sim_profile", "randomize", "g", "n_substeps",
                 "reward_weights", "action_limits", "contact", "imu_frame")
_OBS_LOW, _OBS_HIGH = observation_bounds()
_REASONS = np.array(TERM_REASONS, dtype=object)


@njit(cache=True)
def _accumulate(metrics, active, max_steps, steps, sums, done, reward, terminated, truncated):
    """Episode sums of the active envs, and this step's reward, termination and truncation;
    returns whether any env's episode has ended (and awaits a reset)."""
    any_done = False
    for b in range(metrics.shape[0]):
        terminated[b] = truncated[b] = False
        reward[b] = 0.0
        if not active[b]:
            continue
        steps[b] += 1
        sums[b, 0] += metrics[b, M_ERR_EST]
        sums[b, 1] += metrics[b, M_ERR_TRUE]
        sums[b, 2] += metrics[b, M_EFFORT]
        sums[b, 3] += metrics[b, M_REWARD]
        reward[b] = metrics[b, M_REWARD]
        terminated[b] = metrics[b, M_TERM] != TERM_NONE
        truncated[b] = not terminated[b] and steps[b] >= max_steps
        if terminated[b] or truncated[b]:
            done[b] = True
    for b in range(metrics.shape[0]):
        any_done |= done[b]
    return any_done


@batched
def _observe(est, imu_filt, ref, metrics, active, lo, hi, obs):
    """The observation of every active env (all onboard: estimate, filtered IMU, reference),
    clipped into the observation box; zeros for a non-finite state."""
    for b in prange(est.shape[0]):
        if not active[b]:
            continue
        ok = True
        for i in range(10):
            if not (math.isfinite(est[b, i]) and math.isfinite(ref[b, i])):
                ok = False
        for i in range(6):
            if not math.isfinite(imu_filt[b, i]):
                ok = False
        if not ok:
            for i in range(obs.shape[1]):
                obs[b, i] = 0.0
            continue
        for i in range(REL_DIM):
            obs[b, OBS_REL + i] = est[b, i]
            obs[b, OBS_REF + i] = ref[b, i]
        for i in range(6):
            obs[b, OBS_IMU + i] = imu_filt[b, i]
        for i in range(obs.shape[1]):
            obs[b, i] = min(hi[i], max(lo[i], obs[b, i]))


_compile_notice_shown = False


def _compile_notice() -> None:
    """One line on stderr when numba has no cached build of the kernels yet (DESIGN.md,
    notices): the first use after an install or a change compiles for several seconds."""
    global _compile_notice_shown
    if _compile_notice_shown:
        return
    _compile_notice_shown = True
    import numba

    # numba keeps its on-disk cache beside the module, or under NUMBA_CACHE_DIR when set
    root = numba.config.CACHE_DIR
    marker = "runner._observe-*.nbi"
    found = (any(Path(root).rglob(marker)) if root
             else any((Path(__file__).resolve().parent / "__pycache__").glob(marker)))
    if not found:
        print("coni-gym: compiling the simulator kernels (first use on this machine: ~10 s; "
              "cached afterwards)", file=sys.stderr)


class EpisodeRunner:
    """``num_envs`` episodes of one task stepped together (see the module docstring).

    Args:
        task: the task, built for ``num_envs`` envs.
        num_envs: number of envs.
        target: a profile name or object for all envs, or a list with one per env (then
            ``target_kwargs`` may be a list too).
        target_kwargs: the profile's parameters (``v``, ``omega``, ...).
        noise: the sensor model: ``"paper"``, ``"none"``, ``"field"``, ``"authors-sim"`` or a dict
            (:func:`coni_gym.sensors.make_noise`); None (default): the sim profile's own model
            (``field`` brings one), else the paper's.
        sim_profile: ``"ideal"``, ``"realistic"``, ``"field"``, a YAML path or a dict.
        imu_frame: ``"world"`` feeds the accelerometer in W, an emulation of the authors'
            simulation (not physics); ``"target"`` the physical reading; None: the model's.
        randomize: per-episode draws (:func:`coni_gym.tasks.base.parse_randomize`).
        g: gravity (m/s^2). n_substeps: RK4 sub-steps a control period. imu_window: samples
            of the IMU's moving average. action_limits: the action map (a dict of ``t_min``,
            ``t_max``, ``w_max`` or :class:`~coni_gym.spec.ActionLimits`; the paper's by
            default). reward_weights: a dict or :class:`~coni_gym.spec.RewardWeights`.
            contact: the contact model's parameters (:class:`~coni_gym.sim.contact.ContactConfig`
            fields; ``configs/sim/contact.yaml`` by default).
        max_episode_steps: truncation length (steps); the task's own length when None.
    """

    def __init__(self, task: Task, num_envs: int = 1, target: Any = "circle",
                 target_kwargs: Any = None, noise: Any = None, sim_profile: Any = "ideal",
                 randomize: bool | dict[str, Any] | None = None, g: float = GRAVITY,
                 n_substeps: int = 2, imu_window: int = 10, action_limits: Any = None,
                 reward_weights: Any = None, max_episode_steps: int | None = None,
                 contact: Any = None, imu_frame: str | None = None) -> None:
        check_number("env", "num_envs", num_envs, 1, 1_000_000, integer=True)
        check_number("env", "n_substeps", n_substeps, 1, 100, integer=True)
        check_number("env", "imu_window", imu_window, 1, 1000, integer=True)
        check_number("env", "g", g, 0.0, 100.0, lo_open=True)
        self.task = task
        self.num_envs = B = int(num_envs)
        self.g, self.dt = float(g), CONTROL_DT
        self.targets = self._make_targets(target, target_kwargs, B)
        self.target = self.targets[0]
        self.target_kwargs = dict(self.target.kwargs)
        self.sim_profile = make_sim_profile(sim_profile)
        self.noise = resolve_noise(noise, self.sim_profile.sensor_model(), imu_frame)
        self.randomize = parse_randomize(randomize)
        self._target_ranges = {k: self.randomize[k] for k in ("v", "omega") if k in self.randomize}
        for k in self._target_ranges:
            for tb in self.targets:
                if k not in tb.kwargs:
                    raise ValueError(f"randomize[{k!r}] needs a target profile that takes {k!r}; "
                                     f"{tb.name!r} takes {list(tb.kwargs)}")
        self.limits = ActionLimits.from_any(action_limits)
        self.contact = make_contact(contact)
        self.reward_weights = RewardWeights.from_any(reward_weights)
        self.reward_array = self.reward_weights.as_array()
        if max_episode_steps is not None:
            check_number("env", "max_episode_steps", max_episode_steps, 1, 10_000_000,
                         integer=True)
        self.max_episode_steps = int(max_episode_steps or task.episode_steps(self.dt))
        _compile_notice()
        self.world = World(B, self.targets, self.sim_profile, self.g, self.dt, n_substeps,
                           self.contact)
        self.sensors = Sensors(B, self.noise, self.sim_profile.dropout, imu_window)
        self.hover_action = self.limits.to_action(np.array([self.g, 0.0, 0.0, 0.0]))
        self._lim = self.limits.as_array()
        self.ref = np.zeros((B, REL_DIM))
        self.cmd = np.zeros((B, 4))
        self.action = np.zeros((B, 4))
        self.metrics = np.zeros((B, N_METRICS))
        self.obs = np.zeros((B, OBS_DIM), dtype=np.float32)
        self.ep_steps = np.zeros(B, dtype=np.int64)
        self.ep_sums = np.zeros((B, 4))  # e_i (estimate), e_i (true), effort, return
        self.started = np.zeros(B, dtype=np.bool_)  # reset since construction
        self.done = np.zeros(B, dtype=np.bool_)  # the episode has ended, no reset since
        self._all = np.ones(B, dtype=np.bool_)
        self._all_started = self._any_done = False
        self._reward = np.zeros(B)
        self._terminated = np.zeros(B, dtype=np.bool_)
        self._truncated = np.zeros(B, dtype=np.bool_)
        self._observe = _observe.pick(B)
        # the task's own info entries and episode metrics, when it overrides the hooks
        self._task_info = type(task).step_info is not Task.step_info
        self._task_metrics = type(task).episode_metrics is not Task.episode_metrics

    @staticmethod
    def _make_targets(target: Any, target_kwargs: Any, n: int) -> list[TargetProfile]:
        if isinstance(target, list | tuple):  # one profile per env (names or objects)
            if len(target) != n:
                raise ValueError(f"target: a list needs one profile per env ({n}), got "
                                 f"{len(target)}")
            kws = (target_kwargs if isinstance(target_kwargs, list | tuple)
                   else [target_kwargs] * n)
            return [make_target(t, **dict(k or {})) for t, k in zip(target, kws, strict=True)]
        if target_kwargs is not None and not isinstance(target_kwargs, dict):
            raise ValueError(f"target_kwargs must be a dict of the profile's parameters, got "
                             f"{target_kwargs!r}")
        return [make_target(target, **dict(target_kwargs or {}))] * n

    # -- the step context the task's hooks read (coni_gym.tasks.base.StepContext) -----------------
    @property
    def t(self) -> np.ndarray:
        return self.world.t

    @property
    def steps(self) -> np.ndarray:
        return self.world.steps

    @property
    def rel(self) -> np.ndarray:
        return self.world.rel

    @property
    def drone(self) -> np.ndarray:
        return self.world.drone

    @property
    def target_state(self) -> np.ndarray:
        return self.world.target_state

    @property
    def est(self) -> np.ndarray:
        return self.sensors.est

    @property
    def imu_raw(self) -> np.ndarray:
        return self.sensors.imu_raw

    @property
    def imu_filt(self) -> np.ndarray:
        return self.sensors.imu_filt

    @property
    def target_profiles(self) -> list[TargetProfile]:
        """Each env's target profile this episode (``v``, ``omega`` as drawn)."""
        return self.world.target_profiles

    # -- episodes ------------------------------------------------------------------------------
    def reset(self, envs: np.ndarray, rngs: list[np.random.Generator],
              noise_rng: np.random.Generator) -> None:
        """Start new episodes in ``envs`` (indices) with per-env generators ``rngs``.

        Per-episode draws (random targets, randomised r, v, omega or dynamics) use each env's
        own generator, so an env's episode depends only on its own seed."""
        envs = np.asarray(envs, dtype=np.int64)
        if envs.size == 0:
            return
        mask = np.zeros(self.num_envs, dtype=np.bool_)
        mask[envs] = True
        self.task.reset_envs(envs, rngs)
        self.ref[envs] = self.task.reference_at(envs, np.zeros(envs.size))
        self.world.reset(envs, mask, rngs, self.ref[envs, 0:3], self._target_ranges,
                         self.randomize.get("dynamics", False))
        self.action[envs] = self.hover_action
        self.cmd[envs] = (self.g, 0.0, 0.0, 0.0)
        self.sensors.measure(self.world.rel, self.world.imu_exact, self.world.target_state,
                             self.world.latency, noise_rng, mask, reset=True)
        self.task.score(self, mask)
        self._observe(self.sensors.est, self.sensors.imu_filt, self.ref, self.metrics, mask,
                      _OBS_LOW, _OBS_HIGH, self.obs)
        self.ep_steps[envs] = 0
        self.ep_sums[envs] = 0.0
        self.started[envs] = True
        self.done[envs] = False
        self._all_started = bool(self.started.all())
        self._any_done = bool(self.done.any())

    def step(self, action: np.ndarray, noise_rng: np.random.Generator,
             active: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Advance the ``active`` envs (all by default) by one control period under the
        normalised ``action (B, 4)``; finite values outside [-1, 1] are clipped (every reward
        term reads the clipped action). Returns ``(reward, terminated, truncated)`` arrays (the
        runner's own, overwritten by the next step: copy them to keep them)."""
        act = self._all if active is None else active
        if not self._all_started and not self.started[act].all():
            raise RuntimeError("step() before reset(): call reset() first")
        if self._any_done and (act & self.done).any():
            bad = np.flatnonzero(act & self.done)
            raise RuntimeError(f"step() on an episode that has ended (env(s) "
                               f"{bad[:10].tolist()}): call reset() first")
        actions_to_commands(action, self._lim, self.action, self.cmd)
        self.world.step(self.cmd, act)
        self.sensors.measure(self.world.rel, self.world.imu_exact, self.world.target_state,
                             self.world.latency, noise_rng, act)
        if not self.task.static_reference:
            self.task.reference_now(self.world.t, self.ref)
        self.task.score(self, act)
        self._observe(self.sensors.est, self.sensors.imu_filt, self.ref, self.metrics, act,
                      _OBS_LOW, _OBS_HIGH, self.obs)
        self._any_done = _accumulate(self.metrics, act, self.max_episode_steps, self.ep_steps,
                                     self.ep_sums, self.done, self._reward, self._terminated,
                                     self._truncated)
        return self._reward, self._terminated, self._truncated

    # -- episode metrics -------------------------------------------------------------------------
    def _failed(self, envs: np.ndarray, term: np.ndarray) -> np.ndarray:
        mean_err = self.ep_sums[envs, 0] / np.maximum(self.ep_steps[envs], 1)
        return self.task.failed(envs, term, mean_err)

    def success_so_far(self) -> np.ndarray:
        """Per env: would the episode succeed if it ended now, untruncated? (final at its end)"""
        envs = np.arange(self.num_envs)
        term = self.metrics[:, M_TERM].astype(np.int64)
        return self.task.success(envs, self._failed(envs, term), term, self)

    def episode_metrics(self, b: int) -> dict[str, Any]:
        """The metrics of env ``b``'s episode as they stand now (JSON-ready Python values;
        final at the episode's end): the paper's and the task's own (NaN ones as None)."""
        steps = int(self.ep_steps[b])
        n = max(steps, 1)
        s_est, s_true, s_effort, ret = self.ep_sums[b].tolist()
        code = int(self.metrics[b, M_TERM])
        # the task's hooks take an env index and numpy scalars as well as arrays
        term = np.int64(code)
        failed = self.task.failed(b, term, np.float64(s_est / n))
        out: dict[str, Any] = {
            "steps": steps,
            "duration_s": steps * self.dt,
            "mean_tracking_error": s_est / n,
            "mean_tracking_error_true": s_true / n,
            "control_effort": s_effort / n,
            "return": ret,
            "terminated": code != TERM_NONE,
            "termination_reason": TERM_REASONS[code],
            "failed": bool(failed),
            "success": bool(self.task.success(b, failed, term, self)),
        }
        if self._task_metrics:
            for k, v in self.task.episode_metrics(b, self).items():
                x = v.item()
                out[k] = None if isinstance(x, float) and math.isnan(x) else x
        return out

    # -- info ------------------------------------------------------------------------------------
    def info(self, rows: int | slice = slice(None)) -> dict[str, Any]:
        """Every per-step ``info`` entry (DESIGN.md, frozen keys): for one env (``rows`` an
        int: Python floats and small arrays) or for all (``rows = slice(None)``: arrays over
        envs). One definition for both env kinds; nothing aliases the live state."""
        one = isinstance(rows, int | np.integer)
        se, w = self.sensors, self.world
        # one fresh copy of every array entry (the layout in _INFO_COLUMNS), then views into it
        if one:
            x = np.empty(_INFO_WIDTH)
            _gather_info_row(se.est, se.imu_filt, se.imu_raw, w.rel, self.ref, self.cmd,
                             w.drone, w.target_state, int(rows), x)
            m = self.metrics[rows].tolist()  # metric columns: one value each
            t: Any = float(self.world.t[rows])
            term = m[M_TERM]
            reason: Any = TERM_REASONS[int(term)]
        else:
            x = np.empty((self.num_envs, _INFO_WIDTH))
            _gather_info.pick(self.num_envs)(se.est, se.imu_filt, se.imu_raw, w.rel, self.ref,
                                             self.cmd, w.drone, w.target_state, x)
            m = self.metrics.T.copy()  # metric columns: one array each
            t = self.world.t.copy()
            term = m[M_TERM]
            reason = _REASONS[term.astype(np.int64)]
        v = {name: (x[a:b] if one else x[:, a:b]) for name, (a, b) in _INFO_COLUMNS.items()}
        info: dict[str, Any] = {
            "t": t,
            "tracking_error": m[M_ERR_EST],
            "tracking_error_true": m[M_ERR_TRUE],
            "rel_state": v["rel_state"],
            "rel_state_est": v["rel_state_est"],
            "imu": {"acc": v["imu_acc"], "gyro": v["imu_gyro"]},
            "imu_raw": {"acc": v["imu_raw_acc"], "gyro": v["imu_raw_gyro"]},
            "ref": v["ref"],
            "command": v["command"],
            "termination_reason": reason,
        }
        for name, col in REWARD_TERMS.items():
            info[f"reward_{name}"] = m[col]
        thrust = x[_THRUST_COLUMN] if one else x[:, _THRUST_COLUMN]
        info["world"] = {
            "drone": {"pos": v["drone_pos"], "vel": v["drone_vel"], "quat": v["drone_quat"],
                      "body_rate": v["drone_body_rate"],
                      "thrust": float(thrust) if one else thrust},
            "target": {"pos": v["target_pos"], "vel": v["target_vel"], "acc": v["target_acc"],
                       "quat": v["target_quat"], "omega": v["target_omega"],
                       "beta": v["target_beta"]},
        }
        if self._task_info:
            extra = self.task.step_info(np.atleast_1d(np.arange(self.num_envs)[rows]))
            for k, val in extra.items():
                info[k] = val[0].item() if one else val
        return info


# The info's array entries: where each lies in the row _gather_info_row writes (est, filtered
# IMU, raw IMU, relative truth, reference, command, drone state, target state, in that order).
_INFO_COLUMNS = {
    "rel_state_est": (0, 10), "imu_acc": (10, 13), "imu_gyro": (13, 16),
    "imu_raw_acc": (16, 19), "imu_raw_gyro": (19, 22), "rel_state": (22, 32), "ref": (32, 42),
    "command": (42, 46), "drone_pos": (46, 49), "drone_vel": (49, 52), "drone_quat": (52, 56),
    "drone_body_rate": (56, 59), "target_pos": (60, 63), "target_vel": (63, 66),
    "target_acc": (66, 69), "target_quat": (69, 73), "target_omega": (73, 76),
    "target_beta": (76, 79),
}
_THRUST_COLUMN = 59
_INFO_WIDTH = 79


@njit(cache=True, inline="always")
def _copy_row(src, b, out, start):
    for i in range(src.shape[1]):
        out[start + i] = src[b, i]
    return start + src.shape[1]


@njit(cache=True)
def _gather_info_row(est, imu_filt, imu_raw, rel, ref, cmd, drone, tgt, b, out):
    """Row ``b`` of the arrays the info reports, one after the other into ``out``."""
    k = _copy_row(est, b, out, 0)
    k = _copy_row(imu_filt, b, out, k)
    k = _copy_row(imu_raw, b, out, k)
    k = _copy_row(rel, b, out, k)
    k = _copy_row(ref, b, out, k)
    k = _copy_row(cmd, b, out, k)
    k = _copy_row(drone, b, out, k)
    _copy_row(tgt, b, out, k)


@batched
def _gather_info(est, imu_filt, imu_raw, rel, ref, cmd, drone, tgt, out):
    """:func:`_gather_info_row` for every env (``out`` (B, 79))."""
    for b in prange(est.shape[0]):
        _gather_info_row(est, imu_filt, imu_raw, rel, ref, cmd, drone, tgt, b, out[b])
