"""The paper's Figs. 4-7 from a sweep's results: 2-D error maps of three slices (failures above
0.30 m in dark red) and 3-D scatters with the points near a few error levels."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

FAIL = 0.30
#: slices of the paper's Figs. 4 (fixed point) and 5 (fixed plan): (x, y, fixed, value) pairs
SLICES = {
    "hover": [("r", "v", "omega", 0.31), ("r", "v", "omega", 0.71),
              ("omega", "r", "v", 0.3), ("omega", "r", "v", 0.7),
              ("omega", "v", "r", 0.3), ("omega", "v", "r", 0.7)],
    "landing": [("r", "v", "omega", 0.31), ("r", "v", "omega", 0.71),
                ("omega", "r", "v", 0.3), ("omega", "r", "v", 0.7),
                ("omega", "v", "r", 3.3), ("omega", "v", "r", 3.7)],
}
LEVELS = {"hover": (0.01, 0.05, 0.10), "landing": (0.25, 0.20)}
UNITS = {"r": "r [m]", "v": "v [m/s]", "omega": "ω [rad/s]"}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _nearest(values: np.ndarray, want: float) -> float:
    u = np.unique(values)
    return float(u[np.argmin(np.abs(u - want))])


def plot_sweep(results: str | Path, out: str | Path | None = None,
               metric: str = "mean_tracking_error") -> dict[str, Any]:
    """Write the 2-D maps and the 3-D scatter of a sweep directory; returns the file names."""

    from coni_gym.experiments.sweep import read_results

    df = read_results(results)
    df = df[df["error"].isna()].copy()
    if df.empty:
        raise ValueError(f"{results}: no successful episodes to plot")
    task = str(df["task"].iloc[0])
    agent = str(df["agent"].iloc[0])
    fig_no = (4, 6) if task == "hover" else (5, 7)
    out = Path(out) if out else Path(results) / "figures"
    out.mkdir(parents=True, exist_ok=True)
    # a failed episode counts as failed whatever its error
    df["err"] = np.where(df["failed"].astype(bool), np.inf, df[metric].astype(float))
    mean = df.groupby(["r", "v", "omega"], as_index=False)["err"].mean()
    plt = _plt()
    cmap = plt.get_cmap("viridis").with_extremes(over="#5a0000")  # failures: dark red
    fig, axes = plt.subplots(3, 2, figsize=(10, 12))
    mappable = None
    for ax, (xk, yk, fk, want) in zip(axes.ravel(), SLICES.get(task, SLICES["hover"]),
                                      strict=True):
        if mean[fk].nunique() < 1 or mean[xk].nunique() < 2 or mean[yk].nunique() < 2:
            ax.set_axis_off()
            ax.set_title(f"{UNITS[xk]} – {UNITS[yk]}: not enough grid points")
            continue
        val = _nearest(mean[fk].to_numpy(), want)
        sl = mean[np.isclose(mean[fk], val)]
        xs, ys = np.unique(sl[xk]), np.unique(sl[yk])
        z = np.full((ys.size, xs.size), np.nan)
        for _, row in sl.iterrows():
            z[np.searchsorted(ys, row[yk]), np.searchsorted(xs, row[xk])] = row["err"]
        z = np.where(np.isinf(z), FAIL * 10, z)
        mappable = ax.pcolormesh(xs, ys, z, cmap=cmap, vmin=0.0, vmax=FAIL, shading="nearest")
        ax.set_xlabel(UNITS[xk])
        ax.set_ylabel(UNITS[yk])
        ax.set_title(f"{fk} = {val:g}" + (f" (nearest to {want:g})" if abs(val - want) > 1e-9
                                          else ""), fontsize=9)
    if mappable is not None:
        fig.colorbar(mappable, ax=axes, extend="max", shrink=0.6,
                     label=f"{metric.replace('_', ' ')} [m] (dark red: > 0.30 m, failure)")
    fig.suptitle(f"Fig. {fig_no[0]}: {agent} on {task}, mean tracking error", fontsize=11)
    f_maps = out / f"fig{fig_no[0]}_{task}_{agent}_maps.png"
    fig.savefig(f_maps, dpi=100)
    plt.close(fig)

    fig = plt.figure(figsize=(12, 5.5))
    ax1 = fig.add_subplot(1, 2, 1, projection="3d")
    ax2 = fig.add_subplot(1, 2, 2, projection="3d")
    ok = mean[mean["err"] <= FAIL]
    sc = ax1.scatter(ok["r"], ok["v"], ok["omega"], c=ok["err"], cmap="viridis", vmin=0,
                     vmax=FAIL, s=12)
    fig.colorbar(sc, ax=ax1, shrink=0.6, label="error [m]")
    ax1.set_title("configurations with error ≤ 0.30 m", fontsize=9)
    colors = ("tab:blue", "tab:green", "tab:red")
    counts = {}
    for lvl, c in zip(LEVELS.get(task, LEVELS["hover"]), colors, strict=False):
        near = mean[np.abs(mean["err"] - lvl) <= 0.15 * lvl + 0.005]
        counts[lvl] = int(len(near))
        ax2.scatter(near["r"], near["v"], near["omega"], color=c, s=14,
                    label=f"≈ {lvl:.2f} m ({len(near)} points)")
    ax2.legend(fontsize=8, loc="upper left")
    ax2.set_title("error levels (points within ±15 % of each)", fontsize=9)
    for ax in (ax1, ax2):
        ax.set_xlabel(UNITS["r"])
        ax.set_ylabel(UNITS["v"])
        ax.set_zlabel(UNITS["omega"])
    fig.suptitle(f"Fig. {fig_no[1]}: {agent} on {task}", fontsize=11)
    f_3d = out / f"fig{fig_no[1]}_{task}_{agent}_3d.png"
    fig.tight_layout()
    fig.savefig(f_3d, dpi=100)
    plt.close(fig)
    return {"figures": [str(f_maps), str(f_3d)], "task": task, "agent": agent,
            "configs": int(len(mean)), "failures": int(np.isinf(mean["err"]).sum()
                                                       + (mean["err"] > FAIL).sum()
                                                       - np.isinf(mean["err"]).sum()),
            "level_counts": {str(k): v for k, v in counts.items()}}
