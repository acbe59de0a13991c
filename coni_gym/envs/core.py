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
from numba import njit

from coni_gym import geometry as geo
from coni_gym.dynamics import quat_rotate
from coni_gym.sensors import MEAS_DIM, N_NOISE, RING_LEN, make_noise, relative_truth, sense
from coni_gym.sim.profiles import draw_dynamics, make_sim_profile
from coni_gym.sim.quadrotor import (
    DRONE_PARAM_DIM,
    DRONE_STATE_DIM,
    P_WIND,
    hover_state,
    integrate_drones,
)
from coni_gym.targets import (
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


@njit(cache=True)
def score(rel, est, ref, imu_filt, drone, action, hover_action, cmd, g, w, active, metrics, obs):
    """Tracking errors, reward terms, termination and observation of every active env."""
    for b in range(rel.shape[0]):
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
        self.target = make_target(target, **self.target_kwargs)
        self.noise = make_noise(noise)
        self.sim_profile = make_sim_profile(sim_profile)
        self.randomize = parse_randomize(randomize)
        for k in ("v", "omega"):
            if k in self.randomize and k not in self.target.kwargs:
                raise ValueError(f"randomize[{k!r}] needs a target profile that takes {k!r}; "
                                 f"{self.target.name!r} takes {list(self.target.kwargs)}")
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
        self.gust = np.zeros((B, 3))
        self.target_params = np.zeros((B, 32))
        self.target_xy = np.zeros((B, 2))
        self.target_state = np.zeros((B, TARGET_STATE_DIM))
        self.target_profiles: list[TargetProfile] = [self.target] * B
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
        self._z = np.zeros((B, N_NOISE))
        self._drop = np.ones(B)
        self._all = np.ones(B, dtype=np.bool_)
        self._mode_step = np.zeros(B, dtype=np.bool_)
        self._noise_on = not self.noise.is_zero
        self._gust_decay = math.exp(-self.dt / self.sim_profile.gust_tau)
        self._gust_gain = self.sim_profile.gust_sigma * math.sqrt(1.0 - self._gust_decay ** 2)

    # -- reset ---------------------------------------------------------------------------------
    def reset_envs(self, envs: np.ndarray, rngs: list[np.random.Generator],
                   noise_rng: np.random.Generator) -> None:
        """Start new episodes in ``envs`` (indices) with per-env generators ``rngs``."""
        envs = np.asarray(envs, dtype=np.int64)
        mask = np.zeros(self.num_envs, dtype=np.bool_)
        mask[envs] = True
        for b, rng in zip(envs, rngs, strict=True):
            self.task.reset_env(int(b), rng)
            profile = self.target
            if "v" in self.randomize or "omega" in self.randomize:
                kw = dict(self.target.kwargs)
                for k in ("v", "omega"):
                    if k in self.randomize:
                        kw[k] = float(rng.uniform(*self.randomize[k]))
                profile = TargetProfile(self.target.name, kw)
            self.target_profiles[b] = profile
            self.target_params[b] = profile.params(rng)
            prm, lat, wind = draw_dynamics(self.sim_profile, self.randomize.get("dynamics", False),
                                           rng)
            self.drone_params[b], self.latency[b], self.wind_mean[b] = prm, lat, wind
            self.gust[b] = 0.0
            self.drone_params[b, P_WIND:P_WIND + 3] = wind
            self.t[b] = 0.0
            self.steps[b] = 0
            self.target_xy[b] = 0.0
            if isinstance(profile, ScriptedTarget):
                self._scripted[int(b)] = profile.trajectory(np.zeros(1))
                self.target_state[b] = self._scripted[int(b)][0]
            else:
                self._scripted.pop(int(b), None)
                target_state(self.target_params[b], 0.0, self.target_xy[b], self.target_state[b])
            # start on the reference's first point, at rest in W, level, at hover thrust
            ts = self.target_state[b]
            p0 = self.task.initial_rel_pos(int(b))
            yaw = math.atan2(2 * (ts[9] * ts[12] + ts[10] * ts[11]),
                             1 - 2 * (ts[11] ** 2 + ts[12] ** 2))
            self.drone[b] = hover_state(ts[0:3] + quat_rotate(ts[9:13], p0), self.g)[0]
            self.drone[b, 6], self.drone[b, 9] = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
            self.drone[b, 13] = self.g * self.drone_params[b, 2]
            self.ref[b] = self.task.reference(np.zeros(1), int(b))[0]
        self.action[envs] = self.hover_action
        self.cmd[envs] = np.array([self.g, 0.0, 0.0, 0.0])
        relative_truth(self.drone, self.target_state, self.g, self.rel, self.imu)
        self._draw_noise(noise_rng)
        sense(self.rel, self.imu, self._z, self._drop, self._sigma, self.latency,
              self.sim_profile.dropout, self._ring, self._ring_pos, self._imu_buf, self._imu_pos,
              self.est, self.imu_raw, self.imu_filt, mask, mask)
        score(self.rel, self.est, self.ref, self.imu_filt, self.drone, self.action,
              self.hover_action, self.cmd, self.g, self._w, mask, self.metrics, self.obs)
        if self.task.has_events:
            self.task.events(self, mask)

    # -- step ----------------------------------------------------------------------------------
    def step(self, action: np.ndarray, noise_rng: np.random.Generator) -> None:
        """Advance every env by one control period under normalised ``action`` (B, 4)."""
        self.action[:] = action
        actions_to_commands(self.action, self._lim, self.cmd)
        if self._gust_gain > 0.0:
            self.gust *= self._gust_decay
            self.gust += self._gust_gain * noise_rng.standard_normal((self.num_envs, 3))
            self.drone_params[:, P_WIND:P_WIND + 3] = self.wind_mean + self.gust
        integrate_drones(self.drone, self.cmd, self.drone_params, self.g, self.dt, self.n_substeps)
        step_targets(self.target_params, self.t, self.dt, self.target_xy, self.target_state,
                     self._all)
        self.steps += 1
        if self._scripted:
            self._fill_scripted()
        relative_truth(self.drone, self.target_state, self.g, self.rel, self.imu)
        self._draw_noise(noise_rng)
        sense(self.rel, self.imu, self._z, self._drop, self._sigma, self.latency,
              self.sim_profile.dropout, self._ring, self._ring_pos, self._imu_buf, self._imu_pos,
              self.est, self.imu_raw, self.imu_filt, self._all, self._mode_step)
        if not self.task.static_reference:
            self.task.reference_now(self.t, self.ref)
        score(self.rel, self.est, self.ref, self.imu_filt, self.drone, self.action,
              self.hover_action, self.cmd, self.g, self._w, self._all, self.metrics,
              self.obs)
        if self.task.has_events:
            self.task.events(self, self._all)

    def _draw_noise(self, rng: np.random.Generator) -> None:
        if self._noise_on:
            self._z[:] = rng.standard_normal((self.num_envs, N_NOISE))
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
