"""Regimes of a DEM run: by closure of the final state, and by the paper's literal rule.

Two rules are computed for every run (docs/physics.md sections 11 and 17):

* ``"closure"`` (labkit's default, issue 16): from the final state only. The
  *clusters* are the connected parts of the graph whose edges are the intact
  bonds and every pair of beads in contact, a pair counting as in contact when
  its gap ``|x_i - x_j| - (R_i + R_j)`` is at most ``contact_tol``. A broken bond
  is *open* when its gap exceeds ``contact_tol``. NC: no bond broke; RC: bonds
  broke and the packing ends as one cluster with every broken pair closed; IC:
  more than one cluster, or open broken pairs, remain (the paper's IC: "clusters
  that cannot self-close", ``sec:demcracking``).
* ``"paper"``: the literal rule of ``sec:demcracking`` (fewer than 1 % broken:
  NC; coefficient of variation of the bonded distances above 0.10, or more than
  three times as many breaks after the maximum strain energy as at it: IC; else
  RC).

The contact tolerance is the one the run itself uses to tell an intact bond
from a broken one: the event detection (``sec:algorithm`` step 3) lets an intact
bond sit up to ``gap_tol * delta_wet`` past contact (1 % of ``delta_wet``) before
it counts the step as too long, so a broken pair within that gap is as closed as
any intact bond of the run can be. On the Fig. 4 runs the closed broken pairs end
at gaps below 0.0005 ``R_wet`` and the open ones above 0.012 (docs/physics.md
section 17), on either side of 0.0022, the tolerance at ``delta_wet = 0.22``.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from labkit.errors import ParameterError

__all__ = ["CLASSIFICATIONS", "classify_paper", "classify_closure", "final_clusters"]

#: The regime rules, the first the default of :func:`labkit.models.dem.simulate.simulate`.
CLASSIFICATIONS = ("closure", "paper")


def classify_paper(n_bonds, broken_tau, energy_tau, energy, final_pos, bonds):
    """Regime by the literal rules of ``sec:demcracking``.

    NC if fewer than 1 % of the bonds broke. IC if, at the end, the standard
    deviation of the distances between originally bonded beads exceeds 10 % of
    their mean, or if the bonds broken after the point of maximum strain energy
    number more than three times those broken at it. Otherwise RC.

    Parameters
    ----------
    n_bonds : int
        Number of bonds of the wet packing.
    broken_tau : (N,) array_like of float
        Time ``tau`` of each bond break (N breaks).
    energy_tau, energy : (T,) array_like of float
        Times of the recorded states and their strain energy (over ``2 pi gamma R_wet^2``).
    final_pos : (M, 2) ndarray of float
        Final bead centres, over ``R_wet``.
    bonds : (B, 2) ndarray of int
        Bead indices of every bond of the wet packing.

    Returns
    -------
    regime : {"NC", "RC", "IC"}
    info : dict
        ``broken_fraction``, ``tau_max_energy``, ``tau_burst``, ``broken_at_max_energy``,
        ``broken_after_max_energy``, ``bond_distance_cv``: every quantity the rule used.

    Notes
    -----
    Reading (docs/physics.md 11): the breaks "at the point of maximum strain
    energy" are those up to and including the burst that releases it, the first
    break event at or after the maximum (the energy is recorded after each
    step's relaxation, so the burst falls in the step after the peak).

    References
    ----------
    Cho et al., Soft Matter 2019, ``sec:demcracking``.

    Examples
    --------
    >>> import numpy as np
    >>> pos = np.array([[0.0, 0.0], [1.8, 0.0]])
    >>> classify_paper(1, [], [0.0, 1.0], [0.0, 0.0], pos, np.array([[0, 1]]))[0]
    'NC'
    """
    n_broken = len(broken_tau)
    broken_tau = np.asarray(broken_tau, dtype=float)
    energy = np.asarray(energy, dtype=float)
    k = int(np.argmax(energy)) if len(energy) else 0
    t_max = float(energy_tau[k]) if len(energy) else 0.0
    later = broken_tau[broken_tau >= t_max]
    t_burst = float(later.min()) if later.size else t_max
    at = int(np.sum(broken_tau <= t_burst))
    after = n_broken - at
    d = np.hypot(*(final_pos[bonds[:, 0]] - final_pos[bonds[:, 1]]).T)
    cv = float(np.std(d) / np.mean(d)) if len(d) else 0.0
    info = {"broken_fraction": n_broken / max(n_bonds, 1), "tau_max_energy": t_max, "tau_burst": t_burst,
            "broken_at_max_energy": at, "broken_after_max_energy": after, "bond_distance_cv": cv}
    if n_broken < 0.01 * n_bonds:                                      # sec:demcracking: 1 % of the bonds
        return "NC", info
    if cv > 0.10 or after > 3 * at:                                    # sec:demcracking
        return "IC", info
    return "RC", info


def _gaps(positions, radii, pairs):
    d = np.hypot(*(positions[pairs[:, 0]] - positions[pairs[:, 1]]).T)
    return d - radii[pairs[:, 0]] - radii[pairs[:, 1]]


def _check(positions, radii, bonds, intact, contact_tol):
    positions = np.asarray(positions, dtype=float)
    radii = np.asarray(radii, dtype=float)
    bonds = np.asarray(bonds, dtype=np.int64).reshape(-1, 2)
    intact = np.asarray(intact).astype(bool).ravel()
    if positions.ndim != 2 or positions.shape[1] != 2 or radii.shape != (len(positions),):
        raise ParameterError(f"positions must be (M, 2) and radii (M,), got {positions.shape} and {radii.shape}; "
                             "pass one centre and one radius per bead.")
    if intact.shape != (len(bonds),):
        raise ParameterError(f"intact must have one entry per bond ({len(bonds)}), got {intact.shape}.")
    if not (np.isfinite(contact_tol) and contact_tol >= 0):
        raise ParameterError(f"contact_tol must be >= 0 (a gap over R_wet), got {contact_tol}; "
                             "use e.g. 0.01 * delta_wet.")
    return positions, radii, bonds, intact


def final_clusters(positions, radii, bonds, intact, *, contact_tol):
    """Clusters of a packing: connected parts of the intact-bond plus contact graph.

    Parameters
    ----------
    positions : (M, 2) array_like of float
        Bead centres, over ``R_wet``.
    radii : (M,) array_like of float
        Bead radii, over ``R_wet``.
    bonds : (B, 2) array_like of int
        Bead indices of the bonds of the wet packing.
    intact : (B,) array_like of bool
        Whether each bond is still intact.
    contact_tol : float
        Largest gap ``|x_i - x_j| - (R_i + R_j)`` (over ``R_wet``) at which two beads count as
        touching; >= 0.

    Returns
    -------
    n_clusters : int
    labels : (M,) ndarray of int
        The cluster of each bead, ``0 .. n_clusters - 1``.

    Raises
    ------
    ParameterError
        Arrays of inconsistent shapes, or a negative ``contact_tol``.

    Examples
    --------
    Three beads in a row; the third is 0.1 radii away from the second:

    >>> import numpy as np
    >>> pos = np.array([[0.0, 0.0], [2.0, 0.0], [4.1, 0.0]])
    >>> n, labels = final_clusters(pos, np.ones(3), [[0, 1], [1, 2]], [True, False], contact_tol=0.01)
    >>> int(n), labels.tolist()
    (2, [0, 0, 1])
    """
    positions, radii, bonds, intact = _check(positions, radii, bonds, intact, contact_tol)
    M = len(positions)
    if M == 0:
        return 0, np.zeros(0, np.int64)
    pairs = cKDTree(positions).query_pairs(2.0 * float(radii.max()) + contact_tol, output_type="ndarray")
    pairs = pairs.reshape(-1, 2).astype(np.int64)
    touching = pairs[_gaps(positions, radii, pairs) <= contact_tol]
    edges = np.concatenate([bonds[intact], touching])
    graph = sparse.csr_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(M, M))
    n, labels = connected_components(graph, directed=False)
    return int(n), labels


def classify_closure(positions, radii, bonds, intact, *, contact_tol):
    """Regime by closure of the final state: NC, RC (one cluster, broken pairs closed) or IC.

    Parameters
    ----------
    positions : (M, 2) array_like of float
        Final bead centres, over ``R_wet``.
    radii : (M,) array_like of float
        Final bead radii, over ``R_wet``.
    bonds : (B, 2) array_like of int
        Bead indices of the bonds of the wet packing.
    intact : (B,) array_like of bool
        Whether each bond is intact at the end.
    contact_tol : float
        Largest gap (over ``R_wet``) of a pair in contact; the DEM uses its event-detection
        tolerance ``gap_tol * delta_wet`` (module docstring).

    Returns
    -------
    regime : {"NC", "RC", "IC"}
    info : dict
        Every quantity the rule used: ``n_broken``, ``n_clusters``, ``largest_cluster_fraction``
        (beads in the largest cluster over M), ``n_open_broken``, ``open_broken_fraction`` (over
        the broken bonds; 0 when none broke), ``max_broken_gap`` (largest final gap of a broken
        pair, over ``R_wet``; NaN when none broke) and ``contact_tol``.

    Raises
    ------
    ParameterError
        Arrays of inconsistent shapes, or a negative ``contact_tol``.

    References
    ----------
    Cho et al., Soft Matter 2019, ``sec:demcracking`` (IC: clusters that cannot self-close);
    docs/physics.md section 17.

    Examples
    --------
    Two beads whose bond broke and which ended back in contact: RC; apart: IC.

    >>> import numpy as np
    >>> classify_closure([[0.0, 0.0], [1.99, 0.0]], [1.0, 1.0], [[0, 1]], [False], contact_tol=0.002)[0]
    'RC'
    >>> classify_closure([[0.0, 0.0], [2.3, 0.0]], [1.0, 1.0], [[0, 1]], [False], contact_tol=0.002)[0]
    'IC'
    """
    positions, radii, bonds, intact = _check(positions, radii, bonds, intact, contact_tol)
    n_clusters, labels = final_clusters(positions, radii, bonds, intact, contact_tol=contact_tol)
    broken = bonds[~intact]
    gap = _gaps(positions, radii, broken)
    n_open = int(np.sum(gap > contact_tol))
    sizes = np.bincount(labels) if len(labels) else np.zeros(1)
    info = {"n_broken": len(broken), "n_clusters": n_clusters,
            "largest_cluster_fraction": float(sizes.max() / max(len(positions), 1)),
            "n_open_broken": n_open, "open_broken_fraction": n_open / len(broken) if len(broken) else 0.0,
            "max_broken_gap": float(gap.max()) if len(broken) else float("nan"), "contact_tol": float(contact_tol)}
    if len(broken) == 0:
        return "NC", info
    if n_clusters > 1 or n_open > 0:
        return "IC", info
    return "RC", info
