"""rerun.io recordings of an episode: the world view and the target-frame view side by side.

The transform hierarchy carries the physics: ``world/target`` is the target's pose in W and
``world/target/drone`` the drone's pose *relative to the target* (``p``, ``q_NB``, as measured by
the simulator's truth), so the target-frame view (origin ``world/target``) shows the relative
motion the data says, and the world view composes it with the target's motion.

During the episode the recorder only appends to numpy buffers; :meth:`EpisodeRecorder.close`
sends everything column-wise (``send_columns``) and closes the file, so recording costs little
next to the episode itself.

Entities::

    world/ground                     static grid of the ground plane
    world/target                     Transform3D of N in W; box of the target body, its axes
    world/target/drone               Transform3D of B in N; arms, rotors, axes
    world/target/drone_trail         the drone's relative positions (points, one per step)
    world/target/reference           the task's whole reference in N (static line)
    world/target/rings               the rings, when the task has them (static)
    world/target/mpc_horizon         the agent's predicted horizon, when it exposes one
    world/drone_trail, world/target_trail, world/reference_w   the same flight in W
    tracking_error/{estimate,true}, command/{T,wx,wy,wz}, imu/{acc,gyro}_{x,y,z}, mpc/solve_ms
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from coni_gym import geometry as geo
from coni_gym.dynamics import quat_rotate

TIMELINES = ("sim_time", "step")


def _xyzw(q: np.ndarray) -> np.ndarray:
    """rerun stores quaternions as [x, y, z, w]; coni-gym as [w, x, y, z]."""
    return np.ascontiguousarray(np.concatenate([q[..., 1:4], q[..., :1]], axis=-1))


def _circle(center: np.ndarray, normal: np.ndarray, radius: float, n: int = 48) -> np.ndarray:
    a = np.cross(normal, [0.0, 0.0, 1.0])
    if np.linalg.norm(a) < 1e-6:
        a = np.cross(normal, [1.0, 0.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(normal, a)
    th = np.linspace(0, 2 * np.pi, n + 1)[:, None]
    return center + radius * (np.cos(th) * a + np.sin(th) * b)


def default_blueprint(has_horizon: bool = True) -> Any:
    """World view | target-frame view | time series, with trails accumulating up to the cursor."""
    import rerun.blueprint as rrb

    trail = rrb.VisibleTimeRange("sim_time", start=rrb.TimeRangeBoundary.infinite(),
                                 end=rrb.TimeRangeBoundary.cursor_relative())
    series = [rrb.TimeSeriesView(origin="tracking_error", name="tracking error [m]"),
              rrb.TimeSeriesView(origin="command", name="command [m/s², rad/s]"),
              rrb.TimeSeriesView(origin="imu", name="target IMU")]
    if has_horizon:
        series.append(rrb.TimeSeriesView(origin="mpc", name="MPC solve time [ms]"))
    return rrb.Blueprint(
        rrb.Vertical(
            rrb.Horizontal(
                rrb.Spatial3DView(origin="world", name="World frame W", time_ranges=[trail]),
                rrb.Spatial3DView(origin="world/target", name="Target frame N",
                                  time_ranges=[trail]),
            ),
            rrb.Horizontal(*series),
            row_shares=[3, 2],
        ),
        collapse_panels=True,
    )


class EpisodeRecorder:
    """Record one or more episodes of a coni-gym env to a ``.rrd`` file (or a given stream).

    Use :meth:`record` after ``reset`` and after every ``step`` (with the agent, to log its
    predicted horizon and solve time), then :meth:`close`, which writes the file completely (a
    recording is readable only after its stream is disconnected).
    """

    def __init__(self, path: str | Path | None = None, stream: Any = None,
                 application_id: str = "coni_gym", recording_name: str | None = None) -> None:
        import rerun as rr

        if (path is None) == (stream is None):
            raise ValueError("EpisodeRecorder needs exactly one of path= or stream=")
        self.path = Path(path) if path is not None else None
        self.rr = rr
        self._own_stream = stream is None
        self.stream = stream or rr.RecordingStream(application_id)
        if recording_name:
            self.stream.send_recording_name(recording_name)
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.stream.save(self.path, default_blueprint=default_blueprint())
        self._static_done = False
        self._buf: dict[str, np.ndarray] = {}
        self._n = 0
        self._closed = False

    # -- per step --------------------------------------------------------------------------
    def record(self, env: Any, info: dict[str, Any], agent: Any = None) -> None:
        """Buffer one step (call after reset and after every step)."""
        base = env.unwrapped
        if not self._static_done:
            self._log_static(base)
            self._alloc(base.max_episode_steps + 1, agent)
        n = self._n
        if n == self._cap:
            self._grow()
        c, b = base.core, self._buf
        b["t"][n] = c.t[0]
        b["step"][n] = c.steps[0]
        b["target"][n] = c.target_state[0]
        b["drone_w"][n] = c.drone[0, 0:3]
        b["rel"][n] = c.rel[0]
        b["ref"][n] = c.ref[0]
        b["err"][n] = (info["tracking_error"], info["tracking_error_true"])
        b["cmd"][n] = c.cmd[0]
        b["imu"][n] = c.imu_filt[0]
        if "horizon" in b:
            solver = agent.solver
            b["horizon"][n] = solver.trajectory()[0][:, 0:3]
            b["solve_ms"][n] = agent.stats["last_solve_ms"]
        self._n = n + 1

    def _alloc(self, cap: int, agent: Any) -> None:
        self._cap, self._n = cap, 0
        shapes = {"t": (), "step": (), "target": (19,), "drone_w": (3,), "rel": (10,),
                  "ref": (10,), "err": (2,), "cmd": (4,), "imu": (6,)}
        if agent is not None and hasattr(agent, "solver") and hasattr(agent, "predicted"):
            shapes["horizon"] = (agent.solver.N + 1, 3)
            shapes["solve_ms"] = ()
        self._buf = {k: np.zeros((cap, *sh), dtype=np.int64 if k == "step" else float)
                     for k, sh in shapes.items()}

    def _grow(self) -> None:
        self._buf = {k: np.concatenate([v, np.zeros_like(v)]) for k, v in self._buf.items()}
        self._cap *= 2

    # -- static scene ------------------------------------------------------------------------
    def _log_static(self, base: Any) -> None:
        rr, s = self.rr, self.stream
        self._static_done = True
        grid = []
        for v in np.arange(-20, 21, 2.0):
            grid += [[[v, -20, 0], [v, 20, 0]], [[-20, v, 0], [20, v, 0]]]
        s.log("world/ground", rr.LineStrips3D(grid, colors=[90, 90, 90], radii=0.005),
              static=True)
        lx, ly, lz = geo.TARGET_SIZE
        s.log("world/target/body", rr.Boxes3D(centers=[[0, 0, -lz / 2]],
                                               half_sizes=[[lx / 2, ly / 2, lz / 2]],
                                               colors=[40, 110, 200], fill_mode="solid"),
              static=True)
        px, py = geo.PAD_SIZE
        s.log("world/target/pad", rr.Boxes3D(centers=[[0, 0, 0.002]],
                                              half_sizes=[[px / 2, py / 2, 0.002]],
                                              colors=[240, 200, 40]), static=True)
        s.log("world/target/axes", rr.Arrows3D(vectors=np.eye(3) * 0.4,
                                               colors=[[255, 0, 0], [0, 200, 0], [0, 0, 255]]),
              static=True)
        w = geo.DRONE_WIDTH / 2
        arms = [[[-w, -w, 0], [w, w, 0]], [[-w, w, 0], [w, -w, 0]]]
        rotors = [_circle(np.array([sx * w, sy * w, 0.01]), np.array([0, 0, 1.0]), 0.045, 16)
                  for sx in (-1, 1) for sy in (-1, 1)]
        s.log("world/target/drone/frame", rr.LineStrips3D(arms + [r.tolist() for r in rotors],
                                                          colors=[230, 80, 40], radii=0.008),
              static=True)
        s.log("world/target/drone/axes", rr.Arrows3D(vectors=np.eye(3) * 0.2,
                                                     colors=[[255, 0, 0], [0, 200, 0],
                                                             [0, 0, 255]]), static=True)
        task = base.task
        dur = task.duration(0) or base.max_episode_steps * base.dt
        ts = np.linspace(0.0, dur, max(2, int(dur / 0.02)))
        ref = task.reference(ts, 0)[:, 0:3]
        s.log("world/target/reference", rr.LineStrips3D([ref], colors=[120, 120, 120],
                                                        radii=0.006), static=True)
        if hasattr(task, "centres"):
            from coni_gym.tasks.rings import RIM_RADIUS

            rims = [_circle(c, n, RIM_RADIUS) for c, n in zip(task.centres[0], task.normals[0],
                                                                strict=True)]
            s.log("world/target/rings", rr.LineStrips3D(rims, colors=[250, 170, 0],
                                                        radii=geo.RING_TUBE_RADIUS), static=True)

    # -- flush -------------------------------------------------------------------------------
    def close(self) -> Path | None:
        """Send the buffered episode column-wise, then disconnect and close the file."""
        if self._closed:
            return self.path
        self._closed = True
        rr, s = self.rr, self.stream
        n = getattr(self, "_n", 0)
        b = {k: v[:n] for k, v in self._buf.items()}
        if n:
            idx = [rr.TimeColumn("sim_time", duration=b["t"]),
                   rr.TimeColumn("step", sequence=b["step"])]
            tgt, rel, ref, drone_w = b["target"], b["rel"], b["ref"], b["drone_w"]
            err, cmd, imu = b["err"], b["cmd"], b["imu"]
            s.send_columns("world/target", idx, rr.Transform3D.columns(
                translation=tgt[:, 0:3], quaternion=_xyzw(tgt[:, 9:13])))
            s.send_columns("world/target/drone", idx, rr.Transform3D.columns(
                translation=rel[:, 0:3], quaternion=_xyzw(rel[:, 6:10])))
            s.send_columns("world/target/drone_trail", idx, rr.Points3D.columns(
                positions=rel[:, 0:3]))
            s.send_columns("world/drone_trail", idx, rr.Points3D.columns(
                positions=drone_w[:, 0:3]))
            s.send_columns("world/target_trail", idx, rr.Points3D.columns(
                positions=tgt[:, 0:3]))
            ref_w = tgt[:, 0:3] + quat_rotate(tgt[:, 9:13], ref[:, 0:3])
            s.send_columns("world/reference_w", idx, rr.Points3D.columns(positions=ref_w))
            for name, col in (("estimate", err[:, 0]), ("true", err[:, 1])):
                s.send_columns(f"tracking_error/{name}", idx, rr.Scalars.columns(scalars=col))
            for i, name in enumerate(("T", "wx", "wy", "wz")):
                s.send_columns(f"command/{name}", idx, rr.Scalars.columns(scalars=cmd[:, i]))
            for i, name in enumerate(("acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z")):
                s.send_columns(f"imu/{name}", idx, rr.Scalars.columns(scalars=imu[:, i]))
            if "horizon" in b:
                hor = b["horizon"]
                s.send_columns("world/target/mpc_horizon", idx, rr.LineStrips3D.columns(
                    strips=hor).partition(np.ones(len(hor), dtype=np.int32)))
                s.send_columns("mpc/solve_ms", idx, rr.Scalars.columns(scalars=b["solve_ms"]))
        if self._own_stream:
            s.flush()
            s.disconnect()  # the file is complete (footer written) only after this
        return self.path

    def __enter__(self) -> EpisodeRecorder:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
