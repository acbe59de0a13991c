"""Landing-v0: the paper's fixed-plan scheme, landing on the moving target."""

from __future__ import annotations

from coni_gym.envs import docs
from coni_gym.envs.base import ConiEnv
from coni_gym.tasks.landing import LandingTask


class LandingEnv(ConiEnv):
    task_cls = LandingTask


LandingEnv.__doc__ = f"""Land on the pad on top of the moving target along one pre-computed plan,
    and stay landed.

    The paper's fixed-plan scheme (section IV-C): one minimum-jerk plan in N from ``(-r, 0,
    z0)`` (r = 4 m, z0 = 2 m; r in [3, 5] is the paper's study) that passes over the pad at
    0.5 m, descends vertically and ends 2 cm into the pad moving down at ``touchdown_speed``
    (0.2 m/s), so touchdown happens at a definite time; then the reference holds that point at
    zero relative velocity. Never re-planned. The truth simulator has contact: the skids rest
    on the moving, pitching pad (a penalty spring-damper with friction, ``contact``); a drone
    resting on it with little thrust turns with the deck (its rate loop has no authority at
    idle thrust; ``configs/sim/contact.yaml``).

    Observation: ``Box(26,)`` float32, only onboard quantities, all in N:

{docs.observation_table("on the plan, now")}

{docs.ACTION}

{docs.REWARD.format(scale=0.5, task="+10 at the end of a landing that stayed landed")}

    Termination: skids on the ground, contact with the target's body (a skid on the top face
    off the pad, or the collision sphere on its sides), an impact on the pad faster than
    ``crash_speed`` (1.5 m/s), leaving the 10 m bubble, a non-finite state; and the end of the
    settle window (``settle_s``, 1 s after touchdown, the agent still in control; idling is
    action ``[-1, 0, 0, 0]``): ``termination_reason`` ``"landed"`` when the drone then rests on
    the pad (relative speed below ``rest_speed``, 0.1 m/s, skids on it), ``"unsettled"``
    otherwise. Truncation at ``max_episode_steps``: the plan + the settle window + 2 s
    (12.5 s for r = 4). Failure (the paper's): any termination but ``"landed"``, or a mean
    e_i above 0.30 m.
    Success (``is_success``): a soft touchdown (relative vertical speed <= 0.5 m/s, lateral
    <= 0.3 m/s), level (tilt <= 15 deg), centred (every skid corner within the pad's 0.40 m x
    0.40 m), resting on the pad at the end of the settle window, not failed.

{docs.INFO.format(extra=", ``touchdown`` (the skids have touched the pad: the landing gear's "
                        "contact switch)",
                  metrics=(", ``touchdown``, ``touchdown_speed`` and ``touchdown_lateral_speed``"
                           " (m/s, the impact's), ``touchdown_offset`` (m from the pad's "
                           "centre), ``touchdown_tilt_deg``, ``touchdown_t`` (s; these None "
                           "without a touchdown), ``time_on_pad_s``, ``settled``"))}

    Arguments: ``r`` (4.0 m), ``z0`` (2.0 m), ``max_vel`` (1.0 m/s) and ``max_acc`` (1.0 m/s^2)
    of the plan, ``touchdown_speed`` (0.2 m/s), ``settle_s`` (1.0 s), ``rest_speed``
    (0.1 m/s), ``crash_speed`` (1.5 m/s), ``success_bonus`` (10).
    ``randomize={{"r": [lo, hi]}}`` draws the start range (and plan) per episode.
{docs.COMMON_ARGS}

    Version history:

    * v0 (0.2): contact physics and a settle window (a touchdown must stay landed; was: the
      episode ended at a touchdown), lateral speed checked, impacts are crashes; the plan
      no longer climbs before its descent; bounded non-negative reward, finite observation
      bounds, the episode length follows the plan (a start at r = 5 was cut off). Contact
      holds the attitude of a drone resting with little thrust (below ``hold_thrust``): it
      turns with the deck instead of grinding round on the pad (at omega = 1 rad/s a landed
      drone used to slide at 0.1 m/s and end ``unsettled``).
    * v0 (0.1): first release.
    """
