"""State diagrams of the cracking criteria (Fig. 4 and Fig. 5a of the paper).

Colours follow the paper: NC blue, RC green, IC red. The regions are those of
:func:`labkit.models.criteria.regime_codes` (READINGS 6).

References
----------
Cho et al., Soft Matter 15, 4689 (2019), ``sec:criteria`` (``eqn:BiRC``,
``eqn:SIC``, ``eqn:BiIC``, ``eqn:Smin``; Fig. 4, Fig. 5a).

Examples
--------
>>> import matplotlib.pyplot as plt
>>> fig = state_diagram(0.35, 0.0, point={"S": 1.3, "Bi": 30.0})
>>> fig.axes[0].get_yscale()
'log'
>>> plt.close(fig)
"""

from __future__ import annotations

import numpy as np

from labkit._equations import eq
from labkit.models import criteria

__all__ = ["REGIME_COLORS", "state_diagram", "state_diagram_3d", "dem_state_diagrams", "save_figure"]

#: Colours of the regimes, as in the paper's figures: NC blue, RC green, IC red.
REGIME_COLORS = {"NC": "#3b6fb6", "RC": "#3a9a4a", "IC": "#c8453a"}


def state_diagram(
    delta_wet: float,
    f: float,
    *,
    S_range: tuple[float, float] = (1.0, 2.0),
    Bi_range: tuple[float, float] = (1e-2, 1e3),
    point: dict | None = None,
    n: int = 300,
    ax=None,
):
    """Bi (log) against S at fixed ``delta_wet`` and ``f``, regions and borders (Fig. 4).

    Parameters
    ----------
    delta_wet : float
        Wet precompression over the wet bead radius (nondimensional), in (0, 2).
    f : float
        Packing friction parameter ``sqrt(M) F_fr_hat / H`` (``eqn:f``), >= 0.
    S_range, Bi_range : (float, float)
        Axis ranges of the shrink ratio (``S > 1``) and of the paper's Biot
        number (``Bi > 0``, a log axis).
    point : dict, optional
        ``{"S": ..., "Bi": ..., "label": ...}``, marked with a star.
    n : int
        Grid resolution of the shaded regions (``n x n``).
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure by default.

    Returns
    -------
    fig : matplotlib.figure.Figure
        The figure (``ax.figure`` when ``ax`` is given).

    Raises
    ------
    ParameterError
        If ``delta_wet`` lies outside (0, 2) or ``f`` is negative (the criteria's checks).

    References
    ----------
    Cho et al. (2019), ``eqn:BiRC``, ``eqn:BiIC``, ``eqn:SIC``, ``eqn:Smin``
    (``sec:criteria``, Fig. 4); READINGS 6.

    Examples
    --------
    Without friction there is no IC region, and the NC-RC border crosses
    ``S = 1.3`` at ``Bi_RC = 18.7`` (READINGS 1):

    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots()
    >>> state_diagram(0.35, 0.0, ax=ax) is fig
    True
    >>> line = ax.get_lines()[0]
    >>> S, Bi = line.get_data()
    >>> round(float(np.interp(1.3, S, Bi)), 1)
    18.7
    >>> plt.close(fig)
    """
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    if ax is None:
        fig, ax = plt.subplots(figsize=(5.2, 4.2), constrained_layout=True)
    else:
        fig = ax.figure
    s_lo = max(S_range[0], 1.0 + 1e-6)
    S = np.linspace(s_lo, S_range[1], n)
    Bi = np.geomspace(Bi_range[0], Bi_range[1], n)
    SS, BB = np.meshgrid(S, Bi)
    code, _ = criteria.regime_codes(SS, BB, delta_wet, f)
    cmap = ListedColormap([REGIME_COLORS[r] for r in criteria.REGIMES])
    ax.pcolormesh(SS, BB, code, cmap=cmap, vmin=-0.5, vmax=2.5, alpha=0.35, shading="auto", rasterized=True)
    brc = np.asarray(criteria.bi_rc(S, delta_wet))
    bic = np.asarray(criteria.bi_ic(S, delta_wet, f))
    snc = float(criteria.s_nc(delta_wet))
    sic = float(criteria.s_ic(delta_wet, f))
    inside = (S > snc) & (S < sic)
    ax.plot(S[inside], np.where(np.isfinite(brc), brc, np.nan)[inside], color=REGIME_COLORS["RC"], lw=2,
            label=r"$\mathrm{Bi}_\mathrm{RC}$ " + f"({eq('eqn:BiRC')})")  # eqn:BiRC
    ax.plot(S[inside], np.where(np.isfinite(bic), bic, np.nan)[inside], color=REGIME_COLORS["IC"], lw=2,
            label=r"$\mathrm{Bi}_\mathrm{IC}$ " + f"({eq('eqn:BiIC')})")  # eqn:BiIC
    if S_range[0] < sic < S_range[1]:
        ax.axvline(sic, color=REGIME_COLORS["IC"], lw=2, ls="-", label=r"$S_\mathrm{IC}$ " + f"({eq('eqn:SIC')})")
    if S_range[0] < snc < S_range[1]:
        ax.axvline(snc, color=REGIME_COLORS["NC"], lw=2, ls="--", label=r"$S_\mathrm{NC}$ " + f"({eq('eqn:Smin')})")
    if point is not None:
        ax.plot(point["S"], point["Bi"], marker="*", ms=16, mfc="gold", mec="k", ls="none",
                label=point.get("label", "this packing"))
    ax.set_yscale("log")
    ax.set_xlim(S_range)
    ax.set_ylim(Bi_range)
    ax.set_xlabel("shrink ratio $S$")
    ax.set_ylabel("Biot number Bi")
    ax.set_title(rf"$\hat\delta_\mathrm{{wet}}$ = {delta_wet:g}, $f$ = {f:.3g}")
    handles, labels = ax.get_legend_handles_labels()
    handles += [Patch(color=REGIME_COLORS[r], alpha=0.35) for r in criteria.REGIMES]
    labels += list(criteria.REGIMES)
    ax.legend(handles, labels, fontsize=7, loc="lower right", framealpha=0.9)
    return fig


def dem_state_diagrams(df, *, max_panels: int = 6):
    """Fig. 4-style panels of DEM regimes over the criteria, one per ``(delta_wet, f)`` of a sweep.

    Each run is a disk in its DEM regime's colour; a black cross marks a run
    whose regime differs from ``predict_regime`` (at its own inputs). The
    shading and the borders are the paper's criteria at that panel's
    ``delta_wet`` and ``f``. A sweep with more distinct ``(delta_wet, f)`` than
    ``max_panels`` (sampled axes) is binned: up to ``max_panels`` log-quantile
    bins of ``f`` (and of ``delta_wet`` when it varies too), each panel drawing
    the borders at its bin's median; no run is left out.

    Parameters
    ----------
    df : pandas.DataFrame
        Sweep results (:mod:`labkit.workflows.sweep`), one row per run, with
        the columns ``status`` (only ``"ok"`` rows are drawn), ``regime`` (the
        DEM's), ``predicted`` (the criteria's), ``S``, ``Bi``, ``delta_wet`` and ``f``.
    max_panels : int
        Largest number of panels.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per ``(delta_wet, f)`` (or bin), titled with the share of runs
        whose DEM regime agrees with the criteria.

    Raises
    ------
    AttributeError
        If ``df`` lacks one of the columns listed above.
    ParameterError
        If a panel's median ``delta_wet`` or ``f`` is out of range.

    References
    ----------
    Cho et al. (2019), ``sec:criteria`` (Fig. 4), ``sec:demcracking``.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import pandas as pd
    >>> df = pd.DataFrame({"status": "ok", "S": [1.3, 1.4, 1.4], "Bi": [5.0, 50.0, 50.0],
    ...                    "delta_wet": [0.22, 0.22, 0.35], "f": [0.1, 0.1, 0.1],
    ...                    "regime": ["NC", "IC", "RC"], "predicted": ["NC", "RC", "RC"]})
    >>> fig = dem_state_diagrams(df)
    >>> [ax.get_title().split(": ")[1] for ax in fig.axes]
    ['50% of 2 agree', '100% of 1 agree']
    >>> plt.close(fig)
    """
    import matplotlib.pyplot as plt
    import pandas as pd

    d = df[(df.status == "ok") & df.regime.isin(criteria.REGIMES)].copy()
    d["dw_key"] = d.delta_wet.round(6)
    d["f_key"] = d.f.round(6)
    binned = d.groupby(["dw_key", "f_key"]).ngroups > max_panels
    if binned:
        n_dw = min(2, d.dw_key.nunique())
        n_f = max(1, max_panels // n_dw)
        d["dw_key"] = pd.qcut(d.delta_wet.rank(method="first"), n_dw, labels=False) if n_dw > 1 else 0
        d["f_key"] = pd.qcut(np.log10(d.f.clip(lower=1e-6)).rank(method="first"), min(n_f, len(d)), labels=False)
    groups = list(d.groupby(["dw_key", "f_key"]))
    n = max(1, len(groups))
    fig, axes = plt.subplots(1, n, figsize=(4.6 * n, 4.4), constrained_layout=True, squeeze=False)
    for ax, (_, g) in zip(axes[0], groups, strict=False):
        dw, fv = float(g.delta_wet.median()), float(g.f.median())
        s_rng = (max(1.0, g.S.min() - 0.05), g.S.max() + 0.05)
        b_rng = (g.Bi.min() / 2, g.Bi.max() * 2)
        state_diagram(dw, fv, S_range=s_rng, Bi_range=b_rng, ax=ax, n=200)
        for r in criteria.REGIMES:
            h = g[g.regime == r]
            ax.scatter(h.S, h.Bi, s=36, c=REGIME_COLORS[r], edgecolors="k", linewidths=0.6, zorder=5,
                       label=f"DEM {r} ({len(h)})")
        bad = g[g.regime != g.predicted]
        ax.scatter(bad.S, bad.Bi, s=60, marker="x", c="k", zorder=6, label=f"differs ({len(bad)})")
        what = (f"f {g.f.min():.3g}-{g.f.max():.3g}, delta_wet {g.delta_wet.min():.3g}-{g.delta_wet.max():.3g} "
                f"(borders at the medians)" if binned else f"delta_wet = {dw:g}, f = {fv:.3g}")
        ax.set_title(f"{what}: {1 - len(bad) / len(g):.0%} of {len(g)} agree", fontsize=8)
        ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.0, 1.0), framealpha=0.9)
    return fig


def state_diagram_3d(
    delta_wet: float = 0.35,
    *,
    S_range: tuple[float, float] = (1.0, 2.0),
    Bi_range: tuple[float, float] = (1e-1, 1e3),
    f_range: tuple[float, float] = (1e-2, 2.0),
    n: int = 60,
    point: dict | None = None,
):
    """The 3-D state diagram of Fig. 5a: border surfaces in (S, log10 Bi, f).

    Green: ``Bi = Bi_RC(S)`` where ``S_NC < S < S_IC(f)`` and ``Bi_RC < Bi_IC``;
    red: ``S = S_IC(f)`` below ``Bi_RC`` and ``Bi = Bi_IC(S, f)``.

    Parameters
    ----------
    delta_wet : float
        Wet precompression over the wet bead radius, in (0, 2); the paper's 0.35 by default.
    S_range, Bi_range, f_range : (float, float)
        Axis ranges of the shrink ratio (> 1), the paper's Biot number (> 0,
        drawn as ``log10 Bi``) and the friction parameter (>= 0).
    n : int
        Grid resolution of each surface (``n x n``).
    point : dict, optional
        ``{"S": ..., "Bi": ..., "f": ...}``, marked with a star.

    Returns
    -------
    matplotlib.figure.Figure
        A figure with one 3-D axes.

    Raises
    ------
    ParameterError
        If ``delta_wet`` lies outside (0, 2) (the criteria's check).

    References
    ----------
    Cho et al. (2019), ``eqn:BiRC``, ``eqn:BiIC``, ``eqn:SIC``, ``eqn:Smin``
    (``sec:criteria``, Fig. 5a).

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> fig = state_diagram_3d(0.35, n=20, point={"S": 1.3, "Bi": 20.0, "f": 0.7})
    >>> fig.axes[0].name, [float(z) for z in fig.axes[0].get_zlim()]
    ('3d', [0.01, 2.0])
    >>> plt.close(fig)
    """
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6.4, 5.2), constrained_layout=True)
    ax = fig.add_subplot(projection="3d")
    S = np.linspace(max(S_range[0], 1 + 1e-6), S_range[1], n)
    f = np.linspace(max(f_range[0], 1e-6), f_range[1], n)
    SS, FF = np.meshgrid(S, f)
    lo, hi = np.log10(Bi_range[0]), np.log10(Bi_range[1])
    snc = float(criteria.s_nc(delta_wet))
    sic = np.asarray(criteria.s_ic(delta_wet, FF))
    brc = np.asarray(criteria.bi_rc(SS, delta_wet))
    bic = np.asarray(criteria.bi_ic(SS, delta_wet, FF))

    def clip(logb, mask):
        z = np.where(mask & np.isfinite(logb) & (logb >= lo) & (logb <= hi), logb, np.nan)
        return z

    with np.errstate(divide="ignore"):
        z_rc = clip(np.log10(brc), (SS > snc) & (SS < sic) & (brc < bic))
        z_ic = clip(np.log10(bic), (SS > snc) & (SS < sic) & (bic > brc))
    ax.plot_surface(SS, z_rc, FF, color="#3a9a4a", alpha=0.6, linewidth=0)
    ax.plot_surface(SS, z_ic, FF, color="#c8453a", alpha=0.6, linewidth=0)
    # the S = S_IC(f) wall, from the bottom of the Bi axis up to min(Bi_RC, top)
    fw = f
    sw = np.asarray(criteria.s_ic(delta_wet, fw))
    zz = np.linspace(lo, hi, n)
    SW, ZW = np.meshgrid(sw, zz)
    FW = np.broadcast_to(fw, SW.shape)
    with np.errstate(divide="ignore"):
        top = np.log10(np.asarray(criteria.bi_rc(np.maximum(SW, 1 + 1e-9), delta_wet)))
    ok = (SW > snc) & (SW < S_range[1]) & (ZW <= np.where(np.isfinite(top), top, hi))
    ax.plot_surface(np.where(ok, SW, np.nan), np.where(ok, ZW, np.nan), FW, color="#c8453a", alpha=0.45, linewidth=0)
    if point is not None:
        ax.scatter([point["S"]], [np.log10(point["Bi"])], [point["f"]], marker="*", s=160, c="gold",
                   edgecolors="k", depthshade=False)
    ax.set_xlabel("S")
    ax.set_ylabel("log10 Bi")
    ax.set_zlabel("f")
    ax.set_xlim(S_range)
    ax.set_ylim(lo, hi)
    ax.set_zlim(f_range)
    ax.set_title(rf"criteria surfaces, $\hat\delta_\mathrm{{wet}}$ = {delta_wet:g}")
    return fig


def save_figure(fig, path, *, dpi: int = 150, inputs: tuple = ()) -> None:
    """Save a figure atomically (format from the suffix) and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or pathlib.Path
        Where to write it; the suffix (``.png``, ``.pdf``, ``.svg`` ...) sets the format.
    dpi : int
        Resolution of raster formats, dots per inch.
    inputs : tuple of path
        Input files of the run: writing over one of them is refused.

    Returns
    -------
    None

    Raises
    ------
    InputFileError
        If ``path`` is one of ``inputs`` (labkit never overwrites an input).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import matplotlib.pyplot as plt
    >>> fig = state_diagram(0.35, 0.0, n=20)
    >>> with tempfile.TemporaryDirectory() as d:
    ...     save_figure(fig, Path(d) / "diagram.png", dpi=50)
    ...     (Path(d) / "diagram.png").read_bytes()[1:4] == b"PNG", sorted(p.name for p in Path(d).iterdir())
    (True, ['diagram.png'])
    >>> plt.fignum_exists(fig.number)
    False
    """
    import matplotlib.pyplot as plt

    from labkit._atomic import atomic_path

    with atomic_path(path, inputs=inputs) as tmp:
        fig.savefig(tmp, dpi=dpi)
    plt.close(fig)
