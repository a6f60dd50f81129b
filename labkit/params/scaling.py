"""Water content and the size-dependent bead properties (``sec:scaling``).

``V_hat`` is a bead's volume over its wet volume (1 wet, ``S^-3`` dry). These
are the one definition in labkit of ``K_hat``, ``delta_hat``, ``delta_ij``,
``D`` and ``kappa`` as functions of ``V_hat``. The DEM's numba kernels
(``labkit/models/dem/_kernels.py``) carry a copy of the ``delta_ij`` line, since
a compiled kernel cannot call these validated functions.
"""

from __future__ import annotations

import numpy as np

from labkit._validate import scalar_or_array
from labkit.params.state import eps_dry, k_hat_wet
from labkit.params.validation import check_delta_wet, check_S, check_V_hat, params_doc

__all__ = [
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
]


@params_doc
def v_hat_dry(S):
    """Dry bead volume over the wet volume, ``V_hat_dry = S^-3`` (``sec:shrinkage``).

    {params: S}

    {returns: V_hat_dry}

    {raises}

    {refs: sec:shrinkage}

    {examples}
    >>> v_hat_dry(2.0)
    0.125
    """
    return scalar_or_array(check_S(S) ** -3.0)  # sec:shrinkage, V_dry / V_wet = S^-3


@params_doc
def water_content_from_volume(V_hat, S):
    """Water content ``psi = (V_hat - V_hat_dry) / (1 - V_hat_dry)`` (``eqn:bc``).

    {params: V_hat, S}

    {returns: float or ndarray | ``psi``: 1 wet, 0 dry.}

    {raises: S}

    {refs: eqn:bc}

    {examples}
    >>> water_content_from_volume(1.0, 1.3)
    1.0
    """
    vd = np.asarray(v_hat_dry(S))
    return scalar_or_array((np.asarray(V_hat, dtype=float) - vd) / (1.0 - vd))  # eqn:bc


@params_doc
def volume_from_water_content(psi, S):
    """``V_hat = V_hat_dry + psi (1 - V_hat_dry)``, the inverse of :func:`water_content_from_volume`.

    {params: psi, S}

    {returns: V_hat}

    {raises: S}

    {refs: eqn:bc}

    {examples}
    >>> volume_from_water_content(np.array([0.0, 1.0]), 2.0)  # dry, wet
    array([0.125, 1.   ])
    """
    vd = np.asarray(v_hat_dry(S))
    return scalar_or_array(vd + np.asarray(psi, dtype=float) * (1.0 - vd))  # eqn:bc


@params_doc
def k_hat(V_hat, delta_wet):
    """Bulk modulus at swelling ``V_hat``: ``K_hat = K_hat_wet V_hat^(-9/4)``, ``eqn:Khat``.

    {params: V_hat, delta_wet}

    {returns: K_hat}

    {raises}

    {refs: eqn:Khat}

    {examples}
    >>> round(k_hat(1.0, 0.35), 4)
    3.8095
    """
    V = check_V_hat(V_hat)
    return scalar_or_array(np.asarray(k_hat_wet(delta_wet)) * V ** (-9.0 / 4.0))  # eqn:Khat


@params_doc
def permeability_ratio(V_hat):
    """Permeability over its wet value, ``kappa / kappa_wet = V_hat^(3/2)``, ``eqn:kappa``.

    {params: V_hat}

    {returns: float or ndarray | ``kappa / kappa_wet``.}

    {raises: If ``V_hat`` is not positive.}

    {refs: eqn:kappa}

    {examples}
    >>> permeability_ratio(0.25)
    0.125
    """
    return scalar_or_array(check_V_hat(V_hat) ** 1.5)  # eqn:kappa


@params_doc
def d_hat(V_hat):
    """Diffusivity over its wet value, ``D / D_wet = V_hat^(-7/4)`` (``D = kappa K / (mu V_hat)``).

    {params: V_hat}

    {returns: float or ndarray | ``D / D_wet``.}

    {raises: If ``V_hat`` is not positive.}

    {refs: sec:scaling (with eqn:Khat and eqn:kappa)}

    {examples}
    >>> d_hat(1.0)
    1.0
    """
    return scalar_or_array(check_V_hat(V_hat) ** (-7.0 / 4.0))  # sec:scaling, D ~ V^(-7/4)


@params_doc
def delta_hat(V_hat, delta_wet):
    """Equilibrium precompression of two equal beads at swelling ``V_hat``: ``delta_wet V_hat^(9/4)``.

    {params: V_hat, delta_wet}

    {returns: delta_hat}

    {raises}

    {refs: eqn:delta}

    {examples}
    >>> delta_hat(1.0, 0.35)
    0.35
    """
    V = check_V_hat(V_hat)
    return scalar_or_array(check_delta_wet(delta_wet) * V ** (9.0 / 4.0))  # eqn:delta


@params_doc
def delta_hat_pair(V_hat_i, V_hat_j, delta_wet):
    """Pair precompression ``delta_ij = (delta_wet / 2)(V_hat_i^(9/4) + V_hat_j^(9/4))``.

    ``eqn:dimensionaldelta`` and the line after it,
    ``(delta_wet / 2)(K_wet / K_i + K_wet / K_j)`` with ``K_wet / K = V_hat^(9/4)``.

    {params: }
    V_hat_i, V_hat_j : float or ndarray
        Volumes of the two beads over the wet volume, > 0.
    delta_wet : float or ndarray
        Wet precompression, in (0, 2).

    {returns: float or ndarray | ``delta_ij`` over ``R_wet``.}

    {raises: If an input is out of range.}

    {refs: eqn:dimensionaldelta, eqn:Khat}

    {examples}
    >>> delta_hat_pair(1.0, 1.0, 0.35)
    0.35
    """
    Vi = check_V_hat(V_hat_i, name="V_hat_i")
    Vj = check_V_hat(V_hat_j, name="V_hat_j")
    d = check_delta_wet(delta_wet)
    return scalar_or_array(d / 2.0 * (Vi ** 2.25 + Vj ** 2.25))  # eqn:dimensionaldelta


@params_doc
def shrinkage_strain(V_hat, delta_wet):
    """Nonlinear shrinkage strain, ``eqn:actualshrinkagestrain``.

    ``eps_s = (R_hat - delta_wet V_hat^(9/4) / 2) / (1 - delta_wet / 2) - 1`` with
    ``R_hat = V_hat^(1/3)``: 0 at the wet state, :func:`labkit.params.eps_dry` at
    the dry one.

    {params: V_hat, delta_wet}

    {returns: eps_s}

    {raises}

    {refs: eqn:actualshrinkagestrain}

    {examples}
    >>> shrinkage_strain(1.0, 0.35)  # wet
    0.0
    >>> round(float(shrinkage_strain(1.3 ** -3, 0.35)), 4) == round(eps_dry(1.3, 0.35), 4)  # dry
    True
    """
    V = check_V_hat(V_hat)
    d = check_delta_wet(delta_wet)
    return scalar_or_array((np.cbrt(V) - d * V**2.25 / 2.0) / (1.0 - d / 2.0) - 1.0)  # eqn:actualshrinkagestrain


@params_doc
def shrinkage_strain_linear(psi, S, delta_wet):
    """Linearised shrinkage strain ``eps_s = eps_dry (1 - psi)``, ``eqn:shrinkagestrain``.

    {params: psi, S, delta_wet}

    {returns: eps_s}

    {raises: S, delta_wet}

    {refs: eqn:shrinkagestrain, eqn:edry}

    {examples}
    >>> round(shrinkage_strain_linear(0.0, 1.3, 0.35), 4)
    -0.1037
    """
    e = np.asarray(eps_dry(S, delta_wet))
    return scalar_or_array(e * (1.0 - np.asarray(psi, dtype=float)))  # eqn:shrinkagestrain
