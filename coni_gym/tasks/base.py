"""Common task interface: a pre-computed reference in N, read by every agent through a window."""

from __future__ import annotations

import numpy as np

REF_DIM = 10  # p(3), v(3), q_NB(4)


class Task:
    """A reference for ``num_envs`` environments (per-env parameters as arrays).

    Subclasses define :meth:`reference` (the state reference at given times) and
    :meth:`input_reference`; everything else follows from those two.
    """

    name: str = "task"
    #: True when the reference does not change with time (the core then skips re-evaluating it)
    static_reference: bool = False
    #: True when the task adds its own events (rings passed, ...) after each step
    has_events: bool = False

    def __init__(self, num_envs: int, g: float) -> None:
        self.num_envs = num_envs
        self.g = g

    def reference(self, t: np.ndarray, env: int | np.ndarray = 0) -> np.ndarray:
        """State reference ``(len(t), 10)`` for one env at times ``t``."""
        raise NotImplementedError

    def input_reference(self, t: np.ndarray, env: int = 0) -> np.ndarray:
        """Input reference ``(len(t), 4)``: the paper's hover input ``[g, 0, 0, 0]``."""
        u = np.zeros((np.size(t), 4))
        u[:, 0] = self.g
        return u

    def reference_now(self, t: np.ndarray, out: np.ndarray) -> None:
        """Write the current reference of every env, ``out (num_envs, 10)``, at times ``t``."""
        for b in range(self.num_envs):
            out[b] = self.reference(np.array([t[b]]), b)[0]

    def success(self, envs: np.ndarray, failed: np.ndarray, term: np.ndarray,
                core) -> np.ndarray:  # noqa: ANN001 - SimCore
        """Episode success of ``envs`` ending now: not failed, by default."""
        return ~failed

    def events(self, core, active: np.ndarray) -> None:  # noqa: ANN001 - SimCore
        """Task events after a step (may set terminations and reward terms); none here."""

    def ref_window(self, t: float, n: int = 20, dt: float = 0.1, env: int = 0,
                   ) -> tuple[np.ndarray, np.ndarray]:
        """The reference every agent reads: ``x_ref (n+1, 10)`` at ``t + k dt`` exactly
        (k = 0..n) and ``u_ref (n, 4)`` at ``t + k dt`` (k = 0..n-1)."""
        if n < 1 or dt <= 0:
            raise ValueError(f"ref_window needs n >= 1 and dt > 0, got n={n}, dt={dt}")
        times = t + dt * np.arange(n + 1)
        return self.reference(times, env), self.input_reference(times[:-1], env)

    def initial_rel_pos(self, env: int = 0) -> np.ndarray:
        """Where the drone starts: the reference's first point."""
        return self.reference(np.zeros(1), env)[0, 0:3]

    def reset_env(self, env: int, rng: np.random.Generator) -> None:
        """Per-episode draws (e.g. randomised range); nothing by default."""

    #: True when reset_env does something (draws or counters); False skips the per-env loop
    resets_per_env: bool = False

    def reset_envs(self, envs: np.ndarray, rngs: list[np.random.Generator]) -> None:
        """:meth:`reset_env` for several envs."""
        if self.resets_per_env:
            for b, rng in zip(envs, rngs, strict=True):
                self.reset_env(int(b), rng)

    def reference_at(self, envs: np.ndarray, t: np.ndarray) -> np.ndarray:
        """References ``(len(envs), 10)`` of the given envs at their times ``t``."""
        return np.stack([self.reference(np.array([ti]), int(b))[0]
                         for b, ti in zip(envs, t, strict=True)])

    def duration(self, env: int = 0) -> float | None:
        """Length of the reference (s), or None when it holds forever."""
        return None
