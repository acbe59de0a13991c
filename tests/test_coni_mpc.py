"""CoNi-MPC: converged RTI equals IPOPT, closed loop, code cache, fallbacks, backends."""

import warnings

import numpy as np
import pytest

import coni_gym
from agents.coni_mpc import ConiMPC, load_mpc_config
from agents.coni_mpc.solver import CasadiRTI, CompiledRTI, build_library, solve_nlp
from coni_gym.dynamics import quat_from_rotvec
from coni_gym.evaluation import make_env, run_episode
from coni_gym.spec import ActionLimits

PAPER = ActionLimits()


def _compiled(cfg, lim=PAPER):
    return CompiledRTI(cfg, lim.u_min, lim.u_max)


def _casadi(cfg, lim=PAPER):
    return CasadiRTI(cfg, lim.u_min, lim.u_max)


def _random_problem(rng, cfg):
    N = cfg.horizon_steps
    x0 = np.zeros(10)
    x0[0:3] = [-1.0, 0.0, 2.0] + rng.uniform(-0.5, 0.5, 3)
    x0[3:6] = rng.uniform(-1.0, 1.0, 3)
    x0[6:10] = quat_from_rotvec(rng.uniform(-0.3, 0.3, 3))
    t = cfg.dt * np.arange(N + 1)
    amp, freq = rng.uniform(-0.5, 0.5, 3), rng.uniform(0.3, 1.5, 3)
    xref = np.zeros((N + 1, 10))
    xref[:, 0:3] = [-1.0, 0.0, 2.0] + amp * np.sin(freq * t[:, None])
    xref[:, 3:6] = amp * freq * np.cos(freq * t[:, None])
    xref[:, 6:10] = quat_from_rotvec(np.column_stack([0.1 * np.sin(t), 0 * t, 0.2 * t]))
    if rng.random() < 0.5:
        xref[:, 6:10] *= -1  # the other hemisphere: the same attitudes
    uref = np.tile([9.81, 0, 0, 0], (N, 1))
    p = np.concatenate([[0.0, 0.0, 9.81] + rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)])
    return x0, xref, uref, p


def _converge(solver, x0, xref, uref, p, iters=15):
    solver.x0[:], solver.xref[:], solver.uref[:], solver.p[:] = x0, xref, uref, p
    solver.reset(x0, uref[0])
    for _ in range(iters):
        status = solver.step(0.0, 1)
        assert status == 0
    return solver.u.copy()


@pytest.mark.parametrize("lim", [PAPER, ActionLimits(t_min=5.0, t_max=12.0, w_max=0.5)])
def test_converged_rti_matches_ipopt(lim):
    cfg = load_mpc_config()
    solver = _compiled(cfg, lim)
    rng = np.random.default_rng(42)
    for _ in range(4):
        x0, xref, uref, p = _random_problem(rng, cfg)
        u_rti = _converge(solver, x0, xref, uref, p)
        _, U = solve_nlp(cfg, x0, xref, uref, p, lim.u_min, lim.u_max)
        np.testing.assert_allclose(u_rti, U[0], atol=1e-3)
        assert np.all(u_rti >= lim.u_min - 1e-6) and np.all(u_rti <= lim.u_max + 1e-6)


def test_pure_casadi_backend_agrees_with_compiled():
    cfg = load_mpc_config()
    x0, xref, uref, p = _random_problem(np.random.default_rng(5), cfg)
    u_c = _converge(_compiled(cfg), x0, xref, uref, p, iters=8)
    u_py = _converge(_casadi(cfg), x0, xref, uref, p, iters=8)
    np.testing.assert_allclose(u_py, u_c, atol=1e-4)


def test_paper19_state_form_gives_the_same_control():
    c10, c19 = load_mpc_config(), load_mpc_config(model="paper19")
    x0, xref, uref, p = _random_problem(np.random.default_rng(9), c10)
    u10 = _converge(_compiled(c10), x0, xref, uref, p, iters=6)
    s19 = _compiled(c19)
    x19 = np.concatenate([x0, p[3:6], np.zeros(3), p[0:3]])
    xr19 = np.zeros((c19.horizon_steps + 1, 19))
    xr19[:, 0:10] = xref
    u19 = _converge(s19, x19, xr19, uref, p, iters=6)
    np.testing.assert_allclose(u19, u10, atol=1e-8)


def test_generated_code_cache_is_reused(tmp_path, monkeypatch):
    monkeypatch.setenv("CONI_GYM_CACHE", str(tmp_path))
    cfg = load_mpc_config(horizon_steps=8)
    lib1, built1 = build_library(cfg)
    lib2, built2 = build_library(cfg)
    assert built1 and not built2 and lib1 == lib2 and lib1.is_relative_to(tmp_path)
    lib3, built3 = build_library(load_mpc_config(horizon_steps=9))
    assert built3 and lib3 != lib1
    # weights are run-time arguments: a new weight reuses the compiled code
    assert not build_library(load_mpc_config(horizon_steps=8, Q_q=1.0))[1]
    assert _compiled(cfg).compiled_now is False


def test_config_errors_name_the_key():
    with pytest.raises(ValueError, match="unknown key.*horizon"):
        load_mpc_config(horizon=10)
    with pytest.raises(ValueError, match="unknown qp_mode 'fast'; valid: speed_abs"):
        load_mpc_config(qp_mode="fast")


@pytest.mark.slow
def test_closed_loop_hover_beats_010_m():
    env = make_env("hover", r=1.0, target_kwargs={"v": 1.0, "omega": 0.31})
    agent = ConiMPC.for_env(env)
    m = run_episode(env, agent, seed=0)
    assert not m["failed"] and m["mpc_failures"] == 0
    assert m["mean_tracking_error_true"] < 0.10
    pred = agent.predicted
    assert pred["x"].shape == (21, 10) and pred["u"].shape == (20, 4)
    assert agent.stats["steps"] == 1500 and agent.stats["status"] == "ok"


def _short_run(agent, env, steps=30, corrupt=None):
    obs, info = env.reset(seed=0)
    agent.reset()
    actions = []
    for k in range(steps):
        o = obs.copy()
        if corrupt is not None and corrupt(k):
            o[0] = np.nan
        a = agent.act(o, {"t": info["t"]})  # only the time from info: no world truth
        assert a.shape == (4,) and np.all(np.isfinite(a)) and np.all(np.abs(a) <= 1)
        actions.append(a)
        obs, _, te, _, info = env.step(a)
        assert not te
    return np.array(actions)


def test_non_finite_measurement_falls_back_and_counts():
    env = make_env("hover", noise="none")
    agent = ConiMPC.for_env(env)
    acts = _short_run(agent, env, corrupt=lambda k: k in (0, 10, 11))
    assert agent.stats["failure_counts"]["non_finite_input"] == 3
    assert agent.stats["fallbacks"] == 3
    np.testing.assert_allclose(acts[0], env.unwrapped.limits.to_action([9.81, 0, 0, 0]),
                               atol=1e-6)  # no previous solution yet: hover


def test_injected_qp_failure_applies_the_shifted_previous_solution(monkeypatch):
    env = make_env("hover", noise="none")
    agent = ConiMPC.for_env(env)
    _short_run(agent, env, steps=5)
    _, U = agent.solver.trajectory()
    expected = U[0] + 0.1 * (U[1] - U[0])  # the previous solution shifted by 10 ms
    real_step = agent.solver.step

    def failing_step(shift, n_sqp):
        real_step(shift, n_sqp)
        agent.solver.revert()  # what the C code does on a QP failure
        agent.solver.raw_stats[0] = 1
        return 1

    monkeypatch.setattr(agent.solver, "step", failing_step)
    obs = env.unwrapped.core.obs[0].copy()
    a = agent.act(obs, {"t": 0.05})
    assert agent.stats["status"] == "qp_max_iter" and agent.stats["failures"] == 1
    np.testing.assert_allclose(env.unwrapped.limits.to_command(a), expected, atol=1e-9)

    def raising_step(shift, n_sqp):
        raise RuntimeError("solver crashed")

    monkeypatch.setattr(agent.solver, "step", raising_step)
    a = agent.act(obs, {"t": 0.06})
    assert np.all(np.isfinite(a)) and agent.stats["failure_counts"]["exception"] == 1


def test_time_budget_exhausted_falls_back():
    env = make_env("hover", noise="none")
    agent = ConiMPC.for_env(env, time_budget_ms=1e-9)
    _short_run(agent, env, steps=10)
    assert agent.stats["failure_counts"]["time_budget"] == 10


def test_no_compiler_uses_pure_casadi_with_a_warning(monkeypatch, tmp_path):
    # a cold cache and no compiler on PATH (a warm cache would be used: test_solver_cache.py)
    monkeypatch.setenv("CONI_GYM_CACHE", str(tmp_path))
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    monkeypatch.delenv("CC", raising=False)
    env = make_env("hover", noise="none")
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        agent = ConiMPC.for_env(env)
    assert agent.solver.backend == "casadi"
    assert any("no C compiler" in str(x.message) for x in w)
    _short_run(agent, env, steps=5)


def test_consistent_input_reference_holds_attitude_rates():
    env = make_env("hover", noise="none", target_kwargs={"v": 1.0, "omega": 1.0})
    agent = ConiMPC.for_env(env, input_reference="consistent")
    obs, info = env.reset(seed=0)
    agent.act(obs, info)
    ur = agent.solver.uref
    np.testing.assert_allclose(ur[:, 3], 1.0, atol=1e-12)  # R_BN Omega with level attitude
    # the thrust along the level body z that holds (-1, 0, 2) on the turning frame:
    # e_z . (a_imu + Omega x (Omega x p)) = 9.81 here (the horizontal parts need tilt)
    np.testing.assert_allclose(ur[:, 0], 9.81, atol=1e-9)
    np.testing.assert_allclose(ur[:, 1:3], 0.0, atol=1e-12)


@pytest.mark.slow
def test_eval_reports_solve_times():
    res = coni_gym.evaluate(task="hover", agent="coni-mpc", r=1.0, v=1.0, omega=0.5,
                            episodes=1, seed=0)
    assert res["failure_rate"] == 0.0
    assert {"median", "p99"} <= set(res["solve_time_ms"])
    assert 0 < res["solve_time_ms"]["median"] < 50


# -- one source of defaults and bounds, validated options (issues 10.5, 15) -----------------------
def test_mpc_config_defaults_equal_the_shipped_yaml():
    import dataclasses

    from agents.coni_mpc import MpcConfig
    from coni_gym.config import load_yaml

    assert MpcConfig() == load_mpc_config()
    yaml_keys = set(load_yaml("agents/coni_mpc.yaml"))
    assert yaml_keys == {f.name for f in dataclasses.fields(MpcConfig)}
    assert MpcConfig().qp_iter_max == 20 and MpcConfig().time_budget_ms is None


def test_bounds_and_action_map_are_the_envs_limits():
    env = make_env("hover", noise="none")
    agent = ConiMPC.for_env(env)
    lim = env.unwrapped.limits
    np.testing.assert_array_equal(agent.u_min, [lim.t_min, -lim.w_max, -lim.w_max, -lim.w_max])
    np.testing.assert_array_equal(agent.u_max, [lim.t_max, lim.w_max, lim.w_max, lim.w_max])
    # other limits on the env: other bounds in the solver, and the action map follows
    tight = ActionLimits(t_min=5.0, t_max=12.0, w_max=0.5)
    env.unwrapped.limits = tight
    agent = ConiMPC.for_env(env)
    np.testing.assert_array_equal(agent.u_min, tight.u_min)
    np.testing.assert_array_equal(agent.u_max, tight.u_max)
    u = np.random.default_rng(0).uniform([4, -1, -1, -1], [13, 1, 1, 1], (50, 4))
    for ui in u:
        np.testing.assert_allclose(agent._to_action(ui), tight.to_action(ui), atol=1e-6)
    # the C solver enforces them: from a large offset the rates saturate at exactly 0.5
    obs, info = env.reset(seed=0)
    obs = obs.copy()
    obs[0:3] += [1.5, -1.5, 0.0]
    agent.act(obs, info)
    _, U = agent.solver.trajectory()
    assert np.all(U >= tight.u_min - 1e-9) and np.all(U <= tight.u_max + 1e-9)
    assert np.abs(U[:, 1:3]).max() == pytest.approx(0.5, abs=1e-6)


def test_removed_bound_options_name_the_env_limits():
    env = make_env("hover", noise="none")
    with pytest.raises(ValueError, match=r"\['T_min'\] are no MPC options.*env.unwrapped.limits"):
        ConiMPC.for_env(env, T_min=5.0)


@pytest.mark.parametrize(("key", "value", "match"), [
    ("qp_iter_max", -1, r"'qp_iter_max' must be an integer in \[1, 10000\], got -1"),
    ("qp_iter_max", 0, r"'qp_iter_max' must be an integer in \[1, 10000\]"),
    ("qp_iter_max", 2.5, r"'qp_iter_max' must be an integer"),
    ("qp_tol", float("nan"), r"'qp_tol'( = nan)? must be a finite number"),
    ("qp_tol", 0.0, r"'qp_tol' must be a finite number in \(0, 1\]"),
    ("qp_tol", float("inf"), r"'qp_tol'"),
    ("qp_retry_iter_max", 0, r"'qp_retry_iter_max' must be an integer in \[1, 10000\]"),
    ("qp_mu0", -1.0, r"'qp_mu0' must be a finite number in \[0, 1e\+12\]"),
    ("horizon_steps", 0, r"'horizon_steps' must be an integer in \[1, 200\]"),
    ("sqp_iterations", 0, r"'sqp_iterations'"),
    ("rk4_steps", 0, r"'rk4_steps'"),
    ("dt", float("nan"), r"'dt'( = nan)? must be a finite number"),
    ("Q_p", [1.0, float("nan"), 1.0], r"'Q_p(\[1\])?'.* must be a finite number"),
    ("Q_q", -1.0, r"'Q_q'"),
    ("R_T", 0.0, r"'R_T' must be a finite number in \(0, 1e\+09\]"),
    ("time_budget_ms", 0.0, r"'time_budget_ms' must be a finite number in \(0, 1e\+06\]"),
    ("time_budget_ms", float("nan"), r"'time_budget_ms'"),
])
def test_numeric_options_validated_with_name_and_range(key, value, match):
    from agents.coni_mpc import MpcConfig

    # (the YAML loader checks types first: a float for an integer is its TypeError)
    with pytest.raises((ValueError, TypeError), match=match):
        load_mpc_config(**{key: value})
    with pytest.raises(ValueError, match=match):  # the dataclass itself, not only the loader
        MpcConfig(**{key: value})
    env = make_env("hover", noise="none")
    with pytest.raises((ValueError, TypeError), match=match):
        ConiMPC.for_env(env, **{key: value})


def test_time_budget_off_by_default_real_time_opt_in_and_marked():
    env = make_env("hover", noise="none")
    agent = ConiMPC.for_env(env)
    assert agent.config.time_budget_ms is None and not agent.real_time
    assert agent.episode_stats()["real_time"] is False
    rt = ConiMPC.for_env(env, real_time=True)
    assert rt.config.time_budget_ms == 10.0 and rt.episode_stats()["real_time"] is True
    assert ConiMPC.for_env(env, real_time=3).config.time_budget_ms == 3.0
    assert ConiMPC.for_env(env, time_budget_ms=4.0).episode_stats()["real_time"] is True
    assert ConiMPC.for_env(env, time_budget_ms=4.0, real_time=False).real_time is False
    for bad in ("yes", -1.0, float("nan")):
        with pytest.raises(ValueError, match="'real_time'"):
            ConiMPC.for_env(env, real_time=bad)


def _slow_clock(agent, seconds):
    """Make every solve report ``seconds`` of wall time, as on a badly loaded machine."""
    real_step = agent.solver.step

    def step(shift, n_sqp):
        status = real_step(shift, n_sqp)
        agent.solver.raw_stats[2] = seconds
        return status

    agent.solver.step = step


def test_wall_clock_does_not_decide_actions_unless_real_time():
    env = make_env("hover", noise="paper")
    quiet = _short_run(ConiMPC.for_env(env), env, steps=40)
    loaded_agent = ConiMPC.for_env(env)
    _slow_clock(loaded_agent, 0.5)  # 500 ms a solve
    loaded = _short_run(loaded_agent, env, steps=40)
    np.testing.assert_array_equal(quiet, loaded)  # bit for bit
    assert loaded_agent.stats["failures"] == 0
    rt = ConiMPC.for_env(env, real_time=True)
    _slow_clock(rt, 0.5)
    _short_run(rt, env, steps=40)
    assert rt.stats["failure_counts"]["time_budget"] == 40


# -- act never raises (issue 15) ------------------------------------------------------------------
@pytest.mark.parametrize("t", [None, "0.1", [0.1], float("nan"), float("inf"), True, {"a": 1},
                               np.array([0.1, 0.2])])
def test_act_never_raises_on_junk_time(t):
    env = make_env("hover", noise="none")
    agent = ConiMPC.for_env(env)
    obs, info = env.reset(seed=0)
    good = agent.act(obs, info)  # a solution to fall back on
    a = agent.act(obs, {**info, "t": t})
    assert a.shape == (4,) and np.all(np.isfinite(a)) and np.all(np.abs(a) <= 1)
    assert agent.stats["failure_counts"]["malformed_input"] == 1
    assert agent.stats["status"] == "malformed_input" and agent.stats["fallbacks"] == 1
    np.testing.assert_allclose(a, good, atol=0.05)  # the shifted previous solution
    agent.act(obs, info)  # and it recovers
    assert agent.stats["status"] == "ok"


@pytest.mark.parametrize("obs", [None, "junk", np.zeros(5), np.zeros((2, 26)), ["a"] * 26,
                                 np.zeros(26)])  # the last: a zero quaternion
def test_act_never_raises_on_junk_observation(obs):
    env = make_env("hover", noise="none")
    agent = ConiMPC.for_env(env)
    _, info = env.reset(seed=0)
    a = agent.act(obs, info)
    assert a.shape == (4,) and np.all(np.isfinite(a))
    np.testing.assert_allclose(a, env.unwrapped.limits.to_action([9.81, 0, 0, 0]), atol=1e-6)
    counts = agent.stats["failure_counts"]
    assert counts["malformed_input"] + counts["non_finite_input"] == 1


@pytest.mark.parametrize("info", ["junk", [1, 2], 3.0])
def test_act_never_raises_on_junk_info(info):
    env = make_env("hover", noise="none")
    agent = ConiMPC.for_env(env)
    obs, _ = env.reset(seed=0)
    assert np.all(np.isfinite(agent.act(obs, info)))
    assert agent.stats["failure_counts"]["malformed_input"] == 1


def test_reference_that_raises_is_counted_not_raised(monkeypatch):
    env = make_env("hover", noise="none")
    agent = ConiMPC.for_env(env)
    obs, info = env.reset(seed=0)

    def broken(*args, **kwargs):
        raise ZeroDivisionError("task bug")

    monkeypatch.setattr(agent.task, "ref_window", broken)
    agent._ref_cache = None
    assert np.all(np.isfinite(agent.act(obs, info)))
    assert agent.stats["failure_counts"]["exception"] == 1


# -- named statistics, one status enum for C and Python (issue 10.5, 10.6) ------------------------
def test_named_solver_statistics():
    from agents.coni_mpc import SolverStats, SolveStatus
    from agents.coni_mpc.status import STAT_FIELDS

    env = make_env("hover", noise="none")
    for backend in ("compiled", "casadi"):
        agent = ConiMPC.for_env(env, backend=backend)
        _short_run(agent, env, steps=3)
        st = agent.solver.stats
        assert isinstance(st, SolverStats) and tuple(st.as_dict()) == STAT_FIELDS
        # a nominal hover step has no bound active: one Riccati recursion solves it (compiled)
        assert st.status is SolveStatus.OK and st.solve_time_s > 0
        assert st.qp_iterations + st.riccati >= 1
        assert agent.solver_stats == st


@pytest.mark.parametrize("stress", [False, True])
def test_riccati_first_finds_the_qps_optimum(stress):
    """The unbounded Riccati solve is taken only where no bound is active, so there it is the
    QP's optimum: step by step (the same observation to both) it matches HPIPM run to a tight
    tolerance, nominally and with bounds tightened until they are often active (then HPIPM
    still solves those QPs)."""
    limits = {"t_min": 5.0, "t_max": 12.0, "w_max": 0.5} if stress else None
    env = make_env("hover", noise="paper", action_limits=limits)
    fast = ConiMPC.for_env(env, qp_riccati_first=True)
    tight = ConiMPC.for_env(env, qp_riccati_first=False, qp_tol=1e-10, qp_iter_max=200,
                            qp_mode="robust")
    obs, info = env.reset(seed=3)
    fast.reset()
    tight.reset()
    diff, riccati = [], []
    for _ in range(300):
        a, b = fast.act(obs, info), tight.act(obs, info)
        diff.append(np.abs(a - b).max())
        riccati.append(fast.solver.stats.riccati > 0)
        assert tight.solver.stats.riccati == 0
        obs, _, term, _, info = env.step(b)
        assert not term
    diff, riccati = np.array(diff), np.array(riccati)
    assert fast.stats["failures"] == tight.stats["failures"] == 0
    assert diff[riccati].max() < 2e-4
    if stress:
        assert 10 < riccati.sum() < 290  # both paths taken
    else:
        assert riccati.sum() >= 290  # nearly every nominal step has no bound active


def test_c_statuses_and_stat_indices_come_from_the_python_enum():
    import re
    from pathlib import Path

    from agents.coni_mpc import SolveStatus
    from agents.coni_mpc.status import C_STATUSES, QP_MODES, STAT_FIELDS, c_header

    header = dict(re.findall(r"#define (RTI_\w+) (\d+)", c_header()))
    for s in C_STATUSES:
        assert int(header[f"RTI_{s.name}"]) == int(s)
    for i, name in enumerate(STAT_FIELDS):
        assert int(header[f"RTI_STAT_{name.upper()}"]) == i
    for i, m in enumerate(QP_MODES):
        assert int(header[f"RTI_MODE_{m.upper()}"]) == i
    assert int(header["RTI_N_STATS"]) == len(STAT_FIELDS)
    src = Path(__file__).parents[1].joinpath("agents/coni_mpc/rti.c").read_text()
    used = set(re.findall(r"\bRTI_[A-Z0-9_]*[A-Z0-9]\b", src)) - {"RTI_STATUS_H"}
    assert used and used <= set(header), used - set(header)
    assert not re.search(r"status = (1|2|3|10|20|21|22)\b", src)  # no bare status codes
    assert "stats[" not in src.replace("stats[RTI_STAT_", "")  # no positional statistics
    assert {s.label for s in SolveStatus} == set(agent_labels())


def agent_labels():
    from agents.coni_mpc.agent import STATUS_NAMES

    return STATUS_NAMES.values()


def test_residuals_after_a_retry_are_the_retrys():
    # one iteration of speed_abs never finishes these QPs: each is solved again in `speed`;
    # the residuals reported must be those of the `speed` solve (speed_abs computes none);
    # every QP goes to HPIPM here (no Riccati solve first)
    def first_step(**opts):
        cfg = load_mpc_config(qp_riccati_first=False, **opts)
        solver = _compiled(cfg)
        x0, xref, uref, p = _random_problem(np.random.default_rng(3), cfg)
        solver.x0[:], solver.xref[:], solver.uref[:], solver.p[:] = x0, xref, uref, p
        solver.reset(x0, uref[0])
        assert solver.step(0.0, 1) == 0
        return solver.stats

    st = first_step(qp_iter_max=1)
    assert st.qp_retries == 1
    alone = first_step(qp_mode="speed", qp_mu0=0.0, qp_iter_max=50, qp_retry_mode="none")
    assert alone.qp_retries == 0 and 0 < alone.res_stat <= 1e-6
    for key in ("res_stat", "res_eq", "res_ineq", "res_comp"):
        assert getattr(st, key) == getattr(alone, key)
    assert first_step().res_stat == 0.0  # speed_abs alone: HPIPM computes no residuals


# -- acados, timed beside CoNi-MPC (issue 11.5) ---------------------------------------------------
def test_acados_bench_says_how_to_get_acados_when_missing(monkeypatch, tmp_path):
    from agents.coni_mpc import acados_bench

    monkeypatch.delenv("CONI_GYM_ACADOS_PATH", raising=False)
    monkeypatch.setattr(acados_bench.importlib.util, "find_spec", lambda name: None)
    res = acados_bench.bench_acados(tmp_path / "nowhere")
    assert "comma-deps-acados" in res["error"]


@pytest.mark.slow
@pytest.mark.skipif(not __import__("os").environ.get("CONI_GYM_ACADOS_PATH"),
                    reason="set CONI_GYM_ACADOS_PATH to a comma-deps-acados install")
def test_acados_solves_the_same_problem():
    from agents.coni_mpc.acados_bench import bench_acados, coni_closed_loop

    aca, coni = bench_acados(), coni_closed_loop()
    assert "error" not in aca and aca["mpc_failures"] == 0 and aca["steps"] == 1500
    assert abs(aca["mean_tracking_error_true"] - coni["mean_tracking_error_true"]) < 0.01


def test_construction_errors_are_raised_not_deferred():
    env = make_env("hover", noise="none")
    task = env.unwrapped.task
    with pytest.raises(TypeError, match="limits must be a coni_gym.spec.ActionLimits"):
        ConiMPC(task, limits="wide")
    with pytest.raises(ValueError, match=r"'g' must be a finite number"):
        ConiMPC(task, g=float("nan"))
    with pytest.raises(ValueError, match=r"'control_dt'"):
        ConiMPC(task, control_dt=0.0)
    with pytest.raises(TypeError, match="ref_window"):
        ConiMPC(object())
    with pytest.raises(ValueError, match="ActionLimits: t_max"):
        ConiMPC(task, limits=ActionLimits(t_min=5.0, t_max=4.0))
