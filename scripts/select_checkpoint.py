"""Choose a training run's checkpoint on the validation suite, not on the run's few in-run episodes.

    .venv/bin/python scripts/select_checkpoint.py runs/landing --split landing-val \\
        --split landing-val-wide [--apply]

``coni-gym train`` keeps as ``best_model.zip`` the checkpoint that did best on its in-run
evaluation set: a handful of episodes (five for landing), so the choice between checkpoints a
few tenths of success apart is mostly luck. With ``eval.keep_checkpoints: true`` the run also
keeps every checkpoint evaluated at the curriculum's full ranges (``checkpoints/step_<N>.zip``).
This script scores each of them on the named splits of the validation suite (seeds 10,000+,
never a benchmark seed; the benchmark suite itself is refused), ranks them by success rate over
all the splits' episodes, then by lower mean true error, prints the table and writes it to the
run's ``selection.json``. ``--apply`` copies the chosen checkpoint to ``best_model.zip`` (the
in-run choice is kept as ``best_in_run.zip``), which ``scripts/ship_checkpoint.py`` then ships
with the table.

Each checkpoint's episodes are written under ``selection/<suite version>/<checkpoint>/`` as the
benchmark writes them, so a selection that is stopped resumes where it stopped (and one on an
edited suite starts afresh). A run without kept
checkpoints is scored on its ``best_model.zip`` and ``model.zip``.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import sys
from pathlib import Path
from typing import Any

from tqdm import tqdm

from coni_gym.benchmark import load_suite, run_benchmark
from coni_gym.config import ConfigError, one_line
from coni_gym.rl.train import CHECKPOINT_DIR, checkpoint_rank

#: the suite checkpoints are chosen on, and the one they must never be chosen on
VALIDATION_SUITE = "validation"
#: the benchmark suites' names (coni-gym-v1, ...); the validation suite is coni-gym-validation
BENCHMARK_SUITE_NAME = re.compile(r"^coni-gym-v\d+$")
_STEP = re.compile(r"^step_(\d+)\.zip$")


def candidates(run: Path) -> list[tuple[str, Path, int | None]]:
    """(name, path, training steps or None) of the checkpoints to score, in training order."""
    kept = run / CHECKPOINT_DIR
    steps = sorted((int(m.group(1)), p) for p in (kept.iterdir() if kept.is_dir() else [])
                   if (m := _STEP.match(p.name)))
    if steps:
        return [(p.stem, p, n) for n, p in steps]
    found = [(p.stem, p, None) for p in (run / "best_model.zip", run / "model.zip") if p.exists()]
    if not found:
        raise ConfigError(f"run: {run} has no checkpoints ({CHECKPOINT_DIR}/step_<N>.zip, "
                          f"best_model.zip or model.zip); give a coni-gym train output directory")
    return found


def score(res: dict[str, Any], splits: list[str]) -> dict[str, Any]:
    """Success rate and mean true error over all the splits' episodes (weighted by episodes)."""
    missing = [s for s in splits if s not in res["splits"]]
    if missing:
        raise ConfigError(f"--split: {', '.join(missing)} not scored for {res['agent']} (a "
                          f"split of another task? skipped: {res['skipped']})")
    if res["errors"]:
        raise ConfigError(f"{res['agent']}: {res['errors']} episode(s) raised: "
                          f"{res['first_error']}")
    per = {s: {k: res["splits"][s][k] for k in ("episodes", "success_rate",
                                                 "mean_tracking_error_true", "failure_rate")}
           for s in splits}
    n = sum(p["episodes"] for p in per.values())

    def pooled(key: str) -> float:
        return sum(p[key] * p["episodes"] for p in per.values()) / n

    return {"episodes": n, "success_rate": pooled("success_rate"),
            "mean_tracking_error_true": pooled("mean_tracking_error_true"),
            "failure_rate": pooled("failure_rate"), "splits": per}


def select(run: Path, splits: list[str], suite: str = VALIDATION_SUITE, apply: bool = False,
           executor: str = "ray", progress: bool = True) -> dict[str, Any]:
    if not run.is_dir():
        raise ConfigError(f"run: {run} is not a directory; give a coni-gym train output directory")
    st = load_suite(suite)
    if BENCHMARK_SUITE_NAME.match(st.name):
        raise ConfigError(f"--suite: {st.name} is a benchmark suite; choose checkpoints on "
                          f"the validation suite ({VALIDATION_SUITE!r}), then score them on it")
    if not splits:
        raise ConfigError(f"--split: name at least one split of {st.name}; valid: "
                          f"{', '.join(st.splits)}")
    rows = []
    for name, path, steps in tqdm(candidates(run), desc=f"select {run.name}", unit="ckpt",
                           file=sys.stderr, disable=not progress):
        res = run_benchmark(str(path), splits=splits, suite=suite, progress=False,
                            out=run / "selection" / st.version / name, executor=executor)
        rows.append({"checkpoint": str(path.relative_to(run)), "timesteps": steps,
                     **score(res, splits)})
    chosen = max(rows, key=lambda r: checkpoint_rank(r["success_rate"],
                                                      r["mean_tracking_error_true"]))
    selection = {"suite": st.name, "version": st.version, "splits": splits,
                 "chosen": chosen["checkpoint"], "applied": apply, "candidates": rows}
    (run / "selection.json").write_text(json.dumps(selection, indent=1) + "\n")
    if apply:
        best = run / "best_model.zip"
        if best.exists() and not (run / "best_in_run.zip").exists():
            shutil.copy(best, run / "best_in_run.zip")
        if (run / chosen["checkpoint"]).resolve() != best.resolve():
            shutil.copy(run / chosen["checkpoint"], best)
    return selection


def table(selection: dict[str, Any]) -> str:
    splits = selection["splits"]
    head = ["checkpoint", "success", "e_true [m]", *(f"{s} success" for s in splits)]
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for row in selection["candidates"]:
        mark = " (chosen)" if row["checkpoint"] == selection["chosen"] else ""
        cells = [f"{row['checkpoint']}{mark}", f"{row['success_rate']:.3f}",
                 f"{row['mean_tracking_error_true']:.3f}",
                 *(f"{row['splits'][s]['success_rate']:.3f}" for s in splits)]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="a coni-gym train output directory")
    ap.add_argument("--split", action="append", default=[],
                    help="a split of the validation suite (repeatable), e.g. landing-val")
    ap.add_argument("--suite", default=VALIDATION_SUITE,
                    help="the suite to choose on (default: validation; never a benchmark suite)")
    ap.add_argument("--apply", action="store_true",
                    help="copy the chosen checkpoint to best_model.zip (the old as best_in_run.zip)")
    ap.add_argument("--executor", choices=("ray", "inline"), default="ray")
    args = ap.parse_args(argv)
    try:
        selection = select(args.run, args.split, args.suite, args.apply, args.executor)
    except ConfigError as err:
        print(f"select_checkpoint: {one_line(err)}", file=sys.stderr)
        return 2
    print(table(selection))
    print(f"chosen: {selection['chosen']}" + (" -> best_model.zip" if args.apply else
                                              " (--apply copies it to best_model.zip)"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
