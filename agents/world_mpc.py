"""The classical world-frame pipeline that the paper argues against, as a fair baseline.

It needs absolute state estimates of both vehicles (``info["world"]``), predicts the target
over the horizon with a motion model, transforms the task's desired relative reference into W
along that prediction, re-plans it every control step, and solves a world-frame quadrotor NMPC
with the same solver, horizon, weights and input bounds as CoNi-MPC.

* **Motion models** (``motion_model``): ``constant-turn-rate`` (default): the target keeps its
  speed and turns at its current yaw rate (velocity and attitude rotate about the world z,
  and the reference velocity carries ``Omega x p`` at every node); ``constant-velocity``: the
  target keeps its velocity and attitude (no rotation: ``Omega = 0`` over the horizon).
* **Estimates**: the absolute estimates follow the env's sensor model. Their noise is the
  env's ``noise`` (``pos``, ``vel``, ``att`` as a small rotation, ``gyro`` on the target's
  angular velocity; exact with ``noise="none"``); in a profile with latency (``realistic``)
  they are as many control steps late as the relative estimate, and they hold their last
  value on a dropout, as the relative estimate does. ``drift`` (m/sqrt(s)) adds a slow random
  walk to both position estimates, as VIO or GPS would. ``estimate_noise``, ``latency_steps``
  and ``dropout`` override what the env says.
* **Errors**: the first call of ``act`` without ``info["world"]`` raises ``ValueError`` (the
  agent cannot work in that pipeline: a configuration error, not a per-step fallback). Later
  malformed or non-finite world states fall back and are counted like any other (never raise).

The model is the same single definition, :func:`coni_gym.dynamics.relative_dynamics`, taken in
the inertial frame itself: with ``Omega = 0`` and ``a_imu = (0, 0, g)`` (what an accelerometer at
rest reads) Eq. 9 is the quadrotor in W. So the solver is CoNi-MPC's compiled solver with fixed
parameters.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from numba import njit

from agents.coni_mpc.agent import ConiMPC
from agents.coni_mpc.status import SolveStatus
from coni_gym.dynamics import quat_from_rotvec, quat_mul
from coni_gym.spec import check_number

MOTION_MODELS = ("constant-turn-rate", "constant-velocity")
#: the paper's sigmas (section IV-A), for a WorldMPC built without an env
PAPER_SIGMA = {"pos": 0.025, "vel": 0.025, "att": 0.044, "gyro": 0.044}
NO_NOISE = dict.fromkeys(PAPER_SIGMA, 0.0)
MAX_LATENCY_STEPS = 100
# one absolute measurement: drone pos, vel, quat; target pos, vel, quat, Omega_N
_M = {"pb": slice(0, 3), "vb": slice(3, 6), "qb": slice(6, 10), "pn": slice(10, 13),
      "vn": slice(13, 16), "qn": slice(16, 20), "om": slice(20, 23)}
_M_DIM = 23
_WHERE = "world_mpc"


def _noise_sigmas(noise: Any) -> dict[str, float]:
    """``"paper"``, ``"none"`` or a dict with keys of :data:`PAPER_SIGMA` (others: paper)."""
    if isinstance(noise, str):
        presets = {"paper": PAPER_SIGMA, "none": NO_NOISE}
        if noise not in presets:
            raise ValueError(f"{_WHERE}: unknown estimate_noise {noise!r}; valid: 'paper', "
                             f"'none' or a dict with keys {sorted(PAPER_SIGMA)}")
        return dict(presets[noise])
    if not isinstance(noise, Mapping):
        raise ValueError(f"{_WHERE}: estimate_noise must be 'paper', 'none' or a dict with keys "
                         f"{sorted(PAPER_SIGMA)}, got {noise!r}")
    bad = sorted(set(noise) - set(PAPER_SIGMA))
    if bad:
        raise ValueError(f"{_WHERE}: unknown estimate_noise key(s) {bad}; valid: "
                         f"{sorted(PAPER_SIGMA)}")
    sig = dict(PAPER_SIGMA)
    for k, v in noise.items():
        sig[k] = check_number(_WHERE, f"estimate_noise[{k!r}]", v, 0.0, 10.0)
    return sig


def env_sensor_model(base: Any) -> Callable[[], dict[str, Any]]:
    """The reader of the env's sensor model for the absolute estimates: the env's public
    ``sensor_model()`` (``{"noise": sigmas, "latency_steps": int, "dropout": float}`` of the
    current episode)."""
    public = getattr(base, "sensor_model", None)
    if not callable(public):
        raise ValueError("WorldMPC needs an env with sensor_model() (a coni-gym env), got "
                         f"{type(base).__name__}")
    return public


class WorldMPC(ConiMPC):
    """World-frame NMPC with a target motion model (see the module docstring).

    Args (beyond ConiMPC's): ``motion_model`` (``constant-turn-rate`` or
    ``constant-velocity``), ``estimate_noise`` (``"paper"``, ``"none"`` or sigmas ``pos`` m,
    ``vel`` m/s, ``att`` rad, ``gyro`` rad/s; :meth:`for_env`: the env's noise; else the
    paper's), ``drift`` (m/sqrt(s), random-walk drift of both position estimates, in [0, 10]),
    ``latency_steps`` (control steps of delay of the absolute estimates, in [0, 100];
    :meth:`for_env`: the env's relative-estimate latency, per episode; else 0), ``dropout``
    (probability in [0, 1) that an estimate holds its last value; :meth:`for_env`: the env's),
    ``seed`` (of the estimate noise when ``reset`` gets none).
    """

    def __init__(self, task: Any, motion_model: str = "constant-turn-rate",
                 estimate_noise: Any = None, drift: float = 0.0,
                 latency_steps: int | None = None, dropout: float | None = None,
                 seed: int | None = None, sensor_source: Callable[[], dict[str, Any]] | None = None,
                 **kwargs: Any) -> None:
        if motion_model not in MOTION_MODELS:
            raise ValueError(f"{_WHERE}: unknown motion_model {motion_model!r}; valid: "
                             f"{', '.join(MOTION_MODELS)}")
        self.motion_model = motion_model
        self.sigma = _noise_sigmas("paper" if estimate_noise is None else estimate_noise)
        self.drift = check_number(_WHERE, "drift", drift, 0.0, 10.0)
        self._fixed_latency = None if latency_steps is None else int(check_number(
            _WHERE, "latency_steps", latency_steps, 0, MAX_LATENCY_STEPS, integer=True))
        self._fixed_dropout = None if dropout is None else check_number(
            _WHERE, "dropout", dropout, 0.0, 0.999999)
        if seed is not None:
            check_number(_WHERE, "seed", seed, 0, 2**63 - 1, integer=True)
        if sensor_source is not None and not callable(sensor_source):
            raise TypeError(f"{_WHERE}: sensor_source must be callable, got {sensor_source!r}")
        self._sensor_source = sensor_source
        self._seed = seed
        self._world_checked = False
        super().__init__(task, **kwargs)
        if self.nx != 10:
            raise ValueError(f"{_WHERE}: the world-frame MPC uses the 10-state model "
                             f"(model: relative10), got model {self.config.model!r}")
        self._k = np.arange(self.N + 1) * self.config.dt

    @classmethod
    def for_env(cls, env: Any, **overrides: Any) -> WorldMPC:
        """A world-frame MPC for ``env``: ConiMPC's inputs plus the env's sensor model (noise,
        latency and dropout of the absolute estimates follow the relative estimate's)."""
        base = env.unwrapped
        source = env_sensor_model(base)
        if overrides.get("estimate_noise") is None:
            overrides["estimate_noise"] = dict(source()["noise"])
        return cls(base.task, limits=base.limits, g=base.core.g, control_dt=base.dt,
                   sensor_source=source, **overrides)

    def reset(self, seed: int | None = None) -> None:
        super().reset(seed)
        self._rng = np.random.default_rng(seed if seed is not None else self._seed)
        self._drift = np.zeros((2, 3))  # drone, target position-estimate drift (m)
        self._ring: np.ndarray | None = None  # measurements, newest last
        self._est: np.ndarray | None = None  # the estimate in use (held on a dropout)
        self._latency = self._fixed_latency or 0
        self._dropout = self._fixed_dropout or 0.0

    def act(self, obs: np.ndarray, info: dict[str, Any] | None = None) -> np.ndarray:
        """As :meth:`ConiMPC.act`; the first call raises ``ValueError`` if ``info`` carries no
        ``"world"`` entry (this agent needs the absolute states)."""
        if not self._world_checked:
            if not (isinstance(info, Mapping) and isinstance(info.get("world"), Mapping)):
                raise ValueError("WorldMPC needs the absolute states of both vehicles in "
                                 "info['world'] (coni-gym envs provide it): pass the env's "
                                 "info dict to act()")
            self._world_checked = True
        return super().act(obs, info)

    # -- measurements and the re-planned reference --------------------------------------------
    def _episode_sensor_model(self) -> None:
        """Latency and dropout of this episode: as fixed, else the env's."""
        model: dict[str, Any] = {}
        if self._sensor_source is not None and (self._fixed_latency is None or
                                                self._fixed_dropout is None):
            model = self._sensor_source()
        lat = self._fixed_latency if self._fixed_latency is not None else \
            model.get("latency_steps", 0)
        self._latency = int(min(max(int(lat), 0), MAX_LATENCY_STEPS))
        drop = self._fixed_dropout if self._fixed_dropout is not None else \
            model.get("dropout", 0.0)
        self._dropout = float(min(max(float(drop), 0.0), 0.999999))

    def _measure(self, w: Mapping[str, Any]) -> np.ndarray | None:
        """One noisy absolute measurement of both vehicles (None when ``w`` is malformed)."""
        try:
            d, tg = w["drone"], w["target"]
            m = np.empty(_M_DIM)
            for name, src, key in (("pb", d, "pos"), ("vb", d, "vel"), ("qb", d, "quat"),
                                   ("pn", tg, "pos"), ("vn", tg, "vel"), ("qn", tg, "quat"),
                                   ("om", tg, "omega")):
                m[_M[name]] = np.asarray(src[key], dtype=float).reshape(-1)
        except (KeyError, TypeError, ValueError, IndexError):
            return None
        sig, rng = self.sigma, self._rng
        if self.drift > 0:
            self._drift += self.drift * math.sqrt(self.control_dt) * rng.standard_normal((2, 3))
        if any(sig.values()):
            z = rng.standard_normal(15)
            m[0:3] += sig["pos"] * z[0:3]
            m[3:6] += sig["vel"] * z[3:6]
            m[6:10] = quat_mul(m[6:10], quat_from_rotvec(sig["att"] * z[6:9]))
            m[10:13] += sig["pos"] * z[9:12]
            m[13:16] += sig["vel"] * z[12:15]
            z2 = rng.standard_normal(6)
            m[16:20] = quat_mul(m[16:20], quat_from_rotvec(sig["att"] * z2[0:3]))
            m[20:23] += sig["gyro"] * z2[3:6]
        m[0:3] += self._drift[0]
        m[10:13] += self._drift[1]
        return m

    def _delayed(self, m: np.ndarray) -> np.ndarray:
        """The estimate in use: ``latency`` steps old, held on a dropout (as the env's relative
        estimate: the buffer is pre-filled with the episode's first measurement)."""
        if self._ring is None:  # first measurement of the episode
            self._ring = np.tile(m, (self._latency + 1, 1))
            self._est = m.copy()
            return self._est
        self._ring[:-1] = self._ring[1:]
        self._ring[-1] = m
        if self._dropout <= 0.0 or self._rng.random() >= self._dropout:
            self._est = self._ring[0].copy()
        return self._est

    def _prepare(self, obs: Any, info: Any, t: float) -> SolveStatus:
        w = info.get("world") if isinstance(info, Mapping) else None
        if not isinstance(w, Mapping):
            return SolveStatus.MALFORMED_INPUT
        if self._ring is None:
            self._episode_sensor_model()
        m = self._measure(w)
        if m is None:
            return SolveStatus.MALFORMED_INPUT
        if not math.isfinite(m.sum()):
            return SolveStatus.NON_FINITE_INPUT
        e = self._delayed(m)
        qb, qn = e[_M["qb"]], e[_M["qn"]]
        # the same arithmetic as the batched agent's (agents/coni_mpc/batch.py), bit for bit
        nb = math.sqrt(qb[0] ** 2 + qb[1] ** 2 + qb[2] ** 2 + qb[3] ** 2)
        nn = math.sqrt(qn[0] ** 2 + qn[1] ** 2 + qn[2] ** 2 + qn[3] ** 2)
        if not (nb > 1e-9 and nn > 1e-9):
            return SolveStatus.NON_FINITE_INPUT
        s = self.solver
        s.x0[0:6] = e[0:6]
        s.x0[6:10] = qb / nb
        s.p[:] = (0.0, 0.0, self.g, 0.0, 0.0, 0.0)  # the inertial frame: Omega = 0, a = g e_z
        xr_n, ur = self.task.ref_window(t, n=self.N, dt=self.config.dt, env=self._env_index)
        s.xref[:] = self._to_world(xr_n, e[_M["pn"]], e[_M["vn"]], qn / nn, e[_M["om"]])
        s.uref[:] = ur
        if not (math.isfinite(s.xref.sum()) and math.isfinite(s.uref.sum())):
            return SolveStatus.NON_FINITE_INPUT
        return SolveStatus.OK

    def _to_world(self, xr_n: np.ndarray, pos_n: np.ndarray, vel_n: np.ndarray,
                  q_n: np.ndarray, omega_n: np.ndarray) -> np.ndarray:
        """The relative reference in W along the predicted target motion."""
        out = np.empty((1, *xr_n.shape))
        world_reference(xr_n[None], pos_n[None], vel_n[None], q_n[None], omega_n[None],
                        self._k, self.motion_model == "constant-turn-rate", out)
        return out[0]

    def episode_stats(self) -> dict[str, Any]:
        out = super().episode_stats()
        out["world_latency_steps"] = int(self._latency)
        return out


@njit(cache=True)
def world_reference(xr_n, pos_n, vel_n, q_n, omega_n, k, turn, out):
    """The relative reference ``xr_n (R, N+1, 10)`` (in N) carried into W along each row's
    predicted target motion (estimate ``pos_n, vel_n, q_n, omega_n``, rows ``(R, 3|4)``), into
    ``out (R, N+1, 10)``: the target moves on from its estimate at constant velocity, or
    (``turn``) at a constant turn rate, its yaw rate about the world z, turning its attitude and
    velocity with it; ``p_W = p_T + R_WN(k) p_N``, ``v_W = v_T + R_WN(k) (v_N + omega x p_N)``,
    ``q_WB = q_WN(k) (x) q_NB``. One kernel for the single agent (R = 1) and the batched one,
    so both give the same numbers."""
    R, K = xr_n.shape[0], xr_n.shape[1]
    for b in range(R):
        pw, px, py, pz = q_n[b, 0], q_n[b, 1], q_n[b, 2], q_n[b, 3]
        vx, vy, vz = vel_n[b, 0], vel_n[b, 1], vel_n[b, 2]
        yaw_rate = 0.0
        ox = oy = oz = 0.0
        if turn:
            # R(q_n) omega_n: its world-z component is the yaw rate
            wx, wy, wz = omega_n[b, 0], omega_n[b, 1], omega_n[b, 2]
            tx, ty = 2.0 * (py * wz - pz * wy), 2.0 * (pz * wx - px * wz)
            yaw_rate = wz + pw * 2.0 * (px * wy - py * wx) + (px * ty - py * tx)
            # the yaw rate as an angular velocity in N: R(q_n)^T [0, 0, yaw_rate]
            cx, cy, cz = -px, -py, -pz
            tx, ty = 2.0 * (cy * yaw_rate), 2.0 * (-cx * yaw_rate)
            ox = pw * tx + (cy * 0.0 - cz * ty)
            oy = pw * ty + (cz * tx - cx * 0.0)
            oz = yaw_rate + (cx * ty - cy * tx)
        for j in range(K):
            kk = k[j]
            if turn:
                ang = yaw_rate * kk
                c, sn = math.cos(ang), math.sin(ang)
                if abs(yaw_rate) > 1e-9:  # integral of Rz(w s) v over [0, k]
                    ic, is_ = sn / yaw_rate, (1.0 - c) / yaw_rate
                else:
                    ic, is_ = kk, 0.5 * yaw_rate * kk * kk
                tpx = pos_n[b, 0] + ic * vx - is_ * vy
                tpy = pos_n[b, 1] + is_ * vx + ic * vy
                tvx, tvy = c * vx - sn * vy, sn * vx + c * vy
                # q = [cos(ang/2), 0, 0, sin(ang/2)] (x) q_n
                hw, hz = math.cos(0.5 * ang), math.sin(0.5 * ang)
                qw = hw * pw - hz * pz
                qx = hw * px - hz * py
                qy = hw * py + hz * px
                qz = hw * pz + hz * pw
            else:
                tpx, tpy = pos_n[b, 0] + kk * vx, pos_n[b, 1] + kk * vy
                tvx, tvy = vx, vy
                qw, qx, qy, qz = pw, px, py, pz
            tpz = pos_n[b, 2] + kk * vz
            rx, ry, rz = xr_n[b, j, 0], xr_n[b, j, 1], xr_n[b, j, 2]
            ux = xr_n[b, j, 3] + (oy * rz - oz * ry)
            uy = xr_n[b, j, 4] + (oz * rx - ox * rz)
            uz = xr_n[b, j, 5] + (ox * ry - oy * rx)
            # R(q) r and R(q) u: v + w t + q_v x t with t = 2 q_v x v
            tx, ty, tz = 2.0 * (qy * rz - qz * ry), 2.0 * (qz * rx - qx * rz), \
                2.0 * (qx * ry - qy * rx)
            out[b, j, 0] = tpx + rx + qw * tx + (qy * tz - qz * ty)
            out[b, j, 1] = tpy + ry + qw * ty + (qz * tx - qx * tz)
            out[b, j, 2] = tpz + rz + qw * tz + (qx * ty - qy * tx)
            tx, ty, tz = 2.0 * (qy * uz - qz * uy), 2.0 * (qz * ux - qx * uz), \
                2.0 * (qx * uy - qy * ux)
            out[b, j, 3] = tvx + ux + qw * tx + (qy * tz - qz * ty)
            out[b, j, 4] = tvy + uy + qw * ty + (qz * tx - qx * tz)
            out[b, j, 5] = vz + uz + qw * tz + (qx * ty - qy * tx)
            aw, ax, ay, az = xr_n[b, j, 6], xr_n[b, j, 7], xr_n[b, j, 8], xr_n[b, j, 9]
            out[b, j, 6] = qw * aw - qx * ax - qy * ay - qz * az
            out[b, j, 7] = qw * ax + qx * aw + qy * az - qz * ay
            out[b, j, 8] = qw * ay - qx * az + qy * aw + qz * ax
            out[b, j, 9] = qw * az + qx * ay - qy * ax + qz * aw
