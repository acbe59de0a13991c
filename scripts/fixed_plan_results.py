"""Fixed-plan results: the paper's Table II landing configurations, orbit on circling and
random targets, and ring crossing on an S-shape at 0.15 m/s; CoNi-MPC, paper noise.
Writes docs/results_fixed_plan.md (and .json).

    .venv/bin/python scripts/fixed_plan_results.py [--episodes 3]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import coni_gym

TABLE_II = {(4.0, 1.0, 0.31): 0.15, (4.0, 1.0, 0.71): 0.19, (4.0, 0.3, 1.0): 0.21,
            (4.0, 0.7, 1.0): 0.24, (3.3, 1.0, 1.0): 0.18, (3.7, 1.0, 1.0): 0.23}


def _mean(res, key):
    vals = [e[key] for e in res["episodes"] if e.get(key) is not None]
    return sum(vals) / len(vals) if vals else float("nan")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--agent", default="coni-mpc")
    ap.add_argument("--out", default="docs/results_fixed_plan.md")
    args = ap.parse_args()
    ev = dict(agent=args.agent, episodes=args.episodes, seed=0, noise="paper", progress=False)
    rows, lines = [], []
    cmd = f"    .venv/bin/python scripts/fixed_plan_results.py --episodes {args.episodes}"
    lines += ["# Fixed-plan scheme: landing, orbit and ring crossing", "",
              f"{args.agent}, paper noise, {args.episodes} episodes per row (seeds 0..). "
              "Mean tracking error e_i by the paper's definition (noisy estimate) and against the "
              "true relative position. The paper's figures are its real-world experiments. Made by:",
              "", cmd, "", "## Landing (Table II, fixed plan)", "",
              "| profile | (r, v, ω) | paper (real) [m] | e_mean est [m] | e_mean true [m] | "
              "landed | touchdown speed [m/s] | offset [m] |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for profile in ("ideal", "realistic"):
        for (r, v, om), paper in TABLE_II.items():
            res = coni_gym.evaluate(task="landing", target="circle", r=r, v=v, omega=om,
                                    sim_profile=profile, **ev)
            row = {"task": "landing", "profile": profile, "r": r, "v": v, "omega": om,
                   "paper_m": paper, "mean_error_m": res["mean_tracking_error"],
                   "mean_error_true_m": res["mean_tracking_error_true"],
                   "success_rate": res["success_rate"],
                   "touchdown_speed": _mean(res, "touchdown_speed"),
                   "touchdown_offset": _mean(res, "touchdown_offset")}
            rows.append(row)
            print(json.dumps(row), file=sys.stderr)
            lines.append(f"| {profile} | ({r}, {v}, {om}) | {paper:.2f} | "
                         f"{row['mean_error_m']:.3f} | {row['mean_error_true_m']:.3f} | "
                         f"{row['success_rate']:.0%} | {row['touchdown_speed']:.3f} | "
                         f"{row['touchdown_offset']:.3f} |")
    lines += ["", "## Orbit (radius 1.5 m, height 1.5 m, period 8 s, two laps)", "",
              "| target | profile | e_mean est [m] | e_mean true [m] | failure rate |",
              "| --- | --- | --- | --- | --- |"]
    for target, kw in (("circle", {"v": 1.0, "omega": 0.5}), ("random", {"v": 1.0, "omega": 0.5}),
                       ("deck", {"v": 1.0, "omega": 0.5})):
        for profile in ("ideal", "realistic"):
            res = coni_gym.evaluate(task="orbit", target=target, target_kwargs=kw,
                                    sim_profile=profile, **ev)
            row = {"task": "orbit", "target": target, "target_kwargs": kw, "profile": profile,
                   "mean_error_m": res["mean_tracking_error"],
                   "mean_error_true_m": res["mean_tracking_error_true"],
                   "failure_rate": res["failure_rate"]}
            rows.append(row)
            print(json.dumps(row), file=sys.stderr)
            lines.append(f"| {target} {kw} | {profile} | {row['mean_error_m']:.3f} | "
                         f"{row['mean_error_true_m']:.3f} | {row['failure_rate']:.2f} |")
    lines += ["", "## Ring crossing (four rings of 0.40 m, figure-8), S-shape target at 0.15 m/s",
              "", "| target | profile | rings passed (mean) | rim contacts | success | "
              "e_mean true [m] |", "| --- | --- | --- | --- | --- | --- |"]
    for target, kw in (("s-shape", {"v": 0.15, "omega": 0.3, "period": 8.0}),
                       ("stationary", {})):
        for profile in ("ideal", "realistic"):
            res = coni_gym.evaluate(task="rings", target=target, target_kwargs=kw,
                                    sim_profile=profile, **ev)
            row = {"task": "rings", "target": target, "target_kwargs": kw, "profile": profile,
                   "rings_passed": _mean(res, "rings_passed"),
                   "collisions": sum(e["ring_collision"] for e in res["episodes"]),
                   "success_rate": res["success_rate"],
                   "mean_error_true_m": res["mean_tracking_error_true"]}
            rows.append(row)
            print(json.dumps(row), file=sys.stderr)
            lines.append(f"| {target} {kw} | {profile} | {row['rings_passed']:.2f} | "
                         f"{row['collisions']} | {row['success_rate']:.0%} | "
                         f"{row['mean_error_true_m']:.3f} |")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps(rows, indent=1))
    out.write_text("\n".join(lines) + "\n")
    print(out.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
