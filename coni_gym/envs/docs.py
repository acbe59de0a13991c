"""Shared parts of the env manuals (the class docstrings), written once."""

from coni_gym.spec import OBSERVATION


def observation_table(ref_meaning: str) -> str:
    """The observation table (rst) from :data:`coni_gym.spec.OBSERVATION`."""
    rows = ["    ====== ============ ====== ===========================================================",
            "    index  field        unit   meaning",
            "    ====== ============ ====== ==========================================================="]
    for f in OBSERVATION:
        desc = f.description + (f" ({ref_meaning})" if f.name == "ref_pos" else "")
        rows.append(f"    {f'{f.start}:{f.stop}':<6} {f.name:<12} {f.unit:<6} {desc}")
    rows.append(rows[0])
    return "\n".join(rows)


ACTION = """    Action: ``Box(-1, 1, (4,), float32)``, ``[T, wx, wy, wz]`` normalised:

    ====== ======================= ========= =======================
    index  command                 unit      mapping
    ====== ======================= ========= =======================
    0      collective thrust T     m/s^2     ``2 + (a0 + 1) / 2 * 18``
    1:4    body rates wx, wy, wz   rad/s     ``3.14 * a_i``
    ====== ======================= ========= =======================

    Finite values outside [-1, 1] are clipped (the reward reads the clipped action); NaN/inf or
    a wrong shape raise ``ValueError``. Hover (T = g) is ``a0 = -0.132``."""

REWARD = """    Reward per step (each term in ``info["reward_<term>"]``, weights via ``reward_weights``)::

        alive     = 1                                  while flying
        tracking  = exp(-e_true / {scale})                 in (0, 1]
        velocity  = -0.1 * min(|v - v_ref|, 5) / 5     in [-0.1, 0]
        effort    = -0.1 * |a - a_hover|^2 / 16        in [-0.1, 0]
        crash     = -10                                once, on a failure termination
        task      = {task}

    Every step of flight earns at least 0.8, so ending an episode early never pays."""

INFO = """    ``info`` (every step): ``t`` (s), ``tracking_error`` (the paper's e_i from the estimate, m),
    ``tracking_error_true`` (m), ``rel_state`` and ``rel_state_est`` (``[p, v, q_NB]``),
    ``imu`` and ``imu_raw`` (dicts of ``acc``, ``gyro``: filtered and latest sample), ``ref``,
    ``command``, ``reward_*``, ``termination_reason`` (``""`` while flying), ``is_success`` (the
    episode so far; final at its end), the privileged world-frame truth of both bodies under
    ``world``{extra}; at the end of every episode, however it ends, ``episode_metrics``:
    ``steps``, ``duration_s``, ``mean_tracking_error``, ``mean_tracking_error_true``,
    ``control_effort``, ``return``, ``terminated``, ``truncated``, ``failed``, ``success``,
    ``termination_reason``{metrics}. Its arrays are this step's snapshot: keep them as long as
    you like, later steps never change them."""

COMMON_ARGS = """    Common arguments: ``target`` (profile name: circle, s-shape, random, deck, stationary,
    scripted; or an object) and ``target_kwargs`` (``v`` m/s, ``omega`` rad/s, ...; default
    circle with v = 1, omega = 0.5); ``noise`` (``"paper"``, ``"none"`` or a dict of sigmas);
    ``sim_profile`` (``"ideal"``, ``"realistic"``, a YAML path or a dict); ``randomize``
    (False, True for the dynamics, or a dict of ``dynamics``, ``r``, ``v``, ``omega`` ranges);
    ``max_episode_steps`` (the task's own length by default); ``render_mode`` (``"rgb_array"``,
    ``"rerun"`` with ``rerun_path``); ``g`` (9.81); ``n_substeps`` (2); ``reward_weights``;
    ``action_limits`` (a dict of ``t_min``, ``t_max``, ``w_max``: the action map, the paper's
    2-20 m/s^2 and 3.14 rad/s by default); ``contact`` (the contact model's parameters);
    ``info_format`` (``"nested"``, or ``"flat"``: the same info under flat keys, numbers only,
    for torchrl's batched ``GymEnv(id, num_envs=n, info_format="flat")``)."""

TERMINATION = """    Termination: skids on the ground, contact with the target's body, leaving the 10 m bubble
    around the target, a non-finite state{extra}. Truncation at ``max_episode_steps``: {length}.
    Failure (the paper's): an early termination{fail_extra} or a mean e_i above 0.30 m."""
