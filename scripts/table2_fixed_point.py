"""The paper's Table II fixed-point configurations in simulation, CoNi-MPC (and the cascaded
baseline), paper noise, ideal and realistic profiles. Writes docs/results_fixed_point.md and a
JSON file beside it.

    .venv/bin/python scripts/table2_fixed_point.py [--episodes 3]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import coni_gym

# (r, v, omega) -> the paper's real-world mean error (m), Table II
TABLE_II = {(1.0, 1.0, 0.31): 0.13, (1.0, 1.0, 0.71): 0.23, (1.0, 0.3, 1.0): 0.13,
            (1.0, 0.7, 1.0): 0.14, (0.3, 1.0, 1.0): 0.11, (0.7, 1.0, 1.0): 0.16}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--agents", default="coni-mpc,cascaded")
    ap.add_argument("--out", default="docs/results_fixed_point.md")
    args = ap.parse_args()
    rows = []
    for agent in args.agents.split(","):
        for profile in ("ideal", "realistic"):
            for (r, v, om), paper in TABLE_II.items():
                res = coni_gym.evaluate(task="hover", agent=agent, target="circle", r=r, v=v,
                                        omega=om, episodes=args.episodes, seed=0,
                                        noise="paper", sim_profile=profile, progress=False)
                row = {"agent": agent, "profile": profile, "r": r, "v": v, "omega": om,
                       "paper_m": paper, "mean_error_m": res["mean_tracking_error"],
                       "mean_error_true_m": res["mean_tracking_error_true"],
                       "failure_rate": res["failure_rate"],
                       "solve_median_ms": res.get("solve_time_ms", {}).get("median")}
                rows.append(row)
                print(json.dumps(row), file=sys.stderr)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps(rows, indent=1))
    lines = [
        "# Fixed-point scheme: the paper's Table II configurations in simulation",
        "",
        f"HoverPoint-v0, circle target, paper noise, {args.episodes} episodes of 15 s each "
        "(seeds 0..), mean tracking error e_i by the paper's definition (from the noisy "
        "estimate) and against the true relative position. The paper's figures are its "
        "real-world experiments. Made by:",
        "",
        "    .venv/bin/python scripts/table2_fixed_point.py "
        f"--episodes {args.episodes}",
        "",
        "| agent | profile | (r, v, ω) | paper (real) [m] | e_mean est [m] | e_mean true [m] "
        "| failure rate | solve median [ms] |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for w in rows:
        solve = f"{w['solve_median_ms']:.3f}" if w["solve_median_ms"] is not None else "–"
        lines.append(f"| {w['agent']} | {w['profile']} | ({w['r']}, {w['v']}, {w['omega']}) | "
                     f"{w['paper_m']:.2f} | {w['mean_error_m']:.3f} | "
                     f"{w['mean_error_true_m']:.3f} | {w['failure_rate']:.2f} | {solve} |")
    lines += ["", "The estimate-based error includes the paper's position noise (σ = 0.025 m "
              "per axis, a mean norm of about 0.04 m by itself).", ""]
    out.write_text("\n".join(lines))
    print(out.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
