"""HoverPoint: the paper's fixed-point scheme, ``p_ref = (-r, 0, z)``, zero velocity, level."""

from __future__ import annotations

import numpy as np

from coni_gym.tasks.base import REF_DIM, Task


class HoverTask(Task):
    """Hold the point ``(-r, 0, z)`` of the target frame with zero relative velocity and the
    identity relative attitude; input reference ``[g, 0, 0, 0]`` (the paper's)."""

    name = "hover"
    static_reference = True

    def __init__(self, num_envs: int, g: float, r: float = 1.0, z: float = 2.0,
                 r_range: tuple[float, float] | None = None) -> None:
        super().__init__(num_envs, g)
        for name, val in (("r", r), ("z", z)):
            if not np.isfinite(val):
                raise ValueError(f"HoverPoint: {name!r} must be finite, got {val!r}")
        if r < 0:
            raise ValueError(f"HoverPoint: 'r' must be >= 0 (the point is (-r, 0, z)), got {r}")
        if z <= 0:
            raise ValueError(f"HoverPoint: 'z' must be > 0 (height above the target), got {z}")
        self.r = np.full(num_envs, float(r))
        self.z = np.full(num_envs, float(z))
        self.r_range = r_range
        self.resets_per_env = r_range is not None

    def reset_env(self, env: int, rng: np.random.Generator) -> None:
        if self.r_range is not None:
            self.r[env] = rng.uniform(*self.r_range)

    def reference_at(self, envs: np.ndarray, t: np.ndarray) -> np.ndarray:
        x = np.zeros((len(envs), REF_DIM))
        x[:, 0], x[:, 2], x[:, 6] = -self.r[envs], self.z[envs], 1.0
        return x

    def reference(self, t: np.ndarray, env: int | np.ndarray = 0) -> np.ndarray:
        x = np.zeros((np.size(t), REF_DIM))
        x[:, 0] = -self.r[env]
        x[:, 2] = self.z[env]
        x[:, 6] = 1.0
        return x
