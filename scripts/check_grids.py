"""Do the committed grids still come out of today's code? Rerun a fixed slice of each grid in
``data/grids/`` (the same sweep file, a few of its (r, v, omega) values; every row of a grid
depends only on its own parameters and seed) and compare it row by row with the stored rows.

    PYTHONPATH=. .venv/bin/python scripts/check_grids.py [--grid fixed_point ...] [--tol 1e-6]

Prints one JSON object (per grid: rows compared, the largest differences of the metrics, whether
failures and episode lengths agree); exit status 1 when a difference exceeds ``--tol`` or a
failure flag differs: then the grid is stale and ``reproduce_docs.py --only grids --run-grids``
reruns it.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: the slice rerun of each grid (values on the grid's own steps)
SLICES = {
    "fixed_point": {"r": [0.3, 1.0, 1.7], "v": [0.3, 1.0, 2.0], "omega": [0.31, 0.71, 1.01, 2.01]},
    "fixed_point_world": {"r": [0.3, 1.0, 1.7], "v": [0.3, 1.0, 2.0], "omega": [0.31, 1.01]},
    "fixed_plan": {"r": [3.3, 4.0], "v": [0.3, 1.0], "omega": [0.31, 0.71, 1.01]},
    "fixed_plan_world": {"r": [3.3, 4.0], "v": [0.3, 1.0], "omega": [0.31, 1.01]},
}
METRICS = ("mean_tracking_error", "mean_tracking_error_true", "control_effort")


def check(name: str, num_cpus: int | None) -> dict:
    import numpy as np
    import pandas as pd

    from coni_gym.experiments.sweep import load_sweep, read_results, run_sweep

    cfg = load_sweep(ROOT / "configs" / "sweeps" / f"{name}.yaml")
    cfg = dataclasses.replace(cfg, grid=SLICES[name], name=f"{name}_check")
    with tempfile.TemporaryDirectory(prefix="coni-gym-check-") as tmp:
        run_sweep(cfg, tmp, num_cpus=num_cpus, progress=False)
        new = read_results(tmp)
    old = pd.read_parquet(ROOT / "data" / "grids" / f"{name}.parquet")
    keys = ["r", "v", "omega"]
    for df in (new, old):
        df[keys] = df[keys].round(4)
    both = new.merge(old, on=keys, suffixes=("_new", "_old"))
    out: dict = {"rows": int(len(both)), "of": int(len(new))}
    for m in METRICS:
        out[f"{m}_max_abs_diff"] = float(np.max(np.abs(both[f"{m}_new"] - both[f"{m}_old"])))
    out["failed_equal"] = bool((both["failed_new"] == both["failed_old"]).all())
    out["steps_equal"] = bool((both["steps_new"] == both["steps_old"]).all())
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", action="append", choices=sorted(SLICES),
                    help="a grid to check (repeatable; default: every grid in data/grids/)")
    ap.add_argument("--tol", type=float, default=1e-6, help="largest accepted metric difference")
    ap.add_argument("--num-cpus", type=int, default=None, help="Ray workers (default: all)")
    args = ap.parse_args()
    names = args.grid or [n for n in SLICES if (ROOT / "data" / "grids" / f"{n}.parquet").exists()]
    res = {n: check(n, args.num_cpus) for n in names}
    ok = all(r["rows"] == r["of"] and r["failed_equal"] and r["steps_equal"]
             and all(r[f"{m}_max_abs_diff"] <= args.tol for m in METRICS) for r in res.values())
    print(json.dumps({"ok": ok, "tol": args.tol, "grids": res}, indent=1))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
