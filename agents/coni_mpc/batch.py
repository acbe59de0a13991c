"""CoNi-MPC and the world-frame MPC for many episodes at once: one C call solves every QP.

Sweeps and benchmarks run hundreds of episodes of the same task side by side in one vector env
(``coni_gym.experiments.batch``). Per control step, :class:`BatchConiMPC` reads all rows of the
observation, fills one :class:`~agents.coni_mpc.solver.BatchedRTI` and steps every solver in one
compiled call, so the per-step Python around a solve is paid once per batch instead of once per
episode.

**Row for row the same controller.** Each row has a solver handle of its own and goes through
exactly the steps of :class:`agents.coni_mpc.ConiMPC` (:class:`agents.world_mpc.WorldMPC`):
the same estimate handling, reference window, warm start, statuses, fallbacks and action map,
in the same floating-point operations, so an episode run in a batch gives the numbers it gives
alone (tests check every metric for equality) and never depends on the other rows or on the
batch size. What a batch cannot do is decide by wall-clock time: a time budget (real-time mode)
is refused here; such runs use the single agents.

Interface (arrays over the batch's rows, ``active`` a bool mask of the rows still running):
``reset(rows, seeds)``, ``act(obs (B, OBS_DIM), info, active) -> actions (B, 4)`` where ``info``
is the vector env's batched info (``info["t"]`` (B,), and ``info["world"]`` for the world MPC),
and ``episode_stats(b)`` (the single agent's ``episode_stats()`` for row ``b``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from agents.coni_mpc.agent import _as_limits, _real_time_budget
from agents.coni_mpc.ocp import MpcConfig, load_mpc_config, u_ref_consistent
from agents.coni_mpc.solver import BatchedRTI
from agents.coni_mpc.status import STAT_INDEX, SolveStatus
from coni_gym.spec import (
    CONTROL_DT,
    GRAVITY,
    IDLE_ACTION,
    OBS_DIM,
    OBS_FIELDS,
    ActionLimits,
    check_number,
)

_REL = slice(OBS_FIELDS["rel_pos"][0], OBS_FIELDS["rel_quat"][1])
_IMU = slice(OBS_FIELDS["imu_acc"][0], OBS_FIELDS["imu_gyro"][1])
_I_ITER, _I_TIME, _I_ACTIVE = (STAT_INDEX[k] for k in ("qp_iterations", "solve_time_s",
                                                        "active_any"))
_OK = int(SolveStatus.OK)
_LABELS = {int(s): s.label for s in SolveStatus}


class BatchConiMPC:
    """CoNi-MPC for ``num_envs`` episodes stepped together (see the module docstring).

    Args as :class:`agents.coni_mpc.ConiMPC` (``task`` is the vector env's task: row ``b``
    reads ``task.ref_window(t, n, dt, env=b)``), plus ``num_envs``. A configuration with a time
    budget, or one whose solver would not be the compiled one, is a ``ValueError``
    (:func:`batch_supported` tells beforehand)."""

    def __init__(self, task: Any, num_envs: int, limits: ActionLimits | None = None,
                 g: float = GRAVITY, control_dt: float = CONTROL_DT,
                 config: MpcConfig | None = None, real_time: bool | float | None = None,
                 **overrides: Any) -> None:
        if config is not None and overrides:
            raise TypeError("pass either config or keyword overrides, not both")
        cfg = config if config is not None else load_mpc_config(**overrides)
        self.config = cfg = _real_time_budget(cfg, real_time)
        if cfg.time_budget_ms is not None:
            raise ValueError("coni_mpc: a batch is deterministic and takes no time budget "
                             "(real-time runs use the single agent)")
        if cfg.backend == "casadi":
            raise ValueError("coni_mpc: a batch needs the compiled solver (backend 'casadi' "
                             "runs with the single agent)")
        self.limits = limits = _as_limits(limits)
        if not callable(getattr(task, "ref_window", None)):
            raise TypeError(f"task must have ref_window(t, n, dt, env), got {task!r}")
        self.task = task
        self.num_envs = B = int(check_number("coni_mpc", "num_envs", num_envs, 1, 1_000_000,
                                             integer=True))
        self.g = check_number("coni_mpc", "g", g, 0.0, 1e3, lo_open=True)
        self.control_dt = check_number("coni_mpc", "control_dt", control_dt, 0.0, 10.0,
                                       lo_open=True)
        self.N, self.nx = cfg.horizon_steps, cfg.nx
        self.u_hover = np.array([self.g, 0.0, 0.0, 0.0])
        self.solver = BatchedRTI(cfg, limits.u_min, limits.u_max, B, self.u_hover)
        self._a_scale = np.array([2.0 / (limits.t_max - limits.t_min), 1.0 / limits.w_max,
                                  1.0 / limits.w_max, 1.0 / limits.w_max])
        self._a_offset = np.array([limits.t_min, 0.0, 0.0, 0.0])
        self.started = np.zeros(B, dtype=np.bool_)
        self._ref_filled = np.zeros(B, dtype=np.bool_)
        self._steps = np.zeros(B, dtype=np.int64)
        self._cap = 0
        self._solve_ms = np.zeros((B, 0))
        self._step_ms = np.zeros((B, 0))
        self._active_steps = np.zeros((B, 0), dtype=np.bool_)
        self._failure_counts: list[dict[str, int]] = [{} for _ in range(B)]
        self._status = np.zeros(B, dtype=np.int64)
        self.reset()

    @classmethod
    def for_vector_env(cls, env: Any, **overrides: Any) -> BatchConiMPC:
        """A batch for a coni-gym vector env: its task, action limits, gravity, period."""
        base = env.unwrapped
        return cls(base.task, base.num_envs, limits=base.limits, g=base.runner.g,
                   control_dt=base.dt, **overrides)

    @property
    def real_time(self) -> bool:
        return False

    # -- episodes ------------------------------------------------------------------------------
    def reset(self, rows: Any = None, seeds: Any = None) -> None:
        """Start new episodes in ``rows`` (all by default); ``seeds``: one per row (or None)."""
        rows = np.arange(self.num_envs) if rows is None else np.asarray(rows, dtype=np.int64)
        self.started[rows] = False
        self._ref_filled[rows] = False
        self._steps[rows] = 0
        for b in rows:
            self._failure_counts[int(b)] = {}

    def _grow(self) -> None:
        cap = max(256, 2 * self._cap)
        B = self.num_envs
        for name, dtype in (("_solve_ms", float), ("_step_ms", float),
                            ("_active_steps", np.bool_)):
            old = getattr(self, name)
            new = np.zeros((B, cap), dtype=dtype)
            new[:, :old.shape[1]] = old
            setattr(self, name, new)
        self._cap = cap

    # -- one control step ---------------------------------------------------------------------
    def act(self, obs: np.ndarray, info: Mapping[str, Any], active: np.ndarray | None = None,
            ) -> np.ndarray:
        """Actions ``(B, 4)`` (float32) of the ``active`` rows (zeros elsewhere)."""
        t_start = time.perf_counter()
        B = self.num_envs
        active = np.ones(B, dtype=np.bool_) if active is None else np.asarray(active, np.bool_)
        o = np.asarray(obs, dtype=float)
        if o.shape != (B, OBS_DIM):
            raise ValueError(f"obs must have shape ({B}, {OBS_DIM}), got {o.shape}")
        t = np.asarray(info["t"], dtype=float).reshape(B)
        status = np.full(B, _OK, dtype=np.int64)
        # landing: rows whose skids are down idle their motors, no solve (ConiMPC._act)
        idle = np.zeros(B, dtype=np.bool_)
        if self.config.idle_on_touchdown and isinstance(info, Mapping) and "touchdown" in info:
            idle = active & np.asarray(info["touchdown"], dtype=np.bool_).reshape(B)
            active = active & ~idle
        ok = self._prepare(o, info, t, active, status)
        s = self.solver
        s.mode[:] = BatchedRTI.SKIP
        s.mode[ok & ~self.started] = BatchedRTI.FIRST
        s.mode[ok & self.started] = BatchedRTI.NEXT
        s.step(self.control_dt / self.config.dt, self.config.sqp_iterations)
        solved = ok
        status[solved] = s.status[solved]
        good = solved & (status == _OK)
        u = s.u.copy()
        # fallback (ConiMPC._fallback): hover before the first solve, else the guess's first
        # input (the C call leaves it in u for a failed or skipped row)
        bad = active & ~good
        if bad.any():
            hover = bad & ~self.started
            fin = np.isfinite(u).all(axis=1)
            u[hover | (bad & ~fin)] = self.u_hover
        self.started |= good
        action = (u - self._a_offset) * self._a_scale
        action[:, 0] -= 1.0
        np.clip(action, -1.0, 1.0, out=action)
        action[~active] = 0.0
        action[idle] = IDLE_ACTION  # ConiMPC.u_idle's action
        self._count(status, solved, active, t_start)
        return action.astype(np.float32)

    def _prepare(self, o: np.ndarray, info: Mapping[str, Any], t: np.ndarray,
                 active: np.ndarray, status: np.ndarray) -> np.ndarray:
        """Fill the solver rows from the observations; returns the rows ready to solve and
        writes the others' status (ConiMPC._prepare, row by row)."""
        s = self.solver
        x = o[:, _REL]
        imu = o[:, _IMU]
        ok = active & np.isfinite(t)
        status[active & ~np.isfinite(t)] = SolveStatus.MALFORMED_INPUT
        fin = np.isfinite(x).all(axis=1) & np.isfinite(imu).all(axis=1)
        qn = np.sqrt(x[:, 6] ** 2 + x[:, 7] ** 2 + x[:, 8] ** 2 + x[:, 9] ** 2)
        bad = ok & ~(fin & (qn > 1e-9))
        status[bad] = SolveStatus.NON_FINITE_INPUT
        ok &= ~bad
        rows = np.flatnonzero(ok)
        s.x0[rows, 0:10] = x[rows]
        s.x0[rows, 6:10] /= qn[rows, None]
        if self.nx > 10:
            s.x0[rows, 10:13] = imu[rows, 3:6]
            s.x0[rows, 13:16] = 0.0
            s.x0[rows, 16:19] = imu[rows, 0:3]
        s.p[rows] = imu[rows]
        ok &= self._fill_references(rows, t, imu, status)
        return ok

    def _fill_references(self, rows: np.ndarray, t: np.ndarray, imu: np.ndarray,
                         status: np.ndarray) -> np.ndarray:
        s, cfg, task = self.solver, self.config, self.task
        ok = np.ones(self.num_envs, dtype=np.bool_)
        static = bool(task.static_reference)
        consistent = cfg.input_reference == "consistent"
        for b in rows:
            b = int(b)
            if static and self._ref_filled[b] and not consistent:
                continue
            try:
                xr, ur = task.ref_window(float(t[b]), n=self.N, dt=cfg.dt, env=b)
                s.xref[b, :, 0:10] = xr
                if consistent:
                    ur = u_ref_consistent(xr, ur, imu[b], self.g)
                s.uref[b] = ur
            except Exception:  # the task's reference raised: as ConiMPC does
                status[b] = SolveStatus.EXCEPTION
                ok[b] = False
                continue
            if not (math.isfinite(s.xref[b].sum()) and math.isfinite(s.uref[b].sum())):
                status[b] = SolveStatus.NON_FINITE_INPUT
                ok[b] = False
                continue
            self._ref_filled[b] = True
        return ok

    def _count(self, status: np.ndarray, solved: np.ndarray, active: np.ndarray,
               t_start: float) -> None:
        rows = np.flatnonzero(active)
        if rows.size == 0:
            return
        if int(self._steps[rows].max()) >= self._cap:
            self._grow()
        k = self._steps[rows]
        st = self.solver.raw_stats
        self._solve_ms[rows, k] = np.where(solved[rows], st[rows, _I_TIME] * 1e3, 0.0)
        self._active_steps[rows, k] = solved[rows] & (st[rows, _I_ACTIVE] != 0)
        # the batch's wall time, shared by its rows: the cost of one row's control step
        self._step_ms[rows, k] = (time.perf_counter() - t_start) * 1e3 / rows.size
        self._steps[rows] += 1
        self._status[rows] = status[rows]
        for b in rows[status[rows] != _OK]:
            label = _LABELS.get(int(status[b]), str(int(status[b])))
            fc = self._failure_counts[int(b)]
            fc[label] = fc.get(label, 0) + 1

    def episode_stats(self, b: int) -> dict[str, Any]:
        """Row ``b``'s episode statistics, as :meth:`agents.coni_mpc.ConiMPC.episode_stats`
        (``step_time_ms``: the batch's step time divided among its running rows)."""
        n = int(self._steps[b])
        solve = self._solve_ms[b, :n].copy() if n else np.zeros(1)
        step = self._step_ms[b, :n].copy() if n else np.zeros(1)
        fc = self._failure_counts[b]
        return {
            "solve_time_ms": {"median": float(np.median(solve)),
                              "p99": float(np.percentile(solve, 99))},
            "step_time_ms": {"median": float(np.median(step)),
                             "p99": float(np.percentile(step, 99))},
            "mpc_failures": int(sum(fc.values())),
            "mpc_failure_counts": {k: v for k, v in fc.items() if v},
            "active_bound_share": float(np.mean(self._active_steps[b, :n])) if n else 0.0,
            "real_time": False,
            "time_budget_ms": None,
            "_solve_times_ms": solve,
            "_step_times_ms": step,
        }


# -- the world-frame MPC --------------------------------------------------------------------
class BatchWorldMPC(BatchConiMPC):
    """:class:`agents.world_mpc.WorldMPC` for ``num_envs`` episodes (see the module docstring):
    each row has its own estimate generator (seeded by ``reset``), drift, latency buffer and
    dropout, and computes its re-planned world-frame reference with the single agent's
    operations on arrays over the rows.

    ``sensor_source(b)`` returns row ``b``'s sensor model of the current episode (as the single
    env's ``sensor_model()``); the other arguments are :class:`agents.world_mpc.WorldMPC`'s."""

    def __init__(self, task: Any, num_envs: int, motion_model: str = "constant-turn-rate",
                 estimate_noise: Any = None, drift: float = 0.0,
                 latency_steps: int | None = None, dropout: float | None = None,
                 seed: int | None = None,
                 sensor_source: Callable[[int], dict[str, Any]] | None = None,
                 **kwargs: Any) -> None:
        from agents.world_mpc import MAX_LATENCY_STEPS, MOTION_MODELS, _noise_sigmas

        if motion_model not in MOTION_MODELS:
            raise ValueError(f"world_mpc: unknown motion_model {motion_model!r}; valid: "
                             f"{', '.join(MOTION_MODELS)}")
        self.motion_model = motion_model
        self.sigma = _noise_sigmas("paper" if estimate_noise is None else estimate_noise)
        self.drift = check_number("world_mpc", "drift", drift, 0.0, 10.0)
        self._max_latency = MAX_LATENCY_STEPS
        self._fixed_latency = None if latency_steps is None else int(check_number(
            "world_mpc", "latency_steps", latency_steps, 0, MAX_LATENCY_STEPS, integer=True))
        self._fixed_dropout = None if dropout is None else check_number(
            "world_mpc", "dropout", dropout, 0.0, 0.999999)
        if seed is not None:
            check_number("world_mpc", "seed", seed, 0, 2**63 - 1, integer=True)
        self._seed = seed
        self._sensor_source = sensor_source
        super().__init__(task, num_envs, **kwargs)
        if self.nx != 10:
            raise ValueError(f"world_mpc: the world-frame MPC uses the 10-state model "
                             f"(model: relative10), got model {self.config.model!r}")
        self._k = np.arange(self.N + 1) * self.config.dt

    @classmethod
    def for_vector_env(cls, env: Any, sensor_source: Callable[[int], dict[str, Any]]
                       | None = None, **overrides: Any) -> BatchWorldMPC:
        """A batch for a coni-gym vector env; ``sensor_source(b)``: row ``b``'s sensor model
        (the estimate noise follows row 0's unless ``estimate_noise`` is given)."""
        base = env.unwrapped
        if sensor_source is not None and overrides.get("estimate_noise") is None:
            overrides["estimate_noise"] = dict(sensor_source(0)["noise"])
        return cls(base.task, base.num_envs, limits=base.limits, g=base.runner.g,
                   control_dt=base.dt, sensor_source=sensor_source, **overrides)

    def reset(self, rows: Any = None, seeds: Any = None) -> None:
        super().reset(rows, seeds)
        B = self.num_envs
        if not hasattr(self, "_rngs"):
            self._rngs: list[np.random.Generator] = [np.random.default_rng(self._seed)
                                                     for _ in range(B)]
            self._drift = np.zeros((B, 2, 3))
            self._latency = np.zeros(B, dtype=np.int64)
            self._dropout = np.zeros(B)
            self._have_ring = np.zeros(B, dtype=np.bool_)
            self._ring = np.zeros((B, self._max_latency + 1, 23))
            self._ring_pos = np.zeros(B, dtype=np.int64)
            self._est = np.zeros((B, 23))
            self._xr_n = np.zeros((B, self.N + 1, 10))  # each row's reference window in N
        rows = np.arange(B) if rows is None else np.asarray(rows, dtype=np.int64)
        seeds = [None] * len(rows) if seeds is None else list(seeds)
        for b, sd in zip(rows, seeds, strict=True):
            b = int(b)
            self._rngs[b] = np.random.default_rng(sd if sd is not None else self._seed)
            self._drift[b] = 0.0
            self._have_ring[b] = False
            self._latency[b] = self._fixed_latency or 0
            self._dropout[b] = self._fixed_dropout or 0.0

    def _episode_sensor_model(self, b: int) -> None:
        model: dict[str, Any] = {}
        if self._sensor_source is not None and (self._fixed_latency is None or
                                                self._fixed_dropout is None):
            model = self._sensor_source(b)
        lat = self._fixed_latency if self._fixed_latency is not None else \
            model.get("latency_steps", 0)
        self._latency[b] = int(min(max(int(lat), 0), self._max_latency))
        drop = self._fixed_dropout if self._fixed_dropout is not None else \
            model.get("dropout", 0.0)
        self._dropout[b] = float(min(max(float(drop), 0.0), 0.999999))

    def _prepare(self, o: np.ndarray, info: Mapping[str, Any], t: np.ndarray,
                 active: np.ndarray, status: np.ndarray) -> np.ndarray:
        from coni_gym.dynamics import quat_from_rotvec, quat_mul

        B = self.num_envs
        w = info.get("world") if isinstance(info, Mapping) else None
        if not isinstance(w, Mapping):
            status[active] = SolveStatus.MALFORMED_INPUT
            return np.zeros(B, dtype=np.bool_)
        d, tg = w["drone"], w["target"]
        m = np.empty((B, 23))
        for sl, src, key in ((slice(0, 3), d, "pos"), (slice(3, 6), d, "vel"),
                             (slice(6, 10), d, "quat"), (slice(10, 13), tg, "pos"),
                             (slice(13, 16), tg, "vel"), (slice(16, 20), tg, "quat"),
                             (slice(20, 23), tg, "omega")):
            m[:, sl] = np.asarray(src[key], dtype=float).reshape(B, -1)
        rows = np.flatnonzero(active)
        for b in rows:
            if not self._have_ring[b]:
                self._episode_sensor_model(int(b))
        # the estimate noise, each row from its own generator in the single agent's order
        sig = self.sigma
        noisy = any(sig.values())
        z = np.zeros((B, 15))
        z2 = np.zeros((B, 6))
        step = self.drift * math.sqrt(self.control_dt)
        for b in rows:
            rng = self._rngs[b]
            if self.drift > 0:
                self._drift[b] += step * rng.standard_normal((2, 3))
            if noisy:
                z[b] = rng.standard_normal(15)
                z2[b] = rng.standard_normal(6)
        if noisy:
            m[:, 0:3] += sig["pos"] * z[:, 0:3]
            m[:, 3:6] += sig["vel"] * z[:, 3:6]
            m[:, 6:10] = quat_mul(m[:, 6:10], quat_from_rotvec(sig["att"] * z[:, 6:9]))
            m[:, 10:13] += sig["pos"] * z[:, 9:12]
            m[:, 13:16] += sig["vel"] * z[:, 12:15]
            m[:, 16:20] = quat_mul(m[:, 16:20], quat_from_rotvec(sig["att"] * z2[:, 0:3]))
            m[:, 20:23] += sig["gyro"] * z2[:, 3:6]
        m[:, 0:3] += self._drift[:, 0]
        m[:, 10:13] += self._drift[:, 1]
        ok = active.copy()
        for b in rows:
            if not math.isfinite(m[b].sum()):
                status[b] = SolveStatus.NON_FINITE_INPUT
                ok[b] = False
                continue
            self._delayed(int(b), m[b])
        e = self._est
        # the single agent's arithmetic, row-wise (bit for bit)
        nb = np.sqrt(e[:, 6] ** 2 + e[:, 7] ** 2 + e[:, 8] ** 2 + e[:, 9] ** 2)
        nn = np.sqrt(e[:, 16] ** 2 + e[:, 17] ** 2 + e[:, 18] ** 2 + e[:, 19] ** 2)
        bad = ok & ~((nb > 1e-9) & (nn > 1e-9))
        status[bad] = SolveStatus.NON_FINITE_INPUT
        ok &= ~bad
        rows = np.flatnonzero(ok)
        if rows.size == 0:
            return ok
        s = self.solver
        s.x0[rows, 0:6] = e[rows, 0:6]
        s.x0[rows, 6:10] = e[rows, 6:10] / nb[rows, None]
        s.p[rows] = (0.0, 0.0, self.g, 0.0, 0.0, 0.0)
        static = bool(self.task.static_reference)
        for b in rows:  # the reference in N (kept for the episode where it is static)
            if static and self._ref_filled[b]:
                continue
            try:
                xr, ur = self.task.ref_window(float(t[b]), n=self.N, dt=self.config.dt,
                                              env=int(b))
            except Exception:
                status[b] = SolveStatus.EXCEPTION
                ok[b] = False
                continue
            self._xr_n[b] = xr
            s.uref[b] = ur
            self._ref_filled[b] = True
        keep = ok[rows]
        rows = rows[keep]
        xr_n = self._xr_n[rows]
        if rows.size == 0:
            return ok
        s.xref[rows] = self._to_world(xr_n, e[rows, 10:13], e[rows, 13:16],
                                      e[rows, 16:20] / nn[rows, None], e[rows, 20:23])
        fin = (np.isfinite(s.xref[rows].reshape(rows.size, -1).sum(axis=1))
               & np.isfinite(s.uref[rows].reshape(rows.size, -1).sum(axis=1)))
        status[rows[~fin]] = SolveStatus.NON_FINITE_INPUT
        ok[rows[~fin]] = False
        return ok

    def _delayed(self, b: int, m: np.ndarray) -> None:
        """Row ``b``'s estimate in use (WorldMPC._delayed): ``latency`` steps old, held on a
        dropout; the buffer pre-filled with the episode's first measurement."""
        L = int(self._latency[b])
        size = L + 1
        if not self._have_ring[b]:
            self._ring[b, :size] = m
            self._ring_pos[b] = 0
            self._est[b] = m
            self._have_ring[b] = True
            return
        pos = (self._ring_pos[b] + 1) % size
        self._ring_pos[b] = pos
        self._ring[b, pos] = m
        drop = self._dropout[b]
        if drop <= 0.0 or self._rngs[b].random() >= drop:
            self._est[b] = self._ring[b, (pos + 1) % size]  # the oldest: L steps ago

    def _to_world(self, xr_n: np.ndarray, pos_n: np.ndarray, vel_n: np.ndarray,
                  q_n: np.ndarray, omega_n: np.ndarray) -> np.ndarray:
        """WorldMPC._to_world on rows: ``xr_n (R, N+1, 10)``, the others ``(R, 3|4)`` (the
        same compiled kernel, :func:`agents.world_mpc.world_reference`)."""
        from agents.world_mpc import world_reference

        out = np.empty_like(xr_n)
        world_reference(np.ascontiguousarray(xr_n), np.ascontiguousarray(pos_n),
                        np.ascontiguousarray(vel_n), np.ascontiguousarray(q_n),
                        np.ascontiguousarray(omega_n), self._k,
                        self.motion_model == "constant-turn-rate", out)
        return out

    def episode_stats(self, b: int) -> dict[str, Any]:
        out = super().episode_stats(b)
        out["world_latency_steps"] = int(self._latency[b])
        return out


#: registered agent name -> its batched class
BATCH_AGENTS: dict[str, type[BatchConiMPC]] = {"coni-mpc": BatchConiMPC,
                                               "world-mpc": BatchWorldMPC}


def batch_supported(name: Any, agent_kwargs: Mapping[str, Any] | None = None) -> bool:
    """Whether agent ``name`` with these options runs batched with the same rows as alone:
    CoNi-MPC or the world MPC, deterministic (no time budget, no ``real_time``) and with the
    compiled solver at hand."""
    if not isinstance(name, str) or name not in BATCH_AGENTS:
        return False
    kw = dict(agent_kwargs or {})
    if kw.get("real_time") not in (None, False) or kw.get("time_budget_ms") is not None:
        return False
    if kw.get("backend", "auto") == "casadi" or kw.get("config") is not None:
        return False
    try:
        from agents.coni_mpc.solver import build_library

        mpc_keys = set(MpcConfig.__dataclass_fields__)
        cfg = load_mpc_config(**{k: v for k, v in kw.items() if k in mpc_keys})
        if cfg.time_budget_ms is not None:
            return False
        build_library(cfg)
    except Exception:  # no compiler and no cache, or options the agent will reject itself
        return False
    return True


__all__ = ["BATCH_AGENTS", "BatchConiMPC", "BatchWorldMPC", "batch_supported"]
