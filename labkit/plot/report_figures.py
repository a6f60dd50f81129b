"""The lab report's figures in physical units (`labkit.workflows.report`).

Every figure is drawn into a matplotlib ``Figure`` or ``SubFigure`` (``fig=``), so
the report puts the same drawing into the HTML (SVG) and onto an A4 page of the
PDF. Times are in s, min or h and lengths in um or mm, chosen from the data's
range (`time_unit`, `length_unit`); the paper's time ``tau = D_wet t / R_pack^2``
(Cho et al. 2019, section "Scaling") is on a secondary axis. The measured points
are drawn last, over the models, with their own marker and legend entry.
"""

from __future__ import annotations

import math
import re

import numpy as np

from labkit._docs import fill_doc

__all__ = ["time_unit", "length_unit", "nice_length", "fig_radius", "fig_cracks", "fig_state", "fig_frames",
           "plain_labels", "MEASURED_STYLE"]

#: How the measured points look in every figure (drawn last, over the models).
MEASURED_STYLE = {"marker": "o", "ms": 4.5, "mfc": "#c8453a", "mec": "k", "mew": 0.6, "ls": "none", "zorder": 10}


def _pick_unit(value: float, steps: tuple[tuple[float, float, str], ...], last: tuple[float, str],
               *, up_to: bool) -> tuple[float, str]:
    """``(factor, name)`` of the first step whose limit ``value`` stays within, else ``last``.

    ``up_to``: a value equal to a step's limit still takes that step. NaN, inf and ``None`` count as 0.
    """
    v = float(value) if value is not None and math.isfinite(float(value)) else 0.0
    for limit, factor, name in steps:
        if v < limit or (up_to and v == limit):
            return factor, name
    return last


def time_unit(t_max_s: float) -> tuple[float, str]:
    """The unit to show times up to ``t_max_s`` in: ``(seconds per unit, name)``.

    Parameters
    ----------
    t_max_s : float
        The longest time shown, s.

    Returns
    -------
    (float, str)
        ``(1, "s")`` up to 2 min, ``(60, "min")`` up to 3 h, else ``(3600, "h")``.

    Examples
    --------
    >>> time_unit(90.0), time_unit(8440.0), time_unit(90000.0)
    ((1.0, 's'), (60.0, 'min'), (3600.0, 'h'))
    """
    return _pick_unit(t_max_s, ((120.0, 1.0, "s"), (3 * 3600.0, 60.0, "min")), (3600.0, "h"), up_to=True)


def length_unit(r_max_um: float) -> tuple[float, str]:
    """Micrometres for lengths below 2 mm, millimetres from there: ``(um per unit, name)``.

    The factor returned divides lengths in um for the axes and scale bars.

    Parameters
    ----------
    r_max_um : float
        The largest length drawn, um; NaN or ``None`` count as 0.

    Returns
    -------
    (float, str)
        ``(1, "um")`` below 2000 um, else ``(1000, "mm")``.

    Examples
    --------
    >>> length_unit(864.0), length_unit(5200.0)
    ((1.0, 'um'), (1000.0, 'mm'))
    """
    return _pick_unit(r_max_um, ((2000.0, 1.0, "um"),), (1000.0, "mm"), up_to=False)


def nice_length(target_um: float) -> float:
    """The largest of 1, 2, 5 x 10^k um not above ``target_um`` (a scale bar's length).

    Parameters
    ----------
    target_um : float
        The length wanted, um (> 0).

    Returns
    -------
    float
        The scale bar's length, um.

    Examples
    --------
    >>> nice_length(480.0), nice_length(0.3)
    (200.0, 0.2)
    """
    k = math.floor(math.log10(target_um))
    for m in (5.0, 2.0, 1.0):
        if m * 10.0**k <= target_um * (1 + 1e-12):
            return m * 10.0**k
    return 10.0**k


def plain_labels(text: str) -> str:
    """Replace the paper's LaTeX labels in ``text`` by its equation numbers.

    ``eqn:BiRC`` becomes ``Eq. (13)``.

    Parameters
    ----------
    text : str
        Text for a person.

    Returns
    -------
    str

    Examples
    --------
    >>> plain_labels("Bi_RC (eqn:BiRC)")
    'Bi_RC (Eq. (13))'
    """
    from labkit._equations import eq

    return re.sub(r"eqn:[A-Za-z]+", lambda m: eq(m.group(0)), text)


#: Docstring entries of the figure functions (see :mod:`labkit._docs`).
_fig_doc = fill_doc({
    "fig": ("Figure or SubFigure, optional", "Where to draw (default: a new figure of the size named above)."),
    "Figure": ("Figure or SubFigure", "``fig`` drawn into, or the new figure."),
})


def _example_series():
    """A three-row ``timeseries.csv`` and a rim-closing state: the inputs of the examples."""
    import pandas as pd

    from labkit.params import StateVariables

    ts = pd.DataFrame({"time_s": [0.0, 3000.0, 6000.0], "radius_um": [860.0, 800.0, 760.0],
                       "crack_angle_deg": [0.0, 40.0, 0.0], "intensity_gradient": [0.0, 0.4, 0.2]})
    return ts, StateVariables(S=1.4, Bi=20.0, delta_wet=0.22, f=0.041, M=187, F_fr_hat=0.003, H=1.0)


def _time_axis(ts, summary, D_wet_cm2_s):
    """``(R0_um, t_s, t_end_s, s_per_unit, unit, tau_per_s)`` of a time series (its end 1 s if it has none)."""
    R0 = float(summary["packing_radius_wet_um"])
    t = np.asarray(ts["time_s"], float)
    t_end = float(np.nanmax(t)) if np.isfinite(t).any() else 1.0
    sec, tname = time_unit(t_end)
    return R0, t, t_end, sec, tname, _tau_per_s(D_wet_cm2_s, R0)


def _new(fig, figsize):
    import matplotlib.pyplot as plt

    return plt.figure(figsize=figsize, layout="constrained") if fig is None else fig


def _tau_per_s(D_wet_cm2_s: float, R_pack_um: float) -> float:
    return D_wet_cm2_s * 1e8 / R_pack_um**2                              # tau = D_wet t / R_pack^2; cm^2 -> um^2


def _fmt_tau(k, sec):
    return (lambda t: np.asarray(t, float) * sec * k), (lambda tau: np.asarray(tau, float) / (sec * k))


@_fig_doc
def fig_radius(ts, summary, state, D_wet_cm2_s, dem=None, *, fig=None):
    """Packing radius against time (cf. Fig. 3a): measured, the continuum curves and the DEM.

    Drawn 6.4 x 4.4 in when it makes its own figure.

    Parameters
    ----------
    ts : pandas.DataFrame
        The analysis' ``timeseries.csv`` (``time_s``, ``radius_um``).
    summary : dict
        The analysis' ``summary.json`` (``packing_radius_wet_um``).
    state : labkit.params.StateVariables
        The experiment's state (the continuum curves' S, Bi, delta_wet).
    D_wet_cm2_s : float
        Wet diffusivity, cm^2/s: converts time to the paper's tau.
    dem : dict, optional
        `labkit.inference.predictions.dem_prediction` (its radius is over the wet radius).
    {entries: fig}

    {returns: Figure}

    References
    ----------
    Cho et al. (2019), Eq. (9) (``eqn:analyticalur``) and Eq. (44) (``eqn:fullcontinuumappendix``), Fig. 3a.

    Examples
    --------
    >>> ts, st = _example_series()      # 100 min of an experiment in the rim-closing regime
    >>> f = fig_radius(ts, {"packing_radius_wet_um": 860.0}, st, 8.6e-7)
    >>> f.axes[0].get_xlabel(), float(f.axes[0].get_xlim()[0])
    ('time (min)', 0.0)
    """
    from labkit.inference.predictions import continuum_prediction

    fig = _new(fig, (6.4, 4.4))
    ax = fig.subplots()
    R0, t, t_end, sec, tname, k = _time_axis(ts, summary, D_wet_cm2_s)
    r = np.asarray(ts["radius_um"], float)
    lum, lname = length_unit(max(R0, float(np.nanmax(r)) if np.isfinite(r).any() else R0))
    grid_t = np.linspace(0.0, max(t_end, 1e-9), 200)
    cp = continuum_prediction(state, grid_t * k)
    y = R0 / lum
    ax.plot(grid_t / sec, cp["series"] * y, "--", color="#3b6fb6", lw=1.4,
            label=f"continuum series, Eq. (9) (Bi_c = {cp['Bi_c']:.3g})")
    ax.plot(grid_t / sec, cp["gold"] * y, color="#d4a017", lw=1.4, label="numerical model, D ~ V^-7/4 (Eq. (44))")
    ax.plot(grid_t / sec, cp["purple"] * y, color="#7b3fa0", lw=1.4, label="numerical model, nonlinear strain")
    if dem is not None:
        ax.plot(np.asarray(dem["tau"]) / k / sec, np.asarray(dem["packing_radius"]) * y, color="0.55", lw=1.0,
                label="DEM, edge beads' contact radius")
        ax.plot(np.asarray(dem["frame_tau"]) / k / sec, np.asarray(dem["radius_measured"]) * y, "s-", ms=3,
                color="k", lw=1.0, mfc="white", label=f"DEM rendered and measured (M = {dem['M']}, {dem['regime']})")
    ax.plot(t / sec, r / lum, label="measured (this experiment)", **MEASURED_STYLE)
    ax.set_xlim(0.0, t_end / sec * 1.02)
    ax.set_xlabel(f"time ({tname})")
    ax.set_ylabel(f"packing radius ({lname})")
    f_t, f_inv = _fmt_tau(k, sec)
    top = ax.secondary_xaxis("top", functions=(f_t, f_inv))
    top.set_xlabel(r"$\tau = D_\mathrm{wet}\, t / R_\mathrm{pack}^2$")
    right = ax.secondary_yaxis("right", functions=(lambda v: np.asarray(v, float) * lum / R0,
                                                   lambda q: np.asarray(q, float) * R0 / lum))
    right.set_ylabel(r"$R / R_\mathrm{wet}$")
    ax.grid(alpha=0.25)
    fig.legend(loc="outside lower center", ncols=2, fontsize=7, frameon=False)
    fig.suptitle("Packing radius (cf. Fig. 3a)", fontsize=10)
    return fig


@_fig_doc
def fig_cracks(ts, summary, D_wet_cm2_s, dem=None, *, fig=None):
    """Crack angle and fluorescence gradient against time (cf. Fig. 2), over the experiment's span.

    Two panels sharing the time axis, 6.4 x 5.2 in when it makes its own figure.

    Parameters
    ----------
    ts : pandas.DataFrame
        ``time_s``, ``crack_angle_deg``, ``intensity_gradient``.
    summary : dict
        ``packing_radius_wet_um``.
    D_wet_cm2_s : float
        Wet diffusivity, cm^2/s (DEM tau to time).
    dem : dict, optional
        `labkit.inference.predictions.dem_prediction`.
    {entries: fig}

    {returns: Figure}

    Examples
    --------
    >>> ts, _ = _example_series()       # 100 min of an experiment in the rim-closing regime
    >>> f = fig_cracks(ts, {"packing_radius_wet_um": 860.0}, 8.6e-7)
    >>> [round(float(x), 6) for x in f.axes[1].get_xlim()]      # the experiment's 100 min and 2 %
    [0.0, 102.0]
    """
    fig = _new(fig, (6.4, 5.2))
    a1, a2 = fig.subplots(2, 1, sharex=True)
    _, t, t_end, sec, tname, k = _time_axis(ts, summary, D_wet_cm2_s)
    if dem is not None:
        td = np.asarray(dem["frame_tau"], float) / k / sec
        a1.plot(td, dem["crack_angle_deg"], "s--", ms=3, color="k", lw=1.0, mfc="white",
                label=f"DEM, rendered and measured ({dem['regime']})")
        a2.plot(td, dem["intensity_gradient"], "s--", ms=3, color="k", lw=1.0, mfc="white")
    a1.plot(t / sec, ts["crack_angle_deg"], color="#c8453a", lw=0.8, zorder=9)
    a1.plot(t / sec, ts["crack_angle_deg"], label="measured (this experiment)", **MEASURED_STYLE)
    a2.plot(t / sec, ts["intensity_gradient"], color="#c8453a", lw=0.8, zorder=9)
    a2.plot(t / sec, ts["intensity_gradient"], **MEASURED_STYLE)
    a2.set_xlim(0.0, t_end / sec * 1.02)                                # the experiment's span only
    a1.set_ylabel("crack angle (deg)")
    a2.set_ylabel("intensity gradient\n(edge / centre - 1)")
    a2.set_xlabel(f"time ({tname})")
    f_t, f_inv = _fmt_tau(k, sec)
    top = a1.secondary_xaxis("top", functions=(f_t, f_inv))
    top.set_xlabel(r"$\tau = D_\mathrm{wet}\, t / R_\mathrm{pack}^2$")
    for a in (a1, a2):
        a.grid(alpha=0.25)
    fig.align_ylabels([a1, a2])
    fig.legend(*a1.get_legend_handles_labels(), loc="outside lower center", ncols=2, fontsize=7, frameon=False)
    fig.suptitle("Cracks at the analysis ring and fluorescence gradient (cf. Fig. 2)", fontsize=10)
    return fig


@_fig_doc
def fig_state(pred, observed, *, draws=None, P=None, fig=None):
    """The experiment on the state diagram (cf. Fig. 5b, c) with the Monte Carlo cloud and a legend.

    Drawn 6.4 x 4.6 in when it makes its own figure.

    Parameters
    ----------
    pred : labkit.models.criteria.Prediction
        The criteria at the nominal state (``S, Bi, delta_wet, f, regime``).
    observed : str or None
        The regime the images show (a ring in its colour), or None.
    draws : dict, optional
        Monte Carlo draws ``{"S", "Bi", "regime"}``, ``(n,)`` arrays, each drawn as a dot in the colour of
        its own regime (the draws' ``delta_wet`` and ``f`` vary; the shading is at the nominal values).
    P : dict, optional
        ``{"NC": p, "RC": p, "IC": p}`` for the title.
    {entries: fig}

    {returns: Figure}

    References
    ----------
    Cho et al. (2019), Eqs. (13)-(16) (``eqn:BiRC``, ``eqn:SIC``, ``eqn:BiIC``, ``eqn:Smin``).

    Examples
    --------
    >>> from labkit.models import criteria
    >>> f = fig_state(criteria.predict(1.4, 20.0, 0.22, 0.041), "RC")
    >>> "observed RC (ring colour)" in [t.get_text() for t in f.legends[0].get_texts()]
    True
    """
    from matplotlib.lines import Line2D

    from labkit.plot.diagrams import REGIME_COLORS, state_diagram

    fig = _new(fig, (6.4, 4.6))
    ax = fig.subplots()
    S_lo, S_hi = 1.0, max(2.0, 1.1 * pred.S)
    Bi_pt = max(pred.Bi, 1e-12)
    Bi_lo, Bi_hi = min(1e-2, Bi_pt / 3), max(1e3, 3 * Bi_pt)
    if draws is not None and len(draws["S"]):
        s = np.asarray(draws["S"], float)
        b = np.asarray(draws["Bi"], float)
        pos = b[np.isfinite(b) & (b > 0)]
        S_hi = max(S_hi, float(np.nanpercentile(s, 99.5)) * 1.02)
        if len(pos):
            Bi_lo = min(Bi_lo, float(np.percentile(pos, 0.5)) / 1.5)
            Bi_hi = max(Bi_hi, float(np.percentile(pos, 99.5)) * 1.5)
    state_diagram(pred.delta_wet, pred.f, S_range=(S_lo, S_hi), Bi_range=(Bi_lo, Bi_hi),
                  point={"S": pred.S, "Bi": Bi_pt, "label": f"nominal state: predicted {pred.regime}"}, ax=ax)
    extra_h, extra_l = [], []
    if draws is not None and len(draws["S"]):
        reg = np.asarray(draws["regime"])
        for rg, col in REGIME_COLORS.items():
            m = reg == rg
            if m.any():
                # Bi = 0 draws (S below S_NC, where the DEM Biot number is undefined) sit on the lower edge
                ax.scatter(np.asarray(draws["S"])[m], np.clip(np.asarray(draws["Bi"], float)[m], Bi_lo, Bi_hi),
                           s=4, color=col, alpha=0.45, lw=0, zorder=3, rasterized=True)
        extra_h.append(Line2D([], [], marker="o", ls="none", ms=4, mfc="0.4", mec="none", alpha=0.6))
        same = np.ptp(np.asarray(draws["S"], float)) == 0 and np.ptp(np.asarray(draws["Bi"], float)) == 0
        extra_l.append(f"Monte Carlo draws (n = {len(reg)}" + ("; all at the nominal point)" if same
                                                               else ", in their regime's colour)"))
    for ln in ax.lines:                                                 # the nominal star over the cloud
        if ln.get_marker() == "*":
            ln.set_zorder(7)
    if observed in REGIME_COLORS:
        ax.plot(pred.S, Bi_pt, "o", ms=20, mfc="none", mec=REGIME_COLORS[observed], mew=3, zorder=6)
        extra_h.append(Line2D([], [], marker="o", ls="none", ms=10, mfc="none", mec=REGIME_COLORS[observed], mew=2))
        extra_l.append(f"observed {observed} (ring colour)")
    leg = ax.get_legend()
    handles, labels = (leg.legend_handles, [tx.get_text() for tx in leg.get_texts()]) if leg else ([], [])
    if leg:
        leg.remove()
    labels = [plain_labels(lb.replace("$\\mathrm{Bi}_\\mathrm{RC}$", "Bi_RC").replace("$\\mathrm{Bi}_\\mathrm{IC}$",
              "Bi_IC").replace("$S_\\mathrm{IC}$", "S_IC").replace("$S_\\mathrm{NC}$", "S_NC")) for lb in labels]
    labels = [f"region: {lb}" if lb in REGIME_COLORS else lb for lb in labels]
    fig.legend(list(handles) + extra_h, labels + extra_l, loc="outside lower center", ncols=3, fontsize=7,
               frameon=False)
    sub = "" if not P else "\nP(NC) = {NC:.2f}, P(RC) = {RC:.2f}, P(IC) = {IC:.2f}".format(**P)
    ax.set_title(f"delta_wet = {pred.delta_wet:.3g}, f = {pred.f:.3g}: predicted {pred.regime}, observed "
                 f"{observed or 'not measured'}{sub}", fontsize=8)
    return fig


@_fig_doc
def fig_frames(pictures, times_s, pixel_size_um, *, columns=4, fig=None, frame_numbers=None,
               scale_bar=True):
    """Annotated frames with a time stamp above each and a scale bar on each (the report's montage).

    A new figure is 7.2 in wide, its height set by the rows of pictures.

    Parameters
    ----------
    pictures : list of (H, W, 3) uint8 ndarrays
        The analysis' overlays (``overlays/frame_*.png``), at the stack's pixel size.
    times_s : sequence of float
        Each picture's time, s (NaN: not known).
    pixel_size_um : float
        um per pixel of the pictures.
    columns : int
        Pictures per row.
    {entries: fig}
    frame_numbers : sequence of int, optional
        Printed beside the time.
    scale_bar : bool
        Draw a scale bar (lower right; leave it off for pictures that carry one).

    {returns: Figure}

    Raises
    ------
    ParameterError
        No pictures, or a pixel size that is not a finite number > 0.

    Examples
    --------
    >>> import numpy as np
    >>> f = fig_frames([np.zeros((40, 60, 3), np.uint8)] * 2, [0.0, 600.0], 2.0)
    >>> len(f.axes)
    2
    """
    from matplotlib.font_manager import FontProperties
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    from labkit.errors import ParameterError

    if not len(pictures):
        raise ParameterError("pictures must hold at least one frame, got none; write overlays with labkit analyze "
                             "--overlays N (N >= 1).")
    if not (isinstance(pixel_size_um, int | float) and math.isfinite(pixel_size_um) and pixel_size_um > 0):
        raise ParameterError(f"pixel_size_um must be a finite number > 0, got {pixel_size_um!r}; give the "
                             "stack's calibration (--pixel-size).")
    n = len(pictures)
    columns = max(1, min(columns, n))
    rows = math.ceil(n / columns)
    h, w = pictures[0].shape[:2]
    fig = _new(fig, (7.2, (7.2 / columns * h / w + 0.2) * rows))          # 0.2 in per row for the time stamps
    axes = np.atleast_1d(fig.subplots(rows, columns, squeeze=False)).ravel()
    finite = [float(x) for x in times_s if x is not None and math.isfinite(float(x))]
    sec, tname = time_unit(max(finite) if finite else 0.0)
    bar_um = nice_length(0.3 * w * pixel_size_um)
    lum, lname = length_unit(bar_um * 3)
    for i, ax in enumerate(axes):
        ax.set_axis_off()
        if i >= n:
            continue
        ax.imshow(pictures[i], interpolation="antialiased")
        t = times_s[i]
        stamp = "t not known" if t is None or not math.isfinite(float(t)) else f"t = {float(t) / sec:.4g} {tname}"
        if frame_numbers is not None:
            stamp += f" (frame {int(frame_numbers[i])})"
        ax.set_title(stamp, fontsize=7, pad=2)                         # above the picture: clear of what it shows
        if scale_bar:
            ax.add_artist(AnchoredSizeBar(ax.transData, bar_um / pixel_size_um, f"{bar_um / lum:g} {lname}",
                                          "lower right", pad=0.3, color="white", frameon=False, size_vertical=2,
                                          fontproperties=FontProperties(size=6)))
    return fig
