"""Recordings (read back with rerun's own reader), env render modes, plots, the view command."""

import gymnasium as gym
import numpy as np
import pytest

import coni_gym
from agents import ConiMPC
from coni_gym.cli import main
from coni_gym.evaluation import make_env
from coni_gym.viz.plots import read_recording
from coni_gym.viz.recorder import EpisodeRecorder

ENTITIES = {"/world/target", "/world/target/drone", "/world/target/body",
            "/world/target/drone/frame", "/world/target/drone_trail", "/world/target/reference",
            "/world/drone_trail", "/world/target_trail", "/world/reference_w",
            "/tracking_error/estimate", "/tracking_error/true", "/command/T", "/imu/acc_z",
            "/world/ground"}


def _record_episode(path, task="rings", steps=300):
    env = make_env(task, target="s-shape", target_kwargs={"v": 0.15, "omega": 0.3})
    agent = ConiMPC.for_env(env)
    rec = EpisodeRecorder(path)
    obs, info = env.reset(seed=0)
    agent.reset()
    rec.record(env, info, agent)
    rels, preds = [info["rel_state"]], []
    for _ in range(steps):
        obs, _, te, tr, info = env.step(agent.act(obs, info))
        rec.record(env, info, agent)
        rels.append(info["rel_state"])
        preds.append(agent.predicted["x"][:, 0:3].copy())
    rec.close()
    return np.array(rels), preds


def test_recording_reads_back_with_rerun_reader(tmp_path):
    path = tmp_path / "ep.rrd"
    rels, preds = _record_episode(path)
    rec = read_recording(path)
    assert ENTITIES | {"/world/target/rings", "/world/target/mpc_horizon", "/mpc/solve_ms"} \
        <= set(rec)
    drone = rec["/world/target/drone"]
    assert len(drone["step"]) == len(rels) == 301
    assert drone["step"][:3] == [0, 1, 2]
    for k in (0, 1, 150, 300):
        np.testing.assert_allclose(np.asarray(drone["Transform3D:translation"][k]).ravel(),
                                   rels[k][0:3], atol=1e-5)
        q = np.asarray(drone["Transform3D:quaternion"][k]).ravel()  # rerun: x, y, z, w
        np.testing.assert_allclose(np.r_[q[3], q[:3]], rels[k][6:10], atol=1e-5)
    hor = rec["/world/target/mpc_horizon"]["LineStrips3D:strips"]
    strip = np.asarray(hor[100][0], dtype=float)
    assert strip.shape == (21, 3)
    np.testing.assert_allclose(strip, preds[99], atol=1e-5)  # row 100 = after step 100
    assert len(rec["/world/target/rings"]["LineStrips3D:strips"][0]) == 4
    assert path.stat().st_size < 20e6


def test_env_render_mode_rerun_writes_one_file_per_episode(tmp_path):
    path = tmp_path / "env.rrd"
    env = gym.make("coni_gym/HoverPoint-v0", render_mode="rerun", rerun_path=str(path))
    for seed in (0, 1):
        env.reset(seed=seed)
        for _ in range(20):
            env.step(env.unwrapped.core.hover_action)
        assert env.render() is None
    env.close()
    for p in (path, tmp_path / "env-ep1.rrd"):
        rec = read_recording(p)
        assert len(rec["/world/target/drone"]["step"]) == 21
        assert len(rec["/tracking_error/true"]["Scalars:scalars"]) == 21


def test_rerun_options_need_the_render_mode():
    with pytest.raises(ValueError, match="render_mode='rerun'"):
        gym.make("coni_gym/HoverPoint-v0", rerun_path="x.rrd")


def test_eval_record_and_plot(tmp_path):
    res = coni_gym.evaluate(task="hover", agent="coni-mpc", episodes=2, record=tmp_path / "h.rrd",
                            plot=tmp_path / "h.png", env_kwargs={"max_episode_steps": 100})
    assert res["recordings"] == [str(tmp_path / "h.rrd"), str(tmp_path / "h-ep1.rrd")]
    assert all((tmp_path / f).exists() for f in ("h.png", "h-ep1.png"))
    assert (tmp_path / "h.png").stat().st_size > 10_000


def test_view_without_display_and_png(tmp_path, monkeypatch, capsys):
    path = tmp_path / "v.rrd"
    _record_episode(path, steps=50)
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["view", str(path)]) == 1
    assert "no display" in capsys.readouterr().err
    assert main(["view", str(path), "--png", str(tmp_path / "v.png")]) == 0
    assert (tmp_path / "v.png").stat().st_size > 10_000
    assert main(["view", str(tmp_path / "missing.rrd")]) == 2
