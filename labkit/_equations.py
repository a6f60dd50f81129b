"""The paper's equation numbers, for text a person reads (private).

Counted from ``cho2019_crack_self_closing.tex`` in source order: every
``equation`` environment and every line of an ``align`` environment without
``\\nonumber`` takes the next number (docs/physics.md, "Equation numbers").
Code cites the LaTeX labels; reports and the command line print ``Eq. (13)``.
"""

from __future__ import annotations

__all__ = ["EQUATION_NUMBERS", "eq"]

#: ``{LaTeX label: equation number}`` of the numbered equations the code cites.
EQUATION_NUMBERS = {
    "eqn:simpletransport": 2, "eqn:bc": 3, "eqn:simpletransportsolution": 4, "eqn:deltawet": 5,
    "eqn:effmodulus": 6, "eqn:elasticity1": 7, "eqn:shrinkagestrain": 8, "eqn:analyticalur": 9, "eqn:stress": 10,
    "eqn:genericstress": 11, "eqn:f": 12, "eqn:BiRC": 13, "eqn:SIC": 14, "eqn:BiIC": 15, "eqn:Smin": 16,
    "eqn:Khat": 18, "eqn:kappa": 19, "eqn:delta": 21, "eqn:discretetransportvol": 22, "eqn:demdiffcoeff": 23,
    "eqn:discreteboundaryflow": 25, "eqn:volchange": 27, "eqn:contactforce": 28, "eqn:eij": 29, "eqn:cap": 31,
    "eqn:capbridgeradius": 32, "eqn:dimensionaldelta": 33, "eqn:efftransportconstitutive": 41,
    "eqn:fullcontinuumappendix": 44, "eqn:actualshrinkagestrain": 48, "eqn:edry": 49,
}


def eq(label: str) -> str:
    """``"Eq. (13)"`` for ``"eqn:BiRC"``; the label itself where it has no number here.

    Parameters
    ----------
    label : str
        A LaTeX equation label of the paper, e.g. ``"eqn:BiRC"``.

    Returns
    -------
    str
        ``"Eq. (n)"`` with the paper's equation number, or ``label`` unchanged
        when it is not in :data:`EQUATION_NUMBERS`.

    References
    ----------
    Cho et al., Soft Matter 15, 4689 (2019); docs/physics.md, "Equation numbers".

    Examples
    --------
    >>> eq("eqn:BiRC")
    'Eq. (13)'
    >>> eq("eqn:unknown")
    'eqn:unknown'
    """
    n = EQUATION_NUMBERS.get(label)
    return f"Eq. ({n})" if n is not None else label
