"""Inter-bead forces of the DEM (forces over ``2 pi gamma R_wet``, lengths over ``R_wet``).

* Hertz repulsion on every overlapping pair, ``eqn:contactforce``:
  ``F = (4/3) E_bar R_bar^(1/2) d^(3/2)``, ``d = R_i + R_j - |x_i - x_j|`` > 0,
  ``1/E_bar = (1 - nu^2)(1/E_i + 1/E_j)`` (``eqn:eij``), ``nu = 1/3``, ``E = K``
  (READINGS 4), ``1/R_bar = 1/R_i + 1/R_j``.
* Constant capillary attraction ``2 pi a gamma`` on intact bonds, ``eqn:cap``,
  with ``a = sqrt(delta_ij R_bar)`` (``eqn:capbridgeradius``); over
  ``2 pi gamma R_wet`` it is ``a_hat``.

With ``K_hat_i = K_hat_wet V_hat_i^(-9/4)`` (``eqn:Khat``) the two balance at
``d = delta_ij = (delta_wet/2)(V_hat_i^(9/4) + V_hat_j^(9/4))``
(``eqn:dimensionaldelta``). This module is the reference (NumPy) implementation.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from labkit.models.dem._doc import dem_doc
from labkit.params import NU

__all__ = ["hertz_force", "capillary_force", "net_forces"]


@dem_doc
def hertz_force(d, R_i, R_j, K_i, K_j):
    """Hertz contact force magnitude (``eqn:contactforce``, ``eqn:eij``); 0 where ``d <= 0``.

    Parameters
    ----------
    d : array_like of float
        Overlap ``R_i + R_j - |x_i - x_j|``, over ``R_wet``.
    {entries: R_i+R_j}
    K_i, K_j : array_like of float
        Nondimensional bulk moduli (``eqn:Khat``), taken as Young's moduli (READINGS 4).

    Returns
    -------
    ndarray of float
        ``(4/3) E_bar R_bar^(1/2) d^(3/2)``, over ``2 pi gamma R_wet``.

    {refs: eqn:contactforce, eqn:eij}

    {examples}
    At the wet precompression the Hertz force balances the capillary force:

    >>> from labkit.params import k_hat_wet
    >>> K = k_hat_wet(0.22)
    >>> round(float(hertz_force(0.22, 1.0, 1.0, K, K)), 6), round(float(capillary_force(1.0, 1.0, 0.22)), 6)
    (0.331662, 0.331662)
    """
    d = np.asarray(d, dtype=float)
    R_bar = R_i * R_j / (R_i + R_j)
    E_bar = 1.0 / ((1.0 - NU**2) * (1.0 / K_i + 1.0 / K_j))  # eqn:eij, E = K (READINGS 4)
    return np.where(d > 0, 4.0 / 3.0 * E_bar * np.sqrt(R_bar) * np.maximum(d, 0.0) ** 1.5, 0.0)  # eqn:contactforce


@dem_doc
def capillary_force(R_i, R_j, delta_ij):
    """Capillary bridge force ``a_hat = sqrt(delta_ij R_bar)`` (``eqn:cap``, ``eqn:capbridgeradius``).

    {params: R_i+R_j}
    delta_ij : array_like of float
        Equilibrium precompression of the bond (``eqn:dimensionaldelta``), over ``R_wet``.

    Returns
    -------
    ndarray of float
        The bridge force over ``2 pi gamma R_wet``.

    {refs: eqn:cap, eqn:capbridgeradius}

    {examples}
    >>> round(float(capillary_force(1.0, 1.0, 0.22)), 4)     # sqrt(0.22 / 2)
    0.3317
    """
    R_bar = R_i * R_j / (R_i + R_j)
    return np.sqrt(delta_ij * R_bar)  # eqn:capbridgeradius


@dem_doc
def net_forces(positions, radii, K_hat, bonds, intact, delta_ij):
    """Net force on every bead: Hertz on all overlapping pairs, capillary on intact bonds.

    {params: positions}
    radii, K_hat : (M,) ndarray
        Bead radii (over ``R_wet``) and nondimensional bulk moduli.
    bonds : (B, 2) int ndarray
        Bead indices of each bond.
    intact : (B,) bool ndarray
        Only intact bonds pull.
    delta_ij : (B,) ndarray
        Equilibrium precompression of each bond, over ``R_wet``.

    Returns
    -------
    F : (M, 2) ndarray
        Net force per bead (positive x pushes the bead towards +x).

    {refs: eqn:contactforce, eqn:cap}

    {examples}
    Two wet beads at their equilibrium overlap feel no net force:

    >>> import numpy as np
    >>> from labkit.params import k_hat_wet
    >>> pos = np.array([[0.0, 0.0], [1.78, 0.0]])
    >>> F = net_forces(pos, np.ones(2), np.full(2, k_hat_wet(0.22)), [[0, 1]], [True], [0.22])
    >>> bool(np.allclose(F, 0.0, atol=1e-12))
    True
    """
    positions = np.asarray(positions, dtype=float)
    radii = np.asarray(radii, dtype=float)
    K_hat = np.asarray(K_hat, dtype=float)
    bonds = np.asarray(bonds, dtype=np.int64).reshape(-1, 2)
    M = len(radii)
    F = np.zeros((M, 2))
    # contacts: every overlapping pair, bonded or not (a closing crack repels)
    pairs = cKDTree(positions).query_pairs(2.0 * float(np.max(radii)), output_type="ndarray")
    if pairs.size:
        i, j = pairs[:, 0], pairs[:, 1]
        rij = positions[j] - positions[i]
        dist = np.hypot(*rij.T)
        overlap = radii[i] + radii[j] - dist
        on = overlap > 0
        i, j, rij, dist, overlap = i[on], j[on], rij[on], dist[on], overlap[on]
        f = hertz_force(overlap, radii[i], radii[j], K_hat[i], K_hat[j])
        fvec = (f / dist)[:, None] * rij            # pushes j away from i
        np.add.at(F, j, fvec)
        np.add.at(F, i, -fvec)
    # capillary attraction on intact bonds
    b = np.asarray(bonds)[np.asarray(intact, dtype=bool)]
    if b.size:
        i, j = b[:, 0], b[:, 1]
        rij = positions[j] - positions[i]
        dist = np.hypot(*rij.T)
        f = capillary_force(radii[i], radii[j], np.asarray(delta_ij)[np.asarray(intact, dtype=bool)])
        fvec = (f / dist)[:, None] * rij            # pulls j towards i
        np.add.at(F, j, -fvec)
        np.add.at(F, i, fvec)
    return F
