"""What every task owns: its reference in N, its episode length, and its episode logic.

A task serves ``num_envs`` envs at once (per-env parameters as arrays). The episode runner
(:mod:`coni_gym.envs.runner`) calls, for all rows together:

* :meth:`Task.reset_envs` at the start of episodes (per-episode draws, counters);
* :meth:`Task.score` after every step: tracking errors, reward terms and termination into the
  per-step metrics (:class:`coni_gym.spec.Metric` columns), events of the task (rings passed, a
  touchdown) included;
* :meth:`Task.success` and :meth:`Task.episode_metrics` when episodes end, and
  :meth:`Task.step_info` for the task's per-step ``info`` entries.

The runner hands itself to these hooks as the step context (:class:`StepContext`): the true and
estimated relative states, the reference, the applied (clipped) action and command, the drone's
world state, the metrics array. Tasks never import the envs.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np
from numba import prange

from coni_gym import geometry as geo
from coni_gym._jit import batched
from coni_gym.sim.contact import target_contact
from coni_gym.spec import (
    FAILURE_THRESHOLD,
    M_EFFORT,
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
    REL_DIM,
    TERM_BOUNDS,
    TERM_GROUND,
    TERM_NONE,
    TERM_NONFINITE,
    RewardWeights,
    check_number,
)

#: steps of 10 ms of a task whose reference holds forever (15 s)
DEFAULT_EPISODE_STEPS = 1500


class StepContext(Protocol):
    """What the episode runner exposes to a task's hooks (arrays with the env axis first)."""

    num_envs: int
    g: float
    dt: float
    t: np.ndarray  # (B,) s
    steps: np.ndarray  # (B,) control steps of the episode so far
    rel: np.ndarray  # (B, 10) true relative state [p, v, q_NB]
    est: np.ndarray  # (B, 10) relative estimate
    ref: np.ndarray  # (B, 10) reference now
    drone: np.ndarray  # (B, 14) drone state in W
    action: np.ndarray  # (B, 4) normalised action as applied (clipped)
    cmd: np.ndarray  # (B, 4) command [T, w]
    hover_action: np.ndarray  # (4,) the normalised hover command
    metrics: np.ndarray  # (B, N_METRICS) this step's metrics, written by Task.score
    reward_weights: RewardWeights
    reward_array: np.ndarray  # reward_weights.as_array()


@batched
def score_step(rel, est, ref, drone, action, hover_action, cmd, g, w, track_scale, active,
               metrics):
    """The metrics every task shares, for every active env: the paper's e_i (estimate and
    true), the reward terms, and the generic terminations (non-finite state, the ground, the
    target's body, leaving the bubble). Skids on the pad are reported as a touchdown, with the
    crash penalty: a crash for every task but the landing, whose events decide what it means.

    Reward per step (all terms bounded, the sum never below ``alive - velocity - effort``, so
    ending an episode early never pays)::

        alive                                      while flying
        tracking * exp(-e_true / track_scale)      in (0, tracking]
        -velocity * min(|v - v_ref|, 5) / 5        in [-velocity, 0]
        -effort * |a - a_hover|^2 / 16             in [-effort, 0] (a: the clipped action)
        -crash                                     once, on a failure termination
    """
    for b in prange(rel.shape[0]):
        if not active[b]:
            continue
        m = metrics[b]
        finite = True
        for i in range(14):
            if not math.isfinite(drone[b, i]):
                finite = False
        e_est = 0.0
        e_true = 0.0
        e_vel = 0.0
        for i in range(3):
            e_est += (est[b, i] - ref[b, i]) ** 2
            e_true += (rel[b, i] - ref[b, i]) ** 2
            e_vel += (rel[b, 3 + i] - ref[b, 3 + i]) ** 2
        e_est, e_true, e_vel = math.sqrt(e_est), math.sqrt(e_true), math.sqrt(e_vel)
        effort = 0.0
        for i in range(4):
            effort += (action[b, i] - hover_action[i]) ** 2
        term = TERM_NONE
        if not finite:
            term = TERM_NONFINITE
        elif drone[b, 2] <= geo.SKID_OFFSET:
            term = TERM_GROUND
        else:
            contact = target_contact(rel[b, 0], rel[b, 1], rel[b, 2], rel[b, 6], rel[b, 7],
                                     rel[b, 8], rel[b, 9])
            if contact != TERM_NONE:
                term = contact
            elif rel[b, 0] ** 2 + rel[b, 1] ** 2 + rel[b, 2] ** 2 > geo.BUBBLE_RADIUS ** 2:
                term = TERM_BOUNDS
        if not finite:
            e_est = e_true = e_vel = 0.0
        m[M_ERR_EST], m[M_ERR_TRUE] = e_est, e_true
        m[M_R_ALIVE] = w[0]
        m[M_R_TRACK] = w[1] * math.exp(-e_true / track_scale)
        m[M_R_VEL] = -w[2] * min(e_vel, 5.0) / 5.0
        m[M_R_EFFORT] = -w[3] * effort / 16.0
        m[M_R_CRASH] = -w[4] if term != TERM_NONE else 0.0
        m[M_R_TASK] = 0.0  # task events (rings passed, a good touchdown) add to it
        if not finite:
            m[M_R_ALIVE] = m[M_R_TRACK] = m[M_R_VEL] = m[M_R_EFFORT] = 0.0
        m[M_REWARD] = m[M_R_ALIVE] + m[M_R_TRACK] + m[M_R_VEL] + m[M_R_EFFORT] + m[M_R_CRASH]
        m[M_TERM] = term
        # control effort in physical units: |u - [g, 0, 0, 0]|^2
        m[M_EFFORT] = (cmd[b, 0] - g) ** 2 + cmd[b, 1] ** 2 + cmd[b, 2] ** 2 + cmd[b, 3] ** 2


def parse_randomize(randomize: bool | dict[str, Any] | None) -> dict[str, Any]:
    """``randomize``: False/None (default), True (the sim profile's dynamics ranges), or a dict
    with keys ``dynamics`` (bool) and ``r``, ``v``, ``omega`` (``[low, high]``, drawn per
    episode). Returns ``{"dynamics": bool, "r": (lo, hi), ...}`` with only the given ranges."""
    if randomize is None or randomize is False:
        return {}
    if randomize is True:
        return {"dynamics": True}
    if not isinstance(randomize, dict):
        raise ValueError(f"randomize must be a bool or a dict with keys dynamics, r, v, omega; "
                         f"got {randomize!r}")
    valid = {"dynamics": None, "r": (0.0, 20.0), "v": (0.0, 10.0), "omega": (-5.0, 5.0)}
    bad = sorted(set(randomize) - set(valid))
    if bad:
        raise ValueError(f"unknown randomize key(s) {bad}; valid: {list(valid)}")
    dyn = randomize.get("dynamics", False)
    if not isinstance(dyn, bool | np.bool_):
        raise ValueError(f"randomize['dynamics'] must be true or false, got {dyn!r}")
    out: dict[str, Any] = {"dynamics": bool(dyn)}
    for k in ("r", "v", "omega"):
        if k in randomize:
            lo_hi = randomize[k]
            lo, hi = valid[k]
            if not isinstance(lo_hi, list | tuple) or len(lo_hi) != 2:
                raise ValueError(f"randomize[{k!r}] must be [low, high] within [{lo:g}, {hi:g}], "
                                 f"got {lo_hi!r}")
            for x in lo_hi:
                check_number("randomize", k, x, lo, hi)
            if lo_hi[0] > lo_hi[1]:
                raise ValueError(f"randomize[{k!r}] must be [low, high] with low <= high, "
                                 f"got {lo_hi!r}")
            out[k] = (float(lo_hi[0]), float(lo_hi[1]))
    return out


def check_window(n: Any, dt: Any) -> None:
    """The arguments of :meth:`Task.ref_window`: an integer ``n >= 1``, a finite ``dt > 0``."""
    if not (isinstance(n, int | np.integer) and n >= 1) or not (
            isinstance(dt, int | float) and math.isfinite(dt) and dt > 0):
        raise ValueError(f"ref_window needs an integer n >= 1 and a finite dt > 0, got "
                         f"n={n!r}, dt={dt!r}")


class Task:
    """A task for ``num_envs`` envs (see the module docstring for the hooks).

    Subclasses define :meth:`reference` (the state reference at given times) and may override
    :meth:`input_reference`, :meth:`duration`, the episode hooks and :attr:`margin_s`.
    """

    name: str = "task"
    #: True when the reference does not change with time (the runner then skips re-evaluating it)
    static_reference: bool = False
    #: s, episode time after the end of the reference (tasks with a plan)
    margin_s: float = 2.0
    #: m, length scale of the tracking reward term
    track_scale: float = 0.5
    #: what ``episode_metrics`` adds for this task, with a default for episodes without it
    extra_metrics: dict[str, Any] = {}

    def __init__(self, num_envs: int, g: float) -> None:
        self.num_envs = num_envs
        self._score_step = score_step.pick(num_envs)
        self.g = g

    # -- the reference -------------------------------------------------------------------------
    def reference(self, t: np.ndarray, env: int = 0) -> np.ndarray:
        """State reference ``(len(t), 10)`` for one env at times ``t``."""
        raise NotImplementedError

    def input_reference(self, t: np.ndarray, env: int = 0) -> np.ndarray:
        """Input reference ``(len(t), 4)``: the paper's hover input ``[g, 0, 0, 0]``."""
        u = np.zeros((np.size(t), 4))
        u[:, 0] = self.g
        return u

    def reference_now(self, t: np.ndarray, out: np.ndarray) -> None:
        """Write the current reference of every env, ``out (num_envs, 10)``, at times ``t``."""
        out[:] = self.reference_at(np.arange(self.num_envs), t)

    def reference_at(self, envs: np.ndarray, t: np.ndarray) -> np.ndarray:
        """References ``(len(envs), 10)`` of the given envs at their times ``t``."""
        out = np.empty((len(envs), REL_DIM))
        for i, (b, ti) in enumerate(zip(envs, t, strict=True)):
            out[i] = self.reference(np.array([ti]), int(b))[0]
        return out

    def ref_window(self, t: float, n: int = 20, dt: float = 0.1, env: int = 0,
                   ) -> tuple[np.ndarray, np.ndarray]:
        """The reference every agent reads: ``x_ref (n+1, 10)`` at ``t + k dt`` exactly
        (k = 0..n) and ``u_ref (n, 4)`` at ``t + k dt`` (k = 0..n-1)."""
        check_window(n, dt)
        times = t + dt * np.arange(n + 1)
        return self.reference(times, env), self.input_reference(times[:-1], env)

    def initial_rel_pos(self, env: int = 0) -> np.ndarray:
        """Where the drone starts: the reference's first point."""
        return self.reference(np.zeros(1), env)[0, 0:3]

    def duration(self, env: int = 0) -> float | None:
        """Length of the reference (s), or None when it holds forever."""
        return None

    def max_duration(self) -> float | None:
        """The longest reference any episode can have (s; randomised ones included)."""
        durs = [self.duration(b) for b in range(self.num_envs)]
        return None if durs[0] is None else max(durs)

    def episode_steps(self, dt: float) -> int:
        """The task's own episode length in control steps: 15 s for a reference that holds
        forever; the longest plan plus :attr:`margin_s` otherwise."""
        dur = self.max_duration()
        if dur is None:
            return DEFAULT_EPISODE_STEPS
        return int(math.ceil(round((dur + self.margin_s) / dt, 6)))

    # -- the episode hooks -----------------------------------------------------------------------
    def reset_envs(self, envs: np.ndarray, rngs: list[np.random.Generator]) -> None:
        """Per-episode draws (a randomised range, ...) and counters of ``envs``."""

    def score(self, ctx: StepContext, active: np.ndarray) -> None:
        """This step's metrics of the active envs: :func:`score_step`, then :meth:`events`."""
        self._score_step(
            ctx.rel, ctx.est, ctx.ref, ctx.drone, ctx.action, ctx.hover_action, ctx.cmd, ctx.g,
            ctx.reward_array, self.track_scale, active, ctx.metrics)
        self.events(ctx, active)

    def events(self, ctx: StepContext, active: np.ndarray) -> None:
        """Task events after a step (may set terminations and reward terms); none here."""

    # The episode hooks below take ``envs`` as an index array with arrays of the same length,
    # or as one env index with numpy scalars (the single env's fast path): write them with
    # numpy operations that work on both (``&``, ``|``, ``~`` on numpy bools, ``[..., k]``).
    def failed(self, envs: np.ndarray, term: np.ndarray, mean_err: np.ndarray) -> np.ndarray:
        """The paper's failure: an early termination or a mean e_i above 0.30 m."""
        return (term != TERM_NONE) | (mean_err > FAILURE_THRESHOLD)

    def success(self, envs: np.ndarray, failed: np.ndarray, term: np.ndarray,
                ctx: StepContext) -> np.ndarray:
        """Episode success of ``envs`` ending now: not failed, by default."""
        return np.logical_not(failed)  # (``~`` on a numpy scalar is several times slower)

    def episode_metrics(self, envs: np.ndarray, ctx: StepContext) -> dict[str, np.ndarray]:
        """The task's own episode metrics of ``envs`` (arrays); none by default."""
        return {}

    def step_info(self, envs: np.ndarray) -> dict[str, np.ndarray]:
        """The task's own per-step ``info`` entries of ``envs`` (an index array: arrays of
        the same length); none by default."""
        return {}
