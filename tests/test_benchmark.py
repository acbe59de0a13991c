"""The benchmark: suites as validated data with a content version, any agent by spec
(registered, module:attr from outside the repo, SB3 .zip), deterministic and resumable results,
input errors before any work, the batched runner's rows equal to single-env runs."""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from coni_gym.benchmark import (
    BenchmarkError,
    load_suite,
    run_benchmark,
    scorecard,
    suite_version,
)
from coni_gym.config import ConfigError
from coni_gym.envs.runner import COMPILE_NOTICE
from coni_gym.evaluation import drop_timing

ROOT = Path(__file__).resolve().parents[1]
V1_SPLITS = {"table2-fixed-point", "table2-fixed-plan", "hover-heldout", "landing-heldout",
             "orbit", "rings", "realistic", "field"}

TINY = """
suite: tiny
description: two short splits for tests
splits:
  hover:
    description: hover, two targets
    episodes:
      - {task: hover, target: circle, r: 1.0, v: 1.0, omega: 0.31, sim_profile: ideal, noise: paper, seed: 0, env_kwargs: {max_episode_steps: 60}}
      - {task: hover, target: s-shape, r: 0.5, v: 0.5, omega: 0.71, sim_profile: ideal, noise: paper, seed: 1, env_kwargs: {max_episode_steps: 60}}
      - {task: hover, target: circle, r: 1.0, v: 0.3, omega: 1.0, sim_profile: ideal, noise: paper, seed: 2, env_kwargs: {max_episode_steps: 60}}
  orbit:
    description: one orbit
    episodes:
      - {task: orbit, target: circle, r: 1.5, v: 0.5, omega: 0.3, seed: 3, env_kwargs: {max_episode_steps: 40}}
  future:
    description: a profile this coni-gym lacks
    requires: {sim_profile: no-such-profile}
    episodes:
      - {task: hover, target: circle, sim_profile: no-such-profile, seed: 4}
"""  # noqa: E501 (one flow mapping per episode, as in the shipped suite)

CONTROLLER = '''
import numpy as np


class Hold:
    """A controller outside the repository: holds the hover command (ignores the obs)."""

    def __init__(self, env, gain=1.0):
        self.hover = np.asarray(env.unwrapped.limits.to_action(np.array([9.81, 0, 0, 0])),
                                dtype=np.float32) * gain
        self.resets = 0

    def reset(self, seed=None):
        self.resets += 1

    def act(self, obs, info):
        return self.hover


def make():
    """A factory without the env."""
    return Zero()


class Zero:
    def reset(self, seed=None):
        pass

    def act(self, obs, info):
        return np.zeros(4, dtype=np.float32)
'''


@pytest.fixture
def tiny(tmp_path):
    p = tmp_path / "tiny.yaml"
    p.write_text(textwrap.dedent(TINY))
    return p


def _cli(*args, env=None, cwd=None, timeout=600):
    e = {**os.environ, **(env or {})}
    e["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), (env or {}).get("PYTHONPATH"),
                                                    os.environ.get("PYTHONPATH")]))
    return subprocess.run([sys.executable, "-m", "coni_gym.cli", *args], capture_output=True,
                          text=True, env=e, cwd=cwd or ROOT, timeout=timeout)


# -- suites -----------------------------------------------------------------------------------
def test_v1_loads_with_its_splits_and_a_content_version():
    s = load_suite("v1")
    assert set(s.splits) == V1_SPLITS
    assert len(s.version) == 12 and int(s.version, 16) >= 0
    assert load_suite("v1").version == s.version
    fp = s.splits["table2-fixed-point"].episodes
    assert {(e["r"], e["v"], e["omega"]) for e in fp} == {
        (1.0, 1.0, 0.31), (1.0, 1.0, 0.71), (1.0, 0.3, 1.0), (1.0, 0.7, 1.0), (0.3, 1.0, 1.0),
        (0.7, 1.0, 1.0)}
    assert all(e["task"] == "landing" for e in s.splits["table2-fixed-plan"].episodes)
    for name in ("hover-heldout", "landing-heldout"):
        eps = s.splits[name].episodes
        assert {e["target"] for e in eps} == {"random", "s-shape", "deck"}
        lo, hi = (0.0, 2.0) if name.startswith("hover") else (3.0, 5.0)
        assert all(lo <= e["r"] <= hi and 0 <= e["v"] <= 2 and 0.01 <= e["omega"] <= 2.01
                   for e in eps)
    assert {e["task"] for e in s.splits["realistic"].episodes} == {"hover", "landing", "orbit",
                                                                   "rings"}
    assert all(e["sim_profile"] == "realistic" and e["env_kwargs"]["randomize"]
               for e in s.splits["realistic"].episodes)
    assert s.splits["field"].requires == {"sim_profile": "field"}


def test_the_committed_suite_is_what_its_generator_writes():
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "make_benchmark_suite.py"),
                           "--check"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_version_is_the_hash_of_the_content(tiny, tmp_path):
    from coni_gym.config import load_yaml

    s = load_suite(tiny)
    assert s.version == suite_version(load_yaml(tiny))
    other = tmp_path / "other.yaml"
    other.write_text(tiny.read_text().replace("seed: 2,", "seed: 5,"))
    assert load_suite(other).version != s.version


@pytest.mark.parametrize("old,new,match", [
    ("task: orbit", "task: swim", r"split 'orbit' episode 0: unknown task 'swim'"),
    ("target: s-shape", "target: zigzag", r"unknown target 'zigzag'"),
    ("omega: 0.31,", "omega: .nan,", r"finite"),
    ("seed: 3,", "seed: -3,", r"'seed' must be an integer"),
    ("seed: 3,", "seed: 3, wind: 2,", r"unknown key\(s\) \['wind'\]"),
    ("r: 1.5, v: 0.5", "r: -1.5, v: 0.5", r"'r' must be >= 0"),
    ("seed: 2,", "seed: 0,", None),  # the same episode as episode 0 (only r, v differ: fine)
    ("v: 0.3, omega: 1.0, sim_profile: ideal, noise: paper, seed: 2",
     "v: 1.0, omega: 0.31, sim_profile: ideal, noise: paper, seed: 0",
     r"episode 2: the same episode as episode 0"),
    ("noise: paper, seed: 1", "noise: loud, seed: 1", r"unknown noise 'loud'"),
    ("target: s-shape, r: 0.5", "target_kwargs: {roll_deg: 3}, target: s-shape, r: 0.5",
     r"roll_deg"),
])
def test_bad_suites_fail_on_load_naming_the_episode(tiny, tmp_path, old, new, match):
    text = tiny.read_text()
    assert old in text
    p = tmp_path / "bad.yaml"
    p.write_text(text.replace(old, new, 1))
    if match is None:
        load_suite(p)
        return
    with pytest.raises(ConfigError, match=match):
        load_suite(p)


def test_a_split_needing_a_missing_profile_loads_and_is_skipped(tiny):
    s = load_suite(tiny)
    assert s.splits["future"].unavailable and "no-such-profile" in s.splits["future"].unavailable
    with pytest.raises(BenchmarkError, match="split 'future' needs sim_profile"):
        run_benchmark("cascaded", splits=["future"], suite=tiny, executor="inline",
                      progress=False)


# -- running ----------------------------------------------------------------------------------
def test_inline_run_is_deterministic_and_skips_what_it_cannot_run(tiny):
    a = run_benchmark("cascaded", suite=tiny, executor="inline", progress=False)
    b = run_benchmark("cascaded", suite=tiny, executor="inline", progress=False)
    assert drop_timing(a) == drop_timing(b)
    assert a["suite"] == "tiny" and a["version"] == load_suite(tiny).version
    assert set(a["splits"]) == {"hover", "orbit"}
    h = a["splits"]["hover"]
    assert h["episodes"] == 3 and h["errors"] == 0
    for k in ("mean_tracking_error", "mean_tracking_error_true", "failure_rate", "success_rate"):
        assert isinstance(h[k], float)
    assert set(h["act_time_ms"]) == {"median", "p99"}
    assert [s["split"] for s in a["skipped"]] == ["future"]
    assert "| hover | 3 |" in scorecard(a)


def test_batched_mpc_rows_equal_evaluate(tiny):
    """The benchmark runs CoNi-MPC batched; each episode equals coni_gym.evaluate's."""
    from coni_gym import evaluate

    res = run_benchmark("coni-mpc", splits=["hover"], suite=tiny, executor="inline",
                        progress=False)
    eps = load_suite(tiny).splits["hover"].episodes
    errs = []
    for ep in eps:
        one = evaluate(task="hover", agent="coni-mpc", target=ep["target"], r=ep["r"], v=ep["v"],
                       omega=ep["omega"], seed=ep["seed"], noise="paper",
                       env_kwargs={"max_episode_steps": 60})
        errs.append(one["mean_tracking_error"])
    assert res["splits"]["hover"]["mean_tracking_error"] == pytest.approx(
        sum(errs) / len(errs), rel=0, abs=0)


def test_out_keeps_rows_resumes_and_refuses_another_agent(tiny, tmp_path):
    import pandas as pd

    out = tmp_path / "bench"
    first = run_benchmark("cascaded", suite=tiny, out=out, executor="inline", progress=False)
    assert first["episodes_run"] == 4
    parts = list(out.glob("part-*.parquet"))
    assert parts and (out / "scorecard.md").is_file() and (out / "summary.json").is_file()
    rows = pd.concat([pd.read_parquet(p) for p in parts])
    assert len(rows) == 4 and set(rows["split"]) == {"hover", "orbit"}
    assert {"mean_tracking_error", "seed", "id", "version", "act_time_median_ms"} <= set(rows)
    again = run_benchmark("cascaded", suite=tiny, out=out, executor="inline", progress=False)
    assert again["episodes_run"] == 0 and again["episodes_resumed"] == 4
    keep = ("episodes_run", "episodes_resumed")
    assert {k: v for k, v in drop_timing(again).items() if k not in keep} == \
        {k: v for k, v in drop_timing(first).items() if k not in keep}
    with pytest.raises(BenchmarkError, match="another benchmark run") as exc:
        run_benchmark("coni-mpc", suite=tiny, out=out, executor="inline", progress=False)
    assert exc.value.arg == "--out"


def test_a_controller_outside_the_repo_scores_through_module_attr(tiny, tmp_path):
    pkg = tmp_path / "elsewhere"
    pkg.mkdir()
    (pkg / "my_controller.py").write_text(CONTROLLER)
    proc = _cli("benchmark", "--agent", "my_controller:Hold", "--suite", str(tiny), "--split",
                "hover", "--agent-opt", "gain=1.0", "--num-cpus", "1", "--json",
                env={"PYTHONPATH": str(pkg)}, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    res = json.loads(proc.stdout)
    assert res["agent"] == "my_controller:Hold" and res["splits"]["hover"]["episodes"] == 3
    # a factory without the env argument, in this process
    sys.path.insert(0, str(pkg))
    try:
        r2 = run_benchmark("my_controller:make", splits=["orbit"], suite=tiny,
                           executor="inline", progress=False)
    finally:
        sys.path.remove(str(pkg))
    assert r2["splits"]["orbit"]["episodes"] == 1


@pytest.mark.parametrize("args,match", [
    (["--agent", "no_such_module:Thing"], "argument --agent: cannot import 'no_such_module'"),
    (["--agent", "agents:NoSuchThing"], "argument --agent: 'agents:NoSuchThing': module 'agents' "
                                        "has no attribute"),
    (["--agent", "agents:AGENT_NAMES"], "argument --agent: 'agents:AGENT_NAMES' is a tuple"),
    (["--agent", "cascaded", "--split", "nope"], "argument --split: unknown split 'nope'"),
    (["--agent", "cascaded", "--suite", "no-such-suite"], "argument --suite: unknown suite"),
    (["--agent", "coni-mpc", "--agent-opt", "bogus=1"], "argument --agent-opt: unknown option"),
    (["--agent", "sneaky"], "argument --agent: unknown agent 'sneaky'"),
])
def test_bad_spec_or_split_is_an_input_error_before_any_work(args, match, tmp_path):
    out = tmp_path / "never"
    proc = _cli("benchmark", *args, "--out", str(out), "--json", cwd=tmp_path, timeout=120)
    assert proc.returncode == 2, proc.stderr
    lines = [ln for ln in proc.stderr.splitlines()
             if ln.strip() and not ln.startswith(COMPILE_NOTICE)]
    assert len(lines) == 1 and match in lines[0], proc.stderr
    err = json.loads(proc.stdout)["error"]
    assert match.split(": ", 1)[1][:20] in err["message"]
    assert not out.exists() or not any(out.iterdir())


def test_an_sb3_policy_is_scored_on_its_own_task_only(tiny, tmp_path):
    pytest.importorskip("stable_baselines3")
    ckpt = ROOT / "agents" / "checkpoints" / "ppo_hover" / "model.zip"
    res = run_benchmark(str(ckpt), suite=tiny, executor="inline", progress=False)
    assert set(res["splits"]) == {"hover"}
    skipped = {(s["split"], s.get("task")) for s in res["skipped"]}
    assert ("orbit", "orbit") in skipped and ("future", None) in skipped


def test_real_time_marks_the_results(tiny):
    res = run_benchmark("coni-mpc", splits=["orbit"], suite=tiny, executor="inline",
                        progress=False, real_time=True)
    assert res["real_time"] is True and res["agent_kwargs"] == {"real_time": True}
    plain = run_benchmark("coni-mpc", splits=["orbit"], suite=tiny, executor="inline",
                          progress=False)
    assert plain["real_time"] is False


@pytest.mark.slow
def test_cli_benchmark_twice_gives_identical_numbers(tmp_path):
    """The issue's check: ``coni-gym benchmark --agent cascaded --split table2-fixed-point
    --json`` run twice gives identical numbers apart from the timing keys."""
    runs = []
    for _ in range(2):
        proc = _cli("benchmark", "--agent", "cascaded", "--split", "table2-fixed-point",
                    "--json", cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr[-3000:]
        runs.append(json.loads(proc.stdout))
    assert drop_timing(runs[0]) == drop_timing(runs[1])
    s = runs[0]["splits"]["table2-fixed-point"]
    assert s["episodes"] == 18 and s["failure_rate"] == 0.0


def test_reproduce_docs_quick_regenerates_and_stamps_every_file(tmp_path):
    out = tmp_path / "docs"
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "reproduce_docs.py"),
                           "--quick", "--out", str(out)], capture_output=True, text=True,
                          cwd=tmp_path, env={**os.environ, "PYTHONPATH": str(ROOT)},
                          timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    for name in ("benchmark.md", "comparison.md", "experiments.md", "README.md"):
        text = (out / name).read_text()
        assert "generated by `python scripts/reproduce_docs.py --quick" in text, name
        assert "at commit " in text
    for name in ("benchmark.json", "comparison.json", "results/grids.json",
                 "results/steady_state.json"):
        gen = json.loads((out / name).read_text())["_generated"]
        assert gen["command"].startswith("python scripts/reproduce_docs.py --quick")
    board = (out / "benchmark.md").read_text()
    assert "### table2-fixed-point" in board and "| coni-mpc |" in board
    assert "Split **field** was skipped" in board or "### field" in board
    assert "## Measured here" in (out / "README.md").read_text()
    mpc_doc = (out / "coni_mpc.md").read_text()  # its measured section, regenerated
    assert "## Measured here" in mpc_doc and "reproduce_docs.py --quick" in mpc_doc
    assert "Fixed-point results against" in mpc_doc  # the rest of the page is kept
    from PIL import Image

    for png in (out / "img").glob("*.png"):
        with Image.open(png) as im:
            assert "reproduce_docs.py --quick" in im.info.get("generated-by", "")
    # the repository's own docs are untouched by --quick
    assert "--quick" not in (ROOT / "docs" / "benchmark.md").read_text() \
        if (ROOT / "docs" / "benchmark.md").exists() else True


def test_validation_suite_never_uses_a_benchmark_seed():
    # runs are chosen on configs/benchmark/validation.yaml, then scored on v1: no episode of
    # one may be an episode of the other
    from coni_gym.benchmark import load_suite

    val, v1 = load_suite("validation"), load_suite("v1")
    bench = {(e["task"], e["seed"]) for s in v1.splits.values() for e in s.episodes}
    eps = [e for s in val.splits.values() for e in s.episodes]
    assert eps and all(e["seed"] >= 10_000 for e in eps)
    assert not {(e["task"], e["seed"]) for e in eps} & bench
