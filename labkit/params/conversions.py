"""The DEM and the continuum model: Biot numbers and times (docs/physics.md section 10).

The DEM (``eqn:discreteboundaryflow``, ``eqn:discretetransportvol``), the measured
Biot number of an experiment and the criteria share one Biot number, the
paper's; the continuum series (``eqn:bc``) uses another, and a different time
scale. These functions convert between the two.
"""

from __future__ import annotations

import math

import numpy as np

from labkit._validate import checked, scalar_or_array
from labkit.params.state import biot_number_continuum, eps_dry
from labkit.params.validation import check_Bi, check_delta_wet, params_doc

__all__ = [
    "dem_diffusivity_factor",
    "flat_edge_exposure",
    "biot_dem_to_continuum",
    "biot_continuum_to_dem",
    "tau_dem_to_continuum",
    "tau_continuum_to_dem",
    "biot_number",
]


@params_doc
def dem_diffusivity_factor(delta_wet):
    """Effective diffusivity of the DEM's Darcy law over ``D_wet`` at the wet state, ``c_D``.

    On a hexagonal monolayer (spacing ``l = 2 - delta_wet``) a Taylor expansion of
    ``eqn:discretetransportvol`` over the six neighbours gives
    ``(9/8) a_hat^2 l_hat D_wet`` with ``a_hat^2 = delta_wet / 2``
    (``eqn:capbridgeradius``): ``c_D = (9/16) delta_wet (2 - delta_wet)``,
    0.325 at ``delta_wet = 0.35`` (READINGS, open questions). DEM time converts
    as ``tau_continuum = c_D tau_DEM``.

    {params: delta_wet}

    {returns: float or ndarray | ``c_D``, dimensionless.}

    {raises}

    {refs: eqn:discretetransportvol, eqn:capbridgeradius; docs/physics.md 10}

    {examples}
    >>> round(dem_diffusivity_factor(0.35), 4)
    0.3248
    """
    d = check_delta_wet(delta_wet)
    return scalar_or_array(9.0 / 16.0 * d * (2.0 - d))  # eqn:discretetransportvol, docs/physics.md 10


@params_doc
def flat_edge_exposure(delta_wet):
    """Line-of-sight exposure of a bead on a straight edge of a hexagonal monolayer.

    Seen from its centre the packing hides the lower half-plane and each row
    neighbour (at ``l = 2 - delta_wet``) a further ``asin(1/l)``:
    ``omega = (pi - 2 asin(1 / l)) / (2 pi)`` (READINGS 2), 1/3 for touching beads.

    {params: delta_wet}

    {returns: float or ndarray | ``omega``, a fraction of the full angle.}

    {raises}

    {refs: eqn:discreteboundaryflow; READINGS 2}

    {examples}
    >>> round(flat_edge_exposure(0.35), 4)
    0.2927
    """
    d = check_delta_wet(delta_wet)
    # READINGS 2: omega = (2 pi - alpha) / (2 pi) with alpha = pi + 2 asin(1 / l)
    return scalar_or_array((math.pi - 2.0 * np.arcsin(1.0 / (2.0 - d))) / (2.0 * math.pi))


def _biot_factor(S, delta_wet, edge_exposure):
    d = check_delta_wet(delta_wet)
    om = flat_edge_exposure(d) if edge_exposure is None else checked(
        "edge_exposure", edge_exposure, lo=0.0, hi=1.0, lo_open=True,
        fix="It is the mean exposure of the edge beads per lattice spacing of perimeter, about 0.3.")
    e = np.asarray(eps_dry(S, d))
    # Bi_c = (3 sqrt(3) / 2) l omega_e (1 - delta/2)^2 (-eps_dry) Bi_DEM / c_D  (docs/physics.md 10)
    return 1.5 * math.sqrt(3.0) * (2.0 - d) * om * (1.0 - d / 2.0) ** 2 * (-e) / np.asarray(dem_diffusivity_factor(d))


@params_doc
def biot_dem_to_continuum(Bi, S, delta_wet, *, edge_exposure=None):
    """Continuum Biot number (``eqn:bc``) of the DEM's continuum limit, ``Bi_c = K Bi``.

    ``K = (3 sqrt(3)/2) l omega_e (1 - delta_wet/2)^2 (-eps_dry) / c_D``, from
    matching the DEM evaporation law (``eqn:discreteboundaryflow``, one edge bead
    per spacing ``l`` of perimeter) to the flux ``Bi_c psi`` of the continuum
    with the DEM's diffusivity ``c_D`` (:func:`dem_diffusivity_factor`). 0 where
    ``eps_dry >= 0`` (below ``S_NC`` only).

    {params: }
    Bi : float or ndarray
        The paper's (the DEM's) Biot number, >= 0.
    {entries: S, delta_wet}
    edge_exposure : float or ndarray, optional
        Mean exposure ``omega_e`` of the edge beads; the flat-edge value
        (:func:`flat_edge_exposure`, the large-packing limit) by default. A DEM
        run reports its own (``DEMResult.inputs["edge_exposure"]``).

    {returns: Bi_c}

    {raises: Bi, S, delta_wet, edge_exposure}

    {refs: eqn:discreteboundaryflow, eqn:bc; docs/physics.md 10}

    {examples}
    >>> round(biot_dem_to_continuum(biot_continuum_to_dem(8.0, 1.3, 0.35), 1.3, 0.35), 12)
    8.0
    """
    Bi = check_Bi(Bi)
    K = _biot_factor(S, delta_wet, edge_exposure)
    with np.errstate(invalid="ignore"):
        return scalar_or_array(np.where(K > 0, Bi * np.where(K > 0, K, 0.0), 0.0))  # docs/physics.md 10


@params_doc
def biot_continuum_to_dem(Bi_continuum, S, delta_wet, *, edge_exposure=None):
    """The paper's (the DEM's) Biot number of a continuum Biot number, ``Bi = Bi_c / K``.

    Inverse of :func:`biot_dem_to_continuum`; infinite where ``eps_dry >= 0``.

    {params: }
    Bi_continuum : float or ndarray
        Continuum Biot number ``h R_pack / D_wet`` (``eqn:bc``), >= 0.
    S : float or ndarray
        Shrink ratio, > 1.
    delta_wet : float or ndarray
        Wet precompression, in (0, 2).
    edge_exposure : float or ndarray, optional
        As in :func:`biot_dem_to_continuum`.

    {returns: float or ndarray | The paper's Bi.}

    {raises: If an input is out of range.}

    {refs: eqn:bc, eqn:discreteboundaryflow; docs/physics.md 10}

    {examples}
    >>> round(biot_continuum_to_dem(8.372, 1.3, 0.35), 1)
    30.7
    """
    Bi = check_Bi(Bi_continuum, name="Bi_continuum")
    K = _biot_factor(S, delta_wet, edge_exposure)
    with np.errstate(divide="ignore", invalid="ignore"):
        return scalar_or_array(np.where(K > 0, Bi / np.where(K > 0, K, 1.0), np.inf))  # docs/physics.md 10


@params_doc
def tau_dem_to_continuum(tau, delta_wet):
    """Continuum time of a DEM time, ``tau_continuum = c_D tau_DEM`` (:func:`dem_diffusivity_factor`).

    {params: }
    tau : float or ndarray
        DEM time ``D_wet t / R_pack^2``.
    {entries: delta_wet}

    {returns: float or ndarray | The continuum's ``tau``.}

    {raises: delta_wet}

    References
    ----------
    docs/physics.md 10 (the continuum limit of ``eqn:discretetransportvol``).

    {examples}
    >>> round(tau_dem_to_continuum(1.0, 0.35), 4)
    0.3248
    """
    return scalar_or_array(np.asarray(tau, dtype=float) * np.asarray(dem_diffusivity_factor(delta_wet)))


@params_doc
def tau_continuum_to_dem(tau, delta_wet):
    """DEM time of a continuum time, ``tau_DEM = tau_continuum / c_D``.

    {params: }
    tau : float or ndarray
        Continuum time (the Fourier number of :func:`labkit.models.continuum.water_content`).
    {entries: delta_wet}

    {returns: tau_DEM}

    {raises: delta_wet}

    See Also
    --------
    tau_dem_to_continuum : the inverse.

    {refs: eqn:discretetransportvol; docs/physics.md 10}

    {examples}
    >>> round(tau_continuum_to_dem(tau_dem_to_continuum(2.0, 0.3), 0.3), 12)
    2.0
    """
    return scalar_or_array(np.asarray(tau, dtype=float) / np.asarray(dem_diffusivity_factor(delta_wet)))


@params_doc
def biot_number(h_um_s, packing_radius_um, D_wet_cm2_s, S, delta_wet):
    """labkit's public (the paper's, the DEM's) Biot number from a mass-transfer coefficient.

    A packing with mass-transfer coefficient ``h`` and diffusivity ``D_wet`` has the
    continuum Biot number ``h R_pack / D_wet`` (``eqn:bc``). The DEM whose
    continuum limit behaves the same has ``Bi = Bi_continuum / K``
    (:func:`biot_continuum_to_dem`). This is the Biot number that the criteria
    constants were fitted to (Fig. 4, Fig. 5c). Infinite where
    ``eps_dry >= 0`` (possible only below ``S_NC``, where the regime is NC
    whatever Bi).

    {params: h_um_s, packing_radius_um, D_wet_cm2_s, S, delta_wet}

    {returns: float or ndarray | The paper's Bi.}

    {raises}

    {refs: eqn:bc, eqn:discreteboundaryflow; docs/physics.md 8, 10}

    {examples}
    >>> round(biot_number(0.9, 800.0, 8.6e-7, 1.3, 0.35), 1)
    30.7
    """
    bc = np.asarray(biot_number_continuum(h_um_s, packing_radius_um, D_wet_cm2_s))  # eqn:bc
    return biot_continuum_to_dem(bc, S, delta_wet)
