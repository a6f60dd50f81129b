"""Drying profiles (labkit.models.profiles): finite volumes against the series, the hole sink."""


import numpy as np
import pytest

from labkit.errors import ParameterError
from labkit.models import continuum
from labkit.models.profiles import make_profile, radial_fv
from labkit.params import eps_dry

S, DW, BI, TAU = 1.3, 0.35, 10.0, 0.05
E = float(eps_dry(S, DW))


def test_finite_volume_diffusion_matches_the_series_at_second_order():
    taus = np.array([0.01, 0.05, 0.2])
    err = []
    for n in (50, 100, 200):
        rc, P = radial_fv(taus, Bi_edge=BI, n_cells=n)
        ex = np.array([continuum.water_content(rc, t, BI) for t in taus])
        err.append(np.abs(P - ex).max())
    order = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    assert np.all(order > 1.8), order                                # measured 2.0
    rc, P = radial_fv(taus, Bi_edge=0.0, n_cells=50)                # sealed and no hole: nothing leaves
    np.testing.assert_allclose(P, 1.0, atol=1e-9)


def test_hole_sink_removes_water_only_under_the_hole():
    rc, P = radial_fv([0.02], Bi_edge=0.0, hole_radius=0.3, Bi_hole=50.0, n_cells=200)
    assert P[0][rc < 0.3].mean() < P[0][rc > 0.6].mean() < 1.0      # dries from the centre out
    with pytest.raises(ParameterError):
        make_profile("hole", Bi=10.0, hole_radius=1.2)


