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
from labkit.models.dem._doc import dem_doc
from labkit.params import check_delta_wet

__all__ = ["Packing", "bonds_within", "from_measured", "hexagonal_disk", "hexagonal_disk_count", "polydisperse_disk"]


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


@dem_doc
def bonds_within(positions: np.ndarray, radii: np.ndarray, delta_wet: float, *, rtol: float = 1e-9) -> np.ndarray:
    """Pairs whose centre distance is at most ``R_i + R_j - delta_wet`` (within ``rtol``).

    {params: positions, radii, delta_wet}
    rtol : float
        Relative tolerance on the distance.

    Returns
    -------
    (B, 2) ndarray of int
        Bonded pairs ``i < j``, sorted (neighbour search with SciPy's k-d tree).

    Examples
    --------
    >>> import numpy as np
    >>> bonds_within(np.array([[0.0, 0.0], [1.78, 0.0], [5.0, 0.0]]), np.ones(3), 0.22).tolist()
    [[0, 1]]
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


def _hex_lattice(k: int) -> tuple[np.ndarray, np.ndarray]:
    """x and y (flat, unit spacing) of the hexagonal lattice sites ``(a + b/2, b sqrt(3)/2)``.

    ``a`` runs over ``[-2k, 2k]`` and ``b`` over ``[-k, k]``.
    """
    a, b = np.meshgrid(np.arange(-2 * k, 2 * k + 1), np.arange(-k, k + 1))
    return (a + 0.5 * b).ravel(), (b * np.sqrt(3.0) / 2.0).ravel()


def _wet_lattice(x: np.ndarray, y: np.ndarray, order: np.ndarray, delta_wet: float) -> Packing:
    """Unit beads at the lattice sites ``order`` picks, spaced ``2 - delta_wet`` and bonded to their neighbours."""
    pos = np.column_stack([x[order], y[order]]) * (2.0 - delta_wet)
    radii = np.ones(len(pos))
    return Packing(positions=pos, radii=radii, bonds=bonds_within(pos, radii, delta_wet))


@dem_doc
def hexagonal_disk(n_spacings: float = 7.0, *, delta_wet: float) -> Packing:
    """Hexagonal monolayer disk: the lattice sites within ``n_spacings`` spacings of the centre.

    The spacing is ``2 - delta_wet`` (wet beads at their equilibrium overlap).
    ``n_spacings = 7`` gives the paper's ``M = 187`` (READINGS table).

    Parameters
    ----------
    n_spacings : float
        Radius of the disk in lattice spacings, >= 0.
    {entries: delta_wet}

    Returns
    -------
    Packing
        Centres, unit radii and lattice bonds.

    {raises: If ``n_spacings`` is negative or ``delta_wet`` out of its range.}

    Examples
    --------
    The paper's disk of 187 beads and its 510 lattice bonds:

    >>> disk = hexagonal_disk(7, delta_wet=0.22)
    >>> [disk.M, disk.bonds.shape[0]]
    [187, 510]
    """
    n = float(checked("n_spacings", n_spacings, lo=0.0, fix="Pass the disk radius in lattice spacings, >= 0."))
    d = float(check_delta_wet(delta_wet))
    x, y = _hex_lattice(int(np.ceil(n)) + 1)
    keep = np.hypot(x, y) <= n * (1 + 1e-12)
    x, y = x[keep], y[keep]
    return _wet_lattice(x, y, np.lexsort((x, y)), d)


@dem_doc
def hexagonal_disk_count(M: int, *, delta_wet: float) -> Packing:
    """The ``M`` hexagonal lattice sites nearest the centre (ties broken by angle).

    For ``M = 187`` these are exactly the sites within 7 spacings
    (:func:`hexagonal_disk`).

    Parameters
    ----------
    M : int
        Number of beads, >= 1.
    {entries: delta_wet}

    Returns
    -------
    Packing
        ``M`` unit beads on the lattice, spaced ``2 - delta_wet``, with their lattice bonds.

    {raises: If ``M < 1`` or ``delta_wet`` is out of its range.}

    Examples
    --------
    >>> p = hexagonal_disk_count(19, delta_wet=0.22)
    >>> p.M, len(p.bonds)
    (19, 42)
    """
    M = int(checked("M", M, lo=1, fix="M is the number of beads, at least 1."))
    d = float(check_delta_wet(delta_wet))
    x, y = _hex_lattice(int(np.ceil(np.sqrt(M / 3.0))) + 3)
    r = np.round(np.hypot(x, y), 9)
    return _wet_lattice(x, y, np.lexsort((np.arctan2(y, x), r))[:M], d)


@dem_doc
def from_measured(positions, radii, *, delta_wet: float, bond_tolerance: float = 0.05) -> Packing:
    """A packing from measured bead centres and radii (in units of the mean wet radius).

    Pairs whose centre distance is within ``bond_tolerance`` (relative) of
    ``R_i + R_j - delta_wet`` or closer are bonded. Relax it to the wet
    equilibrium before drying (:func:`labkit.models.dem.simulate.simulate`
    does).

    Parameters
    ----------
    positions : (M, 2) array_like
        Measured centres, in units of the mean wet radius.
    radii : (M,) array_like
        Measured radii, same unit, > 0.
    {entries: delta_wet}
    bond_tolerance : float
        Relative tolerance on the bonded distance.

    Returns
    -------
    Packing
        Copies of the centres and radii, with the bonds of the pairs that touch.

    {raises: If the shapes do not match, a radius is not positive or ``delta_wet`` is out of its range.}

    Examples
    --------
    >>> p = from_measured([[0.0, 0.0], [1.8, 0.0], [4.0, 0.0]], [1.0, 1.0, 1.0], delta_wet=0.22)
    >>> p.bonds.tolist()
    [[0, 1]]
    """
    pos = np.asarray(positions, dtype=float)
    rad = np.asarray(radii, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 2 or rad.shape != (pos.shape[0],):
        from labkit.errors import ParameterError

        raise ParameterError(
            f"positions must be (M, 2) and radii (M,), got {pos.shape} and {rad.shape}; "
            "pass one row (x, y) and one radius per bead."
        )
    checked("radii", rad, lo=0.0, lo_open=True, fix="Radii are positive, in units of the mean wet radius.")
    d = float(check_delta_wet(delta_wet))
    return Packing(positions=pos.copy(), radii=rad.copy(), bonds=bonds_within(pos, rad, d, rtol=bond_tolerance))


@dem_doc
def polydisperse_disk(M: int, *, delta_wet: float, polydispersity: float, seed: int = 0) -> Packing:
    """A disk of ``M`` beads with log-normal wet radii of relative spread ``polydispersity``.

    Radii (mean 1) are drawn from a log-normal with coefficient of variation
    ``polydispersity``, placed on the hexagonal disk of :func:`hexagonal_disk_count`
    with the lattice scaled to the mean size and bonded to their lattice neighbours.
    The caller relaxes it to the wet equilibrium (``simulate`` does), which
    disorders the positions.

    Parameters
    ----------
    M : int
        Number of beads.
    {entries: delta_wet}
    polydispersity : float
        Coefficient of variation of the wet radii, 0 to 0.5 (0: the hexagonal disk).
    seed : int
        Seed of the random radii.

    Returns
    -------
    Packing
        The lattice centres and bonds of :func:`hexagonal_disk_count`, with the drawn radii.

    {raises: If ``polydispersity`` is outside [0, 0.5].}

    Examples
    --------
    >>> p = polydisperse_disk(19, delta_wet=0.22, polydispersity=0.1, seed=0)
    >>> p.M, bool(0.9 < p.radii.mean() < 1.1)
    (19, True)
    """
    p = checked("polydispersity", polydispersity, lo=0.0, hi=0.5,
                fix="Give the relative spread (standard deviation over mean) of the wet radii, 0 to 0.5.")
    base = hexagonal_disk_count(M, delta_wet=delta_wet)
    if p == 0:
        return base
    rng = np.random.default_rng(seed)
    s2 = np.log1p(float(p) ** 2)
    radii = rng.lognormal(-0.5 * s2, np.sqrt(s2), size=base.M)
    return Packing(positions=base.positions.copy(), radii=radii, bonds=base.bonds.copy())
