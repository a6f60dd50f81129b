"""Tests of the fast relaxation's parts (issue 16): each against the part of ``relaxation="fire"`` it replaces.

The whole runs are compared with FIRE in ``test_dem.py`` (``test_fast_relaxation_matches_fire_*``), and so
are the one-bond tests (breaking at the capillary force, friction), run there on both kernels.
"""

import numpy as np
import pytest

from labkit.models.dem import _kernels as kernels
from labkit.models.dem import simulate as sim
from labkit.models.dem import state
from labkit.models.dem.packing import hexagonal_disk_count, polydisperse_disk
from labkit.params import k_hat

S, DW = 1.4, 0.22


def _disturbed(M=61, seed=0, noise=0.05):
    p = hexagonal_disk_count(M, delta_wet=DW)
    rng = np.random.default_rng(seed)
    pos = p.positions + noise * rng.standard_normal(p.positions.shape)
    v = 1 - 0.5 * rng.random(p.M)
    R = np.cbrt(v) * p.radii
    K = np.asarray(k_hat(v, DW))
    dij = np.full(len(p.bonds), DW)
    return p, pos, R, K, dij, rng


def _mech(pos, R, bonds):
    mech = state._Mechanics(0.0, 0.01, 0.01 * DW, 1000, fast_kernel=True)
    mech.pairs, mech.ref = state._pairs(pos, R), pos.copy()
    return mech, mech._bond_pair(len(pos), bonds)


def test_fast_forces_match_the_force_kernel():
    p, pos, R, K, dij, rng = _disturbed()
    intact = (rng.random(len(p.bonds)) > 0.2).astype(np.uint8)
    mech, bp = _mech(pos, R, p.bonds)
    F_ref, F = np.zeros((p.M, 2)), np.zeros((p.M, 2))
    _, g_ref = kernels._forces_and_gap(pos, R, K, mech.pairs, p.bonds, intact, dij, F_ref)
    r_sum, c_h, f_b, lone = kernels.pair_table(R, K, mech.pairs, p.bonds, intact, dij, bp)
    assert len(lone) == 0                       # every bond is a Verlet pair here
    g = kernels._forces_fast(pos, R, mech.pairs, r_sum, c_h, f_b, p.bonds, dij, lone, F)
    np.testing.assert_allclose(F, F_ref, rtol=0, atol=1e-13)   # same terms, d sqrt(d) for d^1.5: round-off
    assert g == pytest.approx(g_ref, abs=1e-15)


def test_bonds_outside_the_verlet_list_still_pull():
    # a bond whose pair is missing from the list (not expected in a run, but allowed) is summed apart
    p, pos, R, K, dij, _ = _disturbed(seed=1)
    intact = np.ones(len(p.bonds), np.uint8)
    mech, _ = _mech(pos, R, p.bonds)
    drop = np.isin(mech.pairs[:, 0] * p.M + mech.pairs[:, 1], p.bonds[:5, 0] * p.M + p.bonds[:5, 1]) | np.isin(
        mech.pairs[:, 0] * p.M + mech.pairs[:, 1], p.bonds[:5, 1] * p.M + p.bonds[:5, 0])
    assert drop.sum() == 5
    mech.pairs = mech.pairs[~drop]
    bp = mech._bond_pair(p.M, p.bonds)
    assert np.all(bp[:5] == -1) and np.all(bp[5:] >= 0)
    F_ref, F = np.zeros((p.M, 2)), np.zeros((p.M, 2))
    kernels._forces_and_gap(pos, R, K, mech.pairs, p.bonds, intact, dij, F_ref)
    r_sum, c_h, f_b, lone = kernels.pair_table(R, K, mech.pairs, p.bonds, intact, dij, bp)
    assert sorted(lone) == [0, 1, 2, 3, 4]
    kernels._forces_fast(pos, R, mech.pairs, r_sum, c_h, f_b, p.bonds, dij, lone, F)
    np.testing.assert_allclose(F, F_ref, rtol=0, atol=1e-13)   # round-off, as above


@pytest.mark.parametrize("F_fr", [0.0, 0.003])
def test_fast_fire_kernel_reaches_the_same_state(F_fr):
    p, pos0, R, K, dij, _ = _disturbed(seed=2)
    intact = np.ones(len(p.bonds), np.uint8)
    mech, bp = _mech(pos0, R, p.bonds)
    F_ext = np.zeros((p.M, 2))
    ftol = 1e-6
    out = []
    for fast in (False, True):
        pos = pos0.copy()
        args = (F_fr, ftol, 1.0, 100000, 0.1, pos0.copy(), 100.0, F_ext, 0.1)   # no rebuild, no overstretch stop
        if fast:
            res = kernels.fire_relax_fast(pos, R, K, mech.pairs, bp, p.bonds, intact, dij, *args)
        else:
            res = kernels.fire_relax(pos, R, K, mech.pairs, p.bonds, intact, dij, *args)
        out.append((res, pos))
    (st_a, it_a, _f_a, e_a), pos_a = out[0]
    (st_b, it_b, f_b, e_b), pos_b = out[1]
    assert st_a == st_b == kernels.CONVERGED and f_b < ftol
    # the same dynamics, so the same trajectory up to round-off: the same iterations (241 and 148
    # measured, equal) within 2, and positions within 1e-10 (3e-15 measured after beads moved 0.6)
    assert abs(it_a - it_b) <= 2
    np.testing.assert_allclose(pos_b, pos_a, rtol=0, atol=1e-10)
    assert e_b == pytest.approx(e_a, rel=1e-12, abs=1e-15)          # energies of the same state


def test_allocation_free_exposure_is_identical():
    # shadows of a packing with holes (random beads removed) and a polydisperse one
    rng = np.random.default_rng(3)
    packings = (hexagonal_disk_count(187, delta_wet=DW),
                polydisperse_disk(150, delta_wet=DW, polydispersity=0.1, seed=4))
    for p in packings:
        keep = rng.random(p.M) > 0.15
        pos = p.positions[keep] + 0.02 * rng.standard_normal((keep.sum(), 2))
        R = p.radii[keep] * (1 - 0.2 * rng.random(keep.sum()))
        sight = state._Sight()
        a = sight.exposure(pos, R)
        b = np.empty(len(pos))
        kernels.exposure_near_fast(pos, R, sight.near_ptr, sight.near_idx, sight.ptr, sight.idx, b)
        assert 0 < np.count_nonzero(a) < len(a)
        np.testing.assert_array_equal(b, a)


def test_conjugate_gradient_transport_step_matches_the_direct_solve():
    st = state.DryingState(S, 20.0, DW, packing=hexagonal_disk_count(61, delta_wet=DW))
    for _ in range(5):
        st.step()
    rng = np.random.default_rng(5)
    v = st.v - 0.05 * rng.random(st.M)
    for dtau in (1e-4, 1e-2, 1.0):                # up to a step far longer than a run's (cond ~ 1e4)
        st.relaxation = "fire"
        ref = st._implicit_step(v, dtau)
        st.relaxation = "fast"
        x = v.copy()
        it = kernels.implicit_transport_cg(v, st.w, st.bonds, st.g, st.k, st.v_dry, dtau, state._CG_RTOL, 2000, x)
        assert it > 0
        np.testing.assert_allclose(np.maximum(x, st.v_dry), ref, rtol=0, atol=1e-12)   # both near round-off
        np.testing.assert_allclose(st._implicit_step(v, dtau), ref, rtol=0, atol=1e-12)


def test_fast_run_conserves_water_and_detects_events():
    r = sim.simulate(S, 20.0, DW, M=61, F_fr=0.003, relaxation="fast")
    total = r.timeseries["water"] + r.timeseries["evaporated"]
    np.testing.assert_allclose(total, total[0], rtol=1e-11)   # as for the direct solve (test_dem.py)
    timed = [b for b in r.breaks if not b[3]]
    assert len(timed) > 0
    gaps = np.array([b[2] for b in timed])
    assert np.all((gaps > 0) & (gaps <= 0.01))                # sec:algorithm step 3, gap_tol = 1 %
    # two transport steps per relaxation (state._FAST_SUBSTEPS), fewer when an event needs one
    assert len(r.timeseries["tau"]) - 1 < r.counters["steps"]


def test_exposure_update_recomputes_what_moved():
    rng = np.random.default_rng(6)
    p = hexagonal_disk_count(187, delta_wet=DW)
    keep = rng.random(p.M) > 0.15
    pos = p.positions[keep] + 0.02 * rng.standard_normal((keep.sum(), 2))
    R = p.radii[keep].astype(float)
    sight = state._Sight(fast=True)
    first = sight.exposure(pos, R)
    pos2, R2 = pos.copy(), R.copy()
    few = rng.choice(len(pos), 10, replace=False)
    pos2[few] += 0.2 * rng.standard_normal((10, 2))      # well past the tolerance, within the lists' margin
    R2[few[:3]] *= 0.9
    full = state._Sight().exposure(pos2, R2)
    assert not np.array_equal(full, first)
    lists = (sight.near_ptr, sight.near_idx, sight.ptr, sight.idx)
    # tolerance 0: every open bead that sees a changed bead is swept again, so the result is the full one
    out = np.empty(len(pos))
    swept, n_open = kernels.exposure_update(pos2, R2, pos, R, first, 0.0, *lists, out)
    assert 0 < swept <= n_open < len(pos)
    np.testing.assert_array_equal(out, full)
    # a uniform shift turns no shadow: nothing swept again, the same values
    out = np.empty(len(pos))
    assert kernels.exposure_update(pos + 0.3, R, pos, R, first, state._EXPOSURE_ANGLE, *lists, out)[0] == 0
    np.testing.assert_array_equal(out, first)
    # within the tolerance each shadow edge is off by at most angle_tol, so an exposure with up to four
    # open edges (two gaps in its shadows) by at most 4 angle_tol / (2 pi)
    tiny = pos + 2e-4 * rng.standard_normal(pos.shape).clip(-1, 1)
    out = np.empty(len(pos))
    kernels.exposure_update(tiny, R, pos, R, first, state._EXPOSURE_ANGLE, *lists, out)
    np.testing.assert_allclose(out, state._Sight().exposure(tiny, R), rtol=0, atol=2 * state._EXPOSURE_ANGLE / np.pi)


@pytest.mark.slow
@pytest.mark.parametrize("kw", [dict(transport="continuum"), dict(hole_radius=0.3, hole_rate=5.0)])
def test_fast_relaxation_matches_fire_with_continuum_transport_and_a_hole(kw):
    # the paths of the transport step the Fig. 4 runs do not take; tolerances as in test_dem.py
    # (FIRE's own error at its stopping tolerance: 5 % in break times, 0.01 R_wet in positions;
    # measured 0.3-1.0 % and 0.0028-0.0034)
    a = sim.simulate(S, 20.0, DW, M=187, F_fr=0.003, n_frames=2, **kw)
    b = sim.simulate(S, 20.0, DW, M=187, F_fr=0.003, n_frames=2, relaxation="fast", **kw)
    assert a.n_broken > 0
    assert (a.regime_closure, a.regime_paper) == (b.regime_closure, b.regime_paper)
    assert [x[1] for x in a.breaks] == [x[1] for x in b.breaks]
    np.testing.assert_allclose([x[0] for x in b.breaks], [x[0] for x in a.breaks], rtol=0.05)
    np.testing.assert_allclose(b.frames[-1]["positions"], a.frames[-1]["positions"], rtol=0, atol=0.01)
