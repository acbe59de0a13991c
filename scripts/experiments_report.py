"""The experiments report: coarse (r, v, omega) grids for CoNi-MPC and the world-frame MPC on
Ray, their figures, sweep throughput and scaling, agents on several target motions, what breaks
the world-frame pipeline and where CoNi-MPC's own limits are. Writes docs/experiments.md, its
figures under docs/img/ and the raw sweep results under runs/sweeps/.

    .venv/bin/python scripts/experiments_report.py
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

import coni_gym
from coni_gym.config import config_dir
from coni_gym.experiments.figures import plot_sweep
from coni_gym.experiments.sweep import load_sweep, read_results, run_sweep

FULL_GRID = 9261


def _sweep(name: str, runs: Path, num_cpus: int, fresh: bool = True) -> dict:
    import ray

    out = runs / name
    if fresh and out.exists():
        shutil.rmtree(out)
    if ray.is_initialized():
        ray.shutdown()
    ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False,
             configure_logging=False)
    res = run_sweep(load_sweep(config_dir() / "sweeps" / f"{name}.yaml"), out, progress=True)
    ray.shutdown()
    df = read_results(out)
    ok = df[df["error"].isna()]
    res.update(errors=int(df["error"].notna().sum()),
               mean_error=float(ok["mean_tracking_error"].mean()),
               mean_error_true=float(ok["mean_tracking_error_true"].mean()),
               failure_rate=float(ok["failed"].astype(bool).mean()),
               median_error_ok=float(ok.loc[~ok["failed"].astype(bool),
                                            "mean_tracking_error"].median()))
    return res


def _eval(agent: str, target: str, tkw: dict, seeds: int = 3, **kw) -> dict:
    res = coni_gym.evaluate(task=kw.pop("task", "hover"), agent=agent, target=target,
                            target_kwargs=tkw, episodes=seeds, seed=0, progress=False, **kw)
    return {k: res[k] for k in ("mean_tracking_error", "mean_tracking_error_true",
                                "failure_rate", "success_rate")}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", default="runs/sweeps")
    ap.add_argument("--out", default="docs/experiments.md")
    ap.add_argument("--skip-sweeps", action="store_true")
    args = ap.parse_args()
    runs, img = Path(args.runs), Path("docs/img")
    img.mkdir(parents=True, exist_ok=True)
    report: dict = {}
    lines = ["# Experiments", "",
             "Everything here was produced on this project's 2-core machine (no GPU) by", "",
             "    .venv/bin/python scripts/experiments_report.py", "",
             "which runs the sweeps below on a local Ray instance (`coni-gym sweep FILE --out DIR"
             " [--address ADDR]` runs any of them alone; `coni-gym plot DIR` draws its figures)."
             " Raw results: `runs/sweeps/<name>/part-*.parquet`.", ""]

    if not args.skip_sweeps:
        lines += ["## Coarse grids (step 0.5): CoNi-MPC and the world-frame MPC", "",
                  "| sweep | agent | episodes | wall [s] | episodes/min | mean e (paper) [m] | "
                  "mean e (true) [m] | failure rate |", "| --- | --- | --- | --- | --- | --- | "
                  "--- | --- |"]
        for name in ("fixed_point_coarse", "fixed_point_coarse_world", "fixed_plan_coarse",
                     "fixed_plan_coarse_world"):
            res = _sweep(name, runs, num_cpus=2)
            figs = plot_sweep(runs / name, img)
            report[name] = {**res, **figs}
            agent = "world-mpc" if name.endswith("world") else "coni-mpc"
            lines.append(f"| {name} | {agent} | {res['episodes_run']} | {res['wall_s']:.0f} | "
                         f"{res['episodes_per_min']:.0f} | {res['mean_error']:.3f} | "
                         f"{res['mean_error_true']:.3f} | {res['failure_rate']:.2f} |")
        lines += [""]
        for name in ("fixed_point_coarse", "fixed_point_coarse_world", "fixed_plan_coarse",
                     "fixed_plan_coarse_world"):
            for f in report[name]["figures"]:
                lines.append(f"![{Path(f).stem}](img/{Path(f).name})")
        lines += [""]
        # throughput: one worker process vs two, and the projection for the full grid
        one = _sweep("fixed_point_coarse", runs / "scaling-1cpu", num_cpus=1)
        two = report["fixed_point_coarse"]
        report["scaling"] = {"1": one["episodes_per_min"], "2": two["episodes_per_min"]}
        proj = FULL_GRID / two["episodes_per_min"]
        speedup = two["episodes_per_min"] / one["episodes_per_min"]
        lines += ["## Sweep throughput", "",
                  f"Coarse fixed-point grid with CoNi-MPC (125 episodes of 15 s): "
                  f"{one['episodes_per_min']:.0f} episodes/min with one Ray worker process, "
                  f"{two['episodes_per_min']:.0f} with two (a second worker on the same machine "
                  f"as a stand-in for a cluster node: {speedup:.2f}x). "
                  f"Projected for the paper's full 9261-episode fixed-point grid "
                  f"(`configs/sweeps/fixed_point.yaml`) on this machine: {proj:.0f} minutes "
                  f"(failing episodes end early, so the coarse grid's mix of failures matters; "
                  f"the paper used 64 containers on a 64-core workstation).", ""]

    lines += ["## Agents on different target motions (HoverPoint, r = 1, paper noise)", "",
              "Three episodes (seeds 0-2) per cell; mean tracking error by the paper's "
              "definition / true / failure rate.", "",
              "| target | coni-mpc | world-mpc | world-mpc (turn-rate model) | cascaded | ppo |",
              "| --- | --- | --- | --- | --- | --- |"]
    targets = [("circle", {"v": 1.0, "omega": 0.5}), ("circle", {"v": 1.0, "omega": 1.0}),
               ("s-shape", {"v": 1.0, "omega": 1.0}), ("random", {"v": 1.0, "omega": 0.8}),
               ("deck", {"v": 1.0, "omega": 0.5})]
    report["targets"] = []
    for target, tkw in targets:
        cells = []
        for agent, akw in (("coni-mpc", {}), ("world-mpc", {}),
                           ("world-mpc", {"motion_model": "constant-turn-rate"}),
                           ("cascaded", {}), ("ppo", {})):
            try:
                r = _eval(agent, target, tkw, agent_kwargs=akw)
                cells.append(f"{r['mean_tracking_error']:.3f} / {r['mean_tracking_error_true']:.3f}"
                             f" / {r['failure_rate']:.2f}")
                report["targets"].append({"target": target, **tkw, "agent": agent, **akw, **r})
            except FileNotFoundError:
                cells.append("no checkpoint")
        lines.append(f"| {target} {tkw} | " + " | ".join(cells) + " |")
    lines += [""]

    lines += ["## What breaks the world-frame pipeline", "",
              "The world-frame MPC needs absolute estimates of both vehicles and a model of the "
              "target's motion. Circle target v = 1 m/s, HoverPoint r = 1, three seeds:", "",
              "| case | mean e (paper) [m] | mean e (true) [m] | failure rate |",
              "| --- | --- | --- | --- |"]
    cases = [("CoNi-MPC, ω = 0.5", "coni-mpc", {"v": 1.0, "omega": 0.5}, {}),
             ("world MPC, constant velocity, ω = 0.5", "world-mpc", {"v": 1.0, "omega": 0.5}, {}),
             ("world MPC, constant turn rate, ω = 0.5", "world-mpc", {"v": 1.0, "omega": 0.5},
              {"motion_model": "constant-turn-rate"}),
             ("world MPC, drift 0.05 m/√s", "world-mpc", {"v": 1.0, "omega": 0.5},
              {"drift": 0.05}),
             ("world MPC, drift 0.2 m/√s", "world-mpc", {"v": 1.0, "omega": 0.5}, {"drift": 0.2}),
             ("CoNi-MPC, ω = 1.5", "coni-mpc", {"v": 1.0, "omega": 1.5}, {}),
             ("world MPC, constant velocity, ω = 1.5", "world-mpc", {"v": 1.0, "omega": 1.5}, {}),
             ("world MPC, constant turn rate, ω = 1.5", "world-mpc", {"v": 1.0, "omega": 1.5},
              {"motion_model": "constant-turn-rate"})]
    report["world_breakdown"] = []
    for label, agent, tkw, akw in cases:
        r = _eval(agent, "circle", tkw, agent_kwargs=akw)
        report["world_breakdown"].append({"case": label, **r})
        lines.append(f"| {label} | {r['mean_tracking_error']:.3f} | "
                     f"{r['mean_tracking_error_true']:.3f} | {r['failure_rate']:.2f} |")
    lines += [""]

    lines += ["## Where CoNi-MPC's own limits are (ω, as the paper finds)", "",
              "HoverPoint r = 1, circle v = 1 m/s, one seed per ω, ideal and realistic profiles:",
              "", "| ω [rad/s] | ideal: e (paper) / true [m] | realistic: e (paper) / true [m] |",
              "| --- | --- | --- |"]
    report["omega_limits"] = []
    for om in (0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0):
        cells = []
        for prof in ("ideal", "realistic"):
            r = _eval("coni-mpc", "circle", {"v": 1.0, "omega": om}, seeds=1, sim_profile=prof)
            report["omega_limits"].append({"omega": om, "profile": prof, **r})
            fail = " (failed)" if r["failure_rate"] > 0 else ""
            cells.append(f"{r['mean_tracking_error']:.3f} / {r['mean_tracking_error_true']:.3f}"
                         f"{fail}")
        lines.append(f"| {om} | " + " | ".join(cells) + " |")
    lines += [""]
    out = Path(args.out)
    out.write_text("\n".join(lines) + "\n")
    out.with_suffix(".json").write_text(json.dumps(report, indent=1, default=float))
    print(out.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
