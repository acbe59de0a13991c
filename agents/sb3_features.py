"""What a learned policy sees and does: fixed, documented transforms of the env's observation
and action (no running normalisation, so nothing drifts during or after training).

Features (27 floats, from the onboard observation only, all in N)::

    0:3   p - p_ref              position error (m), clipped to +-2
    3:6   (v - v_ref) / 2        velocity error (per 2 m/s), clipped to +-2
    6:9   2 vec(q_ref^-1 q)      attitude error (rad, small angles), same hemisphere
    9:12  R(q) e_z               body z axis in N
    12:15 R(q) e_x               body x axis in N
    15:18 (a_imu - g e_z) / 2    the target's acceleration as the IMU feels it (per 2 m/s^2)
    18:21 Omega                  the target's gyro (rad/s)
    21:24 p / 2                  where the drone is (the fictitious forces grow with it)
    24:27 v_ref / 2              where the reference goes

Feature set ``v2`` (36 floats) adds the reference ahead, read from the task's pre-computed
reference (the window every agent reads, as CoNi-MPC does)::

    27:30 p_ref(t + 0.2 s) - p_ref(t)      (m, per 0.5 m)
    30:33 p_ref(t + 0.5 s) - p_ref(t)      (m, per 0.5 m)
    33:36 (v_ref(t + 0.3 s) - v_ref(t)) / 0.5

Feature set ``v1i`` (30 floats) adds memory of the position error, for the steady offsets a
memoryless policy leaves (a v1 hover policy held offsets larger than its step-to-step jitter)::

    27:30 I / 0.1        I <- I + dt (e - I / 2 s), e = p - p_ref clipped to +-0.2 m (a leaky
                         integral, m s, from zeros at each episode's start; a 5 cm offset held:
                         1; the clip keeps a manoeuvre's large transient errors out of it)

Feature set ``v2i`` (39 floats) is ``v2`` and then the integral of ``v1i`` (36:39): a moving
reference ahead and memory of the offset, for landing.

Feature set ``v2w`` (42 floats) is ``v2`` and the errors again on a wider scale, for the large
errors that saturate features 0:6 (a landing that starts at rest in W on a target turning at
omega sees a relative speed of omega r, 5-8 m/s at r = 4 m, omega >= 1.2 rad/s)::

    36:39 (p - p_ref) / 5         position error (per 5 m), clipped to +-2
    39:42 (v - v_ref) / 5         velocity error (per 5 m/s), clipped to +-2

Feature set ``v2n`` (42 floats) is ``v2`` and two quantities of the non-inertial frame that a
network would otherwise have to multiply out of the gyro, the position and the velocity (a
landing that starts at rest in W on a target turning at omega >= 1.4 rad/s is a fast,
Coriolis-dominated manoeuvre in N)::

    36:39 (v + Omega x p) / 5              the velocity relative to N's origin in a frame that
                                           does not turn with it (m/s, per 5 m/s): a drone at
                                           rest in W reads -v_N, not omega r
    39:42 (2 Omega x v + Omega x (Omega x p)) / 10
                                           the fictitious acceleration, Coriolis and centrifugal,
                                           that the thrust has to supply at this state to hold
                                           the relative motion (m/s^2, per 10 m/s^2)

each clipped to +-2 units. Feature set ``v1in`` (36 floats) is ``v1``, these six (27:33) and the
integral of ``v1i`` (33:36), for hover.

Actions (``actions``), either way an untrained policy starts near hover:

* ``rates`` (collective thrust and body rates, the env's own action): the policy's
  ``a in [-1, 1]^4`` is a change around hover, ``env_action = clip(hover_action + scale * a,
  -1, 1)`` (scale 0.5: thrust +-4.5 m/s^2, rates +-1.57 rad/s around hover);
* ``thrust_vector`` (a specific force with a fixed attitude loop): ``a[0:3]`` is the specific
  force the drone should produce, in N, around hover: ``F = g e_z + scale *
  THRUST_VECTOR_UNIT * a[0:3]`` (m/s^2), kept pointing up and within
  ``THRUST_VECTOR_MAX_TILT_DEG`` of N's z axis, and ``a[3]`` a yaw rate ``scale *
  THRUST_VECTOR_YAW_UNIT * a[3]`` (rad/s) added to the loop's; the attitude loop
  (:mod:`agents.attitude`, the cascaded controller's inner loop, on the onboard estimate of the
  attitude and the target's gyro) turns that into the env's thrust and body rates. The policy
  then learns the outer loop only (the map from errors to force, including the frame's
  fictitious terms), which the body-rate action leaves entangled with the attitude dynamics.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from agents.attitude import attitude_command, limit_thrust_vector
from coni_gym.spec import OBS_FIELDS

N_FEATURES = 27
_S = {k: slice(*v) for k, v in OBS_FIELDS.items()}


def policy_features(obs: np.ndarray, g: float = 9.81) -> np.ndarray:
    """Features ``(..., 27)`` float32 of observations ``(..., 26)``."""
    o = np.asarray(obs, dtype=np.float64)
    p, v, q = o[..., _S["rel_pos"]], o[..., _S["rel_vel"]], o[..., _S["rel_quat"]]
    acc, om = o[..., _S["imu_acc"]], o[..., _S["imu_gyro"]]
    pr, vr, qr = o[..., _S["ref_pos"]], o[..., _S["ref_vel"]], o[..., _S["ref_quat"]]
    w, x, y, z = (q[..., i] for i in range(4))
    rw, rx, ry, rz = (qr[..., i] for i in range(4))
    # q_ref^-1 (x) q, vector part, in the hemisphere of a positive scalar part
    ew = rw * w + rx * x + ry * y + rz * z
    ex = rw * x - rx * w - ry * z + rz * y
    ey = rw * y + rx * z - ry * w - rz * x
    ez = rw * z - rx * y + ry * x - rz * w
    sgn = np.where(ew < 0, -1.0, 1.0)
    out = np.concatenate([
        np.clip(p - pr, -2, 2),
        np.clip((v - vr) / 2, -2, 2),
        2 * sgn[..., None] * np.stack([ex, ey, ez], axis=-1),
        np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=-1),
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)], axis=-1),
        (acc - np.array([0.0, 0.0, g])) / 2,
        om,
        p / 2,
        vr / 2,
    ], axis=-1)
    return np.clip(out, -10, 10).astype(np.float32)


def policy_to_env_action(a: np.ndarray, hover_action: np.ndarray, scale: float) -> np.ndarray:
    """The env's normalised action for the policy's ``rates`` action (module docstring)."""
    return np.clip(hover_action + scale * np.asarray(a, dtype=np.float64), -1.0, 1.0).astype(
        np.float32)


#: the policy's action kinds (module docstring)
ACTION_KINDS = ("rates", "thrust_vector")
#: ``thrust_vector``: the specific force per action unit (m/s^2) and the yaw rate per unit
#: (rad/s), both times ``action_scale``
THRUST_VECTOR_UNIT = 10.0
THRUST_VECTOR_YAW_UNIT = 1.0
#: ``thrust_vector``'s attitude loop: its gain (1/s of body rate per rad of attitude error, the
#: cascaded controller's), the largest tilt of the force from N's z axis (deg: the fast-turning
#: landings need about 60 deg of tilt at the start) and the smallest upward force (per g)
THRUST_VECTOR_K_ATT = 10.0
THRUST_VECTOR_MAX_TILT_DEG = 65.0
THRUST_VECTOR_MIN_FZ = 0.3


def thrust_vector_to_env_action(a: np.ndarray, obs: np.ndarray, limits: Any, g: float,
                                scale: float) -> np.ndarray:
    """The env's normalised action(s) for the policy's ``thrust_vector`` action(s) ``a (..., 4)``
    at observation(s) ``obs (..., 26)`` (the estimate's attitude and the target's gyro), with
    the env's :class:`~coni_gym.spec.ActionLimits` ``limits`` (module docstring)."""
    a = np.clip(np.asarray(a, dtype=np.float64), -1.0, 1.0)
    o = np.asarray(obs, dtype=np.float64)
    force = scale * THRUST_VECTOR_UNIT * a[..., 0:3]
    force[..., 2] += g
    force = limit_thrust_vector(force, THRUST_VECTOR_MAX_TILT_DEG, THRUST_VECTOR_MIN_FZ * g)
    cmd = attitude_command(force, o[..., _S["rel_quat"]], o[..., _S["imu_gyro"]],
                           THRUST_VECTOR_K_ATT)
    cmd[..., 3] += scale * THRUST_VECTOR_YAW_UNIT * a[..., 3]
    return np.clip(limits.to_action(cmd), -1.0, 1.0).astype(np.float32)


def env_action(actions: str, a: np.ndarray, obs: np.ndarray, hover_action: np.ndarray,
               limits: Any, g: float, scale: float) -> np.ndarray:
    """The env's normalised action(s) for the policy's action(s) ``a`` of kind ``actions``."""
    if actions == "thrust_vector":
        return thrust_vector_to_env_action(a, obs, limits, g, scale)
    return policy_to_env_action(a, hover_action, scale)


#: feature set v1i's leaky integral of the position error: its time constant (s; older errors
#: fade, so it cannot wind up) and the integral (m s) that is one feature unit
ERROR_INTEGRAL_TAU = 2.0
ERROR_INTEGRAL_UNIT = 0.1
#: m, the largest error it integrates (its offsets are centimetres; without the clip a first run
#: failed 2 of 16 validation episodes on fast random targets that a v1 policy flew)
ERROR_INTEGRAL_CLIP = 0.2
N_FEATURES_V1I = N_FEATURES + 3


def error_integral_step(integral: np.ndarray, obs: np.ndarray, dt: float) -> np.ndarray:
    """The leaky integral ``I + dt (e - I / tau)`` of the position error ``e = clip(p - p_ref,
    +-ERROR_INTEGRAL_CLIP)`` (m) once ``obs (..., 26)`` is observed: the new ``I (..., 3)`` (the
    caller keeps it, one per episode, from zeros)."""
    o = np.asarray(obs, dtype=np.float64)
    e = np.clip(o[..., _S["rel_pos"]] - o[..., _S["ref_pos"]], -ERROR_INTEGRAL_CLIP,
                ERROR_INTEGRAL_CLIP)
    return integral + dt * (e - integral / ERROR_INTEGRAL_TAU)


def error_integral_features(integral: np.ndarray) -> np.ndarray:
    """Features 27:30 of v1i from the integral ``I (..., 3)``."""
    return np.clip(np.asarray(integral) / ERROR_INTEGRAL_UNIT, -10, 10).astype(np.float32)


#: lookahead times of feature set v2 (s): two positions, one velocity
LOOKAHEAD_POS_S = (0.2, 0.5)
LOOKAHEAD_VEL_S = 0.3
N_FEATURES_V2 = N_FEATURES + 9
N_FEATURES_V2I = N_FEATURES_V2 + 3
#: feature set v2w's scale of the wide errors (m, m/s per feature unit); clipped to +-2 units
WIDE_ERROR_UNIT = 5.0
N_FEATURES_V2W = N_FEATURES_V2 + 6


def wide_error_features(obs: np.ndarray) -> np.ndarray:
    """Features 36:42 of v2w: the position and velocity errors per :data:`WIDE_ERROR_UNIT`."""
    o = np.asarray(obs, dtype=np.float64)
    e = np.concatenate([o[..., _S["rel_pos"]] - o[..., _S["ref_pos"]],
                        o[..., _S["rel_vel"]] - o[..., _S["ref_vel"]]], axis=-1)
    return np.clip(e / WIDE_ERROR_UNIT, -2, 2).astype(np.float32)


#: feature sets v2n's and v1in's frame scales (m/s and m/s^2 per feature unit); clipped to +-2 units
FRAME_VEL_UNIT = 5.0
FRAME_ACC_UNIT = 10.0
N_FEATURES_V2N = N_FEATURES_V2 + 6
N_FEATURES_V1IN = N_FEATURES_V1I + 6


def frame_features(obs: np.ndarray) -> np.ndarray:
    """Features 36:42 of v2n (27:33 of v1in): the velocity ``v + Omega x p`` per
    :data:`FRAME_VEL_UNIT` and the fictitious acceleration ``2 Omega x v + Omega x (Omega x p)``
    per :data:`FRAME_ACC_UNIT`, from the estimate and the target's gyro."""
    o = np.asarray(obs, dtype=np.float64)
    p, v, om = o[..., _S["rel_pos"]], o[..., _S["rel_vel"]], o[..., _S["imu_gyro"]]
    om_p = np.cross(om, p)
    out = np.concatenate([(v + om_p) / FRAME_VEL_UNIT,
                          (2 * np.cross(om, v) + np.cross(om, om_p)) / FRAME_ACC_UNIT], axis=-1)
    return np.clip(out, -2, 2).astype(np.float32)


def lookahead_features(ref_now: np.ndarray, ref_pos_ahead: list[np.ndarray],
                       ref_vel_ahead: np.ndarray) -> np.ndarray:
    """Features 27:36 of v2 from the reference now ``(..., 10)``, the positions ahead
    ``[(..., 3), (..., 3)]`` and the velocity ahead ``(..., 3)``."""
    p0, v0 = ref_now[..., 0:3], ref_now[..., 3:6]
    out = np.concatenate([(ref_pos_ahead[0] - p0) / 0.5, (ref_pos_ahead[1] - p0) / 0.5,
                          (ref_vel_ahead - v0) / 0.5], axis=-1)
    return np.clip(out, -10, 10).astype(np.float32)


def task_lookahead(task: Any, envs: np.ndarray, t: np.ndarray, ref_now: np.ndarray) -> np.ndarray:
    """Features 27:36 of v2 for ``envs`` of ``task`` at their times ``t`` (batched)."""
    if getattr(task, "static_reference", False):
        return np.zeros((len(envs), 9), np.float32)
    pos = [task.reference_at(envs, t + h)[:, 0:3] for h in LOOKAHEAD_POS_S]
    vel = task.reference_at(envs, t + LOOKAHEAD_VEL_S)[:, 3:6]
    return lookahead_features(ref_now, pos, vel)


@dataclass(frozen=True)
class FeatureSet:
    """A named set of policy features: its size and how an agent computes it for one step
    (``lookahead``: the task's reference ahead, :func:`task_lookahead`; ``wide``: the errors
    on a wider scale, :func:`wide_error_features`; ``frame``: the non-inertial frame's
    velocity and acceleration terms, :func:`frame_features`; ``integral``: the episode's error
    integral, :func:`error_integral_step`, last)."""

    name: str
    dim: int
    integral: bool = False
    lookahead: bool = False
    wide: bool = False
    frame: bool = False

    def assemble(self, obs: np.ndarray, g: float = 9.81, lookahead: np.ndarray | None = None,
                 integral: np.ndarray | None = None) -> np.ndarray:
        """The features of observations ``obs (..., 26)`` (one or a batch), given the parts
        the set reads beyond them: the reference ahead (:func:`task_lookahead`, ``(..., 9)``)
        and the error integral (``(..., 3)``), in this order."""
        parts = [policy_features(obs, g)]
        if self.lookahead:
            if lookahead is None:
                raise KeyError(f"feature set {self.name} needs the env's task and info['t']")
            parts.append(np.asarray(lookahead, dtype=np.float32))
        if self.wide:
            parts.append(wide_error_features(obs))
        if self.frame:
            parts.append(frame_features(obs))
        if self.integral:
            if integral is None:
                raise KeyError(f"feature set {self.name} needs the episode's error integral")
            parts.append(error_integral_features(integral))
        return np.concatenate(parts, axis=-1) if len(parts) > 1 else parts[0]

    def from_obs(self, obs: np.ndarray, g: float = 9.81, info: dict[str, Any] | None = None,
                 env: Any = None, integral: np.ndarray | None = None) -> np.ndarray:
        """:meth:`assemble` for one step of one env (the reference ahead read from ``env``'s
        task at ``info['t']``)."""
        la = None
        task = env.unwrapped.task if env is not None else None
        t = float(info["t"]) if info is not None and "t" in info else None
        if self.lookahead and task is not None and t is not None:
            ref_now = np.asarray(obs, dtype=np.float64)[16:26]
            la = task_lookahead(task, np.zeros(1, dtype=np.int64), np.array([t]),
                                ref_now[None])[0]
        return self.assemble(obs, g, la, integral)


FEATURE_SETS = {"v1": FeatureSet("v1", N_FEATURES),
                "v2": FeatureSet("v2", N_FEATURES_V2, lookahead=True),
                "v1i": FeatureSet("v1i", N_FEATURES_V1I, integral=True),
                "v2i": FeatureSet("v2i", N_FEATURES_V2I, integral=True, lookahead=True),
                "v2w": FeatureSet("v2w", N_FEATURES_V2W, lookahead=True, wide=True),
                "v2n": FeatureSet("v2n", N_FEATURES_V2N, lookahead=True, frame=True),
                "v1in": FeatureSet("v1in", N_FEATURES_V1IN, integral=True, frame=True)}
