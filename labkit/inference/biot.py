"""Biot number from the packing's shrinkage R(t) (Materials and Methods; READINGS, open questions).

Three estimates, each reported as labkit's public (the paper's, the DEM's) Bi
and, where it is defined there, as the continuum's:

* ``paper_formula``: the Materials-and-Methods relation
  ``v_wet = Bi (1 - V_hat_dry)(-eps_dry) D_wet / R_wet`` solved for Bi (taken as
  the paper's Bi, as the paper does);
* ``continuum_velocity``: the continuum model's initial edge velocity
  ``v = 2 Bi_c (-eps_dry) D_wet / R_pack`` (``eqn:analyticalur``) solved for
  ``Bi_c``, converted to the public Bi by ``labkit.params.biot_continuum_to_dem``;
* ``continuum_fit``: a least-squares fit of ``R_wet continuum.packing_radius`` to
  ``R(t)`` giving ``Bi_c``, ``D_wet`` and ``R_wet`` jointly (t measured from the
  first frame, taken as the wet state).

The shrink velocity is a robust (Theil-Sen) line through the early part of
R(t), with its 95 % confidence interval.

This module sits above :mod:`labkit.measure` and :mod:`labkit.models`: the
fit needs the continuum model, imported inside :func:`biot_estimates`.
"""

from __future__ import annotations

import numpy as np

from labkit.errors import ParameterError
from labkit.params import biot_continuum_to_dem, eps_dry

__all__ = ["shrink_velocity", "biot_estimates"]


def shrink_velocity(time_s, radius_um, *, window=None, early_fraction=0.25):
    """Early shrink velocity ``-dR/dt`` (um/s) by a Theil-Sen line, with a 95 % interval.

    ``window = (t0, t1)`` in s, or automatic: from the first frame until the
    radius has lost ``early_fraction`` of its total loss. Returns a dict with
    ``v_um_s``, ``v_low``, ``v_high``, ``window_s``, ``R_wet_um`` (the line at t0).
    """
    from scipy.stats import theilslopes

    t = np.asarray(time_s, dtype=float)
    R = np.asarray(radius_um, dtype=float)
    ok = np.isfinite(t) & np.isfinite(R)
    t, R = t[ok], R[ok]
    if len(t) < 3:
        raise ParameterError("need at least 3 frames with a measured radius to fit a shrink velocity.")
    if window is None:
        drop = R[0] - np.min(R)
        if drop <= 0:
            end = len(t)
        else:
            end = int(np.argmax(R[0] - R >= early_fraction * drop)) + 1
        end = max(end, min(len(t), 4))
        sel = slice(0, end)
    else:
        sel = (t >= window[0]) & (t <= window[1])
        if np.count_nonzero(sel) < 3:
            raise ParameterError(f"the shrink-velocity window {window} s holds fewer than 3 frames; widen it.")
    slope, inter, lo, hi = theilslopes(R[sel], t[sel], 0.95)
    ts = t[sel]
    return {"v_um_s": float(-slope), "v_low": float(-hi), "v_high": float(-lo),
            "window_s": [float(ts[0]), float(ts[-1])], "R_wet_um": float(inter + slope * ts[0])}


def biot_estimates(time_s, radius_um, *, S, delta_wet, D_wet_cm2_s, window=None, fit=True):
    """All Biot-number estimates from R(t) (um against s); see the module docstring."""
    from scipy.optimize import least_squares

    from labkit.models import continuum

    v = shrink_velocity(time_s, radius_um, window=window)
    R0 = v["R_wet_um"]
    D = D_wet_cm2_s * 1e8                     # um^2/s
    e = -float(eps_dry(S, delta_wet))
    vd = S**-3.0
    out = {"shrink_velocity": v}

    def both(bi_p=None, bi_c=None):
        if bi_p is None:
            bi_p = float(biot_continuum_to_dem(max(bi_c, 0.0), S, delta_wet))
        return {"Bi": bi_p, "Bi_continuum": bi_c}

    k = R0 / ((1 - vd) * e * D)
    out["paper_formula"] = {**both(bi_p=v["v_um_s"] * k), "Bi_low": v["v_low"] * k, "Bi_high": v["v_high"] * k}
    kc = R0 / (2 * e * D)
    bc = v["v_um_s"] * kc
    out["continuum_velocity"] = {**both(bi_c=bc), "Bi_continuum_low": v["v_low"] * kc,
                                 "Bi_continuum_high": v["v_high"] * kc}
    if fit:
        t = np.asarray(time_s, dtype=float)
        t = t - t[np.isfinite(t)][0]
        R = np.asarray(radius_um, dtype=float) / R0
        ok = np.isfinite(R) & (t >= 0)

        def resid(p):
            bi, d, r0 = np.exp(p)
            tau = d * t[ok] / (R0 * r0) ** 2
            return r0 * np.asarray(continuum.packing_radius(tau, bi, S, delta_wet)) - R[ok]

        best = None
        for bi0 in (max(bc, 1e-3), 3 * max(bc, 1e-3), 10 * max(bc, 1e-3)):   # starts: the velocity underestimates
            x0 = np.log([bi0, D, 1.0])
            try:
                res = least_squares(resid, x0, bounds=(np.log([1e-3, D * 1e-4, 0.8]), np.log([1e4, D * 1e4, 1.2])),
                                    x_scale=[1.0, 1.0, 0.01])
            except ValueError:
                continue
            if best is None or res.cost < best.cost:
                best = res
        if best is not None:
            J = best.jac
            dof = max(1, ok.sum() - 3)
            cov = np.linalg.pinv(J.T @ J) * (2 * best.cost / dof)
            sd = np.sqrt(np.diag(cov))
            bi_c, d_fit, r0 = np.exp(best.x)
            out["continuum_fit"] = {**both(bi_c=float(bi_c)), "Bi_continuum_rel_sd": float(sd[0]),
                                    "D_wet_cm2_s": float(d_fit * 1e-8), "D_wet_rel_sd": float(sd[1]),
                                    "R_wet_um": float(r0 * R0), "rms": float(np.sqrt(2 * best.cost / ok.sum()))}
        else:
            out["continuum_fit"] = {"error": "the fit did not converge from any start"}
    return out
