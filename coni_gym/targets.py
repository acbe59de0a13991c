"""Target (ground vehicle) motion profiles with exact kinematics.

Every analytic profile is a unicycle in the plane (velocity along the target's own x axis) given
by closed-form speed ``s(t)`` and heading ``psi(t)``; ``deck`` adds roll, pitch and heave on top.
Velocity, acceleration, attitude, body rate ``Omega`` and angular acceleration ``beta`` are closed
form, so the IMU is exact before noise. The planar position is the integral of the closed-form
velocity, taken per control step with 5-point Gauss-Legendre quadrature (error far below 1e-12 m
over an episode), so a profile never needs a closed-form position.

The kinematics are numba kernels over a parameter vector per environment (shape ``(B, P)``), so
the single env and the vector env evaluate targets with the same code. ``scripted`` targets
(arrays or a callable) are tabulated at the control times instead.

A real ground vehicle does not follow its commanded speed and yaw rate exactly. With
:func:`draw_vehicle_errors` (the ``vehicle`` entry of a sim profile, e.g. ``field``) each episode
draws its own errors into the parameter vector: a speed scale ``1 + e_v``, a yaw-rate scale
``1 + e_w``, a yaw-rate bias ``kappa v`` (a curvature bias: unequal wheels), and slow drifts of
speed and yaw rate (sums of sinusoids). The motion stays closed form (exact IMU) and smooth.

Target state layout (``TARGET_STATE_DIM = 19``), all in W except the body rates:
``pos(3) vel(3) acc(3) q_WN(4) Omega_N(3) beta_N(3)``.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit, prange

from coni_gym import geometry as geo
from coni_gym._jit import batched
from coni_gym.spec import check_number

TARGET_STATE_DIM = 19
N_PARAMS = 48
N_RANDOM_MODES = 3
#: height of the N origin (top face of the 0.30 m tall body) above the ground, m
DECK_HEIGHT = geo.TARGET_SIZE[2]

# parameter vector layout
_KIND, _V, _OMEGA, _PERIOD, _X0, _Y0, _YAW0 = 0, 1, 2, 3, 4, 5, 6
_DECK, _ROLL, _PITCH, _HEAVE, _DECK_PERIOD = 7, 8, 9, 10, 11
_RAND = 12  # 3 modes x (amplitude, frequency, phase) for speed, then for yaw rate: 18 values
# vehicle tracking errors (draw_vehicle_errors): flag, speed scale, yaw-rate scale, yaw-rate bias,
# then N_DRIFT_MODES x (amplitude, frequency, phase) for speed (m/s) and for yaw rate (rad/s)
_VEH, _VEH_KV, _VEH_KW, _VEH_BIAS, _VEH_DRIFT = 30, 31, 32, 33, 34
N_DRIFT_MODES = 2

KIND_STATIONARY, KIND_CIRCLE, KIND_SSHAPE, KIND_RANDOM, KIND_SCRIPTED = 0, 1, 2, 3, 4

_GL_NODES = np.array(
    [-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640]
)
_GL_WEIGHTS = np.array(
    [0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
     0.2369268850561891]
)


@njit(cache=True, inline="always")
def _planar_commanded(prm, t):
    """Speed, its rate, heading, yaw rate and yaw acceleration of the commanded planar motion."""
    kind = int(prm[_KIND])
    v, om, yaw0 = prm[_V], prm[_OMEGA], prm[_YAW0]
    if kind == KIND_CIRCLE:
        return v, 0.0, yaw0 + om * t, om, 0.0
    if kind == KIND_SSHAPE:
        w = 2.0 * math.pi / prm[_PERIOD]
        return (v, 0.0, yaw0 + om / w * (1.0 - math.cos(w * t)), om * math.sin(w * t),
                om * w * math.cos(w * t))
    if kind == KIND_RANDOM:
        s, sd = 0.0, 0.0
        yaw, yr, ya = yaw0, 0.0, 0.0
        for i in range(N_RANDOM_MODES):
            a, f, ph = prm[_RAND + 3 * i], prm[_RAND + 3 * i + 1], prm[_RAND + 3 * i + 2]
            s += a * math.sin(f * t + ph)
            sd += a * f * math.cos(f * t + ph)
            j = _RAND + 3 * N_RANDOM_MODES + 3 * i
            b, g, ps = prm[j], prm[j + 1], prm[j + 2]
            yr += b * math.sin(g * t + ps)
            ya += b * g * math.cos(g * t + ps)
            yaw += b * (math.cos(ps) - math.cos(g * t + ps)) / g
        # speed in [0, v]; yaw rate in [-omega, omega] (the amplitudes sum to one)
        return 0.5 * v * (1.0 + s), 0.5 * v * sd, om * (yaw - yaw0) + yaw0, om * yr, om * ya
    return 0.0, 0.0, yaw0, 0.0, 0.0


@njit(cache=True, inline="always")
def _planar(prm, t):
    """Speed, its rate, heading, yaw rate and yaw acceleration of the planar motion as driven:
    the commanded one, with this episode's vehicle errors when it has them."""
    s, sd, yaw, yr, ya = _planar_commanded(prm, t)
    if prm[_VEH] <= 0.5:
        return s, sd, yaw, yr, ya
    yaw0 = prm[_YAW0]
    kv, kw, bias = prm[_VEH_KV], prm[_VEH_KW], prm[_VEH_BIAS]
    s, sd = kv * s, kv * sd
    yaw = yaw0 + kw * (yaw - yaw0) + bias * t
    yr, ya = kw * yr + bias, kw * ya
    for i in range(N_DRIFT_MODES):
        a, f, ph = prm[_VEH_DRIFT + 3 * i], prm[_VEH_DRIFT + 3 * i + 1], prm[_VEH_DRIFT + 3 * i + 2]
        s += a * math.sin(f * t + ph)
        sd += a * f * math.cos(f * t + ph)
        j = _VEH_DRIFT + 3 * N_DRIFT_MODES + 3 * i
        b, g, ps = prm[j], prm[j + 1], prm[j + 2]
        yr += b * math.sin(g * t + ps)
        ya += b * g * math.cos(g * t + ps)
        yaw += b * (math.cos(ps) - math.cos(g * t + ps)) / g
    return s, sd, yaw, yr, ya


@njit(cache=True, inline="always")
def _planar_velocity(prm, t):
    s, _, yaw, _, _ = _planar(prm, t)
    return s * math.cos(yaw), s * math.sin(yaw)


@njit(cache=True, inline="always")
def advance_planar(prm, t0, xy, t1):
    """Advance the planar position from ``t0`` to ``t1`` in place: closed form for a circle
    as commanded (and rest), 5-node Gauss-Legendre quadrature of the exact velocity otherwise."""
    kind = int(prm[_KIND])
    if kind == KIND_STATIONARY:
        return
    if kind == KIND_CIRCLE and prm[_VEH] <= 0.5:
        # chord of an arc: v dt (cos, sin)(mid heading) sinc(omega dt / 2), exact for any omega
        dt = t1 - t0
        u = 0.5 * prm[_OMEGA] * dt
        sinc = 1.0 - u * u / 6.0 if abs(u) < 1e-4 else math.sin(u) / u
        mid = prm[_YAW0] + prm[_OMEGA] * 0.5 * (t0 + t1)
        xy[0] += prm[_V] * dt * math.cos(mid) * sinc
        xy[1] += prm[_V] * dt * math.sin(mid) * sinc
        return
    half = 0.5 * (t1 - t0)
    mid = 0.5 * (t1 + t0)
    dx, dy = 0.0, 0.0
    for k in range(5):
        vx, vy = _planar_velocity(prm, mid + half * _GL_NODES[k])
        dx += _GL_WEIGHTS[k] * vx
        dy += _GL_WEIGHTS[k] * vy
    xy[0] += half * dx
    xy[1] += half * dy


@njit(cache=True, inline="always")
def target_state(prm, t, xy, out):
    """Fill ``out`` (19,) with the exact target state at time ``t`` given the planar position."""
    s, sd, yaw, yr, ya = _planar(prm, t)
    # the heading's cosine and sine from the half angle's (the attitude quaternion's)
    ch, sh = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    c, sn = (ch - sh) * (ch + sh), 2.0 * sh * ch
    out[0], out[1], out[2] = xy[0], xy[1], DECK_HEIGHT
    out[3], out[4], out[5] = s * c, s * sn, 0.0
    out[6], out[7], out[8] = sd * c - s * yr * sn, sd * sn + s * yr * c, 0.0
    if prm[_DECK] <= 0.5:  # planar: a yaw-only attitude, rates about z
        out[9], out[10], out[11], out[12] = ch, 0.0, 0.0, sh
        out[13], out[14], out[15] = 0.0, 0.0, yr
        out[16], out[17], out[18] = 0.0, 0.0, ya
        return
    phi = th = dphi = dth = ddphi = ddth = 0.0
    if prm[_DECK] > 0.5:
        w = 2.0 * math.pi / prm[_DECK_PERIOD]
        # roll and pitch a quarter period apart, heave in between, all at the deck period
        ar, ap, ah = prm[_ROLL], prm[_PITCH], prm[_HEAVE]
        phi, dphi, ddphi = ar * math.sin(w * t), ar * w * math.cos(w * t), -ar * w * w * math.sin(w * t)
        th, dth, ddth = ap * math.cos(w * t), -ap * w * math.sin(w * t), -ap * w * w * math.cos(w * t)
        ph = w * t + 0.25 * math.pi
        out[2] += ah * math.sin(ph)
        out[5] = ah * w * math.cos(ph)
        out[8] = -ah * w * w * math.sin(ph)
    # q_WN = qz(yaw) qy(pitch) qx(roll)
    cy, sy = ch, sh
    cp, sp = math.cos(0.5 * th), math.sin(0.5 * th)
    cr, sr = math.cos(0.5 * phi), math.sin(0.5 * phi)
    out[9] = cy * cp * cr + sy * sp * sr
    out[10] = cy * cp * sr - sy * sp * cr
    out[11] = cy * sp * cr + sy * cp * sr
    out[12] = sy * cp * cr - cy * sp * sr
    # body rates of ZYX Euler angles and their derivative
    sphi, cphi, sth, cth = math.sin(phi), math.cos(phi), math.sin(th), math.cos(th)
    out[13] = dphi - yr * sth
    out[14] = dth * cphi + yr * sphi * cth
    out[15] = -dth * sphi + yr * cphi * cth
    out[16] = ddphi - ya * sth - yr * dth * cth
    out[17] = (ddth * cphi - dth * dphi * sphi + ya * sphi * cth + yr * dphi * cphi * cth
               - yr * dth * sphi * sth)
    out[18] = (-ddth * sphi - dth * dphi * cphi + ya * cphi * cth - yr * dphi * sphi * cth
               - yr * dth * cphi * sth)


@njit(cache=True, inline="always")
def advance_target(prm, t0, dt, xy, out):
    """One target from ``t0`` to ``t0 + dt``: its planar position ``xy`` and exact state ``out``
    in place (a scripted target's state comes from its table, by the caller); returns the new
    time."""
    t1 = t0 + dt
    if int(prm[_KIND]) != KIND_SCRIPTED:
        advance_planar(prm, t0, xy, t1)
        target_state(prm, t1, xy, out)
    return t1


@batched
def step_targets(prm, t, steps, dt, xy, out, active):
    """Batched: advance the time ``t``, the step count and the target of every active env by
    ``dt`` (:func:`advance_target`)."""
    for b in prange(prm.shape[0]):
        if active[b]:
            t[b] = advance_target(prm[b], t[b], dt, xy[b], out[b])
            steps[b] += 1


# ---------------------------------------------------------------------------------------------
# Python-facing profile objects
# ---------------------------------------------------------------------------------------------


@dataclass
class TargetProfile:
    """A target motion profile. ``name`` and its keyword parameters fully describe it."""

    name: str
    kwargs: dict[str, Any] = field(default_factory=dict)

    def params(self, rng: np.random.Generator | None = None) -> np.ndarray:
        """Parameter vector for the kernels; ``rng`` draws the coefficients of ``random``."""
        return _build_params(self.name, self.kwargs, rng)

    def trajectory(self, times: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        """Exact target states ``(len(times), 19)`` at increasing times starting from t = 0."""
        return params_trajectory(self.params(rng), times)


def params_trajectory(prm: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Exact target states ``(len(times), 19)`` of a parameter vector (an analytic profile's,
    with or without vehicle errors) at increasing times starting from t = 0."""
    times = np.asarray(times, dtype=float)
    out = np.empty((times.size, TARGET_STATE_DIM))
    xy = np.array([prm[_X0], prm[_Y0]])
    t_prev = 0.0
    for i, t in enumerate(times):
        advance_planar(prm, t_prev, xy, t)
        target_state(prm, t, xy, out[i])
        t_prev = t
    return out


class ScriptedTarget(TargetProfile):
    """A target that follows given data: arrays ``t``/``pos`` (optional ``yaw``), or a callable.

    Arrays: ``pos`` (n, 2 or 3) in W, sampled at increasing times ``t``; a quintic interpolating
    spline gives velocity and acceleration; the heading follows the velocity unless ``yaw`` is
    given. A callable ``fn(t: ndarray) -> ndarray (len(t), 19)`` returns whole target states in
    the layout of this module. Past the last sample, the target stops (arrays) or whatever ``fn``
    says.
    """

    def __init__(self, t: Any = None, pos: Any = None, yaw: Any = None,
                 fn: Callable[[np.ndarray], np.ndarray] | None = None) -> None:
        super().__init__("scripted", {})
        if fn is None and (t is None or pos is None):
            raise TypeError("scripted target needs either fn=callable or both t= and pos= arrays")
        self.fn = fn if fn is not None else _spline_target(np.asarray(t, float),
                                                           np.asarray(pos, float), yaw)

    def params(self, rng: np.random.Generator | None = None) -> np.ndarray:
        prm = np.zeros(N_PARAMS)
        prm[_KIND] = KIND_SCRIPTED
        return prm

    def trajectory(self, times: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        out = np.asarray(self.fn(np.asarray(times, dtype=float)), dtype=float)
        if out.shape != (np.size(times), TARGET_STATE_DIM):
            raise ValueError(f"scripted target fn must return shape ({np.size(times)}, "
                             f"{TARGET_STATE_DIM}), got {out.shape}")
        if not np.isfinite(out).all():
            raise ValueError("scripted target fn returned NaN or inf states")
        qn = np.linalg.norm(out[:, 9:13], axis=1)
        if np.any(np.abs(qn - 1.0) > 1e-6):
            raise ValueError(f"scripted target fn must return unit attitude quaternions in "
                             f"columns 9:13 ([w, x, y, z]); got norms down to {qn.min():.3g}")
        if np.any(np.abs(out[:, 0:3]) > TARGET_MAX_POS):
            raise ValueError(f"scripted target positions must stay within {TARGET_MAX_POS:g} m "
                             "of the origin")
        return out


def _spline_target(t: np.ndarray, pos: np.ndarray, yaw: Any) -> Callable[[np.ndarray], np.ndarray]:
    from scipy.interpolate import make_interp_spline

    if t.ndim != 1 or len(t) < 6 or np.any(np.diff(t) <= 0):
        raise ValueError("scripted target: t must be 1-D, increasing, with at least 6 samples")
    if pos.ndim != 2 or pos.shape[0] != len(t) or pos.shape[1] not in (2, 3):
        raise ValueError(f"scripted target: pos must have shape ({len(t)}, 2 or 3), got {pos.shape}")
    if pos.shape[1] == 2:
        pos = np.column_stack([pos, np.full(len(t), DECK_HEIGHT)])
    sp = make_interp_spline(t, pos, k=5)
    ysp = None if yaw is None else make_interp_spline(t, np.unwrap(np.asarray(yaw, float)), k=5)

    def fn(tq: np.ndarray) -> np.ndarray:
        tc = np.clip(tq, t[0], t[-1])
        moving = (tq <= t[-1])[:, None]
        p, v, a, j = (sp(tc, nu=k) for k in range(4))
        v, a, j = v * moving, a * moving, j * moving
        if ysp is not None:
            yaw_, yr, ya = (ysp(tc, nu=k) for k in range(3))
            yr, ya = yr * moving[:, 0], ya * moving[:, 0]
        else:
            # heading along the planar velocity (a unicycle): psi' = (vx ay - vy ax) / |v|^2
            sp2 = np.maximum(v[:, 0] ** 2 + v[:, 1] ** 2, 1e-9)
            yaw_ = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
            yr = (v[:, 0] * a[:, 1] - v[:, 1] * a[:, 0]) / sp2
            num_d = v[:, 0] * j[:, 1] - v[:, 1] * j[:, 0]
            ya = num_d / sp2 - yr * 2.0 * (v[:, 0] * a[:, 0] + v[:, 1] * a[:, 1]) / sp2
        out = np.zeros((len(tq), TARGET_STATE_DIM))
        out[:, 0:3], out[:, 3:6], out[:, 6:9] = p, v, a
        out[:, 9], out[:, 12] = np.cos(0.5 * yaw_), np.sin(0.5 * yaw_)
        out[:, 15], out[:, 18] = yr, ya
        return out

    return fn


# name -> (defaults, required)
PROFILE_PARAMS: dict[str, dict[str, float]] = {
    "stationary": {},
    "circle": {"v": 1.0, "omega": 0.5},
    "s-shape": {"v": 1.0, "omega": 0.5, "period": 8.0},
    "random": {"v": 1.0, "omega": 0.5},
    "deck": {"v": 1.0, "omega": 0.5, "roll_deg": 5.0, "pitch_deg": 5.0, "heave": 0.1,
             "period": 6.0},
}
PROFILE_NAMES = (*PROFILE_PARAMS, "scripted")
#: accepted ranges of the profiles' parameters (m/s, rad/s, s, deg, m): a ground vehicle
PARAM_RANGES = {"v": (-10.0, 10.0), "omega": (-5.0, 5.0), "period": (0.5, 600.0),
                "roll_deg": (-45.0, 45.0), "pitch_deg": (-45.0, 45.0), "heave": (0.0, 2.0)}
#: m, how far from the origin a scripted target may drive
TARGET_MAX_POS = 1e5
_DECK_BASES = ("circle", "s-shape", "random", "stationary")


def make_target(target: str | TargetProfile = "circle", **kwargs: Any) -> TargetProfile:
    """Build a profile by name with its keyword parameters, or pass a profile object through.

    Profiles and parameters: ``stationary()``, ``circle(v, omega)``, ``s-shape(v, omega,
    period=8)`` (yaw rate ``omega sin(2 pi t / period)``), ``random(v, omega)`` (smooth seeded
    speed in [0, v] and yaw rate in [-omega, omega]), ``deck(v, omega, roll_deg=5, pitch_deg=5,
    heave=0.1, period=6, base="circle")``, ``scripted(t, pos, yaw=None | fn)``.
    """
    if isinstance(target, TargetProfile):
        if kwargs:
            raise TypeError("target_kwargs given together with a target object; put them in it")
        return target
    if not isinstance(target, str) or target not in PROFILE_NAMES:
        raise ValueError(f"unknown target profile {target!r}; valid: {', '.join(PROFILE_NAMES)}")
    if target == "scripted":
        accepted = [p for p in inspect.signature(ScriptedTarget.__init__).parameters if p != "self"]
        bad = sorted(set(kwargs) - set(accepted))
        if bad:
            raise TypeError(f"target 'scripted' got unknown parameter(s) {bad}; it takes {accepted}")
        return ScriptedTarget(**kwargs)
    allowed = dict(PROFILE_PARAMS[target])
    if target == "deck":
        allowed["base"] = "circle"
    bad = sorted(set(kwargs) - set(allowed))
    if bad:
        takes = ", ".join(allowed) if allowed else "no parameters"
        raise TypeError(f"target {target!r} got unknown parameter(s) {bad}; it takes: {takes}")
    merged = {**allowed, **kwargs}
    for k, val in merged.items():
        if k == "base":
            if val not in _DECK_BASES:
                raise ValueError(f"deck base must be one of {_DECK_BASES}, got {val!r}")
            continue
        lo, hi = PARAM_RANGES[k]
        if target == "random" and k in ("v", "omega"):
            lo = 0.0  # bounds of a random speed and yaw rate
        check_number(f"target {target!r}", k, val, lo, hi)
    return TargetProfile(target, merged)


def _build_params(name: str, kw: dict[str, Any], rng: np.random.Generator | None) -> np.ndarray:
    prm = np.zeros(N_PARAMS)
    base = kw.get("base", "circle") if name == "deck" else name
    prm[_KIND] = {"stationary": KIND_STATIONARY, "circle": KIND_CIRCLE,
                  "s-shape": KIND_SSHAPE, "random": KIND_RANDOM}[base]
    prm[_V] = kw.get("v", 0.0)
    prm[_OMEGA] = kw.get("omega", 0.0)
    prm[_PERIOD] = kw.get("period", 8.0) if base == "s-shape" and name != "deck" else 8.0
    if name == "deck":
        prm[_DECK] = 1.0
        prm[_ROLL] = math.radians(kw["roll_deg"])
        prm[_PITCH] = math.radians(kw["pitch_deg"])
        prm[_HEAVE] = kw["heave"]
        prm[_DECK_PERIOD] = kw["period"]
    if base == "random":
        rng = rng if rng is not None else np.random.default_rng(0)
        for off in (_RAND, _RAND + 3 * N_RANDOM_MODES):
            amp = rng.uniform(0.2, 1.0, N_RANDOM_MODES)
            amp /= amp.sum()
            # slow modes (periods of about 6 to 30 s) keep the motion smooth like a driven car
            freq = rng.uniform(0.2, 1.0, N_RANDOM_MODES)
            phase = rng.uniform(0.0, 2.0 * math.pi, N_RANDOM_MODES)
            prm[off:off + 3 * N_RANDOM_MODES] = np.column_stack([amp, freq, phase]).ravel()
    return prm


# ---------------------------------------------------------------------------------------------
# A ground vehicle that does not follow its commanded (v, omega) exactly
# ---------------------------------------------------------------------------------------------

#: the vehicle-error parameters of a sim profile (``vehicle:``) and their accepted ranges.
#: ``speed_scale``: std of the per-episode relative speed error e_v (speed ``(1 + e_v) v``);
#: ``yaw_rate_scale``: std of the relative yaw-rate error e_w (``(1 + e_w) omega``);
#: ``curvature_bias``: std of a per-episode curvature bias kappa (1/m; yaw-rate bias ``kappa v``);
#: ``speed_drift``: RMS of a slow speed drift as a fraction of v; ``yaw_rate_drift``: RMS of a
#: slow yaw-rate drift as a fraction of |omega| (rad/s per rad/s); ``yaw_rate_drift_lat``: RMS of
#: a yaw-rate drift per m/s^2 of commanded lateral acceleration |v omega| (rad/s per m/s^2: the
#: slip of a skid-steered or tyred vehicle grows with the lateral force); ``drift_period``: the
#: drifts' typical period (s; each mode's period is drawn in [0.5, 2] times it).
VEHICLE_RANGES: dict[str, tuple[float, float]] = {
    "speed_scale": (0.0, 0.3), "yaw_rate_scale": (0.0, 0.3), "curvature_bias": (0.0, 0.5),
    "speed_drift": (0.0, 0.3), "yaw_rate_drift": (0.0, 0.3), "yaw_rate_drift_lat": (0.0, 0.5),
    "drift_period": (0.5, 600.0),
}
VEHICLE_DEFAULTS = {"speed_scale": 0.0, "yaw_rate_scale": 0.0, "curvature_bias": 0.0,
                    "speed_drift": 0.0, "yaw_rate_drift": 0.0, "yaw_rate_drift_lat": 0.0,
                    "drift_period": 10.0}


def check_vehicle_errors(vehicle: dict[str, Any], owner: str = "sim profile") -> dict[str, float]:
    """``vehicle`` with defaults filled in, every value finite and in :data:`VEHICLE_RANGES`."""
    if not isinstance(vehicle, dict):
        raise ValueError(f"{owner}: 'vehicle' must be a mapping of {list(VEHICLE_RANGES)}, got "
                         f"{vehicle!r}")
    bad = sorted(set(vehicle) - set(VEHICLE_RANGES))
    if bad:
        raise ValueError(f"{owner}: unknown vehicle key(s) {bad}; valid: {list(VEHICLE_RANGES)}")
    out = {**VEHICLE_DEFAULTS, **vehicle}
    for k, v in out.items():
        lo, hi = VEHICLE_RANGES[k]
        out[k] = check_number(owner, f"vehicle.{k}", v, lo, hi)
    return out


def vehicle_errors_active(vehicle: dict[str, Any]) -> bool:
    """Whether a ``vehicle`` entry changes the motion at all."""
    return any(float(vehicle.get(k, 0.0)) > 0 for k in VEHICLE_RANGES if k != "drift_period")


def draw_vehicle_errors(prm: np.ndarray, vehicle: dict[str, Any],
                        rng: np.random.Generator) -> np.ndarray:
    """A copy of the parameter vector ``prm`` with one episode's vehicle errors drawn from
    ``rng`` (``vehicle`` as in :data:`VEHICLE_RANGES`). Stationary and scripted targets, and an
    all-zero ``vehicle``, are returned unchanged without drawing. The speed may not go negative
    in practice (the accepted stds keep ``1 + e_v`` positive to 3 sigma and more)."""
    out = np.array(prm, dtype=float, copy=True)
    kind = int(out[_KIND])
    if kind in (KIND_STATIONARY, KIND_SCRIPTED) or not vehicle_errors_active(vehicle):
        return out
    c = check_vehicle_errors(vehicle)
    e = rng.standard_normal(3)
    out[_VEH] = 1.0
    out[_VEH_KV] = 1.0 + c["speed_scale"] * e[0]
    out[_VEH_KW] = 1.0 + c["yaw_rate_scale"] * e[1]
    out[_VEH_BIAS] = c["curvature_bias"] * e[2] * out[_V]
    w0 = 2.0 * math.pi / c["drift_period"]
    # N_DRIFT_MODES sinusoids of amplitude RMS * sqrt(2 / N) each: an RMS of RMS in all
    amp = math.sqrt(2.0 / N_DRIFT_MODES)
    freq = w0 * rng.uniform(0.5, 2.0, (2, N_DRIFT_MODES))
    phase = rng.uniform(0.0, 2.0 * math.pi, (2, N_DRIFT_MODES))
    yaw_rms = (c["yaw_rate_drift"] * abs(out[_OMEGA])
               + c["yaw_rate_drift_lat"] * abs(out[_V] * out[_OMEGA]))
    scales = (amp * c["speed_drift"] * abs(out[_V]), amp * yaw_rms)
    for j in range(2):
        off = _VEH_DRIFT + 3 * N_DRIFT_MODES * j
        for i in range(N_DRIFT_MODES):
            out[off + 3 * i: off + 3 * i + 3] = (scales[j], freq[j, i], phase[j, i])
    return out


def vehicle_errors(prm: np.ndarray) -> dict[str, float]:
    """The vehicle errors in a parameter vector, for reports: the speed and yaw-rate scales,
    the yaw-rate bias (rad/s) and the drifts' amplitudes (m/s, rad/s per mode)."""
    if prm[_VEH] <= 0.5:
        return {"speed_scale": 1.0, "yaw_rate_scale": 1.0, "yaw_rate_bias": 0.0}
    n = 3 * N_DRIFT_MODES
    return {"speed_scale": float(prm[_VEH_KV]), "yaw_rate_scale": float(prm[_VEH_KW]),
            "yaw_rate_bias": float(prm[_VEH_BIAS]),
            "speed_drift_amplitudes": prm[_VEH_DRIFT:_VEH_DRIFT + n:3].tolist(),
            "yaw_rate_drift_amplitudes": prm[_VEH_DRIFT + n:_VEH_DRIFT + 2 * n:3].tolist()}
