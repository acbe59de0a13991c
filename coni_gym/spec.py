"""The contracts every layer reads: observation fields, the action map, termination reasons,
reward-term and metric names, state layouts and the thresholds of the paper's metrics.

This module is at the bottom of the package: it imports nothing of coni-gym but the geometry
constants, so the physics, the tasks, the envs, the agents and the apps can all read it.
Numba kernels index arrays with the integer constants below (``M_*``, ``OBS_*``); Python code
uses the names (``OBS_FIELDS``, :class:`Metric`, :class:`TerminationReason`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from enum import IntEnum
from typing import Any

import numpy as np
from numba import njit

# -- the paper's metrics -------------------------------------------------------------------------
#: m, mean e_i above which an episode is a tracking failure (paper, section IV)
FAILURE_THRESHOLD = 0.30
#: s, control period of every env (100 Hz)
CONTROL_DT = 0.01
#: default gravity (m/s^2)
GRAVITY = 9.81


# -- state layouts -------------------------------------------------------------------------------
@dataclass(frozen=True)
class Layout:
    """Named slices of a flat state vector (the last axis of an array)."""

    name: str
    fields: tuple[tuple[str, int], ...]  # (field name, width) in order

    @property
    def dim(self) -> int:
        return sum(w for _, w in self.fields)

    def slices(self) -> dict[str, slice]:
        out, i = {}, 0
        for n, w in self.fields:
            out[n] = slice(i, i + w)
            i += w
        return out

    def unpack(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """``{field: x[..., slice]}`` (views) for an array whose last axis is this layout."""
        x = np.asarray(x)
        if x.shape[-1] != self.dim:
            raise ValueError(f"{self.name}: last axis must be {self.dim}, got {x.shape}")
        return {n: x[..., s] for n, s in self.slices().items()}


#: the relative state ``[p, v, q_NB]`` in N (DESIGN.md): the MPC's state and the reference's
REL_STATE = Layout("rel_state", (("pos", 3), ("vel", 3), ("quat", 4)))
REL_DIM = REL_STATE.dim  # 10
#: the drone's world-frame state: position, velocity, q_WB, body rates, thrust (m/s^2)
DRONE_STATE = Layout("drone_state", (("pos", 3), ("vel", 3), ("quat", 4), ("body_rate", 3),
                                     ("thrust", 1)))
#: the target's world-frame state: position, velocity, acceleration, q_WN, Omega_N, beta_N
TARGET_STATE = Layout("target_state", (("pos", 3), ("vel", 3), ("acc", 3), ("quat", 4),
                                       ("omega", 3), ("beta", 3)))
#: one IMU reading: specific force in N (m/s^2), gyro Omega_N (rad/s)
IMU = Layout("imu", (("acc", 3), ("gyro", 3)))

# integer offsets for numba kernels (compile-time constants there)
REL_POS, REL_VEL, REL_QUAT = 0, 3, 6
DRONE_POS, DRONE_VEL, DRONE_QUAT, DRONE_RATE, DRONE_THRUST = 0, 3, 6, 10, 13
TGT_POS, TGT_VEL, TGT_ACC, TGT_QUAT, TGT_OMEGA, TGT_BETA = 0, 3, 6, 9, 13, 16


# -- observation ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class ObsField:
    """One field of the flat observation: ``obs[start:stop]``."""

    name: str
    start: int
    stop: int
    unit: str
    description: str
    low: float  # finite bounds of the observation Box (physically sensible, generous)
    high: float

    @property
    def slice(self) -> slice:
        return slice(self.start, self.stop)


#: the observation, field by field; all in the target frame N, SI units, onboard quantities only
OBSERVATION: tuple[ObsField, ...] = (
    ObsField("rel_pos", 0, 3, "m", "estimated relative position p", -20.0, 20.0),
    ObsField("rel_vel", 3, 6, "m/s", "estimated relative velocity v = dp/dt", -50.0, 50.0),
    ObsField("rel_quat", 6, 10, "-", "estimated attitude q_NB [w, x, y, z]", -1.0, 1.0),
    ObsField("imu_acc", 10, 13, "m/s^2", "target accelerometer (specific force), moving average",
             -100.0, 100.0),
    ObsField("imu_gyro", 13, 16, "rad/s", "target gyro Omega_N, moving average", -20.0, 20.0),
    ObsField("ref_pos", 16, 19, "m", "reference position now", -20.0, 20.0),
    ObsField("ref_vel", 19, 22, "m/s", "reference velocity now", -50.0, 50.0),
    ObsField("ref_quat", 22, 26, "-", "reference attitude now [w, x, y, z]", -1.0, 1.0),
)
OBS_DIM = 26
#: name -> (start, stop)
OBS_FIELDS: dict[str, tuple[int, int]] = {f.name: (f.start, f.stop) for f in OBSERVATION}
OBS_REL, OBS_IMU, OBS_REF = 0, 10, 16  # kernel offsets: estimate (10), IMU (6), reference (10)


def observation_bounds() -> tuple[np.ndarray, np.ndarray]:
    """Finite ``(low, high)`` of the observation Box (float32); the env clips into them."""
    low = np.empty(OBS_DIM, np.float32)
    high = np.empty(OBS_DIM, np.float32)
    for f in OBSERVATION:
        low[f.slice], high[f.slice] = f.low, f.high
    return low, high


def observation_structure() -> dict[str, int]:
    """Gymnasium-MuJoCo style: field name -> number of entries, in observation order."""
    return {f.name: f.stop - f.start for f in OBSERVATION}


def obs_field(obs: np.ndarray, name: str) -> np.ndarray:
    """A named field of an observation (or a batch of them), as float64."""
    lo, hi = OBS_FIELDS[name]
    return np.asarray(obs[..., lo:hi], dtype=float)


# -- action --------------------------------------------------------------------------------------
#: the normalised action that idles the motors: T_min, no body rates (a landed drone's)
IDLE_ACTION = (-1.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class ActionLimits:
    """Affine map of ``Box(-1, 1, (4,))`` to ``T in [t_min, t_max]`` (m/s^2) and body rates
    ``+-w_max`` (rad/s); the paper's limits by default. The MPC's input bounds come from here."""

    t_min: float = 2.0
    t_max: float = 20.0
    w_max: float = 3.14

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not (isinstance(v, int | float) and math.isfinite(v)
                                           and 0 < v <= 100):
                raise ValueError(f"action_limits: {f.name!r} must be a finite number in (0, 100], "
                                 f"got {v!r}")
        if self.t_max <= self.t_min:
            raise ValueError(f"ActionLimits: t_max ({self.t_max}) must exceed t_min ({self.t_min})")

    @classmethod
    def from_any(cls, value: Any) -> ActionLimits:
        """``None`` (the paper's), an ``ActionLimits`` or a dict of ``t_min``, ``t_max``,
        ``w_max``."""
        if value is None:
            return cls()
        if isinstance(value, cls):
            return value
        if isinstance(value, dict):
            bad = sorted(set(value) - {f.name for f in fields(cls)})
            if bad:
                raise ValueError(f"action_limits: unknown key(s) {bad}; valid: t_min, t_max, "
                                 "w_max")
            return cls(**value)
        raise ValueError(f"action_limits must be a dict of t_min, t_max, w_max, got {value!r}")

    def to_command(self, action: np.ndarray) -> np.ndarray:
        """Normalised action(s) (clipped to the box) -> command(s) ``[T, wx, wy, wz]``."""
        a = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
        cmd = a * self.w_max
        cmd[..., 0] = self.t_min + 0.5 * (a[..., 0] + 1.0) * (self.t_max - self.t_min)
        return cmd

    def to_action(self, command: np.ndarray) -> np.ndarray:
        """Inverse map (clipped to the box): what an agent returns for a command ``[T, w]``."""
        c = np.asarray(command, dtype=float)
        a = c / self.w_max
        a[..., 0] = 2.0 * (c[..., 0] - self.t_min) / (self.t_max - self.t_min) - 1.0
        return np.clip(a, -1.0, 1.0)

    @property
    def u_min(self) -> np.ndarray:
        return np.array([self.t_min, -self.w_max, -self.w_max, -self.w_max])

    @property
    def u_max(self) -> np.ndarray:
        return np.array([self.t_max, self.w_max, self.w_max, self.w_max])

    def as_array(self) -> np.ndarray:
        return np.array([self.t_min, self.t_max, self.w_max])


@njit(cache=True)
def actions_to_commands(action, lim, out_action, cmd):
    """Kernel form of :meth:`ActionLimits.to_command`: clips ``action`` into ``out_action`` (what
    every reward term reads) and maps it to ``cmd``; ``lim = ActionLimits.as_array()``."""
    for b in range(action.shape[0]):
        for i in range(4):
            out_action[b, i] = min(1.0, max(-1.0, action[b, i]))
        cmd[b, 0] = lim[0] + 0.5 * (out_action[b, 0] + 1.0) * (lim[1] - lim[0])
        for i in range(1, 4):
            cmd[b, i] = out_action[b, i] * lim[2]


# -- termination ---------------------------------------------------------------------------------
class TerminationReason(IntEnum):
    """Why an episode ended early (``info["termination_reason"]`` is the lower-case name)."""

    NONE = 0
    GROUND = 1  # skids at or below the ground
    TARGET = 2  # the drone touched the target's body (a collision)
    OUT_OF_BOUNDS = 3  # left the bubble around the target
    NON_FINITE = 4  # the simulation produced NaN or inf
    TOUCHDOWN = 5  # skids on the landing pad (a crash, except where the task lands)
    RING = 6  # touched a ring's rim
    LANDED = 7  # landing: resting on the pad at the end of the settle window
    UNSETTLED = 8  # landing: the settle window ended without the drone resting on the pad

    @property
    def label(self) -> str:
        return "" if self is TerminationReason.NONE else self.name.lower()


TERM_NONE, TERM_GROUND, TERM_TARGET, TERM_BOUNDS, TERM_NONFINITE, TERM_TOUCHDOWN, TERM_RING, \
    TERM_LANDED, TERM_UNSETTLED = (int(r) for r in TerminationReason)
TERM_REASONS: tuple[str, ...] = tuple(r.label for r in TerminationReason)
#: terminations that are not failures
TERM_OK = (TERM_NONE, TERM_LANDED)


# -- per-step metrics (one row per env, written by the task's batched hook) -----------------------
class Metric(IntEnum):
    """Columns of the per-step metrics array ``(num_envs, N_METRICS)``."""

    ERR_EST = 0  # e_i from the estimate (m), the paper's definition
    ERR_TRUE = 1  # e_i from the true relative position (m)
    R_ALIVE = 2
    R_TRACK = 3
    R_VEL = 4
    R_EFFORT = 5
    R_CRASH = 6
    R_TASK = 7
    REWARD = 8  # the sum of the reward terms
    TERM = 9  # TerminationReason of this step
    EFFORT = 10  # |u - [g, 0, 0, 0]|^2 in physical units


N_METRICS = len(Metric)
(M_ERR_EST, M_ERR_TRUE, M_R_ALIVE, M_R_TRACK, M_R_VEL, M_R_EFFORT, M_R_CRASH, M_R_TASK, M_REWARD,
 M_TERM, M_EFFORT) = (int(m) for m in Metric)
#: reward terms: ``info["reward_<name>"]`` and their metrics column
REWARD_TERMS: dict[str, int] = {"alive": M_R_ALIVE, "tracking": M_R_TRACK, "velocity": M_R_VEL,
                                "effort": M_R_EFFORT, "crash": M_R_CRASH, "task": M_R_TASK}


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms (see each env's docstring for the formula).

    ``alive``: per step while flying; ``tracking``: the scale of the bounded tracking term;
    ``velocity``, ``effort``: penalty weights; ``crash``: paid once on a failure termination."""

    alive: float = 1.0
    tracking: float = 1.0
    velocity: float = 0.05
    effort: float = 0.01
    crash: float = 10.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) \
                    or not 0.0 <= v <= 1e6:
                raise ValueError(f"reward_weights[{f.name!r}] must be a finite number in "
                                 f"[0, 1e6], got {v!r}")

    @classmethod
    def from_any(cls, value: Any) -> RewardWeights:
        if value is None:
            return cls()
        if isinstance(value, cls):
            return value
        if not isinstance(value, dict):
            raise ValueError(f"reward_weights must be a dict of {[f.name for f in fields(cls)]}, "
                             f"got {value!r}")
        bad = sorted(set(value) - {f.name for f in fields(cls)})
        if bad:
            raise ValueError(f"reward_weights: unknown key(s) {bad}; valid: "
                             f"{[f.name for f in fields(cls)]}")
        return cls(**value)

    def as_array(self) -> np.ndarray:
        return np.array([self.alive, self.tracking, self.velocity, self.effort, self.crash])


# -- validation helper shared by every constructor -------------------------------------------------
def check_number(owner: str, name: str, value: Any, lo: float = -math.inf, hi: float = math.inf,
                 lo_open: bool = False, integer: bool = False) -> float:
    """``value`` as a float, finite and in ``[lo, hi]`` (``(lo, hi]`` with ``lo_open``), or a
    ``ValueError`` that names ``owner.name`` and the accepted range."""
    ok_type = isinstance(value, int | float | np.integer | np.floating) and not isinstance(value,
                                                                                          bool)
    if integer:
        ok_type = isinstance(value, int | np.integer) and not isinstance(value, bool)
    rng = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
    if not ok_type or not math.isfinite(float(value)) or float(value) > hi or \
            (float(value) <= lo if lo_open else float(value) < lo):
        kind = "an integer" if integer else "a finite number"
        raise ValueError(f"{owner}: {name!r} must be {kind} in {rng}, got {value!r}")
    return float(value)
