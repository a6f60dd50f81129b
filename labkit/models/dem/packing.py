"""Initial packings for the DEM (lengths over the wet bead radius).

At the wet state neighbours are precompressed to their equilibrium overlap
``delta_wet`` (``eqn:deltawet``), so bonded centres sit ``2 - delta_wet`` apart,
and every such pair is bonded by a capillary bridge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from labkit._validate import checked
from labkit.params import check_delta_wet

__all__ = ["Packing", "hexagonal_disk", "bonds_within"]


@dataclass(frozen=True)
class Packing:
    """Bead centres, radii and bonds of a packing.

    Attributes
    ----------
    positions : (M, 2) ndarray
        Bead centres, x and y, over ``R_wet``; the disk centre at the origin.
    radii : (M,) ndarray
        Bead radii over ``R_wet`` (1 at the wet state).
    bonds : (B, 2) ndarray of int
        Bonded pairs ``i < j``, sorted.
    """

    positions: np.ndarray
    radii: np.ndarray
    bonds: np.ndarray

    @property
    def M(self) -> int:
        return len(self.radii)

    def packing_radius(self) -> float:
        """Outer radius: the largest centre distance plus that bead's radius."""
        return float(np.max(np.hypot(*self.positions.T) + self.radii))


def bonds_within(positions: np.ndarray, radii: np.ndarray, delta_wet: float, *, rtol: float = 1e-9) -> np.ndarray:
    """Pairs whose centre distance is at most ``R_i + R_j - delta_wet`` (within ``rtol``).

    Neighbour search with a k-d tree (SciPy); returns ``(B, 2)`` sorted pairs ``i < j``.
    """
    positions = np.asarray(positions, dtype=float)
    radii = np.asarray(radii, dtype=float)
    tree = cKDTree(positions)
    reach = 2.0 * radii.max() - delta_wet
    pairs = tree.query_pairs(reach * (1 + rtol), output_type="ndarray")
    if pairs.size == 0:
        return np.zeros((0, 2), dtype=np.int64)
    i, j = pairs[:, 0], pairs[:, 1]
    d = np.hypot(*(positions[i] - positions[j]).T)
    keep = d <= (radii[i] + radii[j] - delta_wet) * (1 + rtol)
    out = np.sort(pairs[keep], axis=1)
    return out[np.lexsort((out[:, 1], out[:, 0]))].astype(np.int64)


def hexagonal_disk(n_spacings: float = 7.0, *, delta_wet: float) -> Packing:
    """Hexagonal monolayer disk: the lattice sites within ``n_spacings`` spacings of the centre.

    The spacing is ``2 - delta_wet`` (wet beads at their equilibrium overlap).
    ``n_spacings = 7`` gives the paper's ``M = 187`` (READINGS table).
    """
    n = float(checked("n_spacings", n_spacings, lo=0.0, fix="Pass the disk radius in lattice spacings, >= 0."))
    d = float(check_delta_wet(delta_wet))
    k = int(np.ceil(n)) + 1
    a, b = np.meshgrid(np.arange(-2 * k, 2 * k + 1), np.arange(-k, k + 1))
    x = a + 0.5 * b
    y = b * np.sqrt(3.0) / 2.0
    keep = np.hypot(x, y) <= n * (1 + 1e-12)
    pos = np.column_stack([x[keep], y[keep]]) * (2.0 - d)
    order = np.lexsort((pos[:, 0], pos[:, 1]))
    pos = pos[order]
    radii = np.ones(len(pos))
    return Packing(positions=pos, radii=radii, bonds=bonds_within(pos, radii, d))
