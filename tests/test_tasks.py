"""Fixed-plan tasks: Landing, Orbit, RingCrossing (API, geometry, events, closed loop)."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import coni_gym
from agents import ConiMPC
from coni_gym.evaluation import make_env, run_episode
from coni_gym.sim.contact import target_contact
from coni_gym.spec import TERM_NONE, TERM_TARGET, TERM_TOUCHDOWN
from coni_gym.tasks.landing import PAD_PRESS, landing_trajectory
from coni_gym.tasks.rings import RIM_RADIUS, ring_events, ring_plan

TASKS = ("hover", "landing", "orbit", "rings")


@pytest.mark.parametrize("task", TASKS)
def test_check_env_and_info(task):
    env = make_env(task)
    check_env(env.unwrapped, skip_render_check=True)
    _, info = env.reset(seed=0)
    for key in ("t", "tracking_error", "tracking_error_true", "rel_state", "rel_state_est",
                "imu", "ref", "world", "reward_task"):
        assert key in info
    np.testing.assert_allclose(info["rel_state"][0:3], info["ref"][0:3], atol=1e-12)


def test_episode_lengths_follow_the_tasks():
    """No fixed limit is registered; each env's length is its task's own: 15 s for hover, the
    plan + the 1 s settle window + 2 s for landing, whole laps for the orbit, the plan + 2 s
    for the rings."""
    lengths = {"hover": 1500, "landing": 1246, "orbit": 1600, "rings": 1386}
    for task in TASKS:
        env = make_env(task)
        assert env.spec.max_episode_steps is None
        assert env.unwrapped.max_episode_steps == lengths[task]
    assert lengths["landing"] == int(np.ceil(round((landing_trajectory(4.0).duration + 3) /
                                                   0.01, 6)))


@pytest.mark.parametrize(("task", "kwargs"), [
    ("landing", {"r": 5.0}), ("landing", {"max_vel": 0.5}), ("orbit", {"laps": 3}),
    ("orbit", {"period": 12.0}), ("rings", {"r": 1.5})])
def test_episode_length_outgrows_no_plan(task, kwargs):
    """A longer plan than the default's gets a longer episode through gym.make (a start at
    r = 5 used to be cut off by the registered 1240 steps before its 13.3 s plan ended)."""
    env = gym.make(coni_gym.ENV_IDS[task], **kwargs)
    base = env.unwrapped
    plan = base.task.duration(0)
    assert base.max_episode_steps * base.dt >= plan + base.task.margin_s - 1e-9


def test_user_max_episode_steps_truncates_with_metrics():
    env = gym.make("coni_gym/HoverPoint-v0", max_episode_steps=20)
    env.reset(seed=0)
    hover = env.unwrapped.limits.to_action(np.array([9.81, 0, 0, 0]))
    steps = 0
    trunc = term = False
    while not (trunc or term):
        _, _, term, trunc, info = env.step(hover)
        steps += 1
    assert trunc and not term and steps == 20
    assert info["episode_metrics"]["steps"] == 20 and not info["episode_metrics"]["terminated"]


@pytest.mark.parametrize("task", ("landing", "orbit", "rings"))
def test_ref_window_sampled_exactly_at_t_plus_k_dt(task):
    base = make_env(task).unwrapped
    x, u = base.task.ref_window(0.123, n=20, dt=0.1)
    assert x.shape == (21, 10) and u.shape == (20, 4)
    for k in (0, 7, 20):
        np.testing.assert_array_equal(x[k], base.task.reference(np.array([0.123 + 0.1 * k]))[0])
    assert not np.allclose(x[0], x[1])


def test_contact_geometry():
    level = (1.0, 0.0, 0.0, 0.0)
    assert target_contact(0.0, 0.0, 0.039, *level) == TERM_TOUCHDOWN  # skids on the pad
    assert target_contact(0.0, 0.0, 0.041, *level) == TERM_NONE  # 1 mm above it
    assert target_contact(0.15, 0.0, 0.039, *level) == TERM_TARGET  # a skid off the pad
    assert target_contact(0.11, 0.0, 0.039, *level) == TERM_TOUCHDOWN  # all skids on it
    assert target_contact(0.0, 0.0, 0.2, *level) == TERM_NONE
    assert target_contact(-0.35, 0.0, -0.1, *level) == TERM_TARGET  # the body's side
    assert target_contact(-0.5, 0.0, -0.1, *level) == TERM_NONE
    # tilted 10 deg about x: one pair of corners dips 14 mm, the centre is still 1 cm up
    a = np.radians(10.0)
    tilted = (np.cos(a / 2), np.sin(a / 2), 0.0, 0.0)
    assert target_contact(0.0, 0.0, 0.05, *tilted) == TERM_TOUCHDOWN


def test_ring_events_pass_in_order_and_rim_contact():
    traj, centres, normals = ring_plan()
    c, n = centres[None], normals[None]
    prev = np.full((1, 4), -0.5)
    nxt, passed = np.zeros(1, np.int64), np.zeros(1, np.int64)
    hit, touching = np.zeros(1, np.bool_), np.zeros(1, np.bool_)
    act = np.ones(1, np.bool_)
    rel = np.zeros((1, 10))
    # out of order: crossing ring 1 first does not count
    rel[0, 0:3] = centres[1] + 0.01 * normals[1]
    ring_events(rel, c, n, prev, nxt, passed, hit, touching, act)
    assert passed[0] == 0 and not hit[0]
    for j in range(4):
        prev[0, j] = -0.5
        rel[0, 0:3] = centres[j] + 0.01 * normals[j]
        ring_events(rel, c, n, prev, nxt, passed, hit, touching, act)
    assert passed[0] == 4 and not hit[0]
    # through the rim
    side = np.cross(normals[0], [0, 0, 1.0])
    rel[0, 0:3] = centres[0] + RIM_RADIUS * side
    ring_events(rel, c, n, prev, nxt, passed, hit, touching, act)
    assert hit[0] and touching[0]
    # away from every rim again: no longer touching, but the contact is remembered
    rel[0, 0:3] = centres[0] + 2.0 * side
    ring_events(rel, c, n, prev, nxt, passed, hit, touching, act)
    assert hit[0] and not touching[0]


def test_rim_contact_penalty_mode_goes_on_and_cannot_succeed():
    """``rim_contact="penalty"``: a rim contact costs the crash penalty once per contact and
    the episode goes on (later rings still count); ``"crash"`` (the default) ends it; any
    other value is refused, naming the parameter."""

    def fly(mode):
        env = gym.make("coni_gym/RingCrossing-v0", noise="none", rim_contact=mode)
        env.reset(seed=0)
        task = env.unwrapped.runner.task
        centre, normal = task.centres[0, 0], task.normals[0, 0]
        side = np.cross(normal, [0, 0, 1.0])
        crash_terms, infos = [], []
        for k in range(40):
            # hold the drone on the first rim for 10 steps, then well away from it
            pos = centre + (RIM_RADIUS if 5 <= k < 15 else 1.5) * side
            runner = env.unwrapped.runner
            runner.world.drone[0, 0:3] = runner.world.target_state[0, 0:3] + pos  # (N ~ W: at rest)
            _, _, term, trunc, info = env.step(np.zeros(4))
            crash_terms.append(info["reward_crash"])
            infos.append(info)
            if term or trunc:
                break
        return crash_terms, infos

    crash_terms, infos = fly("crash")
    assert infos[-1]["termination_reason"] == "ring" and len(infos) == 6
    pen_terms, infos = fly("penalty")
    assert len(infos) == 40 and infos[-1]["termination_reason"] == ""
    assert sum(1 for x in pen_terms if x < 0) == 1  # one contact, one penalty
    assert infos[-1]["ring_collision"] and not infos[-1]["is_success"]
    with pytest.raises(ValueError, match="rim_contact"):
        gym.make("coni_gym/RingCrossing-v0", rim_contact="ghost")


def test_landing_plan_ends_on_the_pad_moving_down():
    """The plan ends 2 cm into the pad (PAD_PRESS) moving down at 0.2 m/s, within its limits,
    and never climbs above its start (a short last piece used to make it climb 1.1 m)."""
    for r in (3.0, 4.0, 5.0):
        tr = landing_trajectory(r)
        end = tr.sample(tr.duration - 1e-9)
        np.testing.assert_allclose(end["pos"], [0, 0, 0.04 - PAD_PRESS], atol=1e-9)
        np.testing.assert_allclose(end["vel"], [0, 0, -0.2], atol=1e-6)
        v, a = tr.peak()
        assert v <= 1.0 + 1e-9 and a <= 1.0 + 1e-9
        z = tr.sample(np.linspace(0, tr.duration, 2000))["pos"][:, 2]
        assert z.max() <= 2.0 + 1e-6


@pytest.mark.parametrize("agent", ["cascaded", "coni-mpc"])
@pytest.mark.parametrize("task", ("landing", "orbit", "rings"))
def test_eval_works_for_every_agent(task, agent):
    res = coni_gym.evaluate(task=task, agent=agent, episodes=1,
                            env_kwargs={"max_episode_steps": 120})
    ep = res["episodes"][0]
    assert ep["steps"] == 120 and not ep["terminated"]
    if agent == "coni-mpc":
        assert res["failure_rate"] == 0.0


@pytest.mark.slow
def test_coni_mpc_lands_in_the_paper_configuration():
    env = make_env("landing", r=4.0, target_kwargs={"v": 1.0, "omega": 0.31})
    m = run_episode(env, ConiMPC.for_env(env), seed=0)
    assert m["success"] and m["touchdown"] and m["termination_reason"] == "landed"
    assert m["touchdown_speed"] <= 0.5 and m["touchdown_offset"] < 0.1
    assert m["mean_tracking_error"] < 0.15


@pytest.mark.slow
def test_coni_mpc_passes_four_rings_on_a_stationary_target():
    env = make_env("rings", target="stationary")
    m = run_episode(env, ConiMPC.for_env(env), seed=0)
    assert m["rings_passed"] == 4 and not m["ring_collision"] and m["success"]


@pytest.mark.slow
def test_orbit_on_a_random_target():
    env = make_env("orbit", target="random", target_kwargs={"v": 1.0, "omega": 0.5})
    m = run_episode(env, ConiMPC.for_env(env), seed=0)
    assert m["success"] and m["steps"] == 1600 and m["mean_tracking_error_true"] < 0.1


def test_landing_crash_off_the_pad_is_a_failure():
    env = gym.make("coni_gym/Landing-v0", target="stationary", noise="none")
    env.reset(seed=0)
    for _ in range(2000):  # fall straight down from (-4, 0, 2): the ground, not the pad
        _, _, te, tr, info = env.step(np.array([-1.0, 0, 0, 0]))
        if te or tr:
            break
    m = env.unwrapped.episode_metrics()
    assert te and m["termination_reason"] == "ground" and not m["success"] and m["failed"]
