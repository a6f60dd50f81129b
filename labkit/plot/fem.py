"""Figures of the finite-element model on a pre-cracked disk (:mod:`labkit.models.fem`, Fig. 6a)."""

from __future__ import annotations

import numpy as np

__all__ = ["field_figure"]


def field_figure(disk, u, psi, *, eps_dry: float, title: str = "", scale: float | None = None):
    """Fig. 6a style: the deformed disk (displacements magnified) coloured by the hoop stress over E.

    Two panels: the water content on the undeformed mesh, and the deformed mesh
    coloured by ``sigma_tt / E`` on a colour scale symmetric about 0 (red tension).

    Parameters
    ----------
    disk : labkit.models.fem.PrecrackedDisk
        The assembled disk.
    u : (disk.basis.N,) ndarray
        Displacement dofs from ``disk.solve(psi, eps_dry=eps_dry)``.
    psi : callable
        The water content ``psi(r, theta)`` (nondimensional) that ``u`` was solved for.
    eps_dry : float
        The dry shrinkage strain (``eqn:edry``) used by the solve.
    title : str
        Figure title.
    scale : float, optional
        Magnification of the displacements; by default the largest displacement
        is drawn as 0.08 of the packing radius.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (two panels and their colour bars).

    Raises
    ------
    RuntimeError
        From ``disk.stress`` if its quadrature rules differ.

    References
    ----------
    Cho et al., Soft Matter 15, 4689 (2019), ``sec:control`` (Fig. 6a), ``eqn:stress``.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> from labkit.models.fem import PrecrackedDisk, Slit
    >>> from labkit.models.profiles import periphery
    >>> disk = PrecrackedDisk((Slit(0.0, 0.4),), n=6)
    >>> def psi(r, th):
    ...     return periphery(3.0)(r, th, 0.05)
    >>> fig = field_figure(disk, disk.solve(psi, eps_dry=-0.1), psi, eps_dry=-0.1)
    >>> lo, hi = fig.axes[1].collections[0].get_clim()
    >>> len(fig.axes), bool(lo == -hi and hi > 0)
    (4, True)
    >>> plt.close(fig)
    """
    import matplotlib.pyplot as plt
    from matplotlib.tri import Triangulation

    st = disk.stress(u, psi, eps_dry=eps_dry)
    un = disk.nodal(u)
    p = disk.mesh.p
    mag = float(np.abs(un).max()) or 1.0
    k = (0.08 / mag) if scale is None else scale
    t = disk.mesh.t[:3]
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 4.2), constrained_layout=True)
    r = np.hypot(*p)
    tri0 = Triangulation(p[0], p[1], t.T)
    pc = axes[0].tripcolor(tri0, psi(r, np.arctan2(p[1], p[0])), shading="gouraud", cmap="Blues", vmin=0, vmax=1)
    fig.colorbar(pc, ax=axes[0], label="water content psi")
    axes[0].set_title("water content", fontsize=9)
    tri = Triangulation(p[0] + k * un[0], p[1] + k * un[1], t.T)
    v = float(np.abs(st["sigma_tt"]).max()) or 1.0
    pc = axes[1].tripcolor(tri, st["sigma_tt"], shading="gouraud", cmap="RdBu_r", vmin=-v, vmax=v)
    fig.colorbar(pc, ax=axes[1], label=r"hoop stress $\sigma_{\theta\theta}/\mathcal{E}$ (tension > 0)")
    axes[1].set_title(f"deformed (displacement x {k:.3g}), hoop stress", fontsize=9)
    for ax in axes:
        ax.set_aspect("equal")
        ax.axis("off")
    fig.suptitle(title, fontsize=10)
    return fig
