"""Print one episode step by step: where the drone is, how it is tilted and what the agent commands.

For reading why an episode fails (a crash in the first seconds, a touchdown off the pad) beside
the episode's metrics, with any agent ``coni-gym eval`` takes::

    PYTHONPATH=. .venv/bin/python scripts/trace_episode.py --task landing --agent ppo \\
        --target deck --r 3.89 --v 0.47 --omega 1.84 --seed 2035 --every 10

Columns: time [s]; the drone's height in W [m]; the relative position and its reference in N
[m]; the relative velocity [m/s]; the tilt of the body z axis from N's z axis [deg]; the
commanded collective thrust [m/s^2] and body rates [rad/s]; the true tracking error [m]. The
last line gives the termination reason and whether the episode succeeded.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from coni_gym.evaluation import build_agent, make_env, run_episode
from coni_gym.tasks.landing import tilt_deg


def _fmt(v: np.ndarray) -> str:
    return "(" + ", ".join(f"{float(c):+.2f}" for c in v) + ")"


def trace(task: str, agent: str, target: str, r: float | None, v: float | None,
          omega: float | None, seed: int, every: int, noise: str | None = None,
          sim_profile: str = "ideal", out=sys.stdout) -> dict:
    """Run one episode (:func:`coni_gym.evaluation.run_episode`), print every ``every``-th step
    and the last; return its metrics."""
    kwargs = {"target": target, "sim_profile": sim_profile}
    if noise is not None:
        kwargs["noise"] = noise
    env = make_env(task, r=r, v=v, omega=omega, **kwargs)
    ag = build_agent(agent, env)
    print(f"{'t':>6} {'z_W':>6}  {'rel_pos':<22} {'ref_pos':<22} {'rel_vel':<22} {'tilt':>5} "
          f"{'thrust':>6}  {'rates':<22} {'e_true':>6}", file=out)
    calls, last = [0], [""]

    def show(env: object, agent: object, obs: object, info: dict) -> None:
        k = calls[0] - 1  # the control step just taken (the first call is the reset)
        calls[0] += 1
        if k < 0:
            return
        cmd = np.asarray(info["command"])
        last[0] = (f"{info['t']:6.2f} {info['world']['drone']['pos'][2]:6.2f}  "
                   f"{_fmt(info['rel_state'][0:3]):<22} {_fmt(info['ref'][0:3]):<22} "
                   f"{_fmt(info['rel_state'][3:6]):<22} {float(tilt_deg(info['rel_state'])):5.0f} "
                   f"{cmd[0]:6.2f}  {_fmt(cmd[1:4]):<22} {info['tracking_error_true']:6.3f}")
        if k % every == 0:
            print(last[0], file=out)
            last[0] = ""

    metrics = run_episode(env, ag, seed=seed, callback=show)
    if last[0]:
        print(last[0], file=out)  # the episode's last step
    print(f"ended: {metrics['termination_reason'] or 'time limit'}, success "
          f"{metrics['success']}, mean e_true {metrics['mean_tracking_error_true']:.3f} m",
          file=out)
    env.close()
    return metrics


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--task", default="hover", choices=("hover", "landing", "orbit", "rings"))
    p.add_argument("--agent", default="coni-mpc", help="any agent coni-gym eval takes")
    p.add_argument("--target", default="circle")
    p.add_argument("--r", type=float)
    p.add_argument("--v", type=float)
    p.add_argument("--omega", type=float)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--every", type=int, default=10, help="print every N-th control step")
    p.add_argument("--noise", default=None)
    p.add_argument("--sim-profile", default="ideal")
    a = p.parse_args(argv)
    if a.every < 1:
        p.error(f"--every must be a positive number of steps, got {a.every}")
    try:
        trace(a.task, a.agent, a.target, a.r, a.v, a.omega, a.seed, a.every, a.noise,
              a.sim_profile)
    except ValueError as err:  # a bad agent, target, noise or number: one line, no traceback
        print(f"trace_episode: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
