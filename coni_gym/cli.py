"""``coni-gym``: command-line entry point. ``--json`` prints exactly one JSON object on stdout.

Errors (docs/cli.md): an input error exits 2 with one line on stderr, ``coni-gym CMD: error:
argument ARG: ...``, naming the argument and what it accepts; with ``--json`` the same error is
also one JSON object on stdout, ``{"error": {"type": ..., "message": ...}}``. A sweep whose
episodes raised exits 3 (its JSON reports ``errors``); an internal error exits 1.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import traceback
from collections.abc import Iterator
from typing import Any

from coni_gym.config import SEED_MAX, ConfigError, one_line

#: exit codes
EXIT_OK, EXIT_INTERNAL, EXIT_USAGE, EXIT_SWEEP_ERRORS = 0, 1, 2, 3
MAX_VECTOR_ENVS = 65_536


class CliError(Exception):
    """An error the CLI reports as one line (and one JSON object with ``--json``)."""

    def __init__(self, message: str, code: int = EXIT_USAGE, kind: str = "ArgumentError",
                 prog: str | None = None) -> None:
        super().__init__(message)
        self.message, self.code, self.kind, self.prog = message, code, kind, prog


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage block): ``PROG: error: MESSAGE``, exit 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise CliError(message, prog=self.prog)


# -- argument types (their messages name the accepted values) --------------------------------
def _int(s: str, lo: int, hi: int | None, what: str) -> int:
    try:
        v = int(s)
    except ValueError:
        v = None
    if v is None or v < lo or (hi is not None and v > hi):
        raise argparse.ArgumentTypeError(f"must be {what}, got {s!r}")
    return v


def _positive_int(s: str) -> int:
    return _int(s, 1, None, "an integer >= 1")


def _nonneg_int(s: str) -> int:
    return _int(s, 0, None, "an integer >= 0")


def _seed(s: str) -> int:
    return _int(s, 0, SEED_MAX, f"an integer in [0, {SEED_MAX}]")


def _finite(s: str) -> float:
    try:
        v = float(s)
    except ValueError:
        v = math.nan
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {s!r}")
    return v


def _sizes(s: str) -> tuple[int, ...]:
    what = f"comma-separated integers in [1, {MAX_VECTOR_ENVS}] (or '' to skip)"
    return tuple(_int(x.strip(), 1, MAX_VECTOR_ENVS, what) for x in s.split(",") if x.strip())


def _address(s: str) -> str:
    """A Ray cluster's address, its syntax checked before anything loads."""
    from coni_gym.experiments.sweep import check_address_syntax

    try:
        check_address_syntax(s)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    return s


def _agent_name(s: str) -> str:
    from agents import AGENT_NAMES, is_import_spec

    if s in AGENT_NAMES or s.endswith(".zip") or is_import_spec(s):
        return s
    raise argparse.ArgumentTypeError(f"unknown agent {s!r}; choose from "
                                     f"{', '.join(AGENT_NAMES)}, a path to an SB3 model.zip, "
                                     "or module:attr (a class or factory on PYTHONPATH)")


def build_parser() -> argparse.ArgumentParser:
    from agents import AGENT_NAMES
    from coni_gym.evaluation import TASK_NAMES
    from coni_gym.targets import PROFILE_NAMES

    p = _Parser(prog="coni-gym", description=__doc__.split("\n\n")[0],
                epilog="Errors and exit codes: docs/cli.md.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    from coni_gym.sensors import IMU_FRAMES, NOISE_NAMES
    from coni_gym.sim.profiles import PROFILE_NAMES as SIM_PROFILE_NAMES

    e = sub.add_parser("eval", help="run an agent on a task and report the paper's metrics")
    e.add_argument("--task", default="hover", choices=TASK_NAMES)
    e.add_argument("--agent", default="cascaded", type=_agent_name,
                   help=f"one of {', '.join(AGENT_NAMES)}, a path to an SB3 model.zip, or "
                        "module:attr (a class or factory importable from PYTHONPATH)")
    e.add_argument("--real-time", action="store_true",
                   help="give the MPC agents their wall-clock time budget (results then depend "
                        "on the machine's speed and load, and are marked real_time)")
    e.add_argument("--agent-opt", action="append", metavar="KEY=VALUE", default=None,
                   help="an option of the agent (repeatable; VALUE is parsed as YAML, e.g. "
                        "qp_iter_max=30, motion_model=constant-velocity, kp=[6,6,8])")
    e.add_argument("--target", default="circle", choices=[n for n in PROFILE_NAMES
                                                          if n != "scripted"])
    e.add_argument("--r", type=_finite, default=None, help="range r (m); task default if unset")
    e.add_argument("--v", type=_finite, default=None, help="target speed v (m/s)")
    e.add_argument("--omega", type=_finite, default=None, help="target yaw rate omega (rad/s)")
    e.add_argument("--episodes", type=_positive_int, default=1)
    e.add_argument("--seed", type=_seed, default=0, help=f"first seed, in [0, {SEED_MAX}]")
    e.add_argument("--noise", default=None, choices=list(NOISE_NAMES),
                   help="sensor model (default: the sim profile's own, else the paper's)")
    e.add_argument("--sim-profile", default="ideal", choices=list(SIM_PROFILE_NAMES))
    e.add_argument("--imu-frame", default=None, choices=list(IMU_FRAMES),
                   help="world: emulate the authors' simulation's IMU (not physics)")
    e.add_argument("--max-episode-steps", type=_positive_int, default=None)
    e.add_argument("--record", metavar="OUT.rrd", default=None,
                   help="write a rerun recording of each episode (OUT.rrd, OUT-ep1.rrd, ...); "
                        "the directory must exist")
    e.add_argument("--plot", metavar="OUT.png", default=None,
                   help="draw each episode's tracking error over time; the directory must exist")
    e.add_argument("--json", action="store_true", help="one JSON object on stdout")

    v = sub.add_parser("view", help="open a recording in the rerun viewer, or draw it to a PNG")
    v.add_argument("recording", help="a .rrd file written by --record or render_mode='rerun'")
    v.add_argument("--png", metavar="OUT.png", default=None,
                   help="no viewer: draw both views from the recording's data into a PNG "
                        "(the directory must exist)")
    v.add_argument("--step", type=_nonneg_int, default=None, help="with --png: the step to draw")
    v.add_argument("--json", action="store_true", help="with --png: one JSON object on stdout")

    tr = sub.add_parser("train", help="train a Stable-Baselines3 policy on a task")
    tr.add_argument("--algo", default=None, choices=["ppo", "sac", "td3"],
                    help="default: the config's algo, else ppo")
    tr.add_argument("--task", default=None, choices=TASK_NAMES,
                    help="default: the config's task, else hover")
    tr.add_argument("--config", default=None,
                    help="YAML (default: configs/rl/<algo>_<task>.yaml when it exists); its "
                         "algo and task apply unless --algo / --task are given")
    tr.add_argument("--timesteps", type=_positive_int, default=None)
    tr.add_argument("--seed", type=_seed, default=None)
    tr.add_argument("--num-envs", type=lambda s: _int(s, 1, MAX_VECTOR_ENVS,
                                                      f"an integer in [1, {MAX_VECTOR_ENVS}]"),
                    default=None)
    tr.add_argument("--max-wall-minutes", type=_finite, default=None,
                    help="stop after this much wall time (the best checkpoint is kept)")
    tr.add_argument("--out", required=True, help="output directory (created if missing)")
    tr.add_argument("--json", action="store_true")

    bk = sub.add_parser("benchmark", help="score an agent on a fixed, versioned suite of "
                                          "episodes (docs/benchmark.md)")
    bk.add_argument("--agent", required=True, type=_agent_name,
                    help=f"one of {', '.join(AGENT_NAMES)}, a path to an SB3 model.zip, or "
                         "module:attr (a class or factory importable from PYTHONPATH)")
    bk.add_argument("--split", action="append", default=None, metavar="NAME",
                    help="a split of the suite (repeatable; default: all)")
    bk.add_argument("--suite", default="v1",
                    help="a suite name (configs/benchmark/NAME.yaml) or a YAML path; default v1")
    bk.add_argument("--out", default=None,
                    help="keep per-episode rows (Parquet, resumable), summary.json and "
                         "scorecard.md in this directory (created if missing)")
    bk.add_argument("--address", type=_address, default=None,
                    help="an existing Ray cluster, HOST:PORT or ray://HOST:PORT (default: a "
                         "local Ray instance)")
    bk.add_argument("--num-cpus", type=_positive_int, default=None,
                    help="local Ray: worker processes (default: all cores)")
    bk.add_argument("--agent-opt", action="append", metavar="KEY=VALUE", default=None,
                    help="an option of the agent (repeatable; VALUE parsed as YAML)")
    bk.add_argument("--real-time", action="store_true",
                    help="give the MPC agents their wall-clock time budget (results marked "
                         "real_time)")
    bk.add_argument("--json", action="store_true", help="one JSON object on stdout")

    sw = sub.add_parser("sweep", help="run (or resume) a parameter sweep on Ray")
    sw.add_argument("config", help="a sweep YAML, e.g. configs/sweeps/fixed_point_coarse.yaml")
    sw.add_argument("--out", required=True,
                    help="results directory (Parquet parts; created if missing; locked while "
                         "the sweep runs)")
    sw.add_argument("--address", type=_address, default=None,
                    help="an existing Ray cluster, HOST:PORT or ray://HOST:PORT (default: a local "
                         "Ray instance)")
    sw.add_argument("--num-cpus", type=_positive_int, default=None,
                    help="local Ray: worker processes (default: all cores)")
    sw.add_argument("--json", action="store_true")

    pl = sub.add_parser("plot", help="the paper's Figs. 4-7 from a sweep's results")
    pl.add_argument("results", help="a sweep's output directory, or a compact grid file "
                                    "(data/grids/*.parquet)")
    pl.add_argument("--out", default=None, help="where the PNGs go (default: RESULTS/figures)")
    pl.add_argument("--json", action="store_true")

    b = sub.add_parser("bench", help="benchmarks (throughput)")
    bsub = b.add_subparsers(dest="what", required=True, metavar="WHAT")
    be = bsub.add_parser("env", help="single-env env.step throughput")
    be.add_argument("--steps", type=_positive_int, default=30000)
    be.add_argument("--repeats", type=_positive_int, default=3)
    be.add_argument("--task", default="hover", choices=TASK_NAMES)
    be.add_argument("--vector-sizes", default=(1024, 4096), type=_sizes,
                    help="comma-separated numbers of envs for the vector env ('' to skip)")
    be.add_argument("--json", action="store_true")
    br = bsub.add_parser("record", help="cost of a rerun recording on a CoNi-MPC episode")
    br.add_argument("--task", default="hover", choices=TASK_NAMES)
    br.add_argument("--repeats", type=_positive_int, default=3)
    br.add_argument("--json", action="store_true")
    bm = bsub.add_parser("mpc", help="CoNi-MPC closed-loop step and solve times")
    bm.add_argument("--stress", action="store_true",
                    help="tight bounds 5 <= T <= 12, |w| <= 0.5 (often active)")
    bm.add_argument("--episodes", type=_positive_int, default=1)
    bm.add_argument("--seed", type=_seed, default=0)
    bm.add_argument("--backend", choices=["auto", "compiled", "casadi"], default="auto")
    bm.add_argument("--compare", action="store_true",
                    help="also time the pure-CasADi solver and acados (comma-deps-acados, "
                         "when installed) on the same episode")
    bm.add_argument("--json", action="store_true")
    bs = bsub.add_parser("sweep", help="sweep throughput: a fixed slice of the fixed-point grid "
                                       "through the runner of `coni-gym sweep`")
    bs.add_argument("--agent", default="coni-mpc", choices=["coni-mpc", "world-mpc", "cascaded"])
    bs.add_argument("--num-cpus", type=_positive_int, default=None,
                    help="local Ray: worker processes (default: all cores)")
    bs.add_argument("--address", type=_address, default=None, help="an existing Ray cluster (HOST:PORT)")
    bs.add_argument("--chunk", type=_positive_int, default=32,
                    help="episodes per Ray task (batched together); default 32")
    bs.add_argument("--json", action="store_true")
    return p


@contextlib.contextmanager
def _stdout_to_stderr(enabled: bool) -> Iterator[Any]:
    """Keep stdout for the one JSON object: anything else printed (banners) goes to stderr."""
    if not enabled:
        yield sys.stdout
        return
    real = sys.stdout
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)  # C-level writers (solvers) too
    sys.stdout = sys.stderr
    out = os.fdopen(os.dup(saved), "w")
    try:
        yield out
    finally:
        out.flush()
        out.close()
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
        sys.stdout = real


def _jsonable(obj: Any) -> Any:
    """Plain JSON values: numpy scalars and arrays converted, NaN and infinities as null."""
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return _jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _dumps(obj: Any) -> str:
    return json.dumps(_jsonable(obj), allow_nan=False, default=str)


@contextlib.contextmanager
def _blame(arg: str) -> Iterator[None]:
    """Errors inside name ``arg`` (unless they already name an argument)."""
    try:
        yield
    except (ValueError, TypeError, OSError) as err:
        if getattr(err, "arg", None) or str(err).startswith("argument "):
            raise
        if isinstance(err, OSError) and not isinstance(err, ConfigError):
            msg = f"{err.strerror or type(err).__name__}: {err.filename}" if err.filename \
                else str(err)
        else:
            msg = str(err)
        raise CliError(f"argument {arg}: {msg}", kind=type(err).__name__) from None


# -- commands ---------------------------------------------------------------------------------
def _print_summary(res: dict[str, Any]) -> None:
    c = res["config"]
    print(f"{c['task']} / {c['agent']} on a {c['target']} target {c['target_kwargs']}, "
          f"r = {c['r']}, noise {c['noise']}, sim {c['sim_profile']}, at most "
          f"{c['max_episode_steps']} steps")
    print(f"{'episode':>7} {'seed':>5} {'e_mean est [m]':>15} {'e_mean true [m]':>16} "
          f"{'steps':>6} {'failed':>7} {'success':>8}")
    for i, ep in enumerate(res["episodes"]):
        print(f"{i:>7} {ep['seed']:>5} {ep['mean_tracking_error']:>15.4f} "
              f"{ep['mean_tracking_error_true']:>16.4f} {ep['steps']:>6} {str(ep['failed']):>7} "
              f"{str(ep['success']):>8}" + (f"  ({ep['termination_reason']})"
                                             if ep["termination_reason"] else ""))
    print(f"mean tracking error {res['mean_tracking_error']:.4f} m (estimate, paper's e_i), "
          f"{res['mean_tracking_error_true']:.4f} m (true); failure rate "
          f"{res['failure_rate']:.2f}, success rate {res['success_rate']:.2f}")
    if "solve_time_ms" in res:
        s = res["solve_time_ms"]
        print(f"solve time median {s['median']:.3f} ms, p99 {s['p99']:.3f} ms")


def _cmd_eval(args: argparse.Namespace, as_json: bool) -> tuple[dict[str, Any], int]:
    from coni_gym.config import output_file
    from coni_gym.evaluation import check_agent_spec, evaluate, parse_agent_opts

    with _blame("--agent-opt"):
        agent_kwargs = parse_agent_opts(args.agent_opt)
    check_agent_spec(args.agent, agent_kwargs, what="argument --agent",
                     opts_what="argument --agent-opt")
    if args.seed + args.episodes - 1 > SEED_MAX:
        raise CliError(f"argument --seed: seed + episodes - 1 must be <= {SEED_MAX}")
    if args.record is not None:
        output_file(args.record, "argument --record")
    if args.plot is not None:
        output_file(args.plot, "argument --plot")
    env_kwargs = {}
    if args.max_episode_steps:
        env_kwargs["max_episode_steps"] = args.max_episode_steps
    if args.imu_frame:
        env_kwargs["imu_frame"] = args.imu_frame
    res = evaluate(task=args.task, agent=args.agent, target=args.target, r=args.r, v=args.v,
                   omega=args.omega, episodes=args.episodes, seed=args.seed, noise=args.noise,
                   sim_profile=args.sim_profile, env_kwargs=env_kwargs,
                   agent_kwargs=agent_kwargs, record=args.record, plot=args.plot,
                   real_time=args.real_time)
    if not as_json:
        _print_summary(res)
        for f in res.get("recordings", []):
            print(f"recording: {f}  (open with: coni-gym view {f})")
        for f in res.get("plots", []):
            print(f"plot: {f}")
    return res, EXIT_OK


def _cmd_view(args: argparse.Namespace, as_json: bool) -> tuple[dict[str, Any] | None, int]:
    import shutil
    import subprocess
    from pathlib import Path

    from coni_gym.config import output_file

    path = Path(args.recording)
    if not path.is_file():
        raise CliError(f"argument recording: no such recording file: {path}")
    if as_json and not args.png:
        raise CliError("argument --json: needs --png (the viewer reports no numbers)")
    if args.step is not None and not args.png:
        raise CliError("argument --step: needs --png")
    if args.png:
        from coni_gym.viz.plots import read_recording, render_views

        output_file(args.png, "argument --png")
        try:
            read_recording(path)
        except Exception as err:  # whatever rerun's reader raises on junk
            raise CliError(f"argument recording: {path} is not a readable rerun recording "
                           f"({type(err).__name__}: {one_line(err)})") from None
        png = render_views(path, args.png, args.step)
        if not as_json:
            print(f"wrote {png}")
        return {"png": str(png), "recording": str(path), "step": args.step}, EXIT_OK
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise CliError("no display here (DISPLAY / WAYLAND_DISPLAY unset), so the rerun viewer "
                       f"cannot open. Copy {path} to a machine with a screen and run `rerun "
                       f"{path}`, or draw both views into a picture: coni-gym view {path} --png "
                       "views.png", code=EXIT_INTERNAL, kind="NoDisplay")
    viewer = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
    return None, subprocess.call([viewer, str(path)])


def _cmd_train(args: argparse.Namespace, as_json: bool) -> tuple[dict[str, Any], int]:
    from coni_gym.config import output_dir
    from coni_gym.rl.train import resolve_train_config, train

    with _blame("--config"):
        cfg = resolve_train_config(args.config, algo=args.algo, task=args.task,
                                   timesteps=args.timesteps, seed=args.seed,
                                   num_envs=args.num_envs,
                                   max_wall_minutes=args.max_wall_minutes)
    output_dir(args.out, "argument --out")
    res = train(cfg, args.out, progress=True)
    if not as_json:
        print(f"trained {res['algo']} on {res['task']}: {res['timesteps']:,} steps in "
              f"{res['wall_time_s'] / 60:.1f} min ({res['steps_per_s']:,.0f} steps/s);"
              f" final eval error {res['final']['mean_tracking_error_true']:.3f} m "
              f"-> {args.out}")
    return res, EXIT_OK


def _cmd_sweep(args: argparse.Namespace, as_json: bool) -> tuple[dict[str, Any], int]:
    from coni_gym.config import output_dir
    from coni_gym.experiments.sweep import load_sweep, run_sweep

    with _blame("config"):
        cfg = load_sweep(args.config)
    if args.address is not None and args.num_cpus is not None:
        raise CliError("argument --num-cpus: only for a local Ray instance (not with --address)")
    output_dir(args.out, "argument --out")
    res = run_sweep(cfg, args.out, address=args.address, num_cpus=args.num_cpus)
    if not as_json:
        print(f"{res['episodes_run']} episodes run, {res['episodes_skipped']} already done, in "
              f"{res['wall_time_s']:.1f} s -> {res['out']}")
    if res["errors"]:
        print(f"coni-gym sweep: {res['errors']} of {res['episodes_run']} episodes raised an "
              f"error (first: {res['first_error']}); they are rerun when the sweep is resumed",
              file=sys.stderr)
        return res, EXIT_SWEEP_ERRORS
    return res, EXIT_OK


def _cmd_benchmark(args: argparse.Namespace, as_json: bool) -> tuple[dict[str, Any], int]:
    from coni_gym.benchmark import agent_tasks, load_suite, run_benchmark
    from coni_gym.config import output_dir
    from coni_gym.evaluation import REAL_TIME_AGENTS, check_agent_spec, parse_agent_opts

    with _blame("--agent-opt"):
        agent_kwargs = parse_agent_opts(args.agent_opt)
    if args.real_time and args.agent in REAL_TIME_AGENTS:
        agent_kwargs.setdefault("real_time", True)
    check_agent_spec(args.agent, agent_kwargs, what="argument --agent",
                     opts_what="argument --agent-opt")
    with _blame("--suite"):
        suite = load_suite(args.suite)
    for name in args.split or []:
        if name not in suite.splits:
            raise CliError(f"argument --split: unknown split {name!r} of suite {suite.name} "
                           f"({suite.version}); valid: {', '.join(suite.splits)}")
        if suite.splits[name].unavailable:
            raise CliError(f"argument --split: split {name!r} {suite.splits[name].unavailable}")
    if args.address is not None and args.num_cpus is not None:
        raise CliError("argument --num-cpus: only for a local Ray instance (not with --address)")
    agent_tasks(args.agent)
    if args.out is not None:
        output_dir(args.out, "argument --out")
    res = run_benchmark(args.agent, splits=args.split, suite=args.suite, out=args.out,
                        address=args.address, agent_kwargs=agent_kwargs,
                        real_time=args.real_time, num_cpus=args.num_cpus)
    if not as_json:
        from coni_gym.benchmark import scorecard

        print(scorecard(res))
    if res["errors"]:
        print(f"coni-gym benchmark: {res['errors']} episodes raised an error (first: "
              f"{res['first_error']}); they are rerun when the benchmark is resumed with --out",
              file=sys.stderr)
        return res, EXIT_SWEEP_ERRORS
    return res, EXIT_OK


def _cmd_plot(args: argparse.Namespace, as_json: bool) -> tuple[dict[str, Any], int]:
    from pathlib import Path

    from coni_gym.config import output_dir
    from coni_gym.experiments.figures import plot_sweep

    results = Path(args.results)
    if results.is_file():
        if results.suffix != ".parquet":
            raise CliError(f"argument results: {results} is neither a sweep's directory nor a "
                           "compact grid file (.parquet)")
        default_out = results.parent / "figures"
    elif not results.is_dir():
        raise CliError(f"argument results: {results} is not a directory (a sweep's --out) or "
                       "a compact grid file (.parquet)")
    elif not any(results.glob("part-*.parquet")):
        raise CliError(f"argument results: no results (part-*.parquet) in {results}")
    else:
        default_out = results / "figures"
    out = output_dir(args.out if args.out is not None else default_out, "argument --out")
    with _blame("results"):
        res = plot_sweep(results, out)
    if not as_json:
        for f in res["figures"]:
            print(f"wrote {f}")
    return res, EXIT_OK


def _cmd_bench(args: argparse.Namespace, as_json: bool) -> tuple[dict[str, Any], int]:
    if args.what == "env":
        from coni_gym.bench import bench_env

        res = bench_env(steps=args.steps, repeats=args.repeats, task=args.task,
                        vector_sizes=tuple(args.vector_sizes))
        if not as_json:
            print(f"single env: {res['single_steps_per_s']:,.0f} steps/s "
                  f"({res['actions']}, paper noise)")
            for n, rate in res["vector_steps_per_s"].items():
                print(f"vector env, {n} envs: {rate:,.0f} env-steps/s, "
                      f"{res['vector_bytes_per_env'][n]:,.0f} bytes per env")
    elif args.what == "record":
        from coni_gym.bench import bench_record

        res = bench_record(task=args.task, repeats=args.repeats)
        if not as_json:
            print(f"{res['task']}: episode {res['episode_s']:.3f} s, recorded "
                  f"{res['episode_recorded_s']:.3f} s (+{100 * res['overhead']:.0f} %), "
                  f"recording {res['recording_mb']:.2f} MB for {res['steps']} steps")
    elif args.what == "sweep":
        from coni_gym.bench import bench_sweep

        if args.address is not None and args.num_cpus is not None:
            raise CliError("argument --num-cpus: only for a local Ray instance (not with "
                           "--address)")
        res = bench_sweep(agent=args.agent, num_cpus=args.num_cpus, address=args.address,
                          chunk=args.chunk)
        if not as_json:
            print(f"{res['slice']} ({res['episodes']} episodes, {res['agent']}): "
                  f"{res['episodes_per_min']:,.0f} episodes/min on {res['ray_cpus']} Ray CPUs "
                  f"-> full fixed-point grid ({res['full_grid_episodes']} episodes) "
                  f"{res['full_grid_min']:.1f} min")
    else:
        from coni_gym.bench import bench_mpc

        res = bench_mpc(stress=args.stress, episodes=args.episodes, seed=args.seed,
                        backend=args.backend, compare=args.compare)
        if not as_json:
            print(f"CoNi-MPC ({res['backend']}, {'stress' if args.stress else 'nominal'}"
                  f" bounds): act() median {res['median_ms']:.3f} ms, p90 "
                  f"{res['p90_ms']:.3f}, p99 {res['p99_ms']:.3f}, max {res['max_ms']:.3f};"
                  f" solver median {res['solve_median_ms']:.3f} ms, p99 "
                  f"{res['solve_p99_ms']:.3f}; bounds active in "
                  f"{100 * res['active_bound_share']:.0f} % of steps; paper: 4.58 ms")
            if "compare" in res:
                c = res["compare"]["casadi_qrqp"]
                print(f"pure CasADi (qrqp), same episode: median {c['median_ms']:.3f} ms,"
                      f" p99 {c['p99_ms']:.3f} ms ({res['compare']['speedup_median']:.1f}x"
                      " slower)")
                ac = res["compare"].get("acados", {})
                if "error" in ac:
                    print(f"acados: not timed ({ac['error']})")
                elif ac:
                    print(f"acados (RTI + HPIPM, same problem and episode): act() median "
                          f"{ac['median_ms']:.3f} ms, solver median {ac['solve_median_ms']:.3f}"
                          f" ms ({res['compare']['acados_over_coni_median']:.2f}x CoNi-MPC's "
                          "act() time)")
    return res, EXIT_OK


COMMANDS = {"eval": _cmd_eval, "view": _cmd_view, "train": _cmd_train, "sweep": _cmd_sweep,
            "plot": _cmd_plot, "bench": _cmd_bench, "benchmark": _cmd_benchmark}


def _report(prog: str, message: str, kind: str, as_json: bool, code: int) -> int:
    """The one error line on stderr (and the one JSON object on stdout with ``--json``)."""
    message = one_line(message)
    sys.stdout.flush()
    print(f"{prog}: error: {message}", file=sys.stderr, flush=True)
    if as_json:
        sys.stdout.write(json.dumps({"error": {"type": kind, "message": message}}) + "\n")
        sys.stdout.flush()
    return code


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    as_json = "--json" in argv
    try:
        args = build_parser().parse_args(argv)
    except CliError as err:
        return _report(err.prog or "coni-gym", err.message, err.kind, as_json, err.code)
    except SystemExit as err:  # --help
        return int(err.code or 0) if isinstance(err.code, int | None) else EXIT_USAGE
    as_json = bool(getattr(args, "json", False))
    prog = "coni-gym " + args.command + (f" {args.what}" if args.command == "bench" else "")
    try:
        with _stdout_to_stderr(as_json) as out:
            res, code = COMMANDS[args.command](args, as_json)
            if as_json and res is not None:
                out.write(_dumps(res) + "\n")
        return code
    except CliError as err:
        return _report(prog, err.message, err.kind, as_json, err.code)
    except ModuleNotFoundError as err:
        return _report(prog, f"{err}: this command needs an optional dependency (pip install "
                       "'coni-gym[all]')", type(err).__name__, as_json, EXIT_USAGE)
    except (ValueError, TypeError, OSError) as err:  # input errors of the library
        arg = getattr(err, "arg", None)
        if isinstance(err, OSError) and not isinstance(err, ConfigError) and err.filename:
            msg = f"{err.strerror or type(err).__name__}: {err.filename}"
        else:
            msg = str(err)
        msg = f"argument {arg}: {msg}" if arg and not msg.startswith("argument ") else msg
        return _report(prog, msg, type(err).__name__, as_json, EXIT_USAGE)
    except KeyboardInterrupt:
        return _report(prog, "interrupted", "KeyboardInterrupt", as_json, 130)
    except Exception as err:  # a bug: the traceback, then the report
        traceback.print_exc(file=sys.stderr)
        return _report(prog, f"internal error: {type(err).__name__}: {err}", type(err).__name__,
                       as_json, EXIT_INTERNAL)


if __name__ == "__main__":
    sys.exit(main())
