"""Benchmarks behind ``coni-gym bench``: ratios and rates measured in one run, never in tests."""

from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np


def bench_env(steps: int = 30000, seed: int = 0, task: str = "hover", repeats: int = 3,
              ) -> dict[str, Any]:
    """Single-env ``env.step`` throughput through ``gym.make`` (its wrappers included), with
    uniform random actions, paper noise and auto-reset on episode end. Best of ``repeats``."""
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
    return {"single_steps_per_s": float(max(rates)), "single_steps_per_s_runs": rates,
            "steps": steps, "episodes_reset": resets // repeats, "task": task, "noise": "paper",
            "actions": "uniform random in [-1, 1]^4"}


def print_progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)
