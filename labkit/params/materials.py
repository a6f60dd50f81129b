"""Bead materials with their measured spreads, presets, and the state variables of a packing."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

from labkit.errors import ParameterError
from labkit.params.conversions import biot_number
from labkit.params.state import (
    GAMMA_WATER_N_M,
    biot_number_continuum,
    friction_parameter,
    monolayer_bead_count,
)
from labkit.params.validation import (
    check_Bi,
    check_D_wet_cm2_s,
    check_delta_wet,
    check_F_fr_hat,
    check_gamma_n_m,
    check_monolayers,
    check_R_wet_um,
    check_S,
    check_std,
)

__all__ = ["Material", "MATERIALS", "get_material", "StateVariables", "state_variables"]


class _AsDict:
    def to_dict(self) -> dict:
        """The fields as a plain dict.

        Returns
        -------
        dict
            ``{field name: value}``.

        Examples
        --------
        >>> get_material("sephadex-g50f").to_dict()["S"]
        1.3
        """
        return asdict(self)


@dataclass(frozen=True)
class Material(_AsDict):
    """Measured properties of a bead material, with one-standard-deviation uncertainties.

    Attributes carry their units; ``*_std`` is the standard deviation of the
    measurement (0 when unknown or exact). Every value is range-checked on
    construction (:mod:`labkit.params.validation`).

    Parameters
    ----------
    name : str
        A label (``"custom"``, a preset's name, or ``"<preset> + beads"``).
    R_wet_um : float
        Wet bead radius, um.
    S : float
        Shrink ratio ``R_wet / R_dry``.
    D_wet_cm2_s : float
        Poroelastic diffusion coefficient at the wet state, cm^2/s.
    delta_wet : float
        Wet precompression.
    F_fr_hat : float
        Static friction threshold of a bead over ``2 pi gamma R_wet``.
    gamma_n_m : float
        Surface tension, N/m.
    R_wet_um_std, S_std, D_wet_cm2_s_std, delta_wet_std, F_fr_hat_std : float
        Standard deviations, same units.
    source : str
        Where the values come from.

    Raises
    ------
    ParameterError
        If a value is out of range.

    References
    ----------
    Cho et al. (2019), Materials and Methods.

    Examples
    --------
    >>> m = Material(name="x", R_wet_um=50, S=1.2, D_wet_cm2_s=1e-6, delta_wet=0.3, F_fr_hat=0.05)
    >>> m.S, m.S_std
    (1.2, 0.0)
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
        check_R_wet_um(self.R_wet_um)
        check_D_wet_cm2_s(self.D_wet_cm2_s)
        check_F_fr_hat(self.F_fr_hat)
        check_gamma_n_m(self.gamma_n_m)
        for fld in fields(self):
            if fld.name.endswith("_std"):
                check_std(getattr(self, fld.name), fld.name)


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
    """The material preset ``name`` (case-insensitive; ``_`` and ``-`` alike).

    Parameters
    ----------
    name : str
        A key of :data:`MATERIALS`.

    Returns
    -------
    Material
        The preset.

    Raises
    ------
    ParameterError
        If there is no such preset.

    References
    ----------
    Cho et al. (2019), Materials and Methods (the ``sephadex-g50f`` values).

    Examples
    --------
    >>> get_material("Sephadex_G50F").R_wet_um
    67.0
    """
    key = str(name).strip().lower().replace("_", "-")
    try:
        return MATERIALS[key]
    except KeyError:
        raise ParameterError(
            f"material preset must be one of {sorted(MATERIALS)}, got {name!r}. "
            "Give the material's values explicitly in the protocol instead."
        ) from None


@dataclass(frozen=True)
class StateVariables(_AsDict):
    """The four state variables of a packing (``S``, ``Bi``, ``delta_wet``, ``f``) and their inputs.

    Attributes
    ----------
    S, Bi, delta_wet, f : float
        The state variables (``Bi`` the paper's).
    M : float
        Beads in the packing's area.
    F_fr_hat : float
        Friction threshold used for ``f``.
    H : float
        Number of monolayers used for ``f``.
    packing_radius_um : float or None
        Wet packing radius, um.
    h_um_s : float or None
        Mass-transfer coefficient, um/s, when ``Bi`` came from it.
    Bi_continuum : float or None
        ``h R_pack / D_wet`` (``eqn:bc``), when ``Bi`` came from ``h``.

    Examples
    --------
    >>> sv = state_variables(get_material("sephadex-g50f"), packing_radius_um=856, Bi=20, monolayers=1)
    >>> sv.to_dict()["Bi"]
    20.0
    """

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


def state_variables(
    material: Material,
    *,
    packing_radius_um: float,
    h_um_s: float | None = None,
    Bi: float | None = None,
    F_fr_hat: float | None = None,
    monolayers: float | None = None,
    M: float | None = None,
) -> StateVariables:
    """State variables ``(S, Bi, delta_wet, f)`` from physical inputs.

    ``Bi`` (the paper's) from the mass-transfer coefficient by
    :func:`labkit.params.biot_number` (or given; ``Bi_continuum`` is then
    reported too, for the continuum model), ``M`` from the packing and bead radii
    by :func:`labkit.params.monolayer_bead_count` (or given), ``f`` by
    :func:`labkit.params.friction_parameter` with the material's friction
    threshold unless ``F_fr_hat`` is given.

    Parameters
    ----------
    material : Material
        The bead material (``S``, ``delta_wet``, ``R_wet_um``, ``D_wet_cm2_s``, ``F_fr_hat``).
    packing_radius_um : float
        Wet packing radius, um.
    h_um_s : float, optional
        Mass-transfer coefficient, um/s. Exactly one of ``h_um_s`` and ``Bi``.
    Bi : float, optional
        The paper's Biot number.
    F_fr_hat : float, optional
        Friction threshold of the substrate; the material's by default.
    monolayers : float
        Number of monolayers ``H`` (>= 1). Required: ``f`` scales as ``1 / H``
        and the paper gives no ``H`` for its experiments (issue 16).
    M : float, optional
        Beads in the packing's area; from the radii by default.

    Returns
    -------
    StateVariables
        The state variables and the inputs used.

    Raises
    ------
    ParameterError
        If both or neither of ``h_um_s`` and ``Bi`` are given, if ``monolayers``
        is missing, or if a value is out of range.

    References
    ----------
    Cho et al. (2019), ``eqn:bc``, ``eqn:f``, ``sec:criteria``; docs/physics.md 8, 10.

    Examples
    --------
    >>> m = get_material("sephadex-g50f")
    >>> sv = state_variables(m, packing_radius_um=800, h_um_s=0.9, monolayers=1)
    >>> round(sv.Bi, 1), round(sv.f, 3)
    (30.7, 0.552)
    """
    if (h_um_s is None) == (Bi is None):
        raise ParameterError(
            "give exactly one of h_um_s (mass-transfer coefficient, um/s) and Bi (Biot number); "
            f"got h_um_s={h_um_s!r}, Bi={Bi!r}."
        )
    if M is None:
        M = float(monolayer_bead_count(packing_radius_um, material.R_wet_um))
    F = material.F_fr_hat if F_fr_hat is None else F_fr_hat
    if monolayers is None:
        f1 = float(friction_parameter(M, F, 1.0))
        raise ParameterError(
            f"monolayers must be given (H >= 1, the number of bead layers), got None: f = sqrt(M) F_fr_hat / H "
            f"= {f1:.4g} / H scales as 1/H. Pass monolayers=1 for a monolayer between two plates."
        )
    check_monolayers(monolayers)
    Bi_c = None
    if Bi is None:
        Bi_c = float(biot_number_continuum(h_um_s, packing_radius_um, material.D_wet_cm2_s))  # eqn:bc
        Bi = float(biot_number(h_um_s, packing_radius_um, material.D_wet_cm2_s, material.S, material.delta_wet))
    else:
        Bi = float(check_Bi(Bi))
    f = float(friction_parameter(M, F, monolayers))  # eqn:f
    return StateVariables(
        S=material.S, Bi=Bi, delta_wet=material.delta_wet, f=f, M=float(M),
        F_fr_hat=float(F), H=float(monolayers), packing_radius_um=float(packing_radius_um),
        h_um_s=None if h_um_s is None else float(h_um_s), Bi_continuum=Bi_c,
    )
