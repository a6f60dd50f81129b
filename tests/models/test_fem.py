"""Finite elements on a pre-cracked disk (labkit.models.fem), drying profiles (.profiles), `labkit control`."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from labkit.cli import main
from labkit.errors import ParameterError
from labkit.models import continuum
from labkit.models.fem import PrecrackedDisk, Slit, disk_mesh
from labkit.models.profiles import make_profile, periphery, radial_fv
from labkit.params import eps_dry

S, DW, BI, TAU = 1.3, 0.35, 10.0, 0.05
E = float(eps_dry(S, DW))


def _errors(n):
    d = PrecrackedDisk((), n=n)
    psi = periphery(BI)

    def f(r, th):
        return psi(r, th, TAU)

    u = d.solve(f, eps_dry=E)
    p = d.mesh.p
    r = np.hypot(*p)
    un = d.nodal(u)
    ur = (un[0] * p[0] + un[1] * p[1]) / np.where(r > 0, r, 1.0)
    st = d.stress(u, f, eps_dry=E)["sigma_tt"]
    eu = np.abs(ur - np.asarray(continuum.displacement(r, TAU, BI, S, DW))).max()
    es = np.abs(st - np.asarray(continuum.hoop_stress(r, TAU, BI, S, DW))).max()
    return eu, es


def test_intact_disk_matches_the_series_with_second_order_convergence():
    # the circle is approximated by straight-edged triangles: O(h^2) in displacement and stress.
    # Measured: order 2.1 and 2.0 (n = 8 -> 16 -> 32); 1.7 required. Errors at n = 32: 2.7e-6 in u_r,
    # 3.0e-5 in sigma_tt/E against a peak stress of 0.049.
    e = np.array([_errors(n) for n in (8, 16, 32)])
    order = np.log2(e[:-1] / e[1:])
    assert np.all(order > 1.7), order
    assert e[-1, 0] < 1e-5 and e[-1, 1] < 1e-4


def test_uniform_shrinkage_is_stress_free_and_does_not_open_a_slit():
    d = PrecrackedDisk((Slit(30.0, 0.3),), n=10)

    def f(r, th):
        return np.full_like(r, 0.4)

    u = d.solve(f, eps_dry=E)
    st = d.stress(u, f, eps_dry=E)
    assert max(np.abs(v).max() for v in st.values()) < 1e-10
    assert abs(d.openings(u)[0]) < 1e-12
    un = d.nodal(u)                                                  # u = eps_s r: a pure contraction
    np.testing.assert_allclose(un, E * (1 - 0.4) * d.mesh.p, atol=1e-12)


def test_slit_faces_are_free():
    m = disk_mesh(8, (Slit(0.0, 0.25),))
    # the nodes on the slit (tip excluded) are doubled; the rim mouth has two copies
    on = np.flatnonzero((np.abs(m.p[1]) < 1e-12) & (m.p[0] > 0.75 + 1e-9))
    assert on.size == 2 * np.unique(np.round(m.p[0, on], 12)).size
    assert m.boundary_facets().size > disk_mesh(8).boundary_facets().size


def test_periphery_drying_opens_and_interior_drying_closes():
    d = PrecrackedDisk((Slit(0.0, 0.2),), n=12)
    out = {}
    for kind in ("periphery", "interior"):
        pr = make_profile(kind, Bi=BI)
        out[kind] = [d.openings(d.solve(lambda r, th, t=t, pr=pr: pr(r, th, t), eps_dry=E))[0]
                     for t in (0.01, 0.05, 0.2)]
    assert all(v > 0 for v in out["periphery"])
    assert all(v < 0 for v in out["interior"])


def test_slits_related_by_symmetry_open_alike():
    # three slits at 0, 120, 240 deg under axisymmetric drying: equal openings; the mesh is not
    # exactly three-fold symmetric, so within 0.5 % (measured 0.17 %)
    d = PrecrackedDisk(tuple(Slit(a, 0.2) for a in (0.0, 120.0, 240.0)), n=16)
    pr = periphery(BI)
    o = d.openings(d.solve(lambda r, th: pr(r, th, 0.04), eps_dry=E))
    assert np.ptp(o) < 5e-3 * o.mean() and o.mean() > 0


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


def test_control_cli(tmp_path):
    runs = {}
    for prof in ("periphery", "interior"):
        out = tmp_path / prof
        r = CliRunner().invoke(main, ["control", "--profile", prof, "--steps", "12", "--mesh", "10", "-o", str(out)])
        assert r.exit_code == 0, r.output
        runs[prof] = json.loads((out / "summary.json").read_text())
        for f in ("opening.csv", "opening.png", "fields.png"):
            assert (out / f).stat().st_size > 0
    assert runs["periphery"]["profile"] == "periphery" and runs["periphery"]["opening"] > 0
    assert runs["interior"]["opening"] < 0
    bad = CliRunner().invoke(main, ["control", "--slit-length", "1.5", "-o", str(tmp_path / "x")])
    assert bad.exit_code == 2 and "slit length" in bad.output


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


def test_control_cli_many_slits_and_bad_numbers(tmp_path):
    r = CliRunner().invoke(main, ["control", "--slits", "7", "--steps", "4", "--mesh", "8", "-o", str(tmp_path / "a")])
    assert r.exit_code == 0, r.output                                   # close slits: a narrower exclusion
    for args in (["--tau-max", "inf"], ["--profile", "hole", "--hole-bi", "inf"]):
        bad = CliRunner().invoke(main, ["control", *args, "-o", str(tmp_path / "b")])
        assert bad.exit_code == 2 and "finite" in bad.output


def test_simulate_cli_takes_the_hole(tmp_path):
    r = CliRunner().invoke(main, ["simulate", "--S", "1.3", "--Bi", "0", "--delta-wet", "0.35", "--M", "37",
                                  "--hole-radius", "0.3", "--hole-rate", "50", "-o", str(tmp_path / "h")])
    assert r.exit_code == 0, r.output
    s = json.loads((tmp_path / "h" / "summary.json").read_text())
    assert s["inputs"]["hole_radius"] == 0.3 and s["inputs"]["hole_rate"] == 50.0
    assert s["tau_end"] > 0 and s["regime"] in ("NC", "RC", "IC")      # sealed rim (Bi = 0): dried by the hole
