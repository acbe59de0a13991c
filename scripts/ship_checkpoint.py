"""Copy a training run's best checkpoint into ``agents/checkpoints/<algo>_<task>/`` with what
the loader and the docs read: ``model.zip`` (the run's ``best_model.zip``, else its final
``model.zip``), ``coni_gym.json``, ``config.yaml`` (with its seed), ``curve.json``,
``curve.png``, ``summary.json`` and, if the checkpoint was chosen on the validation suite
(``scripts/select_checkpoint.py``), ``selection.json``.

    .venv/bin/python scripts/ship_checkpoint.py runs/ppo_hover [--name ppo_hover]
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FILES = ("coni_gym.json", "config.yaml", "curve.json", "curve.png", "summary.json",
         "selection.json")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", help="a coni-gym train output directory")
    ap.add_argument("--name", default=None, help="checkpoint folder (default: <algo>_<task>)")
    args = ap.parse_args()
    run = Path(args.run)
    meta = json.loads((run / "coni_gym.json").read_text())
    name = args.name or f"{meta['algo']}_{meta['task']}"
    dest = ROOT / "agents" / "checkpoints" / name
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    best = run / "best_model.zip"
    shutil.copy(best if best.exists() else run / "model.zip", dest / "model.zip")
    for f in FILES:
        if (run / f).exists():
            shutil.copy(run / f, dest / f)
    print(f"shipped {best if best.exists() else run / 'model.zip'} -> {dest}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
