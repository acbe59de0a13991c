"""The relative model of a quadrotor in the non-inertial frame N of a moving target (paper Eq. 9).

This module is the single definition of the relative dynamics in the code base. The same source
serves numpy arrays (batched over any leading axes) and CasADi symbols (``SX``/``MX``, column
vectors) because it is written once over a tiny array namespace: only component access, stacking
and elementwise arithmetic are used.

State ``x = [p(3), v(3), q_NB(4)]`` with ``p`` the drone position in N, ``v = dp/dt`` (the
derivative of the N-frame coordinates) and ``q_NB`` (Hamilton, ``[w, x, y, z]``) mapping body
vectors to N. Input ``u = [T, wx, wy, wz]``: mass-normalised collective thrust along body z
(m/s^2) and body rates (rad/s). Parameters: the target IMU's specific force ``a_imu`` (in N,
m/s^2), its gyro ``Omega`` (in N, rad/s) and optionally ``beta = dOmega/dt`` (rad/s^2)::

    p'    = v
    v'    = -beta x p - 2 Omega x v - Omega x (Omega x p) + R(q_NB) [0, 0, T] - a_imu
    q_NB' = -1/2 [0, Omega] (x) q_NB + 1/2 q_NB (x) [0, w_B]
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coni_gym._jit import quat_product

STATE_DIM = 10
INPUT_DIM = 4
STATE_NAMES = ("px", "py", "pz", "vx", "vy", "vz", "qw", "qx", "qy", "qz")
INPUT_NAMES = ("T", "wx", "wy", "wz")


class _Numpy:
    """Components along the last axis; works for any leading batch shape."""

    @staticmethod
    def split(a: Any, n: int) -> list:
        a = np.asarray(a, dtype=float)
        if a.shape[-1] != n:
            raise ValueError(f"expected a last axis of length {n}, got shape {a.shape}")
        return [a[..., i] for i in range(n)]

    @staticmethod
    def stack(items: list) -> np.ndarray:
        return np.stack(np.broadcast_arrays(*items), axis=-1)

    @staticmethod
    def zeros3(like: Any) -> list:
        return [0.0, 0.0, 0.0]


class _Casadi:
    """Components of CasADi column vectors (SX, MX or DM)."""

    @staticmethod
    def split(a: Any, n: int) -> list:
        if a.shape[0] * a.shape[1] != n:
            raise ValueError(f"expected a CasADi vector of length {n}, got shape {a.shape}")
        return [a[i] for i in range(n)]

    @staticmethod
    def stack(items: list) -> Any:
        import casadi as ca

        return ca.vertcat(*items)

    @staticmethod
    def zeros3(like: Any) -> list:
        return [0.0, 0.0, 0.0]


def _namespace(*args: Any) -> type:
    for a in args:
        if a is not None and type(a).__module__.startswith("casadi"):
            return _Casadi
    return _Numpy


def _cross(a: list, b: list) -> list:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _body_z(q: list) -> list:
    """Third column of R(q): the body z axis expressed in the parent frame."""
    w, x, y, z = q
    return [2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y)]


def relative_dynamics(x: Any, u: Any, imu_acc: Any, gyro: Any, gyro_rate: Any = None) -> Any:
    """Time derivative of the relative state (paper Eq. 9).

    Args:
        x: relative state ``[p(3), v(3), q_NB(4)]``; numpy ``(..., 10)`` or a CasADi 10-vector.
        u: input ``[T, wx, wy, wz]``; numpy ``(..., 4)`` or a CasADi 4-vector.
        imu_acc: the target accelerometer's specific force in N (m/s^2), ``(..., 3)``.
        gyro: the target's angular velocity Omega in N (rad/s), ``(..., 3)``.
        gyro_rate: beta = dOmega/dt in N (rad/s^2); zero when None (as the paper's MPC uses it).

    Returns:
        ``x_dot`` of the same kind and shape as ``x`` (numpy arrays broadcast over leading axes).
    """
    xp = _namespace(x, u, imu_acc, gyro, gyro_rate)
    s = xp.split(x, STATE_DIM)
    p, v, q = s[0:3], s[3:6], s[6:10]
    thrust, *w = xp.split(u, INPUT_DIM)
    a = xp.split(imu_acc, 3)
    om = xp.split(gyro, 3)
    beta = xp.zeros3(x) if gyro_rate is None else xp.split(gyro_rate, 3)

    om_x_p = _cross(om, p)
    om_x_v = _cross(om, v)
    om_x_om_x_p = _cross(om, om_x_p)
    beta_x_p = _cross(beta, p)
    z_b = _body_z(q)
    v_dot = [
        -beta_x_p[i] - 2.0 * om_x_v[i] - om_x_om_x_p[i] + thrust * z_b[i] - a[i] for i in range(3)
    ]
    left = quat_product([0.0, *om], q)
    right = quat_product(q, [0.0, *w])
    q_dot = [0.5 * (right[i] - left[i]) for i in range(4)]
    return xp.stack([*v, *v_dot, *q_dot])


# ---------------------------------------------------------------------------------------------
# Quaternion helpers for numpy (Hamilton, [w, x, y, z], batched over leading axes).
# ---------------------------------------------------------------------------------------------


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a (x) b`` (batched over leading axes)."""
    return _Numpy.stack(list(quat_product(_Numpy.split(a, 4), _Numpy.split(b, 4))))


def quat_conj(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_to_rot(q: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` of unit quaternions (``v_parent = R v_child``)."""
    w, x, y, z = _Numpy.split(q, 4)
    r = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    return np.stack([np.stack(np.broadcast_arrays(*row), axis=-1) for row in r], axis=-2)


def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``R(q) v`` for batched unit quaternions and vectors (broadcast over leading axes):
    ``v + w t + u x t`` with ``t = 2 u x v``, ``q = [w, u]`` (no rotation matrices built)."""
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    w, ux, uy, uz = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    vx, vy, vz = v[..., 0], v[..., 1], v[..., 2]
    tx = 2.0 * (uy * vz - uz * vy)
    ty = 2.0 * (uz * vx - ux * vz)
    tz = 2.0 * (ux * vy - uy * vx)
    return np.stack([vx + w * tx + (uy * tz - uz * ty),
                     vy + w * ty + (uz * tx - ux * tz),
                     vz + w * tz + (ux * ty - uy * tx)], axis=-1)


def quat_from_rotvec(rv: np.ndarray) -> np.ndarray:
    """Unit quaternion of a rotation vector (axis times angle, rad)."""
    rv = np.asarray(rv, dtype=float)
    angle = np.linalg.norm(rv, axis=-1, keepdims=True)
    half = 0.5 * angle
    # sin(half)/angle -> 1/2 as angle -> 0
    k = np.where(angle > 1e-12, np.sin(half) / np.where(angle > 1e-12, angle, 1.0), 0.5)
    return np.concatenate([np.cos(half), k * rv], axis=-1)


def quat_angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotation angle (rad) between two attitudes; ``q`` and ``-q`` are the same attitude."""
    d = np.abs(np.sum(np.asarray(a) * np.asarray(b), axis=-1))
    return 2.0 * np.arccos(np.clip(d, 0.0, 1.0))
