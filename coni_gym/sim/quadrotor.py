"""World-frame quadrotor rigid body with the collective-thrust / body-rate input (batched).

State layout per env (``DRONE_STATE_DIM = 14``): ``pos(3) vel(3) q_WB(4) rate(3) thrust(1)``,
where ``rate`` and ``thrust`` are the *actual* body rates (rad/s) and mass-normalised thrust
(m/s^2), which follow the commands with first-order lags in the ``realistic`` profile and equal
them at once in ``ideal`` (time constants 0).

Dynamics in W::

    pos' = vel
    vel' = R(q) [0, 0, k_T T(s)] - [0, 0, g] - R D R^T (vel - wind)
    q'   = 1/2 q (x) [0, w(s)]

Over one sub-step of length h the lags are solved exactly,
``w(s) = w_cmd + (w0 - w_cmd) exp(-s / tau_w)``, so RK4 only integrates the smooth rigid-body
part; this is what makes two 5 ms sub-steps per 10 ms control step accurate to ~1e-5 m over 15 s
(see ``tests/test_sim.py``).

Per-env parameters (``DRONE_PARAM_DIM = 9``): ``tau_rate, tau_thrust, thrust_gain,
drag_x, drag_y, drag_z (1/s, body axes), wind_x, wind_y, wind_z (m/s, W)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

DRONE_STATE_DIM = 14
DRONE_PARAM_DIM = 9
P_TAU_RATE, P_TAU_THRUST, P_THRUST_GAIN, P_DRAG, P_WIND = 0, 1, 2, 3, 6


@njit(cache=True, inline="always")
def _lag(x0, cmd, tau, s):
    if tau <= 0.0:
        return cmd
    return cmd + (x0 - cmd) * math.exp(-s / tau)


@njit(cache=True)
def _deriv(vel, q, w, thrust, prm, g, dv, dq):
    qw, qx, qy, qz = q[0], q[1], q[2], q[3]
    # rotation matrix columns of q_WB
    r00 = 1 - 2 * (qy * qy + qz * qz)
    r01 = 2 * (qx * qy - qw * qz)
    r02 = 2 * (qx * qz + qw * qy)
    r10 = 2 * (qx * qy + qw * qz)
    r11 = 1 - 2 * (qx * qx + qz * qz)
    r12 = 2 * (qy * qz - qw * qx)
    r20 = 2 * (qx * qz - qw * qy)
    r21 = 2 * (qy * qz + qw * qx)
    r22 = 1 - 2 * (qx * qx + qy * qy)
    dv[0] = r02 * thrust
    dv[1] = r12 * thrust
    dv[2] = r22 * thrust - g
    dx, dy, dz = prm[P_DRAG], prm[P_DRAG + 1], prm[P_DRAG + 2]
    if dx != 0.0 or dy != 0.0 or dz != 0.0:
        ax = vel[0] - prm[P_WIND]
        ay = vel[1] - prm[P_WIND + 1]
        az = vel[2] - prm[P_WIND + 2]
        bx = dx * (r00 * ax + r10 * ay + r20 * az)
        by = dy * (r01 * ax + r11 * ay + r21 * az)
        bz = dz * (r02 * ax + r12 * ay + r22 * az)
        dv[0] -= r00 * bx + r01 * by + r02 * bz
        dv[1] -= r10 * bx + r11 * by + r12 * bz
        dv[2] -= r20 * bx + r21 * by + r22 * bz
    wx, wy, wz = w[0], w[1], w[2]
    dq[0] = 0.5 * (-qx * wx - qy * wy - qz * wz)
    dq[1] = 0.5 * (qw * wx + qy * wz - qz * wy)
    dq[2] = 0.5 * (qw * wy - qx * wz + qz * wx)
    dq[3] = 0.5 * (qw * wz + qx * wy - qy * wx)


@njit(cache=True)
def integrate_drones(state, cmd, prm, g, dt, n_sub):
    """Advance every env's drone by ``dt`` under held commands ``cmd`` (B, 4), in place."""
    h = dt / n_sub
    vel = np.empty(3)
    q = np.empty(4)
    w = np.empty(3)
    kv = np.empty((4, 3))
    kq = np.empty((4, 4))
    for b in range(state.shape[0]):
        s = state[b]
        p = prm[b]
        tau_w, tau_t, gain = p[P_TAU_RATE], p[P_TAU_THRUST], p[P_THRUST_GAIN]
        t_cmd = gain * cmd[b, 0]
        for _ in range(n_sub):
            w0x, w0y, w0z, th0 = s[10], s[11], s[12], s[13]
            for k in range(4):
                c = 0.0 if k == 0 else (h if k == 3 else 0.5 * h)
                for i in range(3):
                    vel[i] = s[3 + i] + (c * kv[k - 1, i] if k > 0 else 0.0)
                for i in range(4):
                    q[i] = s[6 + i] + (c * kq[k - 1, i] if k > 0 else 0.0)
                w[0] = _lag(w0x, cmd[b, 1], tau_w, c)
                w[1] = _lag(w0y, cmd[b, 2], tau_w, c)
                w[2] = _lag(w0z, cmd[b, 3], tau_w, c)
                thrust = _lag(th0, t_cmd, tau_t, c)
                _deriv(vel, q, w, thrust, p, g, kv[k], kq[k])
            # position: integrate the velocity stages of the same RK4 step
            v0 = s[3:6].copy()
            for i in range(3):
                s[i] += h * (v0[i] + h / 6.0 * (kv[0, i] + kv[1, i] + kv[2, i]))
                s[3 + i] += h / 6.0 * (kv[0, i] + 2 * kv[1, i] + 2 * kv[2, i] + kv[3, i])
            nrm = 0.0
            for i in range(4):
                s[6 + i] += h / 6.0 * (kq[0, i] + 2 * kq[1, i] + 2 * kq[2, i] + kq[3, i])
                nrm += s[6 + i] * s[6 + i]
            nrm = math.sqrt(nrm)
            for i in range(4):
                s[6 + i] /= nrm
            s[10] = _lag(w0x, cmd[b, 1], tau_w, h)
            s[11] = _lag(w0y, cmd[b, 2], tau_w, h)
            s[12] = _lag(w0z, cmd[b, 3], tau_w, h)
            s[13] = _lag(th0, t_cmd, tau_t, h)


def hover_state(pos: np.ndarray, g: float) -> np.ndarray:
    """Drone states ``(B, 14)`` at rest in W, level, at hover thrust."""
    pos = np.atleast_2d(np.asarray(pos, dtype=float))
    s = np.zeros((pos.shape[0], DRONE_STATE_DIM))
    s[:, 0:3] = pos
    s[:, 6] = 1.0
    s[:, 13] = g
    return s
