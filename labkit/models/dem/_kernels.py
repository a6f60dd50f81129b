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


@nb.njit(cache=True, inline="always")
def _push_apart(F, i, j, fx, fy):
    """Add the pair force ``(fx, fy)`` on ``j`` and its reaction on ``i`` (positive: repulsive)."""
    F[j, 0] += fx
    F[j, 1] += fy
    F[i, 0] -= fx
    F[i, 1] -= fy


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
            _push_apart(F, i, j, f * dx / dist, f * dy / dist)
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
        _push_apart(F, i, j, -(f * dx / dist), -(f * dy / dist))       # attractive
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


@nb.njit(cache=True, inline="always")
def _fire_adapt(power, n_pos, dt, alpha, dt_max, v):
    """FIRE's time step and mixing after the velocity mix: grow after 5 downhill steps, else reset."""
    if power > 0.0:
        n_pos += 1
        if n_pos > 5:
            dt = min(dt * 1.1, dt_max)
            alpha *= 0.99
    else:
        n_pos = 0
        dt *= 0.5
        alpha = 0.1
        v[:] = 0.0
    return n_pos, dt, alpha


@nb.njit(cache=True, inline="always")
def _euler_move(pos, v, Fe, dt, ref_pos, half_skin2):
    """FIRE's semi-implicit Euler step on the effective force ``Fe`` (beads with zero ``Fe`` are
    pinned by friction); True when a bead has moved more than half the Verlet skin."""
    moved = False
    for i in range(pos.shape[0]):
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
    return moved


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
        if power > 0.0 and fn > 0.0:
            for i in range(M):
                v[i, 0] = (1.0 - alpha) * v[i, 0] + alpha * vn * Fe[i, 0] / fn
                v[i, 1] = (1.0 - alpha) * v[i, 1] + alpha * vn * Fe[i, 1] / fn
        n_pos, dt, alpha = _fire_adapt(power, n_pos, dt, alpha, dt_max, v)
        if _euler_move(pos, v, Fe, dt, ref_pos, half_skin2):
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


_FAR, _INSIDE, _ARC = 0, 1, 2     # what bead j is to bead i: beyond reach, covering it, or an arc of shadow


@nb.njit(cache=True, inline="always")
def _shadow(pos, R, i, j, within):
    """Bead ``j`` seen from bead ``i``: ``(_FAR, 0, 0)`` beyond ``within``, ``(_INSIDE, 0, 0)`` when
    ``i``'s centre is inside ``j``, else ``(_ARC, start, end)``, the shadow's angles (start in
    ``[0, 2 pi)``, end possibly past ``2 pi``)."""
    dx = pos[j, 0] - pos[i, 0]
    dy = pos[j, 1] - pos[i, 1]
    d = math.sqrt(dx * dx + dy * dy)
    if d > within:
        return _FAR, 0.0, 0.0
    if d <= R[j]:
        return _INSIDE, 0.0, 0.0
    half = math.asin(R[j] / d)
    st = (math.atan2(dy, dx) - half) % (2.0 * math.pi)
    return _ARC, st, st + 2.0 * half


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
        kind, st, en = _shadow(pos, R, i, nbr_idx[k], within)
        if kind == _FAR:
            continue
        if kind == _INSIDE:
            full = True
            break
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
    return _union_length(s[:m][order], e[:m][order], m)


@nb.njit(cache=True, inline="always")
def _union_length(s, e, m):
    """Total length of the union of the ``m`` arcs ``[s_k, e_k]`` sorted by start, at most 2 pi."""
    covered = 0.0
    cs = s[0]
    ce = e[0]
    for k in range(1, m):
        st = s[k]
        en = e[k]
        if st > ce:
            covered += ce - cs
            cs = st
            ce = en
        elif en > ce:
            ce = en
    covered += ce - cs
    return min(covered, 2.0 * math.pi)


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


# ------------------------------------------------------------ the fast relaxation (issue 16)

@nb.njit(cache=True)
def pair_table(R, K, pairs, bonds, intact, dij, bond_pair):
    """Per Verlet pair, the constants of one relaxation (R and K do not change during it).

    ``bond_pair[b]`` is the row of bond ``b`` in ``pairs`` (-1 if absent). Returns
    ``(r_sum, c_hertz, f_bond, lone)``: ``R_i + R_j``; ``(4/3) E_bar R_bar^(1/2)``
    (``eqn:contactforce``, ``eqn:eij``); the capillary force of the pair's intact bond
    (``eqn:cap``, 0 without one, -1 never); ``lone`` the intact bonds not in ``pairs``.
    """
    P = pairs.shape[0]
    r_sum = np.empty(P)
    c_hertz = np.empty(P)
    f_bond = np.zeros(P)
    for p in range(P):
        i, j = pairs[p, 0], pairs[p, 1]
        r_sum[p] = R[i] + R[j]
        r_bar = R[i] * R[j] / (R[i] + R[j])
        e_bar = 1.0 / ((1.0 - NU * NU) * (1.0 / K[i] + 1.0 / K[j]))   # eqn:eij
        c_hertz[p] = 4.0 / 3.0 * e_bar * math.sqrt(r_bar)             # eqn:contactforce
    n_lone = 0
    for b in range(bonds.shape[0]):
        if intact[b] == 1 and bond_pair[b] < 0:
            n_lone += 1
    lone = np.empty(n_lone, np.int64)
    n_lone = 0
    for b in range(bonds.shape[0]):
        if intact[b] == 0:
            continue
        i, j = bonds[b, 0], bonds[b, 1]
        f = math.sqrt(dij[b] * (R[i] * R[j] / (R[i] + R[j])))           # eqn:cap, eqn:capbridgeradius
        if bond_pair[b] >= 0:
            f_bond[bond_pair[b]] = f
        else:
            lone[n_lone] = b
            n_lone += 1
    return r_sum, c_hertz, f_bond, lone


@nb.njit(cache=True)
def _forces_fast(pos, R, pairs, r_sum, c_hertz, f_bond, bonds, dij, lone, F):
    """Net forces (Hertz contacts and intact bonds, one pass over the Verlet pairs); return the largest bond gap."""
    gmax = -np.inf
    F[:] = 0.0
    for p in range(pairs.shape[0]):
        i, j = pairs[p, 0], pairs[p, 1]
        dx, dy, dist = _separation(pos, i, j)
        ov = r_sum[p] - dist
        f = -f_bond[p]                                                 # eqn:cap (attractive)
        if f != 0.0 and -ov > gmax:
            gmax = -ov
        if ov > 0.0:
            f += c_hertz[p] * ov * math.sqrt(ov)                        # eqn:contactforce
        if f != 0.0 and dist > 0.0:
            _push_apart(F, i, j, f * dx / dist, f * dy / dist)
    for b in lone:                                                     # intact bonds outside the list
        i, j = bonds[b, 0], bonds[b, 1]
        dx, dy, dist = _separation(pos, i, j)
        g = dist - R[i] - R[j]
        if g > gmax:
            gmax = g
        f = math.sqrt(dij[b] * (R[i] * R[j] / (R[i] + R[j])))           # eqn:cap
        _push_apart(F, i, j, -(f * dx / dist), -(f * dy / dist))       # attractive
    return gmax


@nb.njit(cache=True)
def fire_relax_fast(pos, R, K, pairs, bond_pair, bonds, intact, dij, F_fr, ftol, gap_tol, max_iter,
                    dt_max, ref_pos, skin, F_ext, dt0_frac=1.0):
    """:func:`fire_relax` with the same dynamics and stopping rules, in fewer operations.

    The pair constants are computed once (:func:`pair_table`), contacts and bonds share one
    pass over the Verlet pairs (``bond_pair`` maps bonds to pairs), ``d^1.5`` is ``d sqrt(d)``,
    and the strain energy is computed once, at the end. Results agree with
    :func:`fire_relax` to round-off along the same trajectory. Returns
    ``(status, iterations, max effective force, strain energy)``.
    """
    M = pos.shape[0]
    r_sum, c_hertz, f_bond, lone = pair_table(R, K, pairs, bonds, intact, dij, bond_pair)
    F = np.zeros((M, 2))
    v = np.zeros((M, 2))
    dt = dt0_frac * dt_max
    alpha = 0.1
    n_pos = 0
    fmax = 0.0
    half_skin2 = (0.5 * skin) ** 2
    status = MAX_ITER
    n_it = max_iter
    for it in range(max_iter):
        gmax = _forces_fast(pos, R, pairs, r_sum, c_hertz, f_bond, bonds, dij, lone, F)
        # friction (as _effective) and FIRE's sums in one pass: F becomes the effective force
        fmax = 0.0
        power = 0.0
        vn = 0.0
        fn = 0.0
        for i in range(M):
            fx = F[i, 0] + F_ext[i, 0]
            fy = F[i, 1] + F_ext[i, 1]
            f = math.sqrt(fx * fx + fy * fy)
            if f <= F_fr:
                fx = 0.0
                fy = 0.0
            else:
                s = 1.0 - F_fr / f
                fx *= s
                fy *= s
                if f - F_fr > fmax:
                    fmax = f - F_fr
            F[i, 0] = fx
            F[i, 1] = fy
            power += fx * v[i, 0] + fy * v[i, 1]
            vn += v[i, 0] ** 2 + v[i, 1] ** 2
            fn += fx * fx + fy * fy
        if fmax < ftol:
            status, n_it = CONVERGED, it
            break
        if gmax > gap_tol:
            status, n_it = OVERSTRETCHED, it
            break
        vn = math.sqrt(vn)
        fn = math.sqrt(fn)
        if power > 0.0 and fn > 0.0:
            a = alpha * vn / fn
            for i in range(M):
                v[i, 0] = (1.0 - alpha) * v[i, 0] + a * F[i, 0]
                v[i, 1] = (1.0 - alpha) * v[i, 1] + a * F[i, 1]
        n_pos, dt, alpha = _fire_adapt(power, n_pos, dt, alpha, dt_max, v)
        if _euler_move(pos, v, F, dt, ref_pos, half_skin2):
            status, n_it = REBUILD, it + 1
            break
    energy = net_forces(pos, R, K, pairs, bonds, intact, dij, F)
    return status, n_it, fmax, energy


@nb.njit(cache=True)
def implicit_transport_cg(v, w, bonds, g, k, v_dry, dtau, rtol, max_iter, x):
    """Solve the backward-Euler transport step by Jacobi-preconditioned conjugate gradients.

    ``(W + dtau A) x = W v + dtau k v_dry``, ``A`` the bond conductances' graph Laplacian plus
    ``diag(k)`` (``eqn:volchange``; the system :meth:`.state.DryingState._implicit_step` solves
    by SuperLU). ``A`` is symmetric positive semi-definite and ``W`` positive diagonal, so CG
    applies; starting from ``x`` (updated in place, usually ``v``). Stops when the largest
    residual is below ``rtol`` times the largest entry of the right-hand side. Returns the
    iterations, or -1 if ``max_iter`` were not enough.
    """
    M = v.shape[0]
    b = w * v + dtau * k * v_dry
    diag = w + dtau * k
    for e in range(bonds.shape[0]):
        diag[bonds[e, 0]] += dtau * g[e]
        diag[bonds[e, 1]] += dtau * g[e]
    bmax = np.max(np.abs(b))
    r = np.empty(M)
    Ap = np.empty(M)

    def apply(xx, out):
        for i in range(M):
            out[i] = (w[i] + dtau * k[i]) * xx[i]
        for e in range(bonds.shape[0]):
            i, j = bonds[e, 0], bonds[e, 1]
            q = dtau * g[e] * (xx[i] - xx[j])
            out[i] += q
            out[j] -= q

    apply(x, Ap)
    r[:] = b - Ap
    z = r / diag
    p = z.copy()
    rz = np.dot(r, z)
    for it in range(max_iter + 1):
        if np.max(np.abs(r)) <= rtol * bmax:
            return it
        if it == max_iter:
            break
        apply(p, Ap)
        a = rz / np.dot(p, Ap)
        x += a * p
        r -= a * Ap
        z[:] = r / diag
        rz_new = np.dot(r, z)
        p[:] = z + (rz_new / rz) * p
        rz = rz_new
    return -1


@nb.njit(cache=True, inline="always")
def _shadow_scratch(R, near_ptr, nbr_ptr):
    """The contact reach ``2.2 max R`` and scratch arrays for the shadows of the longest list."""
    n_max = 0
    for i in range(R.shape[0]):
        n_max = max(n_max, nbr_ptr[i + 1] - nbr_ptr[i], near_ptr[i + 1] - near_ptr[i])
    return 2.2 * R.max(), np.empty(2 * n_max), np.empty(2 * n_max)


@nb.njit(cache=True)
def exposure_near_fast(pos, R, near_ptr, near_idx, nbr_ptr, nbr_idx, out):
    """:func:`exposure_near` without allocations per bead: the same angles, the same result.

    The shadows are sorted by insertion into scratch arrays instead of ``np.argsort``; the
    union of the intervals does not depend on the order of equal starts, so the result is
    that of :func:`exposure_near` to the last bit.
    """
    M = pos.shape[0]
    near, s, e = _shadow_scratch(R, near_ptr, nbr_ptr)
    for i in range(M):
        if _covered_sorted(pos, R, near_ptr, near_idx, i, near, s, e) >= 2.0 * math.pi:
            out[i] = 0.0
        else:
            out[i] = max(0.0, 1.0 - _covered_sorted(pos, R, nbr_ptr, nbr_idx, i, np.inf, s, e) / (2.0 * math.pi))


@nb.njit(cache=True)
def _covered_sorted(pos, R, nbr_ptr, nbr_idx, i, within, s, e):
    """:func:`_covered` with the shadows kept sorted by start in the scratch arrays ``s, e``."""
    two_pi = 2.0 * math.pi
    m = 0
    for k in range(nbr_ptr[i], nbr_ptr[i + 1]):
        kind, st, en = _shadow(pos, R, i, nbr_idx[k], within)
        if kind == _FAR:
            continue
        if kind == _INSIDE:
            return two_pi
        if en > two_pi:
            m = _insert(s, e, m, st, two_pi)
            m = _insert(s, e, m, 0.0, en - two_pi)
        else:
            m = _insert(s, e, m, st, en)
    if m == 0:
        return 0.0
    return _union_length(s, e, m)


@nb.njit(cache=True, inline="always")
def _insert(s, e, m, st, en):
    k = m
    while k > 0 and s[k - 1] > st:
        s[k] = s[k - 1]
        e[k] = e[k - 1]
        k -= 1
    s[k] = st
    e[k] = en
    return m + 1


@nb.njit(cache=True)
def exposure_update(pos, R, ref_pos, ref_R, last, angle_tol, near_ptr, near_idx, nbr_ptr, nbr_idx, out):
    """:func:`exposure_near_fast`, the line-of-sight sweep kept from ``last`` where nothing moved.

    Every bead takes the fast path over its contacts (exact). A bead they do not cover keeps its
    value from ``last`` (computed at ``ref_pos, ref_R``) unless, for a bead ``j`` of its list, an
    edge of ``j``'s shadow may have turned by more than ``angle_tol`` (radians): the turn of the
    direction to ``j`` (from the cross product, ``sin`` of the angle) plus a bound on the change
    of the half-width ``asin(R_j / d)`` (its change in ``R_j / d`` times the slope of ``asin`` at
    the larger of the two values); then it is swept again. Returns ``(swept, open)``: the beads
    swept again and the beads the contacts do not cover.
    """
    M = pos.shape[0]
    near, s, e = _shadow_scratch(R, near_ptr, nbr_ptr)
    n_swept = 0
    n_open = 0
    for i in range(M):
        if _covered_sorted(pos, R, near_ptr, near_idx, i, near, s, e) >= 2.0 * math.pi:
            out[i] = 0.0
            continue
        n_open += 1
        stale = False
        for k in range(nbr_ptr[i], nbr_ptr[i + 1]):
            j = nbr_idx[k]
            rx = pos[j, 0] - pos[i, 0]
            ry = pos[j, 1] - pos[i, 1]
            qx = ref_pos[j, 0] - ref_pos[i, 0]
            qy = ref_pos[j, 1] - ref_pos[i, 1]
            d = math.sqrt(rx * rx + ry * ry)
            d0 = math.sqrt(qx * qx + qy * qy)
            s1 = R[j] / d
            s0 = ref_R[j] / d0
            big = max(s1, s0)
            if big >= 1.0:
                stale = True
                break
            turn = abs(rx * qy - ry * qx) / (d * d0)                             # sin of the turn
            if turn + abs(s1 - s0) / math.sqrt(1.0 - big * big) > angle_tol:
                stale = True
                break
        if stale:
            n_swept += 1
            out[i] = max(0.0, 1.0 - _covered_sorted(pos, R, nbr_ptr, nbr_idx, i, np.inf, s, e) / (2.0 * math.pi))
        else:
            out[i] = last[i]
    return n_swept, n_open
