"""Calculators for the bench measurements of Materials and Methods (friction, precompression)."""

from __future__ import annotations

import math

import numpy as np

from labkit._validate import checked, scalar_or_array
from labkit.errors import ParameterError
from labkit.params.state import GAMMA_WATER_N_M
from labkit.params.validation import check_gamma_n_m, check_R_wet_um, params_doc

__all__ = ["friction_from_tilt", "precompression_from_bridges"]


@params_doc
def friction_from_tilt(mass_g, angle_deg, contact_area_mm2, bead_radius_um, *, gamma_n_m=GAMMA_WATER_N_M):
    """Bead friction threshold ``F_fr_hat`` from a tilt test (Materials and Methods, "Friction measurement").

    The static friction force at the onset of sliding is ``m g sin(angle)``;
    divided by the number of beads on the contact area, ``A / (2 sqrt(3) R^2)``
    (hexagonal close packing), and by ``2 pi gamma R``.

    {params: }
    mass_g : float or ndarray
        Mass of the sliding packing, g.
    angle_deg : float or ndarray
        Tilt angle at the onset of sliding, degrees, in [0, 90).
    contact_area_mm2 : float or ndarray
        Contact area of the packing, mm^2.
    bead_radius_um : float or ndarray
        Wet bead radius, um.
    gamma_n_m : float
        Surface tension, N/m.

    {returns: float or ndarray | ``F_fr_hat``, dimensionless.}

    {raises: If an input is out of range.}

    {refs: Materials and Methods ("Friction measurement"); eqn:f}

    {examples}
    >>> round(friction_from_tilt(0.5, 10.0, 100.0, 67.0), 4)
    0.0044
    """
    m = checked("mass_g", mass_g, lo=0.0, lo_open=True, fix="Pass the packing's mass in grams.")
    a = checked("angle_deg", angle_deg, lo=0.0, hi=90.0, hi_open=True,
                fix="Pass the tilt angle at which the packing began to slide, in degrees.")
    A = checked("contact_area_mm2", contact_area_mm2, lo=0.0, lo_open=True, fix="Pass the contact area in mm^2.")
    R = check_R_wet_um(bead_radius_um, name="bead_radius_um")
    g = check_gamma_n_m(gamma_n_m)
    force = m * 1e-3 * 9.80665 * np.sin(np.deg2rad(a))
    # per bead of a hexagonal close packing (area 2 sqrt(3) R^2 each), over 2 pi gamma R; the factors of R and
    # of the area are cancelled first so that no power of a huge or tiny radius overflows
    with np.errstate(over="ignore", invalid="ignore"):
        F = force * math.sqrt(3.0) * R / (math.pi * g * A)   # (2 sqrt3 R^2 / A) / (2 pi g R), um / mm^2 -> 1e0
    if not np.all(np.isfinite(F)):
        raise ParameterError(f"the tilt test gives a friction threshold that is not a finite number (mass_g "
                             f"{mass_g!r}, contact_area_mm2 {contact_area_mm2!r}, bead_radius_um {bead_radius_um!r});"
                             " check the units: g, mm^2 and um.")
    return scalar_or_array(F)


@params_doc
def precompression_from_bridges(bridge_lengths_um, bead_radius_um):
    """``delta_wet`` from measured bridge lengths ``2a`` (``eqn:capbridgeradius``).

    ``a = sqrt(delta R_bar)`` with ``R_bar = R / 2`` for identical beads, so
    ``delta_hat = 2 (a / R)^2``.

    {params: }
    bridge_lengths_um : float or array_like, shape (n,)
        Measured lengths ``2a`` of the lines between touching beads, um.
    bead_radius_um : float
        Wet bead radius, um.

    Returns
    -------
    mean : float
        Mean ``delta_wet`` over the bridges.
    std : float
        Its sample standard deviation (ddof 1; 0 for one bridge).
    values : ndarray, shape (n,)
        ``delta_wet`` of each bridge.

    {raises: If there is no length, a length or the radius is not positive, or delta_wet is outside (0, 2).}

    {refs: eqn:capbridgeradius; Materials and Methods}

    {examples}
    >>> mean, std, _ = precompression_from_bridges([56.0, 56.0], 67.0)
    >>> round(mean, 4), std
    (0.3493, 0.0)
    """
    L = checked("bridge_lengths_um", bridge_lengths_um, lo=0.0, lo_open=True,
                fix="Pass the measured lengths 2a of the lines between beads, in um.")
    R = float(check_R_wet_um(bead_radius_um, name="bead_radius_um"))
    L = np.atleast_1d(L)
    if L.size == 0:
        raise ParameterError("bridge_lengths_um is empty: give at least one measured bridge length 2a, in um.")
    with np.errstate(over="ignore"):
        vals = 2.0 * (L / 2.0 / R) ** 2  # eqn:capbridgeradius
    bad = ~(np.isfinite(vals) & (vals > 0) & (vals < 2.0))
    if bad.any():
        raise ParameterError(f"bridge_lengths_um: {L[bad][0]:g} um gives delta_wet = {vals[bad][0]:.3g}, outside "
                             f"(0, 2) for beads of {R:g} um (a bridge 2a is shorter than 2 sqrt(2) R = "
                             f"{2 * np.sqrt(2) * R:.4g} um); check the lengths and the bead radius.")
    return float(vals.mean()), float(vals.std(ddof=1)) if vals.size > 1 else 0.0, vals
