"""Fixed-plan references: minimum-jerk trajectories and differential flatness.

With fixed piece durations, MINCO's minimum-jerk trajectory through waypoints with clamped
velocity and acceleration at both ends *is* the quintic interpolating spline with C4 continuity,
which ``scipy.interpolate.make_interp_spline(t, waypoints, k=5, bc_type=...)`` computes exactly.
It is stored as piecewise polynomials and evaluated by numba kernels, so the environments and
every agent's reference window read it at any time at the cost of a few floating-point
operations.

Flatness (paper: the target taken at rest): the thrust direction is the required specific force
``a + g e_z`` in N, the yaw follows a policy (constant by default), and the body rates follow
from the jerk: ``h = (j - (z_B . j) z_B) / |f|``, ``w_x = -h . y_B``, ``w_y = h . x_B``, and
``w_z`` from keeping ``y_B`` perpendicular to the heading ``x_C``:
``w_z (x_C . x_B) = w_x (x_C . z_B) + psi' (y_B . y_C)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numba import njit

DEGREE = 5


@njit(cache=True)
def ppoly_eval(breaks, coeffs, t, out):
    """Position, velocity, acceleration and jerk ``out (4, 3)`` of a quintic piecewise polynomial
    (``coeffs (P, 6, 3)``, highest power first, local time) at ``t``; clamped to its span, with
    zero derivatives after the end."""
    P = coeffs.shape[0]
    after = t > breaks[P]
    if t < breaks[0]:
        t = breaks[0]
    if t > breaks[P]:
        t = breaks[P]
    i = 0
    while i < P - 1 and t >= breaks[i + 1]:
        i += 1
    s = t - breaks[i]
    for a in range(3):
        c = coeffs[i, :, a]
        p = c[0]
        for k in range(1, 6):
            p = p * s + c[k]
        v = 5 * c[0]
        for k in range(1, 5):
            v = v * s + (5 - k) * c[k]
        acc = 20 * c[0] * s ** 3 + 12 * c[1] * s ** 2 + 6 * c[2] * s + 2 * c[3]
        jerk = 60 * c[0] * s ** 2 + 24 * c[1] * s + 6 * c[2]
        out[0, a] = p
        if after:
            out[1, a] = 0.0
            out[2, a] = 0.0
            out[3, a] = 0.0
        else:
            out[1, a] = v
            out[2, a] = acc
            out[3, a] = jerk


@njit(cache=True)
def circle_eval(radius, height, period, t, out):
    """The orbit: ``(-R cos th, -R sin th, h)`` with ``th = 2 pi t / period``, and derivatives."""
    w = 2.0 * math.pi / period
    c, s = math.cos(w * t), math.sin(w * t)
    out[0, 0], out[0, 1], out[0, 2] = -radius * c, -radius * s, height
    out[1, 0], out[1, 1], out[1, 2] = radius * w * s, -radius * w * c, 0.0
    out[2, 0], out[2, 1], out[2, 2] = radius * w * w * c, radius * w * w * s, 0.0
    out[3, 0], out[3, 1], out[3, 2] = -radius * w ** 3 * s, radius * w ** 3 * c, 0.0


@njit(cache=True)
def flat_state(pvaj, yaw, yaw_rate, g, x, u):
    """State reference ``x (10)`` = p, v, q_NB and input reference ``u (4)`` = T, w from flat
    outputs, for a target at rest."""
    fx, fy, fz = pvaj[2, 0], pvaj[2, 1], pvaj[2, 2] + g
    fn = math.sqrt(fx * fx + fy * fy + fz * fz)
    zx, zy, zz = fx / fn, fy / fn, fz / fn
    cx, cy = math.cos(yaw), math.sin(yaw)
    # y_B = z_B x x_C, x_B = y_B x z_B, with x_C the yaw direction in the horizontal plane
    yx, yy, yz = zy * 0.0 - zz * cy, zz * cx - zx * 0.0, zx * cy - zy * cx
    yn = math.sqrt(yx * yx + yy * yy + yz * yz)
    yx, yy, yz = yx / yn, yy / yn, yz / yn
    xx, xy, xz = yy * zz - yz * zy, yz * zx - yx * zz, yx * zy - yy * zx
    # rotation matrix [x_B y_B z_B] -> quaternion (w first, w >= 0)
    tr = xx + yy + zz
    if tr > 0.0:
        sq = math.sqrt(tr + 1.0) * 2.0
        qw, qx, qy, qz = 0.25 * sq, (yz - zy) / sq, (zx - xz) / sq, (xy - yx) / sq
    elif xx > yy and xx > zz:
        sq = math.sqrt(1.0 + xx - yy - zz) * 2.0
        qw, qx, qy, qz = (yz - zy) / sq, 0.25 * sq, (yx + xy) / sq, (zx + xz) / sq
    elif yy > zz:
        sq = math.sqrt(1.0 + yy - xx - zz) * 2.0
        qw, qx, qy, qz = (zx - xz) / sq, (yx + xy) / sq, 0.25 * sq, (zy + yz) / sq
    else:
        sq = math.sqrt(1.0 + zz - xx - yy) * 2.0
        qw, qx, qy, qz = (xy - yx) / sq, (zx + xz) / sq, (zy + yz) / sq, 0.25 * sq
    if qw < 0.0:
        qw, qx, qy, qz = -qw, -qx, -qy, -qz
    for i in range(3):
        x[i] = pvaj[0, i]
        x[3 + i] = pvaj[1, i]
    x[6], x[7], x[8], x[9] = qw, qx, qy, qz
    jx, jy, jz = pvaj[3, 0], pvaj[3, 1], pvaj[3, 2]
    zj = zx * jx + zy * jy + zz * jz
    hx, hy, hz = (jx - zj * zx) / fn, (jy - zj * zy) / fn, (jz - zj * zz) / fn
    u[0] = fn
    u[1] = -(hx * yx + hy * yy + hz * yz)
    u[2] = hx * xx + hy * xy + hz * xz
    # y_B . x_C = 0 held over time: r (x_C . x_B) = p (x_C . z_B) + psi' (y_B . y_C)
    xc_xb, xc_zb = cx * xx + cy * xy, cx * zx + cy * zy
    u[3] = (u[1] * xc_zb + yaw_rate * (-cy * yx + cx * yy)) / xc_xb


class MinJerkTrajectory:
    """Minimum-jerk piecewise quintic through ``waypoints`` (M, 3) with piece ``durations`` (M-1).

    Boundary velocity and acceleration are clamped at both ends; the solution is C4 (MINCO with
    fixed durations). ``sample(t)`` gives ``dict(pos, vel, acc, jerk)``, shape (3,) for a scalar
    ``t`` and (len(t), 3) for an array; before 0 it holds the start, after ``duration`` the end
    point at rest.
    """

    def __init__(self, waypoints: Sequence, durations: Sequence, start_vel=0.0, start_acc=0.0,
                 end_vel=0.0, end_acc=0.0) -> None:
        from scipy.interpolate import BSpline, PPoly, make_interp_spline

        wp = np.asarray(waypoints, dtype=float)
        dur = np.asarray(durations, dtype=float).ravel()
        if wp.ndim != 2 or wp.shape[1] != 3 or wp.shape[0] < 2:
            raise ValueError(f"waypoints must have shape (M >= 2, 3), got {wp.shape}")
        if dur.shape != (wp.shape[0] - 1,):
            raise ValueError(f"durations must have {wp.shape[0] - 1} entries (one per piece), "
                             f"got {dur.shape[0]}")
        if not np.all(np.isfinite(wp)) or not np.all(np.isfinite(dur)) or np.any(dur <= 0):
            raise ValueError("waypoints must be finite and durations finite and > 0")
        bc = [np.broadcast_to(np.asarray(b, dtype=float), (3,)).copy()
              for b in (start_vel, start_acc, end_vel, end_acc)]
        self.waypoints, self.durations = wp, dur
        self.start_vel, self.start_acc, self.end_vel, self.end_acc = bc
        self.breaks = np.concatenate([[0.0], np.cumsum(dur)])
        spl = make_interp_spline(self.breaks, wp, k=DEGREE,
                                 bc_type=([(1, bc[0]), (2, bc[1])], [(1, bc[2]), (2, bc[3])]))
        axes = [PPoly.from_spline(BSpline(spl.t, spl.c[:, a], DEGREE)) for a in range(3)]
        x = axes[0].x
        # keep the pieces between consecutive waypoints (from_spline adds empty end pieces)
        keep = [i for i in range(len(x) - 1) if x[i + 1] > x[i]]
        c = np.stack([pp.c[:, keep] for pp in axes], axis=-1)  # (6, P, 3)
        self.coeffs = np.ascontiguousarray(np.transpose(c, (1, 0, 2)))
        self.breaks = np.ascontiguousarray(np.append(x[keep], x[keep[-1] + 1]))

    @property
    def duration(self) -> float:
        return float(self.breaks[-1])

    def sample(self, t: float | np.ndarray) -> dict[str, np.ndarray]:
        ts = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((ts.size, 4, 3))
        for i, ti in enumerate(ts):
            ppoly_eval(self.breaks, self.coeffs, ti, out[i])
        if np.ndim(t) == 0:
            out = out[0]
            return {"pos": out[0], "vel": out[1], "acc": out[2], "jerk": out[3]}
        return {"pos": out[:, 0], "vel": out[:, 1], "acc": out[:, 2], "jerk": out[:, 3]}

    def jerk_integral(self, n: int = 4000) -> float:
        """``int |jerk|^2 dt`` (trapezoid on a fine grid), the cost MINCO minimises."""
        ts = np.linspace(0.0, self.duration, n)
        j = self.sample(ts)["jerk"]
        return float(np.trapezoid(np.sum(j * j, axis=1), ts))

    def peak(self, n: int = 2000) -> tuple[float, float]:
        """Largest speed and acceleration magnitude along the trajectory."""
        s = self.sample(np.linspace(0.0, self.duration, n))
        return (float(np.linalg.norm(s["vel"], axis=1).max()),
                float(np.linalg.norm(s["acc"], axis=1).max()))

    def scaled(self, max_vel: float, max_acc: float, tol: float = 1e-3) -> MinJerkTrajectory:
        """The same waypoints and boundary conditions with all durations scaled by the smallest
        common factor (to ``tol``) for which speed <= ``max_vel`` and acceleration <= ``max_acc``."""
        if max_vel <= 0 or max_acc <= 0:
            raise ValueError("max_vel and max_acc must be > 0")
        if (np.linalg.norm(self.start_vel) > max_vel or np.linalg.norm(self.end_vel) > max_vel
                or np.linalg.norm(self.start_acc) > max_acc
                or np.linalg.norm(self.end_acc) > max_acc):
            raise ValueError("boundary velocity/acceleration already exceed the limits")

        def make(f: float) -> MinJerkTrajectory:
            return MinJerkTrajectory(self.waypoints, self.durations * f, self.start_vel,
                                     self.start_acc, self.end_vel, self.end_acc)

        def ok(f: float) -> bool:
            v, a = make(f).peak()
            return v <= max_vel and a <= max_acc

        lo, hi = 1e-3, 1.0
        while not ok(hi):
            lo, hi = hi, hi * 2.0
            if hi > 1e6:
                raise ValueError("cannot meet the limits by scaling the durations")
        while ok(lo) and lo > 1e-6:
            hi, lo = lo, lo / 2.0
        while hi - lo > tol * hi:
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if ok(mid) else (mid, hi)
        return make(hi)


def durations_by_distance(waypoints: np.ndarray, speed: float = 1.0) -> np.ndarray:
    """Initial piece durations proportional to the straight-line distances (before scaling)."""
    d = np.linalg.norm(np.diff(np.asarray(waypoints, dtype=float), axis=0), axis=1)
    return np.maximum(d / speed, 1e-2)
