"""The command line: --json prints exactly one JSON object on stdout; errors follow one convention
(docs/cli.md): exit 2, one line on stderr naming the argument, and with --json one JSON object
{"error": {"type", "message"}} on stdout."""

import json
import os
import subprocess
import sys
import time
import zipfile

import pytest

from coni_gym.cli import main
from coni_gym.envs.runner import COMPILE_NOTICE
from coni_gym.evaluation import drop_timing

NOWHERE = "/nonexistent-coni-gym-dir/a/b"  # no parent: nothing may be created under /
UNWRITABLE = "/proc"  # an existing directory no process (root included) can create files in


def _run(*args):
    return subprocess.run([sys.executable, "-m", "coni_gym.cli", *args], capture_output=True,
                          text=True, timeout=300)


def _call(capfd, argv):
    rc = main([str(a) for a in argv])
    out, err = capfd.readouterr()
    return rc, out, err


def assert_input_error(capfd, argv, *names, json_flag=True):
    """rc 2, exactly one stderr line containing ``names``, nothing on stdout; with --json the
    same, plus exactly one JSON error object on stdout."""
    rc, out, err = _call(capfd, argv)
    assert rc == 2, (rc, out, err)
    assert out == "", out
    # (the one-time notice of a first kernel compile may precede the error on a fresh clone)
    lines = [ln for ln in err.splitlines() if not ln.startswith(COMPILE_NOTICE)]
    assert len(lines) == 1, err
    assert lines[0].startswith("coni-gym") and ": error: " in lines[0], lines[0]
    for n in names:
        assert n in lines[0], (n, lines[0])
    if not json_flag:
        return lines[0]
    rc, out, err = _call(capfd, [*argv, "--json"])
    assert rc == 2, (rc, out, err)
    assert out.count("\n") == 1, out
    obj = json.loads(out)
    assert set(obj) == {"error"} and set(obj["error"]) == {"type", "message"}, obj
    for n in names:
        assert n in obj["error"]["message"], (n, obj)
    assert len([ln for ln in err.splitlines() if not ln.startswith(COMPILE_NOTICE)]) == 1, err
    return lines[0]


# -- fixtures ------------------------------------------------------------------------------
@pytest.fixture
def files(tmp_path):
    f = {"dir": tmp_path / "d", "file": tmp_path / "plain.txt", "empty_zip": tmp_path / "e.zip",
         "bad_cfg_zip": tmp_path / "ckpt" / "model.zip", "junk_rrd": tmp_path / "junk.rrd",
         "bad_yaml": tmp_path / "bad.yaml", "results": tmp_path / "results"}
    f["dir"].mkdir()
    f["file"].write_text("x")
    f["empty_zip"].write_bytes(b"")
    f["bad_cfg_zip"].parent.mkdir()
    with zipfile.ZipFile(f["bad_cfg_zip"], "w") as z:
        z.writestr("data", "{}")
    (f["bad_cfg_zip"].parent / "config.yaml").write_text("algo: [ppo\n")
    f["junk_rrd"].write_bytes(b"not a recording")
    f["bad_yaml"].write_text("task: hover\n  grid: [\n")
    f["results"].mkdir()
    (f["results"] / "part-0.parquet").write_bytes(b"")
    return f


def _yaml(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


# -- every subcommand: input errors ---------------------------------------------------------------
@pytest.mark.parametrize("argv,names", [
    ([], ["required", "COMMAND"]),
    (["nonsense"], ["invalid choice", "eval"]),
    (["eval", "--seed", "-1"], ["--seed", "[0, 4294967295]"]),
    (["eval", "--seed", "4294967295", "--episodes", "2"], ["--seed"]),
    (["eval", "--episodes", "0"], ["--episodes", ">= 1"]),
    (["eval", "--max-episode-steps", "-5"], ["--max-episode-steps", ">= 1"]),
    (["eval", "--agent", "nobody"], ["--agent", "cascaded"]),
    (["eval", "--task", "nope"], ["--task", "hover"]),
    (["eval", "--r", "nan"], ["--r", "finite"]),
    (["eval", "--v", "inf"], ["--v", "finite"]),
    (["eval", "--r", "-3"], ["'r'", "[0, 20]"]),
    (["eval", "--target", "stationary", "--v", "1.0"], ["stationary", "'v'", "no parameters"]),
    (["eval", "--agent-opt", "bogus=1"], ["--agent-opt", "bogus", "kp"]),
    (["eval", "--agent-opt", "no_equals_sign"], ["--agent-opt", "KEY=VALUE"]),
    (["eval", "--agent-opt", "kp=[1, 2"], ["--agent-opt", "invalid YAML"]),
    (["eval", "--agent-opt", "k_att=.nan"], ["--agent-opt", "finite"]),
    (["eval", "--agent-opt", "k_att=1", "--agent-opt", "k_att=2"], ["--agent-opt", "twice"]),
    (["eval", "--agent", "ppo", "--agent-opt", "x=1"], ["--agent-opt", "no options"]),
    (["eval", "--record", f"{NOWHERE}/x.rrd"], ["--record", "does not exist"]),
    (["eval", "--record", "{dir}"], ["--record", "is a directory"]),
    (["eval", "--record", f"{UNWRITABLE}/x.rrd"], ["--record", "cannot write"]),
    (["eval", "--plot", f"{NOWHERE}/x.png"], ["--plot", "does not exist"]),
    (["eval", "--plot", "{file}/x.png"], ["--plot"]),
    (["eval", "--plot", f"{UNWRITABLE}/x.png"], ["--plot", "cannot write"]),
    (["eval", "--agent", "{empty_zip}"], ["--agent", "not an SB3 model.zip"]),
    (["eval", "--agent", "{dir}/missing.zip"], ["--agent", "no SB3 model"]),
    (["eval", "--agent", "{bad_cfg_zip}"], ["--agent", "config.yaml", "invalid YAML"]),
    (["view", "{dir}/missing.rrd"], ["recording", "no such"]),
    (["view", "{junk_rrd}", "--png", "{dir}/v.png"], ["recording", "not a readable"]),
    (["view", "{junk_rrd}", "--png", f"{NOWHERE}/v.png"], ["--png", "does not exist"]),
    (["view", "{junk_rrd}", "--png", "{dir}"], ["--png", "is a directory"]),
    (["view", "{junk_rrd}", "--png", f"{UNWRITABLE}/v.png"], ["--png", "cannot write"]),
    (["view", "{junk_rrd}", "--png", "{dir}/v.png", "--step", "-1"], ["--step", ">= 0"]),
    (["train", "--out", "{file}"], ["--out", "not a directory"]),
    (["train", "--out", f"{UNWRITABLE}/run"], ["--out", "cannot create"]),
    (["train", "--out", "{dir}", "--seed", "-1"], ["--seed"]),
    (["train", "--out", "{dir}", "--timesteps", "0"], ["--timesteps"]),
    (["train", "--out", "{dir}", "--config", "{bad_yaml}"], ["--config", "invalid YAML", "line"]),
    (["train", "--out", "{dir}", "--config", "{dir}"], ["--config", "is a directory"]),
    (["train", "--out", "{dir}", "--config", "{dir}/none.yaml"], ["--config", "no such"]),
    (["train", "--out", "{dir}", "--config", "{train_n_steps}"],
     ["--config", "n_steps", "integer >= 1"]),
    (["train", "--out", "{dir}", "--config", "{train_unknown}"], ["--config", "unknown key",
                                                                  "speed"]),
    (["train", "--out", "{dir}", "--config", "{train_inf}"], ["--config", "timesteps"]),
    (["train", "--out", "{dir}", "--config", "{train_gamma}"], ["--config", "gamma", "[0, 1]"]),
    (["sweep", "{bad_yaml}", "--out", "{dir}/o"], ["config", "invalid YAML", "line 2"]),
    (["sweep", "{dir}", "--out", "{dir}/o"], ["config", "is a directory"]),
    (["sweep", "{sweep_inf}", "--out", "{dir}/o"], ["config", "stop", "finite"]),
    (["sweep", "{sweep_tiny_step}", "--out", "{dir}/o"], ["config", "at most 1000"]),
    (["sweep", "{sweep_huge}", "--out", "{dir}/o"], ["config", "1,000,000", "at most 200,000"]),
    (["sweep", "{sweep_dup}", "--out", "{dir}/o"], ["config", "more than once"]),
    (["sweep", "{sweep_ok}", "--out", "{file}"], ["--out", "not a directory"]),
    (["sweep", "{sweep_ok}", "--out", f"{UNWRITABLE}/o"], ["--out", "cannot create"]),
    (["sweep", "{sweep_ok}", "--out", "{dir}/o", "--address", "nonsense"], ["--address"]),
    (["sweep", "{sweep_ok}", "--out", "{dir}/o", "--address", "x:1", "--num-cpus", "2"],
     ["--num-cpus"]),
    (["sweep", "{sweep_ok}", "--out", "{dir}/o", "--num-cpus", "0"], ["--num-cpus"]),
    (["plot", "{dir}/missing"], ["results", "not a directory"]),
    (["plot", "{dir}"], ["results", "no results"]),
    (["plot", "{results}", "--out", "{file}"], ["--out", "not a directory"]),
    (["plot", "{results}", "--out", f"{UNWRITABLE}/figs"], ["--out", "cannot create"]),
    (["bench"], ["required", "WHAT"]),
    (["bench", "env", "--steps", "0"], ["--steps", ">= 1"]),
    (["bench", "env", "--vector-sizes", "abc"], ["--vector-sizes", "65536"]),
    (["bench", "env", "--vector-sizes", "100000000"], ["--vector-sizes"]),
    (["bench", "record", "--repeats", "0"], ["--repeats"]),
    (["bench", "mpc", "--seed", "-1"], ["--seed"]),
    (["bench", "mpc", "--backend", "gpu"], ["--backend", "casadi"]),
])
def test_input_errors_follow_the_convention(capfd, files, tmp_path, argv, names):
    files = {**files,
             "train_n_steps": _yaml(tmp_path, "t1.yaml", "algo: ppo\ntask: hover\n"
                                    "algo_kwargs: {n_steps: -1}\n"),
             "train_unknown": _yaml(tmp_path, "t2.yaml", "algo: ppo\nspeed: 3\n"),
             "train_inf": _yaml(tmp_path, "t3.yaml", "timesteps: .inf\n"),
             "train_gamma": _yaml(tmp_path, "t4.yaml", "algo_kwargs: {gamma: 1.5}\n"),
             "sweep_inf": _yaml(tmp_path, "s1.yaml", "agent: cascaded\n"
                                "grid: {r: {start: 0, stop: .inf, step: 0.5}}\n"),
             "sweep_tiny_step": _yaml(tmp_path, "s2.yaml", "agent: cascaded\n"
                                      "grid: {r: {start: 0, stop: 2, step: 1.0e-9}}\n"),
             "sweep_huge": _yaml(tmp_path, "s3.yaml", "agent: cascaded\ngrid:\n"
                                 "  r: {start: 0, stop: 9.9, step: 0.1}\n"
                                 "  v: {start: 0, stop: 9.9, step: 0.1}\n"
                                 "  omega: {start: 0, stop: 9.9, step: 0.1}\n"),
             "sweep_dup": _yaml(tmp_path, "s4.yaml", "agent: cascaded\ngrid: {r: [1.0, 1.0]}\n"),
             "sweep_ok": _yaml(tmp_path, "s5.yaml", "agent: cascaded\ngrid: {r: [1.0]}\n"
                               "fixed: {max_episode_steps: 5}\n")}
    argv = [a.format(**files) for a in argv]
    start = time.monotonic()
    assert_input_error(capfd, argv, *names, json_flag=argv[:1] != ["view"] or "--png" in argv)
    assert time.monotonic() - start < 60
    assert not os.path.exists("/nonexistent-coni-gym-dir")


@pytest.mark.parametrize("fixed,names", [
    ("{noise: junk}", ["noise", "junk"]),
    ("{env_kwargs: {bogus: 1}}", ["bogus"]),
    ("{env_kwargs: {r: 2}}", ["env_kwargs", "'r'"]),
    ("{max_episode_steps: -1}", ["max_episode_steps"]),
    ("{sim_profile: nope}", ["nope"]),
])
def test_bad_fixed_values_fail_before_ray(capfd, tmp_path, fixed, names):
    cfg = _yaml(tmp_path, "s.yaml", f"agent: cascaded\ngrid: {{r: [0.5, 1.0]}}\nfixed: {fixed}\n")
    assert_input_error(capfd, ["sweep", cfg, "--out", tmp_path / "o"], "config", *names)
    assert not list((tmp_path / "o").glob("part-*"))
    import sys as _sys

    assert "ray" not in _sys.modules or not _sys.modules["ray"].is_initialized()


@pytest.mark.parametrize("text,names", [
    ("agent: cascaded\nagent_kwargs: {bogus: 1}\ngrid: {r: [1.0]}\n", ["bogus", "kp"]),
    ("agent: '{dir}/missing.zip'\ngrid: {r: [1.0]}\n", ["missing.zip"]),
    ("agent: ppo\nagent_kwargs: {x: 1}\ngrid: {r: [1.0]}\n", ["no options"]),
])
def test_bad_agents_in_sweep_files_fail_before_ray(capfd, tmp_path, text, names):
    cfg = _yaml(tmp_path, "s.yaml", text.replace("{dir}", str(tmp_path)))
    assert_input_error(capfd, ["sweep", cfg, "--out", tmp_path / "o"], "config", *names)


def test_unreachable_ray_address_fails_fast(capfd, tmp_path):
    cfg = _yaml(tmp_path, "s.yaml", "agent: cascaded\ngrid: {r: [1.0]}\n"
                "fixed: {max_episode_steps: 5}\n")
    start = time.monotonic()
    line = assert_input_error(capfd, ["sweep", cfg, "--out", tmp_path / "o", "--address",
                                      "127.0.0.1:1"], "--address", "127.0.0.1:1", "cannot reach")
    assert time.monotonic() - start < 30, line


def test_json_error_from_a_real_process():
    p = _run("eval", "--seed", "-1", "--json")
    assert p.returncode == 2
    assert p.stdout.count("\n") == 1
    assert json.loads(p.stdout) == {"error": {"type": "ArgumentError", "message": (
        "argument --seed: must be an integer in [0, 4294967295], got '-1'")}}
    assert p.stderr.splitlines() == [
        "coni-gym eval: error: argument --seed: must be an integer in [0, 4294967295], got '-1'"]


def test_help_exits_zero(capfd):
    assert main(["eval", "--help"]) == 0
    assert "--agent-opt" in capfd.readouterr().out


def test_sweep_with_error_rows_exits_3_and_counts_them(capfd, tmp_path, monkeypatch):
    import coni_gym.experiments.sweep as sweep

    cfg = _yaml(tmp_path, "s.yaml", "agent: cascaded\ngrid: {r: [1.0]}\n")
    monkeypatch.setattr(sweep, "run_sweep", lambda *a, **k: {
        "episodes_run": 4, "episodes_skipped": 0, "errors": 2, "first_error": "RuntimeError: x",
        "wall_time_s": 1.0, "out": str(tmp_path / "o")})
    rc, out, err = _call(capfd, ["sweep", cfg, "--out", tmp_path / "o", "--json"])
    assert rc == 3
    assert json.loads(out)["errors"] == 2 and "2 of 4 episodes raised" in err


# -- eval -----------------------------------------------------------------------------------------
@pytest.mark.slow
def test_eval_json_is_one_object_on_stdout():
    p = _run("eval", "--task", "hover", "--agent", "cascaded", "--target", "circle", "--r", "1",
             "--v", "1", "--omega", "0.31", "--episodes", "2", "--seed", "3", "--json")
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout)
    assert p.stdout.strip().count("\n") == 0
    assert {"mean_tracking_error", "mean_tracking_error_true", "failure_rate", "success_rate",
            "episodes"} <= set(res)
    assert [e["seed"] for e in res["episodes"]] == [3, 4]
    assert "eval" in p.stderr  # the progress bar went to stderr


def test_eval_readable_summary(capsys):
    assert main(["eval", "--max-episode-steps", "50"]) == 0
    out = capsys.readouterr().out
    assert "mean tracking error" in out and "failure rate" in out and "at most 50 steps" in out


def test_eval_reports_the_step_limit_it_ran_under(capfd):
    rc, out, _ = _call(capfd, ["eval", "--max-episode-steps", "20", "--json"])
    assert rc == 0
    res = json.loads(out)
    assert res["config"]["max_episode_steps"] == 20
    assert [e["steps"] for e in res["episodes"]] == [20]


def test_eval_is_deterministic_apart_from_timing_keys(capfd):
    argv = ["eval", "--max-episode-steps", "60", "--episodes", "2", "--seed", "5", "--json"]
    a = json.loads(_call(capfd, argv)[1])
    b = json.loads(_call(capfd, argv)[1])
    assert {"wall_time_s", "act_time_ms", "steps_per_wall_time_s"} <= set(a)
    assert set(a["act_time_ms"]) >= {"median", "p99"}
    assert drop_timing(a) == drop_timing(b)
    assert not [k for k in drop_timing(a) if k.endswith(("_s", "_ms")) and "duration" not in k]


def test_eval_agent_opts_reach_the_agent(capfd):
    rc, out, err = _call(capfd, ["eval", "--max-episode-steps", "30", "--agent-opt",
                                 "kp=[1, 1, 1]", "--agent-opt", "feedforward=false", "--json"])
    assert rc == 0, err
    res = json.loads(out)
    assert res["config"]["agent_kwargs"] == {"kp": [1, 1, 1], "feedforward": False}
    base = json.loads(_call(capfd, ["eval", "--max-episode-steps", "30", "--json"])[1])
    assert res["mean_tracking_error"] != base["mean_tracking_error"]


def test_bench_env_json():
    p = _run("bench", "env", "--steps", "2000", "--repeats", "1", "--vector-sizes", "", "--json")
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout)
    assert res["single_steps_per_s"] > 0 and res["steps"] == 2000


@pytest.mark.slow
def test_bench_mpc_json():
    p = _run("bench", "mpc", "--json")
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout)
    for k in ("median_ms", "p90_ms", "p99_ms", "max_ms", "solve_median_ms", "solve_p99_ms"):
        assert res[k] > 0
    assert res["steps"] == 1500 and res["mpc_failures"] == 0
    assert res["median_ms"] <= res["p99_ms"] <= res["max_ms"]


def test_eval_coni_mpc_json_has_solve_times():
    p = _run("eval", "--agent", "coni-mpc", "--max-episode-steps", "100", "--json")
    assert p.returncode == 0, p.stderr
    res = json.loads(p.stdout)
    assert set(res["solve_time_ms"]) >= {"median", "p99"}


# -- train --config ---------------------------------------------------------------------------
def _capture_train(monkeypatch):
    import coni_gym.rl.train as train_mod

    seen = {}

    def fake_train(cfg, out, progress=True):
        seen["cfg"] = cfg
        return {"algo": cfg.algo, "task": cfg.task, "timesteps": 0, "wall_time_s": 1.0,
                "steps_per_s": 0.0, "final": {"mean_tracking_error_true": 0.0}}

    monkeypatch.setattr(train_mod, "train", fake_train)
    return seen


def test_train_takes_task_and_algo_from_the_config_file(capfd, tmp_path, monkeypatch):
    pytest.importorskip("stable_baselines3")
    seen = _capture_train(monkeypatch)
    cfg = _yaml(tmp_path, "sac_landing.yaml", "algo: sac\ntask: landing\ntimesteps: 1000\n")
    assert main(["train", "--config", str(cfg), "--out", str(tmp_path / "o")]) == 0
    assert (seen["cfg"].algo, seen["cfg"].task, seen["cfg"].timesteps) == ("sac", "landing", 1000)
    # explicit flags override the file
    assert main(["train", "--config", str(cfg), "--task", "hover", "--timesteps", "7",
                 "--out", str(tmp_path / "o")]) == 0
    assert (seen["cfg"].algo, seen["cfg"].task, seen["cfg"].timesteps) == ("sac", "hover", 7)
    # no --config: configs/rl/<algo>_<task>.yaml of the given algo and task
    assert main(["train", "--task", "landing", "--out", str(tmp_path / "o")]) == 0
    assert seen["cfg"].task == "landing" and seen["cfg"].algo == "ppo"
    from pathlib import Path

    import yaml

    from coni_gym.rl.train import TrainConfig

    root = Path(__file__).resolve().parents[1]
    shipped = yaml.safe_load((root / "configs" / "rl" / "ppo_landing.yaml").read_text())
    assert seen["cfg"].num_envs == shipped["num_envs"] != TrainConfig().num_envs  # from the file
    capfd.readouterr()


def test_shipped_training_configs_name_their_task_and_algo():
    pytest.importorskip("stable_baselines3")
    from coni_gym.config import config_dir, load_yaml
    from coni_gym.rl.train import resolve_train_config

    for path in sorted((config_dir() / "rl").glob("*.yaml")):
        data = load_yaml(path)
        assert path.stem == f"{data['algo']}_{data['task']}", path
        cfg = resolve_train_config(path)
        assert (cfg.algo, cfg.task) == (data["algo"], data["task"])


@pytest.mark.slow
def test_train_writes_the_resolved_config_with_task_and_algo(capfd, tmp_path):
    pytest.importorskip("stable_baselines3")
    import yaml

    cfg = _yaml(tmp_path, "c.yaml", "algo: ppo\ntask: orbit\ntimesteps: 64\nnum_envs: 2\n"
                "algo_kwargs: {n_steps: 32, batch_size: 32, n_epochs: 1}\n"
                "eval: {every_steps: 1000000, configs: [[1.0, 1.0, 0.5]], max_episode_steps: 10}\n")
    rc, out, err = _call(capfd, ["train", "--config", cfg, "--out", tmp_path / "run", "--json"])
    assert rc == 0, err
    assert json.loads(out)["task"] == "orbit"
    written = yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())
    assert written["task"] == "orbit" and written["algo"] == "ppo" and written["timesteps"] == 64


def test_settings_sb3_itself_rejects_are_input_errors(capfd, tmp_path):
    pytest.importorskip("stable_baselines3")
    cfg = _yaml(tmp_path, "c.yaml", "algo: ppo\ntask: hover\ntimesteps: 64\nnum_envs: 1\n"
                "algo_kwargs: {n_steps: 1, batch_size: 2}\n")
    assert_input_error(capfd, ["train", "--config", cfg, "--out", tmp_path / "run"],
                       "--config", "ppo rejects the settings")
    cfg = _yaml(tmp_path, "d.yaml", "policy_kwargs: {net_arch: oops}\n")
    assert_input_error(capfd, ["train", "--config", cfg, "--out", tmp_path / "run"],
                       "--config", "rejects the settings")


def test_docs_list_every_checked_range():
    pytest.importorskip("stable_baselines3")
    from pathlib import Path

    import coni_gym
    from coni_gym.config import field_ranges
    from coni_gym.experiments.sweep import MAX_EPISODES, MAX_VALUES_PER_AXIS, SweepConfig
    from coni_gym.rl.train import ALGO_KWARG_RANGES, EvalConfig, TrainConfig

    doc = (Path(coni_gym.__file__).resolve().parent.parent / "docs" / "cli.md").read_text()
    lines = doc.splitlines()

    def line_of(key):
        found = [ln for ln in lines if ln.startswith("|") and f"`{key}`" in ln]
        assert found, key
        return found[0]

    for cls, prefix in ((TrainConfig, ""), (EvalConfig, "eval."), (SweepConfig, "")):
        for name, desc in field_ranges(cls).items():
            assert desc in line_of(prefix + name), (name, desc)
    for key, rng in ALGO_KWARG_RANGES.items():
        assert rng.describe() in line_of(key), key
    assert f"at most {MAX_VALUES_PER_AXIS} values per parameter, at most {MAX_EPISODES} " \
        "episodes" in doc


# -- benchmark, bench sweep, real time, plot of a compact grid ------------------------------------
def test_benchmark_and_bench_sweep_have_help(capfd):
    for argv in (["benchmark", "--help"], ["bench", "sweep", "--help"]):
        rc, out, _ = _call(capfd, argv)
        assert rc == 0 and "--json" in out


@pytest.mark.parametrize("argv,names", [
    (["benchmark"], ["--agent", "required"]),
    (["benchmark", "--agent", "cascaded", "--split", "nope"], ["--split", "unknown split"]),
    (["benchmark", "--agent", "cascaded", "--address", "127.0.0.1:1", "--num-cpus", "2"],
     ["--num-cpus"]),
    (["bench", "sweep", "--agent", "ppo"], ["--agent", "invalid choice"]),
    (["bench", "sweep", "--chunk", "0"], ["--chunk", "an integer >= 1"]),
])
def test_benchmark_input_errors_follow_the_convention(capfd, argv, names):
    assert_input_error(capfd, argv, *names)


def test_eval_real_time_marks_the_result(capfd):
    rc, out, _ = _call(capfd, ["eval", "--agent", "coni-mpc", "--max-episode-steps", "20",
                               "--real-time", "--json"])
    res = json.loads(out)
    assert rc == 0 and res["real_time"] is True
    assert res["config"]["agent_kwargs"] == {"real_time": True}
    assert all(e["real_time"] for e in res["episodes"])
    rc, out, _ = _call(capfd, ["eval", "--agent", "coni-mpc", "--max-episode-steps", "20",
                               "--json"])
    assert json.loads(out)["real_time"] is False


def test_plot_takes_a_compact_grid_file(capfd, tmp_path):
    import numpy as np
    import pandas as pd
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = [{"r": r, "v": v, "omega": w, "seed": 0, "mean_tracking_error": 0.04 + 0.01 * v * w,
             "mean_tracking_error_true": 0.01 + 0.01 * v * w, "failed": bool(v * w > 1.5),
             "success": bool(v * w <= 1.5), "steps": 1500, "termination_reason": "",
             "control_effort": 1.0}
            for r in (0.0, 0.3, 0.7) for v in (0.0, 0.3, 0.7, 1.5) for w in (0.31, 0.71, 1.51)]
    t = pa.Table.from_pandas(pd.DataFrame(rows), preserve_index=False)
    pq.write_table(t.replace_schema_metadata({b"task": b"hover", b"agent": b"x"}),
                   tmp_path / "g.parquet")
    rc, out, err = _call(capfd, ["plot", tmp_path / "g.parquet", "--out", tmp_path / "f",
                                 "--json"])
    res = json.loads(out)
    assert rc == 0, err
    assert {os.path.basename(f) for f in res["figures"]} == {
        "fig4_hover_x_maps.png", "fig6_hover_x_3d.png", "fig4_hover_x_maps_true.png",
        "fig6_hover_x_3d_true.png"}
    assert len(set(res["panels"])) == len(res["panels"]) == 6 and res["failures"] > 0
    assert np.isfinite(res["configs"])


@pytest.mark.slow
def test_bench_sweep_json_runs_from_any_directory(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "coni_gym.cli", "bench", "sweep", "--json"],
                          capture_output=True, text=True, timeout=900, cwd=tmp_path,
                          env={**os.environ, "PYTHONPATH": os.path.dirname(
                              os.path.dirname(os.path.abspath(__file__)))})
    assert proc.returncode == 0, proc.stderr[-2000:]
    res = json.loads(proc.stdout)
    assert res["slice"] == "fixed-point-stride4" and res["episodes"] == 216
    assert res["errors"] == 0 and res["episodes_per_min"] > 0
    assert res["full_grid_min"] == pytest.approx(9261 / res["episodes_per_min"])


@pytest.mark.slow
def test_bench_mpc_compare_times_acados_or_says_why_not():
    env = {k: v for k, v in os.environ.items() if k != "CONI_GYM_ACADOS_PATH"}
    p = subprocess.run([sys.executable, "-m", "coni_gym.cli", "bench", "mpc", "--compare",
                        "--json"], capture_output=True, text=True, timeout=600, env=env)
    assert p.returncode == 0, p.stderr[-2000:]
    ac = json.loads(p.stdout)["compare"]["acados"]
    assert ("error" in ac and "comma-deps-acados" in ac["error"]) or ac["median_ms"] > 0
