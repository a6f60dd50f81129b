"""Tests of DEM packings and the line-of-sight exposure (labkit.models.dem)."""

import numpy as np
import pytest

from labkit.models.dem.exposure import exposure
from labkit.models.dem.packing import bonds_within, hexagonal_disk


def test_paper_disk_has_187_beads_and_hexagonal_bonds():
    # READINGS table: the hexagonal sites within 7 diameters of the centre, M = 187
    p = hexagonal_disk(7, delta_wet=0.22)
    assert p.M == 187
    # every bond at the wet equilibrium spacing 2 - delta_wet (eqn:deltawet); interior beads
    # have 6 bonds; bond count of a hexagonal patch: 3 M - (edge beads) - 3 for a convex patch
    d = np.hypot(*(p.positions[p.bonds[:, 0]] - p.positions[p.bonds[:, 1]]).T)
    np.testing.assert_allclose(d, 2 - 0.22, rtol=1e-12)
    coord = np.bincount(p.bonds.ravel(), minlength=p.M)
    r = np.hypot(*p.positions.T)
    assert np.all(coord[r < 5.5 * (2 - 0.22)] == 6)
    assert coord.max() == 6 and coord.min() >= 2


def test_bonds_respect_unequal_radii():
    pos = np.array([[0.0, 0.0], [1.8, 0.0], [4.0, 0.0]])
    radii = np.array([1.0, 1.0, 0.5])
    # pair 0-1 at 1.8 <= 2 - 0.2; pair 1-2 at 2.2 > 1.5 - 0.2: not bonded
    np.testing.assert_array_equal(bonds_within(pos, radii, 0.2), [[0, 1]])


def test_isolated_bead_is_fully_exposed():
    assert exposure(np.array([[0.0, 0.0]]), np.array([1.0]))[0] == 1.0


def test_interior_bead_is_hidden_and_edge_beads_are_partly_exposed():
    p = hexagonal_disk(4, delta_wet=0.3)
    om = exposure(p.positions, p.radii)
    centre = int(np.argmin(np.hypot(*p.positions.T)))
    assert om[centre] == 0.0                    # six touching neighbours cover every direction
    r = np.hypot(*p.positions.T)
    edge = r > r.max() - 1e-9
    assert np.all((om[edge] > 0.2) & (om[edge] < 0.6))


def test_flat_edge_exposure_from_the_centre():
    # A bead in the middle of the straight top row of a hexagonal slab. Seen from its centre,
    # the slab hides the lower half-plane and the two row neighbours at distance l = 2 - delta
    # hide asin(1/l) above the horizon on each side, so omega = (pi - 2 asin(1/l)) / (2 pi):
    # 1/3 for touching beads, 0.30 at delta = 0.3. (The "about 1/2" holds only if the
    # neighbours' arcs are neglected; see the closing note of this stop.)
    d = 0.3
    l = 2 - d
    rows = []
    for k in range(6):                       # 6 rows of 61 beads, hexagonal stacking
        x = (np.arange(-30, 31) + 0.5 * (k % 2)) * l
        rows.append(np.column_stack([x, np.full_like(x, -k * l * np.sqrt(3) / 2)]))
    pos = np.vstack(rows)
    om = exposure(pos, np.ones(len(pos)))
    expected = (np.pi - 2 * np.arcsin(1 / l)) / (2 * np.pi)
    # the far beads of the top row (30 on each side) hide a further sum of asin(1/(k l)) -
    # already inside the nearest neighbour's arc, so nothing; the slab's own far beads lie
    # below the horizon: agreement to round-off
    assert om[30] == pytest.approx(expected, abs=1e-12)
