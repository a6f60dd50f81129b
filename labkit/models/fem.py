"""Finite elements on a pre-cracked disk: plane-stress elasticity with the shrinkage eigenstrain (sec:control).

The constitutive law is ``eqn:elasticity1``,

    eps = ((1 + nu) sigma - nu tr(sigma) I) / E + eps_s I,

in plane stress with ``nu = 1/3`` (READINGS 5; Materials and Methods take ``nu =
1/3``), solved for the displacement with P2 triangles (scikit-fem) on the unit
disk (lengths over the wet packing radius, stresses over the effective modulus
E). The eigenstrain is ``eps_s = eps_dry (1 - psi)`` (``eqn:shrinkagestrain``)
for any water content field ``psi(r, theta, tau)`` (`labkit.models.profiles`).

Slits are radial cuts from the rim inward, ``(angle_deg, length)`` with the
length over the packing radius; their two faces are free (duplicated nodes). The
crack-mouth opening is the jump of the tangential displacement across the slit at
the rim, ``(u_upper - u_lower) . e_theta``: positive when the slit opens,
negative when its faces are pushed together (linear elasticity lets them
overlap; the sign says which way the drying profile drives the crack). Rigid
motions are removed by pinning the centre and one tangential displacement, which
changes no stress and no opening.

The mesh is a graded polar triangulation: rings of radius ``i / n`` (plus each
slit tip), ring ``i`` with about ``2 pi i`` nodes, every slit angle a node on
every ring, neighbouring rings zipped together.

References
----------
Cho et al., Soft Matter 15, 4689 (2019), ``sec:control`` (Fig. 6a),
``eqn:elasticity1``, ``eqn:shrinkagestrain``, ``eqn:edry``; READINGS 5;
docs/physics.md section 16.

Examples
--------
Drying from the periphery opens a slit; drying from the interior closes it
(Fig. 6a):

>>> from labkit.models.profiles import periphery
>>> disk = PrecrackedDisk((Slit(0.0, 0.5),), n=8)
>>> rim = disk.openings(disk.solve(lambda r, th: periphery(3.0)(r, th, 0.05), eps_dry=-0.1))
>>> centre = disk.openings(disk.solve(lambda r, th: np.where(r < 0.3, 0.5, 1.0), eps_dry=-0.1))
>>> bool(rim[0] > 0 > centre[0])
True
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from labkit._docs import fill_doc
from labkit.errors import ParameterError
from labkit.params import NU  # Poisson's ratio of the continuum model, 1/3 (READINGS 5): defined once

__all__ = ["NU", "Slit", "disk_mesh", "PrecrackedDisk", "hoop_edge_indices", "run"]

# the entries of the arguments the methods of PrecrackedDisk share, written once (labkit._docs)
_PARAMS = {
    "u": ("(basis.N,) ndarray", "Displacement dofs over the packing radius, from :meth:`PrecrackedDisk.solve`."),
}
_doc = fill_doc(_PARAMS)


@dataclass(frozen=True)
class Slit:
    """A radial slit from the rim at ``angle_deg`` (degrees) inward over ``length`` (of the packing radius).

    Parameters
    ----------
    angle_deg : float
        Polar angle of the slit's mouth on the rim, degrees (counter-clockwise from +x).
    length : float
        Length of the slit over the packing radius, in (0, 0.95); its tip is at
        ``r = 1 - length``.

    Raises
    ------
    ParameterError
        If ``length`` lies outside (0, 0.95).

    References
    ----------
    Cho et al. (2019), ``sec:control`` (the pre-cracked geometry of Fig. 6a).

    Examples
    --------
    >>> Slit(90.0, 0.3)
    Slit(angle_deg=90.0, length=0.3)
    >>> Slit(0.0, 1.0)
    Traceback (most recent call last):
    ...
    labkit.errors.ParameterError: length must lie in (0, 0.95) packing radii, got 1.0: shorten the slit.
    """

    angle_deg: float
    length: float

    def __post_init__(self):
        if not 0 < self.length < 0.95:
            raise ParameterError(f"length must lie in (0, 0.95) packing radii, got {self.length}: shorten the slit.")


def _wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


@_doc
def disk_mesh(n: int = 16, slits: tuple[Slit, ...] = ()):
    """A ``skfem.MeshTri`` of the unit disk with free slit faces; ``n`` rings (about ``2 pi n^2`` triangles).

    Rings of radius ``i / n`` (and one through each slit tip), ring ``i`` with
    about ``2 pi i`` nodes, every slit angle a node on every ring. The nodes on
    a slit (tip excluded) are duplicated, so its two faces are free.

    {params: }
    n : int
        Number of rings, >= 3.
    slits : tuple of Slit
        The radial slits.

    Returns
    -------
    skfem.MeshTri
        The mesh: ``p`` of shape ``(2, n_vertices)`` (lengths over the packing
        radius), ``t`` of shape ``(3, n_triangles)``, counter-clockwise.

    {raises: If ``n`` is not an integer >= 3.}

    {refs: ``sec:control``.}

    {examples}
    The rim is a regular polygon of ``m = round(2 pi n)`` sides, so the mesh's
    area is ``(m / 2) sin(2 pi / m)``:

    >>> m = disk_mesh(8)
    >>> x, y = m.p[:, m.t]
    >>> area = 0.5 * np.abs((x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0])).sum()
    >>> k = round(2 * np.pi * 8)
    >>> bool(abs(area - k / 2 * np.sin(2 * np.pi / k)) < 1e-12)
    True
    """
    from skfem import MeshTri

    if int(n) != n or n < 3:
        raise ParameterError(f"n must be an integer >= 3 (mesh rings), got {n}.")
    radii = list(np.arange(1, n + 1) / n)
    for s in slits:                                                   # a ring through each slit tip
        tip = 1.0 - s.length
        k = int(np.argmin(np.abs(np.array(radii) - tip)))
        if abs(radii[k] - tip) < 0.3 / n and radii[k] != 1.0:
            radii[k] = tip
        else:
            radii.append(tip)
    radii = np.array(sorted(set(radii)))
    slit_ang = sorted({float(np.mod(np.deg2rad(s.angle_deg), 2 * np.pi)) for s in slits} | {0.0})
    pts = [(0.0, 0.0)]
    rings = []
    for r in radii:
        m = max(6, round(2 * np.pi * r * n))
        ang = np.arange(m) * 2 * np.pi / m
        keep = np.all(np.abs(_wrap(ang[:, None] - np.array(slit_ang)[None, :])) > 0.35 * 2 * np.pi / m, axis=1)
        ang = np.sort(np.concatenate([ang[keep], slit_ang]))
        idx = np.arange(len(pts), len(pts) + len(ang))
        pts.extend(zip(r * np.cos(ang), r * np.sin(ang), strict=True))
        rings.append((ang, idx))
    tris = []
    a0, i0 = rings[0]
    for k in range(len(a0)):                                          # centre fan
        tris.append((0, i0[k], i0[(k + 1) % len(a0)]))
    for (A, ia), (B, ib) in itertools.pairwise(rings):  # zip neighbouring rings
        na, nb = len(A), len(B)
        Ae, Be = np.append(A, 2 * np.pi), np.append(B, 2 * np.pi)
        i = j = 0
        while i < na or j < nb:
            if j == nb or (i < na and Ae[i + 1] <= Be[j + 1]):
                tris.append((ia[i], ia[(i + 1) % na], ib[j % nb]))
                i += 1
            else:
                tris.append((ia[i % na], ib[(j + 1) % nb], ib[j]))
                j += 1
    p = np.array(pts).T
    t = np.array(tris).T
    # counter-clockwise orientation
    x, y = p[:, t]
    area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0])
    t[:, area < 0] = t[[0, 2, 1]][:, area < 0]
    # free slit faces: duplicate the nodes on each slit (tip excluded) for the elements below it
    r_all, th_all = np.hypot(*p), np.mod(np.arctan2(p[1], p[0]), 2 * np.pi)
    for s in slits:
        th = float(np.mod(np.deg2rad(s.angle_deg), 2 * np.pi))
        on = np.flatnonzero((np.abs(_wrap(th_all - th)) < 1e-9) & (r_all > 1.0 - s.length + 1e-9))
        dup = np.arange(p.shape[1], p.shape[1] + on.size)
        p = np.hstack([p, p[:, on]])
        r_all, th_all = np.append(r_all, r_all[on]), np.append(th_all, th_all[on])
        cx, cy = p[0, t].mean(axis=0), p[1, t].mean(axis=0)
        below = _wrap(np.arctan2(cy, cx) - th) < 0
        remap = dict(zip(on.tolist(), dup.tolist(), strict=True))
        for e in np.flatnonzero(below & np.isin(t, on).any(axis=0)):
            t[:, e] = [remap.get(int(v), int(v)) for v in t[:, e]]
    return MeshTri(np.ascontiguousarray(p, dtype=float), np.ascontiguousarray(t))


@dataclass
class PrecrackedDisk:
    """A disk with slits: assemble once, then :meth:`solve` for any water content field.

    Plane-stress linear elasticity (``eqn:elasticity1``, ``E = 1``) on
    :func:`disk_mesh` with P2 triangles; the stiffness matrix is factorised
    once. Lengths are over the wet packing radius, stresses over the effective
    modulus.

    Parameters
    ----------
    slits : tuple of Slit
        The radial slits.
    n : int
        Mesh rings (16 gives about 1600 triangles, 6600 unknowns; 32 four times as many).
    nu : float
        Poisson's ratio, 1/3 by default (READINGS 5).

    Attributes
    ----------
    mesh : skfem.MeshTri
        The mesh.
    basis : skfem.Basis
        The vector P2 basis; a displacement is a vector of ``basis.N`` dofs.

    Raises
    ------
    ParameterError
        From :func:`disk_mesh`, if ``n`` is not an integer >= 3.

    References
    ----------
    Cho et al. (2019), ``eqn:elasticity1``, ``eqn:shrinkagestrain`` (``sec:forces``),
    ``sec:control``; READINGS 5.

    Examples
    --------
    A uniform shrinkage strain is a pure contraction, ``u = eps_s x``, without stress:

    >>> disk = PrecrackedDisk((Slit(30.0, 0.3),), n=6)
    >>> u = disk.solve(lambda r, th: np.zeros_like(r), eps_dry=-0.1)
    >>> bool(np.allclose(disk.nodal(u), -0.1 * disk.mesh.p, atol=1e-12))
    True
    """

    slits: tuple[Slit, ...] = ()
    n: int = 16
    nu: float = NU

    def __post_init__(self):
        from scipy.sparse.linalg import splu
        from skfem import Basis, BilinearForm, ElementTriP2, ElementVector, asm
        from skfem.helpers import ddot, sym_grad, trace

        self.slits = tuple(self.slits)
        self.mesh = disk_mesh(self.n, self.slits)
        self.basis = Basis(self.mesh, ElementVector(ElementTriP2()), intorder=6)
        nu = self.nu
        self.mu = 1.0 / (2 * (1 + nu))                                # E = 1
        self.lam = nu / (1 - nu**2)                                   # plane stress

        @BilinearForm
        def a(u, v, w):
            return 2 * self.mu * ddot(sym_grad(u), sym_grad(v)) + self.lam * trace(sym_grad(u)) * trace(sym_grad(v))

        K = asm(a, self.basis).tocsc()
        p = self.mesh.p
        c = int(np.argmin(np.hypot(*p)))                              # the centre node
        nd = self.basis.nodal_dofs
        # pin the centre, and the y displacement of a node on the positive x axis inside every slit tip
        # (angle 0 is a node on every ring): its tangential displacement, which removes rotations
        r_in = 0.5 * min([1.0] + [1.0 - s.length for s in self.slits])
        on_axis = np.flatnonzero((np.abs(p[1]) < 1e-12) & (p[0] > 1e-12))
        q = int(on_axis[np.argmin(np.abs(p[0, on_axis] - r_in))])
        self.fixed = np.array([nd[0, c], nd[1, c], nd[1, q]])
        free = np.setdiff1d(np.arange(self.basis.N), self.fixed)
        self.free = free
        self.lu = splu(K[free][:, free].tocsc())
        # the crack mouths: the two copies of the rim node on each slit
        self.mouths = []
        for s in self.slits:
            th = np.deg2rad(s.angle_deg)
            d = np.hypot(p[0] - np.cos(th), p[1] - np.sin(th))
            pair = np.flatnonzero(d < 1e-9)
            if pair.size != 2:
                raise RuntimeError("slit mouth nodes not found; the mesh is inconsistent")
            # the copy used by the elements above the slit is the original (lower index)
            self.mouths.append((int(pair.min()), int(pair.max()), th))

    @_doc
    def solve(self, psi, *, eps_dry: float = -0.15):
        """Displacement (dof vector) for the water content ``psi(r, theta)`` (a callable on arrays).

        {params: }
        psi : callable
            ``psi(r, theta)`` on arrays of radii (over the packing radius) and
            angles (radians) of any shape: the water content (nondimensional).
        eps_dry : float
            The dry shrinkage strain (``eqn:edry``, nondimensional, < 0 when
            the beads shrink); the eigenstrain is ``eps_dry (1 - psi)``
            (``eqn:shrinkagestrain``).

        {returns: u : (basis.N,) ndarray | Displacement dofs over the packing radius (see :meth:`nodal`).}

        Raises
        ------
        ValueError
            If ``psi`` returns values that do not broadcast to the quadrature points' shape.

        {refs: ``eqn:elasticity1``, ``eqn:shrinkagestrain``.}

        {examples}
        A wet disk does not move:

        >>> disk = PrecrackedDisk(n=4)
        >>> bool(np.all(disk.solve(lambda r, th: np.ones_like(r)) == 0))
        True
        """
        from skfem import LinearForm, asm
        from skfem.helpers import div

        @LinearForm
        def rhs(v, w):
            x, y = w.x
            es = eps_dry * (1.0 - psi(np.hypot(x, y), np.arctan2(y, x)))   # eqn:shrinkagestrain
            return (2 * self.mu + 2 * self.lam) * es * div(v)            # C : (eps_s I) . grad v

        f = asm(rhs, self.basis)
        u = np.zeros(self.basis.N)
        u[self.free] = self.lu.solve(f[self.free])
        return u

    @_doc
    def openings(self, u):
        """Crack-mouth openings (over the packing radius), one per slit: + opening, - closing.

        The jump of the tangential displacement across each slit at the rim,
        ``(u_upper - u_lower) . e_theta``.

        {params: u}

        {returns: (n_slits,) ndarray | Openings over the packing radius, in the order of ``slits``.}

        Raises
        ------
        IndexError
            If ``u`` is shorter than ``basis.N`` (with at least one slit).

        {refs: ``sec:control`` (Fig. 6a).}

        {examples}
        Drying from the periphery opens the slit:

        >>> from labkit.models.profiles import periphery
        >>> disk = PrecrackedDisk((Slit(0.0, 0.5),), n=6)
        >>> op = disk.openings(disk.solve(lambda r, th: periphery(3.0)(r, th, 0.05), eps_dry=-0.1))
        >>> op.shape, bool(op[0] > 0)
        ((1,), True)
        """
        nd = self.basis.nodal_dofs
        out = []
        for upper, lower, th in self.mouths:
            du = u[nd[:, upper]] - u[nd[:, lower]]
            out.append(float(du @ np.array([-np.sin(th), np.cos(th)])))
        return np.array(out)

    @_doc
    def nodal(self, u):
        """Vertex displacements ``(2, n_vertices)`` (over the packing radius).

        {params: u}

        {returns: (2, n_vertices) ndarray | ``u_x, u_y`` at the vertices ``mesh.p``.}

        Raises
        ------
        IndexError
            If ``u`` is shorter than ``basis.N``.

        {examples}
        >>> disk = PrecrackedDisk(n=4)
        >>> disk.nodal(np.zeros(disk.basis.N)).shape == disk.mesh.p.shape
        True
        """
        return u[self.basis.nodal_dofs]

    @_doc
    def stress(self, u, psi, *, eps_dry: float = -0.15):
        """Stress over E at the vertices: ``sigma_xx, sigma_yy, sigma_xy, sigma_rr, sigma_tt`` (P1 projection).

        ``sigma = C : (grad_s u - eps_s I)`` at the quadrature points
        (``eqn:elasticity1`` solved for the stress), projected onto P1 in L2.

        {params: u}
        psi : callable
            The water content ``psi(r, theta)`` that ``u`` was solved for.
        eps_dry : float
            The dry shrinkage strain used by :meth:`solve` (``eqn:edry``).

        Returns
        -------
        dict of (n_vertices,) ndarray
            ``sigma_xx``, ``sigma_yy``, ``sigma_xy``, ``sigma_rr``, ``sigma_tt``
            over the effective modulus (nondimensional; tension > 0).

        Raises
        ------
        RuntimeError
            If the quadrature rules of the P2 and P1 bases differ.

        {refs: ``eqn:elasticity1``, ``eqn:stress``; READINGS 5.}

        {examples}
        An intact disk dried from the rim has the series' rim hoop stress
        ``-eps_dry (psi_mean - psi(1))`` (READINGS 5):

        >>> from labkit.models import continuum
        >>> from labkit.models.profiles import periphery
        >>> disk = PrecrackedDisk(n=8)
        >>> def psi(r, th):
        ...     return periphery(3.0)(r, th, 0.05)
        >>> st = disk.stress(disk.solve(psi, eps_dry=-0.1), psi, eps_dry=-0.1)
        >>> exact = 0.1 * (continuum.mean_water_content(0.05, 3.0) - continuum.water_content(1.0, 0.05, 3.0))
        >>> rim = hoop_edge_indices(disk.mesh)
        >>> # tolerance: second-order mesh error, 0.8 % measured at n = 8
        >>> bool(np.abs(st["sigma_tt"][rim] / exact - 1).max() < 0.02)
        True
        """
        from skfem import Basis, ElementTriP1

        b1 = Basis(self.mesh, ElementTriP1(), intorder=6)
        du = self.basis.interpolate(u).grad                           # (2, 2, nelem, nqp)
        x, y = self.basis.mapping.F(self.basis.X)
        es = eps_dry * (1.0 - psi(np.hypot(x, y), np.arctan2(y, x)))
        exx, eyy = du[0, 0] - es, du[1, 1] - es
        exy = 0.5 * (du[0, 1] + du[1, 0])
        tr = exx + eyy
        sxx = 2 * self.mu * exx + self.lam * tr
        syy = 2 * self.mu * eyy + self.lam * tr
        sxy = 2 * self.mu * exy
        qb = self.basis
        proj = {}
        for name, fld in (("sigma_xx", sxx), ("sigma_yy", syy), ("sigma_xy", sxy)):
            proj[name] = _project(qb, b1, fld)
        px, py = self.mesh.p
        th = np.arctan2(py, px)
        c, s = np.cos(th), np.sin(th)
        proj["sigma_rr"] = c * c * proj["sigma_xx"] + s * s * proj["sigma_yy"] + 2 * s * c * proj["sigma_xy"]
        proj["sigma_tt"] = s * s * proj["sigma_xx"] + c * c * proj["sigma_yy"] - 2 * s * c * proj["sigma_xy"]
        return proj


def _project(src_basis, b1, values):
    """L2 projection onto P1 of a field given at the quadrature points of ``src_basis``."""
    from scipy.sparse.linalg import spsolve
    from skfem import BilinearForm, LinearForm, asm

    if b1.X.shape != src_basis.X.shape:
        raise RuntimeError("quadrature rules differ")

    @BilinearForm
    def mass(u, v, w):
        return u * v

    @LinearForm
    def load(v, w):
        return w["f"] * v

    M = asm(mass, b1)
    rhs = asm(load, b1, f=values)
    return spsolve(M.tocsc(), rhs)


@_doc
def hoop_edge_indices(mesh):
    """Vertices on the rim (r = 1) in order of angle.

    {params: }
    mesh : skfem.MeshTri
        A mesh of the unit disk (:func:`disk_mesh`).

    Returns
    -------
    (K,) ndarray of int
        Indices into ``mesh.p`` of the vertices at ``r = 1`` (to 1e-9), sorted
        by polar angle in ``(-pi, pi]``; the two copies of a slit mouth both appear.

    {examples}
    >>> m = disk_mesh(8)
    >>> idx = hoop_edge_indices(m)
    >>> bool(np.allclose(np.hypot(*m.p[:, idx]), 1.0)), len(idx) == round(2 * np.pi * 8)
    (True, True)
    """
    r = np.hypot(*mesh.p)
    idx = np.flatnonzero(np.abs(r - 1.0) < 1e-9)
    return idx[np.argsort(np.arctan2(mesh.p[1, idx], mesh.p[0, idx]))]



@_doc
def run(disk: PrecrackedDisk, psi, taus, *, eps_dry: float, progress=None) -> dict:
    """Follow the slits' openings over time for ``psi(r, theta, tau)``; a dict of arrays.

    {params: }
    disk : PrecrackedDisk
        The assembled disk.
    psi : callable
        ``psi(r, theta, tau)``: the water content (nondimensional) on arrays of
        radii (over the packing radius) and angles (radians) at a scalar
        Fourier number ``tau`` (e.g. :func:`labkit.models.profiles.make_profile`).
    taus : (T,) array_like
        Fourier numbers ``D t / R^2`` (nondimensional) at which to solve.
    eps_dry : float
        The dry shrinkage strain (``eqn:edry``), nondimensional.
    progress : callable, optional
        Called with the number of times solved so far after each time.

    Returns
    -------
    dict
        ``tau``: ``(T,)``; ``opening``: ``(T, n_slits)`` crack-mouth openings over
        the packing radius; ``rim_hoop_max`` and ``rim_hoop_min``: ``(T,)``, the
        largest and smallest hoop stress over E on the rim at least 30 degrees
        from every slit (a third of the smallest spacing when slits are closer
        than 90 degrees).

    Raises
    ------
    ValueError
        If ``psi`` returns values that do not broadcast to the quadrature points' shape.

    {refs: ``sec:control`` (Fig. 6a), ``eqn:shrinkagestrain``.}

    {examples}
    Without slits the rim's hoop stress is the series' (``eqn:stress``, READINGS 5):

    >>> from labkit.models import continuum
    >>> from labkit.models.profiles import periphery
    >>> res = run(PrecrackedDisk(n=8), periphery(3.0), [0.05], eps_dry=-0.1)
    >>> exact = 0.1 * (continuum.mean_water_content(0.05, 3.0) - continuum.water_content(1.0, 0.05, 3.0))
    >>> res["opening"].shape, bool(abs(res["rim_hoop_max"][0] / exact - 1) < 0.02)  # 0.6 % at n = 8
    ((1, 0), True)
    """
    taus = np.asarray(taus, float)
    rim = hoop_edge_indices(disk.mesh)
    th = np.arctan2(disk.mesh.p[1, rim], disk.mesh.p[0, rim])
    far = np.ones(rim.size, bool)
    ang = sorted(np.mod([s.angle_deg for s in disk.slits], 360.0))
    gaps = np.diff([*ang, ang[0] + 360.0]) if ang else [360.0]
    excl = np.deg2rad(min(30.0, float(min(gaps)) / 3.0))             # 30 deg, less between close slits
    for s in disk.slits:
        far &= np.abs(_wrap(th - np.deg2rad(s.angle_deg))) > excl
    ops, smax, smin = [], [], []
    for k, tau in enumerate(taus):
        def f(r, t, _tau=tau):
            return psi(r, t, _tau)
        u = disk.solve(f, eps_dry=eps_dry)
        ops.append(disk.openings(u))
        st = disk.stress(u, f, eps_dry=eps_dry)["sigma_tt"][rim[far]]
        smax.append(float(st.max()))
        smin.append(float(st.min()))
        if progress:
            progress(k + 1)
    return {"tau": taus, "opening": np.array(ops).reshape(len(taus), len(disk.slits)),
            "rim_hoop_max": np.array(smax), "rim_hoop_min": np.array(smin)}
