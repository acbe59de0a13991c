"""``rgb_array`` frames: the flight in W (top view) beside the same flight in N (top view)."""

from __future__ import annotations

import numpy as np


def render_frame(history: np.ndarray, task: object, size: tuple[int, int] = (640, 320),
                 ) -> np.ndarray:
    """An RGB image ``(H, W, 3)`` of the episode so far. ``history`` rows: drone pos W (3),
    target pos W (3), relative pos N (3), reference pos N (3)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    dpi = 80
    fig, (ax_w, ax_n) = plt.subplots(1, 2, figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi)
    if len(history):
        ax_w.plot(history[:, 3], history[:, 4], "C0-", lw=1, label="target")
        ax_w.plot(history[:, 0], history[:, 1], "C1-", lw=1, label="drone")
        ax_n.plot(history[:, 9], history[:, 10], "k--", lw=1, label="reference")
        ax_n.plot(history[:, 6], history[:, 7], "C1-", lw=1, label="drone")
    ax_n.add_patch(__import__("matplotlib.patches").patches.Rectangle(
        (-0.3, -0.2), 0.6, 0.4, color="C0", alpha=0.5))
    for ax, title in ((ax_w, "world frame W"), (ax_n, "target frame N")):
        ax.set_title(title, fontsize=9)
        ax.set_aspect("equal", adjustable="datalim")
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.canvas.draw()
    img = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    plt.close(fig)
    return img
