"""Biot number from the packing's outline R(t): one designated estimate, the criteria's Bi.

The designated estimate (``method = "outline_fit"``) fits a forward model of
what the camera sees, :mod:`labkit.inference.outline` (the DEM's continuum
limit with the edge beads as one ring, the tip outline of the edge beads, and
the DEM-surrogate correction tabulated from labkit's DEM), to the measured tip
outline (``segment_packing(...).hull_radius_px``) over the first frames, for the DEM
Biot number ``Bi`` (labkit's public Bi, the paper's, the one of
:mod:`labkit.models.criteria`) and the wet outline radius. The Fourier number
is ``tau = D_wet t / R_pack^2`` with the given ``D_wet`` and the area-equivalent
packing radius from the wet outline and the bead radius. Frames up to
``tau_fit`` (:data:`TAU_FIT` = 0.15 by default: the information on Bi is in the early
shrinkage, and once cracks open at the ring, from ``tau ~ 0.18``, the outline depends on
the packing's crack history, which the model does not know; docs/biot.md compares the
windows on DEM runs inside and outside the surrogate's table) are used.
The 95 % interval comes from the Jacobian, with the residual variance
inflated for the residuals' lag-1 autocorrelation (model error is smooth in
time, not white); it does not include the uncertainty of ``D_wet`` or of the
bead radius.

Beside it, for comparison with published numbers:

* ``paper_formula``: the Materials-and-Methods relation
  ``v_wet = Bi (1 - V_hat_dry)(-eps_dry) D_wet / R_wet`` solved for Bi, with the
  early shrink velocity of a Theil-Sen line (:func:`shrink_velocity`);
* ``continuum_velocity``: the series' initial edge velocity
  ``v = 2 Bi_c (-eps_dry) D_wet / R_pack`` (``eqn:analyticalur``) solved for
  ``Bi_c``, converted to the public Bi by ``labkit.params.biot_continuum_to_dem``.

Both read the same early velocity and return Bi about ten times too low on
labkit's own DEM (docs/biot.md; docs/physics.md 19 derives the factor).
"""

from __future__ import annotations

import math

import numpy as np

from labkit.errors import ParameterError
from labkit.params import biot_continuum_to_dem, eps_dry

__all__ = ["shrink_velocity", "biot_estimates", "fit_outline", "BiotTracker", "TAU_EARLY", "TAU_FIT"]

TAU_EARLY = 0.1          # the early-prediction window (DEM tau): before the first crack is seen at the ring
TAU_FIT = 0.15           # the designated fit's window (DEM tau): up to just before cracks are seen at the ring
#                          (tau ~ 0.18 on sample_data/rc.tif); longer windows fit the crack history of the
#                          surrogate's own disks (docs/biot.md, "The fit window")
_DEFAULT_BEAD_UM = 67.0  # sephadex-g50f R_wet, used (and said so) when no bead radius is given


def shrink_velocity(time_s, radius_um, *, window=None, early_fraction=0.25):
    """Early shrink velocity ``-dR/dt`` by a Theil-Sen line, with its 95 % interval.

    Parameters
    ----------
    time_s : (N,) array_like
        Frame times, s.
    radius_um : (N,) array_like
        Packing radius per frame, um (NaN: not measured).
    window : (2,) tuple of float, optional
        ``(t0, t1)`` in s; by default from the first frame until the radius has
        lost ``early_fraction`` of its total loss (at least 4 frames).
    early_fraction : float
        See ``window``.

    Returns
    -------
    dict
        ``v_um_s``, ``v_low``, ``v_high`` (um/s), ``window_s``, ``R_wet_um`` (the line at t0).

    Raises
    ------
    ParameterError
        With fewer than 3 measured frames, or fewer than 3 in ``window``, arrays of
        different shapes or not 1-D, or frames that all have one time.

    Examples
    --------
    >>> v = shrink_velocity([0, 10, 20, 30], [100.0, 99.0, 98.0, 97.0])
    >>> round(v["v_um_s"], 6), round(v["R_wet_um"], 6)
    (0.1, 100.0)
    """
    from scipy.stats import theilslopes

    from labkit._validate import frame_series

    t, R = frame_series(time_s, radius_um)
    ok = np.isfinite(t) & np.isfinite(R)
    t, R = t[ok], R[ok]
    if len(t) < 3:
        raise ParameterError(f"radius_um needs at least 3 measured frames to fit a shrink velocity, got {len(t)}: "
                             "analyse more frames.")
    if window is None:
        drop = R[0] - np.min(R)
        end = len(t) if drop <= 0 else int(np.argmax(R[0] - R >= early_fraction * drop)) + 1
        sel = slice(0, max(end, min(len(t), 4)))
    else:
        sel = (t >= window[0]) & (t <= window[1])
        if np.count_nonzero(sel) < 3:
            raise ParameterError(f"window {window} s holds fewer than 3 frames; widen it.")
    if np.ptp(t[sel]) <= 0:
        raise ParameterError(f"time_s must span a time > 0 s in the fitted window, got every frame at {t[sel][0]} s; "
                             "give each frame its time (--interval).")
    slope, inter, lo, hi = theilslopes(R[sel], t[sel], 0.95)
    ts = t[sel]
    return {"v_um_s": float(-slope), "v_low": float(-hi), "v_high": float(-lo),
            "window_s": [float(ts[0]), float(ts[-1])], "R_wet_um": float(inter + slope * ts[0])}


def _noise_um(R):
    """Frame-to-frame noise of a smooth series: the robust spread of its second differences / sqrt(6)."""
    from scipy.stats import median_abs_deviation

    if len(R) < 5:
        return float("nan")
    d2 = np.diff(R, 2)
    return float(median_abs_deviation(d2, scale="normal") / math.sqrt(6.0))


def fit_outline(time_s, radius_um, *, S, delta_wet, D_wet_cm2_s, bead_radius_um, tau_fit=TAU_FIT, t_wet_s=None,
                dem_surrogate=None):
    """Fit the outline model (:mod:`labkit.inference.outline`) to R(t) for the DEM Biot number.

    Parameters
    ----------
    time_s : (N,) array_like
        Frame times, s; the wet state is ``t_wet_s`` (default: the first frame).
    radius_um : (N,) array_like
        Tip-outline radius per frame (``segment_packing(...).hull_radius_px`` times the pixel size), um.
    S, delta_wet : float
        Shrink ratio and wet precompression of the beads.
    D_wet_cm2_s : float
        Wet poroelastic diffusivity of the beads, cm^2/s.
    bead_radius_um : float
        Wet bead radius, um.
    tau_fit : float
        Fit the frames up to this DEM Fourier number ``D_wet t / R_pack^2`` (> 0; default
        :data:`TAU_FIT`).
    t_wet_s : float, optional
        Time of the wet state, s.
    dem_surrogate : bool, optional
        Add the DEM-surrogate correction (:func:`labkit.inference.outline.dem_outline_correction`,
        docs/physics.md 23) so that the model is labkit's DEM rather than its continuum limit.
        Default: where it is tabulated (S 1.2-1.5, delta_wet 0.15-0.35), else not (and
        ``model["dem_surrogate"]`` says so).

    Returns
    -------
    dict
        ``Bi``, ``ci95``, ``log_bi_sd``, ``R_outline_wet_um``, ``fit_quality`` and ``model`` (the geometry and
        conversions used), plus arrays for the figure under ``curve``.

    Raises
    ------
    ParameterError
        With fewer than 4 measured frames (or 4 in the window), arrays of different shapes or not 1-D,
        or a non-positive ``tau_fit``.

    References
    ----------
    Cho et al., Soft Matter 2019: ``eqn:discreteboundaryflow``, ``eqn:actualshrinkagestrain``;
    docs/physics.md 10 and 18.

    Examples
    --------
    On the model's own curve (Bi = 20) the fit returns Bi:

    >>> import numpy as np
    >>> from labkit.inference.outline import outline_table, wet_geometry
    >>> g = wet_geometry(893.3, 67.0, 0.22)                       # the tip outline of 187 beads
    >>> t = np.arange(40) * 85.3                                   # s
    >>> tau = 86.0 * t / (g["rho"] * 67.0) ** 2
    >>> table = outline_table(1.4, 0.22, g["rho"], g["edge_exposure"], tau.max(), dem_correction=True)
    >>> st, be = table.curves(tau)(np.log(20.0))
    >>> R = (893.3 - 67.0) * (1 + st) + 67.0 * be
    >>> fit = fit_outline(t, R, S=1.4, delta_wet=0.22, D_wet_cm2_s=8.6e-7, bead_radius_um=67.0)
    >>> round(fit["Bi"], 2)
    20.0
    """
    from scipy.optimize import least_squares

    from labkit._validate import frame_series
    from labkit.inference.outline import BI_GRID, correction_covers, outline_table, wet_geometry

    use_dem = correction_covers(S, delta_wet) if dem_surrogate is None else bool(dem_surrogate)
    if not tau_fit > 0:
        raise ParameterError(f"tau_fit must be > 0 (a DEM Fourier number), got {tau_fit!r}: {TAU_FIT} is the default.")
    t, R = frame_series(time_s, radius_um)
    ok = np.isfinite(t) & np.isfinite(R)
    t, R = t[ok], R[ok]
    if len(t) == 0:   # fewer than 4 frames are caught by the fit window below
        raise ParameterError("radius_um needs at least 4 measured frames for the outline fit, got 0: "
                             "analyse more frames.")
    order = np.argsort(t)
    t, R = t[order], R[order]
    b = float(bead_radius_um)
    t0 = float(t[0]) if t_wet_s is None else float(t_wet_s)
    D = float(D_wet_cm2_s) * 1e8                                        # um^2/s
    O_start = float(R[0])
    for _pass in range(2):   # the geometry (R_pack, exposure) from the wet outline; once more from the fitted one
        geo = wet_geometry(O_start, b, float(delta_wet))
        tau = D * (t - t0) / (geo["rho"] * b) ** 2                       # tau = D_wet t / R_pack^2
        sel = (tau >= 0) & (tau <= tau_fit * (1 + 1e-9))
        if sel.sum() < 4:
            raise ParameterError(
                f"the fit window tau <= {tau_fit} holds {int(sel.sum())} frames (4 needed): with D_wet = "
                f"{D_wet_cm2_s:g} cm^2/s and R_pack = {geo['rho'] * b:.0f} um tau = {tau_fit:g} is "
                f"{tau_fit * (geo['rho'] * b) ** 2 / D:.0f} s; image faster or raise tau_fit.")
        ts, Rs = tau[sel], R[sel]
        if _pass == 0:   # the table's ring width hardly moves with the refined outline: built once
            table = outline_table(float(S), float(delta_wet), geo["rho"], geo["edge_exposure"],
                                  float(ts.max()) * 1.02, dem_correction=use_dem)
        curves = table.curves(np.minimum(ts, table.tau[-1]))

        def model(p, curves=curves):
            st, be = curves(p[0])
            return (p[1] - b) * (1.0 + st) + b * be                      # O = X0 (1 + u/r) + R_wet V_e^(1/3)

        def best_O0(lb, curves=curves, Rs=Rs):
            st, be = curves(lb)
            a = 1.0 + st
            return float(np.sum(a * (Rs - b * (be - a))) / np.sum(a * a))   # linear least-squares wet outline

        # scan the tabulated Biot numbers (the wet outline solved for each), then refine
        costs = [np.sum((model([lb, best_O0(lb)]) - Rs) ** 2) for lb in table.log_bi]
        j = int(np.argmin(costs))
        x0 = [table.log_bi[j], best_O0(table.log_bi[j])]
        lo, hi = table.log_bi[0], table.log_bi[-1]
        res = least_squares(lambda p, model=model, Rs=Rs: model(p) - Rs, x0, bounds=([lo, -np.inf], [hi, np.inf]),
                            x_scale=[1.0, 0.1 * b], method="trf")
        if abs(res.x[1] - O_start) < 1e-4 * O_start:
            break
        O_start = float(res.x[1])
    r = res.fun
    n = len(Rs)
    s2 = float(np.sum(r**2) / max(n - 2, 1))
    r1 = float(np.corrcoef(r[:-1], r[1:])[0, 1]) if n > 4 and np.std(r) > 0 else 0.0
    infl = (1 + max(r1, 0.0)) / (1 - min(max(r1, 0.0), 0.95))              # n / n_eff of an AR(1) series
    try:
        cov = np.linalg.inv(res.jac.T @ res.jac) * s2 * infl
        sd = float(math.sqrt(max(cov[0, 0], 0.0)))
    except np.linalg.LinAlgError:
        sd = float("inf")
    lb = float(res.x[0])
    at_bound = bool(lb <= lo + 1e-6 or lb >= hi - 1e-6)
    ci = [float(math.exp(max(lb - 1.96 * sd, lo))) if math.isfinite(sd) else float(BI_GRID[0]),
          float(math.exp(min(lb + 1.96 * sd, hi))) if math.isfinite(sd) else float(BI_GRID[-1])]
    noise = _noise_um(Rs)
    ss_tot = float(np.sum((Rs - Rs.mean()) ** 2))
    quality = {
        "n_frames": int(n), "tau_window": [float(ts.min()), float(ts.max())],
        "rms_um": float(math.sqrt(np.mean(r**2))), "noise_um": noise,
        "rms_over_noise": float(math.sqrt(np.mean(r**2)) / noise) if noise and noise > 0 else None,
        "r2": float(1 - np.sum(r**2) / ss_tot) if ss_tot > 0 else None,
        "residual_lag1": r1, "variance_inflation": float(infl), "at_grid_bound": at_bound,
        "shrinkage_um": float(Rs[0] - Rs.min()),
    }
    # good: Bi inside the table, 6 frames or more, an interval narrower than a factor 4, and the model
    # through the frames to 5 % of their shrinkage (model error dominates the camera's noise, docs/biot.md)
    quality["good"] = bool(not at_bound and n >= 6 and ci[1] / ci[0] < 4.0
                           and quality["rms_um"] < 0.05 * max(quality["shrinkage_um"], 1e-12))
    tt = np.linspace(0.0, float(ts.max()), 200)
    st, be = table.curves(tt)(lb)
    return {
        "Bi": float(math.exp(lb)), "ci95": ci, "log_bi_sd": sd, "R_outline_wet_um": float(res.x[1]),
        "fit_quality": quality,
        "model": {"bead_radius_um": b, "D_wet_cm2_s": float(D_wet_cm2_s), "t_wet_s": t0, "tau_fit": float(tau_fit),
                  "rho": geo["rho"], "packing_radius_wet_um": geo["rho"] * b, "M": geo["M"],
                  "edge_exposure": geo["edge_exposure"], "K": table.K, "c_D": table.c_D, "dem_surrogate": use_dem,
                  "outline": "tip outline (circle through the convex hull of the edge; hull_radius_px)",
                  "Bi_grid": [float(BI_GRID[0]), float(BI_GRID[-1])]},
        "curve": {"time_s": (t0 + tt * (geo["rho"] * b) ** 2 / D).tolist(),
                  "radius_um": ((res.x[1] - b) * (1 + st) + b * be).tolist(),
                  "data_time_s": t[sel].tolist(), "data_radius_um": Rs.tolist(), "residual_um": r.tolist()},
    }


def biot_estimates(time_s, radius_um, *, S, delta_wet, D_wet_cm2_s, bead_radius_um=None, window=None,
                   tau_fit=TAU_FIT, t_wet_s=None, fit=True, dem_surrogate=None):
    """The designated Biot number from the outline R(t), with the paper's formula beside it.

    Parameters
    ----------
    time_s : (N,) array_like
        Frame times, s.
    radius_um : (N,) array_like
        Tip-outline radius of the packing per frame (``segment_packing(...).hull_radius_px`` times the
        pixel size), um.
    S, delta_wet : float
        Shrink ratio and wet precompression.
    D_wet_cm2_s : float
        Wet poroelastic diffusivity, cm^2/s.
    bead_radius_um : float, optional
        Wet bead radius, um (from ``labkit beads`` or the protocol). Default: 67 um
        (sephadex-g50f), said so in ``notes``.
    window : (2,) tuple of float, optional
        Time window of the shrink velocity (paper formula), s.
    tau_fit : float
        Frames up to this DEM Fourier number enter the designated fit (default
        :data:`TAU_FIT` = 0.15; :data:`TAU_EARLY` = 0.1 for an early prediction).
    t_wet_s : float, optional
        Time of the wet state (default: the first frame).
    fit : bool
        False: only the velocity-based estimates (no designated Bi).
    dem_surrogate : bool, optional
        As in :func:`fit_outline` (default: the DEM surrogate where it is tabulated).

    Returns
    -------
    dict
        The ``summary["biot"]`` block: ``Bi`` (designated, the criteria's convention), ``ci95``,
        ``method``, ``fit_quality``, ``Bi_continuum`` (``eqn:bc``'s), ``model``, ``paper_formula``
        (``Bi``, ``Bi_low``, ``Bi_high``), ``continuum_velocity``, ``shrink_velocity``, ``notes``
        and ``curve`` (arrays for :func:`labkit.plot.biot.plot_biot_fit`).

    Raises
    ------
    ParameterError
        With fewer than 3 measured frames.

    References
    ----------
    Cho et al., Soft Matter 2019, Materials and Methods (``v_wet``), ``eqn:analyticalur``,
    ``eqn:discreteboundaryflow``; READINGS, open questions; docs/biot.md.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(12) * 85.3
    >>> R = 862.0 - 2.0 * np.sqrt(t / 85.3)                       # a shrinking outline, um
    >>> out = biot_estimates(t, R, S=1.4, delta_wet=0.22, D_wet_cm2_s=8.6e-7, bead_radius_um=67.0)
    >>> out["method"], len(out["ci95"])
    ('outline_fit', 2)
    """
    t = np.asarray(time_s, dtype=float)
    R = np.asarray(radius_um, dtype=float)
    v = shrink_velocity(t, R, window=window)
    R0 = v["R_wet_um"]
    D = D_wet_cm2_s * 1e8                     # um^2/s
    e = -float(eps_dry(S, delta_wet))
    vd = S**-3.0
    notes = []
    out = {"shrink_velocity": v}
    k = R0 / ((1 - vd) * e * D)               # Materials and Methods: v_wet = Bi (1 - V_dry)(-eps_dry) D_wet / R_wet
    out["paper_formula"] = {"Bi": v["v_um_s"] * k, "Bi_low": v["v_low"] * k, "Bi_high": v["v_high"] * k,
                            "formula": "v_wet = Bi (1 - V_dry)(-eps_dry) D_wet / R_wet (Materials and Methods)"}
    kc = R0 / (2 * e * D)                     # eqn:analyticalur: v = 2 Bi_c (-eps_dry) D_wet / R_pack
    bc = v["v_um_s"] * kc
    out["continuum_velocity"] = {"Bi": float(biot_continuum_to_dem(max(bc, 0.0), S, delta_wet)), "Bi_continuum": bc,
                                 "Bi_continuum_low": v["v_low"] * kc, "Bi_continuum_high": v["v_high"] * kc}
    out.update({"Bi": None, "ci95": None, "method": None, "fit_quality": None, "Bi_continuum": None})
    if fit:
        if bead_radius_um is None:
            bead_radius_um = _DEFAULT_BEAD_UM
            notes.append("no bead_radius_um: the outline model assumed 67 um (sephadex-g50f); pass the measured one")
        try:
            f = fit_outline(t, R, S=S, delta_wet=delta_wet, D_wet_cm2_s=D_wet_cm2_s, bead_radius_um=bead_radius_um,
                            tau_fit=tau_fit, t_wet_s=t_wet_s, dem_surrogate=dem_surrogate)
        except ParameterError as exc:
            notes.append(f"no designated Bi: {exc}")
        else:
            K = f["model"]["K"]
            out.update({"Bi": f["Bi"], "ci95": f["ci95"], "method": "outline_fit",
                        "method_description": "fit of the DEM's continuum limit with the edge beads as one ring, "
                                              "the tip outline of the edge beads and the DEM-surrogate correction "
                                              "(labkit.inference.outline)",
                        "fit_quality": f["fit_quality"], "Bi_continuum": f["Bi"] * K,
                        "R_outline_wet_um": f["R_outline_wet_um"], "model": f["model"], "curve": f["curve"]})
            if not f["fit_quality"]["good"]:
                notes.append("the outline fit is poor (see fit_quality): treat Bi with care")
            if not f["model"]["dem_surrogate"]:
                notes.append("outline model without the DEM-surrogate correction (S, delta_wet outside its table, "
                             "or dem_surrogate=False): the continuum limit, 1.1-2.4 times high at delta_wet = 0.35")
            elif min(abs(f["model"].get("M", 187) / m - 1) for m in (91, 187)) > 0.1:
                notes.append(f"the DEM-surrogate correction is tabulated for disks of 91 and 187 beads, not this "
                             f"packing's {f['model']['M']}: on held-out DEM disks of 127 and 397 beads Bi was within "
                             "25 % except in deep RC (Bi = 30: 0.57-0.68 of the DEM's; docs/biot.md)")
    out["notes"] = notes
    return out


class BiotTracker:
    """The designated Bi updated frame by frame, for a running experiment (``labkit watch``).

    Frames are added one at a time; :meth:`estimate` fits the frames up to
    ``tau_fit`` (default :data:`TAU_EARLY`, before any crack is seen) and returns
    the ``summary["biot"]`` block of :func:`biot_estimates` (with ``Bi = None``
    and a note until 4 frames are in the window). The model table is cached, so
    an update costs milliseconds once the first one has built it.

    Parameters
    ----------
    S, delta_wet, D_wet_cm2_s, bead_radius_um
        As in :func:`biot_estimates`.
    tau_fit : float
        Fit window, DEM tau.

    Examples
    --------
    >>> import numpy as np
    >>> tr = BiotTracker(S=1.4, delta_wet=0.22, D_wet_cm2_s=8.6e-7, bead_radius_um=67.0)
    >>> for k in range(12):
    ...     tr.add(85.3 * k, 862.0 - 2.0 * np.sqrt(k))
    >>> tr.n_frames, tr.estimate()["method"]
    (12, 'outline_fit')
    """

    def __init__(self, *, S, delta_wet, D_wet_cm2_s, bead_radius_um=None, tau_fit=TAU_EARLY):
        self.kw = dict(S=S, delta_wet=delta_wet, D_wet_cm2_s=D_wet_cm2_s, bead_radius_um=bead_radius_um,
                       tau_fit=tau_fit)
        self.time_s: list[float] = []
        self.radius_um: list[float] = []

    @property
    def n_frames(self) -> int:
        return len(self.time_s)

    def add(self, time_s: float, radius_um: float) -> None:
        """Add one frame (time in s, outline radius in um; NaN for a frame that failed)."""
        self.time_s.append(float(time_s))
        self.radius_um.append(float(radius_um))

    def estimate(self) -> dict:
        """The current ``summary["biot"]`` block (see :func:`biot_estimates`)."""
        t = np.asarray(self.time_s)
        R = np.asarray(self.radius_um)
        if np.count_nonzero(np.isfinite(R)) < 3:
            return {"Bi": None, "ci95": None, "method": None, "notes": [f"{self.n_frames} frames: waiting for 3"]}
        return biot_estimates(t, R, **self.kw)
