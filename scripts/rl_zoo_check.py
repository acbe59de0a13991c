"""rl-zoo3 learns the plain env: train PPO with ``configs/rl_zoo/ppo.yml`` through rl-zoo3's own
command line (plain observation and action, no project adapter), then score the saved model
with ``agents.make_agent`` (which applies rl-zoo3's ``vecnormalize.pkl``) on held-out seeds of
the default hover configuration. Exit status 0 when the success rate reaches ``--goal``.

    PYTHONPATH=. .venv/bin/python scripts/rl_zoo_check.py [--env coni_gym/HoverPoint-v0]
        [--timesteps 1000000] [--episodes 20] [--goal 0.9] [--out runs/rl_zoo_check] [--json]

The training command it runs (printed, and stored in the JSON) is the documented one line plus
a seed, a log folder, one PyTorch thread and no periodic evaluation:

    python -m rl_zoo3.train --algo ppo --env coni_gym/HoverPoint-v0 --gym-packages coni_gym \\
        -conf configs/rl_zoo/ppo.yml --seed 0 -f OUT --num-threads 1 --eval-freq -1
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: seeds of the scoring episodes: never a training seed (rl-zoo3 seeds its envs 0..n_envs-1)
EVAL_SEED = 1_000_000


def train_command(env_id: str, out: Path, seed: int, timesteps: int | None) -> list[str]:
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", env_id,
           "--gym-packages", "coni_gym", "-conf", str(ROOT / "configs" / "rl_zoo" / "ppo.yml"),
           "--seed", str(seed), "-f", str(out), "--num-threads", "1", "--eval-freq", "-1"]
    if timesteps is not None:
        cmd += ["-n", str(timesteps)]
    return cmd


def saved_model(out: Path, env_id: str) -> Path:
    """The newest model rl-zoo3 saved for ``env_id`` under ``out``."""
    name = env_id.replace("/", "-")
    runs = sorted((out / "ppo").glob(f"{name}_*"), key=lambda p: int(p.name.rsplit("_", 1)[1]))
    if not runs:
        raise FileNotFoundError(f"rl-zoo3 saved no run for {env_id} under {out}")
    return runs[-1] / f"{name}.zip"


def score(model: Path, env_id: str, episodes: int) -> dict:
    """Success rate and true error of the deterministic policy on held-out seeds."""
    import gymnasium as gym
    import numpy as np

    import coni_gym  # noqa: F401 (registers the ids)
    from agents import make_agent
    from coni_gym.evaluation import run_episode

    env = gym.make(env_id)
    agent = make_agent(str(model), env)
    rows = [run_episode(env, agent, seed=EVAL_SEED + k) for k in range(episodes)]
    return {"episodes": episodes, "seeds": [EVAL_SEED, EVAL_SEED + episodes - 1],
            "success_rate": float(np.mean([r["success"] for r in rows])),
            "failure_rate": float(np.mean([r["failed"] for r in rows])),
            "mean_tracking_error_true": float(np.mean([r["mean_tracking_error_true"]
                                                       for r in rows])),
            "obs": agent.obs, "vecnormalize": agent.meta.get("vecnormalize")}


def write_doc(res: dict, args: argparse.Namespace) -> None:
    """The result as the table between the markers of ``docs/rl.md``, with its command."""
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, text=True,
                            capture_output=True).stdout.strip() or "unknown"
    shown = " ".join(a for a in sys.argv[1:])
    n = res["episodes"]
    wall = res["train_wall_time_s"]
    lines = ["| run | steps | training wall time | success rate | e_mean true [m] | command |",
             "| --- | --- | --- | --- | --- | --- |",
             f"| seed {args.seed} | {(args.timesteps or 1_000_000) / 1e6:g}M | "
             + (f"{wall / 60:.1f} min" if wall else "-")
             + f" | {res['success_rate']:.2f} ({round(res['success_rate'] * n)}/{n}) | "
             f"{res['mean_tracking_error_true']:.3f} | `PYTHONPATH=. .venv/bin/python "
             f"scripts/rl_zoo_check.py {shown}` (commit {commit}) |"]
    doc = ROOT / "docs" / "rl.md"
    text = doc.read_text()
    start, end = "<!-- rl-zoo-check:start -->", "<!-- rl-zoo-check:end -->"
    if start in text and end in text:
        text = text[:text.index(start) + len(start)] + "\n" + "\n".join(lines) + "\n" + \
            text[text.index(end):]
        doc.write_text(text)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="coni_gym/HoverPoint-v0")
    ap.add_argument("--timesteps", type=int, default=None,
                    help="override n_timesteps of the YAML (default: the YAML's, 1M for hover)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--goal", type=float, default=0.9)
    ap.add_argument("--out", default="runs/rl_zoo_check")
    ap.add_argument("--skip-training", action="store_true", help="score the newest saved run")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--doc", action="store_true",
                    help="write the result row between the rl-zoo-check markers of docs/rl.md")
    args = ap.parse_args()
    out = Path(args.out).resolve()
    cmd = train_command(args.env, out, args.seed, args.timesteps)
    wall = None
    if not args.skip_training:
        print("$ " + " ".join(cmd), file=sys.stderr)
        env = {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{os.environ.get('PYTHONPATH', '')}",
               "OMP_NUM_THREADS": "1"}
        t0 = time.perf_counter()
        log = out / "train.log"
        out.mkdir(parents=True, exist_ok=True)
        with open(log, "w") as f:
            proc = subprocess.run(cmd, cwd=ROOT, env=env, stdout=f, stderr=subprocess.STDOUT)
        wall = time.perf_counter() - t0
        if proc.returncode:
            print(f"rl-zoo3 training failed (exit {proc.returncode}); see {log}", file=sys.stderr)
            return proc.returncode
    model = saved_model(out, args.env)
    res = {"env": args.env, "train_command": " ".join(cmd[1:]), "train_wall_time_s": wall,
           "model": str(model), **score(model, args.env, args.episodes), "goal": args.goal}
    res["passed"] = res["success_rate"] >= args.goal
    if args.doc:
        write_doc(res, args)
    if args.json:
        print(json.dumps(res, indent=1))
    else:
        print(f"{args.env}: success {res['success_rate']:.2f} (goal {args.goal}), true error "
              f"{res['mean_tracking_error_true']:.3f} m over {args.episodes} held-out episodes; "
              f"training {wall or float('nan'):.0f} s; model {model}")
    return 0 if res["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
