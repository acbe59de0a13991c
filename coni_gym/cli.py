"""``coni-gym``: command-line entry point. ``--json`` prints exactly one JSON object on stdout."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
from typing import Any


def _positive_int(s: str) -> int:
    v = int(s)
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {s}")
    return v


def _finite(s: str) -> float:
    v = float(s)
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {s}")
    return v


from coni_gym.evaluation import TASK_NAMES  # noqa: E402


def build_parser() -> argparse.ArgumentParser:
    from agents import AGENT_NAMES
    from coni_gym.targets import PROFILE_NAMES

    p = argparse.ArgumentParser(prog="coni-gym", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    e = sub.add_parser("eval", help="run an agent on a task and report the paper's metrics")
    e.add_argument("--task", default="hover", choices=TASK_NAMES)
    e.add_argument("--agent", default="cascaded", type=_agent_name,
                   help=f"one of {', '.join(AGENT_NAMES)}, or a path to an SB3 model.zip")
    e.add_argument("--target", default="circle", choices=[n for n in PROFILE_NAMES
                                                          if n != "scripted"])
    e.add_argument("--r", type=_finite, default=None, help="range r (m); task default if unset")
    e.add_argument("--v", type=_finite, default=None, help="target speed v (m/s)")
    e.add_argument("--omega", type=_finite, default=None, help="target yaw rate omega (rad/s)")
    e.add_argument("--episodes", type=_positive_int, default=1)
    e.add_argument("--seed", type=int, default=0)
    e.add_argument("--noise", default="paper", choices=["paper", "none"])
    e.add_argument("--sim-profile", default="ideal", choices=["ideal", "realistic"])
    e.add_argument("--max-episode-steps", type=_positive_int, default=None)
    e.add_argument("--record", metavar="OUT.rrd", default=None,
                   help="write a rerun recording of each episode (OUT.rrd, OUT-ep1.rrd, ...)")
    e.add_argument("--plot", metavar="OUT.png", default=None,
                   help="draw each episode's tracking error over time")
    e.add_argument("--json", action="store_true", help="one JSON object on stdout")

    v = sub.add_parser("view", help="open a recording in the rerun viewer, or draw it to a PNG")
    v.add_argument("recording", help="a .rrd file written by --record or render_mode='rerun'")
    v.add_argument("--png", metavar="OUT.png", default=None,
                   help="no viewer: draw both views from the recording's data into a PNG")
    v.add_argument("--step", type=int, default=None, help="with --png: the step to draw")

    tr = sub.add_parser("train", help="train a Stable-Baselines3 policy on a task")
    tr.add_argument("--algo", default="ppo", choices=["ppo", "sac", "td3"])
    tr.add_argument("--task", default="hover", choices=TASK_NAMES)
    tr.add_argument("--config", default=None,
                    help="YAML (default: configs/rl/<algo>_<task>.yaml when it exists)")
    tr.add_argument("--timesteps", type=_positive_int, default=None)
    tr.add_argument("--seed", type=int, default=None)
    tr.add_argument("--num-envs", type=_positive_int, default=None)
    tr.add_argument("--out", required=True, help="output directory")
    tr.add_argument("--json", action="store_true")

    sw = sub.add_parser("sweep", help="run (or resume) a parameter sweep on Ray")
    sw.add_argument("config", help="a sweep YAML, e.g. configs/sweeps/fixed_point_coarse.yaml")
    sw.add_argument("--out", required=True, help="results directory (Parquet parts)")
    sw.add_argument("--address", default=None,
                    help="an existing Ray cluster (default: a local Ray instance)")
    sw.add_argument("--num-cpus", type=_positive_int, default=None,
                    help="local Ray: worker processes (default: all cores)")
    sw.add_argument("--json", action="store_true")

    pl = sub.add_parser("plot", help="the paper's Figs. 4-7 from a sweep's results")
    pl.add_argument("results", help="a sweep's output directory")
    pl.add_argument("--out", default=None, help="where the PNGs go (default: RESULTS/figures)")
    pl.add_argument("--json", action="store_true")

    b = sub.add_parser("bench", help="benchmarks (throughput)")
    bsub = b.add_subparsers(dest="what", required=True)
    be = bsub.add_parser("env", help="single-env env.step throughput")
    be.add_argument("--steps", type=_positive_int, default=30000)
    be.add_argument("--repeats", type=_positive_int, default=3)
    be.add_argument("--task", default="hover", choices=TASK_NAMES)
    be.add_argument("--vector-sizes", default="1024,4096",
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
    bm.add_argument("--seed", type=int, default=0)
    bm.add_argument("--backend", choices=["auto", "compiled", "casadi"], default="auto")
    bm.add_argument("--compare", action="store_true",
                    help="also time the pure-CasADi solver on the same episode")
    bm.add_argument("--json", action="store_true")
    return p


@contextlib.contextmanager
def _stdout_to_stderr(enabled: bool):
    """Keep stdout for the one JSON object: anything else printed (banners) goes to stderr."""
    if not enabled:
        yield sys.stdout
        return
    real = sys.stdout
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)  # C-level writers (solvers) too
    sys.stdout = sys.stderr
    try:
        yield os.fdopen(os.dup(saved), "w")
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
        sys.stdout = real


def _print_summary(res: dict[str, Any]) -> None:
    c = res["config"]
    print(f"{c['task']} / {c['agent']} on a {c['target']} target {c['target_kwargs']}, "
          f"r = {c['r']}, noise {c['noise']}, sim {c['sim_profile']}")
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


def _agent_name(s: str) -> str:
    from agents import AGENT_NAMES

    if s in AGENT_NAMES or s.endswith(".zip"):
        return s
    raise argparse.ArgumentTypeError(f"unknown agent {s!r}; choose from "
                                     f"{', '.join(AGENT_NAMES)} or a path to an SB3 model.zip")


def _train(args: argparse.Namespace) -> dict[str, Any]:
    from coni_gym.config import config_dir
    from coni_gym.rl.train import load_train_config, train

    path = args.config
    if path is None:
        default = config_dir() / "rl" / f"{args.algo}_{args.task}.yaml"
        path = default if default.exists() else None
    cfg = load_train_config(path, algo=args.algo, task=args.task, timesteps=args.timesteps,
                            seed=args.seed, num_envs=args.num_envs)
    return train(cfg, args.out, progress=True)


def _view(args: argparse.Namespace) -> int:
    import shutil
    import subprocess
    from pathlib import Path

    path = Path(args.recording)
    if not path.is_file():
        print(f"coni-gym: error: no such recording: {path}", file=sys.stderr)
        return 2
    if args.png:
        from coni_gym.viz.plots import render_views

        print(f"wrote {render_views(path, args.png, args.step)}")
        return 0
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        print("coni-gym: no display here (DISPLAY / WAYLAND_DISPLAY unset), so the rerun viewer "
              f"cannot open. Copy {path} to a machine with a screen and run `rerun {path}`, or "
              f"draw both views into a picture: coni-gym view {path} --png views.png",
              file=sys.stderr)
        return 1
    viewer = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
    return subprocess.call([viewer, str(path)])


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    as_json = getattr(args, "json", False)
    try:
        with _stdout_to_stderr(as_json) as out:
            if args.command == "eval":
                from coni_gym.evaluation import evaluate

                env_kwargs = {}
                if args.max_episode_steps:
                    env_kwargs["max_episode_steps"] = args.max_episode_steps
                res = evaluate(task=args.task, agent=args.agent, target=args.target, r=args.r,
                               v=args.v, omega=args.omega, episodes=args.episodes,
                               seed=args.seed, noise=args.noise, sim_profile=args.sim_profile,
                               env_kwargs=env_kwargs, record=args.record, plot=args.plot)
                if not as_json:
                    _print_summary(res)
                    for f in res.get("recordings", []):
                        print(f"recording: {f}  (open with: coni-gym view {f})")
                    for f in res.get("plots", []):
                        print(f"plot: {f}")
            elif args.command == "view":
                return _view(args)
            elif args.command == "sweep":
                from coni_gym.experiments.sweep import load_sweep, run_sweep

                res = run_sweep(load_sweep(args.config), args.out, address=args.address,
                                num_cpus=args.num_cpus)
                if not as_json:
                    print(f"{res['episodes_run']} episodes run, {res['episodes_skipped']} "
                          f"already done, in {res['wall_s']:.1f} s -> {res['out']}")
            elif args.command == "plot":
                from coni_gym.experiments.figures import plot_sweep

                res = plot_sweep(args.results, args.out)
                if not as_json:
                    for f in res["figures"]:
                        print(f"wrote {f}")
            elif args.command == "train":
                res = _train(args)
                if not as_json:
                    print(f"trained {res['algo']} on {res['task']}: {res['timesteps']:,} steps in "
                          f"{res['wall_time_s'] / 60:.1f} min ({res['steps_per_s']:,.0f} steps/s);"
                          f" final eval error {res['final']['mean_tracking_error_true']:.3f} m "
                          f"-> {args.out}")
            elif args.command == "bench" and args.what == "env":
                from coni_gym.bench import bench_env

                sizes = tuple(int(x) for x in args.vector_sizes.split(",") if x.strip())
                res = bench_env(steps=args.steps, repeats=args.repeats, task=args.task,
                                vector_sizes=sizes)
                if not as_json:
                    print(f"single env: {res['single_steps_per_s']:,.0f} steps/s "
                          f"({res['actions']}, paper noise)")
                    for n, rate in res["vector_steps_per_s"].items():
                        print(f"vector env, {n} envs: {rate:,.0f} env-steps/s, "
                              f"{res['vector_bytes_per_env'][n]:,.0f} bytes per env")
            elif args.command == "bench" and args.what == "record":
                from coni_gym.bench import bench_record

                res = bench_record(task=args.task, repeats=args.repeats)
                if not as_json:
                    print(f"{res['task']}: episode {res['episode_s']:.3f} s, recorded "
                          f"{res['episode_recorded_s']:.3f} s (+{100 * res['overhead']:.0f} %), "
                          f"recording {res['recording_mb']:.2f} MB for {res['steps']} steps")
            elif args.command == "bench" and args.what == "mpc":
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
            if as_json:
                out.write(json.dumps(res) + "\n")
                out.flush()
    except (ValueError, TypeError, FileNotFoundError) as err:
        print(f"coni-gym: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
