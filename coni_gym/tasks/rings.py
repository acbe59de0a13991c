"""RingCrossing: a figure-8 through four rings fixed to the four sides of the target (Fig. 11).

Rings (DESIGN.md geometry): 0.40 m inner diameter (twice the drone's width), rim tube radius
0.02 m, centres at ``(d, 0, h)``, ``(0, d, h)``, ``(0, -d, h)``, ``(-d, 0, h)`` in N (front,
left, right, back). The plan starts and ends at rest at ``(0, 0, h)`` above the target's centre
and visits front, left, centre, right, back, centre: two loops of opposite sense, crossing over
the centre. Each ring faces along the plan's direction where it passes, so passing means
crossing the ring's plane inside the rim in that direction. The drone is a sphere of radius
0.12 m, the rim a torus: touching it ends the episode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from coni_gym import geometry as geo
from coni_gym.spec import M_R_CRASH, M_R_TASK, M_REWARD, M_TERM, TERM_NONE, TERM_RING, check_number
from coni_gym.tasks.base import StepContext, parse_randomize
from coni_gym.tasks.fixed_plan import PLAN_PPOLY, FixedPlanTask
from coni_gym.trajectory import MinJerkTrajectory, durations_by_distance

RING_NAMES = ("front", "left", "right", "back")  # in the order the plan passes them
RIM_RADIUS = 0.5 * geo.RING_INNER_DIAMETER + geo.RING_TUBE_RADIUS  # radius of the tube's core
#: m, the smallest ring distance that keeps the start 0.5 m from every rim
MIN_RING_DISTANCE = 0.72
#: what touching a rim does: ends the episode as a crash (the task), or costs the crash
#: penalty once per contact and lets the episode go on (a training aid: the later rings of the
#: course are reached before the first is flown cleanly); neither can succeed after a contact
RIM_CONTACT_MODES = ("crash", "penalty")


def ring_plan(d: float = 1.0, h: float = 0.8, max_vel: float = 1.0, max_acc: float = 1.5,
              ) -> tuple[MinJerkTrajectory, np.ndarray, np.ndarray]:
    """The figure-8 plan, ring centres (4, 3) and ring normals (4, 3)."""
    c = np.array([0.0, 0.0, h])
    front, left, right, back = (np.array([d, 0, h]), np.array([0, d, h]),
                                np.array([0, -d, h]), np.array([-d, 0, h]))
    wps = np.array([c, front, left, c, right, back, c])
    traj = MinJerkTrajectory(wps, durations_by_distance(wps, 0.5)).scaled(max_vel, max_acc)
    centres = np.array([front, left, right, back])
    t_pass = traj.breaks[[1, 2, 4, 5]]
    vel = traj.sample(t_pass)["vel"]
    normals = vel / np.linalg.norm(vel, axis=1, keepdims=True)
    return traj, centres, normals


@njit(cache=True)
def ring_events(rel, centres, normals, prev_side, next_ring, passed, collided, touching,
                active):
    """Update passes (in order) and rim contacts of every active env from its position:
    ``touching`` whether it touches a rim now, ``collided`` whether it ever has."""
    for b in range(rel.shape[0]):
        if not active[b]:
            continue
        touching[b] = False
        for j in range(centres.shape[1]):
            dx = rel[b, 0] - centres[b, j, 0]
            dy = rel[b, 1] - centres[b, j, 1]
            dz = rel[b, 2] - centres[b, j, 2]
            s = dx * normals[b, j, 0] + dy * normals[b, j, 1] + dz * normals[b, j, 2]
            qx, qy, qz = dx - s * normals[b, j, 0], dy - s * normals[b, j, 1], dz - s * normals[b, j, 2]
            rho = math.sqrt(qx * qx + qy * qy + qz * qz)
            to_core = math.sqrt(s * s + (rho - RIM_RADIUS) ** 2)
            if to_core < geo.RING_TUBE_RADIUS + geo.DRONE_RADIUS:
                collided[b] = True
                touching[b] = True
            if prev_side[b, j] < 0.0 <= s and rho < RIM_RADIUS and j == next_ring[b]:
                passed[b] += 1
                next_ring[b] += 1
            prev_side[b, j] = s


@dataclass(frozen=True)
class RingsConfig:
    """``ring_distance``: ring centres from the target's centre (m); ``ring_height`` (m above
    the N origin); ``max_vel`` (m/s), ``max_acc`` (m/s^2): the plan's limits; ``pass_bonus``:
    reward per ring passed in order; ``rim_contact``: what touching a rim does
    (:data:`RIM_CONTACT_MODES`: ``"crash"``, the task's rule, or ``"penalty"`` for training)."""

    ring_distance: float = 1.0
    ring_height: float = 0.8
    max_vel: float = 1.0
    max_acc: float = 1.5
    pass_bonus: float = 5.0
    rim_contact: str = "crash"

    def validate(self) -> None:
        # the start, 0.8 m above the centre, must be 0.5 m from every rim
        check_number("RingCrossing", "ring_distance", self.ring_distance, MIN_RING_DISTANCE, 5.0)
        check_number("RingCrossing", "ring_height", self.ring_height, 0.4, 5.0)
        check_number("RingCrossing", "max_vel", self.max_vel, 0.05, 5.0)
        check_number("RingCrossing", "max_acc", self.max_acc, 0.05, 10.0)
        check_number("RingCrossing", "pass_bonus", self.pass_bonus, 0.0, 1e3)
        if self.rim_contact not in RIM_CONTACT_MODES:
            raise ValueError(f"RingCrossing: rim_contact must be one of {list(RIM_CONTACT_MODES)}, "
                             f"got {self.rim_contact!r}")


class RingTask(FixedPlanTask):
    """Fly the figure-8 through the four rings in order without touching a rim. With
    ``randomize={"r": [lo, hi]}`` each episode draws its own ring distance."""

    name = "rings"
    Config = RingsConfig
    extra_metrics = {"rings_passed": 0, "ring_collision": False}

    def __init__(self, num_envs: int, g: float, config: RingsConfig | None = None,
                 randomize: Any = None) -> None:
        self.config = cfg = config or RingsConfig()
        cfg.validate()
        self.r_range = parse_randomize(randomize).get("r")
        if self.r_range is not None and self.r_range[0] < MIN_RING_DISTANCE:
            raise ValueError(f"RingCrossing: randomize['r'] must lie in [{MIN_RING_DISTANCE}, 5] "
                             f"m, got {list(self.r_range)}")
        traj, centres, normals = self._plan(cfg.ring_distance)
        super().__init__(num_envs, g, PLAN_PPOLY, n_pieces=traj.coeffs.shape[0])
        for b in range(num_envs):
            self.set_plan(b, traj)
        self.centres = np.tile(centres, (num_envs, 1, 1))
        self.normals = np.tile(normals, (num_envs, 1, 1))
        self.prev_side = np.zeros((num_envs, 4))
        self.next_ring = np.zeros(num_envs, dtype=np.int64)
        self.passed = np.zeros(num_envs, dtype=np.int64)
        self.collided = np.zeros(num_envs, dtype=np.bool_)
        self.touching = np.zeros(num_envs, dtype=np.bool_)
        self.pass_bonus = cfg.pass_bonus
        self.rim_contact_ends = cfg.rim_contact == "crash"

    def _plan(self, d: float) -> tuple[MinJerkTrajectory, np.ndarray, np.ndarray]:
        return ring_plan(d, self.config.ring_height, self.config.max_vel, self.config.max_acc)

    def duration(self, env: int = 0) -> float:
        return float(self.breaks[env, -1])

    def max_duration(self) -> float:
        if self.r_range is None:
            return super().max_duration()
        return float(self._plan(self.r_range[1])[0].duration)

    def reset_envs(self, envs: np.ndarray, rngs: list[np.random.Generator]) -> None:
        if self.r_range is not None:
            for b, rng in zip(envs, rngs, strict=True):
                traj, self.centres[b], self.normals[b] = self._plan(rng.uniform(*self.r_range))
                self.set_plan(int(b), traj)
        self.next_ring[envs] = 0
        self.passed[envs] = 0
        self.collided[envs] = False
        self.touching[envs] = False
        p0 = self.reference_at(envs, np.zeros(len(envs)))[:, None, 0:3]
        self.prev_side[envs] = np.einsum("bjk,bjk->bj", p0 - self.centres[envs],
                                         self.normals[envs])

    def success(self, envs: np.ndarray, failed: np.ndarray, term: np.ndarray,
                ctx: StepContext) -> np.ndarray:
        """All four rings passed in order, no rim contact, not failed."""
        return ~failed & (self.passed[envs] == len(RING_NAMES)) & ~self.collided[envs]

    def events(self, ctx: StepContext, active: np.ndarray) -> None:
        """Rings passed in order earn ``pass_bonus``; touching a rim ends the episode (crash),
        or with ``rim_contact="penalty"`` costs the crash penalty at each new contact."""
        before, was_touching = self.passed.copy(), self.touching.copy()
        ring_events(ctx.rel, self.centres, self.normals, self.prev_side, self.next_ring,
                    self.passed, self.collided, self.touching, active)
        gained = (self.passed - before) * active
        if self.rim_contact_ends:
            hit = active & self.collided & (ctx.metrics[:, M_TERM] == TERM_NONE)
        else:
            hit = active & self.touching & ~was_touching
        if gained.any() or hit.any():
            m = ctx.metrics
            crash = ctx.reward_weights.crash
            m[:, M_R_TASK] += self.pass_bonus * gained
            if self.rim_contact_ends:
                m[hit, M_TERM] = TERM_RING
            m[hit, M_R_CRASH] = -crash
            m[:, M_REWARD] += self.pass_bonus * gained - crash * hit

    def episode_metrics(self, envs: np.ndarray, ctx: StepContext) -> dict[str, np.ndarray]:
        return {"rings_passed": self.passed[envs].copy(),
                "ring_collision": self.collided[envs].copy()}

    def step_info(self, envs: np.ndarray) -> dict[str, np.ndarray]:
        return {"rings_passed": self.passed[envs].copy(),
                "ring_collision": self.collided[envs].copy()}
