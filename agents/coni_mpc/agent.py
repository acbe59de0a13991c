"""CoNi-MPC as an agent: onboard measurements and the task's fixed reference in, action out.

Per control step (``act``): the relative estimate and the filtered IMU come from the
observation, the time from ``info["t"]``; the reference window from the task's pre-computed
reference, ``task.ref_window(t, N, dt)`` (no re-planning, as the paper insists); the warm start
is the previous solution shifted by one control period by interpolation; one Gauss-Newton SQP
step (real-time iteration) gives the command, mapped to the env's normalised action.

The input bounds and the action map are the env's action limits (one source,
:class:`coni_gym.spec.ActionLimits`): :meth:`ConiMPC.for_env` reads ``env.unwrapped.limits``.

Configuration errors (an unknown option, a number out of range, limits that are not
``ActionLimits``) raise ``ValueError``/``TypeError`` at construction. ``act`` never raises:
a malformed observation or ``info`` (``info["t"]`` None, a string, a list, NaN; an observation
of the wrong shape), a non-finite measurement, a QP failure, an exception in the solver or, in
real-time mode only, a step over the time budget applies the shifted previous solution (or the
hover command when there is none), and the reason is counted in ``agent.stats``
(``failure_counts``, keyed by :attr:`SolveStatus.label`).

Deterministic by default: no wall-clock time decides an action. The real-time mode
(``real_time=True`` for a budget of :data:`REAL_TIME_BUDGET_MS`, a number for another budget
in ms, or the ``time_budget_ms`` option) falls back when a solve is slower than the budget;
its episode statistics carry ``real_time: True``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from agents.coni_mpc.ocp import MpcConfig, load_mpc_config, u_ref_consistent
from agents.coni_mpc.solver import CasadiRTI, CompiledRTI, make_solver
from agents.coni_mpc.status import STAT_INDEX, SolverStats, SolveStatus
from coni_gym.spec import CONTROL_DT, GRAVITY, OBS_DIM, OBS_FIELDS, ActionLimits, check_number

_REL = slice(OBS_FIELDS["rel_pos"][0], OBS_FIELDS["rel_quat"][1])  # p, v, q_NB estimate
_IMU = slice(OBS_FIELDS["imu_acc"][0], OBS_FIELDS["imu_gyro"][1])  # filtered a_imu, Omega
_I_STATUS, _I_ITER = STAT_INDEX["status"], STAT_INDEX["qp_iterations"]
_I_TIME, _I_ACTIVE = STAT_INDEX["solve_time_s"], STAT_INDEX["active_any"]
_I_RICCATI = STAT_INDEX["riccati"]

#: ms, the time budget of ``real_time=True``
REAL_TIME_BUDGET_MS = 10.0
#: status code -> label (``agent.stats["status"]``)
STATUS_NAMES: dict[int, str] = {int(s): s.label for s in SolveStatus}
_OK = SolveStatus.OK


def _real_time_budget(cfg: MpcConfig, real_time: Any) -> MpcConfig:
    """``cfg`` with the time budget that ``real_time`` asks for (None: as configured)."""
    if real_time is None:
        return cfg
    if real_time is False:
        return replace(cfg, time_budget_ms=None)
    if real_time is True:
        return replace(cfg, time_budget_ms=cfg.time_budget_ms or REAL_TIME_BUDGET_MS)
    budget = check_number("coni_mpc", "real_time", real_time, 0.0, 1e6, lo_open=True)
    return replace(cfg, time_budget_ms=budget)


def _as_limits(limits: Any) -> ActionLimits:
    """``limits`` as a :class:`~coni_gym.spec.ActionLimits` (any object with ``t_min``,
    ``t_max``, ``w_max`` is taken, validated); None: the paper's."""
    if limits is None:
        return ActionLimits()
    if isinstance(limits, ActionLimits):
        return limits
    try:
        return ActionLimits(t_min=limits.t_min, t_max=limits.t_max, w_max=limits.w_max)
    except AttributeError:
        raise TypeError(f"limits must be a coni_gym.spec.ActionLimits, got {limits!r}") from None


class ConiMPC:
    """The paper's controller (section III-C) over :mod:`agents.coni_mpc.ocp`.

    Args: ``task`` (its ``ref_window`` gives the reference), ``limits`` (the env's
    :class:`~coni_gym.spec.ActionLimits`: input bounds and action map; the paper's by default),
    ``g``, ``control_dt`` (s between calls of ``act``), ``config`` (an :class:`MpcConfig`) or
    keyword overrides of ``configs/agents/coni_mpc.yaml``, and ``real_time`` (None: as
    configured, off by default; True: a :data:`REAL_TIME_BUDGET_MS` budget; a number: that
    budget in ms; False: off).
    """

    def __init__(self, task: Any, limits: ActionLimits | None = None, g: float = GRAVITY,
                 control_dt: float = CONTROL_DT, config: MpcConfig | None = None,
                 real_time: bool | float | None = None, **overrides: Any) -> None:
        if config is not None and overrides:
            raise TypeError("pass either config or keyword overrides, not both")
        if config is not None and not isinstance(config, MpcConfig):
            raise TypeError(f"config must be an MpcConfig, got {type(config).__name__}")
        cfg = config if config is not None else load_mpc_config(**overrides)
        self.config = cfg = _real_time_budget(cfg, real_time)
        limits = _as_limits(limits)
        if not callable(getattr(task, "ref_window", None)):
            raise TypeError(f"task must have ref_window(t, n, dt, env), got {task!r}")
        self.task = task
        self.limits = limits
        self.g = check_number("coni_mpc", "g", g, 0.0, 1e3, lo_open=True)
        self.control_dt = check_number("coni_mpc", "control_dt", control_dt, 0.0, 10.0,
                                       lo_open=True)
        self.solver: CompiledRTI | CasadiRTI = make_solver(cfg, limits.u_min, limits.u_max)
        self.N, self.nx = cfg.horizon_steps, cfg.nx
        self.u_hover = np.array([self.g, 0.0, 0.0, 0.0])
        self.u_idle = np.array([self.limits.t_min, 0.0, 0.0, 0.0])  # motors idle
        # the action map of ``limits.to_action`` without its per-call overhead (a test checks)
        self._a_scale = np.array([2.0 / (limits.t_max - limits.t_min), 1.0 / limits.w_max,
                                  1.0 / limits.w_max, 1.0 / limits.w_max])
        self._a_offset = np.array([limits.t_min, 0.0, 0.0, 0.0])
        self._ref_cache: tuple[np.ndarray, np.ndarray] | None = None
        self._env_index = 0
        self.reset()

    @classmethod
    def for_env(cls, env: Any, **overrides: Any) -> ConiMPC:
        """A controller for ``env``: its task's reference, its action limits (the MPC's input
        bounds and action map), gravity and control period."""
        base = env.unwrapped
        return cls(base.task, limits=base.limits, g=base.core.g, control_dt=base.dt, **overrides)

    @property
    def u_min(self) -> np.ndarray:
        """Lower input bounds ``[T_min, -w_max, -w_max, -w_max]`` of the solver."""
        return self.solver.u_min.copy()

    @property
    def u_max(self) -> np.ndarray:
        """Upper input bounds ``[T_max, w_max, w_max, w_max]`` of the solver."""
        return self.solver.u_max.copy()

    @property
    def real_time(self) -> bool:
        """Whether a wall-clock time budget can decide actions (off by default)."""
        return self.config.time_budget_ms is not None

    # -- agent interface ---------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> None:
        self._started = False
        self._ref_cache = None
        self.stats: dict[str, Any] = {
            "status": "ok", "last_solve_ms": 0.0, "last_step_ms": 0.0, "qp_iterations": 0,
            "steps": 0, "failures": 0, "fallbacks": 0,
            "failure_counts": {s.label: 0 for s in SolveStatus if s is not _OK},
            "active_bound_steps": 0,
            "riccati_steps": 0,  # steps whose QP had no bound active (solved by one recursion)
        }
        self._solve_ms: list[float] = []
        self._step_ms: list[float] = []
        self._active: list[bool] = []

    def act(self, obs: np.ndarray, info: dict[str, Any] | None = None) -> np.ndarray:
        """The action for ``obs`` at ``info["t"]`` (never raises; see the module docstring)."""
        t_start = time.perf_counter()
        try:
            return self._act(obs, info, t_start)
        except Exception:  # a last resort: act never raises mid-episode
            try:
                u = self._fallback()
                self._count(SolveStatus.EXCEPTION, 0.0, False, t_start)
            except Exception:  # even the bookkeeping failed: hover
                u = self.u_hover.copy()
            return self._to_action(u)

    def _act(self, obs: Any, info: Any, t_start: float) -> np.ndarray:
        if self.config.idle_on_touchdown and isinstance(info, dict) and info.get("touchdown"):
            self.stats["idle_steps"] = self.stats.get("idle_steps", 0) + 1
            return self._to_action(self.u_idle)
        s = self.solver
        t = self._time(info)
        solved = False
        if t is None:
            status = SolveStatus.MALFORMED_INPUT
        else:
            try:
                status = self._prepare(obs, info, t)  # x0, p, x_ref, u_ref of the solver
            except Exception:  # the task's reference (or a subclass's estimate) raised
                status = SolveStatus.EXCEPTION
        if status is _OK:
            if not self._started:
                s.reset(s.x0, self.u_hover)
            shift = self.control_dt / self.config.dt if self._started else 0.0
            try:
                status = s.step(shift, self.config.sqp_iterations)
                solved = True
            except Exception:  # the solver raised: treat as a failed step
                status = SolveStatus.EXCEPTION
        solve_ms = float(s.raw_stats[_I_TIME]) * 1e3 if solved else 0.0
        budget = self.config.time_budget_ms
        if status == _OK and budget is not None and solve_ms > budget:
            status = SolveStatus.TIME_BUDGET
            s.revert()  # a late solution is of no use: back to the shifted previous
        if status == _OK:
            u = s.u
            self._started = True
        else:
            u = self._fallback()
        self._count(status, solve_ms, solved, t_start)
        return self._to_action(u)

    def _to_action(self, u: np.ndarray) -> np.ndarray:
        action = (u - self._a_offset) * self._a_scale
        action[0] -= 1.0
        np.clip(action, -1.0, 1.0, out=action)
        return action.astype(np.float32)

    def _time(self, info: Any) -> float | None:
        """``info["t"]`` as a finite float; without ``info`` or ``"t"``, the step count times
        the control period; None when ``info`` or its ``"t"`` is malformed."""
        if info is None:
            return self.stats["steps"] * self.control_dt
        if not isinstance(info, Mapping):
            return None
        if "t" not in info:
            return self.stats["steps"] * self.control_dt
        t = info["t"]
        if isinstance(t, np.ndarray) and t.ndim == 0:
            t = t.item()
        if isinstance(t, bool) or not isinstance(t, int | float | np.integer | np.floating):
            return None
        t = float(t)
        return t if math.isfinite(t) else None

    @staticmethod
    def _observation(obs: Any) -> np.ndarray | None:
        """The observation as a float array of the env's shape, or None when malformed."""
        try:
            o = np.asarray(obs, dtype=float)
        except (TypeError, ValueError):
            return None
        return o if o.shape == (OBS_DIM,) else None

    def _prepare(self, obs: Any, info: Any, t: float) -> SolveStatus:
        """Fill the solver's x0, parameters and reference window from onboard measurements."""
        o = self._observation(obs)
        if o is None:
            return SolveStatus.MALFORMED_INPUT
        s = self.solver
        x0 = s.x0
        x0[0:10] = o[_REL]
        imu = o[_IMU]
        if not (math.isfinite(x0.sum()) and math.isfinite(imu.sum())):
            return SolveStatus.NON_FINITE_INPUT
        qn = math.sqrt(x0[6] ** 2 + x0[7] ** 2 + x0[8] ** 2 + x0[9] ** 2)
        if not qn > 1e-9:
            return SolveStatus.NON_FINITE_INPUT  # a zero quaternion is no attitude
        x0[6:10] /= qn
        if self.nx > 10:  # the paper's 19 states: Omega, beta (= 0), a_imu
            x0[10:13], x0[13:16], x0[16:19] = imu[3:6], 0.0, imu[0:3]
        s.p[:] = imu
        self._fill_reference(t, imu)
        if not (math.isfinite(s.xref.sum()) and math.isfinite(s.uref.sum())):
            return SolveStatus.NON_FINITE_INPUT
        return _OK

    def _count(self, status: int, solve_ms: float, solved: bool, t_start: float) -> None:
        s, st = self.solver, self.stats
        st["steps"] += 1
        label = STATUS_NAMES.get(int(status), str(int(status)))
        st["status"] = label
        st["last_solve_ms"] = solve_ms
        active = False
        if solved:
            st["qp_iterations"] = int(s.raw_stats[_I_ITER])
            active = bool(s.raw_stats[_I_ACTIVE])
            st["riccati_steps"] += s.raw_stats[_I_RICCATI] > 0
        st["active_bound_steps"] += active
        self._active.append(active)
        if status != _OK:
            st["failures"] += 1
            st["fallbacks"] += 1
            st["failure_counts"][label] = st["failure_counts"].get(label, 0) + 1
        self._solve_ms.append(solve_ms)
        step_ms = (time.perf_counter() - t_start) * 1e3
        st["last_step_ms"] = step_ms
        self._step_ms.append(step_ms)

    # -- helpers -----------------------------------------------------------------------------
    def _fill_reference(self, t: float, imu: np.ndarray) -> None:
        s, cfg = self.solver, self.config
        if self.task.static_reference and self._ref_cache is not None:
            xr, ur = self._ref_cache
        else:
            xr, ur = self.task.ref_window(t, n=self.N, dt=cfg.dt, env=self._env_index)
            if self.task.static_reference:
                self._ref_cache = (xr, ur)
        s.xref[:, 0:10] = xr
        if cfg.input_reference == "consistent":
            ur = u_ref_consistent(xr, ur, imu, self.g)
        s.uref[:] = ur

    def _fallback(self) -> np.ndarray:
        """The shifted previous solution's first input, or hover when there is none."""
        if not self._started:
            return self.u_hover.copy()
        _, U = self.solver.trajectory()
        u = U[0].copy()
        return u if np.all(np.isfinite(u)) else self.u_hover.copy()

    @property
    def solver_stats(self) -> SolverStats:
        """Named statistics of the solver's last step."""
        return self.solver.stats

    @property
    def predicted(self) -> dict[str, np.ndarray]:
        """The predicted horizon: states ``(N+1, nx)`` at ``t + k dt`` and inputs ``(N, 4)``."""
        X, U = self.solver.trajectory()
        return {"x": X.copy(), "u": U.copy(), "dt": self.config.dt}

    def episode_stats(self) -> dict[str, Any]:
        """Per-episode timing and failure counts (merged into evaluation results).
        ``real_time`` says whether a wall-clock budget could decide actions."""
        solve = np.array(self._solve_ms) if self._solve_ms else np.zeros(1)
        step = np.array(self._step_ms) if self._step_ms else np.zeros(1)
        return {
            "solve_time_ms": {"median": float(np.median(solve)),
                              "p99": float(np.percentile(solve, 99))},
            "step_time_ms": {"median": float(np.median(step)),
                             "p99": float(np.percentile(step, 99))},
            "mpc_failures": int(self.stats["failures"]),
            "mpc_failure_counts": {k: v for k, v in self.stats["failure_counts"].items() if v},
            "active_bound_share": float(np.mean(self._active)) if self._active else 0.0,
            "real_time": self.real_time,
            "time_budget_ms": self.config.time_budget_ms,
            "_solve_times_ms": solve,
            "_step_times_ms": step,
        }


__all__ = ["ConiMPC", "REAL_TIME_BUDGET_MS", "STATUS_NAMES", "SolveStatus"]
