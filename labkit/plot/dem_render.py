"""Pictures of DEM runs: frame montages and movies, beads coloured by V_hat (as in Fig. 4)."""

from __future__ import annotations

import numpy as np

__all__ = ["draw_frame", "montage", "movie"]


def draw_frame(ax, frame, *, S, vmin=None, cmap="viridis_r"):
    """Draw one saved DEM frame on ``ax``: beads as disks coloured by ``V_hat``."""
    from matplotlib.collections import EllipseCollection

    v_dry = S**-3.0
    V = v_dry + frame["psi"] * (1 - v_dry)
    d = 2 * frame["radii"]
    coll = EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=frame["positions"],
                             offset_transform=ax.transData, array=V, cmap=cmap, edgecolors="k", linewidths=0.2)
    coll.set_clim(v_dry if vmin is None else vmin, 1.0)
    ax.add_collection(coll)
    ext = np.abs(frame["positions"]).max() + 1.5
    ax.set_xlim(-ext, ext)
    ax.set_ylim(-ext, ext)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"tau = {frame['tau']:.3g}, broken {int(np.sum(frame['intact'] == 0))}", fontsize=8)
    return coll


def montage(frames, *, S, n=8, title=""):
    """A grid of ``n`` frames spread over the run, with a V_hat colour bar."""
    import matplotlib.pyplot as plt

    idx = np.unique(np.linspace(0, len(frames) - 1, min(n, len(frames))).round().astype(int))
    cols = min(4, len(idx))
    rows = int(np.ceil(len(idx) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(2.6 * cols, 2.6 * rows + 0.6), squeeze=False,
                             constrained_layout=True)
    coll = None
    for ax, k in zip(axes.flat, idx, strict=False):
        coll = draw_frame(ax, frames[k], S=S)
    for ax in axes.flat[len(idx):]:
        ax.axis("off")
    if coll is not None:
        fig.colorbar(coll, ax=axes, shrink=0.8, label=r"$\hat V$ (bead volume / wet volume)")
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def movie(frames, path, *, S, fps=10, title=""):
    """Write an animated GIF of the frames (Pillow, through matplotlib)."""
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    from labkit._atomic import atomic_path

    fig, ax = plt.subplots(figsize=(4.2, 4.2), constrained_layout=True)

    def show(k):
        ax.clear()
        draw_frame(ax, frames[k], S=S)
        if title:
            ax.set_title(f"{title}\n{ax.get_title()}", fontsize=8)

    anim = FuncAnimation(fig, show, frames=len(frames))
    with atomic_path(path) as tmp:
        anim.save(tmp, writer=PillowWriter(fps=fps))
    plt.close(fig)
