"""Benchmarks behind ``coni-gym bench``: ratios and rates measured in one run, never in tests."""

from __future__ import annotations

import time
from typing import Any

import numpy as np


def bench_vector(num_envs: int, steps: int = 200, seed: int = 0, task: str = "hover",
                 repeats: int = 3) -> dict[str, Any]:
    """Native vector env throughput in env-steps/s (random actions, paper noise, autoreset),
    best of ``repeats``, and the memory the batched state takes per env."""
    import gymnasium as gym

    from coni_gym import ENV_IDS

    env = gym.make_vec(ENV_IDS[task], num_envs=num_envs, vectorization_mode="vector_entry_point",
                       noise="paper")
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, (steps, num_envs, 4)).astype(np.float32)
    env.reset(seed=seed)
    for a in actions[:20]:
        env.step(a)
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for a in actions:
            env.step(a)
        rates.append(steps * num_envs / (time.perf_counter() - t0))
    r = env.unwrapped.runner
    # each array once (the runner binds some of the world's and the sensors' own arrays)
    arrays = {id(v): v for obj in (r, r.world, r.sensors, r.task) for v in vars(obj).values()
              if isinstance(v, np.ndarray)}
    return {"steps_per_s": float(max(rates)),
            "bytes_per_env": float(sum(a.nbytes for a in arrays.values()) / num_envs)}


def bench_env(steps: int = 30000, seed: int = 0, task: str = "hover", repeats: int = 3,
              vector_sizes: tuple[int, ...] = (1024, 4096)) -> dict[str, Any]:
    """Single-env ``env.step`` throughput through ``gym.make`` (its wrappers included), with
    uniform random actions, paper noise and auto-reset on episode end, best of ``repeats``;
    and the native vector env at ``vector_sizes`` envs (env-steps per second)."""
    from coni_gym.evaluation import make_env

    env = make_env(task, noise="paper")
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, (steps, 4)).astype(np.float32)
    env.reset(seed=seed)
    for a in actions[:200]:  # warm-up (JIT already cached on disk after the first run)
        _, _, te, tr, _ = env.step(a)
        if te or tr:
            env.reset()
    rates, resets = [], 0
    for _ in range(repeats):
        env.reset(seed=seed)
        t0 = time.perf_counter()
        for a in actions:
            _, _, te, tr, _ = env.step(a)
            if te or tr:
                env.reset()
                resets += 1
        rates.append(steps / (time.perf_counter() - t0))
    env.close()
    vec = {str(n): bench_vector(n, seed=seed, task=task, repeats=repeats) for n in vector_sizes}
    return {"single_steps_per_s": float(max(rates)), "single_steps_per_s_runs": rates,
            "vector_steps_per_s": {k: v["steps_per_s"] for k, v in vec.items()},
            "vector_bytes_per_env": {k: v["bytes_per_env"] for k, v in vec.items()},
            "steps": steps, "episodes_reset": resets // repeats, "task": task, "noise": "paper",
            "actions": "uniform random in [-1, 1]^4"}


#: tight input bounds (the env's action limits, which the MPC takes as its own)
STRESS_LIMITS = {"t_min": 5.0, "t_max": 12.0, "w_max": 0.5}


def bench_mpc(stress: bool = False, seed: int = 0, episodes: int = 1, warmup_steps: int = 200,
              compare: bool = False, **overrides: Any) -> dict[str, Any]:
    """Closed-loop CoNi-MPC timing on HoverPoint (r, v, omega) = (1, 1, 0.5), paper noise, 15 s.

    ``median_ms`` ... ``max_ms`` time the whole control step as the caller of ``act()`` sees it
    (observation in, action out); ``solve_*`` the solver alone (linearisation + QP, timed in C).
    ``stress`` tightens the bounds to ``5 <= T <= 12``, ``|w| <= 0.5`` so they are often active.
    ``compare`` also runs the same episode with HPIPM for every QP (``qp_riccati_first``
    off), with the pure-CasADi solver (``qrqp``) and with
    acados (``comma-deps-acados``: RTI + HPIPM on the same problem, in a child process, see
    :mod:`agents.coni_mpc.acados_bench`), for ratios measured in one run; where acados is not
    installed, ``compare.acados`` is ``{"error": "acados not found: ..."}`` and the rest of the
    result stands.
    """
    from agents.coni_mpc import ConiMPC
    from coni_gym.evaluation import make_env

    env = make_env("hover", r=1.0, target="circle", target_kwargs={"v": 1.0, "omega": 0.5},
                   noise="paper", action_limits=STRESS_LIMITS if stress else None)
    t_build = time.perf_counter()
    agent = ConiMPC.for_env(env, **overrides)
    build_s = time.perf_counter() - t_build
    obs, info = env.reset(seed=seed + 10_000)
    agent.reset()
    for _ in range(warmup_steps):
        obs, _, te, tr, info = env.step(agent.act(obs, info))
        if te or tr:
            break
    step_ms, solve_ms, active, errors, failures, riccati = [], [], [], [], 0, 0
    for ep in range(episodes):
        obs, info = env.reset(seed=seed + ep)
        agent.reset()
        while True:
            t0 = time.perf_counter()
            action = agent.act(obs, info)
            step_ms.append((time.perf_counter() - t0) * 1e3)
            obs, _, te, tr, info = env.step(action)
            if te or tr:
                break
        st = agent.episode_stats()
        solve_ms.append(st["_solve_times_ms"])
        active.append(st["active_bound_share"])
        failures += st["mpc_failures"]
        riccati += agent.stats.get("riccati_steps", 0)
        errors.append(env.unwrapped.episode_metrics()["mean_tracking_error_true"])
    step = np.array(step_ms)
    solve = np.concatenate(solve_ms)
    lim = agent.limits
    extra: dict[str, Any] = {}
    if compare:
        other = bench_mpc(stress=stress, seed=seed, episodes=episodes, warmup_steps=20,
                          **{**overrides, "backend": "casadi"})
        extra["compare"] = {"casadi_qrqp": {k: other[k] for k in (
            "median_ms", "p99_ms", "solve_median_ms", "solve_p99_ms", "mpc_failures")}}
        extra["compare"]["speedup_median"] = other["median_ms"] / float(np.median(step))
        hp = bench_mpc(stress=stress, seed=seed, episodes=episodes, warmup_steps=20,
                       **{**overrides, "qp_riccati_first": False})
        extra["compare"]["hpipm_only"] = {k: hp[k] for k in (
            "median_ms", "p99_ms", "solve_median_ms", "solve_p99_ms", "mpc_failures",
            "mean_tracking_error_true")}
        extra["compare"]["riccati_first_speedup_solve_median"] = (
            hp["solve_median_ms"] / float(np.median(solve)))
        from agents.coni_mpc.acados_bench import bench_acados

        ac = bench_acados(seed=seed)
        extra["compare"]["acados"] = ac
        if "error" not in ac:
            extra["compare"]["acados_over_coni_median"] = ac["median_ms"] / float(np.median(step))
            extra["compare"]["acados_over_coni_solve_median"] = (
                ac["solve_median_ms"] / float(np.median(solve)))
    return extra | {
        "median_ms": float(np.median(step)), "p90_ms": float(np.percentile(step, 90)),
        "p99_ms": float(np.percentile(step, 99)), "max_ms": float(step.max()),
        "solve_median_ms": float(np.median(solve)), "solve_p99_ms": float(np.percentile(solve, 99)),
        "steps": int(step.size), "stress": stress,
        "active_bound_share": float(np.mean(active)),
        # steps whose QP had no bound active and so took one Riccati recursion, no HPIPM
        "riccati_share": riccati / max(int(step.size), 1),
        "mpc_failures": int(failures), "mean_tracking_error_true": float(np.mean(errors)),
        "backend": agent.solver.backend, "build_s": build_s,
        "compiled_now": bool(getattr(agent.solver, "compiled_now", False)),
        "bounds": {"T_min": lim.t_min, "T_max": lim.t_max, "w_max": lim.w_max},
        "paper_onboard_ms": 4.58,
        "setup": "HoverPoint r=1, circle v=1 omega=0.5, paper noise, 15 s at 100 Hz",
    }


def bench_record(task: str = "hover", repeats: int = 3, seed: int = 0) -> dict[str, Any]:
    """Wall time of a CoNi-MPC episode with and without a rerun recording (best of
    ``repeats`` each, interleaved), the recording's size, and the overhead ratio. The one-off
    import of rerun happens before timing; closing (sending the columns, writing the file) is
    timed."""
    import tempfile
    from pathlib import Path

    import rerun  # noqa: F401  (the one-off import is not what is measured)

    from agents.coni_mpc import ConiMPC
    from coni_gym.evaluation import make_env
    from coni_gym.viz.recorder import EpisodeRecorder

    env = make_env(task, noise="paper")
    agent = ConiMPC.for_env(env)
    tmp = Path(tempfile.mkdtemp(prefix="coni-gym-bench-"))

    def episode(path: Path | None) -> float:
        rec = EpisodeRecorder(path) if path is not None else None  # stream set-up: not timed
        t0 = time.perf_counter()
        obs, info = env.reset(seed=seed)
        agent.reset()
        if rec:
            rec.record(env, info, agent)
        while True:
            obs, _, te, tr, info = env.step(agent.act(obs, info))
            if rec:
                rec.record(env, info, agent)
            if te or tr:
                break
        if rec:
            rec.close()
        return time.perf_counter() - t0

    episode(tmp / "warmup.rrd")
    plain, recorded = [], []
    for i in range(repeats):
        plain.append(episode(None))
        recorded.append(episode(tmp / f"r{i}.rrd"))
    size = (tmp / "r0.rrd").stat().st_size
    return {"task": task, "episode_s": min(plain), "episode_recorded_s": min(recorded),
            "overhead": min(recorded) / min(plain) - 1.0, "recording_mb": size / 1e6,
            "steps": int(env.unwrapped.core.steps[0])}


#: the fixed slice of the paper's fixed-point grid that ``coni-gym bench sweep`` runs: every
#: fourth value of each axis of ``configs/sweeps/fixed_point.yaml`` (step 0.1), so it samples
#: the whole grid evenly (6 x 6 x 6 = 216 episodes of the 9261)
BENCH_SLICE_NAME = "fixed-point-stride4"
BENCH_SLICE_GRID = {"r": [0.0, 0.4, 0.8, 1.2, 1.6, 2.0], "v": [0.0, 0.4, 0.8, 1.2, 1.6, 2.0],
                    "omega": [0.01, 0.41, 0.81, 1.21, 1.61, 2.01]}
FULL_GRID_EPISODES = 21 ** 3  # the fixed-point grid at the paper's step 0.1


def bench_sweep(agent: str = "coni-mpc", num_cpus: int | None = None,
                address: str | None = None, progress: bool = True, chunk: int = 32,
                agent_kwargs: dict[str, Any] | None = None) -> dict[str, Any]:
    """Sweep throughput: the fixed slice :data:`BENCH_SLICE_GRID` of the fixed-point grid
    (hover, circle target, paper noise, ideal profile, seed 0), run by
    :func:`coni_gym.experiments.sweep.run_sweep` (the runner of ``coni-gym sweep``: Ray,
    batched episodes) into a temporary directory. ``episodes_per_min`` counts the episode loop
    (worker start-up included, Ray's own start not); ``full_grid_min`` is
    ``9261 / episodes_per_min``, the fixed-point grid at the paper's resolution."""
    import os
    import shutil
    import tempfile

    from coni_gym.experiments.sweep import SweepConfig, read_results, run_sweep

    cfg = SweepConfig(task="hover", agent=agent, target="circle", grid=dict(BENCH_SLICE_GRID),
                      episodes_per_config=1, seed=0, chunk=chunk,
                      fixed={"noise": "paper", "sim_profile": "ideal"},
                      agent_kwargs=dict(agent_kwargs or {}), name=BENCH_SLICE_NAME)
    tmp = tempfile.mkdtemp(prefix="coni-gym-bench-sweep-")
    try:
        res = run_sweep(cfg, tmp, address=address, num_cpus=num_cpus, progress=progress)
        df = read_results(tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    try:
        import ray

        cpus = int(ray.cluster_resources().get("CPU", 0)) if ray.is_initialized() else None
    except Exception:
        cpus = None
    ok = df[df["error"].isna()]
    n = int(res["episodes_run"])
    rate = 60.0 * n / res["run_time_s"] if res["run_time_s"] > 0 else None
    return {
        "slice": BENCH_SLICE_NAME,
        "slice_grid": BENCH_SLICE_GRID,
        "slice_of": "configs/sweeps/fixed_point.yaml (hover, coni-mpc, circle target, paper "
                    "noise, ideal profile, r 0-2, v 0-2, omega 0.01-2.01, step 0.1, seed 0)",
        "agent": agent, "agent_kwargs": dict(agent_kwargs or {}),
        "episodes": n, "errors": int(res["errors"]),
        "steps": int(ok["steps"].sum()),
        "episodes_per_min": rate,
        "full_grid_episodes": FULL_GRID_EPISODES,
        "full_grid_min": FULL_GRID_EPISODES / rate if rate else None,
        "env_steps_per_s": float(ok["steps"].sum()) / res["run_time_s"]
        if res["run_time_s"] > 0 else None,
        "run_time_s": res["run_time_s"], "wall_time_s": res["wall_time_s"],
        # CPU seconds the workers spent per episode (a figure less sensitive to the machine's
        # other load than the wall clock), and the full grid at that cost on all Ray CPUs
        "cpu_time_s_per_episode": float(ok["cpu_time_s"].mean()) if len(ok) else None,
        "full_grid_cpu_time_min": (FULL_GRID_EPISODES * float(ok["cpu_time_s"].mean())
                                   / (60.0 * (cpus or 1))) if len(ok) else None,
        "ray_cpus": cpus, "machine_cpus": os.cpu_count(),
        "load_average_1min": os.getloadavg()[0],
        "mean_tracking_error": float(ok["mean_tracking_error"].mean()) if len(ok) else None,
        "failure_rate": float(ok["failed"].astype(bool).mean()) if len(ok) else None,
        "chunk": chunk,
    }
