"""The attitude loop shared by the cascaded controller and the thrust-vector RL action: a wanted
specific force ``F`` in N (m/s^2) becomes a collective thrust and body rates.

Thrust ``T = F . z_B`` and body rates from the attitude error to the frame whose z axis is
``F / |F|`` (yaw held to N's x axis), plus ``R_BN Omega`` so the attitude is held in a yawing
frame. ``F`` is first kept pointing up (``F_z >= min_fz``) and within ``max_tilt_deg`` of N's z
axis: a force the rotors cannot make without falling is turned into one they can.
"""

from __future__ import annotations

import numpy as np

from coni_gym.dynamics import quat_to_rot


def limit_thrust_vector(force: np.ndarray, max_tilt_deg: float, min_fz: float) -> np.ndarray:
    """``force (..., 3)`` with ``F_z >= min_fz`` and its tilt from N's z axis at most
    ``max_tilt_deg`` (the horizontal part scaled down; a copy)."""
    f = np.array(force, dtype=np.float64)
    f[..., 2] = np.maximum(f[..., 2], min_fz)
    horiz = np.hypot(f[..., 0], f[..., 1])
    max_h = f[..., 2] * np.tan(np.radians(max_tilt_deg))
    scale = np.where(horiz > max_h, max_h / np.maximum(horiz, 1e-12), 1.0)
    f[..., 0:2] *= scale[..., None]
    return f


def attitude_command(force: np.ndarray, q: np.ndarray, omega: np.ndarray, k_att: float,
                     feedforward: bool = True) -> np.ndarray:
    """The command ``[T, wx, wy, wz] (..., 4)`` (m/s^2, rad/s) that produces the specific force
    ``force (..., 3)`` in N from the attitude ``q (..., 4)`` (q_NB, unit or not) under the
    frame's rate ``omega (..., 3)`` (the target's gyro; with ``feedforward`` its body-frame
    part is added so the attitude is held in the turning frame). ``force`` must point up
    (:func:`limit_thrust_vector`)."""
    f = np.asarray(force, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    rot = quat_to_rot(q / np.linalg.norm(q, axis=-1, keepdims=True))
    z_des = f / np.linalg.norm(f, axis=-1, keepdims=True)
    y_des = np.cross(z_des, np.broadcast_to([1.0, 0.0, 0.0], z_des.shape))
    y_des /= np.linalg.norm(y_des, axis=-1, keepdims=True)
    x_des = np.cross(y_des, z_des)
    r_des = np.stack([x_des, y_des, z_des], axis=-1)
    rt = np.swapaxes(rot, -1, -2)
    e_mat = np.swapaxes(r_des, -1, -2) @ rot - rt @ r_des
    e_att = 0.5 * np.stack([e_mat[..., 2, 1], e_mat[..., 0, 2], e_mat[..., 1, 0]], axis=-1)
    rates = -k_att * e_att
    if feedforward:
        rates = rates + (rt @ np.asarray(omega, dtype=np.float64)[..., None])[..., 0]
    thrust = np.sum(f * rot[..., :, 2], axis=-1)
    return np.concatenate([thrust[..., None], rates], axis=-1)
