"""Matplotlib figures: tracking error over time (paper Figs. 9-10) and both views from a .rrd."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_tracking(history: dict[str, np.ndarray], path: str | Path, title: str = "") -> Path:
    """Error over time with the target's motion phase shaded (at rest / moving straight /
    turning), like the paper's Figs. 9 and 10. ``history`` keys: ``t``, ``err``, ``err_true``,
    ``target_speed``, ``target_yaw_rate``, ``rel``, ``ref``."""
    plt = _plt()
    t = history["t"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 7), sharex=True,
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
                ax.axvspan(t[start], t[min(k, len(t) - 1)], color=c, alpha=0.12, lw=0,
                           label=lab if ax is axes[0] else None)
                start = k
    axes[0].plot(t, history["err"], lw=0.8, label="e_i (estimate, paper)")
    axes[0].plot(t, history["err_true"], lw=1.2, label="e_i (true)")
    axes[0].axhline(0.30, color="k", ls=":", lw=0.8, label="failure threshold 0.30 m")
    axes[0].set_ylabel("tracking error [m]")
    handles, labels = axes[0].get_legend_handles_labels()
    uniq = dict(zip(labels, handles, strict=True))
    axes[0].legend(uniq.values(), uniq.keys(), fontsize=7, loc="upper right", ncol=2)
    for i, (name, c) in enumerate(zip("xyz", ("C0", "C1", "C2"), strict=True)):
        axes[1].plot(t, history["rel"][:, i], color=c, lw=1.0, label=f"p_{name}")
        axes[1].plot(t, history["ref"][:, i], color=c, lw=0.8, ls="--")
    axes[1].set_ylabel("relative position [m]\n(dashed: reference)")
    axes[1].legend(fontsize=7, loc="upper right", ncol=3)
    axes[2].plot(t, speed, label="speed v [m/s]")
    axes[2].plot(t, yr, label="yaw rate ω [rad/s]")
    axes[2].set_ylabel("target")
    axes[2].set_xlabel("time [s]")
    axes[2].legend(fontsize=7, loc="upper right", ncol=2)
    if title:
        axes[0].set_title(title, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def read_recording(path: str | Path) -> dict[str, Any]:
    """The logged columns of a coni-gym recording, read back with rerun's own reader:
    ``{entity_path: {component: array (steps, ...)}}`` plus the static data."""
    from rerun.chunk import RrdReader

    out: dict[str, dict[str, Any]] = {}
    for chunk in RrdReader(str(path)).stream().to_chunks():
        rb = chunk.to_record_batch()
        ent = out.setdefault(chunk.entity_path, {})
        for name in rb.schema.names:
            if name.startswith("rerun.controls"):
                continue
            col = rb.column(name).to_pylist()
            ent.setdefault(name, []).extend(col)
    for ent in out.values():
        if "step" in ent:
            order = np.argsort(np.asarray(ent["step"]), kind="stable")
            for k, v in list(ent.items()):
                ent[k] = [v[i] for i in order]
    return out


def render_views(path: str | Path, png: str | Path, step: int | None = None) -> Path:
    """A picture of a recording's two views (world frame | target frame), drawn from the data
    read back from the .rrd file, at ``step`` (default: the last)."""
    plt = _plt()
    rec = read_recording(path)

    def arr(ent: str, comp: str) -> np.ndarray:
        vals = rec[ent][comp]
        return np.array([np.asarray(v, dtype=float).reshape(-1)[:3] for v in vals])

    tgt = arr("/world/target", "Transform3D:translation")
    rel = arr("/world/target/drone", "Transform3D:translation")
    drone_w = arr("/world/drone_trail", "Points3D:positions")
    ref_w = arr("/world/reference_w", "Points3D:positions")
    k = len(rel) - 1 if step is None else min(step, len(rel) - 1)
    ref_n = np.asarray(rec["/world/target/reference"]["LineStrips3D:strips"][0][0], dtype=float)
    fig = plt.figure(figsize=(12, 5.5))
    ax_w = fig.add_subplot(1, 2, 1, projection="3d")
    ax_n = fig.add_subplot(1, 2, 2, projection="3d")
    ax_w.plot(*tgt[: k + 1].T, color="tab:blue", lw=1.2, label="target")
    ax_w.plot(*drone_w[: k + 1].T, color="tab:red", lw=1.2, label="drone")
    ax_w.plot(*ref_w[: k + 1].T, color="gray", lw=0.8, ls="--", label="reference in W")
    ax_w.set_title("World frame W: the same flight looks chaotic")
    ax_n.plot(*ref_n.T, color="gray", lw=1.0, ls="--", label="reference in N")
    ax_n.plot(*rel[: k + 1].T, color="tab:red", lw=1.2, label="drone (relative)")
    if "/world/target/rings" in rec:
        for strip in rec["/world/target/rings"]["LineStrips3D:strips"][0]:
            ax_n.plot(*np.asarray(strip, dtype=float).T, color="orange", lw=2.0)
    if "/world/target/mpc_horizon" in rec:
        hor = np.asarray(rec["/world/target/mpc_horizon"]["LineStrips3D:strips"][k][0], float)
        ax_n.plot(*hor.T, color="tab:green", lw=2.0, label="MPC horizon")
    # the target body in N
    lx, ly, lz = 0.6, 0.4, 0.3
    for z in (0.0, -lz):
        xs = np.array([-lx, lx, lx, -lx, -lx]) / 2
        ys = np.array([-ly, -ly, ly, ly, -ly]) / 2
        ax_n.plot(xs, ys, np.full(5, z), color="tab:blue")
    ax_n.set_title("Target frame N: a clean, fixed reference")
    for ax in (ax_w, ax_n):
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.legend(fontsize=7, loc="upper left")
        lo = np.min(np.vstack([ax.get_xlim3d(), ax.get_ylim3d()]))
        hi = np.max(np.vstack([ax.get_xlim3d(), ax.get_ylim3d()]))
        ax.set_xlim3d(lo, hi)
        ax.set_ylim3d(lo, hi)
    fig.suptitle(f"{Path(path).name}, step {k}", fontsize=9)
    fig.tight_layout()
    png = Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png
