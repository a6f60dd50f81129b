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
"""

from __future__ import annotations

import numpy as np

from labkit.errors import ParameterError

__all__ = ["PROFILES", "periphery", "radial_fv", "make_profile"]

PROFILES = ("periphery", "interior", "hole")


def periphery(Bi: float):
    """``psi(r, theta, tau)`` of periphery drying: the Bessel series (``eqn:simpletransportsolution``)."""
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
    """Axisymmetric finite-volume solution; returns ``(r_centres, psi[len(taus), n_cells])``.

    ``Bi_edge``: Robin coefficient at the rim (0: sealed); ``hole_radius``, ``Bi_hole``: the sink.
    """
    from scipy import sparse
    from scipy.integrate import solve_ivp

    taus = np.asarray(taus, float)
    if np.any(taus < 0) or np.any(np.diff(taus) < 0):
        raise ParameterError("the times tau must be >= 0 and increasing.")
    if Bi_edge < 0 or Bi_hole < 0 or not 0 <= hole_radius < 1:
        raise ParameterError(f"need Bi_edge >= 0, Bi_hole >= 0 and 0 <= hole_radius < 1; got {Bi_edge}, {Bi_hole}, "
                             f"{hole_radius}.")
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
    """``psi(r, theta, tau)`` for ``kind`` in `PROFILES` (see the module docstring).

    ``taus``: for the finite-volume profiles, the times that will be asked for (solved once,
    interpolated in r; other times interpolated linearly in tau).
    """
    if kind not in PROFILES:
        raise ParameterError(f"profile must be one of {', '.join(PROFILES)}, got {kind!r}.")
    if not (np.isfinite(Bi) and Bi >= 0) or (kind != "interior" and not Bi > 0):
        raise ParameterError(f"Bi must be finite and > 0 (>= 0 for interior drying), got {Bi}.")
    if kind == "periphery":
        return periphery(Bi)
    if not 0 < hole_radius < 1:
        raise ParameterError(f"hole radius must lie in (0, 1) packing radii, got {hole_radius}.")
    if Bi_hole is None and kind == "interior" and not Bi > 0:
        raise ParameterError("interior drying with Bi = 0 needs the hole's sink rate (Bi_hole, --hole-bi).")
    q = 2.0 * Bi / hole_radius**2 if Bi_hole is None else float(Bi_hole)
    if not (np.isfinite(q) and q > 0):
        raise ParameterError(f"the hole's sink rate must be finite and > 0, got {q}.")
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
