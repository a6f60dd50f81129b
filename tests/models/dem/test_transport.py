"""Tests of the DEM transport laws (labkit.models.dem.transport)."""

import numpy as np
import pytest

from labkit.models.dem.exposure import exposure
from labkit.models.dem.packing import hexagonal_disk
from labkit.models.dem.transport import volume_rates


def test_beads_lose_exactly_what_evaporates():
    # eqn:volchange: bond flows are antisymmetric, so sum(rate) = sum(evap) to round-off
    p = hexagonal_disk(5, delta_wet=0.3)
    rng = np.random.default_rng(1)
    V = 1 - 0.4 * rng.random(p.M)
    intact = rng.random(len(p.bonds)) > 0.2
    om = exposure(p.positions, p.radii)
    rate, evap = volume_rates(V, p.bonds, intact, om, S=1.3, delta_wet=0.3, Bi=5.0, rho=p.packing_radius())
    assert np.all(evap <= 0) and evap.sum() < 0
    assert rate.sum() == pytest.approx(evap.sum(), rel=1e-12)


def test_bond_flow_is_the_lattice_laplacian_with_coefficient_nine_eighths():
    # READINGS (open questions): on a hexagonal lattice of spacing l the bond term is
    # (9/8) a^2 l D lap V (lengths over R_wet), times rho^2 in the packing's coordinates.
    # A small quadratic field V = 1 - c (x^2 + y^2) about the wet state: D = 1, a^2 = delta/2,
    # l = 2 - delta, lap V = -4c in R_wet units; corrections are O(c) relative
    d, c, rho = 0.35, 1e-7, 10.0
    p = hexagonal_disk(3, delta_wet=d)
    V = 1 - c * np.sum(p.positions**2, axis=1)
    rate, _ = volume_rates(V, p.bonds, np.ones(len(p.bonds), bool), np.zeros(p.M), S=1.3, delta_wet=d,
                           Bi=0.0, rho=rho)
    centre = int(np.argmin(np.hypot(*p.positions.T)))
    expected = rho**2 * 9 / 8 * (d / 2) * (2 - d) * (-4 * c)
    assert rate[centre] == pytest.approx(expected, rel=1e-5)
    # the READINGS estimate 0.33 D_wet at delta_wet = 0.35
    assert 9 / 8 * (d / 2) * (2 - d) == pytest.approx(0.33, abs=0.01)


def test_broken_bonds_carry_no_water():
    p = hexagonal_disk(2, delta_wet=0.3)
    V = np.linspace(0.5, 1.0, p.M)
    rate, _ = volume_rates(V, p.bonds, np.zeros(len(p.bonds), bool), np.zeros(p.M), S=1.3, delta_wet=0.3,
                           Bi=1.0, rho=5.0)
    np.testing.assert_array_equal(rate, 0.0)


def test_dry_beads_do_not_evaporate():
    # eqn:discreteboundaryflow is proportional to V - V_dry
    V = np.full(3, 1.3**-3)
    _, evap = volume_rates(V, np.zeros((0, 2), int), np.zeros(0, bool), np.ones(3), S=1.3, delta_wet=0.3,
                           Bi=10.0, rho=5.0)
    np.testing.assert_allclose(evap, 0.0, atol=1e-15)
