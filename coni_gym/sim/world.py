"""``num_envs`` worlds stepped together: the drone and the target in W, their parameters and wind.

Physics only (no sensors, no task, no reward): the episode runner in :mod:`coni_gym.envs.runner`
composes this with the sensors and the task. Every array has the env axis first; the layouts of
the drone and target rows are :data:`coni_gym.spec.DRONE_STATE` and :data:`coni_gym.spec.TARGET_STATE`.

One control step: the wind of the step (mean plus the gust field at the step's start) -> the
drones integrated over ``n_substeps`` RK4 sub-steps under the held command, with the contact
forces of the skids on the pad or the ground and of the collision sphere on the target's sides
(:mod:`coni_gym.sim.contact`) -> the targets advanced exactly -> the true relative state and
the exact target IMU derived from both.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numba import njit, prange

from coni_gym._jit import batched, quat_rot
from coni_gym.sensors import relative_truth, relative_truth_row
from coni_gym.sim.contact import ContactConfig, make_contact
from coni_gym.sim.profiles import N_GUST_MODES, SimProfile, draw_dynamics, draw_gusts
from coni_gym.sim.quadrotor import (
    DRONE_PARAM_DIM,
    DRONE_STATE_DIM,
    P_THRUST_GAIN,
    P_WIND,
    integrate_drone,
    integrate_drones,
)
from coni_gym.spec import (
    DRONE_POS,
    DRONE_QUAT,
    DRONE_RATE,
    DRONE_THRUST,
    DRONE_VEL,
    REL_DIM,
    TGT_POS,
    TGT_QUAT,
)
from coni_gym.targets import (
    KIND_SCRIPTED,
    N_PARAMS,
    TARGET_STATE_DIM,
    ScriptedTarget,
    TargetProfile,
    advance_target,
    draw_vehicle_errors,
    step_targets,
    target_state,
)


@batched
def advance_worlds(drone, cmd, dprm, g, dt, n_sub, tgt, cp, tprm, t, steps, xy, rel, imu,
                   active):
    """One control period of every active env in one pass over its row: the drone
    (:func:`~coni_gym.sim.quadrotor.integrate_drone`, against the target's state at the step's
    start), the target (:func:`~coni_gym.targets.advance_target`), the time and step count,
    and the relative truth (:func:`~coni_gym.sensors.relative_truth_row`). The same row
    functions as the separate kernels, so the same numbers to rounding (the compiler may order
    a sum differently in the fused loop; ``tests/test_vector.py`` compares them); analytic
    targets only (a scripted one is filled from its table between the target and the truth).
    The single env and every batch size run this kernel, so their rows agree exactly."""
    for b in prange(drone.shape[0]):
        if active[b]:
            integrate_drone(drone[b], cmd[b], dprm[b], g, dt, n_sub, tgt[b], cp)
            t[b] = advance_target(tprm[b], t[b], dt, xy[b], tgt[b])
            steps[b] += 1
            relative_truth_row(drone[b], tgt[b], g, rel[b], imu[b])


@njit(cache=True)
def reset_targets(prm, xy, out, active):
    """Exact target states at t = 0 for the active envs (planar positions already set)."""
    for b in range(prm.shape[0]):
        if active[b] and int(prm[b, 0]) != KIND_SCRIPTED:
            target_state(prm[b], 0.0, xy[b], out[b])


@njit(cache=True)
def place_drones(tgt, rel_pos, dprm, g, drone, active):
    """Drones at ``rel_pos`` (in N), at rest in W, level with the target's heading, their
    thrust at the steady state of the hover command ``g`` (thrust coefficient included)."""
    for b in range(tgt.shape[0]):
        if not active[b]:
            continue
        t = tgt[b]
        q = TGT_QUAT
        nw, nx, ny, nz = t[q], t[q + 1], t[q + 2], t[q + 3]
        px, py, pz = rel_pos[b, 0], rel_pos[b, 1], rel_pos[b, 2]
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = quat_rot(nw, nx, ny, nz)  # R_WN
        p = TGT_POS
        drone[b, DRONE_POS] = t[p] + r00 * px + r01 * py + r02 * pz
        drone[b, DRONE_POS + 1] = t[p + 1] + r10 * px + r11 * py + r12 * pz
        drone[b, DRONE_POS + 2] = t[p + 2] + r20 * px + r21 * py + r22 * pz
        yaw = math.atan2(2 * (nw * nz + nx * ny), 1 - 2 * (ny * ny + nz * nz))
        drone[b, DRONE_VEL:DRONE_VEL + 3] = 0.0
        drone[b, DRONE_QUAT] = math.cos(0.5 * yaw)
        drone[b, DRONE_QUAT + 1:DRONE_QUAT + 3] = 0.0
        drone[b, DRONE_QUAT + 3] = math.sin(0.5 * yaw)
        drone[b, DRONE_RATE:DRONE_RATE + 3] = 0.0
        drone[b, DRONE_THRUST] = g * dprm[b, P_THRUST_GAIN]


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


class World:
    """The truth of ``num_envs`` worlds (see the module docstring).

    Args:
        num_envs: number of worlds.
        targets: one target profile per env (objects from :func:`coni_gym.targets.make_target`).
        sim_profile: the drone-side physics (lags, drag, wind, latency of the sensors).
        g: gravity (m/s^2). dt: control period (s). n_substeps: RK4 sub-steps a control period.
        contact: the contact model (:class:`coni_gym.sim.contact.ContactConfig`; shipped
            values by default).
    """

    def __init__(self, num_envs: int, targets: list[TargetProfile], sim_profile: SimProfile,
                 g: float, dt: float, n_substeps: int, contact: ContactConfig | None = None,
                 ) -> None:
        B = self.num_envs = num_envs
        self.g, self.dt, self.n_substeps = g, dt, n_substeps
        self.sim_profile = sim_profile
        self.contact = make_contact(contact)
        self._contact = self.contact.as_array()
        self.target_bases = list(targets)
        self.target_profiles: list[TargetProfile] = list(targets)  # this episode's (drawn)
        self.t = np.zeros(B)
        self.steps = np.zeros(B, dtype=np.int64)
        self.drone = np.zeros((B, DRONE_STATE_DIM))
        self.drone_params = np.zeros((B, DRONE_PARAM_DIM))
        self.latency = np.zeros((B, 2), dtype=np.int64)  # control steps: estimate, IMU
        self.wind_mean = np.zeros((B, 3))
        self.gusts = np.zeros((B, 3, N_GUST_MODES, 3))
        self.target_params = np.zeros((B, N_PARAMS))
        self.target_xy = np.zeros((B, 2))
        self.target_state = np.zeros((B, TARGET_STATE_DIM))
        self.rel = np.zeros((B, REL_DIM))  # true relative state [p, v, q_NB]
        self.imu_exact = np.zeros((B, 6))  # exact specific force and gyro of the target
        self._base_target_params = np.stack([tb.params(np.random.default_rng(0))
                                             for tb in self.target_bases])
        self._is_scripted = np.array([isinstance(tb, ScriptedTarget) for tb in self.target_bases])
        self._scripted: dict[int, np.ndarray] = {}
        self._nominal = draw_dynamics(sim_profile, False, np.random.default_rng(0))
        self.nominal_latency = self._nominal[1].copy()  # control steps: estimate, IMU
        self._gusty = sim_profile.gust_sigma > 0
        #: None, or ``f(drone, envs)``: changes the starting drone states ``drone[envs]`` in
        #: place after they are placed (training's exploring starts, coni_gym.rl.sb3); every
        #: relative quantity is computed from the changed state
        self.start_perturbation: Callable[[np.ndarray, np.ndarray], None] | None = None
        # serial kernels, or their parallel builds for large batches (same results)
        self._integrate = integrate_drones.pick(B)
        self._step_targets = step_targets.pick(B)
        self._truth = relative_truth.pick(B)
        self._advance = advance_worlds.pick(B)

    # -- reset ---------------------------------------------------------------------------------
    def reset(self, envs: np.ndarray, mask: np.ndarray, rngs: list[np.random.Generator],
              start_rel_pos: np.ndarray, target_overrides: dict[str, tuple[float, float]],
              randomize_dynamics: bool) -> None:
        """New episodes in ``envs`` (``mask`` the same as booleans): targets at t = 0 (``v`` and
        ``omega`` drawn from ``target_overrides`` ranges), dynamics nominal or drawn, drones at
        ``start_rel_pos (len(envs), 3)`` in N, at rest in W."""
        self.target_params[envs] = self._base_target_params[envs]
        for b, rng in zip(envs, rngs, strict=True):
            base = self.target_bases[b]
            if target_overrides:
                kw = dict(base.kwargs)
                for k, lo_hi in target_overrides.items():
                    kw[k] = float(rng.uniform(*lo_hi))
                self.target_profiles[b] = TargetProfile(base.name, kw)
                self.target_params[b] = self.target_profiles[b].params(rng)
            elif base.name == "random" or (base.name == "deck" and
                                           base.kwargs.get("base") == "random"):
                self.target_params[b] = base.params(rng)
        if self.sim_profile.has_vehicle_errors:  # this episode's vehicle tracking errors
            for b, rng in zip(envs, rngs, strict=True):
                self.target_params[b] = draw_vehicle_errors(self.target_params[b],
                                                            self.sim_profile.vehicle, rng)
        if randomize_dynamics:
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
        start = np.zeros((self.num_envs, 3))
        start[envs] = start_rel_pos
        place_drones(self.target_state, start, self.drone_params, self.g, self.drone, mask)
        if self.start_perturbation is not None:
            self.start_perturbation(self.drone, envs)
        if envs.size == self.num_envs:
            self._truth(self.drone, self.target_state, self.g, self.rel, self.imu_exact)
        else:  # the few envs that start (the same kernel, on their rows only)
            rel, imu = np.empty((envs.size, REL_DIM)), np.empty((envs.size, 6))
            relative_truth(self.drone[envs], self.target_state[envs], self.g, rel, imu)
            self.rel[envs], self.imu_exact[envs] = rel, imu

    # -- step ----------------------------------------------------------------------------------
    def step(self, cmd: np.ndarray, active: np.ndarray) -> None:
        """Advance the ``active`` worlds by one control period under the commands ``cmd``."""
        if self._gusty:  # the wind over this step: the gust field at the step's start
            gust_wind(self.gusts, self.wind_mean, self.t, self.drone_params, active)
        if not self._scripted:  # one pass over each row
            self._advance(self.drone, cmd, self.drone_params, self.g, self.dt, self.n_substeps,
                          self.target_state, self._contact, self.target_params, self.t,
                          self.steps, self.target_xy, self.rel, self.imu_exact, active)
            return
        self._integrate(self.drone, cmd, self.drone_params, self.g, self.dt, self.n_substeps,
                        active, self.target_state, self._contact)
        self._step_targets(self.target_params, self.t, self.steps, self.dt, self.target_xy,
                           self.target_state, active)
        self._fill_scripted(active)
        self._truth(self.drone, self.target_state, self.g, self.rel, self.imu_exact)

    def _fill_scripted(self, active: np.ndarray) -> None:
        for b, table in self._scripted.items():
            if not active[b]:
                continue
            k = int(self.steps[b])
            if k >= len(table):  # tabulate the next chunk of control times
                times = self.dt * np.arange(k, k + 2048)
                table = np.concatenate([table[:k], self.target_profiles[b].trajectory(times)])
                self._scripted[b] = table
            self.target_state[b] = table[k]

    def world_info(self, b: int) -> dict[str, Any]:
        """The privileged world-frame truth of env ``b`` (``info["world"]``)."""
        d, ts = self.drone[b].copy(), self.target_state[b].copy()
        return {
            "drone": {"pos": d[0:3], "vel": d[3:6], "quat": d[6:10], "body_rate": d[10:13],
                      "thrust": float(d[13])},
            "target": {"pos": ts[0:3], "vel": ts[3:6], "acc": ts[6:9], "quat": ts[9:13],
                       "omega": ts[13:16], "beta": ts[16:19]},
        }
