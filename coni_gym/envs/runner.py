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
_REWARD_KEYS = tuple((f"reward_{name}", col) for name, col in REWARD_TERMS.items())
_TERM_CODES = tuple(np.int64(code) for code in range(len(TERM_REASONS)))  # (made once: 0.6 us each)


@njit(cache=True, inline="always")
def _observe_row(est, imu_filt, ref, lo, hi, b, obs):
    """Env ``b``'s observation (all onboard: estimate, filtered IMU, reference), clipped into
    the observation box; zeros for a non-finite state."""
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
        return
    for i in range(REL_DIM):
        obs[b, OBS_REL + i] = est[b, i]
        obs[b, OBS_REF + i] = ref[b, i]
    for i in range(6):
        obs[b, OBS_IMU + i] = imu_filt[b, i]
    for i in range(obs.shape[1]):
        obs[b, i] = min(hi[i], max(lo[i], obs[b, i]))


@batched
def _observe(est, imu_filt, ref, active, lo, hi, obs):
    """The observation of every active env (:func:`_observe_row`)."""
    for b in prange(est.shape[0]):
        if active[b]:
            _observe_row(est, imu_filt, ref, lo, hi, b, obs)


@batched
def _finish_step(est, imu_filt, ref, metrics, active, lo, hi, max_steps, steps, sums, done,
                 obs, reward, terminated, truncated):
    """The end of a step for the active envs: the observation (:func:`_observe_row`), the
    episode sums, and this step's reward, termination and truncation; returns whether any
    env's episode has ended (and awaits a reset)."""
    for b in prange(metrics.shape[0]):
        terminated[b] = truncated[b] = False
        reward[b] = 0.0
        if not active[b]:
            continue
        _observe_row(est, imu_filt, ref, lo, hi, b, obs)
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
    any_done = False
    for b in range(metrics.shape[0]):
        any_done |= done[b]
    return any_done


_compile_notice_shown = False
#: the start of the one stderr line of a first compile (tests tell it from an error line)
COMPILE_NOTICE = "coni-gym: compiling the simulator kernels"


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
        print(f"{COMPILE_NOTICE} (first use on this machine: ~10 s; cached afterwards)",
              file=sys.stderr)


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
        w, se = self.world, self.sensors
        self.t, self.steps, self.rel, self.drone = w.t, w.steps, w.rel, w.drone
        self.target_state = w.target_state
        self.est, self.imu_raw, self.imu_filt = se.est, se.imu_raw, se.imu_filt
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
        self._every = np.arange(B)  # every env's index, for the task's hooks
        self._all_started = self._any_done = False
        self._reward = np.zeros(B)
        self._terminated = np.zeros(B, dtype=np.bool_)
        self._truncated = np.zeros(B, dtype=np.bool_)
        self._observe = _observe.pick(B)
        self._finish_step = _finish_step.pick(B)
        self._snapshots_one: InfoSnapshots | None = None
        self._snapshots_all: InfoSnapshots | None = None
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
    # (``t``, ``steps``, ``rel``, ``drone``, ``target_state``, ``est``, ``imu_raw``, ``imu_filt``:
    # the world's and the sensors' own arrays, bound once in __init__, which is faster to read
    # each step than a property; neither ever replaces them)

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
        self._observe(self.sensors.est, self.sensors.imu_filt, self.ref, mask, _OBS_LOW,
                      _OBS_HIGH, self.obs)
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
        self._any_done = self._finish_step(
            self.sensors.est, self.sensors.imu_filt, self.ref, self.metrics, act, _OBS_LOW,
            _OBS_HIGH, self.max_episode_steps, self.ep_steps, self.ep_sums, self.done, self.obs,
            self._reward, self._terminated, self._truncated)
        return self._reward, self._terminated, self._truncated

    # -- episode metrics -------------------------------------------------------------------------
    def mean_error_so_far(self) -> np.ndarray:
        """Per env: the episode's mean e_i (the estimate's, the paper's metric) up to now."""
        return self.ep_sums[:, 0] / np.maximum(self.ep_steps, 1)

    def success_so_far(self) -> np.ndarray:
        """Per env: would the episode succeed if it ended now, untruncated? (final at its end)"""
        term = self.metrics[:, M_TERM].astype(np.int64)
        failed = self.task.failed(self._every, term, self.mean_error_so_far())
        return self.task.success(self._every, failed, term, self)

    def episode_metrics(self, b: int) -> dict[str, Any]:
        """The metrics of env ``b``'s episode as they stand now (JSON-ready Python values;
        final at the episode's end): the paper's and the task's own (NaN ones as None)."""
        # (Python scalars: the single env reports these every step, so no small arrays)
        out = self._episode_metrics(b, self.ep_steps.item(b), *self.ep_sums[b].tolist(),
                                    _TERM_CODES[int(self.metrics.item(b, M_TERM))])
        for k, v in out.items():  # numpy scalars (the flags, the task's own) to Python values
            if isinstance(v, np.generic | np.ndarray):
                x = v.item()
                out[k] = None if isinstance(x, float) and math.isnan(x) else x
        return out

    def episode_metrics_rows(self, rows: np.ndarray) -> dict[str, np.ndarray]:
        """:meth:`episode_metrics` of the envs ``rows`` (an index array) at once: one array
        per metric (NaN where the single env reports None)."""
        rows = np.asarray(rows, dtype=np.int64)
        return self._episode_metrics(rows, self.ep_steps[rows], *self.ep_sums[rows].T,
                                     self.metrics[rows, M_TERM].astype(np.int64))

    def _episode_metrics(self, b: Any, steps: Any, s_est: Any, s_true: Any, s_effort: Any,
                         ret: Any, term: Any) -> dict[str, Any]:
        """The one definition of the episode metrics: ``b`` an env index with scalars (the
        step count, the four episode sums, the termination code as a numpy integer), or an
        index array with arrays of the same length."""
        n = steps + (steps == 0)  # (max(steps, 1) for a number and an array alike)
        failed = self.task.failed(b, term, s_est / n)
        out: dict[str, Any] = {
            "steps": steps,
            "duration_s": steps * self.dt,
            "mean_tracking_error": s_est / n,
            "mean_tracking_error_true": s_true / n,
            "control_effort": s_effort / n,
            "return": ret,
            "terminated": term != TERM_NONE,
            "termination_reason": _REASONS[term],
            "failed": failed,
            "success": self.task.success(b, failed, term, self),
        }
        if self._task_metrics:
            out.update(self.task.episode_metrics(b, self))
        return out

    # -- info ------------------------------------------------------------------------------------
    def info(self, rows: int | slice = slice(None)) -> dict[str, Any]:
        """Every per-step ``info`` entry (DESIGN.md, frozen keys): for one env (``rows`` an
        int: Python floats and small arrays) or for all (``rows = slice(None)``: arrays over
        envs). One definition for both env kinds; nothing aliases the live state."""
        one = isinstance(rows, int | np.integer)
        se, w = self.sensors, self.world
        # one snapshot of every array entry (the layout in _INFO_COLUMNS), then views into it
        if one:
            if self._snapshots_one is None:
                self._snapshots_one = InfoSnapshots(_INFO_WIDTH)
            x, views = self._snapshots_one.take()
            _gather_info_row(se.est, se.imu_filt, se.imu_raw, w.rel, self.ref, self.cmd,
                             w.drone, w.target_state, int(rows), x)
            m = self.metrics[rows].tolist()  # metric columns: one value each
            t: Any = self.world.t.item(rows)
            term = m[M_TERM]
            reason: Any = TERM_REASONS[int(term)]
            thrust: Any = float(x[_THRUST_COLUMN])
        else:
            if self._snapshots_all is None:
                self._snapshots_all = InfoSnapshots((self.num_envs, _INFO_WIDTH))
            x, views = self._snapshots_all.take()
            _gather_info.pick(self.num_envs)(se.est, se.imu_filt, se.imu_raw, w.rel, self.ref,
                                             self.cmd, w.drone, w.target_state, x)
            m = self.metrics.T.copy()  # metric columns: one array each
            t = self.world.t.copy()
            term = m[M_TERM]
            reason = _REASONS[term.astype(np.int64)]
            thrust = x[:, _THRUST_COLUMN]  # (a view of the snapshot: it holds the buffer)
        (est, imu_acc, imu_gyro, raw_acc, raw_gyro, rel, ref, command, d_pos, d_vel, d_quat,
         d_rate, t_pos, t_vel, t_acc, t_quat, t_omega, t_beta) = views
        info: dict[str, Any] = {
            "t": t,
            "tracking_error": m[M_ERR_EST],
            "tracking_error_true": m[M_ERR_TRUE],
            "rel_state": rel,
            "rel_state_est": est,
            "imu": {"acc": imu_acc, "gyro": imu_gyro},
            "imu_raw": {"acc": raw_acc, "gyro": raw_gyro},
            "ref": ref,
            "command": command,
            "termination_reason": reason,
        }
        for key, col in _REWARD_KEYS:
            info[key] = m[col]
        info["world"] = {
            "drone": {"pos": d_pos, "vel": d_vel, "quat": d_quat, "body_rate": d_rate,
                      "thrust": thrust},
            "target": {"pos": t_pos, "vel": t_vel, "acc": t_acc, "quat": t_quat,
                       "omega": t_omega, "beta": t_beta},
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
#: snapshots an info pool keeps for reuse: a training loop holds the last step's info while it
#: asks for the next one (its own variable, SB3's ``buf_infos``), so two are busy at most
INFO_SNAPSHOTS = 4


def _refcounts(x: np.ndarray, views: tuple[np.ndarray, ...]) -> list[int]:
    return list(map(sys.getrefcount, (x, *views)))


class InfoSnapshots:
    """The snapshot arrays behind the info: a buffer of ``shape`` and its views, one per
    array entry of :data:`_INFO_COLUMNS` (along the last axis).

    The info promises arrays that nothing else aliases: every step's are fresh to whoever
    reads them. Making 18 numpy views a step is most of the info's cost (about 0.25 us
    each on these cores), so a snapshot is reused once no one holds its buffer, any of
    its views or a view of them any more: CPython's reference counts say so exactly, so
    reusing one cannot change an array a caller kept. A caller that keeps every info gets
    a new snapshot every step (as without the pool)."""

    def __init__(self, shape: int | tuple[int, ...], size: int = INFO_SNAPSHOTS) -> None:
        self.shape, self.size = shape, size
        self._pool: list[list[Any]] = []  # [buffer, views, reference counts when free]
        self._oldest = 0

    def take(self) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """A buffer and its views that no one else holds (to be filled by the caller)."""
        for x, views, free in self._pool:
            # (the first view is in every info's top level: a quick test for a kept info)
            if sys.getrefcount(views[0]) == free[0] and _refcounts(x, views) == free[1]:
                return x, views
        x = np.empty(self.shape)
        views = tuple(x[..., a:b] for a, b in _INFO_COLUMNS.values())
        entry = [x, views, None]
        if len(self._pool) < self.size:
            self._pool.append(entry)
        else:  # all held: replace the oldest (its arrays stay with whoever holds them)
            self._pool[self._oldest] = entry
            self._oldest = (self._oldest + 1) % self.size
        entry[2] = (sys.getrefcount(views[0]), _refcounts(x, views))
        return x, views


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
