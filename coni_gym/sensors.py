"""Onboard measurements: the relative estimate (p, v, q_NB) and the target IMU (batched kernels).

The truth is derived from the world-frame states of both bodies (never from the relative model):

* ``p = R_NW (t_B - t_N)``, ``v = dp/dt = R_NW (v_B - v_N) - Omega x p``, ``q_NB = q_WN^-1 q_WB``;
* accelerometer: specific force ``R_NW (a_N - g_W)`` (a target at rest reads ``(0, 0, +g)``);
* gyro: ``Omega_N``.

The sensor model (:class:`NoiseConfig`; ``noise=`` of every env, presets :data:`NOISE_PRESETS`)
turns the truth into measurements, in this order:

1. the IMU's own truth: an accelerometer mounted at ``imu_lever_arm`` (m, in N) away from the
   N origin reads ``f + beta x r + Omega x (Omega x r)``; ``imu_frame="world"`` reports the
   specific force expressed in W instead of N (an *emulation of the authors' public
   simulation*, not physics: see :data:`IMU_FRAMES`);
2. Gaussian noise per axis (the attitude as a small rotation vector), the relative estimate's
   growing with the range ``|p|`` (``pos_per_m``, ``vel_per_m``), the IMU's with the target's
   speed (ground-vehicle vibration, ``acc_per_mps``, ``gyro_per_mps``), plus per-episode
   constant biases of the IMU (``acc_bias``, ``gyro_bias``) and of the estimated attitude
   (``att_bias``; standard deviations of the draws);
3. a latency ring buffer (``latency`` from the sim profile, in control steps), optional dropout
   and an update rate of the relative estimate (``est_rate``): between updates, and when an
   update is lost, the estimate holds its last value;
4. the IMU averaged over the last ``imu_window`` samples (pre-filled at reset with the first
   reading).

Paper defaults (section IV-A): sigma_p 0.025 m, sigma_v 0.025 m/s, sigma_att 0.044 rad,
sigma_acc 0.025 m/s^2, sigma_gyro 0.044 rad/s, and nothing else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
from numba import njit, prange

from coni_gym._jit import PARALLEL_MIN_ENVS, batched, quat_product_jit, quat_rot
from coni_gym._normals import fill_normals, row_streams
from coni_gym.spec import CONTROL_DT, check_number

#: layout of one measurement row: rel(10) = p, v, q_NB; imu(6) = acc, gyro
MEAS_DIM = 16
N_NOISE = 15  # standard normals a step: p(3) v(3) att(3) acc(3) gyro(3)
LATENCY_BUFFER_LEN = 16  # measurements kept for the latency: at most 15 control steps of delay

#: what the accelerometer reading is expressed in. ``"target"``: the specific force in N, what an
#: IMU fixed to the target measures (physics; the default). ``"world"``: the target's specific
#: force expressed in W, ``R_WN f`` (a circling car reads ``(-v w sin psi, v w cos psi, g)``
#: instead of ``(0, v w, g)``), which is what the authors' public numerical simulation feeds
#: its MPC as the IMU reading. It is an emulation of that simulation for comparisons with the
#: paper's simulated figures, not a sensor that exists. The gyro stays ``Omega_N`` (for a
#: planar target the two frames' yaw rates coincide).
IMU_FRAMES = ("target", "world")

#: kernel parameter vector of a sensor model (:meth:`NoiseConfig.model_array`)
_M_POS, _M_VEL, _M_ATT, _M_ACC, _M_GYRO = 0, 1, 2, 3, 4
_M_POS_PER_M, _M_VEL_PER_M, _M_ACC_PER_MPS, _M_GYRO_PER_MPS = 5, 6, 7, 8
_M_LEVER = 9  # 3 entries
_M_WORLD, _M_RATE = 12, 13
MODEL_DIM = 14


@dataclass(frozen=True)
class NoiseConfig:
    """The onboard sensor model: standard deviations per axis and the effects of a real rig.

    The first five fields are the paper's Gaussian noise; every other field is off by default
    (``"paper"`` and ``"none"`` leave them off). Accepted ranges: :data:`NOISE_RANGES`.
    """

    pos: float = 0.025  # m, relative position
    vel: float = 0.025  # m/s, relative velocity
    att: float = 0.044  # rad, relative attitude (rotation vector)
    acc: float = 0.025  # m/s^2, target accelerometer
    gyro: float = 0.044  # rad/s, target gyro
    pos_per_m: float = 0.0  # m of position std added per m of range |p|
    vel_per_m: float = 0.0  # m/s of velocity std added per m of range |p|
    acc_per_mps: float = 0.0  # m/s^2 of accelerometer std added per m/s of target speed (vibration)
    gyro_per_mps: float = 0.0  # rad/s of gyro std added per m/s of target speed (vibration)
    acc_bias: float = 0.0  # m/s^2, std of the per-episode constant accelerometer bias, per axis
    gyro_bias: float = 0.0  # rad/s, std of the per-episode constant gyro bias, per axis
    att_bias: float = 0.0  # rad, std of a per-episode constant attitude error of the estimate
    #                        (extrinsic calibration of the device on the drone), per axis
    est_rate: float = 0.0  # Hz, update rate of the relative estimate (0: every control step)
    imu_lever_arm: tuple[float, float, float] = (0.0, 0.0, 0.0)  # m, the IMU's position in N
    imu_frame: str = "target"  # "target" (physics) or "world" (the authors' simulation)

    def validate(self) -> None:
        for name, (lo, hi) in NOISE_RANGES.items():
            val = getattr(self, name)
            if name == "imu_lever_arm":
                if not isinstance(val, tuple | list) or len(val) != 3:
                    raise ValueError(f"noise: 'imu_lever_arm' must have 3 entries (m, in N), "
                                     f"got {val!r}")
                for v in val:
                    check_number("noise", name, v, lo, hi)
            elif name == "est_rate":
                try:
                    if val != 0:
                        check_number("noise", name, val, lo, hi)
                except ValueError:
                    raise ValueError(f"noise: 'est_rate' must be 0 (every control step) or a "
                                     f"finite number in [{lo:g}, {hi:g}] Hz, got {val!r}") from None
            else:
                check_number("noise", name, val, lo, hi)
        if self.imu_frame not in IMU_FRAMES:
            raise ValueError(f"noise: 'imu_frame' must be one of {IMU_FRAMES}, got "
                             f"{self.imu_frame!r}")

    def as_array(self) -> np.ndarray:
        """The five Gaussian standard deviations (pos, vel, att, acc, gyro)."""
        return np.array([self.pos, self.vel, self.att, self.acc, self.gyro], dtype=float)

    def model_array(self) -> np.ndarray:
        """The kernel's parameter vector (``MODEL_DIM``,)."""
        m = np.zeros(MODEL_DIM)
        m[0:5] = self.as_array()
        m[_M_POS_PER_M], m[_M_VEL_PER_M] = self.pos_per_m, self.vel_per_m
        m[_M_ACC_PER_MPS], m[_M_GYRO_PER_MPS] = self.acc_per_mps, self.gyro_per_mps
        m[_M_LEVER:_M_LEVER + 3] = self.imu_lever_arm
        m[_M_WORLD] = 1.0 if self.imu_frame == "world" else 0.0
        m[_M_RATE] = self.est_rate * CONTROL_DT  # updates per control step
        return m

    @property
    def is_zero(self) -> bool:
        """No random draws a step (the Gaussian and speed/range-dependent stds all zero)."""
        return not any((self.pos, self.vel, self.att, self.acc, self.gyro, self.pos_per_m,
                        self.vel_per_m, self.acc_per_mps, self.gyro_per_mps))

    @property
    def has_bias(self) -> bool:
        return self.acc_bias > 0 or self.gyro_bias > 0 or self.att_bias > 0

    @property
    def is_exact(self) -> bool:
        """Measurements equal the truth (no noise, no bias, every step, IMU at the N origin in N)."""
        return (self.is_zero and not self.has_bias and self.est_rate == 0
                and not any(self.imu_lever_arm) and self.imu_frame == "target")


#: accepted ranges of the sensor model's numeric fields (SI units; est_rate: 0 or in the range)
NOISE_RANGES: dict[str, tuple[float, float]] = {
    "pos": (0.0, 5.0), "vel": (0.0, 5.0), "att": (0.0, 1.0), "acc": (0.0, 20.0),
    "gyro": (0.0, 5.0), "pos_per_m": (0.0, 1.0), "vel_per_m": (0.0, 1.0),
    "acc_per_mps": (0.0, 10.0), "gyro_per_mps": (0.0, 2.0), "acc_bias": (0.0, 5.0),
    "gyro_bias": (0.0, 1.0), "att_bias": (0.0, 0.5), "est_rate": (1.0, 1000.0), "imu_lever_arm": (-5.0, 5.0),
}
#: the largest accepted standard deviations of the paper's five (m, m/s, rad, m/s^2, rad/s)
NOISE_MAX = {k: NOISE_RANGES[k][1] for k in ("pos", "vel", "att", "acc", "gyro")}
_ZERO = NoiseConfig(0.0, 0.0, 0.0, 0.0, 0.0)
#: named sensor models. ``paper``: section IV-A. ``none``: exact. ``field``: the field profile's
#: (``configs/sim/field.yaml``, ``noise:``; loaded on first use). ``authors-sim``: an emulation of
#: the authors' public simulation as the reality issue reads its code: the paper's variances
#: passed where standard deviations are expected (sigma_p = 0.025^2 m, about 0.6 mm), no gyro
#: noise, and the IMU in the world frame. Not physics.
NOISE_PRESETS: dict[str, NoiseConfig] = {
    "paper": NoiseConfig(),
    "none": _ZERO,
    "authors-sim": NoiseConfig(pos=0.025 ** 2, vel=0.025 ** 2, att=0.044 ** 2, acc=0.025 ** 2,
                               gyro=0.0, imu_frame="world"),
}
NOISE_NAMES = ("paper", "none", "field", "authors-sim")


def _preset(name: str) -> NoiseConfig:
    if name == "field" and "field" not in NOISE_PRESETS:
        from coni_gym.config import load_yaml

        spec = load_yaml("sim/field.yaml").get("noise")
        if not isinstance(spec, dict):
            raise ValueError("configs/sim/field.yaml: 'noise' must be a mapping of the sensor "
                             "model's fields")
        NOISE_PRESETS["field"] = make_noise(spec, base="none")
    return NOISE_PRESETS[name]


def make_noise(noise: str | dict[str, Any] | NoiseConfig | None,
               base: str = "paper") -> NoiseConfig:
    """A sensor model: ``"paper"`` (default), ``"none"``, ``"field"``, ``"authors-sim"``, a
    :class:`NoiseConfig`, or a dict of its fields (on top of the ``base`` preset, ``paper``
    unless told: ``{"pos": 0.05}`` is the paper's model with a larger position noise)."""
    if noise is None:
        return NOISE_PRESETS["paper"]
    if isinstance(noise, NoiseConfig):
        noise.validate()
        return noise
    valid = [f.name for f in fields(NoiseConfig)]
    if isinstance(noise, str):
        if noise not in NOISE_NAMES:
            raise ValueError(f"unknown noise {noise!r}; valid: 'paper', 'none', 'field', "
                             f"'authors-sim' or a dict with keys {valid}")
        return _preset(noise)
    if isinstance(noise, dict):
        bad = sorted(set(noise) - set(valid))
        if bad:
            raise ValueError(f"unknown noise key(s) {bad}; valid keys: {valid}")
        vals: dict[str, Any] = {**_preset(base).__dict__, **noise}
        arm = vals["imu_lever_arm"]
        if isinstance(arm, list):
            vals["imu_lever_arm"] = tuple(arm)
        cfg = NoiseConfig(**vals)
        cfg.validate()  # every value finite and in its range, before any conversion
        return replace(cfg, **{k: float(vals[k]) for k in NOISE_RANGES if k != "imu_lever_arm"},
                       imu_lever_arm=tuple(float(x) for x in cfg.imu_lever_arm))
    raise ValueError(f"noise must be 'paper', 'none', 'field', 'authors-sim' or a dict of the "
                     f"sensor model's fields, got {noise!r}")


def resolve_noise(noise: Any = None, profile_noise: Any = None,
                  imu_frame: str | None = None) -> NoiseConfig:
    """An env's sensor model: ``noise`` when it is given (not None); else the sim profile's own
    (``SimProfile.noise``: the ``field`` profile brings one); else the paper's. ``imu_frame``
    (``"target"`` or ``"world"``), when given, overrides the model's accelerometer frame."""
    model = make_noise(noise if noise is not None else profile_noise)
    if imu_frame is not None:
        if imu_frame not in IMU_FRAMES:
            raise ValueError(f"imu_frame must be one of {IMU_FRAMES}, got {imu_frame!r}")
        model = replace(model, imu_frame=imu_frame)
    return model


@batched
def relative_truth(drone, tgt, g, rel, imu):
    """True relative state ``rel`` (B, 10) and exact IMU ``imu`` (B, 6) from world states."""
    for b in prange(drone.shape[0]):
        relative_truth_row(drone[b], tgt[b], g, rel[b], imu[b])


@njit(cache=True, inline="always")
def relative_truth_row(d, t, g, rel, imu):
    """One env's true relative state ``rel`` (10,) and exact IMU ``imu`` (6,) from the drone's
    and the target's world states ``d`` and ``t``."""
    nw, nx, ny, nz = t[9], t[10], t[11], t[12]
    # R_WN; p = R_WN^T (t_B - t_N)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = quat_rot(nw, nx, ny, nz)
    dx, dy, dz = d[0] - t[0], d[1] - t[1], d[2] - t[2]
    ux, uy, uz = d[3] - t[3], d[4] - t[4], d[5] - t[5]
    px = r00 * dx + r10 * dy + r20 * dz
    py = r01 * dx + r11 * dy + r21 * dz
    pz = r02 * dx + r12 * dy + r22 * dz
    ox, oy, oz = t[13], t[14], t[15]
    rel[0], rel[1], rel[2] = px, py, pz
    rel[3] = r00 * ux + r10 * uy + r20 * uz - (oy * pz - oz * py)
    rel[4] = r01 * ux + r11 * uy + r21 * uz - (oz * px - ox * pz)
    rel[5] = r02 * ux + r12 * uy + r22 * uz - (ox * py - oy * px)
    # q_NB = conj(q_WN) (x) q_WB
    qw, qx, qy, qz = quat_product_jit((nw, -nx, -ny, -nz), (d[6], d[7], d[8], d[9]))
    if qw < 0.0:  # one hemisphere, for readability only: q and -q are one attitude
        qw, qx, qy, qz = -qw, -qx, -qy, -qz
    rel[6], rel[7], rel[8], rel[9] = qw, qx, qy, qz
    ax, ay, az = t[6], t[7], t[8] + g
    imu[0] = r00 * ax + r10 * ay + r20 * az
    imu[1] = r01 * ax + r11 * ay + r21 * az
    imu[2] = r02 * ax + r12 * ay + r22 * az
    imu[3], imu[4], imu[5] = ox, oy, oz


@njit(cache=True, inline="always")
def _imu_truth(imu, tgt, model, out):
    """The exact reading of the IMU as mounted and reported: ``out`` (6,) from the reading at the
    N origin in N (``imu``), the lever arm (``beta x r + Omega x (Omega x r)``) and the frame."""
    ax, ay, az = imu[0], imu[1], imu[2]
    ox, oy, oz = imu[3], imu[4], imu[5]
    rx, ry, rz = model[_M_LEVER], model[_M_LEVER + 1], model[_M_LEVER + 2]
    if rx != 0.0 or ry != 0.0 or rz != 0.0:
        bx, by, bz = tgt[16], tgt[17], tgt[18]
        # Omega x r, then Omega x (Omega x r) and beta x r
        cx, cy, cz = oy * rz - oz * ry, oz * rx - ox * rz, ox * ry - oy * rx
        ax += by * rz - bz * ry + oy * cz - oz * cy
        ay += bz * rx - bx * rz + oz * cx - ox * cz
        az += bx * ry - by * rx + ox * cy - oy * cx
    if model[_M_WORLD] > 0.5:  # the authors' simulation: R_WN f instead of f
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = quat_rot(tgt[9], tgt[10], tgt[11], tgt[12])
        ax, ay, az = (r00 * ax + r01 * ay + r02 * az, r10 * ax + r11 * ay + r12 * az,
                      r20 * ax + r21 * ay + r22 * az)
    out[0], out[1], out[2], out[3], out[4], out[5] = ax, ay, az, ox, oy, oz


@njit(cache=True, inline="always")
def _noisy(rel, imu, z, sp, sv, sa, sacc, sgyro, bias, out):
    """One noisy measurement row ``out`` (MEAS_DIM,) from the truth ``rel`` and ``imu`` (the
    IMU's own truth), standard normals ``z`` and the standard deviations of this step."""
    for i in range(6):
        out[i] = rel[i] + z[i] * (sp if i < 3 else sv)
    # attitude: q (x) exp(delta), delta ~ N(0, sigma_att^2) per axis, plus the episode's bias
    ex, ey, ez = z[6] * sa + bias[6], z[7] * sa + bias[7], z[8] * sa + bias[8]
    ang = math.sqrt(ex * ex + ey * ey + ez * ez)
    if ang == 0.0:
        for i in range(6, 10):
            out[i] = rel[i]
    else:
        k = math.sin(0.5 * ang) / ang
        dw, dx, dy, dz = math.cos(0.5 * ang), k * ex, k * ey, k * ez
        out[6], out[7], out[8], out[9] = quat_product_jit((rel[6], rel[7], rel[8], rel[9]),
                                                          (dw, dx, dy, dz))
        n = math.sqrt(out[6] ** 2 + out[7] ** 2 + out[8] ** 2 + out[9] ** 2)
        sgn = 1.0 if out[6] >= 0.0 else -1.0
        for i in range(6, 10):
            out[i] *= sgn / n
    for i in range(3):
        out[10 + i] = imu[i] + z[9 + i] * sacc + bias[i]
        out[13 + i] = imu[3 + i] + z[12 + i] * sgyro + bias[3 + i]


@batched
def sense(rel, imu, tgt, z, drop_u, model, bias, latency, dropout, ring, ring_pos, imu_buf,
          imu_pos, est_clock, scratch, est, imu_raw, imu_filt, active, prefill):
    """One measurement step for every active env; ``prefill`` fills the buffers (reset).

    ``model`` (MODEL_DIM,): the sensor model (:meth:`NoiseConfig.model_array`); ``bias`` (B, 9)
    each env's biases this episode (accelerometer, gyro, attitude rotation vector); ``latency``
    (B, 2): delay in control steps of the relative estimate and of the IMU; ``est_clock`` (B,):
    relative-estimate updates so far (update rate); ``scratch`` (B, 6): room for each env's IMU
    truth.
    """
    win = imu_buf.shape[1]
    rate = model[_M_RATE]
    for b in prange(rel.shape[0]):
        if not active[b]:
            continue
        if prefill[b]:
            ring_pos[b] = 0
            imu_pos[b] = 0
            est_clock[b] = 0.0
        else:
            ring_pos[b] = (ring_pos[b] + 1) % LATENCY_BUFFER_LEN
            imu_pos[b] = (imu_pos[b] + 1) % win
        rb = ring[b]
        slot = rb[ring_pos[b]]
        r = rel[b]
        t = tgt[b]
        sp, sv = model[_M_POS], model[_M_VEL]
        if model[_M_POS_PER_M] != 0.0 or model[_M_VEL_PER_M] != 0.0:
            rng_m = math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
            sp += model[_M_POS_PER_M] * rng_m
            sv += model[_M_VEL_PER_M] * rng_m
        sacc, sgyro = model[_M_ACC], model[_M_GYRO]
        if model[_M_ACC_PER_MPS] != 0.0 or model[_M_GYRO_PER_MPS] != 0.0:
            speed = math.sqrt(t[3] * t[3] + t[4] * t[4] + t[5] * t[5])
            sacc += model[_M_ACC_PER_MPS] * speed
            sgyro += model[_M_GYRO_PER_MPS] * speed
        _imu_truth(imu[b], t, model, scratch[b])
        _noisy(r, scratch[b], z[b], sp, sv, model[_M_ATT], sacc, sgyro, bias[b], slot)
        if prefill[b]:
            for k in range(LATENCY_BUFFER_LEN):
                for i in range(MEAS_DIM):
                    rb[k, i] = slot[i]
            for k in range(win):
                for i in range(6):
                    imu_buf[b, k, i] = slot[10 + i]
            for i in range(10):
                est[b, i] = slot[i]
        else:
            update = True
            if rate > 0.0:  # an update whenever the clock passes a whole number
                c0 = est_clock[b]
                est_clock[b] = c0 + rate
                update = math.floor(c0 + rate + 1e-9) > math.floor(c0 + 1e-9)
            if update and drop_u[b] >= dropout:
                old = rb[(ring_pos[b] - latency[b, 0]) % LATENCY_BUFFER_LEN]
                for i in range(10):
                    est[b, i] = old[i]
            old = rb[(ring_pos[b] - latency[b, 1]) % LATENCY_BUFFER_LEN]
            for i in range(6):
                imu_buf[b, imu_pos[b], i] = old[10 + i]
        for i in range(6):
            imu_raw[b, i] = imu_buf[b, imu_pos[b], i]
            acc = 0.0
            for k in range(win):
                acc += imu_buf[b, k, i]
            imu_filt[b, i] = acc / win


class Sensors:
    """The onboard measurements of ``num_envs`` envs: noise, bias, latency buffer, update rate,
    IMU filter (the sensor model ``noise``, a :class:`NoiseConfig`).

    Arrays (env axis first): ``est`` (B, 10) the relative estimate ``[p, v, q_NB]``,
    ``imu_raw`` (B, 6) the latest (delayed, noisy) IMU sample, ``imu_filt`` (B, 6) its moving
    average over ``imu_window`` samples (what the observation and ``info["imu"]`` carry),
    ``bias`` (B, 9) each env's biases this episode: accelerometer (m/s^2), gyro (rad/s) and the
    estimated attitude's (rotation vector, rad).
    """

    def __init__(self, num_envs: int, noise: NoiseConfig, dropout: float, imu_window: int) -> None:
        B = num_envs
        noise.validate()
        self.noise = noise
        self.dropout = float(dropout)
        self.est = np.zeros((B, 10))
        self.imu_raw = np.zeros((B, 6))
        self.imu_filt = np.zeros((B, 6))
        self.bias = np.zeros((B, 9))
        self._model = noise.model_array()
        self._bias_sigma = np.array([noise.acc_bias] * 3 + [noise.gyro_bias] * 3
                                    + [noise.att_bias] * 3)
        self._noise_on = not noise.is_zero
        self._buf = np.zeros((B, LATENCY_BUFFER_LEN, MEAS_DIM))
        self._buf_pos = np.zeros(B, dtype=np.int64)
        self._imu_buf = np.zeros((B, imu_window, 6))
        self._imu_pos = np.zeros(B, dtype=np.int64)
        self._est_clock = np.zeros(B)
        self._scratch = np.zeros((B, 6))
        self._z = np.zeros((B, N_NOISE), dtype=np.float32)
        self._drop = np.ones(B)
        self._no_prefill = np.zeros(B, dtype=np.bool_)
        self._sense = sense.pick(B)
        self._stream_src: np.random.Generator | None = None
        self._row_streams = np.zeros(B, dtype=np.uint64)
        self._large = B >= PARALLEL_MIN_ENVS

    def _draw_normals(self, rng: np.random.Generator) -> None:
        """This step's standard normals ``_z``, each row from its own stream
        (:mod:`coni_gym._normals`), rows in parallel: the numbers depend on the seed and the
        batch size, never on the thread count."""
        if self._stream_src is not rng:  # a new noise generator: the rows' streams, once
            self._stream_src, self._row_streams = rng, row_streams(rng, self._z.shape[0])
        fill_normals(self._row_streams, self._z)

    def measure(self, rel: np.ndarray, imu_exact: np.ndarray, target_state: np.ndarray,
                latency: np.ndarray, rng: np.random.Generator, active: np.ndarray,
                reset: bool = False) -> None:
        """One measurement of the ``active`` envs from the truth (the relative state, the
        exact IMU at the N origin and the target's world state); ``reset`` draws the episode's
        biases and pre-fills the latency buffer and the IMU filter with the first reading.

        ``rng`` is a ``np.random.Generator``, or a stand-in with its ``standard_normal(size,
        dtype, out)`` and ``random(size)`` that draws whole batches (one generator per row,
        :class:`coni_gym.experiments.batch.PerEnvNoise`). Noise comes as float32 standard
        normals (far finer than the levels they scale). A large batch with a real generator
        draws a reset's numbers for the starting rows only, and a step's from per-row streams
        in parallel (:meth:`_draw_normals`); everything else draws whole batches, in a fixed order."""
        fast = self._large and isinstance(rng, np.random.Generator)
        if reset and fast:  # a few rows of a large batch start an episode
            rows = np.flatnonzero(active)
            if self.noise.has_bias:
                self.bias[rows] = rng.standard_normal((rows.size, 9)) * self._bias_sigma
            if self._noise_on:
                self._z[rows] = rng.standard_normal((rows.size, N_NOISE), dtype=np.float32)
            if self.dropout > 0:
                self._drop[rows] = rng.random(rows.size)
        else:
            if reset and self.noise.has_bias:
                draw = rng.standard_normal(self.bias.shape) * self._bias_sigma
                self.bias[active] = draw[active]
            if self._noise_on:
                if fast:
                    self._draw_normals(rng)
                else:
                    rng.standard_normal(out=self._z, dtype=np.float32)
            if self.dropout > 0:
                self._drop[:] = rng.random(self._drop.shape[0])
        self._sense(rel, imu_exact, target_state, self._z, self._drop, self._model,
                    self.bias, latency, self.dropout, self._buf, self._buf_pos,
                    self._imu_buf, self._imu_pos, self._est_clock, self._scratch, self.est,
                    self.imu_raw, self.imu_filt, active, active if reset else self._no_prefill)
