"""State variables and material properties of a drying packing.

Paper symbols map to names as follows (hats: over bead-scale values, lengths
over the wet bead radius ``R_wet``, forces over ``2 pi gamma R_wet``, pressures
over ``2 pi gamma / R_wet``; see ``sec:scaling``):

=====================  ==========================  ============================
paper                  labkit                      equation
=====================  ==========================  ============================
S                      ``S``                       shrink ratio R_wet / R_dry
delta_hat_wet          ``delta_wet``               ``eqn:deltawet``
K_hat_wet              :func:`k_hat_wet`           ``eqn:deltawet``
E_hat                  :func:`e_hat`               ``eqn:effmodulus``, READINGS 1
epsilon_dry            :func:`eps_dry`             ``eqn:edry``
epsilon_s              :func:`shrinkage_strain`    ``eqn:actualshrinkagestrain``
S_NC                   :func:`s_nc`                ``eqn:Smin``
F_hat_cap,dry          :func:`f_cap_dry_hat`       ``eqn:cap``, ``eqn:capbridgeradius``
f                      :func:`friction_parameter`  ``eqn:f``
Bi (public, paper's)    :func:`biot_number`         ``eqn:discreteboundaryflow``
Bi (continuum)         :func:`biot_number_continuum`  ``eqn:bc``
M                      :func:`monolayer_bead_count`  (``sec:criteria``)
=====================  ==========================  ============================

All functions broadcast over array arguments. Inputs are validated: a value out
of range raises :class:`labkit.errors.ParameterError` naming it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

from labkit._validate import checked, scalar_or_array
from labkit.errors import ParameterError

__all__ = [
    "NU",
    "GAMMA_WATER_N_M",
    "Material",
    "MATERIALS",
    "get_material",
    "check_S",
    "check_delta_wet",
    "check_Bi",
    "check_f",
    "eps_dry",
    "k_hat_wet",
    "delta_wet_from_modulus",
    "e_hat",
    "effective_modulus_pa",
    "s_nc",
    "f_cap_dry_hat",
    "capillary_force_hat",
    "friction_parameter",
    "biot_number",
    "biot_number_continuum",
    "biot_dem_to_continuum",
    "biot_continuum_to_dem",
    "tau_dem_to_continuum",
    "tau_continuum_to_dem",
    "dem_diffusivity_factor",
    "flat_edge_exposure",
    "monolayer_bead_count",
    "v_hat_dry",
    "water_content_from_volume",
    "volume_from_water_content",
    "k_hat",
    "permeability_ratio",
    "d_hat",
    "delta_hat",
    "delta_hat_pair",
    "shrinkage_strain",
    "shrinkage_strain_linear",
    "StateVariables",
    "state_variables",
    "friction_from_tilt",
    "precompression_from_bridges",
]

#: Poisson ratio of the beads and of the continuum (``sec:demforces``, READINGS 4-5).
NU = 1.0 / 3.0
#: Surface tension of water at about 21 C used by the paper (Materials and Methods), N/m.
GAMMA_WATER_N_M = 0.072


# --------------------------------------------------------------------------
# validation of the state variables (one place, used by every model)
# --------------------------------------------------------------------------

def check_S(S) -> np.ndarray:
    """Validate the shrink ratio ``S = R_wet / R_dry`` (must exceed 1)."""
    return checked(
        "S", S, lo=1.0, lo_open=True, hi_open=True,
        meaning="S is the shrink ratio R_wet / R_dry of one bead.",
        fix="Measure it with `labkit beads` (swelling fit); S = 1 means the beads do not shrink.",
    )


def check_delta_wet(delta_wet) -> np.ndarray:
    """Validate the wet precompression ``delta_wet`` (must lie in (0, 2))."""
    return checked(
        "delta_wet", delta_wet, lo=0.0, hi=2.0, lo_open=True, hi_open=True,
        meaning="delta_wet is the precompression over the bead radius (eqn:deltawet).",
        fix="Measure it with `labkit precompression`; the paper's Sephadex value is 0.35.",
    )


def check_Bi(Bi, name: str = "Bi") -> np.ndarray:
    """Validate a Biot number (non-negative)."""
    return checked(
        name, Bi, lo=0.0,
        meaning="Bi is the Biot number h R_pack / D_wet (eqn:bc).",
        fix="Pass a non-negative value, or estimate it with `labkit analyze` from the shrink velocity.",
    )


def check_f(f) -> np.ndarray:
    """Validate the friction parameter ``f = M^(1/2) F_fr_hat / H`` (non-negative)."""
    return checked(
        "f", f, lo=0.0, hi_open=True,
        meaning="f = sqrt(M) F_fr_hat / H is the packing friction parameter (eqn:f).",
        fix="Pass a non-negative value; f = 0 means no substrate friction.",
    )


# --------------------------------------------------------------------------
# state variables
# --------------------------------------------------------------------------

def eps_dry(S, delta_wet):
    """Shrinkage strain of the dry state, ``eqn:edry``.

    ``eps_dry = (1/S - delta_wet S^(-27/4) / 2) / (1 - delta_wet / 2) - 1``, the
    relative change of the bead's cross-sectional length ``R - delta/2`` between
    the wet and the dry state, with ``delta_dry = delta_wet S^(-27/4)``
    (``eqn:delta``). Negative for every ``S > S_NC``; it may be positive below
    ``S_NC`` (the precompression relaxes faster than the radius shrinks,
    docs/physics.md section 4).
    """
    S = check_S(S)
    d = check_delta_wet(delta_wet)
    out = (1.0 / S - d * S ** (-27.0 / 4.0) / 2.0) / (1.0 - d / 2.0) - 1.0  # eqn:edry
    return scalar_or_array(out)


def k_hat_wet(delta_wet):
    """Nondimensional wet bulk modulus ``K_hat_wet = 4 / (3 delta_wet)``, ``eqn:deltawet``."""
    d = check_delta_wet(delta_wet)
    return scalar_or_array(4.0 / (3.0 * d))  # eqn:deltawet


def delta_wet_from_modulus(K_wet_pa, R_wet_um, *, gamma_n_m=GAMMA_WATER_N_M):
    """Wet precompression from the bulk modulus, ``eqn:deltawet``.

    ``delta_wet = 8 pi gamma / (3 K_wet R_wet)``.

    Parameters
    ----------
    K_wet_pa : float or ndarray
        Bulk modulus of a wet bead, Pa.
    R_wet_um : float or ndarray
        Wet bead radius, um.
    gamma_n_m : float
        Surface tension, N/m.
    """
    K = checked("K_wet_pa", K_wet_pa, lo=0.0, lo_open=True, fix="Pass the wet bulk modulus in Pa.")
    R = checked("R_wet_um", R_wet_um, lo=0.0, lo_open=True, fix="Pass the wet bead radius in um.")
    g = checked("gamma_n_m", gamma_n_m, lo=0.0, lo_open=True, fix="Water is 0.072 N/m.")
    return scalar_or_array(8.0 * math.pi * g / (3.0 * K * R * 1e-6))  # eqn:deltawet


def e_hat(delta_wet):
    """Nondimensional effective Young's modulus, ``eqn:effmodulus`` with READINGS 1.

    ``E_hat = E R_wet / (2 pi gamma) = 3 sqrt(6 K_hat_wet) / (32 pi)`` with
    ``K_hat_wet = 4 / (3 delta_wet)``. (The paper writes
    ``E / (2 pi gamma R_wet)``, which has units of 1/m^2; see docs/physics.md.)
    """
    return scalar_or_array(3.0 * np.sqrt(6.0 * np.asarray(k_hat_wet(delta_wet))) / (32.0 * math.pi))  # READINGS 1


def effective_modulus_pa(K_wet_pa, R_wet_um, *, gamma_n_m=GAMMA_WATER_N_M):
    """Effective Young's modulus of the packing, Pa, ``eqn:effmodulus``.

    ``E = (3/16) sqrt(3 K_wet gamma / (pi R_wet))``.
    """
    K = checked("K_wet_pa", K_wet_pa, lo=0.0, lo_open=True, fix="Pass the wet bulk modulus in Pa.")
    R = checked("R_wet_um", R_wet_um, lo=0.0, lo_open=True, fix="Pass the wet bead radius in um.")
    g = checked("gamma_n_m", gamma_n_m, lo=0.0, lo_open=True, fix="Water is 0.072 N/m.")
    return scalar_or_array(3.0 / 16.0 * np.sqrt(3.0 * K * g / (math.pi * R * 1e-6)))  # eqn:effmodulus


def s_nc(delta_wet):
    """Shrink ratio below which no crack can form, ``eqn:Smin``.

    ``S_NC = 1 / (1 - delta_wet / 2)``: below it the bead radius shrinks by less
    than the initial precompression ``delta_wet / 2``.
    """
    d = check_delta_wet(delta_wet)
    return scalar_or_array(1.0 / (1.0 - d / 2.0))  # eqn:Smin


def f_cap_dry_hat(S, delta_wet):
    """Capillary force of a bond at the dry state over ``2 pi gamma R_wet``.

    ``eqn:cap`` with ``eqn:capbridgeradius`` for two identical dry beads:
    ``a = sqrt(delta_dry R_dry / 2)``, ``delta_dry = delta_wet S^(-27/4)``,
    ``R_dry = 1/S``, hence ``F_hat_cap,dry = sqrt(delta_wet / 2) S^(-31/8)``.
    """
    S = check_S(S)
    d = check_delta_wet(delta_wet)
    return scalar_or_array(np.sqrt(d / 2.0) * S ** (-31.0 / 8.0))  # eqn:cap, eqn:capbridgeradius


def capillary_force_hat(R_hat_i, R_hat_j, delta_hat_ij):
    """Capillary force ``2 pi a gamma`` over ``2 pi gamma R_wet`` for one bond.

    ``eqn:cap``, ``eqn:capbridgeradius``: ``F_hat = a_hat = sqrt(delta_hat R_bar)``,
    ``1 / R_bar = 1 / R_i + 1 / R_j``.
    """
    Ri = checked("R_hat_i", R_hat_i, lo=0.0, lo_open=True)
    Rj = checked("R_hat_j", R_hat_j, lo=0.0, lo_open=True)
    dij = checked("delta_hat_ij", delta_hat_ij, lo=0.0)
    r_bar = Ri * Rj / (Ri + Rj)
    return scalar_or_array(np.sqrt(dij * r_bar))  # eqn:capbridgeradius


def friction_parameter(M, F_fr_hat, H=1):
    """Packing friction parameter ``f = M^(1/2) F_fr_hat / H``, ``eqn:f``.

    Parameters
    ----------
    M : float or ndarray
        Number of beads making up the packing's area (see
        :func:`monolayer_bead_count`).
    F_fr_hat : float or ndarray
        Static friction threshold of one bead over ``2 pi gamma R_wet``
        (``labkit friction`` measures it; PTFE: 0.053).
    H : float or ndarray
        Number of monolayers (packing height over bead diameter), >= 1.
    """
    M = checked("M", M, lo=1.0, fix="M counts the beads in the packing's area; it is at least 1.")
    F = checked("F_fr_hat", F_fr_hat, lo=0.0, fix="Pass a non-negative friction threshold (PTFE: 0.053).")
    H = checked("H", H, lo=1.0, fix="H is the number of monolayers, at least 1.")
    return scalar_or_array(np.sqrt(M) * F / H)  # eqn:f


def biot_number_continuum(h_um_s, packing_radius_um, D_wet_cm2_s):
    """Biot number of the continuum boundary condition, ``h R_pack / D_wet`` (``eqn:bc``).

    Parameters
    ----------
    h_um_s : float or ndarray
        Mass-transfer coefficient of the periphery, um/s (volumetric flux per
        unit area per unit of ``V_hat - V_hat_dry``).
    packing_radius_um : float or ndarray
        Packing radius at the wet state, um.
    D_wet_cm2_s : float or ndarray
        Poroelastic diffusion coefficient at the wet state, cm^2/s.

    Notes
    -----
    This is the Biot number that :mod:`labkit.models.continuum` takes. The
    criteria and the DEM take the paper's, :func:`biot_number` (READINGS, open
    questions; docs/physics.md section 8).
    """
    h = checked("h_um_s", h_um_s, lo=0.0, fix="Pass the mass-transfer coefficient in um/s.")
    R = checked("packing_radius_um", packing_radius_um, lo=0.0, lo_open=True,
                fix="Pass the packing radius at the wet state in um.")
    D = checked("D_wet_cm2_s", D_wet_cm2_s, lo=0.0, lo_open=True,
                fix="Pass D_wet in cm^2/s (Sephadex G-50F: 8.6e-7).")
    return scalar_or_array(h * 1e-6 * R * 1e-6 / (D * 1e-4))  # eqn:bc


def biot_number(h_um_s, packing_radius_um, D_wet_cm2_s, S, delta_wet):
    """labkit's public (the paper's, the DEM's) Biot number from a mass-transfer coefficient.

    A packing with mass-transfer coefficient ``h`` and diffusivity ``D_wet`` has the
    continuum Biot number ``h R_pack / D_wet`` (``eqn:bc``). The DEM whose
    continuum limit behaves the same has ``Bi = Bi_continuum / K``
    (:func:`biot_continuum_to_dem`). This is the Biot number that the criteria
    constants were fitted to (Fig. 4, Fig. 5c). Infinite where
    ``eps_dry >= 0`` (possible only below ``S_NC``, where the regime is NC
    whatever Bi).

    Parameters
    ----------
    h_um_s, packing_radius_um, D_wet_cm2_s
        As in :func:`biot_number_continuum`.
    S, delta_wet : float or ndarray
        Shrink ratio and wet precompression.
    """
    bc = np.asarray(biot_number_continuum(h_um_s, packing_radius_um, D_wet_cm2_s))
    return biot_continuum_to_dem(bc, S, delta_wet)


# --------------------------------------------------------------------------
# the DEM and the continuum model: Biot numbers and times (docs/physics.md 10)
# --------------------------------------------------------------------------

def dem_diffusivity_factor(delta_wet):
    """Effective diffusivity of the DEM's Darcy law over ``D_wet`` at the wet state.

    On a hexagonal monolayer (spacing ``l = 2 - delta_wet``) a Taylor expansion of
    ``eqn:discretetransportvol`` over the six neighbours gives
    ``(9/8) a_hat^2 l_hat D_wet`` with ``a_hat^2 = delta_wet / 2``
    (``eqn:capbridgeradius``): ``c_D = (9/16) delta_wet (2 - delta_wet)``,
    0.325 at ``delta_wet = 0.35`` (READINGS, open questions). DEM time converts
    as ``tau_continuum = c_D tau_DEM``.
    """
    d = check_delta_wet(delta_wet)
    return scalar_or_array(9.0 / 16.0 * d * (2.0 - d))


def flat_edge_exposure(delta_wet):
    """Line-of-sight exposure of a bead on a straight edge of a hexagonal monolayer.

    Seen from its centre the packing hides the lower half-plane and each row
    neighbour (at ``l = 2 - delta_wet``) a further ``asin(1/l)``:
    ``omega = (pi - 2 asin(1 / l)) / (2 pi)`` (READINGS 2), 1/3 for touching beads.
    """
    d = check_delta_wet(delta_wet)
    return scalar_or_array((math.pi - 2.0 * np.arcsin(1.0 / (2.0 - d))) / (2.0 * math.pi))


def _biot_factor(S, delta_wet, edge_exposure):
    d = check_delta_wet(delta_wet)
    om = flat_edge_exposure(d) if edge_exposure is None else checked(
        "edge_exposure", edge_exposure, lo=0.0, hi=1.0, lo_open=True,
        fix="It is the mean exposure of the edge beads per lattice spacing of perimeter, about 0.3.")
    e = np.asarray(eps_dry(S, d))
    # Bi_c = (3 sqrt(3) / 2) l omega_e (1 - delta/2)^2 (-eps_dry) Bi_DEM / c_D  (docs/physics.md 10)
    return 1.5 * math.sqrt(3.0) * (2.0 - d) * om * (1.0 - d / 2.0) ** 2 * (-e) / np.asarray(dem_diffusivity_factor(d))


def biot_dem_to_continuum(Bi, S, delta_wet, *, edge_exposure=None):
    """Continuum Biot number (``eqn:bc``) of the DEM's continuum limit.

    ``Bi_c = K Bi`` with ``K = (3 sqrt(3)/2) l omega_e (1 - delta_wet/2)^2 (-eps_dry) / c_D``,
    from matching the DEM evaporation law (``eqn:discreteboundaryflow``, one edge
    bead per spacing ``l`` of perimeter) to the flux ``Bi_c psi`` of the
    continuum with the DEM's diffusivity ``c_D`` (:func:`dem_diffusivity_factor`).
    ``omega_e`` is the edge exposure: the flat-edge value
    (:func:`flat_edge_exposure`) by default, the large-packing limit; a DEM run
    reports its own (``DEMResult.inputs["edge_exposure"]``). Checked against
    DEM runs in docs/validation.md.
    """
    Bi = check_Bi(Bi)
    K = _biot_factor(S, delta_wet, edge_exposure)
    with np.errstate(invalid="ignore"):
        return scalar_or_array(np.where(K > 0, Bi * np.where(K > 0, K, 0.0), 0.0))


def biot_continuum_to_dem(Bi_continuum, S, delta_wet, *, edge_exposure=None):
    """Inverse of :func:`biot_dem_to_continuum` (infinite where ``eps_dry >= 0``)."""
    Bi = check_Bi(Bi_continuum, name="Bi_continuum")
    K = _biot_factor(S, delta_wet, edge_exposure)
    with np.errstate(divide="ignore", invalid="ignore"):
        return scalar_or_array(np.where(K > 0, Bi / np.where(K > 0, K, 1.0), np.inf))


def tau_dem_to_continuum(tau, delta_wet):
    """``tau_continuum = c_D tau_DEM`` (:func:`dem_diffusivity_factor`)."""
    return scalar_or_array(np.asarray(tau, dtype=float) * np.asarray(dem_diffusivity_factor(delta_wet)))


def tau_continuum_to_dem(tau, delta_wet):
    """``tau_DEM = tau_continuum / c_D``."""
    return scalar_or_array(np.asarray(tau, dtype=float) / np.asarray(dem_diffusivity_factor(delta_wet)))


def monolayer_bead_count(packing_radius_um, bead_radius_um, *, delta_wet=0.0):
    """Number of beads ``M`` in a hexagonal monolayer disk.

    The beads whose centres lie within ``R_pack - R_bead`` of the disk's centre
    on a hexagonal lattice of spacing ``l = 2 R_bead (1 - delta_wet / 2)``,
    estimated by area: ``M = (2 pi / sqrt(3)) ((R_pack - R_bead) / l)^2``. The
    area estimate of a lattice-point count is unbiased; for the paper's DEM disk
    (sites within 7 spacings, exactly 187) it gives 177.7. ``delta_wet = 0``
    (touching beads) is the hexagonal close packing that the paper's friction
    measurement assumes (Materials and Methods).
    """
    Rp = checked("packing_radius_um", packing_radius_um, lo=0.0, lo_open=True,
                 fix="Pass the packing radius in um.")
    Rb = checked("bead_radius_um", bead_radius_um, lo=0.0, lo_open=True,
                 fix="Pass the wet bead radius in um.")
    d = checked("delta_wet", delta_wet, lo=0.0, hi=2.0, hi_open=True)
    if np.any(Rp <= Rb):
        raise ParameterError(
            "packing_radius_um must exceed bead_radius_um: a packing is at least one bead "
            f"(got packing radius {np.min(Rp):g} um, bead radius {np.max(Rb):g} um)."
        )
    rho = (Rp - Rb) / (2.0 * Rb * (1.0 - d / 2.0))
    return scalar_or_array(np.maximum(2.0 * math.pi / math.sqrt(3.0) * rho**2, 1.0))


# --------------------------------------------------------------------------
# water content and size-dependent properties (sec:scaling)
# --------------------------------------------------------------------------

def v_hat_dry(S):
    """Dry bead volume over the wet volume, ``V_hat_dry = S^-3`` (``sec:shrinkage``)."""
    return scalar_or_array(check_S(S) ** -3.0)


def water_content_from_volume(V_hat, S):
    """``psi = (V_hat - V_hat_dry) / (1 - V_hat_dry)`` (``eqn:bc``)."""
    vd = np.asarray(v_hat_dry(S))
    return scalar_or_array((np.asarray(V_hat, dtype=float) - vd) / (1.0 - vd))


def volume_from_water_content(psi, S):
    """Inverse of :func:`water_content_from_volume`: ``V_hat = V_hat_dry + psi (1 - V_hat_dry)``."""
    vd = np.asarray(v_hat_dry(S))
    return scalar_or_array(vd + np.asarray(psi, dtype=float) * (1.0 - vd))


def _check_v_hat(V_hat):
    return checked("V_hat", V_hat, lo=0.0, lo_open=True,
                   fix="V_hat is a bead volume over its wet volume, in (0, 1] while drying.")


def k_hat(V_hat, delta_wet):
    """Bulk modulus at swelling ``V_hat``: ``K_hat = K_hat_wet V_hat^(-9/4)``, ``eqn:Khat``."""
    V = _check_v_hat(V_hat)
    return scalar_or_array(np.asarray(k_hat_wet(delta_wet)) * V ** (-9.0 / 4.0))  # eqn:Khat


def permeability_ratio(V_hat):
    """``kappa / kappa_wet = V_hat^(3/2)``, ``eqn:kappa``."""
    return scalar_or_array(_check_v_hat(V_hat) ** 1.5)  # eqn:kappa


def d_hat(V_hat):
    """``D / D_wet = V_hat^(-7/4)`` (``sec:scaling``; ``D = kappa K / (mu V_hat)``)."""
    return scalar_or_array(_check_v_hat(V_hat) ** (-7.0 / 4.0))  # sec:scaling, D ~ V^(-7/4)


def delta_hat(V_hat, delta_wet):
    """Equilibrium precompression at swelling ``V_hat``: ``delta_wet V_hat^(9/4)``, ``eqn:delta``."""
    V = _check_v_hat(V_hat)
    return scalar_or_array(check_delta_wet(delta_wet) * V ** (9.0 / 4.0))  # eqn:delta


def delta_hat_pair(V_hat_i, V_hat_j, delta_wet):
    """Pair precompression ``(delta_wet / 2)(K_wet / K_i + K_wet / K_j)``.

    ``eqn:dimensionaldelta`` and the line after it, with ``K_wet / K = V_hat^(9/4)``.
    """
    Vi = _check_v_hat(V_hat_i)
    Vj = _check_v_hat(V_hat_j)
    d = check_delta_wet(delta_wet)
    return scalar_or_array(d / 2.0 * (Vi ** 2.25 + Vj ** 2.25))  # eqn:dimensionaldelta


def shrinkage_strain(V_hat, delta_wet):
    """Nonlinear shrinkage strain, ``eqn:actualshrinkagestrain``.

    ``eps_s = (R_hat - delta_wet V_hat^(9/4) / 2) / (1 - delta_wet / 2) - 1`` with
    ``R_hat = V_hat^(1/3)``: 0 at the wet state, :func:`eps_dry` at the dry one.
    """
    V = _check_v_hat(V_hat)
    d = check_delta_wet(delta_wet)
    return scalar_or_array((np.cbrt(V) - d * V**2.25 / 2.0) / (1.0 - d / 2.0) - 1.0)  # eqn:actualshrinkagestrain


def shrinkage_strain_linear(psi, S, delta_wet):
    """Linearised shrinkage strain ``eps_s = eps_dry (1 - psi)``, ``eqn:shrinkagestrain``."""
    e = np.asarray(eps_dry(S, delta_wet))
    return scalar_or_array(e * (1.0 - np.asarray(psi, dtype=float)))  # eqn:shrinkagestrain


# --------------------------------------------------------------------------
# materials
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class Material:
    """Measured properties of a bead material, with one-standard-deviation uncertainties.

    Attributes carry their units; ``*_std`` is the standard deviation of the
    measurement (0 when unknown).
    """

    name: str
    R_wet_um: float
    S: float
    D_wet_cm2_s: float
    delta_wet: float
    F_fr_hat: float
    gamma_n_m: float = GAMMA_WATER_N_M
    R_wet_um_std: float = 0.0
    S_std: float = 0.0
    D_wet_cm2_s_std: float = 0.0
    delta_wet_std: float = 0.0
    F_fr_hat_std: float = 0.0
    source: str = ""

    def __post_init__(self):
        check_S(self.S)
        check_delta_wet(self.delta_wet)
        checked("R_wet_um", self.R_wet_um, lo=0.0, lo_open=True, fix="Pass the wet bead radius in um.")
        checked("D_wet_cm2_s", self.D_wet_cm2_s, lo=0.0, lo_open=True, fix="Pass D_wet in cm^2/s.")
        checked("F_fr_hat", self.F_fr_hat, lo=0.0, fix="Pass a non-negative friction threshold.")
        checked("gamma_n_m", self.gamma_n_m, lo=0.0, lo_open=True, fix="Water is 0.072 N/m.")
        for fld in fields(self):
            if fld.name.endswith("_std"):
                checked(fld.name, getattr(self, fld.name), lo=0.0, fix="A standard deviation is >= 0.")

    def to_dict(self) -> dict:
        return asdict(self)


#: Named material presets. ``sephadex-g50f`` holds the paper's values "used for
#: modelling" (Materials and Methods; READINGS table), with the measured spreads.
MATERIALS: dict[str, Material] = {
    "sephadex-g50f": Material(
        name="sephadex-g50f",
        R_wet_um=67.0, R_wet_um_std=12.0,
        S=1.30, S_std=0.16,
        D_wet_cm2_s=8.6e-7, D_wet_cm2_s_std=6.2e-7,
        delta_wet=0.35, delta_wet_std=0.11,
        F_fr_hat=0.053, F_fr_hat_std=0.019,
        gamma_n_m=0.072,
        source="Cho et al., Soft Matter 15, 4689 (2019), Materials and Methods "
               "(PTFE substrate for F_fr_hat; about 21 C)",
    ),
}


def get_material(name: str) -> Material:
    """Return the material preset ``name`` (case-insensitive; ``_`` and ``-`` alike)."""
    key = str(name).strip().lower().replace("_", "-")
    try:
        return MATERIALS[key]
    except KeyError:
        raise ParameterError(
            f"material preset must be one of {sorted(MATERIALS)}, got {name!r}. "
            "Give the material's values explicitly in the protocol instead."
        ) from None


@dataclass(frozen=True)
class StateVariables:
    """The four state variables of a packing and the inputs they came from."""

    S: float
    Bi: float
    delta_wet: float
    f: float
    M: float
    F_fr_hat: float
    H: float
    packing_radius_um: float | None = None
    h_um_s: float | None = None
    Bi_continuum: float | None = None

    def to_dict(self) -> dict:
        return asdict(self)


def state_variables(
    material: Material,
    *,
    packing_radius_um: float,
    h_um_s: float | None = None,
    Bi: float | None = None,
    F_fr_hat: float | None = None,
    monolayers: float = 1.0,
    M: float | None = None,
) -> StateVariables:
    """State variables ``(S, Bi, delta_wet, f)`` from physical inputs.

    ``Bi`` (the paper's) from the mass-transfer coefficient by :func:`biot_number`
    (or given; ``Bi_continuum`` is then reported too, for the continuum model),
    ``M`` from the packing and bead radii by :func:`monolayer_bead_count` (or
    given), ``f`` by :func:`friction_parameter` with the material's friction
    threshold unless ``F_fr_hat`` is given.
    """
    if (h_um_s is None) == (Bi is None):
        raise ParameterError(
            "give exactly one of h_um_s (mass-transfer coefficient, um/s) and Bi (Biot number); "
            f"got h_um_s={h_um_s!r}, Bi={Bi!r}."
        )
    Bi_c = None
    if Bi is None:
        Bi_c = float(biot_number_continuum(h_um_s, packing_radius_um, material.D_wet_cm2_s))
        Bi = float(biot_number(h_um_s, packing_radius_um, material.D_wet_cm2_s, material.S, material.delta_wet))
    else:
        Bi = float(check_Bi(Bi))
    if M is None:
        M = float(monolayer_bead_count(packing_radius_um, material.R_wet_um))
    F = material.F_fr_hat if F_fr_hat is None else F_fr_hat
    f = float(friction_parameter(M, F, monolayers))
    return StateVariables(
        S=material.S, Bi=Bi, delta_wet=material.delta_wet, f=f, M=float(M),
        F_fr_hat=float(F), H=float(monolayers), packing_radius_um=float(packing_radius_um),
        h_um_s=None if h_um_s is None else float(h_um_s), Bi_continuum=Bi_c,
    )


# --------------------------------------------------------------------------
# calculators for the measurements of Materials and Methods
# --------------------------------------------------------------------------

def friction_from_tilt(mass_g, angle_deg, contact_area_mm2, bead_radius_um, *, gamma_n_m=GAMMA_WATER_N_M):
    """Bead friction threshold ``F_fr_hat`` from a tilt test (Materials and Methods, "Friction measurement").

    The static friction force at the onset of sliding is ``m g sin(angle)``; divided
    by the number of beads on the contact area, ``A / (2 sqrt(3) R^2)`` (hexagonal
    close packing), and by ``2 pi gamma R``.
    """
    m = checked("mass_g", mass_g, lo=0.0, lo_open=True, fix="Pass the packing's mass in grams.")
    a = checked("angle_deg", angle_deg, lo=0.0, hi=90.0, hi_open=True,
                fix="Pass the tilt angle at which the packing began to slide, in degrees.")
    A = checked("contact_area_mm2", contact_area_mm2, lo=0.0, lo_open=True, fix="Pass the contact area in mm^2.")
    R = checked("bead_radius_um", bead_radius_um, lo=0.0, lo_open=True, fix="Pass the wet bead radius in um.")
    g = checked("gamma_n_m", gamma_n_m, lo=0.0, lo_open=True, fix="Water is 0.072 N/m.")
    force = m * 1e-3 * 9.80665 * np.sin(np.deg2rad(a))
    n_beads = A * 1e-6 / (2.0 * math.sqrt(3.0) * (R * 1e-6) ** 2)
    return scalar_or_array(force / n_beads / (2.0 * math.pi * g * R * 1e-6))


def precompression_from_bridges(bridge_lengths_um, bead_radius_um):
    """``delta_wet`` from measured bridge lengths ``2a`` (``eqn:capbridgeradius``).

    ``a = sqrt(delta R_bar)`` with ``R_bar = R / 2`` for identical beads, so
    ``delta_hat = 2 (a / R)^2``. Returns ``(mean, std, values)``.
    """
    L = checked("bridge_lengths_um", bridge_lengths_um, lo=0.0, lo_open=True,
                fix="Pass the measured lengths 2a of the lines between beads, in um.")
    R = float(checked("bead_radius_um", bead_radius_um, lo=0.0, lo_open=True, fix="Pass the bead radius in um."))
    vals = 2.0 * (np.atleast_1d(L) / 2.0 / R) ** 2  # eqn:capbridgeradius
    return float(vals.mean()), float(vals.std(ddof=1)) if vals.size > 1 else 0.0, vals
