"""The command line: --json prints exactly one JSON object on stdout; errors are clear."""

import json
import subprocess
import sys

import pytest

from coni_gym.cli import main


def _run(*args):
    return subprocess.run([sys.executable, "-m", "coni_gym.cli", *args], capture_output=True,
                          text=True, timeout=300)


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
    assert "mean tracking error" in out and "failure rate" in out


def test_flag_the_profile_does_not_take_is_an_error(capsys):
    assert main(["eval", "--target", "stationary", "--v", "1.0"]) == 2
    err = capsys.readouterr().err
    assert "stationary" in err and "no parameters" in err


def test_bad_values_rejected_by_the_parser():
    with pytest.raises(SystemExit):
        main(["eval", "--episodes", "0"])
    with pytest.raises(SystemExit):
        main(["eval", "--agent", "nobody"])
    with pytest.raises(SystemExit):
        main(["eval", "--r", "nan"])


def test_bench_env_json():
    p = _run("bench", "env", "--steps", "2000", "--repeats", "1", "--json")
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
