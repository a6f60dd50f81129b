"""Range checks of the state variables and physical inputs (one place for every model and the protocol).

Each ``check_<name>(value, name="<name>")`` returns its input as a float array (a
0-d array for a scalar) after checking that every element lies in the allowed
range, and raises :class:`labkit.errors.ParameterError` naming the argument, the
range, the value received and the fix otherwise. The ranges stand once, in the
table :data:`RANGES`; :mod:`labkit.protocol` and every model use these checks.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from labkit._docs import fill_doc
from labkit._validate import checked, range_text

__all__ = [
    "RANGES",
    "check_S",
    "check_delta_wet",
    "check_Bi",
    "check_f",
    "check_R_wet_um",
    "check_D_wet_cm2_s",
    "check_F_fr_hat",
    "check_gamma_n_m",
    "check_packing_radius_um",
    "check_h_um_s",
    "check_monolayers",
    "check_M",
    "check_V_hat",
    "check_flow_ml_min",
    "check_std",
]

_INF = math.inf


class Range(NamedTuple):
    """An allowed range with what the quantity is and how to get a valid value."""

    lo: float
    hi: float
    lo_open: bool
    hi_open: bool
    what: str        # one line: the quantity and its unit
    meaning: str     # appended to the error message ("" for none)
    fix: str         # appended to the error message
    ref: str         # where the paper defines it
    example: float   # a valid value (the docstring's example)


#: The allowed range of every checked quantity, by its name.
RANGES: dict[str, Range] = {
    "S": Range(1.0, _INF, True, True, "Shrink ratio ``S = R_wet / R_dry``, dimensionless",
               "S is the shrink ratio R_wet / R_dry of one bead.",
               "Measure it with `labkit beads` (swelling fit); S = 1 means the beads do not shrink.",
               "sec:shrinkage", 1.3),
    "delta_wet": Range(0.0, 2.0, True, True, "Wet precompression over the wet bead radius",
                       "delta_wet is the precompression over the bead radius (eqn:deltawet).",
                       "Measure it with `labkit precompression`; the paper's Sephadex value is 0.35.",
                       "eqn:deltawet", 0.35),
    "Bi": Range(0.0, _INF, False, False, "Biot number, dimensionless; infinity (instant drying) is allowed",
                "Bi is the Biot number h R_pack / D_wet (eqn:bc).",
                "Pass a non-negative value, or estimate it with `labkit analyze` from the shrink velocity.",
                "eqn:bc, eqn:discreteboundaryflow", 20.0),
    "f": Range(0.0, _INF, False, True, "Packing friction parameter ``f = M^(1/2) F_fr_hat / H``",
               "f = sqrt(M) F_fr_hat / H is the packing friction parameter (eqn:f).",
               "Pass a non-negative value; f = 0 means no substrate friction.", "eqn:f", 0.041),
    "R_wet_um": Range(0.0, _INF, True, True, "Wet bead radius, um", "",
                      "Pass the wet bead radius in um (Sephadex G-50F: 67; `labkit beads` measures it).",
                      "Materials and Methods", 67.0),
    "D_wet_cm2_s": Range(0.0, _INF, True, True, "Poroelastic diffusion coefficient of a wet bead, cm^2/s", "",
                         "Pass D_wet in cm^2/s (Sephadex G-50F: 8.6e-7; `labkit beads` measures it).",
                         "sec:scaling", 8.6e-7),
    "F_fr_hat": Range(0.0, _INF, False, True, "Static friction threshold of a bead over ``2 pi gamma R_wet``", "",
                      "Pass a non-negative friction threshold (PTFE: 0.053; `labkit friction` measures it).",
                      "eqn:f", 0.053),
    "gamma_n_m": Range(0.0, _INF, True, True, "Surface tension, N/m", "", "Water is 0.072 N/m.",
                       "Materials and Methods", 0.072),
    "packing_radius_um": Range(0.0, _INF, True, True, "Packing radius at the wet state, um", "",
                               "Pass the packing radius at the wet state in um (`labkit analyze` measures it).",
                               "eqn:bc", 800.0),
    "h_um_s": Range(0.0, _INF, False, True, "Mass-transfer coefficient of the periphery, um/s", "",
                    "Pass the mass-transfer coefficient in um/s (or give Bi instead).", "eqn:bc", 0.9),
    "monolayers": Range(1.0, _INF, False, True, "Number of monolayers ``H`` (packing height over bead diameter)",
                        "H is the number of bead layers (packing height over bead diameter); f scales as 1/H.",
                        "A monolayer between two plates is 1.", "eqn:f", 1.0),
    # at most 1e8: a 10 cm monolayer disk of 10 um beads, (R_pack / R_bead)^2; more is no packing of this kind
    "M": Range(1.0, 1e8, False, False, "Number of beads in the packing's area", "",
               "M counts the beads in the packing's area, about (R_pack / R_wet)^2 for a disk: at least 1, at "
               "most 1e8 (a 10 cm disk of 10 um beads).", "eqn:f, sec:criteria", 187.0),
    "V_hat": Range(0.0, _INF, True, True, "Bead volume over its wet volume (in ``[S^-3, 1]`` while drying)", "",
                   "V_hat is a bead volume over its wet volume, in (0, 1] while drying.", "sec:scaling", 0.5),
    "flow_ml_min": Range(0.0, _INF, True, True, "Air flow through a drying test cell, ml/min", "",
                         "Pass the air flow in ml/min, within the cell's calibration.", "Materials and Methods",
                         200.0),
}

_DOC = """Validate {what_l}: it must lie in {rng}.

    {{params: }}
    value : float or ndarray
        {what}.
    name : str
        The argument's name in the error message (default ``"{key}"``).

    {{returns: ndarray | ``value`` as a float array of its shape.}}

    {{raises: If an element is NaN or outside {rng}.}}

    {{refs: {ref}; the range is ``RANGES["{key}"]``}}

    Examples
    --------
    >>> float(check_{key}({example!r}))
    {example!r}
    """


def _range_text(r: Range) -> str:
    return range_text(r.lo, r.hi, r.lo_open, r.hi_open)


#: Numpydoc entries ``name -> (type, description)`` of the checked quantities (and a few more), written
#: from :data:`RANGES`; docstrings of :mod:`labkit.params` name them in ``{params: ...}`` lines.
PARAM_DOC: dict[str, tuple[str, str]] = {
    key: ("float or ndarray", f"{r.what}, in {_range_text(r)}.") for key, r in RANGES.items()
}
PARAM_DOC |= {
    "h_um_s": ("float or ndarray", "Mass-transfer coefficient of the periphery, um/s (volumetric flux per unit area "
               "per unit of ``V_hat - V_hat_dry``), >= 0."),
    "psi": ("float or ndarray", "Water content, 1 wet, 0 dry (``eqn:bc``)."),
    # a return value
    "StateVariables": ("StateVariables", "The state variables (``S``, ``Bi``, ``delta_wet``, ``f``) and the inputs "
                       "they were computed from."),
    "H": ("float or ndarray", RANGES["monolayers"].what + f", in {_range_text(RANGES['monolayers'])}."),
}
#: The decorator that fills the ``{params: ...}``, ``{returns: ...}``, ``{raises: ...}`` and ``{refs: ...}``
#: lines of a docstring from :data:`PARAM_DOC` (see :mod:`labkit._docs`).
params_doc = fill_doc(PARAM_DOC)


def _make_check(key: str):
    r = RANGES[key]

    def check(value, name: str = key) -> np.ndarray:
        return checked(name, value, lo=r.lo, hi=r.hi, lo_open=r.lo_open, hi_open=r.hi_open,
                       meaning=r.meaning, fix=r.fix)

    check.__name__ = check.__qualname__ = f"check_{key}"
    check.__doc__ = _DOC.format(key=key, what=r.what, what_l=r.what[0].lower() + r.what[1:], rng=_range_text(r),
                                ref=r.ref, example=r.example)
    return params_doc(check)


# one check per entry of RANGES, each named by its key (not by the order of RANGES)
check_S = _make_check("S")
check_delta_wet = _make_check("delta_wet")
check_Bi = _make_check("Bi")
check_f = _make_check("f")
check_R_wet_um = _make_check("R_wet_um")
check_D_wet_cm2_s = _make_check("D_wet_cm2_s")
check_F_fr_hat = _make_check("F_fr_hat")
check_gamma_n_m = _make_check("gamma_n_m")
check_packing_radius_um = _make_check("packing_radius_um")
check_h_um_s = _make_check("h_um_s")
check_monolayers = _make_check("monolayers")
check_M = _make_check("M")
check_V_hat = _make_check("V_hat")
check_flow_ml_min = _make_check("flow_ml_min")


@params_doc
def check_std(std, name: str) -> np.ndarray:
    """Validate a standard deviation (of the value named ``name``), in [0, inf).

    {params: }
    std : float or ndarray
        A standard deviation, in the unit of its value.
    name : str
        The argument's name in the error message (e.g. ``"S_std"``).

    {returns: ndarray | ``std`` as a float array.}

    {raises: If an element is NaN, negative or infinite.}

    {examples}
    >>> float(check_std(0.16, "S_std"))
    0.16
    """
    return checked(name, std, lo=0.0, hi=_INF, hi_open=True, fix="A standard deviation is finite and >= 0.")
