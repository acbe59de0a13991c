"""Where the drone is relative to the target's body: free, in collision, or on the pad.

Geometry (DESIGN.md, :mod:`coni_gym.geometry`): the body occupies ``[-0.30, 0.30] x [-0.20,
0.20] x [-0.30, 0]`` in N with the N origin at the centre of its top face, where the 0.40 m x
0.40 m landing pad is; the drone is a sphere of radius 0.12 m whose skids reach 0.04 m below
its centre and 0.08 m out to the side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit

from coni_gym import geometry as geo
from coni_gym._jit import quat_rot
from coni_gym.config import from_dict, load_yaml
from coni_gym.spec import TERM_NONE, TERM_TARGET, TERM_TOUCHDOWN, check_number

_HX, _HY, _HZ = 0.5 * geo.TARGET_SIZE[0], 0.5 * geo.TARGET_SIZE[1], 0.5 * geo.TARGET_SIZE[2]
#: half the pad's side: every skid corner on the pad lies within it
PAD_HALF = 0.5 * geo.PAD_SIZE[0]
#: the skids' contact points in B: the four corners of their footprint
SKID_CORNERS = np.array([[sx * geo.SKID_HALF_SPAN, sy * geo.SKID_HALF_SPAN, -geo.SKID_OFFSET]
                         for sx in (1.0, -1.0) for sy in (1.0, -1.0)])
_CORNERS = SKID_CORNERS  # numba reads module-level arrays as constants


@njit(cache=True)
def box_distance(px, py, pz):
    """Distance from the point ``p`` (in N) to the target's body box (0 inside)."""
    dx = max(abs(px) - _HX, 0.0)
    dy = max(abs(py) - _HY, 0.0)
    dz = max(abs(pz + _HZ) - _HZ, 0.0)
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True)
def target_contact(px, py, pz, qw, qx, qy, qz):
    """Contact of the drone at relative position ``p`` and attitude ``q_NB`` with the target:
    ``TERM_TOUCHDOWN`` (skid corners on the top face, all within the landing pad),
    ``TERM_TARGET`` (a skid on the top face off the pad, or the collision sphere against the
    body's sides) or ``TERM_NONE``. A skid corner touches when it is at or below the face."""
    if abs(px) <= _HX and abs(py) <= _HY and pz >= -_HZ:
        # over the body: the skids touch the top face first
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = quat_rot(qw, qx, qy, qz)
        touching = False
        off_pad = False
        for j in range(4):
            cx, cy, cz = _CORNERS[j, 0], _CORNERS[j, 1], _CORNERS[j, 2]
            x = px + r00 * cx + r01 * cy + r02 * cz
            y = py + r10 * cx + r11 * cy + r12 * cz
            z = pz + r20 * cx + r21 * cy + r22 * cz
            if z <= 0.0 and abs(x) <= _HX and abs(y) <= _HY:
                touching = True
                if abs(x) > PAD_HALF or abs(y) > PAD_HALF:
                    off_pad = True
        if touching:
            return TERM_TARGET if off_pad else TERM_TOUCHDOWN
        return TERM_NONE
    if box_distance(px, py, pz) < geo.DRONE_RADIUS:
        return TERM_TARGET
    return TERM_NONE


# -- contact forces --------------------------------------------------------------------------------
@dataclass(frozen=True)
class ContactConfig:
    """Penalty contact of the drone with the pad/top face, the target's sides and the ground
    (``configs/sim/contact.yaml`` holds the shipped values, with their meaning). All per unit
    mass, like the rest of the simulator: stiffness in 1/s^2, damping in 1/s."""

    enabled: bool = True
    skid_stiffness: float = 1500.0  # 1/s^2 per skid corner (four corners)
    skid_damping: float = 40.0  # 1/s per skid corner
    friction: float = 0.6  # Coulomb coefficient of the skids on the deck and the ground
    slip_speed: float = 0.02  # m/s: below this the friction is viscous (regularised Coulomb)
    body_stiffness: float = 3000.0  # 1/s^2, the collision sphere against the target's sides
    body_damping: float = 80.0  # 1/s
    #: m: within this distance of the target (or the ground) contact is evaluated at all
    gate: float = 0.5
    #: m/s^2 (mass-normalised thrust): at or below it the rate loop has no authority against a
    #: contact, which then holds the drone's attitude to the surface (:func:`held_rates`)
    hold_thrust: float = 4.0
    #: m/s^2: from this thrust up the rate loop achieves the commanded rates in contact too
    free_thrust: float = 7.0
    #: 1/s: how fast a held drone's skids settle flat onto the surface
    align_rate: float = 20.0

    RANGES = {"skid_stiffness": (10.0, 1e5), "skid_damping": (0.0, 1e3), "friction": (0.0, 2.0),
              "slip_speed": (1e-3, 1.0), "body_stiffness": (10.0, 1e5),
              "body_damping": (0.0, 1e3), "gate": (0.2, 10.0),
              "hold_thrust": (0.0, 50.0), "free_thrust": (0.0, 50.0), "align_rate": (0.0, 100.0)}

    def validate(self) -> None:
        if not isinstance(self.enabled, bool):
            raise ValueError(f"contact: 'enabled' must be true or false, got {self.enabled!r}")
        for f in fields(self):
            if f.name in self.RANGES:
                check_number("contact", f.name, getattr(self, f.name), *self.RANGES[f.name])
        if not self.free_thrust > self.hold_thrust:
            raise ValueError(f"contact: 'free_thrust' ({self.free_thrust}) must be above "
                             f"'hold_thrust' ({self.hold_thrust})")

    def as_array(self) -> np.ndarray:
        return np.array([float(self.enabled), self.skid_stiffness, self.skid_damping,
                         self.friction, self.slip_speed, self.body_stiffness, self.body_damping,
                         self.gate, self.hold_thrust, self.free_thrust, self.align_rate])


def make_contact(contact: Any = None) -> ContactConfig:
    """``None`` (the shipped ``configs/sim/contact.yaml``), a dict, a YAML path or a config."""
    if isinstance(contact, ContactConfig):
        return contact
    if contact is None:
        return from_dict(ContactConfig, load_yaml("sim/contact.yaml"), where="sim/contact.yaml")
    if isinstance(contact, dict):
        base = load_yaml("sim/contact.yaml")
        return from_dict(ContactConfig, {**base, **contact}, where="contact")
    if isinstance(contact, str | Path):
        return from_dict(ContactConfig, load_yaml(contact), where=str(contact))
    raise ValueError(f"contact must be a dict of ContactConfig fields or a YAML path, got "
                     f"{contact!r}")




@njit(cache=True, inline="always")
def _penalty(depth, normal_speed, slip_x, slip_y, k, c, mu, v_eps):
    """Normal force (never pulling) and regularised Coulomb friction of one contact."""
    fn = k * depth - c * normal_speed
    if fn <= 0.0:
        return 0.0, 0.0, 0.0
    slip = math.sqrt(slip_x * slip_x + slip_y * slip_y)
    scale = mu * fn / max(slip, v_eps)
    return fn, -scale * slip_x, -scale * slip_y


@njit(cache=True, inline="always")
def _target_at(tgt, s):
    """The target ``s`` seconds after it was at ``tgt`` (19,): position, velocity, angular
    velocity (in N) and the rotation R_WN, by its second-order Taylor expansion (``s`` is at
    most one control period; the attitude q0 (x) exp(Omega s / 2) to first order)."""
    hs = 0.5 * s * s
    tx = tgt[0] + tgt[3] * s + tgt[6] * hs
    ty = tgt[1] + tgt[4] * s + tgt[7] * hs
    tz = tgt[2] + tgt[5] * s + tgt[8] * hs
    tvx, tvy, tvz = tgt[3] + tgt[6] * s, tgt[4] + tgt[7] * s, tgt[5] + tgt[8] * s
    ox, oy, oz = tgt[13] + tgt[16] * s, tgt[14] + tgt[17] * s, tgt[15] + tgt[18] * s
    nw, nx, ny, nz = tgt[9], tgt[10], tgt[11], tgt[12]
    hw = 0.5 * s
    mw = nw - hw * (nx * ox + ny * oy + nz * oz)
    mx = nx + hw * (nw * ox + ny * oz - nz * oy)
    my = ny + hw * (nw * oy - nx * oz + nz * ox)
    mz = nz + hw * (nw * oz + nx * oy - ny * ox)
    nrm = 1.0 / math.sqrt(mw * mw + mx * mx + my * my + mz * mz)
    return (tx, ty, tz, tvx, tvy, tvz, ox, oy, oz,
            quat_rot(mw * nrm, mx * nrm, my * nrm, mz * nrm))


@njit(cache=True, inline="always")
def _corner(j, px, py, pz, rb, tx, ty, tz, rn):
    """Skid corner ``j`` of a drone at ``p`` with attitude ``rb`` (R_WB, row-major) in W, and in
    the target frame N (origin ``t``, rotation ``rn`` = R_WN): ``(xw, yw, zw, rx, ry, rz)``."""
    b00, b01, b02, b10, b11, b12, b20, b21, b22 = rb
    n00, n01, n02, n10, n11, n12, n20, n21, n22 = rn
    cx, cy, cz = _CORNERS[j, 0], _CORNERS[j, 1], _CORNERS[j, 2]
    xw = px + b00 * cx + b01 * cy + b02 * cz
    yw = py + b10 * cx + b11 * cy + b12 * cz
    zw = pz + b20 * cx + b21 * cy + b22 * cz
    dx, dy, dz = xw - tx, yw - ty, zw - tz
    return (xw, yw, zw, n00 * dx + n10 * dy + n20 * dz, n01 * dx + n11 * dy + n21 * dz,
            n02 * dx + n12 * dy + n22 * dz)


@njit(cache=True, inline="always")
def _on_top_face(rx, ry, rz):
    """Whether a point at ``r`` in N presses into the target's top face (pad included)."""
    return abs(rx) <= _HX and abs(ry) <= _HY and -0.5 * _HZ < rz < 0.0


@njit(cache=True)
def contact_acc(px, py, pz, vx, vy, vz, qw, qx, qy, qz, wx, wy, wz, tgt, s, cp):
    """Contact acceleration (W, per unit mass) of a drone at pose ``p, q_WB`` with velocity
    ``v`` and body rates ``w``, ``s`` seconds after the target was at ``tgt`` (19,): the skid
    corners against the target's top face (pad included) and the ground, the collision sphere
    against the target's sides. The contact's torques act through :func:`held_rates`."""
    k, c, mu, v_eps, kb, cb = cp[1], cp[2], cp[3], cp[4], cp[5], cp[6]
    ax = ay = az = 0.0
    tx, ty, tz, tvx, tvy, tvz, ox, oy, oz, rn = _target_at(tgt, s)
    n00, n01, n02, n10, n11, n12, n20, n21, n22 = rn
    rb = quat_rot(qw, qx, qy, qz)
    b00, b01, b02, b10, b11, b12, b20, b21, b22 = rb
    for j in range(4):
        # the corner in W and N, and its velocity in W (v + R (w x c))
        xw, yw, zw, rx, ry, rz = _corner(j, px, py, pz, rb, tx, ty, tz, rn)
        cx, cy, cz = _CORNERS[j, 0], _CORNERS[j, 1], _CORNERS[j, 2]
        wcx, wcy, wcz = wy * cz - wz * cy, wz * cx - wx * cz, wx * cy - wy * cx
        uxw = vx + b00 * wcx + b01 * wcy + b02 * wcz
        uyw = vy + b10 * wcx + b11 * wcy + b12 * wcz
        uzw = vz + b20 * wcx + b21 * wcy + b22 * wcz
        if zw < 0.0:  # the ground, at rest
            fn, fx, fy = _penalty(-zw, uzw, uxw, uyw, k, c, mu, v_eps)
            ax += fx
            ay += fy
            az += fn
        if _on_top_face(rx, ry, rz):
            # its velocity relative to the deck's material point there, in N
            ex, ey, ez = uxw - tvx, uyw - tvy, uzw - tvz
            sx = n00 * ex + n10 * ey + n20 * ez - (oy * rz - oz * ry)
            sy = n01 * ex + n11 * ey + n21 * ez - (oz * rx - ox * rz)
            sz = n02 * ex + n12 * ey + n22 * ez - (ox * ry - oy * rx)
            fn, fx, fy = _penalty(-rz, sz, sx, sy, k, c, mu, v_eps)
            # back to W: the top face's normal is N's z axis
            ax += n00 * fx + n01 * fy + n02 * fn
            ay += n10 * fx + n11 * fy + n12 * fn
            az += n20 * fx + n21 * fy + n22 * fn
    # the collision sphere against the target's sides (below the top face)
    dx, dy, dz = px - tx, py - ty, pz - tz
    rx = n00 * dx + n10 * dy + n20 * dz
    ry = n01 * dx + n11 * dy + n21 * dz
    rz = n02 * dx + n12 * dy + n22 * dz
    if rz < 0.0:
        qx_ = min(max(rx, -_HX), _HX)
        qy_ = min(max(ry, -_HY), _HY)
        qz_ = min(max(rz, -2.0 * _HZ), 0.0)
        gx, gy, gz = rx - qx_, ry - qy_, rz - qz_
        dist = math.sqrt(gx * gx + gy * gy + gz * gz)
        if 1e-9 < dist < geo.DRONE_RADIUS:
            gx, gy, gz = gx / dist, gy / dist, gz / dist
            ex, ey, ez = vx - tvx, vy - tvy, vz - tvz
            un = (n00 * ex + n10 * ey + n20 * ez) * gx + (n01 * ex + n11 * ey + n21 * ez) * gy \
                + (n02 * ex + n12 * ey + n22 * ez) * gz
            fn = kb * (geo.DRONE_RADIUS - dist) - cb * un
            if fn > 0.0:
                ax += fn * (n00 * gx + n01 * gy + n02 * gz)
                ay += fn * (n10 * gx + n11 * gy + n12 * gz)
                az += fn * (n20 * gx + n21 * gy + n22 * gz)
    return ax, ay, az


@njit(cache=True)
def held_rates(px, py, pz, qw, qx, qy, qz, tgt, s, cp):
    """The body rates (B) at which the surface a resting drone stands on holds its attitude,
    ``s`` seconds after the target was at ``tgt``: the surface's own angular velocity (the deck's
    Omega, zero for the ground) plus a turn that sets the skids flat on it (``align_rate``).
    Returns ``(loaded, wx, wy, wz)``; ``loaded`` is whether a skid corner presses on it.

    Why: the skids' friction and normal forces give torques of ``mu m g`` times the 0.08 m half
    span, far beyond what a quadrotor's rotors give at idle thrust (its rate loop loses
    authority as the thrust falls), so a drone idling on a turning, pitching deck turns with
    it; holding the commanded rates instead would grind its skids round on the pad."""
    rb = quat_rot(qw, qx, qy, qz)
    b00, b01, b02, b10, b11, b12, b20, b21, b22 = rb
    tx, ty, tz, _, _, _, ox, oy, oz, rn = _target_at(tgt, s)
    n00, n01, n02, n10, n11, n12, n20, n21, n22 = rn
    on_deck = on_ground = False
    for j in range(4):
        _, _, zw, rx, ry, rz = _corner(j, px, py, pz, rb, tx, ty, tz, rn)
        on_ground |= zw < 0.0
        on_deck |= _on_top_face(rx, ry, rz)
    if on_deck:
        # Omega and the top face's normal (N's z axis) from N to W to B
        owx = n00 * ox + n01 * oy + n02 * oz
        owy = n10 * ox + n11 * oy + n12 * oz
        owz = n20 * ox + n21 * oy + n22 * oz
        hx = b00 * owx + b10 * owy + b20 * owz
        hy = b01 * owx + b11 * owy + b21 * owz
        hz = b02 * owx + b12 * owy + b22 * owz
        nbx = b00 * n02 + b10 * n12 + b20 * n22
        nby = b01 * n02 + b11 * n12 + b21 * n22
    elif on_ground:
        hx = hy = hz = 0.0
        nbx, nby = b20, b21  # W's z axis in B
    else:
        return False, 0.0, 0.0, 0.0
    # turn B's z axis onto the normal n: w = k (z x n) (small-angle; n_B drifts toward z)
    k = cp[10]
    return True, hx - k * nby, hy + k * nbx, hz


@njit(cache=True, inline="always")
def rate_authority(thrust, cp):
    """How much of the commanded body rates the rate loop still achieves against a contact
    holding the drone: 0 at or below ``hold_thrust``, 1 from ``free_thrust`` up, linear
    between."""
    return min(max((thrust - cp[8]) / (cp[9] - cp[8]), 0.0), 1.0)


@njit(cache=True, inline="always")
def near_contact(px, py, pz, tgt, gate):
    """Whether the drone's centre is within ``gate`` of the ground or of the target's body
    (then the contact forces are evaluated at every RK4 stage of the step)."""
    if pz < gate + geo.DRONE_RADIUS:
        return True
    dx, dy, dz = px - tgt[0], py - tgt[1], pz - tgt[2]
    return dx * dx + dy * dy + dz * dz < (gate + 0.5 * _DIAG) ** 2


_DIAG = math.sqrt(geo.TARGET_SIZE[0] ** 2 + geo.TARGET_SIZE[1] ** 2 + geo.TARGET_SIZE[2] ** 2)
