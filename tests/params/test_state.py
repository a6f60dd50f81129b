"""Tests of the state variables and material properties (labkit.params)."""

import math

import numpy as np
import pytest

from labkit import params
from labkit.errors import ParameterError


def test_eps_dry_is_the_strain_at_the_dry_volume():
    # eqn:edry is eqn:actualshrinkagestrain at V_hat = S^-3; both vanish at the wet state
    S, d = np.array([1.1, 1.3, 1.8]), 0.35
    np.testing.assert_allclose(params.shrinkage_strain(S**-3.0, d), params.eps_dry(S, d), rtol=0, atol=1e-15)
    assert params.shrinkage_strain(1.0, d) == pytest.approx(0.0, abs=1e-15)


def test_linear_strain_matches_nonlinear_at_both_ends():
    S, d = 1.3, 0.35
    assert params.shrinkage_strain_linear(1.0, S, d) == 0.0
    assert params.shrinkage_strain_linear(0.0, S, d) == pytest.approx(params.eps_dry(S, d))


def test_hertz_capillary_equilibrium_gives_delta_wet():
    # READINGS 4: identical beads, E_bar = 9K/16; (4/3) E_bar R_bar^(1/2) d^(3/2) = 2 pi gamma
    # (d R_bar)^(1/2) at d = 8 pi gamma / (3 K R) R (eqn:deltawet)
    K, R, g = 3.0e4, 67e-6, 0.072
    d = params.delta_wet_from_modulus(K, R * 1e6, gamma_n_m=g) * R
    E_bar = 1 / (2 * (1 - params.NU**2) / K)
    assert E_bar == pytest.approx(9 * K / 16)
    R_bar = R / 2
    f_con = 4 / 3 * E_bar * R_bar**0.5 * d**1.5
    f_cap = 2 * math.pi * g * (d * R_bar) ** 0.5
    assert f_con == pytest.approx(f_cap, rel=1e-12)


def test_k_hat_wet_and_delta_round_trip():
    # K_hat = K R / (2 pi gamma) and delta_wet = 4 / (3 K_hat) (eqn:deltawet)
    K, R, g = 5.0e4, 67.0, 0.072
    d = params.delta_wet_from_modulus(K, R, gamma_n_m=g)
    assert params.k_hat_wet(d) == pytest.approx(K * R * 1e-6 / (2 * math.pi * g), rel=1e-12)


def test_e_hat_matches_the_dimensional_modulus():
    # READINGS 1: E_hat = E R_wet / (2 pi gamma) with E from eqn:effmodulus
    K, R, g = 5.0e4, 67.0, 0.072
    d = params.delta_wet_from_modulus(K, R, gamma_n_m=g)
    E = params.effective_modulus_pa(K, R, gamma_n_m=g)
    assert params.e_hat(d) == pytest.approx(E * R * 1e-6 / (2 * math.pi * g), rel=1e-12)


def test_dry_capillary_force_is_the_pair_force_of_dry_beads():
    S, d = 1.4, 0.22
    dry = params.capillary_force_hat(1 / S, 1 / S, params.delta_hat(S**-3.0, d))
    assert params.f_cap_dry_hat(S, d) == pytest.approx(dry, rel=1e-13)
    assert params.f_cap_dry_hat(1.0 + 1e-12, d) == pytest.approx(math.sqrt(d / 2), rel=1e-9)


def test_pair_precompression_of_identical_beads():
    V = np.array([1.0, 0.7, 0.4])
    np.testing.assert_allclose(params.delta_hat_pair(V, V, 0.3), params.delta_hat(V, 0.3), rtol=1e-14)


def test_scaling_laws_are_consistent():
    # D = kappa K / (mu V_hat) (sec:scaling): D_hat = (kappa/kappa_wet)(K/K_wet)/V_hat
    V = np.geomspace(0.2, 1, 9)
    d = 0.35
    k_ratio = np.asarray(params.k_hat(V, d)) / params.k_hat_wet(d)
    np.testing.assert_allclose(params.d_hat(V), params.permeability_ratio(V) * k_ratio / V, rtol=1e-13)
    # delta = 4 / (3 K_hat) at every state (eqn:delta)
    np.testing.assert_allclose(params.delta_hat(V, d), 4 / (3 * np.asarray(params.k_hat(V, d))), rtol=1e-13)


def test_friction_parameter():
    # eqn:f; READINGS table: f = sqrt(187) F_fr_hat for the DEM disk
    assert params.friction_parameter(187, 0.053, 1) == pytest.approx(math.sqrt(187) * 0.053)
    assert params.friction_parameter(400, 0.05, 2) == pytest.approx(0.5)


def test_biot_number_units():
    # h = 1 um/s, R = 1 mm, D = 1e-6 cm^2/s = 1e-10 m^2/s: Bi = 1e-6 * 1e-3 / 1e-10 = 10
    assert params.biot_number_continuum(1.0, 1000.0, 1e-6) == pytest.approx(10.0)


def test_public_biot_number_is_the_dem_one_with_the_same_continuum_limit():
    S, d = 1.3, 0.35
    Bi = params.biot_number(1.0, 1000.0, 1e-6, S, d)
    assert params.biot_dem_to_continuum(Bi, S, d) == pytest.approx(10.0, rel=1e-13)  # round trip
    # the factor written out: K = (3 sqrt 3 / 2) l omega (1 - d/2)^2 (-eps) / ((9/16) d l), flat edge
    l = 2 - d
    om = (np.pi - 2 * np.arcsin(1 / l)) / (2 * np.pi)
    K = 1.5 * np.sqrt(3) * l * om * (1 - d / 2) ** 2 * -params.eps_dry(S, d) / (9 / 16 * d * l)
    assert Bi == pytest.approx(10.0 / K, rel=1e-13)
    # below S_NC eps_dry may be >= 0: the DEM law removes no water and Bi is infinite
    assert np.isinf(params.biot_number(1.0, 1000.0, 1e-6, 1.01, d))


def test_dem_time_factor_is_the_readings_estimate():
    # READINGS (open questions): about (9/8) a^2 l D_wet, 0.33 D_wet at delta_wet = 0.35
    assert params.dem_diffusivity_factor(0.35) == pytest.approx(0.33, abs=0.01)
    assert params.tau_continuum_to_dem(params.tau_dem_to_continuum(2.0, 0.3), 0.3) == pytest.approx(2.0)


def test_flat_edge_exposure_of_touching_beads_is_one_third():
    # delta -> 0: neighbours at l = 2 hide asin(1/2) = 30 degrees on each side of the open half
    assert params.flat_edge_exposure(1e-12) == pytest.approx(1 / 3, rel=1e-9)


def test_monolayer_bead_count_against_a_lattice_count():
    # count hexagonal sites with centres within R_pack - R_bead; the area estimate is unbiased,
    # its error at rho = 40 spacings is of the order of the circumference count ^ (2/3) ~ 1 %
    Rb, Rp = 1.0, 81.0
    rho = (Rp - Rb) / (2 * Rb)
    n = 2 * int(rho) + 2  # i + j/2 must reach rho for |j| up to rho
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1))
    x, y = i + 0.5 * j, j * math.sqrt(3) / 2
    exact = np.count_nonzero(np.hypot(x, y) <= rho)
    assert params.monolayer_bead_count(Rp, Rb) == pytest.approx(exact, rel=0.01)


def test_monolayer_bead_count_rejects_packing_smaller_than_bead():
    with pytest.raises(ParameterError, match="packing_radius_um must exceed bead_radius_um"):
        params.monolayer_bead_count(50.0, 67.0)


def test_material_preset_holds_the_paper_values():
    m = params.get_material("Sephadex_G50F")
    assert (m.R_wet_um, m.S, m.D_wet_cm2_s, m.delta_wet, m.F_fr_hat) == (67.0, 1.30, 8.6e-7, 0.35, 0.053)
    assert (m.R_wet_um_std, m.S_std, m.D_wet_cm2_s_std, m.delta_wet_std, m.F_fr_hat_std) == (
        12.0, 0.16, 6.2e-7, 0.11, 0.019)


def test_unknown_preset_names_the_choices():
    with pytest.raises(ParameterError, match="sephadex-g50f"):
        params.get_material("agarose")


def test_material_validates_its_values():
    with pytest.raises(ParameterError, match="delta_wet"):
        params.Material(name="x", R_wet_um=50, S=1.2, D_wet_cm2_s=1e-6, delta_wet=2.5, F_fr_hat=0.0)


def test_state_variables_from_physical_inputs():
    m = params.get_material("sephadex-g50f")
    sv = params.state_variables(m, packing_radius_um=800, h_um_s=3.2, monolayers=2)
    assert sv.Bi_continuum == pytest.approx(3.2e-6 * 800e-6 / 8.6e-11)
    assert sv.Bi == pytest.approx(params.biot_continuum_to_dem(sv.Bi_continuum, 1.3, 0.35))
    assert sv.f == pytest.approx(math.sqrt(params.monolayer_bead_count(800, 67)) * 0.053 / 2)
    with pytest.raises(ParameterError, match="exactly one of h_um_s"):
        params.state_variables(m, packing_radius_um=800, h_um_s=3.2, Bi=4.0)
