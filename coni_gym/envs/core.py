"""The batched environment core shared by the single env and the vector env.

One :class:`SimCore` holds ``num_envs`` copies of the world (drone and target in W), their
sensors, the task's reference, and computes observations, rewards and terminations with numba
kernels over arrays of shape ``(num_envs, ...)``. The single Gymnasium env is this core with
``num_envs = 1``; nothing in it is written twice.

Data flow of one control step: normalised action -> command (affine, clipped) -> drone (W) and
target (W) advanced -> relative truth and exact IMU -> noisy, delayed, filtered measurements ->
observation, reward terms, termination.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit, prange

from coni_gym import geometry as geo
from coni_gym._jit import batched, quat_rot
from coni_gym.sensors import MEAS_DIM, N_NOISE, RING_LEN, make_noise, relative_truth, sense
from coni_gym.sim.profiles import N_GUST_MODES, draw_dynamics, draw_gusts, make_sim_profile
from coni_gym.sim.quadrotor import (
    DRONE_PARAM_DIM,
    DRONE_STATE_DIM,
    P_WIND,
    integrate_drones,
)
from coni_gym.targets import (
    KIND_SCRIPTED,
    TARGET_STATE_DIM,
    ScriptedTarget,
    TargetProfile,
    make_target,
    step_targets,
    target_state,
)
from coni_gym.tasks.base import REF_DIM, Task

#: observation layout: name -> (start, stop); all in the target frame N, SI units
OBS_FIELDS: dict[str, tuple[int, int]] = {
    "rel_pos": (0, 3),  # estimated p, m
    "rel_vel": (3, 6),  # estimated v = dp/dt, m/s
    "rel_quat": (6, 10),  # estimated q_NB [w, x, y, z]
    "imu_acc": (10, 13),  # filtered target accelerometer (specific force), m/s^2
    "imu_gyro": (13, 16),  # filtered target gyro Omega_N, rad/s
    "ref_pos": (16, 19),  # reference position now, m
    "ref_vel": (19, 22),  # reference velocity now, m/s
    "ref_quat": (22, 26),  # reference attitude now
}
OBS_DIM = 26

#: per-env step metrics computed by the kernel
(M_ERR_EST, M_ERR_TRUE, M_R_ALIVE, M_R_TRACK, M_R_VEL, M_R_EFFORT, M_R_CRASH, M_REWARD, M_TERM,
 M_EFFORT, M_R_TASK) = range(11)
N_METRICS = 11
REWARD_TERMS = ("alive", "tracking", "velocity", "effort", "crash", "task")
TERM_NONE, TERM_GROUND, TERM_TARGET, TERM_BOUNDS, TERM_NONFINITE, TERM_TOUCHDOWN, TERM_RING = range(7)
TERM_REASONS = ("", "ground", "target", "out_of_bounds", "non_finite", "touchdown", "ring")


@dataclass(frozen=True)
class RewardWeights:
    """``reward = alive - tracking * e_true - velocity * |v - v_ref| - effort * |a - a_hover|^2
    - crash`` (crash once, on termination). ``e_true`` in m, speeds in m/s, actions normalised."""

    alive: float = 1.0
    tracking: float = 1.0
    velocity: float = 0.05
    effort: float = 0.01
    crash: float = 10.0

    def as_array(self) -> np.ndarray:
        return np.array([self.alive, self.tracking, self.velocity, self.effort, self.crash])


@dataclass(frozen=True)
class ActionLimits:
    """Affine map of ``Box(-1, 1, (4,))`` to ``T in [t_min, t_max]`` and rates ``+-w_max``."""

    t_min: float = 2.0
    t_max: float = 20.0
    w_max: float = 3.14

    def to_command(self, action: np.ndarray) -> np.ndarray:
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

    def as_array(self) -> np.ndarray:
        return np.array([self.t_min, self.t_max, self.w_max])


@njit(cache=True)
def reset_targets(prm, xy, out, active):
    """Exact target states at t = 0 for the active envs (planar positions already set)."""
    for b in range(prm.shape[0]):
        if active[b] and int(prm[b, 0]) != KIND_SCRIPTED:
            target_state(prm[b], 0.0, xy[b], out[b])


@njit(cache=True)
def place_drones(tgt, ref, dprm, g, drone, active):
    """Drones on the reference's first point, at rest in W, level with the target's heading,
    at hover thrust (their thrust coefficient included)."""
    for b in range(tgt.shape[0]):
        if not active[b]:
            continue
        t = tgt[b]
        nw, nx, ny, nz = t[9], t[10], t[11], t[12]
        px, py, pz = ref[b, 0], ref[b, 1], ref[b, 2]
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = quat_rot(nw, nx, ny, nz)  # R_WN
        drone[b, 0] = t[0] + r00 * px + r01 * py + r02 * pz
        drone[b, 1] = t[1] + r10 * px + r11 * py + r12 * pz
        drone[b, 2] = t[2] + r20 * px + r21 * py + r22 * pz
        yaw = math.atan2(2 * (nw * nz + nx * ny), 1 - 2 * (ny * ny + nz * nz))
        drone[b, 3:6] = 0.0
        drone[b, 6], drone[b, 7], drone[b, 8], drone[b, 9] = (math.cos(0.5 * yaw), 0.0, 0.0,
                                                              math.sin(0.5 * yaw))
        drone[b, 10:13] = 0.0
        drone[b, 13] = g * dprm[b, 2]


@njit(cache=True)
def gust_wind(gusts, wind_mean, t, dprm, active):
    """Wind of every active env at its time: mean plus its sum-of-sinusoids gust field."""
    for b in range(gusts.shape[0]):
        if not active[b]:
            continue
        for a in range(3):
            w = wind_mean[b, a]
            for k in range(gusts.shape[2]):
                w += gusts[b, a, k, 0] * math.sin(gusts[b, a, k, 1] * t[b] + gusts[b, a, k, 2])
            dprm[b, P_WIND + a] = w


@njit(cache=True)
def actions_to_commands(action, lim, cmd):
    for b in range(action.shape[0]):
        a0 = min(1.0, max(-1.0, action[b, 0]))
        cmd[b, 0] = lim[0] + 0.5 * (a0 + 1.0) * (lim[1] - lim[0])
        for i in range(1, 4):
            cmd[b, i] = min(1.0, max(-1.0, action[b, i])) * lim[2]


@njit(cache=True)
def target_contact(px, py, pz):
    """Contact of the drone at relative position p with the target body: TERM_NONE, TERM_TARGET
    (a collision) or TERM_TOUCHDOWN (skids on the top face within the landing pad)."""
    hx, hy = 0.5 * geo.TARGET_SIZE[0], 0.5 * geo.TARGET_SIZE[1]
    if abs(px) <= hx and abs(py) <= hy and pz >= -0.5 * geo.TARGET_SIZE[2]:
        # over the body: the skids touch the top face first
        if pz - geo.SKID_OFFSET <= 0.0:
            pad = 0.5 * geo.PAD_SIZE[0] - geo.SKID_HALF_SPAN
            if abs(px) <= pad and abs(py) <= pad and pz >= -geo.SKID_OFFSET:
                return TERM_TOUCHDOWN
            return TERM_TARGET
        return TERM_NONE
    if _box_distance(px, py, pz) < geo.DRONE_RADIUS:
        return TERM_TARGET
    return TERM_NONE


@njit(cache=True)
def _box_distance(px, py, pz):
    hx, hy, hz = 0.5 * geo.TARGET_SIZE[0], 0.5 * geo.TARGET_SIZE[1], 0.5 * geo.TARGET_SIZE[2]
    dx = max(abs(px) - hx, 0.0)
    dy = max(abs(py) - hy, 0.0)
    dz = max(abs(pz + hz) - hz, 0.0)
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@batched
def score(rel, est, ref, imu_filt, drone, action, hover_action, cmd, g, w, active, metrics, obs):
    """Tracking errors, reward terms, termination and observation of every active env."""
    for b in prange(rel.shape[0]):
        if not active[b]:
            continue
        m = metrics[b]
        finite = True
        for i in range(DRONE_STATE_DIM):
            if not math.isfinite(drone[b, i]):
                finite = False
        e_est = 0.0
        e_true = 0.0
        e_vel = 0.0
        for i in range(3):
            e_est += (est[b, i] - ref[b, i]) ** 2
            e_true += (rel[b, i] - ref[b, i]) ** 2
            e_vel += (rel[b, 3 + i] - ref[b, 3 + i]) ** 2
        e_est, e_true, e_vel = math.sqrt(e_est), math.sqrt(e_true), math.sqrt(e_vel)
        effort = 0.0
        for i in range(4):
            effort += (action[b, i] - hover_action[i]) ** 2
        term = TERM_NONE
        if not finite:
            term = TERM_NONFINITE
        elif drone[b, 2] <= geo.SKID_OFFSET:
            term = TERM_GROUND
        elif target_contact(rel[b, 0], rel[b, 1], rel[b, 2]) != TERM_NONE:
            term = target_contact(rel[b, 0], rel[b, 1], rel[b, 2])
        elif rel[b, 0] ** 2 + rel[b, 1] ** 2 + rel[b, 2] ** 2 > geo.BUBBLE_RADIUS ** 2:
            term = TERM_BOUNDS
        m[M_ERR_EST], m[M_ERR_TRUE] = e_est, e_true
        m[M_R_ALIVE] = w[0]
        m[M_R_TRACK] = -w[1] * e_true
        m[M_R_VEL] = -w[2] * e_vel
        m[M_R_EFFORT] = -w[3] * effort
        m[M_R_CRASH] = -w[4] if term != TERM_NONE and term != TERM_TOUCHDOWN else 0.0
        m[M_R_TASK] = 0.0  # task events (rings passed, a good touchdown) add to it
        m[M_REWARD] = m[M_R_ALIVE] + m[M_R_TRACK] + m[M_R_VEL] + m[M_R_EFFORT] + m[M_R_CRASH]
        m[M_TERM] = term
        # control effort in physical units: |u - [g, 0, 0, 0]|^2
        m[M_EFFORT] = (cmd[b, 0] - g) ** 2 + cmd[b, 1] ** 2 + cmd[b, 2] ** 2 + cmd[b, 3] ** 2
        if not finite:
            m[M_REWARD] = -w[4]
            for i in range(OBS_DIM):
                obs[b, i] = 0.0
            continue
        for i in range(10):
            obs[b, i] = est[b, i]
            obs[b, 16 + i] = ref[b, i]
        for i in range(6):
            obs[b, 10 + i] = imu_filt[b, i]


def parse_randomize(randomize: bool | dict[str, Any] | None) -> dict[str, Any]:
    """``randomize``: False (default), True (the sim profile's dynamics ranges), or a dict with
    keys ``dynamics`` (bool) and ``r``, ``v``, ``omega`` (``[low, high]`` drawn per episode)."""
    if randomize is None or randomize is False:
        return {}
    if randomize is True:
        return {"dynamics": True}
    if not isinstance(randomize, dict):
        raise ValueError(f"randomize must be a bool or a dict, got {randomize!r}")
    valid = ("dynamics", "r", "v", "omega")
    bad = sorted(set(randomize) - set(valid))
    if bad:
        raise ValueError(f"unknown randomize key(s) {bad}; valid: {list(valid)}")
    out: dict[str, Any] = {"dynamics": bool(randomize.get("dynamics", False))}
    for k in ("r", "v", "omega"):
        if k in randomize:
            lo_hi = randomize[k]
            if (not isinstance(lo_hi, list | tuple) or len(lo_hi) != 2
                    or not all(isinstance(x, int | float) for x in lo_hi) or lo_hi[0] > lo_hi[1]):
                raise ValueError(f"randomize[{k!r}] must be [low, high] with low <= high, "
                                 f"got {lo_hi!r}")
            out[k] = (float(lo_hi[0]), float(lo_hi[1]))
    return out


class SimCore:
    """``num_envs`` worlds of one task stepped together (see the module docstring)."""

    def __init__(
        self,
        task: Task,
        num_envs: int = 1,
        target: str | TargetProfile = "circle",
        target_kwargs: dict[str, Any] | None = None,
        noise: Any = "paper",
        sim_profile: Any = "ideal",
        randomize: bool | dict[str, Any] | None = None,
        g: float = 9.81,
        dt: float = 0.01,
        n_substeps: int = 2,
        imu_window: int = 10,
        limits: ActionLimits | None = None,
        reward: RewardWeights | None = None,
    ) -> None:
        if not (isinstance(num_envs, int) and num_envs >= 1):
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        if not (isinstance(n_substeps, int) and n_substeps >= 1):
            raise ValueError(f"n_substeps must be an integer >= 1, got {n_substeps!r}")
        if not (isinstance(imu_window, int) and imu_window >= 1):
            raise ValueError(f"imu_window must be an integer >= 1, got {imu_window!r}")
        if not (dt > 0 and math.isfinite(dt)):
            raise ValueError(f"dt must be > 0, got {dt!r}")
        if not (g > 0 and math.isfinite(g)):
            raise ValueError(f"g must be > 0, got {g!r}")
        self.task = task
        self.num_envs = B = num_envs
        self.target_kwargs = dict(target_kwargs or {})
        if isinstance(target, list | tuple):  # one profile per env (names or objects)
            if len(target) != num_envs:
                raise ValueError(f"target: a list needs one profile per env ({num_envs}), got "
                                 f"{len(target)}")
            kws = (target_kwargs if isinstance(target_kwargs, list | tuple)
                   else [self.target_kwargs] * num_envs)
            self.target_bases = [make_target(t, **dict(k or {})) for t, k in zip(target, kws,
                                                                                  strict=True)]
        else:
            self.target_bases = [make_target(target, **self.target_kwargs)] * num_envs
        self.target = self.target_bases[0]
        self.noise = make_noise(noise)
        self.sim_profile = make_sim_profile(sim_profile)
        self.randomize = parse_randomize(randomize)
        for k in ("v", "omega"):
            for tb in self.target_bases:
                if k in self.randomize and k not in tb.kwargs:
                    raise ValueError(f"randomize[{k!r}] needs a target profile that takes {k!r}; "
                                     f"{tb.name!r} takes {list(tb.kwargs)}")
        self.g, self.dt, self.n_substeps = float(g), float(dt), n_substeps
        self.limits = limits or ActionLimits()
        self.reward_weights = reward or RewardWeights()
        self._lim = self.limits.as_array()
        self._w = self.reward_weights.as_array()
        self._sigma = self.noise.as_array()
        self.hover_action = self.limits.to_action(np.array([self.g, 0.0, 0.0, 0.0]))

        self.t = np.zeros(B)
        self.steps = np.zeros(B, dtype=np.int64)
        self.drone = np.zeros((B, DRONE_STATE_DIM))
        self.drone_params = np.zeros((B, DRONE_PARAM_DIM))
        self.latency = np.zeros((B, 2), dtype=np.int64)
        self.wind_mean = np.zeros((B, 3))
        self.gusts = np.zeros((B, 3, N_GUST_MODES, 3))
        self.target_params = np.zeros((B, 32))
        self.target_xy = np.zeros((B, 2))
        self.target_state = np.zeros((B, TARGET_STATE_DIM))
        self.target_profiles: list[TargetProfile] = list(self.target_bases)
        self._base_target_params = np.stack([tb.params(np.random.default_rng(0))
                                             for tb in self.target_bases])
        self._is_scripted = np.array([isinstance(tb, ScriptedTarget) for tb in self.target_bases])
        prm, lat, wind = draw_dynamics(self.sim_profile, False, np.random.default_rng(0))
        self._nominal = (prm, lat, wind)
        self._scripted: dict[int, np.ndarray] = {}
        self.rel = np.zeros((B, REF_DIM))
        self.imu = np.zeros((B, 6))
        self.est = np.zeros((B, REF_DIM))
        self.imu_raw = np.zeros((B, 6))
        self.imu_filt = np.zeros((B, 6))
        self._ring = np.zeros((B, RING_LEN, MEAS_DIM))
        self._ring_pos = np.zeros(B, dtype=np.int64)
        self._imu_buf = np.zeros((B, imu_window, 6))
        self._imu_pos = np.zeros(B, dtype=np.int64)
        self.ref = np.zeros((B, REF_DIM))
        self.cmd = np.zeros((B, 4))
        self.action = np.zeros((B, 4))
        self.metrics = np.zeros((B, N_METRICS))
        self.obs = np.zeros((B, OBS_DIM), dtype=np.float32)
        self._z = np.zeros((B, N_NOISE), dtype=np.float32)
        self._drop = np.ones(B)
        self._all = np.ones(B, dtype=np.bool_)
        self._mode_step = np.zeros(B, dtype=np.bool_)
        self._noise_on = not self.noise.is_zero
        # serial kernels, or their parallel builds for large batches (same results)
        self._integrate = integrate_drones.pick(B)
        self._step_targets = step_targets.pick(B)
        self._truth = relative_truth.pick(B)
        self._sense = sense.pick(B)
        self._score = score.pick(B)
        self._gusty = self.sim_profile.gust_sigma > 0

    # -- reset ---------------------------------------------------------------------------------
    def reset_envs(self, envs: np.ndarray, rngs: list[np.random.Generator],
                   noise_rng: np.random.Generator) -> None:
        """Start new episodes in ``envs`` (indices) with per-env generators ``rngs``.

        Vectorised over the envs; only per-episode random draws (random targets, randomised
        r, v, omega or dynamics) loop in Python, each env with its own generator."""
        envs = np.asarray(envs, dtype=np.int64)
        if envs.size == 0:
            return
        mask = np.zeros(self.num_envs, dtype=np.bool_)
        mask[envs] = True
        self.task.reset_envs(envs, rngs)
        self.target_params[envs] = self._base_target_params[envs]
        draw_v = "v" in self.randomize or "omega" in self.randomize
        for b, rng in zip(envs, rngs, strict=True):
            base = self.target_bases[b]
            if draw_v:
                kw = dict(base.kwargs)
                for k in ("v", "omega"):
                    if k in self.randomize:
                        kw[k] = float(rng.uniform(*self.randomize[k]))
                self.target_profiles[b] = TargetProfile(base.name, kw)
                self.target_params[b] = self.target_profiles[b].params(rng)
            elif base.name == "random" or (base.name == "deck" and
                                           base.kwargs.get("base") == "random"):
                self.target_params[b] = base.params(rng)
        if self.randomize.get("dynamics", False):
            for b, rng in zip(envs, rngs, strict=True):
                self.drone_params[b], self.latency[b], self.wind_mean[b] = draw_dynamics(
                    self.sim_profile, True, rng)
        else:
            self.drone_params[envs], self.latency[envs], self.wind_mean[envs] = self._nominal
        if self._gusty:
            for b, rng in zip(envs, rngs, strict=True):
                self.gusts[b] = draw_gusts(self.sim_profile, rng)
        self.drone_params[envs, P_WIND:P_WIND + 3] = self.wind_mean[envs]
        self.t[envs] = 0.0
        self.steps[envs] = 0
        self.target_xy[envs] = self.target_params[envs][:, 4:6]
        reset_targets(self.target_params, self.target_xy, self.target_state, mask)
        for b in envs[self._is_scripted[envs]]:
            self._scripted[int(b)] = self.target_bases[b].trajectory(np.zeros(1))
            self.target_state[b] = self._scripted[int(b)][0]
        # start on the reference's first point, at rest in W, level, at hover thrust
        self.ref[envs] = self.task.reference_at(envs, np.zeros(envs.size))
        place_drones(self.target_state, self.ref, self.drone_params, self.g, self.drone, mask)
        self.action[envs] = self.hover_action
        self.cmd[envs] = (self.g, 0.0, 0.0, 0.0)
        self._truth(self.drone, self.target_state, self.g, self.rel, self.imu)
        self._draw_noise(noise_rng)
        self._sense(self.rel, self.imu, self._z, self._drop, self._sigma, self.latency,
              self.sim_profile.dropout, self._ring, self._ring_pos, self._imu_buf, self._imu_pos,
              self.est, self.imu_raw, self.imu_filt, mask, mask)
        self._score(self.rel, self.est, self.ref, self.imu_filt, self.drone, self.action,
              self.hover_action, self.cmd, self.g, self._w, mask, self.metrics, self.obs)
        if self.task.has_events:
            self.task.events(self, mask)

    # -- step ----------------------------------------------------------------------------------
    def step(self, action: np.ndarray, noise_rng: np.random.Generator,
             active: np.ndarray | None = None) -> None:
        """Advance every env (or the ``active`` ones) by one control period under normalised
        ``action`` (B, 4); inactive envs keep their state."""
        act = self._all if active is None else active
        self.action[:] = action
        actions_to_commands(self.action, self._lim, self.cmd)
        if self._gusty:  # the wind over this step: the gust field at the step's start
            gust_wind(self.gusts, self.wind_mean, self.t, self.drone_params, act)
        self._integrate(self.drone, self.cmd, self.drone_params, self.g, self.dt, self.n_substeps,
                         act)
        self._step_targets(self.target_params, self.t, self.steps, self.dt, self.target_xy,
                           self.target_state, act)
        if self._scripted:
            self._fill_scripted()
        self._truth(self.drone, self.target_state, self.g, self.rel, self.imu)
        self._draw_noise(noise_rng)
        self._sense(self.rel, self.imu, self._z, self._drop, self._sigma, self.latency,
              self.sim_profile.dropout, self._ring, self._ring_pos, self._imu_buf, self._imu_pos,
              self.est, self.imu_raw, self.imu_filt, act, self._mode_step)
        if not self.task.static_reference:
            self.task.reference_now(self.t, self.ref)
        self._score(self.rel, self.est, self.ref, self.imu_filt, self.drone, self.action,
              self.hover_action, self.cmd, self.g, self._w, act, self.metrics, self.obs)
        if self.task.has_events:
            self.task.events(self, act)

    def _draw_noise(self, rng: np.random.Generator) -> None:
        if self._noise_on:
            # float32 draws: twice as fast, and far finer than the noise levels they scale
            rng.standard_normal(out=self._z, dtype=np.float32)
        if self.sim_profile.dropout > 0:
            self._drop[:] = rng.random(self.num_envs)

    def _fill_scripted(self) -> None:
        for b, table in self._scripted.items():
            k = int(self.steps[b])
            if k >= len(table):  # tabulate the next chunk of control times
                times = self.dt * np.arange(k, k + 2048)
                table = np.concatenate([table[:k], self.target_profiles[b].trajectory(times)])
                self._scripted[b] = table
            self.target_state[b] = table[k]
