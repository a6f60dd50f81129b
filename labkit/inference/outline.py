"""Forward model of what a camera sees of a drying packing: the outline of its edge beads.

The DEM's continuum limit (:func:`labkit.models.fullcontinuum.solve_edge_ring`:
the DEM's diffusivity and evaporation, ``eqn:actualshrinkagestrain``, the edge
beads as one ring that evaporates from its own water) gives, for a DEM Biot
number ``Bi`` (the criteria's), the displacement of the edge beads' centres and
their volume. The outline a camera sees is taken as the tip outline, the circle through the
convex hull of the edge beads (:func:`tip_outline`, ``segment_packing``'s
``hull_radius_px``), modelled as

    O(t) = X_0 (1 + u_r(r_e) / r_e) + R_wet V_e^(1/3) [+ R_wet c(tau; S, delta_wet, Bi)],   X_0 = O_0 - R_wet,

with ``O_0`` the wet outline, ``R_wet`` the bead radius, ``V_e`` the edge
beads' volume over its wet value. The conversions between the DEM and its
continuum limit are those of docs/physics.md 10: ``Bi_c = K Bi``,
``tau_c = c_D tau``, ``tau = D_wet t / R_pack^2`` with ``R_pack`` the
area-equivalent radius of the wet packing, ``O_0 - R_pack`` a geometric constant
of labkit's hexagonal disk of that many beads (0.55 bead radii at ``delta_wet = 0.22``
and 0.59 at 0.35 for 187 beads; 0.21-0.28 for the perfect hexagons of 37 and 91).
``c`` is the DEM-surrogate correction (:func:`dem_outline_correction`, docs/physics.md 23):
labkit's DEM outline minus the continuum limit's, tabulated from DEM runs, which makes
the model the DEM's (its relaxation tolerance and friction hold the packing's centres
back early; the outline follows its most exposed beads).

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

__all__ = ["OutlineTable", "outline_table", "wet_geometry", "dem_outline_correction", "correction_covers",
           "tip_outline"]

BI_GRID = np.logspace(-1.5, 3.5, 26)        # DEM Biot numbers tabulated (5 per decade)
_CORRECTION_FILE = "dem_outline_correction.json"   # made by benchmarks/biot_dem_surrogate.py


@lru_cache(maxsize=1)
def _correction_data():
    import json
    from pathlib import Path

    d = json.loads((Path(__file__).with_name(_CORRECTION_FILE)).read_text())
    C = np.array(d["correction"])
    if C.ndim == 4:                                    # one disk size
        C, per = C[None], [math.sqrt(d["M"] * math.sqrt(3.0) / 2.0 / math.pi)]
    else:
        per = d["rho_per_spacing"]
    return (np.array(d["S"]), np.array(d["delta_wet"]), np.log(np.array(d["Bi"])), np.array(d["tau"]),
            C, np.array(per), {k: d[k] for k in ("M", "F_fr", "relaxation")})


def correction_covers(S: float, delta_wet: float) -> bool:
    """Whether the DEM-surrogate correction is tabulated at ``(S, delta_wet)``.

    Parameters
    ----------
    S, delta_wet : float
        Shrink ratio and wet precompression of the beads.

    Returns
    -------
    bool
        True inside the table's range (ends included).

    Examples
    --------
    >>> correction_covers(1.3, 0.35), correction_covers(1.8, 0.35)
    (True, False)
    """
    Sg, Dg = _correction_data()[:2]
    return bool(Sg[0] - 1e-9 <= float(S) <= Sg[-1] + 1e-9 and Dg[0] - 1e-9 <= float(delta_wet) <= Dg[-1] + 1e-9)


def dem_outline_correction(S: float, delta_wet: float, log_bi, tau, rho: float | None = None):
    """The DEM-surrogate correction of the outline model's shrinkage, wet bead radii (docs/physics.md 23).

    ``[O_DEM(tau) - O_DEM(0)] - [O_model(tau) - O_model(0)]`` tabulated from labkit's DEM
    (hexagonal disks of M = 91 and 187 beads, F_fr = 0.003, FIRE relaxation;
    ``benchmarks/biot_dem_surrogate.py``), interpolated linearly in the wet packing radius ``rho``,
    bilinearly in ``(S, delta_wet)``, and linearly in ``log Bi`` and in DEM ``tau``, each held at the
    ends of the table.

    Parameters
    ----------
    S, delta_wet : float
        Shrink ratio and wet precompression; within the table (S 1.2-1.5, delta_wet 0.15-0.35).
    log_bi : (B,) array_like
        Natural logarithms of DEM (criteria) Biot numbers.
    tau : (T,) array_like
        DEM Fourier numbers ``D_wet t / R_pack^2``.
    rho : float, optional
        Area-equivalent wet packing radius over the bead radius (default: that of 187 beads).

    Returns
    -------
    (B, T) ndarray
        Correction to add to the modelled outline, in wet bead radii (negative: the DEM's outline
        shrinks more).

    Raises
    ------
    ParameterError
        For ``S`` or ``delta_wet`` outside the table.

    References
    ----------
    Cho et al., Soft Matter 2019: ``eqn:discreteboundaryflow``, ``eqn:actualshrinkagestrain``.

    Examples
    --------
    >>> c = dem_outline_correction(1.3, 0.35, [0.0], [0.0, 0.1])
    >>> c.shape, float(c[0, 0])
    ((1, 2), 0.0)
    """
    Sg, Dg, Lg, Tg, C, per, _ = _correction_data()
    S, d = float(S), float(delta_wet)
    if not correction_covers(S, d):
        raise ParameterError(
            f"the DEM-surrogate correction is tabulated for S in [{Sg[0]}, {Sg[-1]}] and delta_wet in "
            f"[{Dg[0]}, {Dg[-1]}], got S = {S!r}, delta_wet = {d!r}: pass dem_correction=False (continuum "
            "outline only) or extend benchmarks/biot_dem_surrogate.py.")

    def bracket(g, x):
        i = int(np.clip(np.searchsorted(g, x, side="right") - 1, 0, len(g) - 2))
        return i, float(np.clip((x - g[i]) / (g[i + 1] - g[i]), 0.0, 1.0))

    if len(per) > 1:
        x = (math.sqrt(187 * math.sqrt(3.0) / 2.0 / math.pi) if rho is None else float(rho) / (2.0 - d))
        m, w = bracket(per, x)
        C = (1 - w) * C[m] + w * C[m + 1]                                   # linear in rho
    else:
        C = C[0]
    i, a = bracket(Sg, S)
    j, b = bracket(Dg, d)
    c2 = ((1 - a) * (1 - b) * C[i, j] + a * (1 - b) * C[i + 1, j]          # bilinear in (S, delta_wet)
          + (1 - a) * b * C[i, j + 1] + a * b * C[i + 1, j + 1])            # (nBi, nTau)
    lb = np.clip(np.atleast_1d(np.asarray(log_bi, dtype=float)), Lg[0], Lg[-1])
    tau = np.clip(np.atleast_1d(np.asarray(tau, dtype=float)), Tg[0], Tg[-1])
    by_tau = np.array([np.interp(tau, Tg, row) for row in c2])              # (nBi, T)
    return np.array([np.interp(lb, Lg, by_tau[:, k]) for k in range(len(tau))]).T


def tip_outline(positions, radii, *, n_rays=720):
    """The tip outline of a set of disks: the circle through the convex hull of their outer envelope.

    What :func:`labkit.measure.packing.segment_packing` measures as ``hull_radius_px``, exactly:
    along ``n_rays`` rays from the centroid of the centres, the farthest point of any disk (exact
    ray-circle intersections), then :func:`labkit.measure.packing.hull_circle` of those points.

    Parameters
    ----------
    positions : (M, 2) ndarray
        Disk centres, any length unit.
    radii : (M,) ndarray
        Disk radii, same unit.
    n_rays : int
        Number of rays.

    Returns
    -------
    float
        Radius of the tip outline, in the unit of the input.

    Examples
    --------
    Two touching unit disks: the hull is a stadium 4 long and 2 wide, its circle between 1 and 2:

    >>> import numpy as np
    >>> r = tip_outline(np.array([[-1.0, 0.0], [1.0, 0.0]]), np.ones(2))
    >>> bool(1.0 < r < 2.0)
    True
    """
    from labkit.measure.packing import hull_circle
    from labkit.synth.disk import envelope_points

    pos = np.asarray(positions, dtype=float)
    c = pos.mean(axis=0)
    x, y, hit = envelope_points(pos, np.asarray(radii, dtype=float), c, int(n_rays))
    return hull_circle(x[hit], y[hit], c, n_rays=n_rays)[2]


@lru_cache(maxsize=16)
def _disk_geometry(delta_wet: float, M: int):
    from labkit.models.dem.exposure import exposure
    from labkit.models.dem.packing import hexagonal_disk_count

    p = hexagonal_disk_count(int(M), delta_wet=delta_wet)
    l = 2.0 - delta_wet
    rho = math.sqrt(p.M * math.sqrt(3.0) / 2.0 * l**2 / math.pi)          # area-equivalent radius
    O0 = tip_outline(p.positions, p.radii)
    om = exposure(p.positions, p.radii, reach=8.0)
    edge_exposure = float(np.sum(om)) * l / (2.0 * math.pi * rho)       # as DEMResult.inputs["edge_exposure"]
    return float(O0 - rho), edge_exposure


def wet_geometry(outline_um: float, bead_radius_um: float, delta_wet: float) -> dict:
    """Area-equivalent radius, bead count and edge exposure of a hexagonal disk with this outline.

    Parameters
    ----------
    outline_um : float
        Radius of the wet packing's tip outline (:func:`tip_outline`; ``segment_packing``'s
        ``hull_radius_px``), um.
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
    The paper's 187-bead disk of 67 um beads at delta_wet = 0.22 has a tip outline of 893 um:

    >>> g = wet_geometry(893.3, 67.0, 0.22)
    >>> round(g["rho"], 2), g["M"]
    (12.78, 187)
    """
    if not (np.isfinite(outline_um) and np.isfinite(bead_radius_um) and outline_um > 4 * bead_radius_um > 0):
        raise ParameterError(
            f"the wet outline ({outline_um!r} um) must exceed 4 bead radii ({bead_radius_um!r} um): pass "
            "bead_radius_um, the wet bead radius in um (e.g. from `labkit beads`).")
    l = 2.0 - delta_wet
    M = 187
    for _ in range(3):   # the tip outline's offset depends on the disk's shape, so on M (0.2-0.6 R_wet)
        off, om = _disk_geometry(round(float(delta_wet), 3), int(min(max(M, 7), 721)))
        rho = outline_um / bead_radius_um - off
        M_new = round(math.pi * rho**2 / (math.sqrt(3.0) / 2.0 * l**2))
        if M_new == M:
            break
        M = M_new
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
    dem_correction : bool
        Add the DEM-surrogate correction (:func:`dem_outline_correction`) to the outline: the model then
        follows labkit's DEM (M = 187, F_fr = 0.003) rather than its continuum limit.
    """

    def __init__(self, S, delta_wet, rho, edge_exposure, tau_max, dem_correction=False):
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
        self.dem_correction = bool(dem_correction)
        if self.dem_correction:   # O = X0 (1 + st) + R_wet (bead + corr): the correction rides on the bead term
            self.bead = self.bead + globals()["dem_outline_correction"](S, delta_wet, self.log_bi, self.tau)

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
def _table(S, delta_wet, rho, edge_exposure, tau_max, dem_correction):
    return OutlineTable(S, delta_wet, rho, edge_exposure, tau_max, dem_correction)


def outline_table(S: float, delta_wet: float, rho: float, edge_exposure: float, tau_max: float,
                  dem_correction: bool = False) -> OutlineTable:
    """A cached :class:`OutlineTable` (rho rounded to 0.05, tau_max up to the next power of 2).

    Parameters
    ----------
    S, delta_wet : float
        Shrink ratio and wet precompression of the beads (rounded to 1e-4 for the cache).
    rho : float
        Wet packing radius over the bead radius (rounded to 0.05).
    edge_exposure : float
        The edge beads' exposure of :func:`wet_geometry` (rounded to 1e-3).
    tau_max : float
        Largest DEM Fourier number needed (the table reaches the next power of 2, at least 1e-3).
    dem_correction : bool
        Add the DEM-surrogate correction (:func:`dem_outline_correction`).

    Returns
    -------
    OutlineTable
        Shared between calls with the same rounded arguments: do not modify it.

    Examples
    --------
    >>> t = outline_table(1.4, 0.22, 12.78, 0.327, 0.3)
    >>> bool(t.tau[-1] >= 0.3)
    True
    """
    rho_k = round(float(rho) * 20) / 20
    tm = 2.0 ** math.ceil(math.log2(max(float(tau_max), 1e-3)))
    return _table(round(float(S), 4), round(float(delta_wet), 4), rho_k, round(float(edge_exposure), 3), tm,
                  bool(dem_correction))
