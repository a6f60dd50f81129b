r"""Numerical continuum model with size-dependent properties (method of lines).

Solves the transport equation of ``sec:diffusion``,

    d V_hat / d tau = V_cell * div(D_hat grad V_hat)        (eqn:fullcontinuumappendix)

on the unit disk (Lagrangian radius over the wet packing radius) with the
convective periphery condition ``-D_hat d psi / dr = Bi psi`` at ``r = 1``
(``eqn:bc`` written for a variable diffusivity), and computes the displacement
and hoop stress of the free disk in plane-stress linear elasticity (``nu = 1/3``)
for either shrinkage strain:

* ``strain="linear"``: ``eps_s = eps_dry (1 - psi)`` (``eqn:shrinkagestrain``),
* ``strain="nonlinear"``: ``eqn:actualshrinkagestrain``.

and either diffusivity:

* ``diffusivity="constant"``: ``D_hat = 1``,
* ``diffusivity="scaling"``: ``D_hat = V_hat^(-7/4)`` (``sec:scaling``);
* ``diffusivity="dem"``: the continuum limit of the DEM's discrete Darcy law on a
  hexagonal monolayer, relative to its wet value,
  ``D_hat = V_hat^(5/6) (2 - delta_wet) / (2 V_hat^(1/3) - delta_wet V_hat^(9/4))``
  (bridge area ``a^2 = delta_ij R_bar`` shrinking as the beads stiffen; docs/physics.md 10);

and either evaporation coefficient: ``evaporation="constant"`` (``eqn:bc``) or
``evaporation="dem"``, the DEM's evaporative area ``(R - delta/2)^2`` relative to
its wet value multiplying ``Bi`` at the edge (``eqn:discreteboundaryflow``).

The cell volume ``cal V`` is either that of the wet state (``cell_volume="constant"``,
the paper's simplified model) or follows the local shrinkage
(``cell_volume="shrinking"``): in the Lagrangian frame of the wet packing, with
the local stretch ``lam = 1 + eps_s`` taken isotropic, the equation becomes
``d psi / d tau = div(lam D_hat grad psi)`` with the boundary flux
``lam^2 Bi psi`` per unit wet area (derivation in docs/physics.md section 9).
Both forms conserve water exactly: what the cells lose leaves through ``r = 1``.

Discretisation: ``n_cells`` finite volumes of equal width in r (fluxes through
cell faces, arithmetic-mean face diffusivity, the Robin condition eliminated at
the boundary face), integrated in time by SciPy's implicit ``Radau`` or ``BDF``
with a banded Jacobian pattern. Spatial error is second order in the cell width
(measured in ``tests/models/test_fullcontinuum.py``).

Fig. 3a of the paper: the blue dashed curve is the series
(:func:`labkit.models.continuum.packing_radius`), the gold curve
``diffusivity="scaling", strain="linear", cell_volume="shrinking"``, the purple
curve the same with ``strain="nonlinear"`` (:func:`fig3a_curves`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import integrate, sparse

from labkit._validate import checked
from labkit.errors import ParameterError
from labkit.params import (
    check_delta_wet,
    check_S,
    d_hat,
    eps_dry,
    shrinkage_strain,
    v_hat_dry,
)

__all__ = ["FullContinuumSolution", "EdgeRingSolution", "solve", "solve_edge_ring", "fig3a_curves"]

def _dem_diffusivity(V, delta_wet):
    """Continuum limit of the DEM's Darcy law, D(V) over D_wet (``eqn:discretetransportvol``, docs/physics.md 10)."""
    return V ** (5 / 6) * (2 - delta_wet) / (2 * np.cbrt(V) - delta_wet * V**2.25)  # eqn:discretetransportvol


def _dem_evaporative_area(V, delta_wet):
    """The DEM's evaporative area ``(R - delta/2)^2`` over its wet value (``eqn:discreteboundaryflow``)."""
    return ((np.cbrt(V) - delta_wet * V**2.25 / 2) / (1 - delta_wet / 2)) ** 2  # eqn:discreteboundaryflow


_CHOICES = {
    "diffusivity": ("constant", "scaling", "dem"),
    "evaporation": ("constant", "dem"),
    "strain": ("linear", "nonlinear"),
    "cell_volume": ("constant", "shrinking"),
    "method": ("Radau", "BDF"),
}


@dataclass(frozen=True)
class FullContinuumSolution:
    """Result of :func:`solve`.

    Attributes
    ----------
    tau : (T,) ndarray
        Fourier numbers of the saved states.
    r : (N,) ndarray
        Cell-centre Lagrangian radii.
    r_faces : (N + 1,) ndarray
        Cell-face radii, 0 ... 1.
    psi : (T, N) ndarray
        Fractional water content per cell.
    V_hat : (T, N) ndarray
        Bead volume over its wet volume per cell.
    eps_s : (T, N) ndarray
        Shrinkage strain per cell.
    psi_edge : (T,) ndarray
        Water content at ``r = 1`` (from the boundary condition).
    displacement : (T, N + 1) ndarray
        Radial displacement over the wet packing radius at the faces.
    packing_radius : (T,) ndarray
        ``1 + u_r(1, tau)``.
    edge_hoop_stress : (T,) ndarray
        ``sigma_tt(1, tau) / E``.
    edge_flux : (T,) ndarray
        Evaporative flux through ``r = 1`` per unit wet area (``d psi_mean / d tau = -2 edge_flux``).
    options : dict
        The model options and inputs.
    """

    tau: np.ndarray
    r: np.ndarray
    r_faces: np.ndarray
    psi: np.ndarray
    V_hat: np.ndarray
    eps_s: np.ndarray
    psi_edge: np.ndarray
    displacement: np.ndarray
    packing_radius: np.ndarray
    edge_hoop_stress: np.ndarray
    edge_flux: np.ndarray
    options: dict


def _choice(name, value):
    if value not in _CHOICES[name]:
        raise ParameterError(f"{name} must be one of {_CHOICES[name]}, got {value!r}.")
    return value


def solve(
    tau,
    *,
    Bi: float,
    S: float,
    delta_wet: float,
    diffusivity: str = "scaling",
    evaporation: str = "constant",
    strain: str = "nonlinear",
    cell_volume: str = "shrinking",
    n_cells: int = 200,
    rtol: float = 1e-8,
    atol: float = 1e-11,
    method: str = "Radau",
) -> FullContinuumSolution:
    """Integrate the full continuum model and return the states at ``tau``.

    Parameters
    ----------
    tau : (T,) array_like
        Increasing Fourier numbers ``D_wet t / R_pack^2`` at which to save (>= 0).
    Bi : float
        Continuum Biot number ``h R_pack / D_wet`` (``eqn:bc``), finite, >= 0.
    S, delta_wet : float
        Shrink ratio (> 1) and wet precompression (in (0, 2)).
    diffusivity, strain, cell_volume : str
        Model options, see the module docstring.
    n_cells : int
        Number of finite volumes in r (>= 4).
    rtol, atol : float
        Tolerances of the time integrator (on psi).
    method : {"Radau", "BDF"}
        SciPy implicit integrator.
    """
    tau = checked("tau", tau, lo=0.0, fix="tau is a non-negative Fourier number.")
    tau = np.atleast_1d(tau)
    if tau.ndim != 1 or np.any(np.diff(tau) <= 0):
        raise ParameterError("tau must be a 1-D array of increasing Fourier numbers.")
    Bi = float(checked("Bi", Bi, lo=0.0, hi=np.inf, hi_open=True,
                       fix="The numerical model needs a finite Biot number."))
    S = float(check_S(S))
    delta_wet = float(check_delta_wet(delta_wet))
    for k, v in (("diffusivity", diffusivity), ("evaporation", evaporation), ("strain", strain),
                 ("cell_volume", cell_volume), ("method", method)):
        _choice(k, v)
    n = int(n_cells)
    if n < 4:
        raise ParameterError(f"n_cells must be at least 4, got {n_cells!r}.")

    rf = np.linspace(0.0, 1.0, n + 1)
    rc = 0.5 * (rf[:-1] + rf[1:])
    h = 1.0 / n
    area = 0.5 * (rf[1:] ** 2 - rf[:-1] ** 2)     # cell area / (2 pi)
    vd = float(v_hat_dry(S))
    e_dry = float(eps_dry(S, delta_wet))

    def V_of(psi):
        return vd + psi * (1.0 - vd)

    def D_of(psi):
        if diffusivity == "constant":
            return np.ones_like(psi)
        V = np.maximum(V_of(psi), 1e-12 * vd)
        if diffusivity == "dem":
            return _dem_diffusivity(V, delta_wet)
        return d_hat(V)  # sec:scaling, D ~ V^(-7/4)

    def bi_of(psi):
        # Biot number at the edge, with the DEM's evaporative area if asked (eqn:discreteboundaryflow)
        if evaporation == "constant":
            return Bi
        V = V_of(psi)
        return Bi * _dem_evaporative_area(V, delta_wet)

    def strain_of(psi):
        if strain == "linear":
            return e_dry * (1.0 - psi)  # eqn:shrinkagestrain
        return shrinkage_strain(np.maximum(V_of(psi), 1e-12 * vd), delta_wet)  # eqn:actualshrinkagestrain

    def stretch(psi):
        # local stretch of the Lagrangian frame (1 for the wet-state cell volume)
        if cell_volume == "constant":
            return np.ones_like(psi)
        return 1.0 + strain_of(psi)

    def edge_flux(psi, D, lam):
        # Robin condition -lam D dpsi/dr = lam^2 Bi psi_f on the boundary face, with
        # psi_f = psi_N - (h/2)(-dpsi/dr): psi_f = psi_N / (1 + lam Bi h / (2 D_N))
        b = bi_of(psi[-1])
        return lam[-1] ** 2 * b * psi[-1] / (1.0 + lam[-1] * b * h / (2.0 * D[-1]))  # eqn:bc

    def edge_value(psi, D, lam):
        # second-order boundary value: the quadratic through the last two cell values with
        # slope -q psi_f at r = 1, q = lam Bi / D: psi_f = (9 psi_N - psi_{N-1}) / (8 + 3 q h)
        q = lam[..., -1] * bi_of(psi[..., -1]) / D[..., -1]
        return (9.0 * psi[..., -1] - psi[..., -2]) / (8.0 + 3.0 * q * h)

    def rhs(_t, psi):
        D = D_of(psi)
        lam = stretch(psi)
        k = lam * D
        flux = np.empty(n + 1)
        flux[0] = 0.0
        flux[1:-1] = -0.5 * (k[:-1] + k[1:]) * (psi[1:] - psi[:-1]) / h   # Darcy flux
        flux[-1] = edge_flux(psi, D, lam)                                   # eqn:bc
        return -(rf[1:] * flux[1:] - rf[:-1] * flux[:-1]) / area            # eqn:fullcontinuumappendix

    pattern = sparse.diags([1.0, 1.0, 1.0], [-1, 0, 1], shape=(n, n))
    sol = integrate.solve_ivp(
        rhs, (0.0, float(tau[-1]) if tau[-1] > 0 else 1e-12), np.ones(n),
        method=method, t_eval=tau, rtol=rtol, atol=atol, jac_sparsity=pattern,
    )
    if not sol.success:  # pragma: no cover - integrator failure is reported, not hidden
        raise RuntimeError(f"time integration failed: {sol.message}")
    psi = sol.y.T.copy()
    V = V_of(psi)
    eps = strain_of(psi)
    psi_edge = np.where(tau == 0, 1.0, edge_value(psi, D_of(psi), stretch(psi)))  # tau = 0: the wet state
    eps_edge = strain_of(psi_edge)
    # plane-stress free disk, nu = 1/3 (READINGS 5):
    #   u(r) = (4/3) I(r) / r + (2/3) r I(1),  I(r) = int_0^r eps_s r' dr'
    #   sigma_tt(1) / E = 2 I(1) - eps_s(1)
    I = np.concatenate([np.zeros((psi.shape[0], 1)), np.cumsum(eps * area, axis=1)], axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = (4.0 / 3.0) * np.where(rf > 0, I / np.where(rf > 0, rf, 1.0), 0.0) + (2.0 / 3.0) * rf * I[:, -1:]
    R = 1.0 + u[:, -1]
    sig_edge = 2.0 * I[:, -1] - eps_edge
    return FullContinuumSolution(
        tau=tau, r=rc, r_faces=rf, psi=psi, V_hat=V, eps_s=eps, psi_edge=psi_edge,
        displacement=u, packing_radius=R, edge_hoop_stress=sig_edge,
        edge_flux=np.array([edge_flux(p, D_of(p), stretch(p)) for p in psi]),
        options=dict(Bi=Bi, S=S, delta_wet=delta_wet, diffusivity=diffusivity, evaporation=evaporation, strain=strain,
                     cell_volume=cell_volume, n_cells=n, rtol=rtol, atol=atol, method=method),
    )


def fig3a_curves(tau, *, Bi: float, S: float = 1.3, delta_wet: float = 0.35, n_cells: int = 200) -> dict:
    """Packing radius over its wet value for the three continuum curves of Fig. 3a.

    Returns a dict of ``tau`` and ``series`` (blue dashed: constant D, linear
    strain, the Bessel series), ``gold`` (D_hat = V_hat^(-7/4), time-dependent cell
    volume, linear strain) and ``purple`` (gold with the nonlinear strain).
    """
    from labkit.models import continuum

    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    gold = solve(tau, Bi=Bi, S=S, delta_wet=delta_wet, diffusivity="scaling", strain="linear",
                 cell_volume="shrinking", n_cells=n_cells)
    purple = solve(tau, Bi=Bi, S=S, delta_wet=delta_wet, diffusivity="scaling", strain="nonlinear",
                   cell_volume="shrinking", n_cells=n_cells)
    return {
        "tau": tau,
        "series": np.asarray(continuum.packing_radius(tau, Bi, S, delta_wet)),
        "gold": gold.packing_radius,
        "purple": purple.packing_radius,
    }


@dataclass(frozen=True)
class EdgeRingSolution:
    """Result of :func:`solve_edge_ring`: one column per Biot number.

    Attributes
    ----------
    tau : (T,) ndarray
        Fourier numbers of the continuum (``D_wet t / R_pack^2`` with the DEM's
        effective diffusivity, ``c_D`` times the DEM's tau).
    Bi : (B,) ndarray
        Continuum Biot numbers (``eqn:bc``).
    packing_radius : (T, B) ndarray
        ``1 + u_r(1)``, over the wet packing radius (the strain integral, as :func:`solve`).
    edge_stretch : (T, B) ndarray
        ``u_r(r_e) / r_e`` at the centre ``r_e`` of the edge ring: the relative
        displacement of the edge beads' centres.
    edge_volume : (T, B) ndarray
        ``V_hat`` of the edge ring (the edge beads); their radius is its cube root.
    psi_mean : (T, B) ndarray
        Area-averaged water content.
    psi : (T, B, N) ndarray
        Water content per cell.
    r_faces : (N + 1,) ndarray
        Cell faces; the last cell ``[1 - ring_width, 1]`` is the edge ring.
    """

    tau: np.ndarray
    Bi: np.ndarray
    packing_radius: np.ndarray
    edge_stretch: np.ndarray
    edge_volume: np.ndarray
    psi_mean: np.ndarray
    psi: np.ndarray
    r_faces: np.ndarray


def solve_edge_ring(
    tau,
    *,
    Bi,
    S: float,
    delta_wet: float,
    ring_width: float,
    n_inner: int = 24,
    rtol: float = 1e-6,
    atol: float = 1e-9,
) -> EdgeRingSolution:
    """The DEM's continuum limit with its edge beads as one ring, for many Biot numbers at once.

    The transport of :func:`solve` with ``diffusivity="dem"``,
    ``evaporation="dem"``, ``strain="nonlinear"``, ``cell_volume="constant"``
    (the DEM's continuum limit, docs/physics.md 10), except at the edge: the
    outermost cell is the ring of edge beads (``ring_width`` = the radial row
    spacing over the packing radius, ``(sqrt(3)/2) l / rho`` on a hexagonal
    lattice), and it evaporates from its own water content, as a DEM edge bead
    does (``eqn:discreteboundaryflow``: flux ``Bi (R - delta/2)^2-factor psi_e``),
    instead of from the Robin face value of a fine grid. Its volume is then the
    edge beads' volume, whose radius a camera sees at the outline
    (docs/physics.md 19). The inner ``n_inner`` cells are equal.

    Parameters
    ----------
    tau : (T,) array_like
        Increasing continuum Fourier numbers (>= 0) at which to save.
    Bi : (B,) array_like
        Continuum Biot numbers (``eqn:bc``), finite, >= 0; solved together.
    S, delta_wet : float
        Shrink ratio (> 1) and wet precompression (in (0, 2)).
    ring_width : float
        Width of the edge ring over the wet packing radius, in (0, 0.5).
    n_inner : int
        Number of inner cells (>= 4).
    rtol, atol : float
        Tolerances of SciPy's ``Radau`` on psi.

    Returns
    -------
    EdgeRingSolution

    Raises
    ------
    ParameterError
        For a Biot number that is negative or infinite, a ring width outside
        (0, 0.5), fewer than 4 inner cells, or non-increasing ``tau``.

    References
    ----------
    Cho et al., Soft Matter 2019: ``eqn:fullcontinuumappendix``, ``eqn:bc``,
    ``eqn:discreteboundaryflow``, ``eqn:actualshrinkagestrain``.

    Examples
    --------
    At the wet state the packing has its wet radius; it ends at ``1 + eps_dry``:

    >>> import numpy as np
    >>> from labkit.params import eps_dry
    >>> sol = solve_edge_ring([0.0, 50.0], Bi=[1.0, 10.0], S=1.4, delta_wet=0.22, ring_width=0.12)
    >>> np.round(sol.packing_radius[0], 6).tolist()
    [1.0, 1.0]
    >>> bool(np.allclose(sol.packing_radius[-1], 1 + eps_dry(1.4, 0.22), atol=1e-4))
    True
    """
    tau = checked("tau", tau, lo=0.0, fix="tau is a non-negative Fourier number.")
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    if tau.ndim != 1 or np.any(np.diff(tau) <= 0):
        raise ParameterError("tau must be a 1-D array of increasing Fourier numbers.")
    Bi = np.atleast_1d(np.asarray(checked("Bi", Bi, lo=0.0, hi=np.inf, hi_open=True,
                                          fix="The numerical model needs finite Biot numbers."), dtype=float))
    S = float(check_S(S))
    d = float(check_delta_wet(delta_wet))
    h_e = float(checked("ring_width", ring_width, lo=0.0, hi=0.5, lo_open=True, hi_open=True,
                        fix="It is the radial row spacing over the packing radius, (sqrt(3)/2) l / rho."))
    n_in = int(n_inner)
    if n_in < 4:
        raise ParameterError(f"n_inner must be at least 4, got {n_inner!r}.")
    rf = np.concatenate([np.linspace(0.0, 1.0 - h_e, n_in + 1), [1.0]])
    rc = 0.5 * (rf[:-1] + rf[1:])
    n = len(rc)
    dc = np.diff(rc)
    area = 0.5 * (rf[1:] ** 2 - rf[:-1] ** 2)          # cell area / (2 pi)
    vd = float(v_hat_dry(S))
    nb = len(Bi)
    bcol = Bi[:, None]

    def V_of(psi):
        return vd + psi * (1.0 - vd)

    def D_of(psi):  # continuum limit of eqn:discretetransportvol (docs/physics.md 10)
        return _dem_diffusivity(np.maximum(V_of(psi), 1e-12 * vd), d)

    def rhs(_t, y):
        psi = y.reshape(nb, n)
        D = D_of(psi)
        flux = np.zeros((nb, n + 1))
        flux[:, 1:-1] = -0.5 * (D[:, :-1] + D[:, 1:]) * (psi[:, 1:] - psi[:, :-1]) / dc   # Darcy flux
        Ve = V_of(psi[:, -1:])
        area_e = _dem_evaporative_area(Ve, d)                               # eqn:discreteboundaryflow
        flux[:, -1:] = bcol * area_e * psi[:, -1:]                          # eqn:bc from the edge beads' own psi
        return (-(rf[1:] * flux[:, 1:] - rf[:-1] * flux[:, :-1]) / area).ravel()  # eqn:fullcontinuumappendix

    block = sparse.diags([1.0, 1.0, 1.0], [-1, 0, 1], shape=(n, n))
    pattern = sparse.block_diag([block] * nb, format="csr")
    t_end = float(tau[-1]) if tau[-1] > 0 else 1e-12
    sol = integrate.solve_ivp(rhs, (0.0, t_end), np.ones(nb * n), method="Radau", t_eval=tau, rtol=rtol,
                              atol=atol, jac_sparsity=pattern)
    if not sol.success:  # pragma: no cover - integrator failure is reported, not hidden
        raise RuntimeError(f"time integration failed: {sol.message}")
    psi = sol.y.T.reshape(len(tau), nb, n)
    V = V_of(psi)
    eps = shrinkage_strain(np.maximum(V, 1e-12 * vd), d)              # eqn:actualshrinkagestrain
    I1 = np.sum(eps * area, axis=-1)
    # plane-stress free disk, nu = 1/3 (READINGS 5): u(r) = (4/3) I(r)/r + (2/3) r I(1)
    I_e = np.sum(eps[..., :-1] * area[:-1], axis=-1) + eps[..., -1] * 0.5 * (rc[-1] ** 2 - rf[-2] ** 2)
    stretch = (4.0 / 3.0) * I_e / rc[-1] ** 2 + (2.0 / 3.0) * I1
    return EdgeRingSolution(tau=tau, Bi=Bi, packing_radius=1.0 + 2.0 * I1, edge_stretch=stretch,
                            edge_volume=V[..., -1], psi_mean=np.sum(psi * area, axis=-1) / 0.5, psi=psi,
                            r_faces=rf)
