"""Tests of the numerical continuum model (labkit.models.fullcontinuum)."""

import numpy as np
import pytest

from labkit.errors import ParameterError
from labkit.models import continuum, fullcontinuum
from labkit.params import eps_dry

S, DW, BI = 1.3, 0.35, 3.0
TAU = np.array([0.01, 0.05, 0.2, 0.5, 1.0])
SERIES_LIMIT = dict(diffusivity="constant", strain="linear", cell_volume="constant")


def _errors(n):
    sol = fullcontinuum.solve(TAU, Bi=BI, S=S, delta_wet=DW, n_cells=n, rtol=1e-11, atol=1e-13, **SERIES_LIMIT)
    psi = continuum.water_content(sol.r[None, :], TAU[:, None], BI)
    R = continuum.packing_radius(TAU, BI, S, DW)
    sig = continuum.edge_hoop_stress(TAU, BI, S, DW)
    return (np.abs(sol.psi - psi).max(), np.abs(sol.packing_radius - R).max(),
            np.abs(sol.edge_hoop_stress - sig).max())


def test_constant_d_linear_strain_limit_converges_to_the_series_at_second_order():
    # finite volumes with central fluxes: second order in the cell width h = 1/n. Observed
    # orders log2(e_n / e_2n) between 1.8 and 2.2 (time integration at rtol 1e-11 is far below
    # the spatial error, ~1e-6 at n = 160)
    ns = [20, 40, 80, 160]
    errs = np.array([_errors(n) for n in ns])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all((orders > 1.8) & (orders < 2.2)), orders
    assert errs[-1, 0] < 3e-5 and errs[-1, 1] < 1e-6


def test_dry_state_radius_is_one_plus_eps_dry_for_both_strains():
    # psi -> 0: eps_s -> eps_dry for either strain (eqn:edry is eqn:actualshrinkagestrain at
    # V_dry), so R -> 1 + eps_dry (plane stress, nu = 1/3: u(1) = 2 int eps_s r dr)
    for strain in ("linear", "nonlinear"):
        sol = fullcontinuum.solve([0.0, 40.0], Bi=BI, S=S, delta_wet=DW, strain=strain, n_cells=40)
        assert sol.packing_radius[0] == 1.0
        assert sol.packing_radius[-1] == pytest.approx(1 + eps_dry(S, DW), abs=1e-8)


@pytest.mark.parametrize("cell_volume", ["constant", "shrinking"])
def test_water_is_conserved_against_the_boundary_flux(cell_volume):
    # d(psi_mean)/d tau = -2 F (integral of eqn:fullcontinuumappendix with eqn:bc): what the cells
    # lose leaves through r = 1. Integrate F, for the constant cell Bi psi_f with the face value
    # psi_f the scheme uses, by the trapezoid rule on a fine grid
    tau = np.linspace(0, 0.3, 3001)
    sol = fullcontinuum.solve(tau, Bi=BI, S=S, delta_wet=DW, diffusivity="scaling", strain="nonlinear",
                              cell_volume=cell_volume, n_cells=200, rtol=1e-10, atol=1e-12)
    area = 0.5 * (sol.r_faces[1:] ** 2 - sol.r_faces[:-1] ** 2)
    mean = 2 * sol.psi @ area
    flux = sol.edge_flux
    if cell_volume == "constant":  # written out independently of the solver
        D_last = sol.V_hat[:, -1] ** (-7 / 4)
        np.testing.assert_allclose(flux, BI * sol.psi[:, -1] / (1 + BI / 200 / (2 * D_last)), rtol=1e-14)
    lost = np.concatenate([[0], np.cumsum(0.5 * (flux[1:] + flux[:-1]) * np.diff(tau))]) * 2
    # trapezoid error ~ (dt^2/12) * max|flux''| * T; the flux is steep only near tau = 0
    np.testing.assert_allclose(1 - mean, lost, atol=2e-5)


def test_size_dependent_diffusivity_speeds_up_drying():
    # D_hat = V_hat^(-7/4) >= 1 while drying: the interior empties faster than with D = 1
    tau = np.array([0.1, 0.3])
    const = fullcontinuum.solve(tau, Bi=BI, S=S, delta_wet=DW, diffusivity="constant", strain="linear",
                                cell_volume="constant", n_cells=60)
    scal = fullcontinuum.solve(tau, Bi=BI, S=S, delta_wet=DW, diffusivity="scaling", strain="linear",
                               cell_volume="constant", n_cells=60)
    assert np.all(scal.psi[:, 0] < const.psi[:, 0])


def test_fig3a_curves_stay_close_to_the_series():
    # Fig. 3a: "neither of the complexities ... change the results greatly": all three curves
    # start at 1, end at 1 + eps_dry, and differ by less than 40 % of |eps_dry| in between
    tau = np.linspace(0, 3, 31)
    c = fullcontinuum.fig3a_curves(tau, Bi=BI, n_cells=80)
    e = eps_dry(1.3, 0.35)
    for k in ("series", "gold", "purple"):
        assert c[k][0] == pytest.approx(1.0)
        assert c[k][-1] == pytest.approx(1 + e, abs=0.02 * abs(e))
        assert np.all(np.abs(c[k] - c["series"]) < 0.4 * abs(e))


@pytest.mark.parametrize("kw,match", [
    (dict(Bi=np.inf), "finite Biot"),
    (dict(strain="quadratic"), "strain must be one of"),
    (dict(n_cells=2), "n_cells must be at least 4"),
])
def test_bad_arguments_raise(kw, match):
    args = dict(Bi=1.0, S=S, delta_wet=DW) | kw
    with pytest.raises(ParameterError, match=match):
        fullcontinuum.solve([0.1, 0.2], **args)


def test_tau_must_increase():
    with pytest.raises(ParameterError, match="increasing"):
        fullcontinuum.solve([0.2, 0.1], Bi=1.0, S=S, delta_wet=DW)


# ------------------------------------------------------------- solve_edge_ring (the DEM's limit, edge ring)

DEM_LIMIT = dict(diffusivity="dem", evaporation="dem", strain="nonlinear", cell_volume="constant")


def test_edge_ring_batched_equals_one_at_a_time():
    # the Biot numbers are independent systems integrated together: each column equals its own solve
    tau = np.array([0.0, 0.02, 0.1, 0.4])
    both = fullcontinuum.solve_edge_ring(tau, Bi=[0.5, 20.0], S=1.4, delta_wet=0.22, ring_width=0.12,
                                         rtol=1e-9, atol=1e-12)
    for k, bi in enumerate([0.5, 20.0]):
        one = fullcontinuum.solve_edge_ring(tau, Bi=[bi], S=1.4, delta_wet=0.22, ring_width=0.12,
                                            rtol=1e-9, atol=1e-12)
        # tolerance: the two integrations take different steps; rtol 1e-9 on psi bounds their difference
        np.testing.assert_allclose(both.packing_radius[:, k], one.packing_radius[:, 0], atol=1e-7)
        np.testing.assert_allclose(both.edge_volume[:, k], one.edge_volume[:, 0], atol=1e-7)


def test_edge_ring_tends_to_the_fine_grid_dem_limit_as_the_ring_narrows():
    # with a ring as thin as a fine cell the edge cell's value is the boundary value: solve() with the
    # DEM limit's options. The difference falls with the ring width (first order: the Robin face value
    # psi_f = psi_N / (1 + Bi h / 2D) differs from psi_N by O(Bi h))
    tau = np.array([0.01, 0.05, 0.2, 0.5])
    ref = fullcontinuum.solve(tau, Bi=5.0, S=1.4, delta_wet=0.22, n_cells=400, **DEM_LIMIT).packing_radius
    errs = []
    for h in (0.04, 0.02, 0.01):
        sol = fullcontinuum.solve_edge_ring(tau, Bi=[5.0], S=1.4, delta_wet=0.22, ring_width=h,
                                            n_inner=round(1 / h), rtol=1e-9, atol=1e-12)
        errs.append(np.abs(sol.packing_radius[:, 0] - ref).max())
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-3 * abs(float(eps_dry(1.4, 0.22))) * 10     # below 1 % of |eps_dry| at h = 0.01


def test_edge_ring_water_leaves_only_through_the_edge():
    # d psi_mean / d tau = -2 x (flux through r = 1): integrate the edge flux of the ring's own psi
    tau = np.concatenate([[0.0], np.geomspace(1e-6, 0.3, 3000)])   # dense where the edge dries fast
    d = 0.22
    sol = fullcontinuum.solve_edge_ring(tau, Bi=[10.0], S=1.4, delta_wet=d, ring_width=0.12, rtol=1e-10,
                                        atol=1e-13)
    V = sol.edge_volume[:, 0]
    vd = 1.4**-3
    psi_e = (V - vd) / (1 - vd)
    flux = 10.0 * ((np.cbrt(V) - d * V**2.25 / 2) / (1 - d / 2)) ** 2 * psi_e   # eqn:discreteboundaryflow
    lost = 1.0 - sol.psi_mean[-1, 0]
    # trapezoid on 3000 log-spaced steps: relative error ~ (dtau)^2 f'' / 12, < 1e-4 here
    assert lost == pytest.approx(2.0 * np.trapezoid(flux, tau), rel=1e-4)


def test_edge_ring_refuses_a_ring_wider_than_half_the_disk():
    with pytest.raises(ParameterError, match="ring_width"):
        fullcontinuum.solve_edge_ring([0.0, 0.1], Bi=[1.0], S=1.4, delta_wet=0.22, ring_width=0.6)
