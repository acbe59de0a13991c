"""Parameter sweeps on Ray: the paper's (r, v, omega) studies, resumable and fault tolerant.

A sweep file (YAML) names ``task``, ``agent``, ``target``, a ``grid`` (parameter -> list of values,
or ``{start, stop, step}``; swept as a Cartesian product), ``episodes_per_config`` and ``seed``,
plus optional ``fixed`` keyword arguments (``noise``, ``sim_profile``, ``target_kwargs``,
``env_kwargs``, ``max_episode_steps``), ``agent_kwargs`` (the agent's options) and the execution
settings ``chunk`` (episodes per Ray task) and ``name``. See ``docs/cli.md`` for every field and
its accepted range.

Checked before any work starts (and before Ray starts): unknown keys, non-finite or out-of-range
numbers, duplicate grid values, a grid of more than :data:`MAX_VALUES_PER_AXIS` values per
parameter or :data:`MAX_EPISODES` episodes in all; then one env for every distinct value of each
swept parameter and one agent are built and stepped in this process, so bad ``fixed`` values
(noise, env or agent options, a missing ``.zip``) fail here with a clear message.

A sweep's identity is the hash of its definition (everything but ``name`` and ``chunk``, which
change no row), recorded in ``OUT/sweep.json`` when the directory is first used and never
rewritten: a resume with another definition is refused, naming the differences. The directory is
locked (``fcntl.flock`` on ``OUT/.sweep.lock``) while a sweep writes it, so a second sweep into it
fails at once.

Results are Parquet part files in the output directory, each written whole by the driver and
renamed into place (a file cut off by ``kill -9`` has no footer), so a killed sweep resumes where
it stopped and loses at most the rows not yet written (at most :data:`FLUSH_SECONDS` of work or
one part). Parts hold many rows: about ``episodes / MAX_PARTS`` each, at least one chunk. An
episode that raises is recorded with its error and counts as not done: a resume runs it again.
Rows are unique by ``id``; :func:`read_results` keeps one row per id (a success over an error,
then the newest). Ray retries crashed workers.

Every row depends only on its own seed and parameters: the only wall-clock columns have ``time``
in their names (``wall_time_s``, ``act_time_median_ms``, ``solve_time_median_ms``).
"""

from __future__ import annotations

import fcntl
import hashlib
import itertools
import json
import math
import os
import socket
import sys
import time
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from coni_gym.config import (
    SEED_MAX,
    ConfigError,
    from_dict,
    load_yaml,
    num,
    one_line,
    output_dir,
)

GRID_KEYS = ("r", "v", "omega")  # swept parameters; others go in ``fixed``
FIXED_KEYS = ("noise", "sim_profile", "target_kwargs", "env_kwargs", "agent_kwargs",
              "max_episode_steps")
#: keys of ``fixed.env_kwargs`` that have their own place in a sweep file
RESERVED_ENV_KWARGS = ("r", "target", "target_kwargs", "noise", "sim_profile",
                       "max_episode_steps")
METRICS = ("mean_tracking_error", "mean_tracking_error_true", "failed", "success", "steps",
           "termination_reason", "control_effort")
MAX_VALUES_PER_AXIS = 1_000  # values of one swept parameter
MAX_EPISODES = 200_000  # configurations x episodes_per_config
MAX_PARTS = 200  # a sweep writes about this many Parquet parts (more if it runs long)
FLUSH_SECONDS = 30.0  # buffered rows are written at least this often
CONNECT_TIMEOUT_S = 10.0  # to reach a Ray cluster's address


class SweepError(ConfigError):
    """A sweep that cannot run as asked (bad settings, a locked or foreign output directory, an
    unreachable cluster); ``arg`` names the command-line argument at fault."""


@dataclass
class SweepConfig:
    task: str = "hover"
    agent: str = "coni-mpc"
    target: str = "circle"
    grid: dict[str, Any] = field(default_factory=dict)
    episodes_per_config: int = num(1, ge=1, le=10_000, integer=True)
    seed: int = num(0, ge=0, le=SEED_MAX, integer=True)
    fixed: dict[str, Any] = field(default_factory=dict)
    agent_kwargs: dict[str, Any] = field(default_factory=dict)
    chunk: int = num(32, ge=1, le=10_000, integer=True)
    name: str = ""

    def validate(self) -> None:
        from coni_gym.evaluation import TASK_NAMES, check_agent_spec
        from coni_gym.targets import PROFILE_NAMES

        if self.task not in TASK_NAMES:
            raise SweepError(f"sweep: unknown task {self.task!r}; valid: {', '.join(TASK_NAMES)}")
        if not isinstance(self.agent, str):
            raise SweepError(f"sweep: 'agent' must be a string, got {self.agent!r}")
        if self.target not in PROFILE_NAMES or self.target == "scripted":
            raise SweepError(f"sweep: unknown target {self.target!r}; valid: "
                             f"{', '.join(p for p in PROFILE_NAMES if p != 'scripted')}")
        if not isinstance(self.grid, dict) or not self.grid:
            raise SweepError("sweep: the grid is empty; give at least one of r, v, omega")
        bad = sorted(str(k) for k in set(self.grid) - set(GRID_KEYS))
        if bad:
            raise SweepError(f"sweep: unknown grid key(s) {bad}; valid: {list(GRID_KEYS)}")
        self._validate_fixed()
        check_agent_spec(self.agent, self.all_agent_kwargs(), what="sweep: agent")
        counts = {k: _count_values(k, spec) for k, spec in self.grid.items()}
        configs = math.prod(counts.values())
        total = configs * self.episodes_per_config
        if total > MAX_EPISODES:
            raise SweepError(
                f"sweep: the grid has {configs:,} configurations "
                f"({' x '.join(f'{n} {k}' for k, n in counts.items())}) x "
                f"{self.episodes_per_config} episodes = {total:,} episodes; at most "
                f"{MAX_EPISODES:,} per sweep (split it into several sweeps)")
        for k, spec in self.grid.items():
            vals = expand_values(k, spec)
            if k in ("r", "v") and min(vals) < 0:
                raise SweepError(f"sweep: grid {k!r} must be >= 0, got {min(vals)}")
        if self.seed + self.episodes_per_config - 1 > SEED_MAX:
            raise SweepError(f"sweep: seed + episodes_per_config - 1 must be <= {SEED_MAX}")

    def _validate_fixed(self) -> None:
        if not isinstance(self.fixed, dict):
            raise SweepError(f"sweep: 'fixed' must be a mapping, got {self.fixed!r}")
        bad = sorted(str(k) for k in set(self.fixed) - set(FIXED_KEYS))
        if bad:
            raise SweepError(f"sweep: unknown fixed key(s) {bad}; valid: {list(FIXED_KEYS)}")
        for k in ("target_kwargs", "env_kwargs", "agent_kwargs"):
            if k in self.fixed and not isinstance(self.fixed[k], dict):
                raise SweepError(f"sweep: fixed.{k} must be a mapping, got {self.fixed[k]!r}")
        if self.fixed.get("agent_kwargs") and self.agent_kwargs:
            raise SweepError("sweep: give the agent's options once, as agent_kwargs (not also "
                             "as fixed.agent_kwargs)")
        mes = self.fixed.get("max_episode_steps")
        if mes is not None and (isinstance(mes, bool) or not isinstance(mes, int)
                                or not 1 <= mes <= 1_000_000):
            raise SweepError(f"sweep: fixed.max_episode_steps = {mes!r}; accepted: an integer "
                             "in [1, 1000000] or null")
        for k in ("noise", "sim_profile"):
            if k in self.fixed and not isinstance(self.fixed[k], str | dict):
                raise SweepError(f"sweep: fixed.{k} must be a name or a mapping, got "
                                 f"{self.fixed[k]!r}")
        clash = sorted(set(self.fixed.get("env_kwargs", {})) & set(RESERVED_ENV_KWARGS))
        if clash:
            raise SweepError(f"sweep: fixed.env_kwargs may not set {clash}: use the grid (r), "
                             "the top-level target, or fixed.target_kwargs / noise / "
                             "sim_profile / max_episode_steps")
        swept = sorted(set(self.fixed.get("target_kwargs", {})) & set(self.grid))
        if swept:
            raise SweepError(f"sweep: fixed.target_kwargs sets {swept}, which the grid sweeps")

    def all_agent_kwargs(self) -> dict[str, Any]:
        return {**self.fixed.get("agent_kwargs", {}), **self.agent_kwargs}

    def run_settings(self) -> dict[str, Any]:
        """What every episode gets besides its grid values (``fixed`` plus the agent options)."""
        out = {k: v for k, v in self.fixed.items() if k != "agent_kwargs"}
        out["agent_kwargs"] = self.all_agent_kwargs()
        return out


def _number(key: str, name: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise SweepError(f"sweep: grid {key!r}: {name} must be a finite number, got {v!r}")
    return float(v)


def _count_values(key: str, spec: Any) -> int:
    """How many values a grid entry has, computed without building them."""
    if isinstance(spec, dict):
        if set(spec) != {"start", "stop", "step"}:
            raise SweepError(f"sweep: grid {key!r} as a mapping needs exactly start, stop, step; "
                             f"got {sorted(map(str, spec))}")
        a, b, s = (_number(key, k, spec[k]) for k in ("start", "stop", "step"))
        if s <= 0 or b < a:
            raise SweepError(f"sweep: grid {key!r} needs step > 0 and stop >= start, got "
                             f"start {a:g}, stop {b:g}, step {s:g}")
        n = (b - a) / s + 1
        if not math.isfinite(n) or n > MAX_VALUES_PER_AXIS:
            raise SweepError(f"sweep: grid {key!r} from {a:g} to {b:g} by {s:g} gives "
                             f"{n:.3g} values; at most {MAX_VALUES_PER_AXIS} per parameter")
        return int(math.floor((b - a) / s + 1e-9)) + 1
    if not isinstance(spec, list | tuple):
        raise SweepError(f"sweep: grid {key!r} must be a list or {{start, stop, step}}, got "
                         f"{spec!r}")
    if len(spec) > MAX_VALUES_PER_AXIS:
        raise SweepError(f"sweep: grid {key!r} lists {len(spec)} values; at most "
                         f"{MAX_VALUES_PER_AXIS} per parameter")
    if not spec:
        raise SweepError(f"sweep: grid {key!r} has no values")
    return len(spec)


def expand_values(key: str, spec: Any) -> list[float]:
    """A grid entry: a list of numbers, or ``{start, stop, step}`` (stop included). The number
    of values is checked before any is built; a value given twice is an error."""
    n = _count_values(key, spec)
    if isinstance(spec, dict):
        a, s = float(spec["start"]), float(spec["step"])
        out = [round(a + i * s, 10) for i in range(n)]
    else:
        out = [_number(key, "each value", v) for v in spec]
    seen: set[float] = set()
    for v in out:
        if v in seen:
            raise SweepError(f"sweep: grid {key!r} has the value {v:g} more than once" +
                             (" (the step is too small)" if isinstance(spec, dict) else ""))
        seen.add(v)
    return out


def load_sweep(path: str | Path) -> SweepConfig:
    cfg = from_dict(SweepConfig, load_yaml(path), where=str(path))
    if not cfg.name:
        cfg.name = Path(path).stem
    return cfg


# -- identity ------------------------------------------------------------------------------
def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)


def sweep_definition(cfg: SweepConfig) -> dict[str, Any]:
    """Everything that decides a sweep's rows (all but ``name`` and ``chunk``), as plain JSON."""
    defn = {"task": cfg.task, "agent": cfg.agent, "target": cfg.target,
            "grid": {k: expand_values(k, cfg.grid[k]) for k in cfg.grid},
            "grid_order": list(cfg.grid), "episodes_per_config": cfg.episodes_per_config,
            "seed": cfg.seed, "fixed": {k: v for k, v in cfg.fixed.items() if k != "agent_kwargs"},
            "agent_kwargs": cfg.all_agent_kwargs()}
    return json.loads(_canonical(defn))


def sweep_hash(cfg_or_definition: SweepConfig | dict[str, Any]) -> str:
    """The sweep's identity: 16 hex digits of the sha256 of its canonical definition."""
    d = cfg_or_definition if isinstance(cfg_or_definition, dict) else \
        sweep_definition(cfg_or_definition)
    return hashlib.sha256(_canonical(d).encode()).hexdigest()[:16]


def _short(v: Any) -> str:
    s = "(absent)" if v is _ABSENT else json.dumps(v, default=str)
    return s if len(s) <= 60 else s[:57] + "..."


_ABSENT = object()


def definition_diff(old: dict[str, Any], new: dict[str, Any], prefix: str = "") -> list[str]:
    """``key: old -> new`` for each (dotted) key where two definitions differ."""
    out = []
    for k in sorted(set(old) | set(new), key=str):
        a, b = old.get(k, _ABSENT), new.get(k, _ABSENT)
        if a == b:
            continue
        name = f"{prefix}{k}"
        if isinstance(a, dict) and isinstance(b, dict):
            out += definition_diff(a, b, prefix=f"{name}.")
        else:
            out.append(f"{name}: {_short(a)} -> {_short(b)}")
    return out


def _check_identity(out: Path, cfg: SweepConfig) -> bool:
    """Refuse ``out`` when its ``sweep.json`` records another definition (or cannot be read, or
    is missing beside result parts). Returns whether ``sweep.json`` is still to be written."""
    defn, h = sweep_definition(cfg), sweep_hash(cfg)
    meta_path = out / "sweep.json"
    if not meta_path.exists():
        if any(out.glob("part-*.parquet")):
            raise SweepError(f"{out} holds result parts but no sweep.json, so they cannot be "
                             "matched to this definition; use another --out", arg="--out")
        return True
    try:
        meta = json.loads(meta_path.read_text())
        old = meta.get("definition")
        if old is None:  # written by an earlier coni-gym: its config, without a hash
            old = sweep_definition(from_dict(SweepConfig, meta["config"], where=str(meta_path)))
    except (ValueError, TypeError, KeyError, AttributeError) as err:
        raise SweepError(f"{meta_path} cannot be read ({type(err).__name__}: {one_line(err)}), "
                         f"so the rows in {out} cannot be matched to a definition; use another "
                         "--out", arg="--out") from None
    if old != defn:
        diff = "; ".join(definition_diff(old, defn))
        raise SweepError(f"{out} holds the rows of another sweep definition ({sweep_hash(old)}; "
                         f"this one is {h}): {diff} (recorded -> given). Resume with the "
                         "recorded definition or use another --out", arg="--out")
    return meta.get("definition") is None  # an earlier coni-gym's file: add the hash


def _write_identity(out: Path, cfg: SweepConfig) -> None:
    from coni_gym import __version__

    meta = {"sweep_id": sweep_hash(cfg), "definition": sweep_definition(cfg), "name": cfg.name,
            "chunk": cfg.chunk, "created_with": f"coni-gym {__version__}",
            "config": {**cfg.__dict__}}
    tmp = out / ".sweep.json.tmp"
    tmp.write_text(json.dumps(meta, indent=1, default=str))
    os.replace(tmp, out / "sweep.json")


class _DirLock:
    """An exclusive ``flock`` on ``out/.sweep.lock`` for as long as a sweep writes ``out``."""

    def __init__(self, out: Path) -> None:
        self.path = out / ".sweep.lock"
        self.f: Any = None

    def __enter__(self) -> _DirLock:
        f = open(self.path, "a+")  # held until __exit__
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.seek(0)
            holder = one_line(f.read()) or "unknown process"
            f.close()
            raise SweepError(f"another sweep ({holder}) is writing {self.path.parent}; wait for "
                             "it to finish or use another --out", arg="--out") from None
        f.seek(0)
        f.truncate()
        f.write(f"pid {os.getpid()} on {socket.gethostname()}\n")
        f.flush()
        self.f = f
        return self

    def __exit__(self, *exc: Any) -> None:
        self.f.seek(0)
        self.f.truncate()
        fcntl.flock(self.f, fcntl.LOCK_UN)
        self.f.close()


# -- episodes ---------------------------------------------------------------------------------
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


def _spec_env(spec: dict[str, Any], fixed: dict[str, Any]) -> Any:
    from coni_gym.evaluation import make_env

    ekw = dict(fixed.get("env_kwargs", {}))
    if fixed.get("max_episode_steps"):
        ekw["max_episode_steps"] = fixed["max_episode_steps"]
    return make_env(spec["task"], r=spec.get("r"), v=spec.get("v"), omega=spec.get("omega"),
                    target=spec["target"], target_kwargs=fixed.get("target_kwargs", {}),
                    noise=fixed.get("noise"),
                    sim_profile=fixed.get("sim_profile", "ideal"), **ekw)


def spec_episode(spec: dict[str, Any], fixed: dict[str, Any]) -> dict[str, Any]:
    """A sweep row's episode as :mod:`coni_gym.experiments.batch` runs it (the settings
    :func:`_spec_env` builds the env from: ``fixed`` plus the row's grid values)."""
    from coni_gym.evaluation import split_rvo

    ekw = dict(fixed.get("env_kwargs", {}))
    if fixed.get("max_episode_steps"):
        ekw["max_episode_steps"] = fixed["max_episode_steps"]
    ekw, tkw = split_rvo(spec.get("r"), spec.get("v"), spec.get("omega"),
                         fixed.get("target_kwargs", {}), ekw)
    ekw["noise"] = fixed.get("noise", "paper")
    ekw["sim_profile"] = fixed.get("sim_profile", "ideal")
    return {"task": spec["task"], "target": spec["target"], "target_kwargs": tkw,
            "env_kwargs": ekw, "seed": spec["seed"]}


def run_specs(specs: list[dict[str, Any]], fixed: dict[str, Any]) -> list[dict[str, Any]]:
    """Run episodes (in a Ray worker, or here); an episode that raises becomes an error row.

    CoNi-MPC and the world MPC (without a time budget) run batched: the chunk's episodes of one
    range r share a vector env and one compiled solve per step; every row is the number it would
    be alone (:mod:`coni_gym.experiments.batch`)."""
    from coni_gym.experiments.batch import pin_threads, run_episodes

    pin_threads()
    rows = []
    episodes: list[dict[str, Any] | None] = []
    errors: dict[int, str] = {}
    for i, spec in enumerate(specs):
        try:
            episodes.append(spec_episode(spec, fixed))
        except Exception as err:  # a bad value: recorded, the others go on
            episodes.append(None)
            errors[i] = f"{type(err).__name__}: {err}\n" + traceback.format_exc(limit=4)
    good = [ep for ep in episodes if ep is not None]
    results = iter(run_episodes(good, specs[0]["agent"], fixed.get("agent_kwargs"))
                   if good else [])
    for i, spec in enumerate(specs):
        row = {**spec, **{m: None for m in METRICS}, "error": None,
               "solve_time_median_ms": None, "act_time_median_ms": None, "wall_time_s": None,
               "cpu_time_s": None}
        if i in errors:
            row["error"] = errors[i]
        else:
            m = next(results)
            row["wall_time_s"] = m.get("wall_time_s")
            row["cpu_time_s"] = m.get("cpu_time_s")
            if m.get("error") is not None:
                row["error"] = m["error"]
            else:
                for k in METRICS:
                    row[k] = m[k]
                row["act_time_median_ms"] = m["act_time_ms"]["median"]
                if "solve_time_ms" in m:
                    row["solve_time_median_ms"] = m["solve_time_ms"]["median"]
        rows.append(row)
    return rows


def preflight(cfg: SweepConfig) -> None:
    """Build, in this process, the env of every distinct value of each swept parameter (the
    others at their first value) and, on the first, the agent, and run one step: bad settings
    fail here, before any worker starts, naming the configuration."""
    from coni_gym.evaluation import build_agent

    fixed = cfg.run_settings()
    grid = {k: expand_values(k, cfg.grid[k]) for k in cfg.grid}
    first = {k: vals[0] for k, vals in grid.items()}
    combos = [first] + [{**first, k: v} for k, vals in grid.items() for v in vals[1:]]
    for i, params in enumerate(combos):
        spec = {"task": cfg.task, "agent": cfg.agent, "target": cfg.target, **params}
        where = ", ".join(f"{k} = {v:g}" for k, v in params.items())
        env = None
        try:
            env = _spec_env(spec, fixed)
            if i == 0:
                agent = build_agent(cfg.agent, env, fixed["agent_kwargs"], what="agent")
                obs, info = env.reset(seed=cfg.seed)
                agent.reset(seed=cfg.seed)
                env.step(agent.act(obs, info))
        except Exception as err:  # any failure here is the sweep file's
            raise SweepError(f"sweep {cfg.name or cfg.task}: cannot run the episode at {where}: "
                             f"{type(err).__name__}: {one_line(err)}", arg="config") from None
        finally:
            if env is not None:
                env.close()


def make_chunks(specs: list[dict[str, Any]], size: int) -> list[list[dict[str, Any]]]:
    """The specs in chunks of at most ``size`` episodes of one range ``r`` each (specs grouped
    by r in order of first appearance, each group cut into equal parts): a chunk's episodes
    then share one vector env when they run batched. The chunking changes no row, only how
    episodes are grouped for execution."""
    groups: dict[Any, list[dict[str, Any]]] = {}
    for spec in specs:
        groups.setdefault(spec.get("r"), []).append(spec)
    out = []
    for g in groups.values():
        k = math.ceil(len(g) / size)
        bounds = [round(i * len(g) / k) for i in range(k + 1)]
        out += [g[a:b] for a, b in itertools.pairwise(bounds)]
    return out


def _done_ids(out: Path) -> set[str]:
    """Ids with a row that has no error (an error row is not done: a resume reruns it)."""
    import pyarrow.parquet as pq

    ids: set[str] = set()
    for part in sorted(out.glob("part-*.parquet")):
        t = pq.read_table(part, columns=["id", "error"]).to_pydict()
        ids.update(i for i, e in zip(t["id"], t["error"], strict=True) if e is None)
    return ids


def _write_part(out: Path, rows: list[dict[str, Any]]) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    name = f"part-{time.time_ns():020d}-{os.getpid()}.parquet"
    tmp = out / f".{name}.tmp"
    pq.write_table(pa.Table.from_pylist(rows), tmp)
    os.replace(tmp, out / name)  # whole or not at all
    return out / name


# -- Ray --------------------------------------------------------------------------------------
def check_address_syntax(address: str | None) -> tuple[str, int] | None:
    """``(host, port)`` of a Ray cluster's address, None for ``auto``, ``local`` or no address;
    a :class:`SweepError` naming ``--address`` for anything else (checked before any work)."""
    if address is None or address in ("auto", "local"):
        return None
    hostport = address.removeprefix("ray://")
    host, sep, port = hostport.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise SweepError(f"{address!r} is not HOST:PORT, ray://HOST:PORT, auto or local",
                         arg="--address")
    return host, int(port)


def check_address(address: str, timeout: float = CONNECT_TIMEOUT_S) -> None:
    """Fail fast (within ``timeout``) when a Ray cluster's address cannot be reached."""
    hostport = check_address_syntax(address)
    if hostport is None:
        return
    host, port = hostport
    try:
        with socket.create_connection((host.strip("[]"), port), timeout=timeout):
            pass
    except OSError as err:
        raise SweepError(f"cannot reach a Ray cluster at {address} within {timeout:g} s: "
                         f"{err.strerror or type(err).__name__}", arg="--address") from None


#: one thread per worker process for numba, BLAS and torch: the workers are the parallelism
#: (at 1024 envs under load numba's parallel build ran 4x slower with 2 threads than with 1)
WORKER_THREADS = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                  "MKL_NUM_THREADS": "1"}


def worker_env(extra_paths: list[str] | tuple[str, ...] = ()) -> dict[str, str]:
    """Environment variables of the Ray workers: pinned threads, the solver cache, and a
    ``PYTHONPATH`` that imports this very coni-gym (and ``extra_paths``, e.g. the folder of a
    ``module:attr`` agent) whatever the driver's working directory."""
    import coni_gym

    root = str(Path(coni_gym.__file__).resolve().parents[1])
    paths = [*extra_paths, root, *filter(None, os.environ.get("PYTHONPATH", "").split(os.pathsep))]
    env = {"PYTHONWARNINGS": "ignore", **WORKER_THREADS,
           "PYTHONPATH": os.pathsep.join(dict.fromkeys(str(p) for p in paths))}
    if os.environ.get("CONI_GYM_CACHE"):
        env["CONI_GYM_CACHE"] = os.environ["CONI_GYM_CACHE"]
    return env


def _init_ray(address: str | None, num_cpus: int | None,
              extra_paths: list[str] | tuple[str, ...] = ()) -> None:
    import ray

    if ray.is_initialized():
        return
    if address is not None or os.environ.get("RAY_ADDRESS"):
        check_address(address or os.environ["RAY_ADDRESS"])
    try:
        ray.init(address=address, num_cpus=num_cpus if address is None else None,
                 include_dashboard=False, log_to_driver=False, configure_logging=False,
                 runtime_env={"env_vars": worker_env(extra_paths)})
    except Exception as err:  # whatever Ray raises: reported as one line
        raise SweepError(f"cannot start or join Ray ({address or 'local'}): "
                         f"{type(err).__name__}: {one_line(err)}", arg="--address") from None


def _error_rows(specs: list[dict[str, Any]], err: BaseException) -> list[dict[str, Any]]:
    """Rows for episodes whose whole Ray task failed (a worker that crashed, after retries)."""
    msg = f"{type(err).__name__}: {one_line(err)[:2000]}"
    return [{**s, **{m: None for m in METRICS}, "error": msg, "solve_time_median_ms": None,
             "act_time_median_ms": None, "wall_time_s": None, "cpu_time_s": None}
            for s in specs]


def _results_ray(chunks: list[list[dict[str, Any]]], fixed: dict[str, Any], runner: Callable,
                 max_in_flight: int | None, extra_paths: list[str] | tuple[str, ...] = (),
                 ) -> Iterator[list[dict[str, Any]]]:
    """Run ``runner(chunk, fixed)`` on Ray for each chunk, at most ``max_in_flight`` (default:
    twice the cluster's CPUs) at a time; yields each chunk's rows as they come. ``extra_paths``:
    folders the workers must import from besides coni-gym's (given to the tasks as their own
    runtime environment, so they hold also in a Ray instance started before)."""
    import ray

    opts: dict[str, Any] = {"max_retries": 3, "retry_exceptions": False}
    if extra_paths:
        opts["runtime_env"] = {"env_vars": worker_env(extra_paths)}
    remote = ray.remote(**opts)(runner)
    workers = int(ray.cluster_resources().get("CPU", 1))
    limit = max_in_flight or 2 * workers
    it = iter(chunks)
    pending = {remote.remote(c, fixed): c for c in itertools.islice(it, limit)}
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                chunk = pending.pop(ref)
                try:
                    rows = ray.get(ref)
                except Exception as err:  # the task itself failed: its episodes are errors
                    rows = _error_rows(chunk, err)
                yield rows
                nxt = next(it, None)
                if nxt is not None:
                    pending[remote.remote(nxt, fixed)] = nxt
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)


def run_sweep(cfg: SweepConfig, out: str | Path, address: str | None = None,
              num_cpus: int | None = None, progress: bool = True,
              max_in_flight: int | None = None, executor: str = "ray",
              runner: Callable[[list[dict[str, Any]], dict[str, Any]], list[dict[str, Any]]]
              | None = None) -> dict[str, Any]:
    """Run (or resume) a sweep into ``out``; returns counts (``errors``: rows of this run that
    raised) and timing. ``executor="inline"`` runs the episodes in this process (no Ray);
    ``runner`` replaces :func:`run_specs` (it must be importable by Ray's workers)."""
    if executor not in ("ray", "inline"):
        raise SweepError(f"executor must be 'ray' or 'inline', got {executor!r}")
    if address is not None and num_cpus is not None:
        raise SweepError("--num-cpus is for a local Ray instance; a cluster at --address has "
                         "its own", arg="--num-cpus")
    cfg.validate()
    runner = runner or run_specs
    out = output_dir(out, "out")
    with _DirLock(out):
        sid = sweep_hash(cfg)
        write_identity = _check_identity(out, cfg)
        for stale in out.glob(".part-*.tmp"):  # a write cut off by a kill: its rows rerun
            stale.unlink()
        specs = episode_specs(cfg)
        done = _done_ids(out)
        todo = [s for s in specs if s["id"] not in done]
        chunks = make_chunks(todo, cfg.chunk)
        rows_per_part = max(cfg.chunk, math.ceil(len(todo) / MAX_PARTS))
        fixed = cfg.run_settings()
        t0 = time.perf_counter()
        errors, first_error, parts = 0, None, 0
        t_run = 0.0
        if chunks:
            preflight(cfg)
        if write_identity:  # only once the settings are known to run
            _write_identity(out, cfg)
        if chunks:
            if executor == "ray":
                _init_ray(address, num_cpus)
                results = _results_ray(chunks, fixed, runner, max_in_flight)
            else:
                results = (runner(c, fixed) for c in chunks)
            from tqdm import tqdm

            bar = tqdm(total=len(todo), unit="ep", file=sys.stderr, disable=not progress,
                       desc=f"sweep {cfg.name or cfg.task}")
            buf: list[dict[str, Any]] = []
            last_flush = time.monotonic()
            t_loop = time.perf_counter()
            try:
                for rows in results:
                    for row in rows:
                        row["sweep_id"] = sid
                        if row.get("error") is not None:
                            errors += 1
                            first_error = first_error or row["error"].splitlines()[0]
                    buf += rows
                    bar.update(len(rows))
                    if len(buf) >= rows_per_part or \
                            time.monotonic() - last_flush >= FLUSH_SECONDS:
                        _write_part(out, buf)
                        parts += 1
                        buf, last_flush = [], time.monotonic()
            finally:
                if buf:  # finished, or interrupted (Ctrl-C): keep the rows that are complete
                    _write_part(out, buf)
                    parts += 1
                bar.close()
                t_run = time.perf_counter() - t_loop
        wall = time.perf_counter() - t0
    return {"sweep": cfg.name, "sweep_id": sid, "episodes_total": len(specs),
            "episodes_run": len(todo), "episodes_skipped": len(specs) - len(todo),
            "errors": errors, "first_error": first_error, "parts_written": parts,
            "wall_time_s": wall,
            "run_time_s": t_run,
            # a wall-clock budget decided fallbacks only when the agent options asked for one
            "real_time": bool(fixed.get("agent_kwargs", {}).get("real_time")
                              or fixed.get("agent_kwargs", {}).get("time_budget_ms")),
            "episodes_per_wall_time_min": 60.0 * len(todo) / wall if todo and wall > 0 else None,
            "out": str(out)}


# -- results ------------------------------------------------------------------------------------
def dedupe_rows(df: Any) -> Any:
    """One row per ``id``: a row without error over one with, then the newest (by ``_part``
    order when present, else by position)."""
    if "id" not in df.columns or df["id"].is_unique:
        return df
    order = np.arange(len(df)) if "_order" not in df.columns else df["_order"].to_numpy()
    ok = df["error"].isna().to_numpy() if "error" in df.columns else np.ones(len(df), bool)
    keep = (df.assign(_ok=ok, _ord=order).sort_values(["_ok", "_ord"], kind="stable")
            .drop_duplicates("id", keep="last"))
    return keep.drop(columns=["_ok", "_ord"]).sort_index()


def read_results(out: str | Path, dedupe: bool = True) -> Any:
    """All result rows of a sweep directory as a pandas DataFrame, one row per episode id
    (``dedupe=False``: every row of every part)."""
    import pandas as pd
    import pyarrow.parquet as pq

    parts = sorted(Path(out).glob("part-*.parquet"))
    if not parts:
        raise FileNotFoundError(f"no results (part-*.parquet) in {out}")
    df = pd.concat([pq.read_table(p).to_pandas() for p in parts], ignore_index=True)
    if dedupe:
        df = dedupe_rows(df).reset_index(drop=True)
    return df


def summarise(df: Any) -> dict[str, Any]:
    df = dedupe_rows(df)
    ok = df[df["error"].isna()]
    return {"episodes": int(len(df)), "errors": int(df["error"].notna().sum()),
            "mean_tracking_error": float(np.nanmean(ok["mean_tracking_error"].astype(float)))
            if len(ok) else None,
            "failure_rate": float(np.mean(ok["failed"].astype(bool))) if len(ok) else None}
