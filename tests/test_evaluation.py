"""coni_gym.evaluation: the (r, v, omega) split, agents by name with options, deterministic results
with the timing in keys containing "time", and checked output paths."""

import inspect
import json
import math

import numpy as np
import pytest

import coni_gym
from coni_gym.config import ConfigError
from coni_gym.evaluation import (
    build_agent,
    check_agent_spec,
    drop_timing,
    make_env,
    parse_agent_opts,
    run_episode,
    split_rvo,
)


def test_split_rvo_places_each_value_once_and_copies():
    tkw_in, ekw_in = {"period": 8.0}, {"noise": "none"}
    ekw, tkw = split_rvo(1.5, 0.4, None, tkw_in, ekw_in)
    assert ekw == {"noise": "none", "r": 1.5} and tkw == {"period": 8.0, "v": 0.4}
    assert tkw_in == {"period": 8.0} and ekw_in == {"noise": "none"}  # inputs untouched
    assert split_rvo() == ({}, {})
    assert split_rvo(omega=np.float32(0.5))[1] == {"omega": 0.5}
    for bad in (float("nan"), float("inf"), "1", True):
        with pytest.raises(ConfigError, match="must be a finite number"):
            split_rvo(v=bad)


def test_the_split_is_written_once():
    """evaluation, sweeps, training and the comparison script all go through make_env's split."""
    import importlib.util
    from pathlib import Path

    from coni_gym.experiments import sweep
    from coni_gym.rl import train

    sources = [inspect.getsource(sweep), inspect.getsource(train),
               inspect.getsource(coni_gym.evaluation)]
    script = Path(coni_gym.__file__).resolve().parent.parent / "scripts" / "compare_agents.py"
    if importlib.util.find_spec("stable_baselines3") and script.exists():
        sources.append(script.read_text())
    for src in sources:
        for pattern in ('kw["v"] =', 'kw["omega"] =', 'kw["r"] =', "tkw[k] = spec[k]",
                        '{"v": v, "omega": om}'):
            assert pattern not in src, pattern


def test_make_env_puts_r_in_the_task_and_v_omega_in_the_target():
    env = make_env("hover", r=0.7, v=0.3, omega=0.2, noise="none")
    _, info = env.reset(seed=0)
    assert info["ref"][0] == pytest.approx(-0.7)
    assert np.linalg.norm(info["world"]["target"]["vel"][:2]) == pytest.approx(0.3)
    assert info["world"]["target"]["omega"][2] == pytest.approx(0.2)
    env.close()


def test_results_do_not_depend_on_wall_clock_time():
    kw = dict(task="hover", agent="cascaded", episodes=2, seed=11, r=0.8, v=0.5, omega=0.4,
              env_kwargs={"max_episode_steps": 80})
    a, b = coni_gym.evaluate(**kw), coni_gym.evaluate(**kw)
    assert drop_timing(a) == drop_timing(b)
    assert a["act_time_ms"]["median"] > 0 and set(a["episodes"][0]["act_time_ms"]) == {
        "median", "p99"}
    assert "steps_per_s" not in a  # timing only under keys containing "time"
    json.dumps(a)  # no arrays left behind
    assert a["config"]["max_episode_steps"] == 80 and a["config"]["r"] == 0.8
    assert a["config"]["target_kwargs"]["v"] == 0.5


def test_drop_timing_is_recursive():
    res = {"wall_time_s": 1, "x": [{"act_time_ms": 2, "y": 3}], "z": {"solve_time_ms": {}}}
    assert drop_timing(res) == {"x": [{"y": 3}], "z": {}}


@pytest.mark.parametrize("kw,match", [
    ({"seed": -1}, r"seed must be an integer in \[0, "),
    ({"seed": 2**32 - 1, "episodes": 2}, "seed must be"),
    ({"seed": 1.5}, "seed must be"),
    ({"episodes": 0}, "episodes must be"),
    ({"task": "fly"}, "unknown task"),
    ({"agent": "nobody"}, "unknown agent"),
    ({"agent_kwargs": {"gain": 1}}, r"unknown option.*'gain'.*accepted: feedforward"),
    ({"record": "/nonexistent-coni-gym/x.rrd"}, "does not exist"),
    ({"plot": "/proc/x.png"}, "cannot write"),
    ({"r": float("nan")}, "r must be a finite number"),
])
def test_evaluate_rejects_bad_input_before_running(kw, match):
    with pytest.raises(ConfigError, match=match):
        coni_gym.evaluate(**{"env_kwargs": {"max_episode_steps": 5}, **kw})


def test_agent_options_reach_the_agent():
    env = make_env("hover")
    ag = build_agent("cascaded", env, {"k_att": 3.0, "kp": [1, 2, 3]})
    assert ag.config.k_att == 3.0 and tuple(ag.config.kp) == (1, 2, 3)
    with pytest.raises(ConfigError, match="no options"):
        build_agent("ppo", env, {"x": 1})
    obj = build_agent("cascaded", env)
    assert build_agent(obj, env) is obj
    env.close()


def test_agent_opts_are_yaml_values():
    assert parse_agent_opts(["a=1", "b=0.5", "c=true", "d=null", "e=[1, 2]", "f=constant-velocity",
                             "g="]) == {"a": 1, "b": 0.5, "c": True, "d": None, "e": [1, 2],
                                        "f": "constant-velocity", "g": None}
    for bad in (["=1"], ["a"], ["a b=1"], ["a={x: 1}"], ["a=.inf"], ["a=1", "a=2"]):
        with pytest.raises(ConfigError, match="--agent-opt"):
            parse_agent_opts(bad)


def test_sb3_zip_checks(tmp_path):
    import zipfile

    (tmp_path / "empty.zip").write_bytes(b"")
    with pytest.raises(ConfigError, match="not a zip archive"):
        check_agent_spec(str(tmp_path / "empty.zip"))
    with zipfile.ZipFile(tmp_path / "other.zip", "w") as z:
        z.writestr("readme", "x")
    with pytest.raises(ConfigError, match="no 'data' entry"):
        check_agent_spec(str(tmp_path / "other.zip"))
    d = tmp_path / "ck"
    d.mkdir()
    with zipfile.ZipFile(d / "model.zip", "w") as z:
        z.writestr("data", "{}")
    check_agent_spec(str(d / "model.zip"))
    for text, match in (("[1, 2]", "must be a mapping"), ("algo: dqn", "'algo' = 'dqn'"),
                        ("action_scale: .nan", "action_scale"), ("a: [", "invalid YAML")):
        (d / "config.yaml").write_text(text)
        with pytest.raises(ConfigError, match=match):
            check_agent_spec(str(d / "model.zip"))
    (d / "config.yaml").write_text("algo: ppo\n")
    env = make_env("hover")
    with pytest.raises(ConfigError, match="cannot load the SB3 model"):
        build_agent(str(d / "model.zip"), env)  # a zip with a 'data' entry SB3 cannot read
    env.close()


def test_run_episode_reads_the_final_info():
    env = make_env("hover", max_episode_steps=15)
    m = run_episode(env, build_agent("cascaded", env), seed=0)
    assert m["steps"] == 15 and m["seed"] == 0 and m["_act_times_ms"].shape == (15,)
    assert math.isfinite(m["act_time_ms"]["p99"])
    env.close()


def test_cli_json_has_no_nan_or_numpy():
    from coni_gym.cli import _dumps

    assert json.loads(_dumps({"a": float("nan"), "b": np.float32(1.5), "c": np.arange(2),
                              "d": (np.int64(3), float("inf"))})) == {
        "a": None, "b": 1.5, "c": [0, 1], "d": [3, None]}


def test_trace_episode_script_prints_the_episode_it_scores():
    """scripts/trace_episode.py: a line every N steps and the last, then how the episode ended,
    matching the metrics it returns."""
    import importlib.util
    import io
    import math
    from pathlib import Path

    path = Path(coni_gym.__file__).resolve().parent.parent / "scripts" / "trace_episode.py"
    spec = importlib.util.spec_from_file_location("trace_episode", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = io.StringIO()
    m = mod.trace("landing", "cascaded", "circle", 3.0, 0.5, 0.3, 7, 100, noise="none", out=out)
    lines = out.getvalue().splitlines()
    assert lines[0].split()[:3] == ["t", "z_W", "rel_pos"]
    assert len(lines) == 1 + math.ceil(m["steps"] / 100) + (m["steps"] % 100 != 1) + 1
    assert lines[-1].startswith(f"ended: {m['termination_reason']}, success {m['success']}")
    with pytest.raises(SystemExit):
        mod.main(["--every", "0"])
    assert mod.main(["--agent", "nope"]) == 2
