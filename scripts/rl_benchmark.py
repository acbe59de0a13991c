"""Shipped RL policies against CoNi-MPC and the cascaded baseline on the same held-out episodes,
and the learning curves of every shipped policy. Writes ``docs/rl_results.json``, the results
table between the markers in ``docs/rl.md`` and ``docs/img/rl_curves.png``.

    PYTHONPATH=. .venv/bin/python scripts/rl_benchmark.py [--split NAME ...] [--agents a,b]
        [--episodes N] [--no-docs] [--json]

The splits are the benchmark suite's (``configs/benchmark/v1.yaml``, :mod:`coni_gym.benchmark`:
the paper's Table II configurations, random, s-shape and deck targets with (r, v, omega) drawn
over the paper's ranges, orbit and rings), scored by ``coni_gym.benchmark.run_benchmark``, so the
numbers are the leaderboard's (``docs/benchmark.md``). Their seeds are fixed and never a
training (0..) or validation (10,000..) seed.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
CHECKPOINTS = ROOT / "agents" / "checkpoints"


#: the suite's splits this page reports (the RL tasks' own)
RL_SPLITS = ("table2-fixed-point", "hover-heldout", "table2-fixed-plan", "landing-heldout",
             "orbit", "rings")


def splits() -> dict[str, list[dict[str, Any]]]:
    """The suite's episodes of each split of :data:`RL_SPLITS`."""
    from coni_gym.benchmark import load_suite

    st = load_suite()
    return {name: st.splits[name].episodes for name in RL_SPLITS if name in st.splits}


def _agents_for(task: str, names: list[str]) -> list[str]:
    """The agents that apply to ``task`` (an RL name only where a checkpoint is shipped)."""
    out = []
    for name in names:
        if name in ("ppo", "sac", "td3") and not (CHECKPOINTS / f"{name}_{task}" /
                                                   "model.zip").exists():
            continue
        meta = CHECKPOINTS / name / "coni_gym.json"
        if meta.exists() and json.loads(meta.read_text()).get("task") != task:
            continue
        out.append(name)
    return out


def _spec(name: str) -> str:
    """An agent name, or a shipped checkpoint folder (``rlzoo_ppo_hover``) as its zip."""
    if (CHECKPOINTS / name / "model.zip").exists():
        return str(CHECKPOINTS / name / "model.zip")
    return name


def _fingerprint(rows: list[dict[str, Any]], agent: str) -> str:
    """Changes when the episodes or the agent's checkpoint change (for a controller: the
    episodes only; delete the cache after changing a controller)."""
    import hashlib

    h = hashlib.sha256(json.dumps(rows, sort_keys=True).encode())
    spec = Path(_spec(agent))
    if spec.is_file():
        h.update(spec.read_bytes())
    elif agent in ("ppo", "sac", "td3"):
        task = rows[0]["task"]
        h.update((CHECKPOINTS / f"{agent}_{task}" / "model.zip").read_bytes())
    return h.hexdigest()[:12]


def run_split(split: str, agent: str) -> dict[str, Any]:
    """The benchmark's summary of ``agent`` on ``split`` (with ``wall_time_s``)."""
    from coni_gym.benchmark import run_benchmark

    t0 = time.perf_counter()
    res = run_benchmark(_spec(agent), splits=[split], progress=False)
    out = dict(res["splits"][split])
    out["wall_time_s"] = time.perf_counter() - t0
    out["suite_version"] = res["version"]
    return out


def plot_curves(path: Path) -> list[str]:
    """One panel per shipped policy: its validation metric over training wall time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = sorted(p for p in CHECKPOINTS.iterdir() if (p / "curve.json").exists())
    fig, axes = plt.subplots(1, len(runs), figsize=(4.2 * len(runs), 3.4), squeeze=False)
    for ax, run in zip(axes[0], runs, strict=True):
        curve = json.loads((run / "curve.json").read_text())
        wall = [c["wall_s"] / 60 for c in curve]
        err = [c.get("mean_tracking_error_true") for c in curve]
        if any(e is not None for e in err):
            ax.plot(wall, [math.nan if e is None else e for e in err], "o-", ms=3,
                    label="true error [m]")
            ax.set_yscale("log")
        if curve and curve[0].get("source"):
            ax.set_title(f"{run.name}\n({curve[0]['source']})", fontsize=8)
        ax.set_xlabel("training wall time [min]")
        if not (curve and curve[0].get("source")):
            ax.set_title(run.name, fontsize=10)
        ax2 = ax.twinx()
        ax2.plot(wall, [c["success_rate"] for c in curve], "s--", ms=3, color="C1",
                 label="success rate")
        ax2.set_ylim(-0.05, 1.05)
        if ax is axes[0][0]:
            ax.set_ylabel("mean true tracking error [m] (validation set)")
        if ax is axes[0][-1]:
            ax2.set_ylabel("success rate (validation set)")
        lines = ax.get_legend_handles_labels()[0] + ax2.get_legend_handles_labels()[0]
        ax.legend(lines, [h.get_label() for h in lines], fontsize=7, loc="upper right")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return [r.name for r in runs]


#: the RL issue's goals per shipped policy: (split, metric, goal, "<=" or ">=")
GOALS = {"hover": [("table2-fixed-point", "mean_tracking_error_true", 0.035, "<="),
                   ("hover-heldout", "mean_tracking_error_true", 0.035, "<="),
                   ("table2-fixed-point", "failure_rate", 0.0, "<="),
                   ("hover-heldout", "failure_rate", 0.0, "<=")],
         "landing": [("table2-fixed-plan", "success_rate", 0.9, ">="),
                     ("landing-heldout", "success_rate", 0.9, ">=")],
         "orbit": [("orbit", "failure_rate", 0.0, "<=")],
         "rings": [("rings", "success_rate", 0.75, ">=")]}


def training_table() -> list[str]:
    """How each shipped policy was trained, from its checkpoint's ``summary.json`` (or, for the
    rl-zoo3 one, its ``curve.json``)."""
    lines = ["| policy | config (seed) | training | checkpoint shipped (validation suite, seeds "
             "10,000+) |", "| --- | --- | --- | --- |"]
    for run in sorted(p for p in CHECKPOINTS.iterdir() if (p / "coni_gym.json").exists()):
        meta = json.loads((run / "coni_gym.json").read_text())
        summ = run / "summary.json"
        if summ.exists():
            s = json.loads(summ.read_text())
            best = s.get("best") or {}
            cfg = f"`configs/rl/{s['algo']}_{s['task']}.yaml` ({s['seed']})"
            chosen = (f"{best['timesteps'] / 1e6:.1f}M steps: in-run set success "
                      f"{best['success']:.2f}, e_true {best['error']:.3f} m" if best else "final")
            if (run / "selection.json").exists():  # scripts/select_checkpoint.py chose it
                sel = json.loads((run / "selection.json").read_text())
                row = next(c for c in sel["candidates"] if c["checkpoint"] == sel["chosen"])
                at = (f"{row['timesteps'] / 1e6:.1f}M steps" if row.get("timesteps")
                      else Path(sel["chosen"]).stem)  # a run without kept checkpoints
                chosen = (f"{at}, the best of "
                          f"{len(sel['candidates'])} kept on {' + '.join(sel['splits'])}: success "
                          f"{row['success_rate']:.2f}, e_true {row['mean_tracking_error_true']:.3f} m")
            lines.append(
                f"| {s['algo'].upper()} {s['task']} | {cfg} | {s['wall_time_s'] / 60:.1f} min, "
                f"{s['timesteps'] / 1e6:.1f}M steps ({s['steps_per_s'] / 1e3:.1f}k steps/s) | "
                f"{chosen} |")
        elif (run / "curve.json").exists():
            curve = json.loads((run / "curve.json").read_text())
            last = curve[-1] if curve else {}
            lines.append(f"| {meta.get('algo', '').upper()} {meta.get('task', '')} (rl-zoo3, "
                         f"plain) | `configs/rl_zoo/ppo.yml` | {last.get('wall_s', 0) / 60:.1f} "
                         f"min, {last.get('timesteps', 0) / 1e6:.1f}M steps | the final model "
                         "(rl-zoo3 keeps no validation set) |")
    return lines


def goals_table(res: dict[str, Any]) -> list[str]:
    """The shipped RL policies (PPO, and SAC where one is shipped) against the RL issue's
    goals."""
    lines = ["| task | split | metric | PPO | SAC | CoNi-MPC | goal | met (PPO / SAC) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]

    def met(x: float | None, goal: float, op: str) -> str:
        if x is None:
            return "-"
        return "yes" if (x <= goal + 1e-12 if op == "<=" else x >= goal - 1e-12) else "no"

    for task, checks in GOALS.items():
        for split, metric, goal, op in checks:
            by = res["splits"].get(split, {})
            ppo, sac = by.get("ppo", {}).get(metric), by.get("sac", {}).get(metric)
            mpc = by.get("coni-mpc", {}).get(metric)
            if ppo is None and sac is None:
                continue
            lines.append(f"| {task} | {split} | {metric} | "
                         + " | ".join("-" if x is None else f"{x:.3f}" for x in (ppo, sac, mpc))
                         + f" | {op} {goal:g} | {met(ppo, goal, op)} / {met(sac, goal, op)} |")
    return lines


def markdown(res: dict[str, Any], command: str) -> str:
    lines = [f"Made by `{command}` at commit {res['commit']} (the benchmark suite's splits, "
             "deterministic policies).", "",
             "| split | episodes | agent | e_mean est [m] | e_mean true [m] | failure rate | "
             "success rate | task metric |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for split, by_agent in res["splits"].items():
        for agent, s in by_agent.items():
            extra = ""
            if s.get("touchdown_speed") is not None:
                extra = f"touchdown {s['touchdown_rate']:.0%}, {s['touchdown_speed']:.2f} m/s"
            if s.get("rings_passed") is not None:
                extra = f"rings passed {s['rings_passed']:.2f} / 4"
            lines.append(f"| {split} | {s['episodes']} | {agent} | {s['mean_tracking_error']:.3f}"
                         f" | {s['mean_tracking_error_true']:.3f} | {s['failure_rate']:.2f} | "
                         f"{s['success_rate']:.2f} | {extra} |")
    lines += ["", "How each shipped policy was trained:", "", *training_table(), "",
              "Against the goals of the RL issue (the shipped checkpoints):", "",
              *goals_table(res)]
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--split", action="append", default=None)
    ap.add_argument("--agents", default="ppo,sac,rlzoo_ppo_hover,coni-mpc,cascaded")
    ap.add_argument("--no-docs", action="store_true", help="print only, write nothing")
    ap.add_argument("--cache", default="runs/rl_benchmark_cache.json",
                    help="per (split, agent) results reused when the split's episodes and the "
                         "agent's checkpoint are unchanged ('' to switch off)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    import torch

    torch.set_num_threads(1)
    all_splits = splits()
    names = args.split or list(all_splits)
    bad = sorted(set(names) - set(all_splits))
    if bad:
        ap.error(f"unknown split(s) {bad}; valid: {list(all_splits)}")
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                            capture_output=True, text=True).stdout.strip()
    res: dict[str, Any] = {"commit": commit, "splits": {}}
    cache_path = ROOT / args.cache if args.cache else None
    cache = json.loads(cache_path.read_text()) if cache_path and cache_path.exists() else {}
    for split in names:
        rows = all_splits[split]
        res["splits"][split] = {}
        for agent in _agents_for(rows[0]["task"], args.agents.split(",")):
            key = f"{split}|{agent}|{_fingerprint(rows, agent)}"
            s = cache.get(key) or run_split(split, agent)
            cache[key] = s
            if cache_path:
                cache_path.parent.mkdir(parents=True, exist_ok=True)
                cache_path.write_text(json.dumps(cache, default=float))
            res["splits"][split][agent] = s
            print(f"{split:20s} {agent:16s} e_true {s['mean_tracking_error_true']:.3f} "
                  f"fail {s['failure_rate']:.2f} success {s['success_rate']:.2f} "
                  f"({s['wall_time_s']:.0f} s)", file=sys.stderr)
    command = "PYTHONPATH=. .venv/bin/python scripts/rl_benchmark.py " + " ".join(sys.argv[1:])
    table = markdown(res, command.strip())
    if not args.no_docs:
        (ROOT / "docs" / "rl_results.json").write_text(json.dumps(res, indent=1, default=float))
        res["curves"] = plot_curves(ROOT / "docs" / "img" / "rl_curves.png")
        doc = ROOT / "docs" / "rl.md"
        text = doc.read_text()
        start, end = "<!-- rl-results:start -->", "<!-- rl-results:end -->"
        if start in text and end in text:
            text = text[:text.index(start) + len(start)] + "\n" + table + "\n" + \
                text[text.index(end):]
            doc.write_text(text)
    if args.json:
        print(json.dumps({k: v for k, v in res.items()}, indent=1, default=float))
    else:
        print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
