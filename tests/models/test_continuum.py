"""Tests of the analytical continuum model (labkit.models.continuum)."""

from functools import cache

import mpmath as mp
import numpy as np
import pytest
from scipy import optimize, special

from labkit.errors import ParameterError
from labkit.models import continuum
from labkit.params import eps_dry

S, DW = 1.3, 0.35  # the paper's modelling values (READINGS table)


# ---------------------------------------------------------------- eigenvalues

@pytest.mark.parametrize("Bi", [1e-3, 0.1, 1.0, 7.0, 100.0, 1e4])
def test_roots_lie_in_their_brackets_and_solve_the_equation(Bi):
    n = 60
    lam = continuum.biot_roots(Bi, n)
    j0 = special.jn_zeros(0, n)
    j1 = np.concatenate(([0.0], special.jn_zeros(1, n - 1)))
    # root k lies between j_{1,k-1} and j_{0,k} (lambda J1/J0 rises from 0 to +inf there)
    assert np.all(lam > j1) and np.all(lam < j0)
    # the Newton correction res / g' that the residual of g = lambda J1 - Bi J0 still implies
    # is a few ulps of lambda (the residual itself is limited by the Bessel routines' accuracy)
    res = lam * special.j1(lam) - Bi * special.j0(lam)
    dg = lam * special.j0(lam) + Bi * special.j1(lam)
    assert np.max(np.abs(res / dg) / np.maximum(lam, 1e-300)) < 1e-13


def test_roots_agree_with_brentq():
    Bi = 2.5
    lam = continuum.biot_roots(Bi, 10)
    j0 = special.jn_zeros(0, 10)
    j1 = np.concatenate(([0.0], special.jn_zeros(1, 9)))
    ref = [optimize.brentq(lambda x: x * special.j1(x) - Bi * special.j0(x), a + 1e-12, b - 1e-12, xtol=1e-15)
           for a, b in zip(j1, j0, strict=True)]
    np.testing.assert_allclose(lam, ref, rtol=1e-13)  # both converge to a few ulps


def test_roots_broadcast_and_limits():
    lam = continuum.biot_roots(np.array([[0.0], [np.inf]]), 3)
    assert lam.shape == (2, 1, 3)
    np.testing.assert_allclose(lam[0, 0], [0.0, *special.jn_zeros(1, 2)], atol=1e-15)  # Bi = 0: J1 zeros
    np.testing.assert_allclose(lam[1, 0], special.jn_zeros(0, 3), rtol=1e-15)       # Bi = inf: J0 zeros
    # small Bi: lambda_1 ~ sqrt(2 Bi) (J1(x)/J0(x) ~ x/2)
    assert continuum.biot_roots(1e-6, 1)[0] == pytest.approx(np.sqrt(2e-6), rel=1e-6)


# ------------------------------------------------ independent reference (mpmath)

mp.mp.dps = 30


@cache
def _mp_modes(Bi, N):
    """Roots and coefficients at 30 digits, bracketed by mpmath's own Bessel zeros."""
    out = []
    for k in range(1, N + 1):
        a = mp.mpf(0) if k == 1 else mp.besseljzero(1, k - 1)
        b = mp.besseljzero(0, k)
        g = lambda x: x * mp.besselj(1, x) - Bi * mp.besselj(0, x)  # noqa: E731
        lam = mp.findroot(g, (a + mp.mpf("1e-25"), b - mp.mpf("1e-25")), solver="anderson")
        J0, J1 = mp.besselj(0, lam), mp.besselj(1, lam)
        out.append((lam, 2 * J1 / (lam * (J0**2 + J1**2))))
    return out


def _mp_fields(r, tau, Bi):
    """psi, u_r/eps_dry and sigma/(E eps_dry) by direct summation at 30 digits."""
    # enough terms that exp(-lambda^2 tau) < 1e-25 for the last one
    N = int(np.sqrt(58 / tau) / np.pi) + 3
    r = mp.mpf(r)
    psi = u = sig = mp.mpf(0)
    for lam, C in _mp_modes(mp.mpf(Bi), N):
        e = mp.exp(-lam**2 * tau)
        J0r, J1r, J1 = mp.besselj(0, lam * r), mp.besselj(1, lam * r), mp.besselj(1, lam)
        psi += C * e * J0r
        u += 2 * C / (3 * lam) * (r * J1 + 2 * J1r) * e
        if r > 0:
            sig += C / lam * (r * J1 + J1r - r * lam * J0r) * e / r
        else:
            sig += C / lam * (J1 + lam / 2 - lam) * e
    return float(psi), float(r - u), float(-sig)


CASES = [(1e-3, 1e-4), (3.0, 1e-4), (3.0, 0.05), (3.0, 1.0), (1e4, 1e-4), (1e4, 0.02)]


@pytest.mark.parametrize("Bi,tau", CASES)
def test_fields_match_a_30_digit_reference(Bi, tau):
    # the accuracy target: 1e-8 absolute for 0 <= r <= 1, tau >= 1e-4, 1e-3 <= Bi <= 1e4
    r = np.array([0.0, 0.3, 0.9, 0.99, 1.0])
    e = eps_dry(S, DW)
    ref = np.array([_mp_fields(ri, tau, Bi) for ri in r])
    np.testing.assert_allclose(continuum.water_content(r, tau, Bi), ref[:, 0], rtol=0, atol=1e-8)
    np.testing.assert_allclose(continuum.displacement(r, tau, Bi, S, DW), e * ref[:, 1], rtol=0, atol=1e-8)
    np.testing.assert_allclose(continuum.hoop_stress(r, tau, Bi, S, DW), e * ref[:, 2], rtol=0, atol=1e-8)


# ------------------------------------------------------------------ identities

def test_displacement_tends_to_uniform_dry_strain():
    # tau -> infinity: every bead at its dry size, u_r = eps_dry * r (eqn:analyticalur)
    r = np.linspace(0.0, 1.0, 21)
    u = continuum.displacement(r, 50.0, 3.0, S, DW)
    np.testing.assert_allclose(u, eps_dry(S, DW) * r, rtol=0, atol=1e-12)


def test_initial_state_is_wet_and_unstressed():
    r = np.linspace(0.0, 1.0, 11)
    np.testing.assert_array_equal(continuum.water_content(r, 0.0, 5.0), 1.0)
    np.testing.assert_array_equal(continuum.displacement(r, 0.0, 5.0, S, DW), 0.0)
    np.testing.assert_array_equal(continuum.hoop_stress(r, 0.0, 5.0, S, DW), 0.0)


@pytest.mark.parametrize("Bi", [0.05, 1.0, 30.0])
def test_edge_stress_is_difference_of_mean_and_edge_water(Bi):
    # READINGS 5: sigma_tt(1, tau) / E = -eps_dry (psi_mean - psi(1)); the two sides use
    # different kernels of the series (stress vs psi and its area average)
    tau = np.geomspace(1e-3, 3.0, 40)
    lhs = continuum.edge_hoop_stress(tau, Bi, S, DW)
    rhs = -eps_dry(S, DW) * (continuum.mean_water_content(tau, Bi) - continuum.water_content(1.0, tau, Bi))
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-13)


@pytest.mark.parametrize("Bi", [0.05, 1.0, 30.0])
def test_edge_displacement_is_mean_shrinkage(Bi):
    # READINGS 5: u_r(1, tau) = eps_dry (1 - psi_mean)
    tau = np.geomspace(1e-3, 3.0, 40)
    lhs = continuum.displacement(1.0, tau, Bi, S, DW)
    rhs = eps_dry(S, DW) * (1 - continuum.mean_water_content(tau, Bi))
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-13)


def test_mean_water_content_matches_quadrature_of_psi():
    # psi_mean = 2 int_0^1 psi r dr, by Gauss-Legendre quadrature (60 nodes: exact to round-off
    # for a profile this smooth at tau = 0.02)
    x, w = np.polynomial.legendre.leggauss(60)
    r = 0.5 * (x + 1)
    psi = continuum.water_content(r, 0.02, 4.0)
    assert continuum.mean_water_content(0.02, 4.0) == pytest.approx(np.sum(w * 0.5 * 2 * r * psi), abs=1e-12)


@pytest.mark.parametrize("Bi", [0.2, 2.0, 20.0])
def test_edge_velocity_is_two_eps_bi_psi_edge(Bi):
    # d u_r(1)/d tau = -eps_dry d psi_mean / d tau = 2 eps_dry Bi psi(1, tau) (integrating the
    # diffusion equation over the disk with eqn:bc); checked by central differences (step 1e-6:
    # truncation ~1e-12 relative, round-off ~1e-10)
    tau = np.array([1e-3, 1e-2, 0.1, 0.5])
    h = 1e-6
    v = (continuum.packing_radius(tau + h, Bi, S, DW) - continuum.packing_radius(tau - h, Bi, S, DW)) / (2 * h)
    expected = 2 * eps_dry(S, DW) * Bi * continuum.water_content(1.0, tau, Bi)
    np.testing.assert_allclose(v, expected, rtol=1e-6)


@pytest.mark.parametrize("Bi", [0.1, 1.0, 10.0])
def test_initial_edge_velocity_is_two_eps_bi(Bi):
    # psi(1, tau) -> 1 as tau -> 0, like 1 - 2 Bi sqrt(tau / pi) (semi-infinite Robin problem);
    # so the initial edge velocity is 2 eps_dry Bi. At tau = 1e-4 the deficit is below
    # 2.3 Bi sqrt(tau/pi) (15 % margin over the leading term for the curvature correction).
    tau = 1e-4
    psi1 = continuum.water_content(1.0, tau, Bi)
    assert 0 < 1 - psi1 < 2.3 * Bi * np.sqrt(tau / np.pi)


def test_no_drying_and_dirichlet_limits():
    r = np.linspace(0, 1, 5)
    np.testing.assert_allclose(continuum.water_content(r, 0.3, 0.0), 1.0, atol=1e-15)
    assert continuum.water_content(1.0, 0.3, np.inf) == pytest.approx(0.0, abs=1e-12)


# ----------------------------------------------------------------- broadcasting

def test_grid_and_scattered_points_agree():
    r = np.linspace(0, 1, 37)[:, None]
    tau = np.geomspace(1e-4, 2, 23)[None, :]
    grid = continuum.water_content(r, tau, 6.0)
    assert grid.shape == (37, 23)
    rng = np.random.default_rng(0)
    i = rng.integers(0, 37, 50)
    j = rng.integers(0, 23, 50)
    pts = continuum.water_content(r[i, 0], tau[0, j], 6.0)
    np.testing.assert_allclose(pts, grid[i, j], rtol=0, atol=1e-14)


def test_broadcasts_over_bi():
    Bi = np.array([0.5, 5.0, 50.0])
    out = continuum.water_content(0.8, 0.1, Bi)
    expected = [continuum.water_content(0.8, 0.1, b) for b in Bi]
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-15)
    assert isinstance(continuum.water_content(0.8, 0.1, 5.0), float)


# --------------------------------------------------------------- maximum stress

@pytest.mark.parametrize("Bi", [1e-3, 0.1, 2.0, 50.0, 1e4])
def test_max_hoop_stress_is_the_maximum_over_time(Bi):
    tau_star = continuum.time_of_max_hoop_stress(Bi)
    tau = np.concatenate([np.geomspace(tau_star / 30, tau_star * 30, 601), [tau_star]])
    sig = continuum.edge_hoop_stress(tau, Bi, S, DW)
    smax = continuum.max_hoop_stress(Bi, S, DW)
    assert smax >= sig.max() - 1e-14                      # nothing on a fine grid is larger
    assert smax == pytest.approx(sig[-1], rel=1e-12)      # reached at the reported time
    assert smax == pytest.approx(sig.max(), rel=1e-5)     # grid spacing 1.2 %: quadratic peak error


def test_max_stress_large_bi_asymptote():
    # Bi -> inf: psi(1) ~ 1/(Bi sqrt(pi tau)), psi_mean ~ 1 - 4 sqrt(tau/pi): peak at tau ~ 1/(4 Bi)
    # with g_max ~ 1 - 4/sqrt(pi Bi) (leading terms; 1 % margin for the next order at Bi = 1e4)
    Bi = 1e4
    assert continuum.time_of_max_hoop_stress(Bi) == pytest.approx(1 / (4 * Bi), rel=0.05)
    g = continuum.max_hoop_stress(Bi, S, DW) / -eps_dry(S, DW)
    assert g == pytest.approx(1 - 4 / np.sqrt(np.pi * Bi), rel=0.01)


def test_generic_stress_approximation_bounds():
    # READINGS 7: within about 15 % of the exact maximum for roughly 5 < Bi < 1e4; at Bi = 0.1
    # the exact value is 2.3 times larger
    Bi = np.geomspace(5, 1e4, 25)
    ratio = continuum.max_hoop_stress_approx(Bi, S, DW) / continuum.max_hoop_stress(Bi, S, DW)
    assert np.all(np.abs(ratio - 1) < 0.15)
    low = continuum.max_hoop_stress(0.1, S, DW) / continuum.max_hoop_stress_approx(0.1, S, DW)
    assert low == pytest.approx(2.3, abs=0.05)


# ------------------------------------------------------------------------ errors

@pytest.mark.parametrize("kw,match", [
    (dict(r=1.5), "r must lie in"),
    (dict(tau=-1.0), "tau must lie in"),
    (dict(Bi=-2.0), "Bi must lie in"),
    (dict(Bi=np.nan), "Bi must lie in"),
])
def test_bad_arguments_raise(kw, match):
    args = dict(r=0.5, tau=0.1, Bi=1.0) | kw
    with pytest.raises(ParameterError, match=match):
        continuum.water_content(**args)


def test_zero_roots_requested_raises_a_parameter_error():
    # a labkit error (the CLI maps it to exit 2), naming the argument and its range
    with pytest.raises(ParameterError, match="n must be an integer >= 1, got 0"):
        continuum.biot_roots(1.0, 0)


def test_bad_shrink_ratio_raises():
    with pytest.raises(ParameterError, match="S must lie in"):
        continuum.displacement(0.5, 0.1, 1.0, 0.9, DW)


@pytest.mark.parametrize("kernel", ["water_content", "displacement", "hoop_stress"])
def test_scattered_pairs_path_matches_the_grid_path(kernel):
    # 1500 distinct (r, tau) pairs are evaluated pair by pair with per-point term counts
    # (not as an outer product); the diagonal of the full grid is the same quantity
    rng = np.random.default_rng(3)
    r = rng.random(1500)
    tau = 10 ** rng.uniform(-4, 0.5, 1500)
    fn = getattr(continuum, kernel)
    extra = () if kernel == "water_content" else (S, DW)
    pairs = fn(r, tau, 7.0, *extra)
    grid = fn(r[:, None], tau[None, :], 7.0, *extra)
    # both are truncated series with tails below 1e-11 (n_terms); they differ by the tails
    np.testing.assert_allclose(pairs, np.diag(grid), rtol=0, atol=1e-10)


def test_max_hoop_stress_is_zero_when_beads_expand():
    # below S_NC eps_dry can be > 0 (docs/physics.md 4): the edge is then only ever in
    # compression and the largest hoop stress is the wet state's 0
    assert eps_dry(1.05, 0.35) > 0
    assert continuum.max_hoop_stress(10.0, 1.05, 0.35) == 0.0
    assert np.all(continuum.edge_hoop_stress(np.geomspace(1e-3, 1, 20), 10.0, 1.05, 0.35) <= 0)
