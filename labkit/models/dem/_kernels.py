"""numba kernels of the DEM (private: forces, FIRE relaxation, exposure, transport).

Each kernel has a pure-NumPy twin (:mod:`.forces`, :mod:`.exposure`,
:mod:`.transport`) and a test that the two agree. Units as in :mod:`.forces`.
Arrays: ``pos (M, 2)``, ``R, K, V (M,)``, ``pairs (P, 2)`` candidate contact
pairs (a Verlet list), ``bonds (B, 2)``, ``intact (B,)`` as uint8,
``dij (B,)`` bond precompressions.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from labkit.params.state import NU  # Poisson's ratio, defined once (numba freezes it at compile time)

# relaxation status codes
CONVERGED, MAX_ITER, OVERSTRETCHED, REBUILD = 0, 1, 2, 3


@nb.njit(cache=True, inline="always")
def _separation(pos, i, j):
    """Vector from bead i to bead j and its length."""
    dx = pos[j, 0] - pos[i, 0]
    dy = pos[j, 1] - pos[i, 1]
    return dx, dy, math.sqrt(dx * dx + dy * dy)


@nb.njit(cache=True)
def net_forces(pos, R, K, pairs, bonds, intact, dij, F):
    """Fill ``F`` with the net force per bead; return the Hertz strain energy."""
    return _forces_and_gap(pos, R, K, pairs, bonds, intact, dij, F)[0]


@nb.njit(cache=True)
def _forces_and_gap(pos, R, K, pairs, bonds, intact, dij, F):
    """:func:`net_forces` and, in the same pass, the largest gap of an intact bond (:func:`bond_gaps`)."""
    gmax = -np.inf
    F[:] = 0.0
    energy = 0.0
    for p in range(pairs.shape[0]):
        i, j = pairs[p, 0], pairs[p, 1]
        dx, dy, dist = _separation(pos, i, j)
        ov = R[i] + R[j] - dist
        if ov > 0.0 and dist > 0.0:
            r_bar = R[i] * R[j] / (R[i] + R[j])
            e_bar = 1.0 / ((1.0 - NU * NU) * (1.0 / K[i] + 1.0 / K[j]))   # eqn:eij
            f = 4.0 / 3.0 * e_bar * math.sqrt(r_bar) * ov**1.5          # eqn:contactforce
            energy += 8.0 / 15.0 * e_bar * math.sqrt(r_bar) * ov**2.5   # integral of f
            fx = f * dx / dist
            fy = f * dy / dist
            F[j, 0] += fx
            F[j, 1] += fy
            F[i, 0] -= fx
            F[i, 1] -= fy
    for b in range(bonds.shape[0]):
        if intact[b] == 0:
            continue
        i, j = bonds[b, 0], bonds[b, 1]
        dx, dy, dist = _separation(pos, i, j)
        g = dist - R[i] - R[j]
        if g > gmax:
            gmax = g
        r_bar = R[i] * R[j] / (R[i] + R[j])
        f = math.sqrt(dij[b] * r_bar)                                   # eqn:cap, eqn:capbridgeradius
        fx = f * dx / dist
        fy = f * dy / dist
        F[j, 0] -= fx
        F[j, 1] -= fy
        F[i, 0] += fx
        F[i, 1] += fy
    return energy, gmax


@nb.njit(cache=True)
def bond_gaps(pos, R, bonds, intact, out):
    """``out[b] = |x_i - x_j| - (R_i + R_j)`` for intact bonds (-inf for broken); return the max."""
    gmax = -np.inf
    for b in range(bonds.shape[0]):
        if intact[b] == 0:
            out[b] = -np.inf
            continue
        i, j = bonds[b, 0], bonds[b, 1]
        g = _separation(pos, i, j)[2] - R[i] - R[j]
        out[b] = g
        if g > gmax:
            gmax = g
    return gmax


@nb.njit(cache=True)
def _effective(F, F_fr, Fe):
    """Friction: a bead whose net force is at most F_fr is pinned; a moving bead feels F - F_fr F/|F|."""
    fmax = 0.0
    for i in range(F.shape[0]):
        f = math.sqrt(F[i, 0] ** 2 + F[i, 1] ** 2)
        if f <= F_fr:
            Fe[i, 0] = 0.0
            Fe[i, 1] = 0.0
        else:
            s = 1.0 - F_fr / f
            Fe[i, 0] = F[i, 0] * s
            Fe[i, 1] = F[i, 1] * s
            if f - F_fr > fmax:
                fmax = f - F_fr
    return fmax


@nb.njit(cache=True)
def fire_relax(pos, R, K, pairs, bonds, intact, dij, F_fr, ftol, gap_tol, max_iter,
               dt_max, ref_pos, skin, F_ext, dt0_frac=0.1):
    """Relax positions in place with FIRE (Bitzek et al., PRL 97, 170201, 2006).

    Stops when the largest effective force (net force less friction) is below
    ``ftol`` (READINGS 3), when an intact bond separates past contact by more
    than ``gap_tol`` (an event to resolve by a shorter time step), when a bead
    has moved more than ``skin / 2`` from ``ref_pos`` (the Verlet list must be
    rebuilt), or after ``max_iter`` iterations. ``F_ext`` (M, 2) is an external
    force added to every bead's net force (zero in a drying run). The first time
    step is ``dt0_frac * dt_max`` (0.1 in Bitzek et al.; 1 when the start is close
    to equilibrium). Returns ``(status, iterations, max effective force, strain energy)``.
    """
    M = pos.shape[0]
    F = np.zeros((M, 2))
    Fe = np.zeros((M, 2))
    v = np.zeros((M, 2))
    dt = dt0_frac * dt_max
    alpha = 0.1
    n_pos = 0
    energy = 0.0
    fmax = 0.0
    half_skin2 = (0.5 * skin) ** 2
    for it in range(max_iter):
        energy, gmax = _forces_and_gap(pos, R, K, pairs, bonds, intact, dij, F)
        F += F_ext
        fmax = _effective(F, F_fr, Fe)
        if fmax < ftol:
            return CONVERGED, it, fmax, energy
        if gmax > gap_tol:
            return OVERSTRETCHED, it, fmax, energy
        power = 0.0
        vn = 0.0
        fn = 0.0
        for i in range(M):
            power += Fe[i, 0] * v[i, 0] + Fe[i, 1] * v[i, 1]
            vn += v[i, 0] ** 2 + v[i, 1] ** 2
            fn += Fe[i, 0] ** 2 + Fe[i, 1] ** 2
        vn = math.sqrt(vn)
        fn = math.sqrt(fn)
        if power > 0.0:
            n_pos += 1
            if fn > 0.0:
                for i in range(M):
                    v[i, 0] = (1.0 - alpha) * v[i, 0] + alpha * vn * Fe[i, 0] / fn
                    v[i, 1] = (1.0 - alpha) * v[i, 1] + alpha * vn * Fe[i, 1] / fn
            if n_pos > 5:
                dt = min(dt * 1.1, dt_max)
                alpha *= 0.99
        else:
            n_pos = 0
            dt *= 0.5
            alpha = 0.1
            v[:] = 0.0
        moved = False
        for i in range(M):
            if Fe[i, 0] == 0.0 and Fe[i, 1] == 0.0:
                v[i, 0] = 0.0       # pinned by friction
                v[i, 1] = 0.0
                continue
            v[i, 0] += dt * Fe[i, 0]
            v[i, 1] += dt * Fe[i, 1]
            pos[i, 0] += dt * v[i, 0]
            pos[i, 1] += dt * v[i, 1]
            ddx = pos[i, 0] - ref_pos[i, 0]
            ddy = pos[i, 1] - ref_pos[i, 1]
            if ddx * ddx + ddy * ddy > half_skin2:
                moved = True
        if moved:
            return REBUILD, it + 1, fmax, energy
    return MAX_ITER, max_iter, fmax, energy


@nb.njit(cache=True)
def exposure(pos, R, nbr_ptr, nbr_idx, out):
    """Line-of-sight exposure ``(2 pi - alpha_i) / (2 pi)`` (READINGS 2) over a CSR neighbour list.

    Fast path: the contacts alone (neighbours closer than ``2.2 max R``) often hide
    every direction (interior beads); only otherwise are all listed beads used.
    """
    exposure_near(pos, R, nbr_ptr, nbr_idx, nbr_ptr, nbr_idx, out)  # the near list is the full list


@nb.njit(cache=True)
def exposure_near(pos, R, near_ptr, near_idx, nbr_ptr, nbr_idx, out):
    """:func:`exposure` with the fast path over a short list of near neighbours.

    ``near_ptr, near_idx`` must list, in the order of ``nbr_idx``, every listed neighbour closer
    than ``2.2 max R`` (a superset is fine); the result is then the same as :func:`exposure`'s.
    """
    M = pos.shape[0]
    near = 2.2 * R.max()
    for i in range(M):
        if _covered(pos, R, near_ptr, near_idx, i, near) >= 2.0 * math.pi:
            out[i] = 0.0
        else:
            out[i] = max(0.0, 1.0 - _covered(pos, R, nbr_ptr, nbr_idx, i, np.inf) / (2.0 * math.pi))


@nb.njit(cache=True)
def _covered(pos, R, nbr_ptr, nbr_idx, i, within):
    """Angle hidden from bead ``i`` by its listed neighbours closer than ``within``."""
    two_pi = 2.0 * math.pi
    a, b = nbr_ptr[i], nbr_ptr[i + 1]
    n = b - a
    if n == 0:
        return 0.0
    s = np.empty(2 * n)
    e = np.empty(2 * n)
    m = 0
    full = False
    for k in range(a, b):
        j = nbr_idx[k]
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        d = math.sqrt(dx * dx + dy * dy)
        if d > within:
            continue
        if d <= R[j]:
            full = True
            break
        half = math.asin(R[j] / d)
        st = (math.atan2(dy, dx) - half) % two_pi
        en = st + 2.0 * half
        if en > two_pi:
            s[m] = st
            e[m] = two_pi
            m += 1
            s[m] = 0.0
            e[m] = en - two_pi
            m += 1
        else:
            s[m] = st
            e[m] = en
            m += 1
    if full:
        return two_pi
    if m == 0:
        return 0.0
    order = np.argsort(s[:m])
    covered = 0.0
    cs = s[order[0]]
    ce = e[order[0]]
    for k in range(1, m):
        st = s[order[k]]
        en = e[order[k]]
        if st > ce:
            covered += ce - cs
            cs = st
            ce = en
        elif en > ce:
            ce = en
    covered += ce - cs
    return min(covered, two_pi)


@nb.njit(cache=True)
def coefficients_paper(v, R, bonds, intact, omega, S, delta_wet, Bi, rho, eps_dry, g, k):
    """Bond conductances ``g`` and evaporation coefficients ``k`` of the paper's laws.

    The transport is ``w_i dv_i/dtau = -sum_j g_ij (v_i - v_j) - k_i (v_i - v_dry)``
    (``eqn:volchange``) with, over ``V_wet`` and in tau (twin: :func:`.transport.volume_rates`):
    ``g_ij = (3/4) rho^2 a_ij^2 D_ij / (R_i + R_j - delta_ij)`` (``eqn:discretetransportvol``,
    ``eqn:demdiffcoeff``, ``eqn:capbridgeradius``) on intact bonds and
    ``k_i = 3 rho omega_i (R_i - delta_ii/2)^2 Bi (-eps_dry)`` (``eqn:discreteboundaryflow``).
    ``v`` is each bead's volume over its own wet volume, ``w`` its wet volume over ``V_wet``.
    """
    for b in range(bonds.shape[0]):
        if intact[b] == 0:
            g[b] = 0.0
            continue
        i, j = bonds[b, 0], bonds[b, 1]
        d_ij = 0.5 * delta_wet * (v[i] ** 2.25 + v[j] ** 2.25)          # eqn:dimensionaldelta
        a2 = d_ij * R[i] * R[j] / (R[i] + R[j])                         # eqn:capbridgeradius
        D_ij = min(v[i] ** -1.75, v[j] ** -1.75)                        # eqn:demdiffcoeff
        g[b] = 0.75 * rho * rho * a2 * D_ij / (R[i] + R[j] - d_ij)      # eqn:discretetransportvol
    for i in range(v.shape[0]):
        d_ii = delta_wet * v[i] ** 2.25
        k[i] = 3.0 * rho * omega[i] * (R[i] - 0.5 * d_ii) ** 2 * Bi * (-eps_dry)  # eqn:discreteboundaryflow


@nb.njit(cache=True)
def rates(v, w, bonds, g, k, v_dry, rate):
    """``rate_i = dv_i/dtau = -(sum_j g_ij (v_i - v_j) + k_i (v_i - v_dry)) / w_i``; returns the evaporation."""
    rate[:] = 0.0
    for b in range(bonds.shape[0]):
        i, j = bonds[b, 0], bonds[b, 1]
        q = g[b] * (v[i] - v[j])
        rate[i] -= q
        rate[j] += q
    total = 0.0
    for i in range(v.shape[0]):
        ev = -k[i] * (v[i] - v_dry)
        rate[i] += ev
        total += ev
        rate[i] /= w[i]
    return total


@nb.njit(cache=True)
def _hertz_energy(pos, R, K, i, j):
    ov = R[i] + R[j] - _separation(pos, i, j)[2]
    if ov <= 0.0:
        return 0.0
    r_bar = R[i] * R[j] / (R[i] + R[j])
    e_bar = 1.0 / ((1.0 - NU * NU) * (1.0 / K[i] + 1.0 / K[j]))
    return 8.0 / 15.0 * e_bar * math.sqrt(r_bar) * ov**2.5


@nb.njit(cache=True)
def strain_energy(pos, R, K, pairs, bonds, intact, dij):
    """Elastic energy stored away from the bonds' equilibria.

    Per intact bond, ``U(d) - U(delta_ij)`` with the pair potential
    ``U(d) = (8/15) E_bar R_bar^(1/2) d^(5/2) - F_cap d`` (Hertz energy and the work of
    the constant capillary force, ``d`` the overlap, negative past contact): 0 at
    equilibrium, positive otherwise. Plus the Hertz energy of unbonded contacts.
    """
    energy = 0.0
    for b in range(bonds.shape[0]):
        if intact[b] == 0:
            continue
        i, j = bonds[b, 0], bonds[b, 1]
        ov = R[i] + R[j] - _separation(pos, i, j)[2]
        r_bar = R[i] * R[j] / (R[i] + R[j])
        e_bar = 1.0 / ((1.0 - NU * NU) * (1.0 / K[i] + 1.0 / K[j]))
        c = 8.0 / 15.0 * e_bar * math.sqrt(r_bar)
        f_cap = math.sqrt(dij[b] * r_bar)
        u = (c * ov**2.5 if ov > 0.0 else 0.0) - f_cap * ov
        u0 = c * dij[b] ** 2.5 - f_cap * dij[b]
        energy += u - u0
    # unbonded contacts: Hertz energy of all contact pairs less that of the intact bonds
    for p in range(pairs.shape[0]):
        i, j = pairs[p, 0], pairs[p, 1]
        energy += _hertz_energy(pos, R, K, i, j)
    for b in range(bonds.shape[0]):
        if intact[b] == 1:
            energy -= _hertz_energy(pos, R, K, bonds[b, 0], bonds[b, 1])
    return energy
