"""Sweeps: rows, resume after kill -9, recorded errors, bad files, identity, locking, dedupe."""

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

pytest.importorskip("ray")
pytest.importorskip("pyarrow")

import coni_gym.experiments.sweep as sweep_mod  # noqa: E402
from coni_gym.experiments.sweep import (  # noqa: E402
    SweepError,
    _DirLock,
    _write_part,
    episode_specs,
    load_sweep,
    read_results,
    run_specs,
    run_sweep,
    summarise,
    sweep_hash,
)

SMALL = """
task: hover
agent: cascaded
target: circle
grid: {{r: [0.5, 1.0], v: [0.5], omega: [0.3, 0.6, 0.9]}}
episodes_per_config: 1
seed: 0
chunk: {chunk}
fixed: {{max_episode_steps: {steps}}}
"""
TIME_COLUMNS = {"wall_time_s", "cpu_time_s", "act_time_median_ms", "solve_time_median_ms"}


@pytest.fixture(scope="module")
def ray_local():
    import ray

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             configure_logging=False)
    yield ray
    ray.shutdown()


def _write(tmp_path, text, name="s.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def _small(tmp_path, chunk=2, steps=40, name="s.yaml"):
    return load_sweep(_write(tmp_path, SMALL.format(chunk=chunk, steps=steps), name))


def _inline(cfg, out, **kw):
    return run_sweep(cfg, out, progress=False, executor="inline", **kw)


def fail_r1(specs, fixed):
    """A runner whose episodes at r = 1 raise (as a broken solver would)."""
    rows = run_specs(specs, fixed)
    for row in rows:
        if row["r"] == 1.0:
            row["error"] = "RuntimeError: injected failure"
    return rows


# -- on Ray ---------------------------------------------------------------------------------------
@pytest.mark.slow
def test_six_episode_sweep_writes_six_rows_and_figures(tmp_path, ray_local):
    cfg = _small(tmp_path, chunk=2, steps=200)
    res = run_sweep(cfg, tmp_path / "out", progress=False)
    assert res["episodes_run"] == 6 and res["errors"] == 0
    df = read_results(tmp_path / "out")
    assert len(df) == 6 and df["id"].is_unique and df["error"].isna().all()
    assert set(df["omega"]) == {0.3, 0.6, 0.9} and {"r", "v", "seed", "mean_tracking_error"} \
        <= set(df.columns)
    again = run_sweep(cfg, tmp_path / "out", progress=False)  # nothing left to do
    assert again["episodes_run"] == 0 and len(read_results(tmp_path / "out")) == 6
    from coni_gym.experiments.figures import plot_sweep

    figs = plot_sweep(tmp_path / "out")["figures"]
    assert all(Path(f).stat().st_size > 10_000 for f in figs)


@pytest.mark.slow
def test_ray_rows_equal_inline_rows(tmp_path, ray_local):
    cfg = _small(tmp_path, chunk=4, steps=60)
    run_sweep(cfg, tmp_path / "ray", progress=False)
    _inline(_small(tmp_path, chunk=1, steps=60), tmp_path / "inline")
    a, b = (read_results(tmp_path / d).sort_values("id").reset_index(drop=True)
            for d in ("ray", "inline"))
    cols = [c for c in a.columns if "time" not in c]
    assert a[cols].equals(b[cols])


@pytest.mark.slow
def test_killed_sweep_resumes_without_duplicates(tmp_path):
    cfg_path = _write(tmp_path, SMALL.format(chunk=1, steps=1500))
    out = tmp_path / "killed"
    driver = subprocess.Popen([sys.executable, "-m", "coni_gym.cli", "sweep", str(cfg_path),
                               "--out", str(out), "--num-cpus", "1"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              start_new_session=True)
    deadline = time.time() + 240
    while time.time() < deadline and len(list(out.glob("part-*.parquet"))) < 2:
        time.sleep(0.2)
    os.killpg(driver.pid, signal.SIGKILL)
    driver.wait()
    parts = len(list(out.glob("part-*.parquet")))
    assert 2 <= parts < 6, parts
    done = p = subprocess.run([sys.executable, "-m", "coni_gym.cli", "sweep", str(cfg_path),
                               "--out", str(out), "--num-cpus", "1", "--json"],
                              capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    res = json.loads(done.stdout)
    assert res["episodes_skipped"] >= 2 and res["episodes_total"] == 6 and res["errors"] == 0
    df = read_results(out)
    assert len(df) == 6 and df["id"].is_unique


@pytest.mark.slow
def test_error_rows_on_ray_are_counted(tmp_path, ray_local):
    import ray.cloudpickle

    cfg = _small(tmp_path)
    # a task that cannot even start on a worker (the runner's module is not importable there):
    # every episode of it is an error row, the sweep goes on
    res = run_sweep(cfg, tmp_path / "broken", progress=False, runner=fail_r1)
    assert res["errors"] == 6 and "No module named" in res["first_error"]
    assert read_results(tmp_path / "broken")["error"].notna().all()
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    try:
        res = run_sweep(cfg, tmp_path / "out", progress=False, runner=fail_r1)
    finally:
        ray.cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    assert res["errors"] == 3 and res["first_error"] == "RuntimeError: injected failure"


# -- errors -------------------------------------------------------------------------------------
def test_an_episode_that_raises_is_recorded():
    specs = episode_specs(load_sweep_text(SMALL.format(chunk=3, steps=20)))
    rows = run_specs(specs[:2], {"env_kwargs": {"z": -1.0}})
    assert len(rows) == 2 and all("'z' must be a finite number in (0, 20]" in r["error"] for r in rows)
    assert all(r["mean_tracking_error"] is None for r in rows)


def load_sweep_text(text, tmp=None):
    import tempfile

    d = Path(tmp or tempfile.mkdtemp())
    return load_sweep(_write(d, text))


def test_error_rows_are_not_done_and_rerun_on_resume(tmp_path):
    cfg = _small(tmp_path)
    out = tmp_path / "out"
    res = _inline(cfg, out, runner=fail_r1)
    assert res["errors"] == 3 and res["episodes_run"] == 6
    assert res["first_error"] == "RuntimeError: injected failure"
    df = read_results(out)
    assert len(df) == 6 and df["error"].notna().sum() == 3
    assert summarise(df)["errors"] == 3
    again = _inline(cfg, out)  # the "compiler" works now: only the error rows run again
    assert again["episodes_run"] == 3 and again["errors"] == 0
    df = read_results(out)
    assert len(df) == 6 and df["id"].is_unique and df["error"].isna().all()
    assert len(read_results(out, dedupe=False)) == 9
    assert _inline(cfg, out)["episodes_run"] == 0


def test_bad_fixed_values_fail_before_any_row_or_sweep_json(tmp_path):
    text = SMALL.format(chunk=3, steps=20).replace("fixed: {", "fixed: {env_kwargs: {z: -1.0}, ")
    cfg = load_sweep(_write(tmp_path, text))
    with pytest.raises(SweepError, match=r"r = 0.5.*'z' must be a finite number in \(0, 20\]") as exc:
        _inline(cfg, tmp_path / "bad")
    assert exc.value.arg == "config"
    assert not list((tmp_path / "bad").glob("part-*")) and \
        not (tmp_path / "bad" / "sweep.json").exists()
    # a fixed file then runs in the same directory
    assert _inline(_small(tmp_path), tmp_path / "bad")["episodes_run"] == 6


def test_preflight_checks_every_value_of_each_axis(tmp_path):
    text = ("agent: cascaded\ntarget: circle\ngrid: {r: [1.0], omega: [0.3, 0.5]}\n"
            "fixed: {max_episode_steps: 5}\n")
    cfg = load_sweep(_write(tmp_path, text))
    calls = []
    real = sweep_mod._spec_env

    def spy(spec, fixed):
        calls.append((spec["r"], spec["omega"]))
        return real(spec, fixed)

    sweep_mod._spec_env = spy
    try:
        sweep_mod.preflight(cfg)
    finally:
        sweep_mod._spec_env = real
    assert calls == [(1.0, 0.3), (1.0, 0.5)]


# -- identity, lock, dedupe ------------------------------------------------------------------
def test_resume_with_another_definition_is_refused_naming_the_difference(tmp_path):
    cfg = _small(tmp_path)
    out = tmp_path / "out"
    _inline(cfg, out)
    before = (out / "sweep.json").read_bytes()
    other = load_sweep(_write(tmp_path, SMALL.format(chunk=2, steps=40).replace(
        "fixed: {", "fixed: {noise: none, "), "other.yaml"))
    with pytest.raises(SweepError, match=r"another sweep definition.*fixed\.noise: \(absent\) "
                                         r"-> \"none\"") as exc:
        _inline(other, out)
    assert exc.value.arg == "--out"
    wider = load_sweep(_write(tmp_path, SMALL.format(chunk=2, steps=40).replace(
        "omega: [0.3, 0.6, 0.9]", "omega: [0.3, 0.6]"), "wider.yaml"))
    with pytest.raises(SweepError, match=r"grid\.omega: \[0\.3, 0\.6, 0\.9\] -> \[0\.3, 0\.6\]"):
        _inline(wider, out)
    assert (out / "sweep.json").read_bytes() == before
    assert len(read_results(out)) == 6
    # name and chunk change no row: a resume with other values of them is the same sweep
    renamed = _small(tmp_path, chunk=5, name="renamed.yaml")
    assert sweep_hash(renamed) == sweep_hash(cfg)
    assert _inline(renamed, out)["episodes_skipped"] == 6


def test_sweep_hash_covers_the_whole_definition(tmp_path):
    base = _small(tmp_path)
    h = sweep_hash(base)
    for old, new in (("seed: 0", "seed: 1"), ("agent: cascaded", "agent: coni-mpc"),
                     ("max_episode_steps: 40", "max_episode_steps: 41"),
                     ("episodes_per_config: 1", "episodes_per_config: 2"),
                     ("target: circle", "target: s-shape"), ("v: [0.5]", "v: [0.6]")):
        text = SMALL.format(chunk=2, steps=40)
        assert old in text
        assert sweep_hash(load_sweep(_write(tmp_path, text.replace(old, new), "x.yaml"))) != h
    agent_opt = SMALL.format(chunk=2, steps=40) + "agent_kwargs: {k_att: 8.0}\n"
    assert sweep_hash(load_sweep(_write(tmp_path, agent_opt, "y.yaml"))) != h


def test_directory_with_parts_but_no_sweep_json_is_refused(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    _write_part(out, [{"id": "x", "error": None}])
    with pytest.raises(SweepError, match="no sweep.json"):
        _inline(_small(tmp_path), out)


def test_an_earlier_sweep_json_is_accepted_when_it_matches(tmp_path):
    cfg = _small(tmp_path)
    out = tmp_path / "out"
    _inline(cfg, out)
    meta = json.loads((out / "sweep.json").read_text())
    (out / "sweep.json").write_text(json.dumps({"config": meta["config"]}))  # the old format
    assert _inline(cfg, out)["episodes_skipped"] == 6
    assert json.loads((out / "sweep.json").read_text())["sweep_id"] == sweep_hash(cfg)
    meta["config"]["seed"] = 9
    (out / "sweep.json").write_text(json.dumps({"config": meta["config"]}))
    with pytest.raises(SweepError, match=r"seed: 9 -> 0"):
        _inline(cfg, out)


def test_a_second_sweep_into_a_locked_directory_fails_at_once(tmp_path, capfd):
    cfg_path = _write(tmp_path, SMALL.format(chunk=2, steps=20))
    out = tmp_path / "out"
    out.mkdir()
    with _DirLock(out):
        start = time.monotonic()
        with pytest.raises(SweepError, match=f"another sweep \\(pid {os.getpid()}.*is writing"):
            _inline(load_sweep(cfg_path), out)
        from coni_gym.cli import main

        assert main(["sweep", str(cfg_path), "--out", str(out), "--json"]) == 2
        o, e = capfd.readouterr()
        assert "another sweep" in json.loads(o)["error"]["message"]
        assert e.count("\n") == 1 and "argument --out" in e
        assert time.monotonic() - start < 10
    assert not list(out.glob("part-*"))
    assert _inline(load_sweep(cfg_path), out)["episodes_run"] == 6  # released


def test_a_concurrent_process_holding_the_lock_blocks_a_sweep(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sys, time\n"
        "from pathlib import Path\n"
        "from coni_gym.experiments.sweep import _DirLock\n"
        f"with _DirLock(Path({str(out)!r})):\n"
        "    print('locked', flush=True)\n"
        "    time.sleep(60)\n")], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(SweepError, match=f"pid {holder.pid}"):
            _inline(_small(tmp_path), out)
    finally:
        holder.kill()
        holder.wait()


def test_read_results_plot_and_summaries_keep_one_row_per_id(tmp_path):
    out = tmp_path / "out"
    cfg = _small(tmp_path)
    _inline(cfg, out)
    df = read_results(out)
    row = df.iloc[0].to_dict()
    # another run's row for the same id (newer), and an error row (newest): the newer success wins
    _write_part(out, [{**row, "mean_tracking_error": 0.25, "failed": True}])
    time.sleep(0.01)
    _write_part(out, [{**row, "mean_tracking_error": None, "error": "RuntimeError: x"}])
    raw = read_results(out, dedupe=False)
    assert len(raw) == 8
    df2 = read_results(out)
    assert len(df2) == 6 and df2["id"].is_unique
    kept = df2[df2["id"] == row["id"]].iloc[0]
    assert kept["mean_tracking_error"] == 0.25 and kept["error"] is None
    s = summarise(raw)
    assert s["episodes"] == 6 and s["errors"] == 0
    from coni_gym.experiments.figures import plot_sweep

    res = plot_sweep(out, tmp_path / "figs")
    assert res["configs"] == 6 and res["failures"] == 1


def test_parts_hold_many_rows_when_the_sweep_is_large(tmp_path, monkeypatch):
    monkeypatch.setattr(sweep_mod, "MAX_PARTS", 3)
    text = ("agent: cascaded\ngrid: {r: [0.5, 1.0, 1.5], omega: [0.1, 0.2, 0.3, 0.4]}\n"
            "chunk: 1\nfixed: {max_episode_steps: 5}\n")
    res = _inline(load_sweep(_write(tmp_path, text)), tmp_path / "out")
    assert res["episodes_run"] == 12 and res["parts_written"] == 3
    assert len(list((tmp_path / "out").glob("part-*.parquet"))) == 3


# -- determinism -----------------------------------------------------------------------------
def test_rows_depend_only_on_their_seed_and_parameters(tmp_path):
    cfg = _small(tmp_path, steps=80)
    specs = episode_specs(cfg)
    fixed = cfg.run_settings()
    alone = run_specs([specs[3]], fixed)[0]
    after_others = run_specs(specs[:4], fixed)[3]
    again = run_specs([specs[3]], fixed)[0]
    timing = {k for k in alone if "time" in k}
    assert timing == TIME_COLUMNS
    strip = [{k: v for k, v in r.items() if k not in timing} for r in (alone, after_others, again)]
    assert strip[0] == strip[1] == strip[2]
    assert strip[0]["error"] is None and strip[0]["steps"] == 80


# -- bad files ------------------------------------------------------------------------------------
@pytest.mark.parametrize("text,match", [
    ("task: hover\nagent: coni-mpc\ngrid: {r: [1.0]}\nepisodes: 3\n", r"unknown key.*episodes"),
    ("task: hover\nagent: coni-mpc\ngrid: {}\n", "grid is empty"),
    ("task: hover\nagent: coni-mpc\ngrid: {r: [-1.0, 1.0]}\n", "'r' must be >= 0"),
    ("task: hover\nagent: coni-mpc\ngrid: {mass: [1.0]}\n", "unknown grid key"),
    ("task: hover\nagent: nobody\ngrid: {r: [1.0]}\n", "unknown agent"),
    ("task: hover\nagent: coni-mpc\ngrid: {r: {start: 0, stop: 1}}\n", "start, stop, step"),
    ("agent: cascaded\ngrid: {r: {start: 0, stop: .inf, step: 1}}\n", "finite"),
    ("agent: cascaded\ngrid: {r: {start: 0, stop: 1, step: .nan}}\n", "finite"),
    ("agent: cascaded\ngrid: {r: {start: 0, stop: 1, step: 1.0e-9}}\n", "at most 1000"),
    ("agent: cascaded\ngrid: {r: {start: 0, stop: 1, step: 0}}\n", "step > 0"),
    ("agent: cascaded\ngrid: {r: {start: 0, stop: 1.0e-13, step: 1.0e-15}}\n", "more than once"),
    ("agent: cascaded\ngrid: {r: [1.0, 0.5, 1.0]}\n", "value 1 more than once"),
    ("agent: cascaded\ngrid: {r: [true]}\n", "finite number"),
    ("agent: cascaded\ngrid: {r: ['1']}\n", "finite number"),
    ("agent: cascaded\ngrid: {r: 1.0}\n", "must be a list"),
    ("agent: cascaded\ngrid: {r: [1.0]}\nseed: -1\n", r"'seed' = -1.*integer in \[0, "),
    ("agent: cascaded\ngrid: {r: [1.0]}\nseed: 4294967295\nepisodes_per_config: 2\n",
     "seed \\+ episodes_per_config"),
    ("agent: cascaded\ngrid: {r: [1.0]}\nepisodes_per_config: 0\n", "episodes_per_config"),
    ("agent: cascaded\ngrid: {r: [1.0]}\nchunk: 0\n", "'chunk'"),
    ("agent: cascaded\ngrid: {r: [1.0]}\nfixed: {mass: 1}\n", "unknown fixed key"),
    ("agent: cascaded\ngrid: {r: [1.0]}\nfixed: {env_kwargs: {noise: none}}\n", "may not set"),
    ("agent: cascaded\ngrid: {v: [1.0]}\nfixed: {target_kwargs: {v: 2}}\n", "which the grid"),
    ("agent: cascaded\ngrid: {r: [1.0]}\nfixed: {env_kwargs: [1]}\n", "must be a mapping"),
    ("agent: cascaded\ngrid: {r: [1.0]}\nfixed: {max_episode_steps: 0}\n", "max_episode_steps"),
    ("agent: cascaded\ngrid: {r: [1.0]}\nagent_kwargs: {kp: [1, 1, 1]}\n"
     "fixed: {agent_kwargs: {kd: [1, 1, 1]}}\n", "once"),
    ("agent: cascaded\ngrid: {r: [1.0]}\nagent_kwargs: {gain: 1}\n", r"unknown option.*kp"),
    ("agent: cascaded\ngrid: {r: [1.0]}\nagent_kwargs: {k_att: .inf}\n", "finite"),
    ("agent: cascaded\ngrid: {r: [1.0]}\ngrid: {v: [1.0]}\n", "given twice"),
    ("agent: cascaded\ngrid: {r: [1.0]}\ntask: [hover\n", "invalid YAML"),
    ("- 1\n- 2\n", "mapping at the top level"),
    ("agent: cascaded\ngrid:\n  r: {start: 0, stop: 2, step: 0.02}\n  v: {start: 0, stop: 2, "
     "step: 0.02}\n  omega: {start: 0, stop: 2, step: 0.02}\n", r"at most 200,000"),
])
def test_bad_sweep_files_fail_before_work(tmp_path, text, match):
    start = time.monotonic()
    with pytest.raises((ValueError, TypeError), match=match):
        load_sweep(_write(tmp_path, text))
    assert time.monotonic() - start < 5


def test_grid_size_is_checked_before_values_are_built(tmp_path, monkeypatch):
    built = []
    monkeypatch.setattr(sweep_mod, "expand_values",
                        lambda k, spec: built.append(k) or [0.0])
    with pytest.raises(SweepError, match="at most 1000 per parameter"):
        load_sweep(_write(tmp_path, "agent: cascaded\ngrid: {r: {start: 0, stop: 1000000, "
                                    "step: 1.0e-3}}\n"))
    assert built == []
    assert sweep_mod.MAX_EPISODES < math.inf


def test_shipped_sweep_files_and_the_paper_grid():
    from coni_gym.config import config_dir

    full = load_sweep(config_dir() / "sweeps" / "fixed_point.yaml")
    assert len(episode_specs(full)) == 9261
    plan = load_sweep(config_dir() / "sweeps" / "fixed_plan.yaml")
    assert {s["r"] for s in episode_specs(plan)} == {round(3 + 0.1 * i, 10) for i in range(21)}
    coarse = load_sweep(config_dir() / "sweeps" / "fixed_point_coarse.yaml")
    assert len(episode_specs(coarse)) == 125
    for name in ("fixed_plan_coarse", "fixed_point_coarse_world", "fixed_plan_coarse_world"):
        load_sweep(config_dir() / "sweeps" / f"{name}.yaml")


# -- batched episodes ------------------------------------------------------------------------
BATCH_CASES = [
    ("coni-mpc", {}, "hover", {"r": 1.5, "noise": "paper", "sim_profile": "ideal"}),
    ("world-mpc", {}, "hover", {"r": 1.0, "noise": "paper", "sim_profile": "realistic"}),
    ("world-mpc", {"drift": 0.05, "motion_model": "constant-velocity"}, "hover",
     {"r": 0.5, "noise": "paper"}),
    ("coni-mpc", {}, "landing", {"r": 4.0, "noise": "paper", "sim_profile": "realistic",
                                  "randomize": True}),
    # whole short landings: touchdown, the idle motors and the settle window, batched too
    ("coni-mpc", {}, "landing", {"r": 0.5, "z0": 0.8, "noise": "paper",
                                  "max_episode_steps": 600}),
    ("world-mpc", {}, "landing", {"r": 0.5, "z0": 0.8, "noise": "paper",
                                   "max_episode_steps": 600}),
]


@pytest.mark.parametrize("agent,akw,task,ekw", BATCH_CASES)
def test_batched_rows_equal_the_same_episodes_run_alone(agent, akw, task, ekw):
    """One vector env and one compiled solve per step for many episodes; every episode's
    numbers are those it has alone, whatever the batch (composition, order, size)."""
    from coni_gym.evaluation import drop_timing
    from coni_gym.experiments.batch import run_episodes

    targets = [("circle", {"v": 1.0, "omega": 0.31}), ("s-shape", {"v": 0.5, "omega": 0.71}),
               ("random", {"v": 1.5, "omega": 1.0}), ("deck", {"v": 1.0, "omega": 0.5})]
    eps = [{"task": task, "target": t, "target_kwargs": k,
            "env_kwargs": {"max_episode_steps": 150, **ekw}, "seed": 10 + i}
           for i, (t, k) in enumerate(targets)]
    alone = run_episodes(eps, agent, akw, batch=False)
    together = run_episodes(eps, agent, akw, batch=True)
    other = run_episodes(eps[::-1][:3], agent, akw, batch=True, max_batch=2)[::-1]
    strip = [{k: v for k, v in drop_timing(r).items() if k != "cpu_time_s"}
             for r in alone + together + other]
    a, b, c = strip[:4], strip[4:8], strip[8:]
    assert all(r.get("error") is None for r in a + b + c), [r.get("error") for r in a + b + c]
    assert a == b
    assert b[1:] == c
    assert a[0]["steps"] == ekw.get("max_episode_steps", 150) or a[0]["terminated"]
    if ekw.get("max_episode_steps"):  # the whole landings: down and resting on the pad
        assert all(r["touchdown"] for r in a), [r["termination_reason"] for r in a]
        assert sum(r["termination_reason"] == "landed" for r in a) >= 3


def test_chunks_hold_one_range_each_and_cover_every_spec(tmp_path):
    from coni_gym.experiments.sweep import make_chunks

    cfg = load_sweep(_write(tmp_path, "agent: coni-mpc\ngrid: {v: [0, 1, 2], r: [0.5, 1.0], "
                                      "omega: [0.1, 0.2, 0.3, 0.4, 0.5]}\n"))
    specs = episode_specs(cfg)
    chunks = make_chunks(specs, 4)
    assert sorted(s["id"] for c in chunks for s in c) == sorted(s["id"] for s in specs)
    assert all(len({s["r"] for s in c}) == 1 and len(c) <= 4 for c in chunks)
    assert sorted(len(c) for c in chunks) == [3, 3] + [4] * 6  # 15 per r: 4, 4, 4, 3
