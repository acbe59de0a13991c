"""HoverPoint-v0: the paper's fixed-point (leader-follower) scheme."""

from __future__ import annotations

from typing import Any

from coni_gym.envs.base import ConiEnv
from coni_gym.envs.core import parse_randomize
from coni_gym.tasks.hover import HoverTask


class HoverPointEnv(ConiEnv):
    """Hold the point ``(-r, 0, z)`` in the frame N of a moving target.

    The target drives a ``circle`` (v = 1 m/s, omega = 0.5 rad/s) unless ``target`` and
    ``target_kwargs`` say otherwise; the drone starts on the point, at rest in W, level.

    Observation (``Box(-inf, inf, (26,), float32)``, only onboard quantities, all in N):

    ====== ============ ===============================================================
    index  field        meaning
    ====== ============ ===============================================================
    0:3    rel_pos      estimated relative position p (m)
    3:6    rel_vel      estimated relative velocity v = dp/dt (m/s)
    6:10   rel_quat     estimated attitude q_NB [w, x, y, z]
    10:13  imu_acc      target accelerometer, specific force, moving average (m/s^2)
    13:16  imu_gyro     target gyro Omega_N, moving average (rad/s)
    16:19  ref_pos      reference position now (m): (-r, 0, z)
    19:22  ref_vel      reference velocity now (m/s): 0
    22:26  ref_quat     reference attitude now: identity
    ====== ============ ===============================================================

    Action (``Box(-1, 1, (4,))``): ``[T, wx, wy, wz]`` normalised; ``T = 2 + (a0 + 1) / 2 * 18``
    m/s^2 and ``w_i = 3.14 a_i`` rad/s. Values outside [-1, 1] are clipped; NaN/inf or a wrong
    shape raise ``ValueError``.

    Reward per step: ``1 - e_true - 0.05 |v - v_ref| - 0.01 |a - a_hover|^2``, and ``-10`` on a
    crash (terms in ``info["reward_*"]``; weights via ``reward_weights``).

    Termination: ground contact (skids), contact with the target body, leaving the 10 m bubble
    around the target, non-finite state. Truncation at ``max_episode_steps`` (1500 = 15 s).

    ``info``: ``t``, ``tracking_error`` (the paper's e_i from the estimate),
    ``tracking_error_true``, ``rel_state``, ``rel_state_est``, ``imu`` and ``imu_raw`` (dicts of
    ``acc``, ``gyro``), ``ref``, ``command``, ``reward_*``, and the privileged world-frame truth
    of both bodies under ``world``; at the episode's end ``episode_metrics`` and ``is_success``.
    """

    def __init__(self, r: float = 1.0, z: float = 2.0, target: Any = "circle",
                 target_kwargs: dict[str, Any] | None = None, noise: Any = "paper",
                 sim_profile: Any = "ideal", randomize: bool | dict[str, Any] | None = None,
                 max_episode_steps: int | None = None, render_mode: str | None = None,
                 **kwargs: Any) -> None:
        task = self.build_task(1, kwargs.get("g", 9.81), randomize, r=r, z=z)
        super().__init__(task, target=target, target_kwargs=target_kwargs, noise=noise,
                         sim_profile=sim_profile, randomize=randomize,
                         max_episode_steps=max_episode_steps, render_mode=render_mode, **kwargs)

    @staticmethod
    def build_task(num_envs: int, g: float, randomize: Any = None, r: float = 1.0,
                   z: float = 2.0) -> HoverTask:
        """The task for ``num_envs`` envs (the vector env builds it the same way)."""
        return HoverTask(num_envs, g, r=r, z=z, r_range=parse_randomize(randomize).get("r"))
