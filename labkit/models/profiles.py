"""Drying profiles: water content fields ``psi(r, theta, tau)`` for the finite-element model (sec:control).

Lengths over the packing radius, time ``tau = D t / R^2`` (the continuum model's),
water content ``psi`` from 1 (wet) to 0 (dry). Transport is ``eqn:simpletransport``,
``d psi / d tau = laplacian(psi)``, with evaporation

* at the periphery, ``-d psi / d r = Bi psi`` at ``r = 1`` (``eqn:bc``; ``Bi`` the
  continuum's, ``h R / D``), the paper's standard case: `periphery` (the Bessel
  series of `labkit.models.continuum`);
* through a hole of radius ``a`` in the top surface over the centre: a sink
  ``-Bi_hole psi`` for ``r < a`` (a depth-averaged top evaporation; ``Bi_hole`` in
  units of ``D / R^2``). `interior` seals the periphery (all evaporation through the
  hole), `hole` keeps the periphery open too (the paper's Fig. 6b experiment: a hole
  in the cover of a packing that also dries at its rim).

By default ``Bi_hole = 2 Bi / a^2``: the hole then takes out as much water per unit
time as the rim would at the same psi (``pi a^2 Bi_hole = 2 pi Bi``). These
axisymmetric problems are solved by finite volumes in r (second order, tested
against the series) and integrated by `scipy.integrate.solve_ivp` (BDF).
Any callable ``psi(r, theta, tau)`` serves as a user profile.

References
----------
Cho et al., Soft Matter 15, 4689 (2019), ``sec:control`` (Fig. 6),
``eqn:simpletransport``, ``eqn:bc``, ``eqn:simpletransportsolution``;
docs/physics.md section 16.

Examples
--------
Drying through a hole in the cover dries the centre first:

>>> psi = make_profile("interior", Bi=1.0, hole_radius=0.25, taus=[0.2])
>>> centre, rim = psi(np.array([0.0, 1.0]), 0.0, 0.2)
>>> bool(centre < rim < 1)
True
"""

from __future__ import annotations

import numpy as np

from labkit.errors import ParameterError

__all__ = ["PROFILES", "periphery", "radial_fv", "make_profile"]

#: The drying profiles :func:`make_profile` knows (see the module docstring).
PROFILES = ("periphery", "interior", "hole")


def periphery(Bi: float):
    """``psi(r, theta, tau)`` of periphery drying: the Bessel series (``eqn:simpletransportsolution``).

    The series of :func:`labkit.models.continuum.water_content`, tabulated on
    4001 radii at each new ``tau`` asked for and interpolated linearly in ``r``
    (error ~1e-8 in ``psi``).

    Parameters
    ----------
    Bi : float
        Continuum Biot number ``h R / D`` (``eqn:bc``, nondimensional), >= 0.

    Returns
    -------
    psi : callable
        ``psi(r, theta, tau)``: ``r`` an array of radii over the packing radius
        in [0, 1] (any shape), ``theta`` the polar angle in radians (ignored:
        axisymmetric), ``tau`` a scalar Fourier number ``D t / R^2``; returns the
        water content (nondimensional) of the shape of ``r``.

    Raises
    ------
    ParameterError
        When called, if ``tau`` is negative or ``Bi`` is negative or NaN.

    References
    ----------
    Cho et al. (2019), ``eqn:simpletransportsolution``, ``eqn:bc`` (``sec:transport``).

    Examples
    --------
    >>> from labkit.models import continuum
    >>> r = np.linspace(0.0, 1.0, 7)
    >>> psi = periphery(2.0)
    >>> # tolerance: linear interpolation on a grid of spacing 2.5e-4, error <= h^2/8 |psi''| ~ 1e-8
    >>> bool(np.abs(psi(r, 0.0, 0.1) - continuum.water_content(r, 0.1, 2.0)).max() < 1e-7)
    True
    """
    from labkit.models import continuum

    grid = np.linspace(0.0, 1.0, 4001)                                # axisymmetric: tabulate in r, then
    cache = {}                                                       # interpolate (error ~ 1e-8 of psi)

    def psi(r, theta, tau):
        if tau not in cache:
            cache.clear()
            cache[tau] = np.asarray(continuum.water_content(grid, tau, Bi))
        return np.interp(np.asarray(r, float), grid, cache[tau])

    return psi


def radial_fv(taus, *, Bi_edge: float, hole_radius: float = 0.0, Bi_hole: float = 0.0, n_cells: int = 200):
    """Axisymmetric finite-volume solution of ``d psi / d tau = lap psi - Bi_hole psi [r < a]``.

    ``n_cells`` equal cells in ``r`` (second order), the Robin condition
    ``-d psi / d r = Bi_edge psi`` at ``r = 1`` (``eqn:bc``), a uniform initial
    state ``psi = 1``, integrated by ``scipy.integrate.solve_ivp`` (BDF,
    ``rtol = 1e-8``).

    Parameters
    ----------
    taus : (T,) array_like
        Fourier numbers ``D t / R^2`` (nondimensional) at which to return the
        solution, >= 0 and non-decreasing.
    Bi_edge : float
        Robin coefficient at the rim (the continuum Biot number, nondimensional),
        >= 0; 0 seals the rim.
    hole_radius : float
        Radius ``a`` of the evaporating hole over the packing radius, in [0, 1).
    Bi_hole : float
        Sink rate under the hole in units of ``D / R^2``, >= 0.
    n_cells : int
        Number of radial cells.

    Returns
    -------
    r : (n_cells,) ndarray
        Cell centres over the packing radius.
    psi : (T, n_cells) ndarray
        Water content (nondimensional) at each ``tau`` and cell.

    Raises
    ------
    ParameterError
        If ``taus`` are negative or decreasing, or ``Bi_edge``, ``Bi_hole`` or
        ``hole_radius`` are out of range.
    RuntimeError
        If the ODE solver fails.

    References
    ----------
    Cho et al. (2019), ``eqn:simpletransport``, ``eqn:bc`` (``sec:transport``),
    ``sec:control``; docs/physics.md section 16.

    Examples
    --------
    Against the Bessel series at ``Bi = 2``: halving the cells divides the
    error by about 4 (second order):

    >>> from labkit.models import continuum
    >>> def err(n):
    ...     r, psi = radial_fv([0.1, 0.5], Bi_edge=2.0, n_cells=n)
    ...     return np.abs(psi - continuum.water_content(r, np.array([[0.1], [0.5]]), 2.0)).max()
    >>> order = np.log2(err(50) / err(100))
    >>> bool(1.8 < order < 2.2)  # tolerance: the observed order 2.0, +- 0.2 for the time integration
    True

    A sealed disk stays wet:

    >>> r, psi = radial_fv([0.0, 1.0], Bi_edge=0.0, n_cells=20)
    >>> psi.shape, bool(np.allclose(psi, 1.0, atol=1e-9))
    ((2, 20), True)
    """
    from scipy import sparse
    from scipy.integrate import solve_ivp

    taus = np.asarray(taus, float)
    if np.any(taus < 0) or np.any(np.diff(taus) < 0):
        raise ParameterError(f"taus must be >= 0 and non-decreasing, got {taus.tolist()[:6]}: pass the Fourier "
                             "numbers D t / R^2 in increasing order.")
    if Bi_edge < 0:
        raise ParameterError(f"Bi_edge must be >= 0, got {Bi_edge}: it is the rim's Biot number (0 seals the rim).")
    if Bi_hole < 0:
        raise ParameterError(f"Bi_hole must be >= 0, got {Bi_hole}: it is the hole's sink rate in D / R^2.")
    if not 0 <= hole_radius < 1:
        raise ParameterError(f"hole_radius must lie in [0, 1) packing radii, got {hole_radius}.")
    n = int(n_cells)
    edges = np.linspace(0.0, 1.0, n + 1)
    rc = 0.5 * (edges[1:] + edges[:-1])
    dr = 1.0 / n
    vol = 0.5 * (edges[1:] ** 2 - edges[:-1] ** 2)                    # r dr per radian
    # fraction of each cell under the hole (by area)
    inner = np.clip(np.minimum(edges[1:], hole_radius), edges[:-1], None)
    under = np.clip(0.5 * (inner**2 - edges[:-1] ** 2) / vol, 0.0, 1.0)
    # conductances between cells (face radius / dr), and the rim: psi_face = psi_n / (1 + Bi dr/2)
    g = edges[1:-1] / dr
    main = np.zeros(n)
    main[:-1] -= g
    main[1:] -= g
    main[-1] -= Bi_edge / (1.0 + Bi_edge * 0.5 * dr)                  # eqn:bc at r = 1 (face radius 1)
    main -= Bi_hole * under * vol
    A = sparse.diags([main, g, g], [0, 1, -1], format="csc")
    A = sparse.diags(1.0 / vol) @ A
    sol = solve_ivp(lambda t, y: A @ y, (0.0, float(taus[-1]) if taus[-1] > 0 else 1e-12), np.ones(n),
                    method="BDF", jac=A, t_eval=taus, rtol=1e-8, atol=1e-11)
    if not sol.success:
        raise RuntimeError(f"diffusion solver failed: {sol.message}")
    return rc, sol.y.T


def make_profile(kind: str, *, Bi: float, hole_radius: float = 0.25, Bi_hole: float | None = None,
                 taus=None, n_cells: int = 200):
    """``psi(r, theta, tau)`` for ``kind`` in :data:`PROFILES` (see the module docstring).

    Parameters
    ----------
    kind : {"periphery", "interior", "hole"}
        ``periphery``: the Bessel series (:func:`periphery`); ``interior``: a
        sealed rim and a hole over the centre; ``hole``: the rim and the hole
        both evaporate (Fig. 6b).
    Bi : float
        Continuum Biot number of the rim ``h R / D`` (``eqn:bc``, nondimensional):
        finite and > 0, or >= 0 for ``interior`` (where it only sets the default
        ``Bi_hole``).
    hole_radius : float
        Radius of the hole over the packing radius, in (0, 1); not used by
        ``periphery``.
    Bi_hole : float, optional
        Sink rate under the hole in units of ``D / R^2``, > 0; by default
        ``2 Bi / hole_radius^2`` (the rim's rate of water loss at equal psi).
    taus : (T,) array_like, optional
        For the finite-volume profiles, the Fourier numbers that will be asked
        for (solved once, interpolated in ``r``; other times interpolated
        linearly in ``tau``). By default 0 and 200 values from 1e-4 to 5.
    n_cells : int
        Radial cells of the finite-volume solution.

    Returns
    -------
    psi : callable
        ``psi(r, theta, tau)``: water content (nondimensional) of the shape of
        the array ``r`` (radii over the packing radius, in [0, 1]) at the scalar
        Fourier number ``tau``; ``theta`` (radians) is ignored. The
        finite-volume profiles carry ``psi.taus`` (the solved times) and
        ``psi.q`` (the sink rate used).

    Raises
    ------
    ParameterError
        If ``kind`` is unknown, or ``Bi``, ``hole_radius`` or ``Bi_hole`` is out
        of range (one line naming the argument, the range and the value).

    References
    ----------
    Cho et al. (2019), ``sec:control`` (Fig. 6), ``eqn:simpletransport``,
    ``eqn:bc``; docs/physics.md section 16.

    Examples
    --------
    The default sink takes out as much water as the rim would
    (``pi a^2 Bi_hole = 2 pi Bi``):

    >>> psi = make_profile("hole", Bi=1.0, hole_radius=0.25, taus=[0.2])
    >>> float(psi.q), float(np.pi * 0.25**2 * psi.q / (2 * np.pi))
    (32.0, 1.0)
    >>> make_profile("ring", Bi=1.0)
    Traceback (most recent call last):
    ...
    labkit.errors.ParameterError: kind must be one of periphery, interior, hole, got 'ring'.
    """
    if kind not in PROFILES:
        raise ParameterError(f"kind must be one of {', '.join(PROFILES)}, got {kind!r}.")
    if not (np.isfinite(Bi) and Bi >= 0) or (kind != "interior" and not Bi > 0):
        raise ParameterError(f"Bi must be finite and > 0 (>= 0 for interior drying), got {Bi}.")
    if kind == "periphery":
        return periphery(Bi)
    if not 0 < hole_radius < 1:
        raise ParameterError(f"hole_radius must lie in (0, 1) packing radii, got {hole_radius}.")
    if Bi_hole is None and kind == "interior" and not Bi > 0:
        raise ParameterError("Bi_hole must be given for interior drying with Bi = 0, got None: pass the hole's "
                             "sink rate in D / R^2 (--hole-bi).")
    q = 2.0 * Bi / hole_radius**2 if Bi_hole is None else float(Bi_hole)
    if not (np.isfinite(q) and q > 0):
        raise ParameterError(f"Bi_hole must be finite and > 0, got {q}: it is the hole's sink rate in D / R^2.")
    if taus is None:
        taus = np.concatenate([[0.0], np.geomspace(1e-4, 5.0, 200)])
    taus = np.unique(np.concatenate([[0.0], np.asarray(taus, float)]))
    rc, P = radial_fv(taus, Bi_edge=Bi if kind == "hole" else 0.0, hole_radius=hole_radius, Bi_hole=q,
                      n_cells=n_cells)
    r_ext = np.concatenate([[0.0], rc, [1.0]])

    def psi(r, theta, tau):
        k = np.searchsorted(taus, tau)
        if k == 0 or taus[min(k, len(taus) - 1)] == tau:
            row = P[min(k, len(taus) - 1)]
        else:
            k = min(k, len(taus) - 1)
            w = (tau - taus[k - 1]) / (taus[k] - taus[k - 1])
            row = (1 - w) * P[k - 1] + w * P[k]
        # ends: zero slope at the centre; at the rim the Robin face value
        edge = row[-1] / (1.0 + (Bi if kind == "hole" else 0.0) * 0.5 / n_cells)
        prof = np.concatenate([[row[0]], row, [edge]])
        return np.interp(np.asarray(r, float), r_ext, prof)

    psi.taus = taus
    psi.q = q
    return psi
