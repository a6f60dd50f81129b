"""Swelling (or drying) fits of single beads: R_dry, R_wet, D and t0 (Materials and Methods).

A bead's volume follows diffusion into (or out of) a sphere with a Dirichlet
boundary:

    V(t) = V_dry + (V_wet - V_dry) F(D (t - t0) / R_wet^2)                 (swelling)
    V(t) = V_wet - (V_wet - V_dry) F(D (t - t0) / R_wet^2)                 (drying)
    F(x) = 1 - (6 / pi^2) sum_n exp(-n^2 pi^2 x) / n^2,    F = 0 for x <= 0

(Crank, *The Mathematics of Diffusion*, eq. 6.20). For ``x < 0.05`` the series
converges slowly and the short-time form ``F = 6 sqrt(x / pi) - 3 x`` is used
(its error there is below 1e-10; tested against the series with 10^5 terms).
The fit is least squares on the radius ``R = (3 V / 4 pi)^(1/3)``; one-sigma
uncertainties come from the Jacobian. ``S = R_wet / R_dry``.
"""

from __future__ import annotations

import numpy as np

from labkit.errors import ParameterError

__all__ = ["sphere_uptake", "swelling_radius", "fit_swelling"]

_N = np.arange(1, 201)


def sphere_uptake(x):
    """Fractional uptake ``F(x)`` of a sphere with a Dirichlet boundary (see the module docstring)."""
    x = np.asarray(x, dtype=float)
    out = np.zeros_like(x)
    small = (x > 0) & (x < 0.05)
    out[small] = 6 * np.sqrt(x[small] / np.pi) - 3 * x[small]
    big = x >= 0.05
    xb = x[big]
    out[big] = 1 - 6 / np.pi**2 * np.sum(np.exp(-np.multiply.outer(xb, _N**2) * np.pi**2) / _N**2, axis=-1)
    return out


def swelling_radius(t, R_dry, R_wet, D, t0, swelling=True):
    """A bead's radius at times ``t`` when its volume follows sphere diffusion (see the module docstring).

    Parameters
    ----------
    t : (N,) array_like
        Times, s.
    R_dry, R_wet : float
        Dry and wet radii, um.
    D : float
        Diffusivity, um^2/s.
    t0 : float
        Start of the uptake (or loss), s.
    swelling : bool
        Swelling (dry to wet) or drying (wet to dry).

    Returns
    -------
    (N,) ndarray
        Radii, um: ``R_dry`` before ``t0`` and tending to ``R_wet`` (swelling).

    Examples
    --------
    >>> r = swelling_radius(np.array([0.0, 1e6]), 10.0, 13.0, 50.0, 1.0)
    >>> [round(float(v), 6) for v in r]
    [10.0, 13.0]
    """
    F = sphere_uptake(D * (np.asarray(t, dtype=float) - t0) / R_wet**2)
    vd, vw = R_dry**3, R_wet**3
    V = vd + (vw - vd) * F if swelling else vw - (vw - vd) * F
    return np.cbrt(V)


def fit_swelling(time_s, radius_um, *, direction="auto", max_rel_sd=0.3, max_rmse_frac=0.02):
    """Fit one bead's radius history; returns a dict of parameters, uncertainties and a ``good`` flag.

    Parameters
    ----------
    time_s, radius_um : array_like
        The bead's track.
    direction : {"auto", "swelling", "drying"}
    max_rel_sd, max_rmse_frac : float
        A fit is flagged poor (``good = False``) when D's relative standard
        error exceeds ``max_rel_sd``, the rms residual exceeds both ``max_rmse_frac``
        of the radius change and twice the track's own noise (the robust standard
        deviation of its frame-to-frame differences over sqrt 2: a misfit, not the
        measurement's scatter), R_dry or R_wet lies outside the measured radii by more
        than three times that noise (an end state extrapolated, not observed) or
        differ by less, R_wet comes out below R_dry (S < 1: the bounds allow it, so that
        such a fit is seen and flagged rather than forced), a parameter sits at its bound,
        the change is faster than the frames (``0.13 R_wet^2 / D``, the least time its
        10-90 % takes, under half a frame interval: D not resolved), or fewer than 6 frames
        are available. A poor fit keeps its parameters (for
        diagnosis); only good fits enter `labkit.size_beads`' summary.
    """
    from scipy.optimize import least_squares
    from scipy.stats import median_abs_deviation

    from labkit._validate import frame_series

    t, R = frame_series(time_s, radius_um)
    ok = np.isfinite(t) & np.isfinite(R)
    t, R = t[ok], R[ok]
    base = {"R_dry_um": np.nan, "R_wet_um": np.nan, "S": np.nan, "D_wet_cm2_s": np.nan, "t0_s": np.nan,
            "rmse_um": np.nan, "n_frames": len(t), "good": False, "reason": ""}
    if len(t) < 6:
        return {**base, "reason": "fewer than 6 frames"}
    if direction == "auto":
        direction = "swelling" if np.median(R[-3:]) > np.median(R[:3]) else "drying"
    if direction not in ("swelling", "drying"):
        raise ParameterError(f"direction must be 'auto', 'swelling' or 'drying', got {direction!r}.")
    sw = direction == "swelling"
    r_lo, r_hi = (np.min(R), np.max(R))
    span = t[-1] - t[0]
    if r_hi - r_lo <= 0 or span <= 0:
        return {**base, "reason": "no change in radius"}
    # initial guesses: t0 where the radius starts to change (5 % of the change), D from the
    # time from there to half of the change (F(x) = 1/2 at x = 0.0306)
    change = np.abs(R - np.median(R[:3]))
    t_start = t[np.argmax(change >= 0.05 * (r_hi - r_lo))]
    half = t[np.argmax(change >= 0.5 * (r_hi - r_lo))] - t_start
    D0 = 0.0306 * r_hi**2 / max(half, span / 200)
    x0 = np.array([r_lo, r_hi, D0, t_start - 0.1 * max(half, span / 200)])
    lo = np.array([0.3 * r_lo, 0.95 * r_lo, D0 * 1e-3, t[0] - span])
    hi = np.array([1.05 * r_hi, 3.0 * r_hi, D0 * 1e3, t[0] + 0.5 * span])
    x0 = np.clip(x0, lo + 1e-9 * np.abs(lo), hi - 1e-9 * np.abs(hi))
    scale = np.array([r_hi, r_hi, D0, span])

    def resid(p):
        return swelling_radius(t, p[0], p[1], p[2], p[3], sw) - R

    res = least_squares(resid, x0, bounds=(lo, hi), x_scale=scale)
    dof = max(1, len(t) - 4)
    s2 = 2 * res.cost / dof
    try:
        cov = np.linalg.inv(res.jac.T @ res.jac) * s2
        sd = np.sqrt(np.clip(np.diag(cov), 0, None))
    except np.linalg.LinAlgError:
        sd = np.full(4, np.inf)
    R_dry, R_wet, D, t0 = res.x
    rmse = float(np.sqrt(np.mean(res.fun**2)))
    at_bound = np.any(np.isclose(res.x, lo, rtol=1e-6) | np.isclose(res.x, hi, rtol=1e-6))
    reasons = []
    if sd[2] / D > max_rel_sd:
        rel = 100 * sd[2] / D
        reasons.append(f"D uncertain ({rel:.0f} %)" if rel < 1000 else "D uncertain (over 1000 %)")
    # a residual is large when it exceeds both max_rmse_frac of the radius change and twice the track's own noise (the
    # robust spread of its frame-to-frame differences over sqrt 2, which the uptake's slow change hardly moves): on
    # touching beads the radius scatters by 0.25 px a frame, while 2 % of a change from 14 to 18 px is 0.08 px
    dR = np.diff(R)
    noise = float(median_abs_deviation(dR, scale="normal")) / np.sqrt(2) if len(dR) >= 5 else 0.0
    if rmse > max(max_rmse_frac * (R_wet - R_dry), 2.0 * noise):
        reasons.append("large residual")
    # both end states must be seen, not extrapolated: a static bead with one outlying frame otherwise "swells" from
    # a dry radius below every radius it was measured at (the disc video: S = 1.18 on radii of 51.7-54.0 px)
    tol = 3.0 * max(noise, 1e-3 * r_hi)
    if min(R_dry, R_wet) < r_lo - tol or max(R_dry, R_wet) > r_hi + tol:
        reasons.append("end state not observed")
    if abs(R_wet - R_dry) < tol:                                     # a "change" within the noise
        reasons.append("no change beyond the noise")
    elif R_wet < R_dry:                                              # S = R_wet / R_dry < 1: not a swelling bead
        reasons.append("R_wet below R_dry")
    if at_bound:
        reasons.append("parameter at a bound")
    # the change must be resolved in time: 10 to 90 % of the radius change takes 0.13-0.18 R_wet^2 / D for S = 2 to
    # 1.02 (swelling_radius, solved numerically); where even 0.13 R_wet^2 / D is under half a frame interval, the
    # change can fall between two frames, and D is not resolved. A static disc whose radius steps by 1 um between two
    # frames of a video "dried" with D = 0.0042 cm^2/s, 200 times water's self-diffusion: 10-90 % of its change in
    # 1.3 ms against frames 33 ms apart (found by a new user's trial). Beads swelling 10-90 % in 2 frames (R_wet 7.8
    # um, D 5 um^2/s, a frame a second: test_small_swelling_beads_are_sized_by_one_method_along_each_track) pass
    if len(t) > 1 and 0.13 * max(R_wet, R_dry) ** 2 / D < 0.5 * np.median(np.diff(t)):
        reasons.append("the change faster than the frames (D not resolved)")
    return {"R_dry_um": float(R_dry), "R_wet_um": float(R_wet), "S": float(R_wet / R_dry),
            "D_wet_cm2_s": float(D * 1e-8), "t0_s": float(t0), "rmse_um": rmse, "n_frames": len(t),
            "R_dry_sd": float(sd[0]), "R_wet_sd": float(sd[1]), "D_rel_sd": float(sd[2] / D), "t0_sd": float(sd[3]),
            "direction": direction, "good": not reasons, "reason": "; ".join(reasons)}
