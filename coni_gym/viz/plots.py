"""Matplotlib figures: tracking error over time (paper Figs. 9-10), both views of a recording
(``coni-gym view --png``), and the docs' pictures (landing profile, ring course, learning curve).

The figures of a recording are drawn from the data read back from the ``.rrd`` file with
rerun's own reader (:func:`read_recording`, :func:`recording_arrays`), so they show what the
file holds.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from coni_gym import geometry as geo
from coni_gym.dynamics import quat_rotate
from coni_gym.spec import FAILURE_THRESHOLD  # on the episode's mean e_i

C_DRONE, C_TARGET, C_REF, C_RING, C_PAD = "tab:red", "tab:blue", "0.45", "orange", "gold"
C_EST, C_TRUE, C_HOR = "tab:orange", "tab:cyan", "tab:green"


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: str | Path, dpi: int = 120) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    _plt().close(fig)
    return path


def running_mean(x: np.ndarray) -> np.ndarray:
    """The mean of ``x[:k+1]`` at every k: the quantity the failure rule tests at the end."""
    x = np.asarray(x, dtype=float)
    return np.cumsum(x) / np.arange(1, len(x) + 1)


# -- tracking error over time -------------------------------------------------------------------
def plot_tracking(history: dict[str, np.ndarray], path: str | Path, title: str = "") -> Path:
    """Error over time with the target's motion phase shaded (at rest / moving straight /
    turning), like the paper's Figs. 9 and 10. ``history`` keys: ``t``, ``err``, ``err_true``,
    ``target_speed``, ``target_yaw_rate``, ``rel``, ``ref``.

    The failure rule is on the episode's *mean* error, so the 0.30 m threshold is drawn against
    the running mean (thick lines); the instantaneous errors are the thin ones."""
    plt = _plt()
    t = history["t"]
    fig, axes = plt.subplots(3, 1, figsize=(10, 7.5), sharex=True,
                             gridspec_kw={"height_ratios": [2, 2, 1]})
    speed, yr = history["target_speed"], history["target_yaw_rate"]
    phase = np.where(speed < 0.05, 0, np.where(np.abs(yr) < 0.05, 1, 2))
    colors = {0: ("tab:blue", "target at rest"), 1: ("tab:orange", "target moving straight"),
              2: ("tab:red", "target turning")}
    for ax in axes:
        start = 0
        for k in range(1, len(t) + 1):
            if k == len(t) or phase[k] != phase[start]:
                c, lab = colors[int(phase[start])]
                ax.axvspan(t[start], t[min(k, len(t) - 1)], color=c, alpha=0.10, lw=0,
                           label=lab if ax is axes[0] else None)
                start = k
    ax = axes[0]
    ax.plot(t, history["err"], color=C_EST, lw=0.6, alpha=0.7, label="e_i, estimate (paper)")
    ax.plot(t, history["err_true"], color=C_TRUE, lw=0.6, alpha=0.7, label="e_i, true")
    ax.plot(t, running_mean(history["err"]), color=C_EST, lw=2.2,
            label="running mean of e_i (estimate)")
    ax.plot(t, running_mean(history["err_true"]), color=C_TRUE, lw=2.2,
            label="running mean of e_i (true)")
    ax.axhline(FAILURE_THRESHOLD, color="k", ls=":", lw=1.0,
               label=f"failure threshold on the episode mean ({FAILURE_THRESHOLD:.2f} m)")
    ax.set_ylabel("tracking error [m]")
    ax.set_ylim(0, max(FAILURE_THRESHOLD * 1.3, float(np.percentile(history["err"], 99.5)) * 1.1))
    handles, labels = ax.get_legend_handles_labels()
    uniq = dict(zip(labels, handles, strict=True))
    ax.legend(uniq.values(), uniq.keys(), fontsize=7, loc="upper left",
              bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    for i, (name, c) in enumerate(zip("xyz", ("C0", "C1", "C2"), strict=True)):
        axes[1].plot(t, history["rel"][:, i], color=c, lw=1.0, label=f"p_{name} (true)")
        axes[1].plot(t, history["ref"][:, i], color=c, lw=0.8, ls="--", label=f"p_{name} reference")
    axes[1].set_ylabel("relative position in N [m]")
    axes[1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    axes[2].plot(t, speed, label="speed v [m/s]")
    axes[2].plot(t, yr, label="yaw rate ω [rad/s]")
    axes[2].set_ylabel("target")
    axes[2].set_xlabel("time [s]")
    axes[2].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    if title:
        axes[0].set_title(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


# -- reading a recording ------------------------------------------------------------------------
def read_recording(path: str | Path) -> dict[str, Any]:
    """The logged columns of a coni-gym recording, read back with rerun's own reader:
    ``{entity_path: {component: list (one entry per step)}}``, rows in step order. Static
    components (geometry, styles, the ``/episode`` description) are one-entry lists, under
    their own names where the entity has no time-varying data of that name."""
    from rerun.chunk import RrdReader

    temporal: dict[str, dict[str, list]] = {}
    static: dict[str, dict[str, list]] = {}
    for chunk in RrdReader(str(path)).stream().to_chunks():
        rb = chunk.to_record_batch()
        dest = (static if chunk.is_static else temporal).setdefault(chunk.entity_path, {})
        for name in rb.schema.names:
            if name.startswith("rerun.controls"):
                continue
            dest.setdefault(name, []).extend(rb.column(name).to_pylist())
    for ent in temporal.values():
        if "step" in ent:
            order = np.argsort(np.asarray(ent["step"]), kind="stable")
            for k, v in list(ent.items()):
                ent[k] = [v[i] for i in order]
    out: dict[str, Any] = temporal
    for path_, comps in static.items():
        ent = out.setdefault(path_, {})
        for name, vals in comps.items():
            ent.setdefault(name, vals)
    return out


def read_blueprint(path: str | Path) -> dict[str, dict[str, Any]]:
    """The default blueprint stored in a recording: ``{blueprint entity path: {component:
    value}}`` (``/time_panel``, ``/view/<id>``, ``/view/<id>/EyeControls3D``, ...)."""
    from rerun.chunk import RrdReader

    reader = RrdReader(str(path))
    out: dict[str, dict[str, Any]] = {}
    for store in reader.blueprints():
        for chunk in reader.stream(store=store).to_chunks():
            rb = chunk.to_record_batch()
            ent = out.setdefault(chunk.entity_path, {})
            for name in rb.schema.names:
                if name.split(":")[0] in ("rerun.controls.RowId", "blueprint", "log_time"):
                    continue
                vals = rb.column(name).to_pylist()
                ent[name] = vals[-1][0] if vals and isinstance(vals[-1], list) and \
                    len(vals[-1]) == 1 else vals[-1]
    return out


def recording_arrays(rec: dict[str, Any] | str | Path) -> dict[str, Any]:
    """The flight of a recording as arrays: ``t`` (n,), ``target_pos`` / ``target_quat`` (W,
    wxyz), ``rel`` / ``rel_quat`` (the drone in N), ``drone_w``, ``ref_n`` / ``ref_w`` (the
    current reference point), ``err`` / ``err_true``, ``reference`` (the whole plan in N),
    ``rings`` (list of (m, 3) rims in N or None), ``horizon`` (n, N+1, 3) or None, ``meta``."""
    if not isinstance(rec, dict):
        rec = read_recording(rec)

    def vec(ent: str, comp: str, k: int = 3) -> np.ndarray:
        return np.array([np.asarray(v, dtype=float).reshape(-1)[:k] for v in rec[ent][comp]])

    tgt = rec["/world/target"]
    t = np.array([v.total_seconds() if hasattr(v, "total_seconds") else float(v) * 1e-9
                  for v in tgt["sim_time"]])
    tq = vec("/world/target", "Transform3D:quaternion", 4)
    rq = vec("/world/target/drone", "Transform3D:quaternion", 4)
    out: dict[str, Any] = {
        "t": t, "target_pos": vec("/world/target", "Transform3D:translation"),
        "target_quat": np.c_[tq[:, 3], tq[:, :3]],
        "rel": vec("/world/target/drone", "Transform3D:translation"),
        "rel_quat": np.c_[rq[:, 3], rq[:, :3]],
        "err": np.array(rec["/tracking_error/estimate"]["Scalars:scalars"], float).reshape(-1),
        "err_true": np.array(rec["/tracking_error/true"]["Scalars:scalars"], float).reshape(-1),
        "reference": np.asarray(rec["/world/target/reference"]["LineStrips3D:strips"][0][0],
                                dtype=float),
        "rings": None, "horizon": None, "meta": {},
    }
    out["drone_w"] = out["target_pos"] + quat_rotate(out["target_quat"], out["rel"])
    if "/world/target/reference_point" in rec:
        out["ref_n"] = vec("/world/target/reference_point", "Points3D:positions")
        out["ref_w"] = vec("/world/reference_point", "Points3D:positions")
    if "/world/target/rings" in rec:
        out["rings"] = [np.asarray(s, dtype=float)
                        for s in rec["/world/target/rings"]["LineStrips3D:strips"][0]]
    if "LineStrips3D:strips" in rec.get("/world/target/mpc_horizon", {}):
        out["horizon"] = np.array([np.asarray(s[0], dtype=float) for s in
                                   rec["/world/target/mpc_horizon"]["LineStrips3D:strips"]])
    if "/episode" in rec:
        meta = {k: v[0][0] if isinstance(v[0], list) else v[0]
                for k, v in rec["/episode"].items()}
        if isinstance(meta.get("target_kwargs"), str):
            meta["target_kwargs"] = json.loads(meta["target_kwargs"])
        out["meta"] = meta
    return out


# -- drawing helpers ----------------------------------------------------------------------------
def target_box(pos: np.ndarray | None = None, quat: np.ndarray | None = None,
               ) -> list[np.ndarray]:
    """Edges of the target body (and its pad) as polylines, in N or placed at a pose in W."""
    lx, ly, lz = geo.TARGET_SIZE
    px, py = geo.PAD_SIZE
    sq = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]], dtype=float) / 2
    top = np.c_[sq * [lx, ly], np.zeros(5)]
    bottom = np.c_[sq * [lx, ly], np.full(5, -lz)]
    edges = [top, bottom] + [np.array([top[i], bottom[i]]) for i in range(4)]
    pad = np.c_[sq * [px, py], np.full(5, 0.003)]
    polys = edges + [pad]
    if quat is not None:
        pos = np.zeros(3) if pos is None else pos
        polys = [pos + quat_rotate(np.broadcast_to(quat, (len(p), 4)), p) for p in polys]
    return polys


def _equal_3d(ax: Any, pts: np.ndarray, pad: float = 0.3, min_span: float = 1.0) -> None:
    lo, hi = pts.min(axis=0) - pad, pts.max(axis=0) + pad
    # no axis thinner than a third of the longest, so a flat flight keeps readable ticks
    min_span = max(min_span, float(np.max(hi - lo)) / 3)
    grow = np.maximum(min_span - (hi - lo), 0) / 2
    lo, hi = lo - grow, hi + grow
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(hi - lo)  # one metre is as long on every axis
    from matplotlib.ticker import MultipleLocator

    rough = float(np.max(hi - lo)) / 6  # the same tick step on every axis
    step = min((s for s in (0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 2.5, 5.0, 10.0) if s >= rough),
               default=20.0)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MultipleLocator(step))


VIEW_TITLES = {
    "hover": ("World frame W: the drone keeps station behind the moving target",
              "Target frame N: holding the fixed point (-r, 0, z) behind the target"),
    "landing": ("World frame W: the descent onto the moving target",
                "Target frame N: the fixed plan from (-r, 0, 2) m onto the pad"),
    "orbit": ("World frame W: the orbit composed with the target's own motion",
              "Target frame N: a circle around the target"),
    "rings": ("World frame W: the figure-8 carried along by the target",
              "Target frame N: the figure-8 through the four rings fixed to the target"),
}


def render_views(path: str | Path, png: str | Path, step: int | None = None) -> Path:
    """A picture of a recording's two views (world frame | target frame), drawn from the data
    read back from the .rrd file, at ``step`` (default: the last). Equal scale on every axis;
    the target body, its pad and the rings drawn at their poses; titles for the task."""
    return _save(views_figure(recording_arrays(path), step, name=Path(path).name), png, dpi=110)


def views_figure(a: dict[str, Any], step: int | None = None, name: str = "") -> Any:
    """The figure of :func:`render_views` from :func:`recording_arrays`."""
    plt = _plt()
    n = len(a["t"])
    k = n - 1 if step is None else int(np.clip(step, 0, n - 1))
    task = a["meta"].get("task", "")
    titles = VIEW_TITLES.get(task, ("World frame W", "Target frame N"))
    fig = plt.figure(figsize=(13, 6))
    ax_w = fig.add_subplot(1, 2, 1, projection="3d")
    ax_n = fig.add_subplot(1, 2, 2, projection="3d")
    sl = slice(0, k + 1)
    # world frame: the flight so far, the target at its pose at step k
    ax_w.plot(*a["target_pos"][sl].T, color=C_TARGET, lw=1.2, label="target (N origin)")
    ax_w.plot(*a["drone_w"][sl].T, color=C_DRONE, lw=1.2, label="drone")
    if "ref_w" in a:
        ax_w.plot(*a["ref_w"][sl].T, color=C_REF, lw=0.8, ls="--", label="reference, in W")
    for i, poly in enumerate(target_box(a["target_pos"][k], a["target_quat"][k])):
        ax_w.plot(*poly.T, color=C_PAD if i == 6 else C_TARGET, lw=1.0 if i < 6 else 1.6)
    rings_w = []
    if a["rings"] is not None:
        q = np.broadcast_to(a["target_quat"][k], (len(a["rings"][0]), 4))
        rings_w = [a["target_pos"][k] + quat_rotate(q, r) for r in a["rings"]]
        for j, r in enumerate(rings_w):
            ax_w.plot(*r.T, color=C_RING, lw=1.6, label="rings" if j == 0 else None)
    ax_w.scatter(*a["drone_w"][k], color=C_DRONE, s=25, depthshade=False)
    ax_w.plot(*np.c_[a["target_pos"][sl, :2], np.zeros(k + 1)].T, color=C_TARGET, lw=0.5,
              alpha=0.4, label="target's ground track")
    _equal_3d(ax_w, np.vstack([a["target_pos"][sl], a["drone_w"][sl], [[*a["target_pos"][k, :2], 0]],
                               *rings_w]))
    # target frame: the plan, the flown path, the body, pad and rings
    ax_n.plot(*a["reference"].T, color=C_REF, lw=1.0, ls="--", label="reference (plan) in N")
    ax_n.plot(*a["rel"][sl].T, color=C_DRONE, lw=1.2, label="drone, relative to the target")
    ax_n.scatter(*a["rel"][k], color=C_DRONE, s=25, depthshade=False)
    for i, poly in enumerate(target_box()):
        ax_n.plot(*poly.T, color=C_PAD if i == 6 else C_TARGET, lw=1.0 if i < 6 else 2.0,
                  label=("target body" if i == 0 else "landing pad" if i == 6 else None))
    pts_n = [a["reference"], a["rel"][sl], np.vstack(target_box())]
    if a["rings"] is not None:
        for j, r in enumerate(a["rings"]):
            ax_n.plot(*r.T, color=C_RING, lw=2.0, label="rings" if j == 0 else None)
        pts_n += a["rings"]
    if a["horizon"] is not None:
        ax_n.plot(*a["horizon"][k].T, color=C_HOR, lw=2.0, label="MPC horizon")
    _equal_3d(ax_n, np.vstack(pts_n), pad=0.15)
    for ax, title in ((ax_w, titles[0]), (ax_n, titles[1])):
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=7, loc="upper left")
    meta = a["meta"]
    desc = (f"{task or name}: target {meta.get('target', '?')} "
            f"{meta.get('target_kwargs', '')}, agent {meta.get('agent', '?')}; "
            f"t = {a['t'][k]:.2f} s (step {k} of {n - 1}), e_i = {a['err'][k]:.3f} m")
    fig.suptitle(desc, fontsize=9)
    fig.tight_layout()
    return fig


# -- docs pictures ------------------------------------------------------------------------------
def plot_landing_profile(rec: Any, png: str | Path) -> Path:
    """A landing from the side: height above the pad against time and against the horizontal
    distance to the pad's centre, the flown path beside the plan, and the relative vertical
    speed against the touchdown limit."""
    from coni_gym.tasks.landing import MAX_TOUCHDOWN_SPEED

    plt = _plt()
    a = recording_arrays(rec)
    t, rel, ref = a["t"], a["rel"], a["ref_n"]
    skid = geo.SKID_OFFSET
    h, h_ref = rel[:, 2] - skid, ref[:, 2] - skid
    d = np.hypot(rel[:, 0], rel[:, 1])
    plan = a["reference"]
    vz = np.gradient(rel[:, 2], t)
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), gridspec_kw={"width_ratios": [1.2, 1.2, 1]})
    ax = axes[0]
    ax.plot(t, h_ref, color=C_REF, ls="--", lw=1.2, label="plan")
    ax.plot(t, h, color=C_DRONE, lw=1.4, label="flown (true)")
    ax.axhline(0, color=C_PAD, lw=3, label="pad surface")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("skid height above the pad [m]")
    ax.set_title("height above the pad against time", fontsize=10)
    ax = axes[1]
    ax.plot(np.hypot(plan[:, 0], plan[:, 1]), plan[:, 2] - skid, color=C_REF, ls="--", lw=1.2,
            label="plan")
    ax.plot(d, h, color=C_DRONE, lw=1.4, label="flown (true)")
    ax.plot([0, geo.PAD_SIZE[0] / 2], [0, 0], color=C_PAD, lw=4, label="pad (half width)")
    ax.plot([0, geo.TARGET_SIZE[0] / 2, geo.TARGET_SIZE[0] / 2], [0, 0, -geo.TARGET_SIZE[2]],
            color=C_TARGET, lw=1.5, label="target body")
    ax.set_xlabel("horizontal distance to the pad centre [m]")
    ax.set_ylabel("skid height above the pad [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.invert_xaxis()  # the approach runs from right to left, onto the pad
    ax.set_title("side view in N (equal scale)", fontsize=10)
    ax = axes[2]
    ax.plot(t, np.gradient(h_ref, t), color=C_REF, ls="--", lw=1.2, label="plan")
    ax.plot(t, vz, color=C_DRONE, lw=1.2, label="flown (true)")
    ax.hlines(-MAX_TOUCHDOWN_SPEED, max(t[0], t[-1] - 1.5), t[-1], color="k", ls=":", lw=1.2,
              label=f"touchdown limit (-{MAX_TOUCHDOWN_SPEED} m/s, at contact)")
    ax.plot(t[-1], vz[-1], "o", color=C_DRONE, ms=5, label="touchdown")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("relative vertical speed [m/s]")
    ax.set_title("descent rate", fontsize=10)
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    meta = a["meta"]
    fig.suptitle(f"Landing on a moving target (target {meta.get('target', '?')} "
                 f"{meta.get('target_kwargs', '')}, agent {meta.get('agent', '?')}): touchdown "
                 f"at t = {t[-1]:.2f} s, {abs(vz[-1]):.2f} m/s, "
                 f"{d[-1] * 100:.1f} cm from the centre; mean e_i {a['err'].mean():.3f} m",
                 fontsize=10)
    fig.tight_layout()
    return _save(fig, png)


def plot_ring_course(rec: Any, png: str | Path) -> Path:
    """The ring course in N: a perspective view and a top view of the flown path through the
    four rings, with the plan and where each ring was crossed."""
    plt = _plt()
    a = recording_arrays(rec)
    rel, plan, rings = a["rel"], a["reference"], a["rings"] or []
    fig = plt.figure(figsize=(13, 5.5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2)
    ax3.plot(*plan.T, color=C_REF, ls="--", lw=1.0, label="plan")
    ax3.plot(*rel.T, color=C_DRONE, lw=1.4, label="flown (true)")
    for i, poly in enumerate(target_box()):
        ax3.plot(*poly.T, color=C_PAD if i == 6 else C_TARGET, lw=1.0,
                 label="target body and pad" if i == 0 else None)
    from coni_gym.tasks.rings import RING_NAMES as names
    for j, r in enumerate(rings):
        ax3.plot(*r.T, color=C_RING, lw=2.2, label="rings (0.40 m inner diameter)" if j == 0 else None)
        c = r[:-1].mean(axis=0)
        ax3.text(*(c + [0, 0, 0.3]), f"{j + 1}: {names[j]}", fontsize=7, ha="center")
    _equal_3d(ax3, np.vstack([plan, rel, *rings, np.vstack(target_box())]), pad=0.1)
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("z [m]")
    ax3.set_title("perspective, target frame N", fontsize=10)
    ax3.legend(fontsize=7, loc="upper left")
    ax2.plot(plan[:, 0], plan[:, 1], color=C_REF, ls="--", lw=1.0, label="plan")
    ax2.plot(rel[:, 0], rel[:, 1], color=C_DRONE, lw=1.4, label="flown (true)")
    for i, poly in enumerate(target_box()[:1] + target_box()[6:]):
        ax2.plot(poly[:, 0], poly[:, 1], color=C_PAD if i else C_TARGET, lw=1.2)
    for j, r in enumerate(rings):
        ax2.plot(r[:, 0], r[:, 1], color=C_RING, lw=3)
        c = r[:-1].mean(axis=0)
        # where the path crosses the ring's plane near the ring: the closest approach
        k = int(np.argmin(np.linalg.norm(rel - c, axis=1)))
        miss = np.linalg.norm(rel[k] - c)
        ax2.plot(*rel[k, :2], "o", color=C_DRONE, ms=4)
        ax2.annotate(f"{j + 1}: {names[j]}\n{miss * 100:.0f} cm from centre", c[:2],
                     textcoords="offset points", xytext=(0, 12 if c[1] >= 0 else -26),
                     ha="center", fontsize=7)
    ax2.set_aspect("equal", adjustable="datalim")
    ax2.set_xlabel("x [m] (target's forward axis)")
    ax2.set_ylabel("y [m]")
    ax2.grid(alpha=0.3)
    ax2.set_title("top view in N (rings seen edge-on; dots: closest approach)", fontsize=10)
    ax2.legend(fontsize=7, loc="upper right")
    meta = a["meta"]
    fig.suptitle(f"Ring course (target {meta.get('target', '?')} {meta.get('target_kwargs', '')}, "
                 f"agent {meta.get('agent', '?')}): {a['t'][-1]:.1f} s, mean e_i "
                 f"{a['err'].mean():.3f} m", fontsize=10)
    fig.tight_layout()
    return _save(fig, png)


def plot_learning_curve(curve: list[dict[str, Any]], png: str | Path, title: str) -> Path:
    """A training run's learning curve (``curve.json`` of ``coni-gym train``): the mean true
    tracking error (with the failure threshold) over the success rate on the evaluation set,
    against training wall time; two panels, so no legend sits on a line."""
    from matplotlib.ticker import FormatStrFormatter, FuncFormatter

    plt = _plt()
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(7.5, 5.2), sharex=True,
                                  gridspec_kw={"height_ratios": [2, 1]})
    wall = [c["wall_s"] / 60 for c in curve]
    ax.plot(wall, [c["mean_tracking_error_true"] for c in curve], "o-", color="C0",
            label="mean true tracking error (eval set)")
    ax.axhline(FAILURE_THRESHOLD, color="k", ls=":", lw=1,
               label=f"failure threshold on the episode mean ({FAILURE_THRESHOLD:.2f} m)")
    ax.set_ylabel("mean true tracking error [m]")
    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(FormatStrFormatter("%g"))
    lo, hi = ax.get_ylim()
    # label 0.2, 0.5, 2, 5, ...; within less than a decade, every minor tick (else one label)
    digits = range(2, 10) if hi < 10 * lo else (2, 5)
    ax.yaxis.set_minor_formatter(FuncFormatter(
        lambda v, _: f"{v:g}" if v > 0 and round(v / 10 ** np.floor(np.log10(v))) in digits
        else ""))
    ax.tick_params(axis="y", which="minor", labelsize=7)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper right")  # the error falls from the top left
    ax2.plot(wall, [c["success_rate"] for c in curve], "s--", color="C1")
    ax2.set_ylim(-0.05, 1.05)
    ax2.set_ylabel("success rate\n(eval set)")
    ax2.set_xlabel("training wall time [min]")
    ax2.grid(alpha=0.3)
    ax.set_title(title)
    fig.tight_layout()
    return _save(fig, png, dpi=110)
