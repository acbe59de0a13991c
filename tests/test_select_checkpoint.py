"""scripts/select_checkpoint.py: a run's kept checkpoints scored on a validation suite, the
best by success then true error, applied to best_model.zip; benchmark suites refused."""

from __future__ import annotations

import importlib.util
import json
import textwrap
from pathlib import Path

import pytest

from coni_gym.config import ConfigError
from coni_gym.rl.train import load_train_config, train

ROOT = Path(__file__).resolve().parents[1]

SUITE = """
suite: tiny-validation
description: two short hover episodes and one landing for tests
splits:
  hover-a:
    description: hover
    episodes:
      - {task: hover, target: circle, r: 1.0, v: 1.0, omega: 0.5, noise: paper, seed: 10000,
         env_kwargs: {max_episode_steps: 30}}
  hover-b:
    description: hover
    episodes:
      - {task: hover, target: s-shape, r: 0.5, v: 0.5, omega: 0.7, noise: paper, seed: 10001,
         env_kwargs: {max_episode_steps: 30}}
  landing:
    description: a split of another task
    episodes:
      - {task: landing, target: circle, r: 3.0, v: 1.0, omega: 0.3, noise: paper, seed: 10002,
         env_kwargs: {max_episode_steps: 30}}
"""


def _script():
    spec = importlib.util.spec_from_file_location("select_checkpoint",
                                                  ROOT / "scripts" / "select_checkpoint.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sel") / "run"
    cfg = load_train_config(None, algo="ppo", task="hover", timesteps=1536, num_envs=4,
                            algo_kwargs={"n_steps": 128, "batch_size": 256, "n_epochs": 1},
                            eval={"every_steps": 512, "configs": [[1.0, 1.0, 0.5]],
                                  "max_episode_steps": 20, "keep_checkpoints": True})
    train(cfg, out, progress=False)
    return out


def test_training_keeps_every_full_range_checkpoint_beside_its_task(run):
    curve = json.loads((run / "curve.json").read_text())
    kept = {p.name for p in (run / "checkpoints").glob("step_*.zip")}
    # every evaluation, the final one included (at the last step, it may evaluate twice)
    assert kept == {f"step_{c['timesteps']}.zip" for c in curve} and len(kept) >= 3
    assert [c["checkpoint"] for c in curve] == [f"checkpoints/step_{c['timesteps']}.zip"
                                               for c in curve]
    assert json.loads((run / "checkpoints" / "coni_gym.json").read_text())["task"] == "hover"


def test_selection_scores_every_checkpoint_and_applies_the_best(run, tmp_path):
    sc = _script()
    suite = tmp_path / "suite.yaml"
    suite.write_text(textwrap.dedent(SUITE))
    in_run = (run / "best_model.zip").read_bytes()
    sel = sc.select(run, ["hover-a", "hover-b"], suite=suite, apply=True, executor="inline",
                    progress=False)
    rows = sel["candidates"]
    assert len(rows) == len(list((run / "checkpoints").glob("step_*.zip")))
    for r in rows:
        assert r["episodes"] == 2 and set(r["splits"]) == {"hover-a", "hover-b"}
        per = r["splits"]
        assert r["mean_tracking_error_true"] == pytest.approx(
            (per["hover-a"]["mean_tracking_error_true"] + per["hover-b"]["mean_tracking_error_true"]) / 2)
    best = min(rows, key=lambda r: (-r["success_rate"], r["mean_tracking_error_true"]))
    assert sel["chosen"] == best["checkpoint"]
    assert (run / "best_model.zip").read_bytes() == (run / sel["chosen"]).read_bytes()
    assert (run / "best_in_run.zip").read_bytes() == in_run
    assert json.loads((run / "selection.json").read_text())["chosen"] == sel["chosen"]
    assert "(chosen)" in sc.table(sel)
    # resumed from selection/<suite version>/<checkpoint>/, not run again: the same numbers
    again = sc.select(run, ["hover-a", "hover-b"], suite=suite, executor="inline", progress=False)
    assert again["candidates"] == rows
    # an edited suite is another version: scored afresh, not refused as another run's rows
    suite.write_text(textwrap.dedent(SUITE).replace("two short hover", "2 short hover"))
    edited = sc.select(run, ["hover-a"], suite=suite, executor="inline", progress=False)
    assert edited["version"] != sel["version"] and len(edited["candidates"]) == len(rows)


def test_selection_refuses_the_benchmark_and_other_tasks_splits(run, tmp_path, capsys):
    sc = _script()
    with pytest.raises(ConfigError, match="benchmark suite"):
        sc.select(run, ["hover-heldout"], suite="v1", executor="inline", progress=False)
    # the validation suite itself passes that check (and then names the split it lacks)
    with pytest.raises(ConfigError, match="unknown split 'hover-heldout'"):
        sc.select(run, ["hover-heldout"], suite="validation", executor="inline", progress=False)
    suite = tmp_path / "suite.yaml"
    suite.write_text(textwrap.dedent(SUITE))
    with pytest.raises(ConfigError, match="landing"):
        sc.select(run, ["landing"], suite=suite, executor="inline", progress=False)
    assert sc.main([str(tmp_path / "nothing"), "--split", "hover-a"]) == 2
    assert "not a directory" in capsys.readouterr().err
