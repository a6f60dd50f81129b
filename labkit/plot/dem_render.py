"""Pictures of DEM runs: frame montages and movies, beads coloured by V_hat (as in Fig. 4).

A frame is a dict as a DEM run (:mod:`labkit.models.dem`) saves it in its ``frames``:
``positions`` ``(N, 2)`` and ``radii`` ``(N,)`` in wet bead radii, ``psi``
``(N,)`` the beads' water contents, ``tau`` the Fourier number and ``intact``
``(n_bonds,)`` (0 for a broken bond). A bead's volume over its wet volume is
``V_hat = S^-3 + psi (1 - S^-3)`` (``sec:shrinkage``, ``sec:scaling``).

References
----------
Cho et al., Soft Matter 15, 4689 (2019), ``sec:DEM`` (Fig. 3-4), ``sec:shrinkage``.

Examples
--------
>>> import matplotlib.pyplot as plt
>>> frame = {"positions": np.array([[0.0, 0.0], [2.0, 0.0]]), "radii": np.array([1.0, 0.8]),
...          "psi": np.array([1.0, 0.0]), "tau": 0.1, "intact": np.array([1])}
>>> fig = montage([frame, frame], S=1.4)
>>> len(fig.axes)  # two frames and the colour bar
3
>>> plt.close(fig)
"""

from __future__ import annotations

import numpy as np

__all__ = ["draw_frame", "montage", "movie"]


def draw_frame(ax, frame, *, S, vmin=None, cmap="viridis_r"):
    """Draw one saved DEM frame on ``ax``: beads as disks coloured by ``V_hat``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    frame : dict
        A saved frame (see the module docstring): ``positions`` ``(N, 2)``,
        ``radii`` ``(N,)`` (wet bead radii), ``psi`` ``(N,)``, ``tau`` (float)
        and ``intact`` ``(n_bonds,)``.
    S : float
        Shrink ratio ``R_wet / R_dry`` (> 1): sets the dry volume ``S^-3``.
    vmin : float, optional
        Bottom of the colour scale; the dry volume ``S^-3`` by default (the top is 1).
    cmap : str
        Colour map.

    Returns
    -------
    matplotlib.collections.EllipseCollection
        The beads (for a colour bar).

    Raises
    ------
    KeyError
        If ``frame`` lacks one of the keys listed above.

    References
    ----------
    Cho et al. (2019), ``sec:shrinkage`` (``V_hat`` from 1 wet to ``S^-3`` dry).

    Examples
    --------
    A wet and a dry bead take the two ends of the colour scale:

    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots()
    >>> frame = {"positions": np.array([[0.0, 0.0], [2.0, 0.0]]), "radii": np.array([1.0, 0.5]),
    ...          "psi": np.array([1.0, 0.0]), "tau": 0.1, "intact": np.array([0])}
    >>> coll = draw_frame(ax, frame, S=2.0)
    >>> coll.get_array().tolist(), coll.get_clim()
    ([1.0, 0.125], (0.125, 1.0))
    >>> ax.get_title()
    'tau = 0.1, broken 1'
    >>> plt.close(fig)
    """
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
    """A grid of ``n`` frames spread over the run, with a V_hat colour bar.

    Parameters
    ----------
    frames : sequence of dict
        Saved frames (see the module docstring), in time order.
    S : float
        Shrink ratio ``R_wet / R_dry`` (> 1).
    n : int
        Largest number of panels (evenly spaced frames, the first and the last included).
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Up to four panels a row, and a colour bar of ``V_hat``.

    Raises
    ------
    KeyError
        If a frame lacks one of the keys of :func:`draw_frame`.

    References
    ----------
    Cho et al. (2019), ``sec:DEM`` (Fig. 3).

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> frame = {"positions": np.zeros((1, 2)), "radii": np.ones(1), "psi": np.ones(1), "tau": 0.0,
    ...          "intact": np.zeros(0)}
    >>> fig = montage([frame] * 10, S=1.4, n=6)
    >>> sum(ax.has_data() for ax in fig.axes[:-1])  # six frames drawn, on a 4 x 2 grid
    6
    >>> plt.close(fig)
    """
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
    """Write an animated GIF of the frames (Pillow, through matplotlib).

    The file is written atomically (a temporary file, then renamed).

    Parameters
    ----------
    frames : sequence of dict
        Saved frames (see the module docstring), one GIF frame each.
    path : str or pathlib.Path
        The GIF to write.
    S : float
        Shrink ratio ``R_wet / R_dry`` (> 1).
    fps : int
        Frames per second.
    title : str
        Text above each frame's own title.

    Returns
    -------
    None

    Raises
    ------
    KeyError
        If a frame lacks one of the keys of :func:`draw_frame`.
    OSError
        If ``path`` cannot be written (nothing is left behind).

    References
    ----------
    Cho et al. (2019), ``sec:DEM``.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from PIL import Image
    >>> frames = [{"positions": np.zeros((1, 2)), "radii": np.ones(1), "psi": np.full(1, p), "tau": p,
    ...            "intact": np.zeros(0)} for p in (1.0, 0.5, 0.0)]
    >>> with tempfile.TemporaryDirectory() as d:
    ...     movie(frames, Path(d) / "run.gif", S=1.4)
    ...     Image.open(Path(d) / "run.gif").n_frames
    3
    """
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
