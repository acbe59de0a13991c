"""The classical world-frame pipeline that the paper argues against, as a baseline.

It needs absolute state estimates of both vehicles (``info["world"]``, corrupted with the same
sigma as the relative estimate, plus an optional slow random-walk drift, as VIO or GPS would
give), predicts the target over the horizon with a motion model (``constant-velocity`` or
``constant-turn-rate``), transforms the task's desired relative reference into W with that
prediction, re-plans it every control step, and solves a world-frame quadrotor NMPC with the
same solver, horizon and weights as CoNi-MPC.

The model is the same single definition, :func:`coni_gym.dynamics.relative_dynamics`, taken in
the inertial frame itself: with ``Omega = 0`` and ``a_imu = (0, 0, g)`` (what an accelerometer at
rest reads) Eq. 9 is the quadrotor in W. So the solver is CoNi-MPC's compiled solver with fixed
parameters.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from agents.coni_mpc.agent import ConiMPC
from coni_gym.dynamics import quat_from_rotvec, quat_mul, quat_rotate

MOTION_MODELS = ("constant-velocity", "constant-turn-rate")


class WorldMPC(ConiMPC):
    """World-frame NMPC with a target motion model (see the module docstring).

    Args (beyond ConiMPC's): ``motion_model``, ``estimate_noise`` (sigmas of the absolute
    estimates: ``pos`` m, ``vel`` m/s, ``att`` rad, ``gyro`` rad/s; defaults: the paper's), and
    ``drift`` (m/sqrt(s), random-walk drift of both position estimates; 0 by default).
    """

    def __init__(self, task: Any, motion_model: str = "constant-velocity",
                 estimate_noise: dict[str, float] | None = None, drift: float = 0.0,
                 seed: int | None = None, **kwargs: Any) -> None:
        if motion_model not in MOTION_MODELS:
            raise ValueError(f"unknown motion_model {motion_model!r}; valid: "
                             f"{', '.join(MOTION_MODELS)}")
        sig = {"pos": 0.025, "vel": 0.025, "att": 0.044, "gyro": 0.044}
        bad = sorted(set(estimate_noise or {}) - set(sig))
        if bad:
            raise ValueError(f"unknown estimate_noise key(s) {bad}; valid: {sorted(sig)}")
        sig.update(estimate_noise or {})
        if drift < 0:
            raise ValueError(f"drift must be >= 0, got {drift}")
        self.motion_model, self.sigma, self.drift = motion_model, sig, drift
        self._seed = seed
        super().__init__(task, **kwargs)
        if self.nx != 10:
            raise ValueError("WorldMPC uses the 10-state model (model: relative10)")
        self._k = np.arange(self.N + 1) * self.config.dt

    @classmethod
    def for_env(cls, env: Any, **overrides: Any) -> WorldMPC:
        base = env.unwrapped
        return cls(base.task, limits=base.limits, g=base.core.g, control_dt=base.dt, **overrides)

    def reset(self, seed: int | None = None) -> None:
        super().reset(seed)
        self._rng = np.random.default_rng(seed if seed is not None else self._seed)
        self._drift = np.zeros((2, 3))  # drone, target position-estimate drift (m)

    # -- measurements and the re-planned reference --------------------------------------------
    def _prepare(self, obs: np.ndarray, info: dict[str, Any] | None, t: float) -> bool:
        if info is None or "world" not in info:
            raise ValueError("WorldMPC needs the absolute states in info['world']")
        w, rng, sig = info["world"], self._rng, self.sigma
        if self.drift > 0:
            self._drift += self.drift * math.sqrt(self.control_dt) * rng.standard_normal((2, 3))
        d, tg = w["drone"], w["target"]
        pos_b = d["pos"] + sig["pos"] * rng.standard_normal(3) + self._drift[0]
        vel_b = d["vel"] + sig["vel"] * rng.standard_normal(3)
        q_b = quat_mul(d["quat"], quat_from_rotvec(sig["att"] * rng.standard_normal(3)))
        pos_n = tg["pos"] + sig["pos"] * rng.standard_normal(3) + self._drift[1]
        vel_n = tg["vel"] + sig["vel"] * rng.standard_normal(3)
        q_n = quat_mul(tg["quat"], quat_from_rotvec(sig["att"] * rng.standard_normal(3)))
        yaw_rate = tg["omega"][2] + sig["gyro"] * rng.standard_normal()
        x0 = np.concatenate([pos_b, vel_b, q_b / np.linalg.norm(q_b)])
        if not np.all(np.isfinite(x0)):
            return False
        s = self.solver
        s.x0[:] = x0
        s.p[:] = (0.0, 0.0, self.g, 0.0, 0.0, 0.0)  # the inertial frame: Omega = 0, a = g e_z
        xr_n, ur = self.task.ref_window(t, n=self.N, dt=self.config.dt, env=self._env_index)
        s.xref[:] = self._to_world(xr_n, pos_n, vel_n, q_n, yaw_rate)
        s.uref[:] = ur
        return True

    def _to_world(self, xr_n: np.ndarray, pos_n: np.ndarray, vel_n: np.ndarray,
                  q_n: np.ndarray, yaw_rate: float) -> np.ndarray:
        """The relative reference in W along the predicted target motion."""
        k = self._k
        if self.motion_model == "constant-turn-rate" and abs(yaw_rate) > 1e-6:
            speed = math.hypot(vel_n[0], vel_n[1])
            head = math.atan2(vel_n[1], vel_n[0])
            ang = head + yaw_rate * k
            pos = np.column_stack([pos_n[0] + speed / yaw_rate * (np.sin(ang) - math.sin(head)),
                                   pos_n[1] - speed / yaw_rate * (np.cos(ang) - math.cos(head)),
                                   np.full_like(k, pos_n[2])])
            vel = np.column_stack([speed * np.cos(ang), speed * np.sin(ang), np.zeros_like(k)])
            dq = np.column_stack([np.cos(0.5 * yaw_rate * k), np.zeros((k.size, 2)),
                                  np.sin(0.5 * yaw_rate * k)])
            q = quat_mul(np.broadcast_to(q_n, dq.shape), dq)
            om = np.array([0.0, 0.0, yaw_rate])
        else:
            pos = pos_n + np.outer(k, vel_n)
            vel = np.broadcast_to(vel_n, (k.size, 3))
            q = np.broadcast_to(q_n, (k.size, 4))
            om = np.zeros(3)
        p_rel, v_rel = xr_n[:, 0:3], xr_n[:, 3:6]
        out = np.empty_like(xr_n)
        out[:, 0:3] = pos + quat_rotate(q, p_rel)
        out[:, 3:6] = vel + quat_rotate(q, v_rel + np.cross(om, p_rel))
        out[:, 6:10] = quat_mul(q, xr_n[:, 6:10])
        return out
