"""Water transport of the DEM: discrete Darcy flow and periphery evaporation (reference NumPy).

Volumes over ``V_wet``, lengths over ``R_wet``, time ``tau = D_wet t / R_pack^2``
with ``R_pack = rho R_wet``. Dividing ``eqn:discretetransportvol`` by ``V_wet``
(``V_wet = 4 pi R_wet^3 / 3``) and converting to tau::

    dV_i/dtau |_bond = -(3/4) rho^2 a_ij^2 D_ij (V_i - V_j) / (R_i + R_j - delta_ij),

with ``a_ij^2 = delta_ij R_bar`` (``eqn:capbridgeradius``), ``D_ij = min(D_i, D_j)``
(``eqn:demdiffcoeff``), ``D_i = V_i^(-7/4)`` (``sec:scaling``), on intact bonds
only; and ``eqn:discreteboundaryflow`` with
``A_evap = 4 omega pi (R_i - delta_ii/2)^2``::

    dV_i/dtau |_evap = -3 rho omega_i (R_i - delta_ii/2)^2 Bi (-eps_dry) (V_i - V_dry),

``delta_ii = delta_wet V_i^(9/4)`` (``eqn:dimensionaldelta`` with ``i = j``).
The bond terms are antisymmetric, so the beads lose exactly what evaporates
(``eqn:volchange``). On a hexagonal lattice the bond term is, to second order,
``(9/8) a^2 l D lap V`` in the packing's coordinates (READINGS, open questions).
"""

from __future__ import annotations

import numpy as np

from labkit.params import delta_hat, delta_hat_pair, eps_dry

__all__ = ["volume_rates"]


def volume_rates(V_hat, bonds, intact, omega, *, S, delta_wet, Bi, rho):
    """Rates ``dV_hat_i / dtau`` from bond flow and evaporation, and the evaporation rates.

    Parameters
    ----------
    V_hat : (M,) ndarray
        Bead volumes over ``V_wet``.
    bonds : (B, 2) int ndarray
        Bead indices of each bond.
    intact : (B,) bool ndarray
        Only intact bonds carry water.
    omega : (M,) ndarray
        Line-of-sight exposure (:func:`labkit.models.dem.exposure.exposure`).
    S, delta_wet, Bi : float
        State variables (``Bi`` the paper's, as in ``eqn:discreteboundaryflow``).
    rho : float
        Packing radius over ``R_wet``.

    Returns
    -------
    rate : (M,) ndarray
        ``dV_hat / dtau`` of every bead (bond flow plus evaporation).
    evap : (M,) ndarray
        The evaporation part (<= 0).

    References
    ----------
    Cho et al., Soft Matter 2019, ``eqn:discretetransportvol``, ``eqn:demdiffcoeff``,
    ``eqn:discreteboundaryflow``, ``eqn:volchange``.

    Examples
    --------
    Two wet beads, the first half exposed: only it evaporates, and nothing flows
    between equal volumes:

    >>> import numpy as np
    >>> rate, evap = volume_rates(np.ones(2), [[0, 1]], [True], [0.5, 0.0], S=1.4, delta_wet=0.22, Bi=1.0,
    ...                           rho=2.0)
    >>> bool(evap[0] < 0 and evap[1] == 0 and np.allclose(rate, evap))
    True
    """
    V = np.asarray(V_hat, dtype=float)
    R = np.cbrt(V)
    D = V ** (-7.0 / 4.0)                                              # sec:scaling
    rate = np.zeros_like(V)
    b = np.asarray(bonds)[np.asarray(intact, dtype=bool)]
    if b.size:
        i, j = b[:, 0], b[:, 1]
        d_ij = np.asarray(delta_hat_pair(V[i], V[j], delta_wet))       # eqn:dimensionaldelta
        R_bar = R[i] * R[j] / (R[i] + R[j])
        a2 = d_ij * R_bar                                              # eqn:capbridgeradius
        D_ij = np.minimum(D[i], D[j])                                  # eqn:demdiffcoeff
        q = 0.75 * rho**2 * a2 * D_ij * (V[i] - V[j]) / (R[i] + R[j] - d_ij)  # eqn:discretetransportvol
        np.add.at(rate, i, -q)
        np.add.at(rate, j, q)
    d_ii = np.asarray(delta_hat(V, delta_wet))                   # eqn:delta
    e = float(eps_dry(S, delta_wet))
    area = np.asarray(omega) * (R - d_ii / 2.0) ** 2                    # A_evap / (4 pi R_wet^2)
    evap = -3.0 * rho * area * Bi * (-e) * (V - S**-3.0)               # eqn:discreteboundaryflow
    return rate + evap, evap
