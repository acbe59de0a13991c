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
part; two 5 ms sub-steps per 10 ms control step agree with a 10x finer run to about 1e-8 m
over a 15 s closed-loop flight (``tests/test_sim.py`` checks it).

Per-env parameters (``DRONE_PARAM_DIM = 9``): ``tau_rate, tau_thrust, thrust_gain,
drag_x, drag_y, drag_z (1/s, body axes), wind_x, wind_y, wind_z (m/s, W)``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from coni_gym._jit import batched, quat_product_jit
from coni_gym.sim.contact import contact_acc, held_rates, near_contact, rate_authority

DRONE_STATE_DIM = 14
DRONE_PARAM_DIM = 9
P_TAU_RATE, P_TAU_THRUST, P_THRUST_GAIN, P_DRAG, P_WIND = 0, 1, 2, 3, 6


@njit(cache=True, inline="always")
def _lag(x0, cmd, tau, s):
    if tau <= 0.0:
        return cmd
    return cmd + (x0 - cmd) * math.exp(-s / tau)


@njit(cache=True, inline="always")
def _deriv(vx, vy, vz, qw, qx, qy, qz, wx, wy, wz, thrust, dx, dy, dz, ux, uy, uz, g):
    """Acceleration and quaternion rate (scalars, so everything stays in registers)."""
    r02 = 2 * (qx * qz + qw * qy)
    r12 = 2 * (qy * qz - qw * qx)
    r22 = 1 - 2 * (qx * qx + qy * qy)
    ax = r02 * thrust
    ay = r12 * thrust
    az = r22 * thrust - g
    if dx != 0.0 or dy != 0.0 or dz != 0.0:
        r00 = 1 - 2 * (qy * qy + qz * qz)
        r01 = 2 * (qx * qy - qw * qz)
        r10 = 2 * (qx * qy + qw * qz)
        r11 = 1 - 2 * (qx * qx + qz * qz)
        r20 = 2 * (qx * qz - qw * qy)
        r21 = 2 * (qy * qz + qw * qx)
        # airspeed in body axes, linear drag there, back to W
        ex, ey, ez = vx - ux, vy - uy, vz - uz
        bx = dx * (r00 * ex + r10 * ey + r20 * ez)
        by = dy * (r01 * ex + r11 * ey + r21 * ez)
        bz = dz * (r02 * ex + r12 * ey + r22 * ez)
        ax -= r00 * bx + r01 * by + r02 * bz
        ay -= r10 * bx + r11 * by + r12 * bz
        az -= r20 * bx + r21 * by + r22 * bz
    dw, dx_, dy_, dz_ = quat_product_jit((qw, qx, qy, qz), (0.0, wx, wy, wz))
    return ax, ay, az, 0.5 * dw, 0.5 * dx_, 0.5 * dy_, 0.5 * dz_


@njit(cache=True, inline="always")
def _stage(px, py, pz, vx, vy, vz, qw, qx, qy, qz, wx, wy, wz, thrust, touch, tb, s, cp,
           dx, dy, dz, ux, uy, uz, g):
    """One RK4 stage: the acceleration (rigid body, plus the contact's near a surface) and the
    quaternion rate at the stage's state, ``s`` seconds into the control step."""
    ax, ay, az, dqw, dqx, dqy, dqz = _deriv(vx, vy, vz, qw, qx, qy, qz, wx, wy, wz, thrust,
                                            dx, dy, dz, ux, uy, uz, g)
    if touch:
        cx, cy, cz = contact_acc(px, py, pz, vx, vy, vz, qw, qx, qy, qz, wx, wy, wz, tb, s, cp)
        ax, ay, az = ax + cx, ay + cy, az + cz
    return ax, ay, az, dqw, dqx, dqy, dqz


@njit(cache=True, inline="always")
def integrate_drone(s, c, p, g, dt, n_sub, tb, cp):
    """Advance one drone's state ``s`` (14,) by ``dt`` under the held command ``c`` (4,) and its
    parameters ``p``, in place.

    ``tb`` (19,): the target's state at the step's start; ``cp``: the contact model
    (:meth:`coni_gym.sim.contact.ContactConfig.as_array`). Near the target or the ground the
    contact acceleration joins the rigid-body one at every RK4 stage, and a drone resting on
    a surface with little thrust has its attitude held to it (:func:`held_rates`)."""
    h = dt / n_sub
    tau_w, tau_t = p[P_TAU_RATE], p[P_TAU_THRUST]
    t_cmd = p[P_THRUST_GAIN] * c[0]
    cx, cy, cz = c[1], c[2], c[3]
    dx, dy, dz = p[P_DRAG], p[P_DRAG + 1], p[P_DRAG + 2]
    ux, uy, uz = p[P_WIND], p[P_WIND + 1], p[P_WIND + 2]
    px, py, pz, vx, vy, vz = s[0], s[1], s[2], s[3], s[4], s[5]
    qw, qx, qy, qz = s[6], s[7], s[8], s[9]
    w0x, w0y, w0z, th0 = s[10], s[11], s[12], s[13]
    touch = cp[0] > 0.5 and near_contact(px, py, pz, tb, cp[7])
    for j in range(n_sub):
        # the lags solved exactly at the RK4 stage times 0, h/2, h
        wxa, wya, wza, tha = (_lag(w0x, cx, tau_w, 0.0), _lag(w0y, cy, tau_w, 0.0),
                              _lag(w0z, cz, tau_w, 0.0), _lag(th0, t_cmd, tau_t, 0.0))
        wxm, wym, wzm, thm = (_lag(w0x, cx, tau_w, 0.5 * h), _lag(w0y, cy, tau_w, 0.5 * h),
                              _lag(w0z, cz, tau_w, 0.5 * h), _lag(th0, t_cmd, tau_t, 0.5 * h))
        wxe, wye, wze, the = (_lag(w0x, cx, tau_w, h), _lag(w0y, cy, tau_w, h),
                              _lag(w0z, cz, tau_w, h), _lag(th0, t_cmd, tau_t, h))
        t0 = j * h
        hh = 0.5 * h
        ka = km = ke = 1.0
        if touch:  # the rate loop's authority against a contact at this thrust
            ka, km, ke = rate_authority(tha, cp), rate_authority(thm, cp), rate_authority(the, cp)
        if min(ka, km, ke) < 1.0:
            # resting on a surface with little thrust: the contact holds the attitude
            held, hx, hy, hz = held_rates(px, py, pz, qw, qx, qy, qz, tb, t0, cp)
            if held:
                wxa, wya, wza = (hx + ka * (wxa - hx), hy + ka * (wya - hy),
                                 hz + ka * (wza - hz))
                wxm, wym, wzm = (hx + km * (wxm - hx), hy + km * (wym - hy),
                                 hz + km * (wzm - hz))
                wxe, wye, wze = (hx + ke * (wxe - hx), hy + ke * (wye - hy),
                                 hz + ke * (wze - hz))
        # the four RK4 stages of (v, q): stage 1 at the start, 2 and 3 at the midpoint, 4 at the end
        a1x, a1y, a1z, q1w, q1x, q1y, q1z = _stage(
            px, py, pz, vx, vy, vz, qw, qx, qy, qz, wxa, wya, wza, tha, touch, tb, t0, cp,
            dx, dy, dz, ux, uy, uz, g)
        a2x, a2y, a2z, q2w, q2x, q2y, q2z = _stage(
            px + hh * vx, py + hh * vy, pz + hh * vz,
            vx + hh * a1x, vy + hh * a1y, vz + hh * a1z,
            qw + hh * q1w, qx + hh * q1x, qy + hh * q1y, qz + hh * q1z,
            wxm, wym, wzm, thm, touch, tb, t0 + hh, cp, dx, dy, dz, ux, uy, uz, g)
        v2x, v2y, v2z = vx + hh * a1x, vy + hh * a1y, vz + hh * a1z
        a3x, a3y, a3z, q3w, q3x, q3y, q3z = _stage(
            px + hh * v2x, py + hh * v2y, pz + hh * v2z,
            vx + hh * a2x, vy + hh * a2y, vz + hh * a2z,
            qw + hh * q2w, qx + hh * q2x, qy + hh * q2y, qz + hh * q2z,
            wxm, wym, wzm, thm, touch, tb, t0 + hh, cp, dx, dy, dz, ux, uy, uz, g)
        v3x, v3y, v3z = vx + hh * a2x, vy + hh * a2y, vz + hh * a2z
        a4x, a4y, a4z, q4w, q4x, q4y, q4z = _stage(
            px + h * v3x, py + h * v3y, pz + h * v3z,
            vx + h * a3x, vy + h * a3y, vz + h * a3z,
            qw + h * q3w, qx + h * q3x, qy + h * q3y, qz + h * q3z,
            wxe, wye, wze, the, touch, tb, t0 + h, cp, dx, dy, dz, ux, uy, uz, g)
        # position: the RK4 stages of p' = v
        h6 = h / 6.0
        px += h * (vx + h6 * (a1x + a2x + a3x))
        py += h * (vy + h6 * (a1y + a2y + a3y))
        pz += h * (vz + h6 * (a1z + a2z + a3z))
        vx += h6 * (a1x + 2 * a2x + 2 * a3x + a4x)
        vy += h6 * (a1y + 2 * a2y + 2 * a3y + a4y)
        vz += h6 * (a1z + 2 * a2z + 2 * a3z + a4z)
        qw += h6 * (q1w + 2 * q2w + 2 * q3w + q4w)
        qx += h6 * (q1x + 2 * q2x + 2 * q3x + q4x)
        qy += h6 * (q1y + 2 * q2y + 2 * q3y + q4y)
        qz += h6 * (q1z + 2 * q2z + 2 * q3z + q4z)
        nrm = 1.0 / math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
        qw, qx, qy, qz = qw * nrm, qx * nrm, qy * nrm, qz * nrm
        w0x, w0y, w0z, th0 = wxe, wye, wze, the
    s[0], s[1], s[2], s[3], s[4], s[5] = px, py, pz, vx, vy, vz
    s[6], s[7], s[8], s[9] = qw, qx, qy, qz
    s[10], s[11], s[12], s[13] = w0x, w0y, w0z, th0


@batched
def integrate_drones(state, cmd, prm, g, dt, n_sub, active, tgt, cp):
    """Advance every active env's drone by ``dt`` under held commands ``cmd`` (B, 4), in place
    (:func:`integrate_drone` per row)."""
    for b in prange(state.shape[0]):
        if active[b]:
            integrate_drone(state[b], cmd[b], prm[b], g, dt, n_sub, tgt[b], cp)


def hover_state(pos: np.ndarray, g: float) -> np.ndarray:
    """Drone states ``(B, 14)`` at rest in W, level, at hover thrust."""
    pos = np.atleast_2d(np.asarray(pos, dtype=float))
    s = np.zeros((pos.shape[0], DRONE_STATE_DIM))
    s[:, 0:3] = pos
    s[:, 6] = 1.0
    s[:, 13] = g
    return s
