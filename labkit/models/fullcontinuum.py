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

__all__ = ["FullContinuumSolution", "solve", "fig3a_curves"]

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
        if diffusivity == "dem":  # continuum limit of eqn:discretetransportvol (docs/physics.md 10)
            return V ** (5 / 6) * (2 - delta_wet) / (2 * np.cbrt(V) - delta_wet * V**2.25)
        return d_hat(V)  # sec:scaling, D ~ V^(-7/4)

    def bi_of(psi):
        # Biot number at the edge, with the DEM's evaporative area if asked (eqn:discreteboundaryflow)
        if evaporation == "constant":
            return Bi
        V = V_of(psi)
        return Bi * ((np.cbrt(V) - delta_wet * V**2.25 / 2) / (1 - delta_wet / 2)) ** 2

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
