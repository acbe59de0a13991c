"""Many episodes in one vector env: the engine behind sweeps, ``coni-gym benchmark`` and
``coni-gym bench sweep``.

An *episode* here is a plain dict: ``task``, ``target`` (a profile name), ``target_kwargs``,
``env_kwargs`` (everything else the env takes: ``r``, ``noise``, ``sim_profile``,
``max_episode_steps``, ``randomize``, ...) and ``seed``. :func:`run_episodes` runs a list of them
for one agent and returns one result per episode, in order: the final ``episode_metrics`` plus
the seed, the agent's episode statistics and ``act_time_ms`` (what
:func:`coni_gym.evaluation.run_episode` returns), or ``{"error": ...}`` for an episode that
raised.

**Batched** (CoNi-MPC and the world MPC without a time budget): episodes that share everything
but their target profile, its parameters and their seed run side by side in one native vector
env (``gym.make_vec(..., target=[...], target_kwargs=[...])``), their QPs solved by one compiled
call (:mod:`agents.coni_mpc.batch`). **One at a time** otherwise (any other agent, real-time
mode): the single env and :func:`coni_gym.evaluation.run_episode`.

**Seeds decide everything.** Either way an episode's numbers depend only on its own settings and
seed, never on the batch it ran in: each row gets its own generator, seeded as the single env
seeds its ``np_random`` and drawn in the single env's order (its per-episode draws, then each
step's sensor noise), so a batched episode reproduces the same episode run alone with
``env.reset(seed=seed)`` (tests compare every metric). The vector env's own ``reset`` draws the
noise of all rows from one generator (DESIGN.md: fast at 4096 envs), so this module drives the
vector env's episode runner directly with the per-row generators.
"""

from __future__ import annotations

import json
import math
import time
import traceback
from collections.abc import Callable
from typing import Any

import numpy as np

#: episodes of one group stepped together at most (more run as further batches)
MAX_BATCH = 32
#: steps of noise drawn per row at once (see :class:`PerEnvNoise`)
NOISE_BLOCK = 100


class PerEnvNoise:
    """A stand-in for the ``np.random.Generator`` that the episode runner draws sensor noise
    from: row ``b``'s draws come from ``gens[b]`` (the row's own generator), in the order and
    the dtype the single env draws them, so a row's noise never depends on the other rows.

    With ``block > 1`` (only where nothing else draws between two steps' noise: no dropout)
    each row's next ``block`` steps of normals are drawn in one call; a generator's stream is
    the same whether its draws come one step at a time or many at once, so the rows are
    unchanged. The first call (the reset's measurement) is always drawn alone."""

    def __init__(self, gens: list[np.random.Generator], block: int = 1) -> None:
        self.gens = gens
        self.active = np.ones(len(gens), dtype=np.bool_)
        self.block = int(block)
        self._buf: np.ndarray | None = None
        self._k = 0
        self._calls = 0

    def standard_normal(self, size: Any = None, dtype: Any = np.float64,
                        out: np.ndarray | None = None) -> np.ndarray:
        if out is None:
            out = np.empty(size, dtype=dtype)
        self._calls += 1
        if self.block > 1 and self._calls > 1:
            if self._buf is None or self._k == self.block or self._buf.dtype != out.dtype:
                if self._buf is not None and self._k != self.block:
                    raise RuntimeError("PerEnvNoise: the noise dtype changed mid-block")
                self._buf = np.empty((len(self.gens), self.block) + out.shape[1:], out.dtype)
                for b in np.flatnonzero(self.active):
                    self.gens[b].standard_normal(dtype=out.dtype, out=self._buf[b])
                self._k = 0
            out[:] = self._buf[:, self._k]
            self._k += 1
            return out
        for b in np.flatnonzero(self.active):
            self.gens[b].standard_normal(dtype=dtype, out=out[b])
        return out

    def random(self, size: Any = None) -> np.ndarray:
        if self.block > 1:
            raise RuntimeError("PerEnvNoise: uniform draws between steps need block = 1")
        n = len(self.gens) if size is None else int(np.prod(size))
        out = np.zeros(n)
        for b in np.flatnonzero(self.active):
            out[b] = self.gens[b].random()
        return out


def _group_key(ep: dict[str, Any]) -> str:
    """What the episodes of one vector env share: all but the target and the seed."""
    return json.dumps([ep["task"], ep.get("env_kwargs", {})], sort_keys=True, default=str)


def _single(episode: dict[str, Any], agent: str, agent_kwargs: dict[str, Any],
            cache: dict[str, Any]) -> dict[str, Any]:
    """One episode in the single env (the env and agent kept for the next episode alike)."""
    from coni_gym.evaluation import build_agent, make_env, run_episode

    key = json.dumps([episode["task"], episode["target"], episode.get("target_kwargs", {}),
                      episode.get("env_kwargs", {})], sort_keys=True, default=str)
    if key not in cache:
        for env, _ in cache.values():
            env.close()
        cache.clear()  # one env/agent alive at a time
        env = make_env(episode["task"], target=episode["target"],
                       target_kwargs=dict(episode.get("target_kwargs") or {}),
                       **dict(episode.get("env_kwargs") or {}))
        cache[key] = (env, build_agent(agent, env, agent_kwargs))
    env, ag = cache[key]
    m = run_episode(env, ag, seed=episode["seed"])
    m.pop("_act_times_ms", None)
    m.pop("_solve_times_ms", None)
    m.pop("_step_times_ms", None)
    return m


def _sensor_source(runner: Any) -> Callable[[int], dict[str, Any]]:
    """Row ``b``'s sensor model, as the single env's ``sensor_model()`` reads it."""
    def source(b: int) -> dict[str, Any]:
        n = runner.noise
        lat = runner.world.latency[b] if runner.started[b] else runner.world.nominal_latency
        return {"noise": {"pos": n.pos, "vel": n.vel, "att": n.att, "gyro": n.gyro},
                "latency_steps": int(lat[0]), "imu_latency_steps": int(lat[1]),
                "dropout": float(runner.sim_profile.dropout)}

    return source


def make_vector_env(episodes: list[dict[str, Any]]) -> Any:
    """The native vector env of episodes of one group (one row each)."""
    import gymnasium as gym

    from coni_gym import ENV_IDS

    ep0 = episodes[0]
    ekw = dict(ep0.get("env_kwargs") or {})
    targets = [ep["target"] for ep in episodes]
    tkws = [dict(ep.get("target_kwargs") or {}) for ep in episodes]
    return gym.make_vec(ENV_IDS[ep0["task"]], num_envs=len(episodes),
                        vectorization_mode="vector_entry_point", target=targets,
                        target_kwargs=tkws, **ekw)


def run_batch(episodes: list[dict[str, Any]], agent: str, agent_kwargs: dict[str, Any],
              ) -> list[dict[str, Any]]:
    """Episodes of one group (:func:`_group_key`) side by side in one vector env, the agent
    batched (:mod:`agents.coni_mpc.batch`). Returns their results in order."""
    from agents.coni_mpc.batch import BATCH_AGENTS

    B = len(episodes)
    venv = make_vector_env(episodes)
    try:
        base = venv.unwrapped
        runner = base.runner
        cls = BATCH_AGENTS[agent]
        kw = dict(agent_kwargs)
        if agent == "world-mpc":
            ag = cls.for_vector_env(venv, sensor_source=_sensor_source(runner), **kw)
        else:
            ag = cls.for_vector_env(venv, **kw)
        seeds = [int(ep["seed"]) for ep in episodes]
        gens = [np.random.default_rng(s) for s in seeds]
        # a row whose episode has ended draws no more; blocks only where no dropout draws
        # come between two steps' noise
        noise = PerEnvNoise(gens, block=NOISE_BLOCK if runner.sensors.dropout <= 0 else 1)
        rows = np.arange(B)
        runner.reset(rows, gens, noise)
        ag.reset(rows, seeds)
        needs_world = agent == "world-mpc"
        active = np.ones(B, dtype=np.bool_)
        results: list[dict[str, Any] | None] = [None] * B
        act_ms: list[list[float]] = [[] for _ in range(B)]
        while active.any():
            # what the single env's info carries that the agents read: the time, the task's
            # own keys (landing: the skids' contact switch, "touchdown"), the world truth for
            # the world-frame MPC
            info = runner.info() if needs_world else {"t": runner.t,
                                                      **runner.task.step_info(rows)}
            t0 = time.perf_counter()
            action = ag.act(runner.obs, info, active)
            share = 1e3 * (time.perf_counter() - t0) / int(active.sum())
            for b in np.flatnonzero(active):
                act_ms[b].append(share)
            noise.active = active
            runner.step(action.astype(np.float64), noise, active)
            ended = np.flatnonzero(active & runner.done)
            for b in ended:
                m = runner.episode_metrics(int(b))
                m["seed"] = seeds[b]
                stats = ag.episode_stats(int(b))
                for k in ("_solve_times_ms", "_step_times_ms"):
                    stats.pop(k, None)
                m.update(stats)
                times = np.asarray(act_ms[b])
                m["act_time_ms"] = {"median": float(np.median(times)),
                                    "p99": float(np.percentile(times, 99))}
                results[b] = m
            active[ended] = False
        return [r if r is not None else {"error": "episode did not end"} for r in results]
    finally:
        venv.close()


def batch_supported(agent: Any, agent_kwargs: dict[str, Any] | None = None) -> bool:
    """Whether ``agent`` runs batched (see the module docstring)."""
    try:
        from agents.coni_mpc.batch import batch_supported as supported
    except ImportError:
        return False
    return supported(agent, agent_kwargs)


def _error(err: BaseException) -> dict[str, Any]:
    return {"error": f"{type(err).__name__}: {err}\n" + traceback.format_exc(limit=4)}


def run_episodes(episodes: list[dict[str, Any]], agent: str,
                 agent_kwargs: dict[str, Any] | None = None, batch: bool | None = None,
                 max_batch: int = MAX_BATCH) -> list[dict[str, Any]]:
    """Run ``episodes`` with ``agent`` (see the module docstring); ``batch``: None batches
    what can be batched, False runs every episode alone. An episode (or a batch) that raises
    gives error results and the others go on."""
    kw = dict(agent_kwargs or {})
    use_batch = batch_supported(agent, kw) if batch is None else bool(batch)
    out: list[dict[str, Any] | None] = [None] * len(episodes)
    if not use_batch:
        cache: dict[str, Any] = {}
        try:
            for i, ep in enumerate(episodes):
                t0, c0 = time.perf_counter(), time.process_time()
                try:
                    out[i] = _single(ep, agent, kw, cache)
                except Exception as err:  # recorded; the others go on
                    out[i] = _error(err)
                out[i]["wall_time_s"] = time.perf_counter() - t0  # type: ignore[index]
                out[i]["cpu_time_s"] = time.process_time() - c0  # type: ignore[index]
        finally:
            for env, _ in cache.values():
                env.close()
        return out  # type: ignore[return-value]
    groups: dict[str, list[int]] = {}
    for i, ep in enumerate(episodes):
        groups.setdefault(_group_key(ep), []).append(i)
    for idx in groups.values():
        for start in range(0, len(idx), max_batch):
            part = idx[start:start + max_batch]
            t0, c0 = time.perf_counter(), time.process_time()
            try:
                res = run_batch([episodes[i] for i in part], agent, kw)
            except Exception as err:  # the whole batch failed: its episodes are errors
                res = [_error(err) for _ in part]
            wall = (time.perf_counter() - t0) / len(part)
            cpu = (time.process_time() - c0) / len(part)
            for i, r in zip(part, res, strict=True):
                r["wall_time_s"], r["cpu_time_s"] = wall, cpu  # the batch's, shared
                out[i] = r
    return out  # type: ignore[return-value]


def pin_threads(n: int = 1) -> None:
    """One thread for numba, BLAS and torch in this process (a Ray worker: the workers are
    the parallelism; more threads each only oversubscribe the cores)."""
    import os

    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, str(n))
    try:
        import numba

        numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))
    except Exception:  # numba's threading layer not started, or pinned already
        pass
    try:
        import sys

        if "torch" in sys.modules:
            sys.modules["torch"].set_num_threads(n)
    except Exception:
        pass


def finite_or_none(x: Any) -> Any:
    return None if isinstance(x, float) and not math.isfinite(x) else x
