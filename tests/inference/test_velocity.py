"""The early shrink velocity and the two velocity readings of the Biot number (labkit.inference.biot)."""

import numpy as np
import pytest

from labkit.inference.biot import biot_estimates, shrink_velocity


def test_the_two_velocity_readings_of_the_biot_number():
    # R(t) from the continuum model (Bi_c = 5, D_wet = 8.6e-7 cm^2/s, R_wet = 1340 um) with 0.5 um noise;
    # the designated fit is tested in tests/inference; here the paper's formula and the series' edge velocity
    from labkit.models import continuum

    t = np.linspace(0, 3000, 80)
    R = 1340 * np.asarray(continuum.packing_radius(86.0 * t / 1340**2, 5.0, 1.3, 0.35))
    R = R + np.random.default_rng(0).normal(0, 0.5, R.shape)
    est = biot_estimates(t, R, S=1.3, delta_wet=0.35, D_wet_cm2_s=8.6e-7)
    # the two velocity readings differ by exactly 2 / (1 - S^-3) in Bi (READINGS, open questions)
    pf, cv = est["paper_formula"], est["continuum_velocity"]
    assert pf["Bi"] / cv["Bi_continuum"] == pytest.approx(2 / (1 - 1.3**-3), rel=1e-12)


def test_shrink_velocity_of_a_line():
    t = np.arange(20.0)
    v = shrink_velocity(t, 100 - 0.5 * t, window=(0, 10))
    assert v["v_um_s"] == pytest.approx(0.5) and v["R_wet_um"] == pytest.approx(100)


