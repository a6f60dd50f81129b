"""Finite elements on a pre-cracked disk (labkit.models.fem): convergence, free slit faces, opening."""


import numpy as np
import pytest

from labkit.errors import ParameterError
from labkit.models import continuum
from labkit.models.fem import PrecrackedDisk, Slit, disk_mesh
from labkit.models.profiles import make_profile, periphery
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


def test_slit_longer_than_allowed_names_the_argument():
    # the CLI turns a message that starts with the argument's name into one naming its flag
    with pytest.raises(ParameterError, match=r"^length must lie in \(0, 0.95\) packing radii, got 1.0"):
        Slit(0.0, 1.0)


def test_too_few_mesh_rings_names_the_argument():
    with pytest.raises(ParameterError, match=r"^n must be an integer >= 3 \(mesh rings\), got 2"):
        disk_mesh(2)


def test_mesh_has_the_inscribed_polygon_area_and_about_2_pi_n2_triangles():
    # the rim is a regular polygon of m = round(2 pi n) sides, every ring a polygon inside it:
    # the triangles tile that polygon exactly (area (m/2) sin(2 pi/m)); ring i holds ~ 2 pi i nodes,
    # so the triangle count is ~ 2 pi n^2 (6.28 n^2 measured at n = 8, 16, 32)
    for n in (8, 16):
        m = disk_mesh(n)
        x, y = m.p[:, m.t]
        area = 0.5 * np.abs((x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0])).sum()
        k = round(2 * np.pi * n)
        assert area == pytest.approx(k / 2 * np.sin(2 * np.pi / k), abs=1e-12)  # rounding of a sum of ~1e3 terms
        assert m.t.shape[1] == pytest.approx(2 * np.pi * n**2, rel=0.05)      # rounding of ring node counts
