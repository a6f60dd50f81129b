"""Forward model of what a camera sees of a drying packing: the outline of its edge beads.

The DEM's continuum limit (:func:`labkit.models.fullcontinuum.solve_edge_ring`:
the DEM's diffusivity and evaporation, ``eqn:actualshrinkagestrain``, the edge
beads as one ring that evaporates from its own water) gives, for a DEM Biot
number ``Bi`` (the criteria's), the displacement of the edge beads' centres and
their volume. The outline a camera sees is the outer envelope of the edge
beads,

    O(t) = X_0 (1 + u_r(r_e) / r_e) + R_wet V_e^(1/3),        X_0 = O_0 - R_wet,

with ``O_0`` the wet outline, ``R_wet`` the bead radius, ``V_e`` the edge
beads' volume over its wet value. The conversions between the DEM and its
continuum limit are those of docs/physics.md 10: ``Bi_c = K Bi``,
``tau_c = c_D tau``, ``tau = D_wet t / R_pack^2`` with ``R_pack`` the
area-equivalent radius of the wet packing, ``O_0 - R_pack`` a geometric constant
of the hexagonal disk (0.083 bead radii at ``delta_wet = 0.22``, 0.18 at 0.35,
nearly independent of the number of beads).

:class:`OutlineTable` tabulates the model once over a grid of Biot numbers and
Fourier numbers (one batched integration, about 0.3 s), so that a fit evaluates
it by interpolation (microseconds).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from labkit.errors import ParameterError
from labkit.params import biot_dem_to_continuum, dem_diffusivity_factor

__all__ = ["OutlineTable", "outline_table", "wet_geometry"]

BI_GRID = np.logspace(-1.5, 3.5, 26)        # DEM Biot numbers tabulated (5 per decade)


@lru_cache(maxsize=16)
def _disk_geometry(delta_wet: float, M: int):
    from labkit.models.dem.exposure import exposure
    from labkit.models.dem.packing import hexagonal_disk_count
    from labkit.synth.disk import outline_circle

    p = hexagonal_disk_count(int(M), delta_wet=delta_wet)
    l = 2.0 - delta_wet
    rho = math.sqrt(p.M * math.sqrt(3.0) / 2.0 * l**2 / math.pi)          # area-equivalent radius
    _, _, O0 = outline_circle(p.positions, p.radii)
    om = exposure(p.positions, p.radii, reach=8.0)
    edge_exposure = float(np.sum(om)) * l / (2.0 * math.pi * rho)       # as DEMResult.inputs["edge_exposure"]
    return float(O0 - rho), edge_exposure


def wet_geometry(outline_um: float, bead_radius_um: float, delta_wet: float) -> dict:
    """Area-equivalent radius, bead count and edge exposure of a hexagonal disk with this outline.

    Parameters
    ----------
    outline_um : float
        Radius of the wet packing's outline (the circle through its edge beads' outer edges), um.
    bead_radius_um : float
        Wet bead radius, um.
    delta_wet : float
        Wet precompression.

    Returns
    -------
    dict
        ``rho`` (area-equivalent radius over the bead radius, the DEM's ``R_pack / R_wet``),
        ``M`` (number of beads), ``outline_offset`` (``O_0 - rho`` in bead radii) and
        ``edge_exposure`` (line-of-sight exposure per lattice spacing, as
        ``DEMResult.inputs["edge_exposure"]``; computed on a disk of at most 721 beads,
        where it has converged to 1 %).

    Examples
    --------
    The paper's 187-bead disk of 67 um beads at delta_wet = 0.22 has an outline of 862 um:

    >>> g = wet_geometry(861.8, 67.0, 0.22)
    >>> round(g["rho"], 2), g["M"]
    (12.78, 187)
    """
    if not (np.isfinite(outline_um) and np.isfinite(bead_radius_um) and outline_um > 4 * bead_radius_um > 0):
        raise ParameterError(
            f"the wet outline ({outline_um!r} um) must exceed 4 bead radii ({bead_radius_um!r} um): pass "
            "bead_radius_um, the wet bead radius in um (e.g. from `labkit beads`).")
    off, _ = _disk_geometry(round(float(delta_wet), 3), 187)
    rho = outline_um / bead_radius_um - off
    l = 2.0 - delta_wet
    M = round(math.pi * rho**2 / (math.sqrt(3.0) / 2.0 * l**2))
    _, om = _disk_geometry(round(float(delta_wet), 3), int(min(max(M, 7), 721)))
    return {"rho": float(rho), "M": M, "outline_offset": off, "edge_exposure": om}


class OutlineTable:
    """The outline model tabulated over DEM Biot numbers and continuum Fourier numbers.

    Use :func:`outline_table` (cached) rather than the constructor.

    Parameters
    ----------
    S, delta_wet : float
        Shrink ratio and wet precompression.
    rho : float
        Area-equivalent wet packing radius over the bead radius.
    edge_exposure : float
        Edge exposure of the disk (:func:`wet_geometry`).
    tau_max : float
        Largest DEM Fourier number to tabulate.
    """

    def __init__(self, S, delta_wet, rho, edge_exposure, tau_max):
        from labkit.models.fullcontinuum import solve_edge_ring

        self.S, self.delta_wet, self.rho, self.edge_exposure = S, delta_wet, rho, edge_exposure
        self.c_D = float(dem_diffusivity_factor(delta_wet))
        self.K = float(biot_dem_to_continuum(1.0, S, delta_wet, edge_exposure=edge_exposure))
        self.log_bi = np.log(BI_GRID)
        self.tau = np.concatenate([[0.0], np.geomspace(1e-6, tau_max, 240)])   # DEM tau
        ring = math.sqrt(3.0) / 2.0 * (2.0 - delta_wet) / rho                     # radial row spacing / R_pack
        sol = solve_edge_ring(self.c_D * self.tau, Bi=self.K * BI_GRID, S=S, delta_wet=delta_wet,
                              ring_width=min(ring, 0.45))                          # tau_c = c_D tau, Bi_c = K Bi
        self.stretch = sol.edge_stretch.T.copy()                                   # (B, T)
        self.bead = np.cbrt(sol.edge_volume).T.copy()                              # edge bead radius / R_wet
        self.packing_radius = sol.packing_radius.T.copy()

    def curves(self, tau):
        """Spline in log Bi of the tabulated curves at the DEM Fourier numbers ``tau`` (linear in tau).

        Returns a callable ``f(log_bi) -> (stretch, bead)`` with arrays shaped like ``tau``.
        """
        from scipy.interpolate import CubicSpline

        tau = np.asarray(tau, dtype=float)
        if np.any(tau > self.tau[-1] * (1 + 1e-9)):
            raise ParameterError(f"tau up to {tau.max():.4g} lies beyond the table ({self.tau[-1]:.4g}).")
        k = np.clip(np.searchsorted(self.tau, tau, side="right") - 1, 0, len(self.tau) - 2)
        w = (tau - self.tau[k]) / (self.tau[k + 1] - self.tau[k])
        st = (1 - w) * self.stretch[:, k] + w * self.stretch[:, k + 1]
        be = (1 - w) * self.bead[:, k] + w * self.bead[:, k + 1]
        cs = CubicSpline(self.log_bi, st, axis=0)
        cb = CubicSpline(self.log_bi, be, axis=0)
        lo, hi = self.log_bi[0], self.log_bi[-1]

        def f(log_bi):
            x = float(np.clip(log_bi, lo, hi))
            return cs(x), cb(x)

        return f


@lru_cache(maxsize=32)
def _table(S, delta_wet, rho, edge_exposure, tau_max):
    return OutlineTable(S, delta_wet, rho, edge_exposure, tau_max)


def outline_table(S: float, delta_wet: float, rho: float, edge_exposure: float, tau_max: float) -> OutlineTable:
    """A cached :class:`OutlineTable` (rho rounded to 0.05, tau_max up to the next power of 2).

    Examples
    --------
    >>> t = outline_table(1.4, 0.22, 12.78, 0.327, 0.3)
    >>> bool(t.tau[-1] >= 0.3)
    True
    """
    rho_k = round(float(rho) * 20) / 20
    tm = 2.0 ** math.ceil(math.log2(max(float(tau_max), 1e-3)))
    return _table(round(float(S), 4), round(float(delta_wet), 4), rho_k, round(float(edge_exposure), 3), tm)
