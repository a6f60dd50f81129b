"""Tests of the DEM force laws (labkit.models.dem.forces)."""

import numpy as np
import pytest

from labkit.models.dem.forces import capillary_force, hertz_force, net_forces
from labkit.models.dem.packing import hexagonal_disk
from labkit.params import delta_hat_pair, k_hat


def _pair(sep, V=(1.0, 1.0), delta_wet=0.22, bonded=True):
    V = np.asarray(V)
    radii = np.cbrt(V)
    K = np.asarray(k_hat(V, delta_wet))
    pos = np.array([[0.0, 0.0], [sep, 0.0]])
    d_ij = np.array([delta_hat_pair(V[0], V[1], delta_wet)])
    return net_forces(pos, radii, K, np.array([[0, 1]]), np.array([bonded]), d_ij)


@pytest.mark.parametrize("V", [(1.0, 1.0), (0.7, 0.45)])
def test_two_beads_are_in_equilibrium_at_their_precompression(V):
    # eqn:dimensionaldelta: Hertz (eqn:contactforce) and capillary (eqn:cap) balance at d = delta_ij
    radii = np.cbrt(np.asarray(V))
    d = delta_hat_pair(V[0], V[1], 0.22)
    F = _pair(radii.sum() - d, V)
    np.testing.assert_allclose(F, 0.0, atol=1e-14)


def test_stretched_bond_attracts_and_compressed_pair_repels():
    F_far = _pair(2.0 - 0.5 * 0.22)   # less overlap than equilibrium: net attraction
    assert F_far[1, 0] < 0 < F_far[0, 0]
    F_near = _pair(2.0 - 2 * 0.22)    # more overlap: net repulsion
    assert F_near[1, 0] > 0 > F_near[0, 0]


def test_unbonded_contact_only_repels():
    F = _pair(2.0 - 0.1, bonded=False)
    expected = hertz_force(0.1, 1.0, 1.0, k_hat(1.0, 0.22), k_hat(1.0, 0.22))
    assert F[1, 0] == pytest.approx(expected, rel=1e-14)
    F_apart = _pair(2.5, bonded=False)
    np.testing.assert_array_equal(F_apart, 0.0)


def test_hertz_formula_written_out():
    # eqn:contactforce with E_bar = 9K/16 for identical beads (READINGS 4), R_bar = R/2
    K, R, dd = 6.0, 1.0, 0.05
    assert hertz_force(dd, R, R, K, K) == pytest.approx(4 / 3 * 9 * K / 16 * np.sqrt(R / 2) * dd**1.5, rel=1e-14)
    assert capillary_force(R, R, 0.22) == pytest.approx(np.sqrt(0.22 / 2), rel=1e-14)


def test_forces_on_the_wet_disk_vanish_and_sum_to_zero():
    # the wet hexagonal disk is built at the equilibrium spacing: every bead is balanced;
    # after a random displacement the forces still sum to zero (Newton's third law)
    p = hexagonal_disk(5, delta_wet=0.22)
    K = np.full(p.M, k_hat(1.0, 0.22))
    d_ij = np.full(len(p.bonds), 0.22)
    intact = np.ones(len(p.bonds), bool)
    F = net_forces(p.positions, p.radii, K, p.bonds, intact, d_ij)
    assert np.abs(F).max() < 1e-12
    rng = np.random.default_rng(0)
    F2 = net_forces(p.positions + 0.02 * rng.standard_normal(p.positions.shape), p.radii, K, p.bonds, intact, d_ij)
    assert np.abs(F2).max() > 1e-3
    np.testing.assert_allclose(F2.sum(axis=0), 0.0, atol=1e-12)
