"""Parameter sweeps on Ray: the paper's (r, v, omega) studies, resumable and fault tolerant.

A sweep file (YAML) names ``task``, ``agent``, ``target``, a ``grid`` (parameter -> list of values,
or ``{start, stop, step}``; swept as a Cartesian product), ``episodes_per_config`` and ``seed``,
plus optional ``fixed`` keyword arguments (``noise``, ``sim_profile``, env or agent options) and
``chunk`` (episodes per Ray task, to amortise the per-task overhead). Unknown keys, an empty grid
or a negative range fail before any work starts.

Results are Parquet part files in the output directory, each written whole by the driver and
renamed into place (a file cut off by ``kill -9`` has no footer), so a killed sweep resumes where
it stopped and loses at most the episodes in flight. An episode that raises is recorded with its
error; the rest go on. Ray retries crashed workers.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from coni_gym.config import from_dict, load_yaml

GRID_KEYS = ("r", "v", "omega")  # swept parameters; others go in ``fixed``
FIXED_KEYS = ("noise", "sim_profile", "target_kwargs", "env_kwargs", "agent_kwargs",
              "max_episode_steps")
METRICS = ("mean_tracking_error", "mean_tracking_error_true", "failed", "success", "steps",
           "termination_reason", "control_effort")


@dataclass
class SweepConfig:
    task: str = "hover"
    agent: str = "coni-mpc"
    target: str = "circle"
    grid: dict[str, Any] = field(default_factory=dict)
    episodes_per_config: int = 1
    seed: int = 0
    fixed: dict[str, Any] = field(default_factory=dict)
    chunk: int = 8
    name: str = ""

    def validate(self) -> None:
        from agents import AGENT_NAMES
        from coni_gym.evaluation import TASK_NAMES
        from coni_gym.targets import PROFILE_NAMES

        if self.task not in TASK_NAMES:
            raise ValueError(f"sweep: unknown task {self.task!r}; valid: {', '.join(TASK_NAMES)}")
        if self.agent not in AGENT_NAMES and not self.agent.endswith(".zip"):
            raise ValueError(f"sweep: unknown agent {self.agent!r}; valid: "
                             f"{', '.join(AGENT_NAMES)} or a model.zip path")
        if self.target not in PROFILE_NAMES or self.target == "scripted":
            raise ValueError(f"sweep: unknown target {self.target!r}; valid: "
                             f"{', '.join(p for p in PROFILE_NAMES if p != 'scripted')}")
        if not self.grid:
            raise ValueError("sweep: the grid is empty; give at least one of r, v, omega")
        bad = sorted(set(self.grid) - set(GRID_KEYS))
        if bad:
            raise ValueError(f"sweep: unknown grid key(s) {bad}; valid: {list(GRID_KEYS)}")
        bad = sorted(set(self.fixed) - set(FIXED_KEYS))
        if bad:
            raise ValueError(f"sweep: unknown fixed key(s) {bad}; valid: {list(FIXED_KEYS)}")
        for k, spec in self.grid.items():
            vals = expand_values(k, spec)
            if not vals:
                raise ValueError(f"sweep: grid {k!r} has no values")
            if k == "r" and min(vals) < 0:
                raise ValueError(f"sweep: grid 'r' must be >= 0, got {min(vals)}")
            if k in ("v",) and min(vals) < 0:
                raise ValueError(f"sweep: grid {k!r} must be >= 0, got {min(vals)}")
        if self.episodes_per_config < 1 or self.chunk < 1:
            raise ValueError("sweep: episodes_per_config and chunk must be >= 1")


def expand_values(key: str, spec: Any) -> list[float]:
    """A grid entry: a list of numbers, or ``{start, stop, step}`` (stop included)."""
    if isinstance(spec, dict):
        if set(spec) != {"start", "stop", "step"}:
            raise ValueError(f"sweep: grid {key!r} as a mapping needs exactly start, stop, step; "
                             f"got {sorted(spec)}")
        a, b, s = (float(spec[k]) for k in ("start", "stop", "step"))
        if s <= 0 or b < a:
            raise ValueError(f"sweep: grid {key!r} needs step > 0 and stop >= start")
        n = int(math.floor((b - a) / s + 1e-9)) + 1
        return [round(a + i * s, 10) for i in range(n)]
    if not isinstance(spec, list | tuple):
        raise ValueError(f"sweep: grid {key!r} must be a list or {{start, stop, step}}")
    out = []
    for v in spec:
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise ValueError(f"sweep: grid {key!r} has a non-numeric value {v!r}")
        out.append(float(v))
    return out


def load_sweep(path: str | Path) -> SweepConfig:
    cfg = from_dict(SweepConfig, load_yaml(path), where=str(path))
    if not cfg.name:
        cfg.name = Path(path).stem
    return cfg


def episode_specs(cfg: SweepConfig) -> list[dict[str, Any]]:
    """Every episode of the sweep, each with a stable id (the resume key)."""
    keys = list(cfg.grid)
    values = [expand_values(k, cfg.grid[k]) for k in keys]
    specs = []
    for ci, combo in enumerate(itertools.product(*values)):
        params = dict(zip(keys, combo, strict=True))
        for e in range(cfg.episodes_per_config):
            seed = cfg.seed + e
            spec = {"task": cfg.task, "agent": cfg.agent, "target": cfg.target, **params,
                    "episode": e, "seed": seed, "config_index": ci}
            key = json.dumps({k: spec[k] for k in ("task", "agent", "target", *keys, "seed")},
                             sort_keys=True)
            spec["id"] = hashlib.sha1(key.encode()).hexdigest()[:16]
            specs.append(spec)
    return specs


def run_specs(specs: list[dict[str, Any]], fixed: dict[str, Any]) -> list[dict[str, Any]]:
    """Run episodes (in a Ray worker, or here); an episode that raises becomes an error row."""
    from agents import make_agent
    from coni_gym.evaluation import make_env, run_episode

    rows = []
    cache: dict[str, Any] = {}
    for spec in specs:
        t0 = time.perf_counter()
        row = {**spec, **{m: None for m in METRICS}, "error": None, "solve_median_ms": None}
        try:
            tkw = dict(fixed.get("target_kwargs", {}))
            for k in ("v", "omega"):
                if k in spec:
                    tkw[k] = spec[k]
            ekw = dict(fixed.get("env_kwargs", {}))
            if "r" in spec:
                ekw["r"] = spec["r"]
            if fixed.get("max_episode_steps"):
                ekw["max_episode_steps"] = fixed["max_episode_steps"]
            key = json.dumps([spec["task"], spec["agent"], spec["target"], tkw, ekw],
                             sort_keys=True)
            if key not in cache:
                env = make_env(spec["task"], target=spec["target"], target_kwargs=tkw,
                               noise=fixed.get("noise", "paper"),
                               sim_profile=fixed.get("sim_profile", "ideal"), **ekw)
                cache.clear()  # one env/agent alive at a time
                cache[key] = (env, make_agent(spec["agent"], env,
                                              **fixed.get("agent_kwargs", {})))
            env, agent = cache[key]
            m = run_episode(env, agent, seed=spec["seed"])
            for k in METRICS:
                row[k] = m[k]
            if "solve_time_ms" in m:
                row["solve_median_ms"] = m["solve_time_ms"]["median"]
        except Exception as err:  # noqa: BLE001 - recorded, the sweep goes on
            row["error"] = f"{type(err).__name__}: {err}\n" + traceback.format_exc(limit=4)
        row["wall_s"] = time.perf_counter() - t0
        rows.append(row)
    return rows


def _done_ids(out: Path) -> set[str]:
    import pyarrow.parquet as pq

    ids: set[str] = set()
    for part in sorted(out.glob("part-*.parquet")):
        ids.update(pq.read_table(part, columns=["id"]).column("id").to_pylist())
    return ids


def _write_part(out: Path, rows: list[dict[str, Any]]) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    name = f"part-{time.time_ns():020d}-{os.getpid()}.parquet"
    tmp = out / f".{name}.tmp"
    pq.write_table(pa.Table.from_pylist(rows), tmp)
    os.replace(tmp, out / name)  # whole or not at all
    return out / name


def run_sweep(cfg: SweepConfig, out: str | Path, address: str | None = None,
              num_cpus: int | None = None, progress: bool = True,
              max_in_flight: int | None = None) -> dict[str, Any]:
    """Run (or resume) a sweep into ``out``; returns counts and timing."""
    import ray
    from tqdm import tqdm

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "sweep.json").write_text(json.dumps({"config": cfg.__dict__}, indent=1, default=str))
    for stale in out.glob(".part-*.tmp"):  # a write cut off by a kill: its rows rerun
        stale.unlink()
    specs = episode_specs(cfg)
    done = _done_ids(out)
    todo = [s for s in specs if s["id"] not in done]
    chunks = [todo[i:i + cfg.chunk] for i in range(0, len(todo), cfg.chunk)]
    t0 = time.perf_counter()
    if chunks:
        if not ray.is_initialized():
            ray.init(address=address, num_cpus=num_cpus if address is None else None,
                     include_dashboard=False, log_to_driver=False, configure_logging=False,
                     runtime_env={"env_vars": {"PYTHONWARNINGS": "ignore"}})
        remote = ray.remote(max_retries=3, retry_exceptions=False)(run_specs)
        workers = int(ray.cluster_resources().get("CPU", 1))
        limit = max_in_flight or 2 * workers
        fixed = dict(cfg.fixed)
        pending: dict[Any, int] = {}
        it = iter(chunks)
        bar = tqdm(total=len(todo), unit="ep", file=sys.stderr, disable=not progress,
                   desc=f"sweep {cfg.name or cfg.task}")
        for chunk in itertools.islice(it, limit):
            pending[remote.remote(chunk, fixed)] = len(chunk)
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                pending.pop(ref)
                rows = ray.get(ref)
                _write_part(out, rows)
                bar.update(len(rows))
                nxt = next(it, None)
                if nxt is not None:
                    pending[remote.remote(nxt, fixed)] = len(nxt)
        bar.close()
    wall = time.perf_counter() - t0
    return {"episodes_total": len(specs), "episodes_run": len(todo),
            "episodes_skipped": len(specs) - len(todo), "wall_s": wall,
            "episodes_per_min": 60.0 * len(todo) / wall if todo and wall > 0 else None,
            "out": str(out)}


def read_results(out: str | Path) -> Any:
    """All result rows of a sweep directory as a pandas DataFrame."""
    import pandas as pd
    import pyarrow.parquet as pq

    parts = sorted(Path(out).glob("part-*.parquet"))
    if not parts:
        raise FileNotFoundError(f"no results (part-*.parquet) in {out}")
    return pd.concat([pq.read_table(p).to_pandas() for p in parts], ignore_index=True)


def summarise(df: Any) -> dict[str, Any]:
    ok = df[df["error"].isna()]
    return {"episodes": int(len(df)), "errors": int(df["error"].notna().sum()),
            "mean_tracking_error": float(np.nanmean(ok["mean_tracking_error"].astype(float))),
            "failure_rate": float(np.mean(ok["failed"].astype(bool))) if len(ok) else None}
