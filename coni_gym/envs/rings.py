"""RingCrossing-v0: a figure-8 through four rings fixed to the four sides of the target."""

from __future__ import annotations

from coni_gym.envs import docs
from coni_gym.envs.base import ConiEnv
from coni_gym.tasks.rings import RingTask


class RingCrossingEnv(ConiEnv):
    task_cls = RingTask
    r_alias = "ring_distance"


RingCrossingEnv.__doc__ = f"""Pass four rings fixed to the target, in order, along one figure-8.

    The rings (front, left, right, back; 0.40 m inner diameter, twice the drone's width, rim
    tube 0.02 m) stand at ``ring_distance`` from the target's centre, ``ring_height`` above the
    N origin, facing along the plan (paper Fig. 11). The plan is one minimum-jerk figure-8 that
    starts and ends at rest 0.8 m above the target's centre, at least 0.5 m from every rim.

    Observation: ``Box(26,)`` float32, only onboard quantities, all in N:

{docs.observation_table("on the figure-8, now")}

{docs.ACTION}

{docs.REWARD.format(scale=0.5, task="+5 for each ring passed in order")}

{docs.TERMINATION.format(extra=", touching a rim (the drone a 0.12 m sphere, the rim a torus)",
                         length="the plan plus 2 s (13.9 s by default)", fail_extra="")}
    Success (``is_success``): all four rings passed in order, no rim contact, not failed.

{docs.INFO.format(extra=", ``rings_passed``, ``ring_collision``",
                  metrics=", ``rings_passed``, ``ring_collision``")}

    Arguments: ``ring_distance`` (1.0 m, at least 0.72; ``r`` sets it too), ``ring_height``
    (0.8 m), ``max_vel`` (1.0 m/s) and ``max_acc`` (1.5 m/s^2) of the plan, ``pass_bonus`` (5),
    ``rim_contact`` (``"crash"``: touching a rim ends the episode; ``"penalty"``, a training
    aid: each new contact costs the crash penalty and the episode goes on, so a policy that
    still clips the first ring also learns the rest of the course; the episode cannot succeed
    after a contact either way).
    ``randomize={{"r": [lo, hi]}}`` draws the ring distance per episode.
{docs.COMMON_ARGS}

    Version history:

    * v0 (0.2): bounded non-negative reward, finite observation bounds, the episode length
      follows the plan, ``randomize["r"]`` draws the ring distance, ``rim_contact`` (default
      ``"crash"``, the behaviour before).
    * v0 (0.1): first release.
    """
