"""The DEM with a hole sink over the centre (interior drying, docs/control.md)."""


import pytest

from labkit.errors import ParameterError
from labkit.params import eps_dry

S, DW, BI, TAU = 1.3, 0.35, 10.0, 0.05
E = float(eps_dry(S, DW))


def test_dem_dries_through_a_hole():
    # the DEM with the same sink (docs/control.md): sealed rim (Bi = 0) and a hole still dries the
    # packing; a hole beside an open rim dries it sooner than the rim alone; bad holes are refused
    from labkit.models.dem.simulate import simulate

    rim = simulate(1.3, 5.0, 0.35, M=37, n_frames=2)
    both = simulate(1.3, 5.0, 0.35, M=37, n_frames=2, hole_radius=0.3, hole_rate=50.0)
    sealed = simulate(1.3, 0.0, 0.35, M=37, n_frames=2, hole_radius=0.3, hole_rate=50.0)
    assert both.tau_end < rim.tau_end
    assert sealed.timeseries["psi_max"][-1] < 1e-3                    # dried to dry_tol
    assert sealed.timeseries["evaporated"][-1] > 0
    with pytest.raises(ParameterError, match="hole_radius"):
        simulate(1.3, 5.0, 0.35, M=37, hole_radius=1.5, hole_rate=1.0)


