"""Fuzzing the input surface of the apps (bounded: small example counts, no deadline): sweep
files, training configs, YAML text, grid ranges, --agent-opt and command lines. Whatever the
input, the result is a value or a one-line ConfigError (or the parser's one-line CliError), never
another exception, and nothing large is built."""

import math
import os

import pytest
import yaml

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from coni_gym.cli import CliError, build_parser  # noqa: E402
from coni_gym.config import ConfigError, from_dict, parse_yaml  # noqa: E402
from coni_gym.evaluation import parse_agent_opts  # noqa: E402
from coni_gym.experiments.sweep import (  # noqa: E402
    MAX_EPISODES,
    MAX_VALUES_PER_AXIS,
    SweepConfig,
    episode_specs,
    expand_values,
)

#: CONI_GYM_FUZZ_EXAMPLES=5000 fuzzes deeper (and randomly); the default run is fixed and quick
_N = int(os.environ.get("CONI_GYM_FUZZ_EXAMPLES", "0"))
FUZZ = settings(max_examples=_N or 150, deadline=None, derandomize=not _N, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

numbers = st.one_of(st.integers(-10**12, 10**12), st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([0, 1, -1, 0.5, 1e-9, 1e300, -0.0, 2**32, 2**64]))
scalars = st.one_of(numbers, st.booleans(), st.none(), st.text(max_size=8),
                    st.sampled_from(["paper", "none", "ideal", "realistic", "junk", "circle"]))
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=6), inner, max_size=4)),
    max_leaves=12)
grid_entry = st.one_of(
    st.lists(numbers, max_size=6),
    st.fixed_dictionaries({"start": numbers, "stop": numbers, "step": numbers}),
    values)
valid_sweeps = st.fixed_dictionaries({
    "task": st.sampled_from(["hover", "landing", "orbit", "rings"]),
    "agent": st.sampled_from(["cascaded", "coni-mpc", "world-mpc"]),
    "target": st.sampled_from(["circle", "s-shape", "random", "deck"]),
    "grid": st.dictionaries(st.sampled_from(["r", "v", "omega"]), st.one_of(
        st.lists(st.floats(0, 3), min_size=1, max_size=4, unique=True),
        st.fixed_dictionaries({"start": st.floats(0, 1), "stop": st.floats(1, 3),
                               "step": st.floats(0.05, 1)})), min_size=1),
    "episodes_per_config": st.integers(1, 3), "seed": st.integers(0, 1000),
    "chunk": st.integers(1, 16)}, optional={
    "fixed": st.fixed_dictionaries({}, optional={
        "max_episode_steps": st.integers(1, 2000), "noise": st.sampled_from(["paper", "none"]),
        "sim_profile": st.sampled_from(["ideal", "realistic"])}),
    "agent_kwargs": st.just({}), "name": st.text(max_size=8)})
#: a valid sweep with one key (or one nested key) set to something arbitrary, or added
FIELDS = ["task", "agent", "target", "grid", "episodes_per_config", "seed", "chunk", "fixed",
          "agent_kwargs", "name", "bogus", "grid.r", "grid.v", "grid.mass", "fixed.noise",
          "fixed.env_kwargs", "fixed.target_kwargs", "fixed.max_episode_steps", "fixed.mass",
          "agent_kwargs.kp", "agent_kwargs.junk"]


def _mutate(base, key, value):
    d = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    head, _, tail = key.partition(".")
    if tail:
        if not isinstance(d.get(head), dict):
            d[head] = {}
        d[head][tail] = value
    else:
        d[head] = value
    return d


sweep_dicts = st.one_of(valid_sweeps, st.builds(
    _mutate, valid_sweeps, st.sampled_from(FIELDS), st.one_of(values, grid_entry)))


@FUZZ
@given(sweep_dicts)
def test_sweep_definitions_are_accepted_or_rejected_cleanly(data):
    try:
        cfg = from_dict(SweepConfig, data, where="fuzz.yaml")
    except ConfigError as err:
        assert "\n" not in str(err)
        return
    n = len(episode_specs(cfg))
    assert 1 <= n <= MAX_EPISODES


@FUZZ
@given(numbers, numbers, numbers)
def test_grid_ranges_are_bounded(start, stop, step):
    try:
        vals = expand_values("r", {"start": start, "stop": stop, "step": step})
    except ConfigError as err:
        assert "\n" not in str(err)
        return
    assert 1 <= len(vals) <= MAX_VALUES_PER_AXIS and len(set(vals)) == len(vals)
    assert all(math.isfinite(v) for v in vals)


@FUZZ
@given(st.one_of(st.text(max_size=60), st.builds(
    lambda d: yaml.safe_dump(d), st.dictionaries(st.text(max_size=5), values, max_size=4))))
def test_yaml_text_parses_or_fails_in_one_line(text):
    try:
        parse_yaml(text, where="fuzz.yaml")
    except ConfigError as err:
        assert "\n" not in str(err)


@FUZZ
@given(st.fixed_dictionaries({}, optional={
    "algo": st.sampled_from(["ppo", "sac", "td3", "dqn"]),
    "task": st.sampled_from(["hover", "landing", "x"]),
    "timesteps": numbers, "seed": numbers, "num_envs": numbers, "action_scale": numbers,
    "torch_threads": numbers, "update_threads": numbers, "max_wall_minutes": numbers,
    "lr_schedule": values,
    "algo_kwargs": st.dictionaries(st.sampled_from(
        ["n_steps", "batch_size", "gamma", "learning_rate", "tau", "junk"]), numbers, max_size=3),
    "eval": st.one_of(values, st.fixed_dictionaries({}, optional={
        "every_steps": numbers, "episodes": numbers, "seed": numbers,
        "max_episode_steps": numbers,
        "configs": st.lists(st.lists(numbers, min_size=3, max_size=3), max_size=2)})),
    "start_noise": st.one_of(values, st.dictionaries(st.sampled_from(
        ["fraction", "vel", "tilt", "rate", "junk"]), numbers, max_size=3)),
    "env": values}))
def test_training_configs_are_accepted_or_rejected_cleanly(data):
    pytest.importorskip("stable_baselines3")
    from coni_gym.rl.train import TrainConfig

    try:
        cfg = from_dict(TrainConfig, data, where="fuzz.yaml")
    except ConfigError as err:
        assert "\n" not in str(err)
        return
    assert cfg.timesteps >= 1 and cfg.num_envs >= 1 and 0 < cfg.action_scale <= 2
    assert all(math.isfinite(v) for v in cfg.start_noise.values())
    for k, v in cfg.algo_kwargs.items():
        if isinstance(v, float):
            assert math.isfinite(v), k


@FUZZ
@given(st.lists(st.one_of(st.text(max_size=20), st.builds(
    lambda k, v: f"{k}={v}", st.sampled_from(["kp", "k_att", "1x", "", "a b"]),
    st.one_of(st.text(max_size=10), numbers.map(str)))), max_size=4))
def test_agent_opts_parse_or_fail_in_one_line(items):
    try:
        out = parse_agent_opts(items)
    except ConfigError as err:
        assert "\n" not in str(err) and "--agent-opt" in str(err)
        return
    assert len(out) == len(items)


OPTIONS = {
    "eval": ["--seed", "--episodes", "--r", "--v", "--omega", "--max-episode-steps", "--task",
             "--agent", "--target", "--noise", "--sim-profile"],
    "train": ["--seed", "--timesteps", "--num-envs", "--algo", "--task"],
    "sweep": ["--num-cpus"],
    "bench env": ["--steps", "--repeats", "--vector-sizes", "--task"],
    "bench mpc": ["--seed", "--episodes", "--backend"],
}
PARSER = build_parser()


@FUZZ
@given(st.sampled_from(sorted(OPTIONS)).flatmap(lambda cmd: st.tuples(
    st.just(cmd), st.sampled_from(OPTIONS[cmd]), st.one_of(
        numbers.map(str), st.text(max_size=12), st.sampled_from(["nan", "inf", "-1", "1e400"])))))
def test_command_line_values_parse_or_fail_naming_the_option(case):
    cmd, opt, value = case
    argv = [*cmd.split(), opt, value]
    if cmd in ("train", "sweep"):
        argv += ["--out", "o"] + (["s.yaml"] if cmd == "sweep" else [])
    try:
        args = PARSER.parse_args(argv)
    except CliError as err:
        assert "\n" not in err.message
        assert opt in err.message or "expected one argument" in err.message, err.message
        return
    for name in ("seed", "episodes", "timesteps", "num_envs", "steps", "repeats",
                 "max_episode_steps", "num_cpus"):
        v = getattr(args, name, None)
        if v is not None:
            assert isinstance(v, int) and v >= 0
    for name in ("r", "v", "omega"):
        v = getattr(args, name, None)
        if v is not None:
            assert math.isfinite(v)
