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




@pytest.mark.parametrize("call,match", [
    (lambda: radial_fv([0.1, 0.05], Bi_edge=1.0), r"^taus must be >= 0 and non-decreasing"),
    (lambda: radial_fv([0.1], Bi_edge=-1.0), r"^Bi_edge must be >= 0, got -1.0"),
    (lambda: radial_fv([0.1], Bi_edge=1.0, Bi_hole=-2.0), r"^Bi_hole must be >= 0, got -2.0"),
    (lambda: radial_fv([0.1], Bi_edge=1.0, hole_radius=1.0), r"^hole_radius must lie in \[0, 1\)"),
    (lambda: make_profile("ring", Bi=1.0), r"^kind must be one of periphery, interior, hole, got 'ring'"),
    (lambda: make_profile("hole", Bi=10.0, hole_radius=1.2), r"^hole_radius must lie in \(0, 1\).*got 1.2"),
    (lambda: make_profile("interior", Bi=0.0), r"^Bi_hole must be given for interior drying"),
    (lambda: make_profile("hole", Bi=1.0, Bi_hole=0.0), r"^Bi_hole must be finite and > 0, got 0.0"),
])
def test_bad_profile_arguments_name_the_python_argument_first(call, match):
    # the CLI turns a message that starts with the argument's name into one naming its flag
    with pytest.raises(ParameterError, match=match):
        call()
