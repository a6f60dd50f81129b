"""Tests of the DEM: kernels against their NumPy twins, physics limits, the time loop."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from labkit.errors import ParameterError
from labkit.models import fullcontinuum
from labkit.models.dem import _kernels as kernels
from labkit.models.dem import forces, state
from labkit.models.dem import simulate as sim
from labkit.models.dem.exposure import exposure as exposure_ref
from labkit.models.dem.packing import hexagonal_disk, hexagonal_disk_count, polydisperse_disk
from labkit.models.dem.transport import volume_rates
from labkit.params import biot_dem_to_continuum, eps_dry, k_hat, tau_dem_to_continuum

S, DW = 1.4, 0.22   # the paper's DEM parameters (Fig. 4, READINGS table)


def _disturbed(seed=0, M=61):
    p = hexagonal_disk_count(M, delta_wet=DW)
    rng = np.random.default_rng(seed)
    pos = p.positions + 0.05 * rng.standard_normal(p.positions.shape)
    v = 1 - 0.5 * rng.random(p.M)
    return p, pos, v, rng


# ----------------------------------------------------------- kernel parity

def test_force_kernel_matches_numpy_twin():
    p, pos, v, rng = _disturbed()
    R = np.cbrt(v)
    K = np.asarray(k_hat(v, DW))
    dij = 0.5 * DW * (v[p.bonds[:, 0]] ** 2.25 + v[p.bonds[:, 1]] ** 2.25)
    intact = rng.random(len(p.bonds)) > 0.3
    pairs = cKDTree(pos).query_pairs(2.5, output_type="ndarray").astype(np.int64)
    F = np.zeros_like(pos)
    kernels.net_forces(pos, R, K, pairs, p.bonds, intact.astype(np.uint8), dij, F)
    ref = forces.net_forces(pos, R, K, p.bonds, intact, dij)
    np.testing.assert_allclose(F, ref, rtol=0, atol=1e-13)   # same sums in another order


def test_exposure_kernel_matches_numpy_twin():
    _p, pos, v, _ = _disturbed(1)
    R = np.cbrt(v)
    out = state._exposure(pos, R)
    np.testing.assert_allclose(out, exposure_ref(pos, R, reach=state._REACH), rtol=0, atol=1e-12)


def test_transport_kernel_matches_numpy_twin():
    p, _pos, v, rng = _disturbed(2)
    intact = rng.random(len(p.bonds)) > 0.3
    om = rng.random(p.M)
    g = np.empty(len(p.bonds))
    k = np.empty(p.M)
    rate = np.empty(p.M)
    kernels.coefficients_paper(v, np.cbrt(v), p.bonds, intact.astype(np.uint8), om, S, DW, 3.0, 9.0,
                               eps_dry(S, DW), g, k)
    kernels.rates(v, np.ones(p.M), p.bonds, g, k, S**-3.0, rate)
    ref, _ = volume_rates(v, p.bonds, intact, om, S=S, delta_wet=DW, Bi=3.0, rho=9.0)
    np.testing.assert_allclose(rate, ref, rtol=1e-12, atol=1e-14)


# ------------------------------------------------------ mechanics of one bond

def _pull(P, F_fr=0.0, fast=False):
    """Two bonded wet beads pulled apart by +-P along x; FIRE (or its fast kernel) from the wet equilibrium."""
    pos = np.array([[0.0, 0.0], [2.0 - DW, 0.0]])
    R = np.ones(2)
    K = np.full(2, k_hat(1.0, DW))
    bonds = np.array([[0, 1]], np.int64)
    F_ext = np.array([[-P, 0.0], [P, 0.0]])
    pairs = bonds.copy()
    args = (bonds, np.ones(1, np.uint8), np.array([DW]), F_fr, 1e-9, 0.01 * DW, 200000, 0.1, pos.copy(), 10.0, F_ext)
    if fast:                                      # the bond is Verlet pair 0
        status, _it, _fmax, _ = kernels.fire_relax_fast(pos, R, K, pairs, np.array([0]), *args, 0.1)
    else:
        status, _it, _fmax, _ = kernels.fire_relax(pos, R, K, pairs, *args)
    return status, pos


@pytest.mark.parametrize("fast", [False, True])
def test_bond_breaks_at_the_capillary_force(fast):
    # past contact the Hertz force vanishes and only F_cap = a_hat = sqrt(delta R_bar) holds the
    # pair (eqn:cap): a pull just below it is resisted, just above it separates the beads
    f_cap = np.sqrt(DW * 0.5)
    status, pos = _pull(0.98 * f_cap, fast=fast)
    assert status == kernels.CONVERGED
    assert np.hypot(*(pos[1] - pos[0])) < 2.0          # still overlapping
    status, pos = _pull(1.02 * f_cap, fast=fast)
    assert status == kernels.OVERSTRETCHED


@pytest.mark.parametrize("fast", [False, True])
def test_friction_pins_a_bead_below_the_threshold(fast):
    # both beads feel the pull P plus the bond force; with F_fr above the net force nothing moves
    P = 0.05
    status, pos = _pull(P, F_fr=0.06, fast=fast)
    assert status == kernels.CONVERGED
    np.testing.assert_array_equal(pos, [[0.0, 0.0], [2.0 - DW, 0.0]])
    status, pos = _pull(P, F_fr=0.04, fast=fast)           # the beads slide until the bond takes up P - F_fr
    assert status == kernels.CONVERGED
    assert np.hypot(*(pos[1] - pos[0])) > 2.0 - DW


# ------------------------------------------------------------- the time loop

def test_water_is_conserved():
    r = sim.simulate(S, 5.0, DW, M=37)
    total = r.timeseries["water"] + r.timeseries["evaporated"]
    np.testing.assert_allclose(total, total[0], rtol=1e-11)   # sparse direct solves, ~1e-13 seen


def test_uniform_drying_at_low_bi():
    # Bi -> 0: beads dry uniformly, nothing breaks, and the packing ends at 1 + eps_dry (every
    # length R - delta/2 scales by 1 + eps_dry, eqn:edry)
    r = sim.simulate(S, 1e-3, DW, M=37, dry_tol=1e-4)
    assert r.n_broken == 0 and r.regime == "NC"
    assert r.timeseries["psi_max"][-1] < 1e-4
    assert r.timeseries["packing_radius"][-1] == pytest.approx(1 + eps_dry(S, DW), abs=2e-3 * abs(eps_dry(S, DW)))
    # uniform: the spread of psi stays small, of order Bi
    assert np.max(r.timeseries["psi_max"] - r.timeseries["psi_min"]) < 0.01


@pytest.fixture(scope="module")
def rc_run():
    return sim.simulate(S, 20.0, DW, M=187, F_fr=0.003)


def test_event_detection_breaks_each_bond_within_tolerance(rc_run):
    # sec:algorithm step 3: a time-driven break happens with an overstretch between 0 and 1 %
    # of delta_wet (breaks released by another break at the same instant are counted apart)
    timed = [b for b in rc_run.breaks if not b[3]]
    assert len(timed) > 0
    gaps = np.array([b[2] for b in timed])
    assert np.all((gaps > 0) & (gaps <= 0.01))


def test_paper_fig4_behaviours(rc_run):
    # sec:DEM / Fig. 4 parameters (S = 1.4, delta_wet = 0.22, M = 187): NC at low Bi and low f,
    # RC at higher Bi and the same f, IC at higher f
    assert rc_run.regime == "RC"
    assert sim.simulate(S, 0.3, DW, M=187, F_fr=0.003).regime == "NC"
    assert sim.simulate(S, 20.0, DW, M=187, F_fr=0.05).regime == "IC"


def test_deterministic_for_a_seed():
    a = sim.simulate(S, 10.0, DW, M=37, polydispersity=0.1, seed=3)
    b = sim.simulate(S, 10.0, DW, M=37, polydispersity=0.1, seed=3)
    c = sim.simulate(S, 10.0, DW, M=37, polydispersity=0.1, seed=4)
    np.testing.assert_array_equal(a.timeseries["packing_radius"], b.timeseries["packing_radius"])
    assert a.n_broken == b.n_broken
    assert not np.array_equal(a.frames[0]["radii"], c.frames[0]["radii"])


def _compare(r, Bi_c, tau_c, **model):
    tau = tau_c[tau_c <= 3.0]
    fc = fullcontinuum.solve(np.unique(tau), Bi=Bi_c, S=S, delta_wet=DW, strain="nonlinear",
                             cell_volume="constant", n_cells=200, **model)
    R = np.interp(tau, fc.tau, fc.packing_radius)
    return np.max(np.abs(r.timeseries["packing_radius"][: len(tau)] - R)) / abs(eps_dry(S, DW))


def test_continuum_transport_matches_the_continuum_model():
    # transport="continuum": Bi and tau of eqn:bc / eqn:simpletransport. At NC conditions the DEM
    # radius follows the constant-D continuum model with the DEM's own (nonlinear) strain within
    # 5 % of |eps_dry| (the target; 3.3 % measured at M = 187)
    r = sim.simulate(S, 1.0, DW, M=187, transport="continuum")
    assert r.n_broken == 0
    assert _compare(r, 1.0, r.timeseries["tau"], diffusivity="constant") < 0.05


def test_paper_transport_matches_its_continuum_limit_after_conversion():
    # transport="paper" with Bi_c = K Bi and tau_c = c_D tau (labkit.params, docs/physics.md 10),
    # against the continuum limit of the DEM laws (diffusivity and evaporation "dem"): 2.9 %
    # of |eps_dry| measured at M = 187; target 5 %
    r0 = sim.simulate(S, 1.0, DW, M=187, max_steps=0)
    om = r0.inputs["edge_exposure"]
    Bi = 1.0 / float(biot_dem_to_continuum(1.0, S, DW, edge_exposure=om))
    r = sim.simulate(S, Bi, DW, M=187)
    tau_c = np.asarray(tau_dem_to_continuum(r.timeseries["tau"], DW))
    assert _compare(r, 1.0, tau_c, diffusivity="dem", evaporation="dem") < 0.05


def test_polydisperse_packing_relaxes_and_dries():
    p = polydisperse_disk(61, delta_wet=DW, polydispersity=0.1, seed=1)
    r = sim.simulate(S, 0.5, DW, packing=p)
    assert r.timeseries["psi_max"][-1] < 1e-3
    assert r.counters["relax_not_converged"] == 0


def test_a_packing_with_one_bond_more_than_beads_dries():
    # a rhombus of 4 beads has 5 bonds: dried() once took M - n_intact = -1 for "no components yet"
    # and failed with AttributeError on its first call
    from labkit.models.dem.packing import from_measured

    corners = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, np.sqrt(3.0)], [3.0, np.sqrt(3.0)]])
    p = from_measured(0.89 * corners, np.ones(4), delta_wet=DW)
    assert (p.M, len(p.bonds)) == (4, 5)
    r = sim.simulate(S, 3.0, DW, packing=p, n_frames=2)
    assert r.timeseries["psi_max"][-1] < 1e-3                     # simulate's default dry_tol
    assert r.counters["stranded_beads"] == 0


def test_bad_transport_raises():
    with pytest.raises(ParameterError, match="transport must be"):
        sim.simulate(S, 1.0, DW, M=7, transport="fast")
    with pytest.raises(ParameterError, match=r"relaxation must be one of 'fire', 'fast', got 'slow'; use"):
        sim.simulate(S, 1.0, DW, M=7, relaxation="slow")


def test_hexagonal_disk_count_matches_the_7_spacing_disk():
    a = hexagonal_disk(7, delta_wet=DW)
    b = hexagonal_disk_count(187, delta_wet=DW)
    np.testing.assert_allclose(np.sort(a.positions, axis=0), np.sort(b.positions, axis=0))


def test_drying_state_steps_reproduce_simulate():
    # simulate() is a loop over DryingState.step / break_bonds / record: driving the state by hand
    # must give the same run, to the last bit (same operations in the same order)
    from labkit.models.dem.state import DryingState

    r = sim.simulate(S, 10.0, DW, M=37, F_fr=0.003, n_frames=2)
    st = DryingState(S, 10.0, DW, packing=hexagonal_disk_count(37, delta_wet=DW), F_fr=0.003, n_frames=2)
    n = 0
    while not st.dried(1e-3):
        st.step()
        n += st.break_bonds()
        st.record()
    assert n == r.n_broken > 0
    np.testing.assert_array_equal(np.asarray(st.series["packing_radius"]), r.timeseries["packing_radius"])
    np.testing.assert_array_equal(st.pos, r.frames[-1]["positions"])
    assert [b[:2] for b in st.breaks] == [b[:2] for b in r.breaks]


# ------------------------------------------- the fast relaxation against today's FIRE

# Tolerances: FIRE's own error at its stopping tolerance (1 % of the weakest bond force). On the
# frictionless run S = 1.4, Bi = 3 (M = 187) FIRE at ftol and at ftol / 4 break the same bonds in the
# same order with break times 3.1 % apart and final positions 0.0018 R_wet apart; with friction
# (S = 1.4, Bi = 20, F_fr = 0.05; S = 1.5, Bi = 30, F_fr = 0.003) 2.5 % and 0.008 R_wet. An error
# proportional to ftol makes FIRE's own error at ftol 4/3 of that: about 4 % and 0.01 R_wet.
TAU_RTOL = 0.05
POS_ATOL = 0.01


def _same_run(a, b):
    assert (a.regime_closure, a.regime_paper) == (b.regime_closure, b.regime_paper)
    assert [x[1] for x in a.breaks] == [x[1] for x in b.breaks]          # same bonds, same order
    ta, tb = np.array([x[0] for x in a.breaks]), np.array([x[0] for x in b.breaks])
    np.testing.assert_allclose(tb, ta, rtol=TAU_RTOL)
    np.testing.assert_allclose(b.frames[-1]["positions"], a.frames[-1]["positions"], rtol=0, atol=POS_ATOL)


def test_fast_relaxation_matches_fire_small():
    a = sim.simulate(S, 20.0, DW, M=37, F_fr=0.003, n_frames=2)
    b = sim.simulate(S, 20.0, DW, M=37, F_fr=0.003, n_frames=2, relaxation="fast")
    assert a.n_broken > 0
    _same_run(a, b)
    assert b.counters["relax_iterations"] < a.counters["relax_iterations"]
    with pytest.raises(ParameterError, match="relaxation"):
        sim.simulate(S, 1.0, DW, M=7, relaxation="newton")


@pytest.mark.slow
@pytest.mark.parametrize("Bi, F_fr, S_", [
    (20.0, 0.003, 1.4),    # RC (Fig. 4, docs/validation.md)
    (20.0, 0.05, 1.4),     # IC, open clusters
    (30.0, 0.003, 1.5),    # the closed packing of issue 16
    (3.0, 0.0, 1.4),       # no friction
])
def test_fast_relaxation_matches_fire_on_fig4_runs(Bi, F_fr, S_):
    a = sim.simulate(S_, Bi, DW, M=187, F_fr=F_fr, n_frames=2)
    b = sim.simulate(S_, Bi, DW, M=187, F_fr=F_fr, n_frames=2, relaxation="fast")
    _same_run(a, b)
