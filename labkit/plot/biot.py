"""Fit-quality figure of the designated Biot number (``summary["biot"]``, :mod:`labkit.inference.biot`)."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_biot_fit"]


def plot_biot_fit(biot: dict, *, time_s=None, radius_um=None, ax=None):
    """The measured outline, the fitted outline model and the residuals; the paper's formula beside it.

    Parameters
    ----------
    biot : dict
        The block returned by :func:`labkit.inference.biot.biot_estimates` (with ``curve``).
    time_s, radius_um : (N,) array_like, optional
        All measured frames (s, um), drawn in grey beyond the fit window.
    ax : sequence of two matplotlib Axes, optional
        Axes for the curve and the residuals; a new figure otherwise.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ParameterError
        If ``biot`` holds no fitted curve (``Bi`` is None).

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.inference.biot import biot_estimates
    >>> t = np.arange(12) * 85.3
    >>> b = biot_estimates(t, 862.0 - 2.0 * np.sqrt(t / 85.3), S=1.4, delta_wet=0.22, D_wet_cm2_s=8.6e-7,
    ...                    bead_radius_um=67.0)
    >>> fig = plot_biot_fit(b)
    >>> len(fig.axes)
    2
    """
    import matplotlib.pyplot as plt

    c = biot.get("curve")
    if not c or biot.get("Bi") is None:
        from labkit.errors import ParameterError

        raise ParameterError("biot holds no fitted curve (Bi is None): nothing to plot; see biot['notes'] for why "
                             "the fit was not made.")
    if ax is None:
        fig, ax = plt.subplots(2, 1, figsize=(5.5, 5.0), sharex=True, gridspec_kw={"height_ratios": [3, 1]},
                               constrained_layout=True)
    else:
        fig = ax[0].figure
    a, r = ax
    if time_s is not None and radius_um is not None:
        a.plot(np.asarray(time_s), np.asarray(radius_um), ".", color="0.7", ms=3, label="all frames")
    a.plot(c["data_time_s"], c["data_radius_um"], "o", ms=3, color="C0", label="fitted frames")
    lo, hi = biot["ci95"]
    a.plot(c["time_s"], c["radius_um"], "-", color="C3",
           label=f"outline model, Bi = {biot['Bi']:.3g} [{lo:.3g}, {hi:.3g}]")
    pf = biot.get("paper_formula") or {}
    sv = biot.get("shrink_velocity") or {}
    if pf.get("Bi") is not None and sv:
        tt = np.array(sv["window_s"])
        a.plot(tt, sv["R_wet_um"] - sv["v_um_s"] * (tt - tt[0]), "--", color="C2",
               label=f"shrink velocity (paper formula: Bi = {pf['Bi']:.3g})")
    a.set_ylabel("outline radius (um)")
    a.legend(fontsize=7)
    q = biot.get("fit_quality") or {}
    a.set_title(f"designated Bi ({biot.get('method')}): rms {q.get('rms_um', float('nan')):.2g} um, "
                f"noise {q.get('noise_um', float('nan')):.2g} um", fontsize=8)
    r.axhline(0, color="0.5", lw=0.8)
    r.plot(c["data_time_s"], c["residual_um"], "o", ms=3, color="C0")
    r.set_xlabel("time (s)")
    r.set_ylabel("residual (um)")
    return fig
