"""State variables of a packing and the bead-scale quantities they are built from.

Hats: lengths over the wet bead radius ``R_wet``, forces over
``2 pi gamma R_wet``, pressures over ``2 pi gamma / R_wet`` (``sec:scaling``).
"""

from __future__ import annotations

import math

import numpy as np

from labkit._docs import fill_doc
from labkit._validate import checked, scalar_or_array
from labkit.errors import ParameterError
from labkit.params.validation import (
    PARAM_DOC,
    check_D_wet_cm2_s,
    check_delta_wet,
    check_F_fr_hat,
    check_gamma_n_m,
    check_h_um_s,
    check_M,
    check_monolayers,
    check_packing_radius_um,
    check_R_wet_um,
    check_S,
)

__all__ = [
    "NU",
    "GAMMA_WATER_N_M",
    "eps_dry",
    "k_hat_wet",
    "delta_wet_from_modulus",
    "e_hat",
    "effective_modulus_pa",
    "s_nc",
    "f_cap_dry_hat",
    "capillary_force_hat",
    "friction_parameter",
    "biot_number_continuum",
    "monolayer_bead_count",
]

#: Poisson ratio of the beads and of the continuum (``sec:demforces``, READINGS 4-5). The one
#: definition in labkit: the DEM, the finite elements and the Hertz modulus take it from here.
NU = 1.0 / 3.0
#: Surface tension of water at about 21 C used by the paper (Materials and Methods), N/m.
GAMMA_WATER_N_M = 0.072

# the entries of the shared arguments, written once (see labkit._docs)
_PARAMS = {
    **PARAM_DOC,
    "K_wet_pa": ("float or ndarray", "Bulk modulus of a wet bead, Pa, > 0."),
    "gamma_n_m": ("float", "Surface tension, N/m."),
    "M": ("float or ndarray", "Number of beads making up the packing's area (see :func:`monolayer_bead_count`), >= 1."),
    "F_fr_hat": ("float or ndarray", "Static friction threshold of one bead over ``2 pi gamma R_wet`` "
                 "(``labkit friction`` measures it; PTFE: 0.053), >= 0."),
}
_doc = fill_doc(_PARAMS)


def _modulus_inputs(K_wet_pa, R_wet_um, gamma_n_m):
    """The checked ``(K_wet_pa, R_wet_um, gamma_n_m)`` of the two bulk-modulus conversions."""
    K = checked("K_wet_pa", K_wet_pa, lo=0.0, lo_open=True, fix="Pass the wet bulk modulus in Pa.")
    return K, check_R_wet_um(R_wet_um), check_gamma_n_m(gamma_n_m)


@_doc
def eps_dry(S, delta_wet):
    """Shrinkage strain of the dry state, ``eqn:edry``.

    ``eps_dry = (1/S - delta_wet S^(-27/4) / 2) / (1 - delta_wet / 2) - 1``, the
    relative change of the bead's cross-sectional length ``R - delta/2`` between
    the wet and the dry state, with ``delta_dry = delta_wet S^(-27/4)``
    (``eqn:delta``). Negative for every ``S > S_NC``; it may be positive below
    ``S_NC`` (the precompression relaxes faster than the radius shrinks,
    docs/physics.md section 4).

    {params: S, delta_wet}

    {returns: float or ndarray | ``eps_dry`` (dimensionless), broadcast over the inputs.}

    {raises}

    {refs: eqn:edry, eqn:delta}

    {examples}
    >>> round(eps_dry(1.3, 0.35), 4)
    -0.1037
    """
    S = check_S(S)
    d = check_delta_wet(delta_wet)
    out = (1.0 / S - d * S ** (-27.0 / 4.0) / 2.0) / (1.0 - d / 2.0) - 1.0  # eqn:edry
    return scalar_or_array(out)


@_doc
def k_hat_wet(delta_wet):
    """Nondimensional wet bulk modulus ``K_hat_wet = 4 / (3 delta_wet)``, ``eqn:deltawet``.

    {params: delta_wet}

    {returns: float or ndarray | ``K_wet R_wet / (2 pi gamma)``.}

    {raises}

    {refs: eqn:deltawet; READINGS 4}

    {examples}
    >>> round(k_hat_wet(0.35), 4)
    3.8095
    >>> k_hat_wet(np.array([0.5, 2.0 / 3.0])).round(4)
    array([2.6667, 2.    ])
    """
    d = check_delta_wet(delta_wet)
    return scalar_or_array(4.0 / (3.0 * d))  # eqn:deltawet


@_doc
def delta_wet_from_modulus(K_wet_pa, R_wet_um, *, gamma_n_m=GAMMA_WATER_N_M):
    """Wet precompression from the bulk modulus, ``delta_wet = 8 pi gamma / (3 K_wet R_wet)``.

    {params: K_wet_pa, R_wet_um, gamma_n_m}

    {returns: float or ndarray | ``delta_wet``, dimensionless.}

    {raises: If an input is not positive.}

    {refs: eqn:deltawet; READINGS 4}

    {examples}
    >>> round(delta_wet_from_modulus(25e3, 67.0), 3)
    0.36
    """
    K, R, g = _modulus_inputs(K_wet_pa, R_wet_um, gamma_n_m)
    return scalar_or_array(8.0 * math.pi * g / (3.0 * K * R * 1e-6))  # eqn:deltawet


@_doc
def e_hat(delta_wet):
    """Nondimensional effective Young's modulus, ``eqn:effmodulus`` with READINGS 1.

    ``E_hat = E R_wet / (2 pi gamma) = 3 sqrt(6 K_hat_wet) / (32 pi)`` with
    ``K_hat_wet = 4 / (3 delta_wet)``. (The paper writes
    ``E / (2 pi gamma R_wet)``, which has units of 1/m^2; see docs/physics.md.)

    {params: delta_wet}

    {returns: float or ndarray | ``E_hat``, dimensionless.}

    {raises}

    {refs: eqn:effmodulus; READINGS 1}

    {examples}
    >>> round(e_hat(0.35), 4)
    0.1427
    """
    return scalar_or_array(3.0 * np.sqrt(6.0 * np.asarray(k_hat_wet(delta_wet))) / (32.0 * math.pi))  # READINGS 1


@_doc
def effective_modulus_pa(K_wet_pa, R_wet_um, *, gamma_n_m=GAMMA_WATER_N_M):
    """Effective Young's modulus of the packing, ``E = (3/16) sqrt(3 K_wet gamma / (pi R_wet))``.

    {params: K_wet_pa, R_wet_um, gamma_n_m}

    {returns: float or ndarray | ``E`` in Pa.}

    {raises: If an input is not positive.}

    {refs: eqn:effmodulus}

    {examples}
    >>> round(effective_modulus_pa(25e3, 67.0))
    950
    """
    K, R, g = _modulus_inputs(K_wet_pa, R_wet_um, gamma_n_m)
    return scalar_or_array(3.0 / 16.0 * np.sqrt(3.0 * K * g / (math.pi * R * 1e-6)))  # eqn:effmodulus


@_doc
def s_nc(delta_wet):
    """Shrink ratio below which no crack can form, ``S_NC = 1 / (1 - delta_wet / 2)``, ``eqn:Smin``.

    Below it the bead radius shrinks by less than the initial precompression
    ``delta_wet / 2``.

    {params: delta_wet}

    {returns: S_NC}

    {raises}

    {refs: eqn:Smin}

    {examples}
    >>> round(s_nc(0.22), 4)
    1.1236
    """
    d = check_delta_wet(delta_wet)
    return scalar_or_array(1.0 / (1.0 - d / 2.0))  # eqn:Smin


@_doc
def f_cap_dry_hat(S, delta_wet):
    """Capillary force of a bond at the dry state over ``2 pi gamma R_wet``.

    ``eqn:cap`` with ``eqn:capbridgeradius`` for two identical dry beads:
    ``a = sqrt(delta_dry R_dry / 2)``, ``delta_dry = delta_wet S^(-27/4)``,
    ``R_dry = 1/S``, hence ``F_hat_cap,dry = sqrt(delta_wet / 2) S^(-31/8)``.

    {params: S, delta_wet}

    {returns: float or ndarray | ``F_hat_cap,dry``.}

    {raises}

    {refs: eqn:cap, eqn:capbridgeradius, eqn:delta}

    {examples}
    >>> round(f_cap_dry_hat(1.3, 0.35), 4)
    0.1514
    """
    S = check_S(S)
    d = check_delta_wet(delta_wet)
    return scalar_or_array(np.sqrt(d / 2.0) * S ** (-31.0 / 8.0))  # eqn:cap, eqn:capbridgeradius


@_doc
def capillary_force_hat(R_hat_i, R_hat_j, delta_hat_ij):
    """Capillary force ``2 pi a gamma`` of one bond over ``2 pi gamma R_wet``.

    ``F_hat = a_hat = sqrt(delta_hat R_bar)``, ``1 / R_bar = 1 / R_i + 1 / R_j``.

    {params: }
    R_hat_i, R_hat_j : float or ndarray
        Radii of the two beads over ``R_wet``, > 0.
    delta_hat_ij : float or ndarray
        Their precompression over ``R_wet``, >= 0.

    {returns: float or ndarray | The bond's capillary force over ``2 pi gamma R_wet``.}

    {raises: If a radius is not positive or the precompression negative.}

    {refs: eqn:cap, eqn:capbridgeradius}

    {examples}
    >>> round(capillary_force_hat(1.0, 1.0, 0.35), 4)
    0.4183
    """
    Ri = checked("R_hat_i", R_hat_i, lo=0.0, lo_open=True)
    Rj = checked("R_hat_j", R_hat_j, lo=0.0, lo_open=True)
    dij = checked("delta_hat_ij", delta_hat_ij, lo=0.0)
    r_bar = Ri * Rj / (Ri + Rj)
    return scalar_or_array(np.sqrt(dij * r_bar))  # eqn:capbridgeradius


@_doc
def friction_parameter(M, F_fr_hat, H):
    """Packing friction parameter ``f = M^(1/2) F_fr_hat / H``, ``eqn:f``.

    ``H`` has no default: ``f`` scales as ``1 / H`` and the paper gives no ``H``
    for its experiments (issue 16; docs/physics.md).

    {params: M, F_fr_hat, H}

    {returns: float or ndarray | ``f``, dimensionless.}

    {raises}

    {refs: eqn:f}

    {examples}
    >>> round(friction_parameter(187, 0.003, 1), 4)
    0.041
    """
    M = check_M(M)
    F = check_F_fr_hat(F_fr_hat)
    H = check_monolayers(H, name="H")
    return scalar_or_array(np.sqrt(M) * F / H)  # eqn:f


@_doc
def biot_number_continuum(h_um_s, packing_radius_um, D_wet_cm2_s):
    """Biot number of the continuum boundary condition, ``Bi_c = h R_pack / D_wet`` (``eqn:bc``).

    This is the Biot number that :mod:`labkit.models.continuum` takes. The
    criteria and the DEM take the paper's, :func:`labkit.params.biot_number`
    (READINGS, open questions; docs/physics.md sections 8 and 10).

    {params: h_um_s, packing_radius_um, D_wet_cm2_s}

    {returns: float or ndarray | ``Bi_c``, dimensionless.}

    {raises}

    {refs: eqn:bc}

    {examples}
    >>> round(biot_number_continuum(0.9, 800.0, 8.6e-7), 3)
    8.372
    """
    h = check_h_um_s(h_um_s)
    R = check_packing_radius_um(packing_radius_um)
    D = check_D_wet_cm2_s(D_wet_cm2_s)
    return scalar_or_array(h * 1e-6 * R * 1e-6 / (D * 1e-4))  # eqn:bc


@_doc
def monolayer_bead_count(packing_radius_um, bead_radius_um, *, delta_wet=0.0):
    """Number of beads ``M`` in a hexagonal monolayer disk.

    The beads whose centres lie within ``R_pack - R_bead`` of the disk's centre
    on a hexagonal lattice of spacing ``l = 2 R_bead (1 - delta_wet / 2)``,
    estimated by area: ``M = (2 pi / sqrt(3)) ((R_pack - R_bead) / l)^2``. The
    area estimate of a lattice-point count is unbiased; for the paper's DEM disk
    (sites within 7 spacings, exactly 187) it gives 177.7. ``delta_wet = 0``
    (touching beads) is the hexagonal close packing that the paper's friction
    measurement assumes (Materials and Methods).

    {params: packing_radius_um}
    bead_radius_um : float or ndarray
        Wet bead radius, um; smaller than the packing radius.
    delta_wet : float or ndarray
        Precompression setting the lattice spacing, in [0, 2).

    {returns: float or ndarray | ``M`` (at least 1).}

    {raises: If a radius is not positive, or the packing is smaller than a bead.}

    {refs: sec:criteria (M) and Materials and Methods (friction measurement)}

    {examples}
    >>> round(monolayer_bead_count(871.0, 67.0), 1)
    130.6
    """
    Rp = check_packing_radius_um(packing_radius_um)
    Rb = check_R_wet_um(bead_radius_um, name="bead_radius_um")
    d = checked("delta_wet", delta_wet, lo=0.0, hi=2.0, hi_open=True)
    if np.any(Rp <= Rb):
        raise ParameterError(
            "packing_radius_um must exceed bead_radius_um: a packing is at least one bead "
            f"(got packing radius {np.min(Rp):g} um, bead radius {np.max(Rb):g} um)."
        )
    rho = (Rp - Rb) / (2.0 * Rb * (1.0 - d / 2.0))
    return scalar_or_array(np.maximum(2.0 * math.pi / math.sqrt(3.0) * rho**2, 1.0))
