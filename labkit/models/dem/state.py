"""The drying state of a DEM run: one transport step, bond breaking, recording.

:class:`DryingState` holds the beads (positions, swelling ``v``, bonds), the
transport coefficients and what the run records. :func:`.simulate.simulate` is a
loop over its methods (``sec:algorithm``):

1. :meth:`DryingState.step`: bead volumes advance by the discrete transport laws
   with a time step that changes no radius by more than 0.1 %, and the packing
   relaxes quasi-statically; a step during which an intact bond separates past
   contact by more than ``gap_tol * delta_wet`` is retried with half the time
   step (hybrid event detection);
2. :meth:`DryingState.break_bonds`: bonds past contact break and the packing
   relaxes again, breaking the bonds this releases at the same instant (a cascade);
3. :meth:`DryingState.record`: one row of the time series, and a frame every
   ``1 / n_frames`` of mean water content.

Units: lengths over ``R_wet``, forces over ``2 pi gamma R_wet``, time
``tau = D_wet t / R_pack^2`` (see :mod:`.simulate`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import sparse
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from labkit.errors import ParameterError
from labkit.models.dem import _kernels as kernels
from labkit.models.dem.packing import Packing
from labkit.params import delta_hat, delta_hat_pair, eps_dry, k_hat, k_hat_wet

__all__ = ["DryingState"]

_SKIN = 0.3          # Verlet-list skin, in R_wet
_REACH = 8.0         # beads farther than this are ignored in the line of sight, in R_wet
# "fast" (docs/physics.md 24): transport steps per relaxation, and the fraction of the last
# relaxation's displacement a warm start moves ahead (1 gives the lagging state of physics.md 21)
_FAST_SUBSTEPS = 2
_WARM_FRAC = 0.5
# "fast": the line-of-sight sweep of a bead the contacts do not cover is reused while no edge of a
# shadow on it can have turned by more than _EXPOSURE_ANGLE (radians) since the last full
# computation: an error in its exposure of at most about 0.005 / (2 pi) = 0.0008 per shadow edge
# (docs/physics.md 24)
_EXPOSURE_ANGLE = 0.005
_CG_RTOL = 1e-14     # residual of the conjugate-gradient transport step over max |rhs| (near round-off)
#: Quasi-static solvers of :meth:`DryingState.step` (docs/physics.md 21).
RELAXATIONS = ("fire", "fast")
_SERIES = ("tau", "packing_radius", "n_broken", "strain_energy", "psi_mean", "psi_min", "psi_max", "water",
           "evaporated")


def _pairs(pos, R):
    tree = cKDTree(pos)
    return tree.query_pairs(2.0 * float(R.max()) + _SKIN, output_type="ndarray").astype(np.int64)


def _sight_lists(pos, reach=_REACH):
    tree = cKDTree(pos)
    pairs = tree.query_pairs(reach, output_type="ndarray")
    M = len(pos)
    both = np.concatenate([pairs, pairs[:, ::-1]]) if len(pairs) else np.zeros((0, 2), np.int64)
    order = np.argsort(both[:, 0], kind="stable")
    both = both[order]
    ptr = np.zeros(M + 1, np.int64)
    np.add.at(ptr, both[:, 0] + 1, 1)
    return np.cumsum(ptr), both[:, 1].astype(np.int64).copy()


def _exposure(pos, R):
    ptr, idx = _sight_lists(pos)
    out = np.empty(len(pos))
    kernels.exposure(pos, R, ptr, idx, out)
    return out


class _Sight:
    """Line-of-sight lists kept while no bead has moved by more than ``margin``.

    With ``fast``, the line-of-sight sweep of a bead its contacts do not cover is reused while no
    shadow on it can have turned by more than ``_EXPOSURE_ANGLE`` since the last full computation
    (:func:`._kernels.exposure_update`; docs/physics.md 24).
    """

    def __init__(self, margin=0.5, fast=False):
        self.margin = margin
        self.ref = None
        self.fast = fast
        self.kernel = kernels.exposure_near_fast if fast else kernels.exposure_near   # same results
        self.last = None             # fast: (exposure, positions, radii) of the last full computation

    def exposure(self, pos, R):
        if self.fast and self.last is not None and np.max(np.sum((pos - self.ref) ** 2, axis=1)) <= self.margin**2:
            out = np.empty(len(pos))
            swept, n_open = kernels.exposure_update(pos, R, self.last[1], self.last[2], self.last[0],
                                                    _EXPOSURE_ANGLE, self.near_ptr, self.near_idx, self.ptr,
                                                    self.idx, out)
            if 2 * swept <= n_open:
                return out
            # most open beads swept again: start again from a full computation (no more work than this)
        out = self._full(pos, R)
        if self.fast:
            self.last = (out.copy(), pos.copy(), R.copy())
        return out

    def _full(self, pos, R):
        if self.ref is None or np.max(np.sum((pos - self.ref) ** 2, axis=1)) > self.margin**2:
            self.ptr, self.idx = _sight_lists(pos, _REACH + 2 * self.margin)
            self.ref = pos.copy()
            # the near neighbours of the fast path: within 2.2 max R now, plus twice the margin
            # (radii only shrink while drying, and no bead moves by more than the margin)
            owner = np.repeat(np.arange(len(pos)), np.diff(self.ptr))
            d = np.hypot(*(pos[self.idx] - pos[owner]).T)
            keep = d <= 2.2 * float(R.max()) + 2 * self.margin
            self.near_idx = self.idx[keep].copy()
            self.near_ptr = np.concatenate([[0], np.cumsum(np.bincount(owner[keep], minlength=len(pos)))])
        out = np.empty(len(pos))
        self.kernel(pos, R, self.near_ptr, self.near_idx, self.ptr, self.idx, out)
        return out


class _Mechanics:
    """Relaxation with a Verlet list that is rebuilt when beads have moved."""

    def __init__(self, F_fr, ftol_frac, gap_tol, max_iter, dt0_frac=0.1, fast_kernel=False):
        self.dt0_frac = dt0_frac             # FIRE's first time step over dt_max (0.1: Bitzek et al.)
        self.fast_kernel = fast_kernel       # kernels.fire_relax_fast (same dynamics, fewer operations)
        self.F_fr = F_fr
        self.ftol_frac = ftol_frac
        self.gap_tol = gap_tol
        self.max_iter = max_iter
        self.pairs = None
        self.ref = None
        self.iterations = 0
        self.not_converged = 0
        self._zero = None

    def F_ext(self, M):
        if self._zero is None or len(self._zero) != M:
            self._zero = np.zeros((M, 2))
        return self._zero

    def _new_pairs(self, pos, R):
        pairs = _pairs(pos, R)
        if self.fast_kernel:                 # in bead order: 5 % faster force passes at M = 5000
            pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
        return pairs

    def _bond_pair(self, M, bonds):
        # the row of each bond in the Verlet list (-1 if absent), recomputed when the list is rebuilt
        if getattr(self, "_bp_for", None) is not self.pairs:
            keys = self.pairs[:, 0] * M + self.pairs[:, 1]                 # query_pairs gives i < j
            order = np.argsort(keys)
            bk = np.minimum(bonds[:, 0], bonds[:, 1]) * M + np.maximum(bonds[:, 0], bonds[:, 1])
            at = np.minimum(np.searchsorted(keys[order], bk), max(len(keys) - 1, 0))
            found = (keys[order][at] == bk) if len(keys) else np.zeros(len(bk), bool)
            self._bp = np.where(found, order[at] if len(keys) else 0, -1).astype(np.int64)
            self._bp_for = self.pairs
        return self._bp

    def relax(self, pos, R, K, bonds, intact, dij):
        if self.pairs is None or np.max(np.sum((pos - self.ref) ** 2, axis=1)) > (0.5 * _SKIN) ** 2:
            self.pairs, self.ref = self._new_pairs(pos, R), pos.copy()
        R_bar = R[bonds[:, 0]] * R[bonds[:, 1]] / (R[bonds[:, 0]] + R[bonds[:, 1]])
        f_break = float(np.min(np.sqrt(dij * R_bar)))                      # eqn:cap: the weakest bond
        ftol = self.ftol_frac * f_break                                    # READINGS 3
        # time step of the FIRE dynamics from the stiffest contact (unit masses):
        # k = dF/dd = 2 E_bar (R_bar d)^(1/2) at the largest precompression
        e_bar = 1.0 / ((1 - kernels.NU**2) * 2.0 / K.max())
        k_max = 2.0 * e_bar * math.sqrt(R.max() / 2.0 * dij.max())
        dt_max = 0.35 / math.sqrt(6.0 * k_max)
        left = self.max_iter
        while True:
            if self.fast_kernel:
                status, it, fmax, energy = kernels.fire_relax_fast(
                    pos, R, K, self.pairs, self._bond_pair(len(pos), bonds), bonds, intact, dij, self.F_fr, ftol,
                    self.gap_tol, left, dt_max, self.ref, _SKIN, self.F_ext(len(pos)), self.dt0_frac)
            else:
                status, it, fmax, energy = kernels.fire_relax(
                    pos, R, K, self.pairs, bonds, intact, dij, self.F_fr, ftol, self.gap_tol,
                    left, dt_max, self.ref, _SKIN, self.F_ext(len(pos)), self.dt0_frac)
            self.iterations += it
            left -= it
            if status == kernels.REBUILD and left > 0:
                self.pairs, self.ref = self._new_pairs(pos, R), pos.copy()
                continue
            if status == kernels.MAX_ITER:
                self.not_converged += 1
            return status, fmax, energy


def _packing_radius(pos, R, d_self, edge):
    c = pos.mean(axis=0)
    return float(np.mean(np.hypot(*(pos[edge] - c).T) + R[edge] - 0.5 * d_self[edge]))


class DryingState:
    """A packing of shrinking beads part-way through drying (``sec:algorithm``).

    Built from a wet packing, which it relaxes to the wet equilibrium; then
    advanced by :meth:`step`, :meth:`break_bonds` and :meth:`record` until
    :meth:`dried`. Inputs are checked by :func:`.simulate.simulate`, which is the
    public entry point; the state is for callers who want to watch or steer a
    run step by step.

    Parameters
    ----------
    S, Bi, delta_wet : float
        Shrink ratio (> 1), Biot number and wet precompression (as in
        :func:`.simulate.simulate`).
    packing : Packing
        The wet packing (positions and radii over ``R_wet``, bonds).
    F_fr : float
        Static friction threshold of a bead over ``2 pi gamma R_wet``.
    transport : {"paper", "continuum"}
        Transport laws (:func:`.simulate.simulate`).
    gap_tol : float
        Overstretch tolerance of the event detection, over ``delta_wet``.
    ftol : float
        Relaxation tolerance over the weakest bond's breaking force.
    max_relax_iter : int
        Iteration budget of one relaxation.
    hole_radius, hole_rate : float
        Interior sink under a hole (:func:`.simulate.simulate`).
    max_radius_change : float
        Largest relative change of a bead radius in one step.
    n_frames : int
        Number of frames saved over the run (about evenly spaced in ``psi_mean``).
    relaxation : {"fire", "fast"}
        ``"fire"``: FIRE as in Bitzek et al., each relaxation starting at a tenth of its largest
        time step; ``"fast"``: FIRE starting at its largest time step (docs/physics.md 21), in
        :func:`._kernels.fire_relax_fast`, one relaxation per :data:`_FAST_SUBSTEPS` transport
        steps from a warm start :data:`_WARM_FRAC` of the last displacement ahead, the transport
        solved by conjugate gradients and the exposure reused while nothing has moved
        (docs/physics.md 24).

    Attributes
    ----------
    pos : (M, 2) ndarray
        Bead centres over ``R_wet`` (updated in place).
    v : (M,) ndarray
        Bead volumes over their own wet volumes.
    R : (M,) ndarray
        Bead radii over ``R_wet``.
    intact : (B,) ndarray of uint8
        1 for intact bonds.
    tau : float
        Time, ``D_wet t / R_pack^2``.
    series : dict of lists
        The recorded time series (keys of :attr:`DEMResult.timeseries`).
    frames, breaks : list
        Saved states and bond breaks ``(tau, bond, overstretch / delta_wet, cascade)``.
    counters : dict
        ``steps``, ``rejected_steps``, ``cascade_breaks``.

    References
    ----------
    Cho et al., Soft Matter 2019, ``sec:algorithm``, ``sec:transport``, ``sec:demcracking``.

    Examples
    --------
    >>> from labkit.models.dem.packing import hexagonal_disk_count
    >>> st = DryingState(1.4, 3.0, 0.22, packing=hexagonal_disk_count(19, delta_wet=0.22))
    >>> dtau = st.step(); n = st.break_bonds(); st.record()
    >>> st.tau == dtau and len(st.series["tau"]) == 2
    True
    """

    def __init__(self, S, Bi, delta_wet, *, packing: Packing, F_fr=0.0, transport="paper", gap_tol=0.01, ftol=0.01,
                 max_relax_iter=200_000, hole_radius=0.0, hole_rate=0.0, max_radius_change=1e-3, n_frames=60,
                 relaxation="fire"):
        if relaxation not in RELAXATIONS:
            raise ParameterError(f"relaxation must be one of {', '.join(map(repr, RELAXATIONS))}, got {relaxation!r}; "
                                 "use 'fire' (the default) or 'fast'.")
        self.relaxation = relaxation
        if transport not in ("paper", "continuum"):
            raise ParameterError(f"transport must be 'paper' or 'continuum', got {transport!r}.")
        self.S, self.Bi, self.d_w = float(S), float(Bi), float(delta_wet)
        self.transport = transport
        self.max_radius_change = float(max_radius_change)
        self.n_frames = int(n_frames)
        self.pos = packing.positions.astype(float).copy()
        self.r_wet = packing.radii.astype(float).copy()
        self.bonds = bonds = packing.bonds.astype(np.int64)
        M = self.M = len(self.r_wet)
        if len(bonds) == 0:
            raise ParameterError("the packing has no bonds: beads must touch at the wet state.")
        self.w = self.r_wet**3
        self.e_dry = float(eps_dry(S, self.d_w))
        self.Kw = float(k_hat_wet(self.d_w))
        self.v_dry = S**-3.0
        self.intact = np.ones(len(bonds), np.uint8)
        # "fast": FIRE starts at its largest time step (the previous relaxation ended near
        # equilibrium, so the cautious ramp from 0.1 dt_max is not needed) - docs/physics.md 21
        self.mech = _Mechanics(F_fr, ftol, gap_tol * self.d_w, max_relax_iter,
                               dt0_frac=1.0 if relaxation == "fast" else 0.1, fast_kernel=relaxation == "fast")
        self.v = np.ones(M)
        self.R, self.K, self.dij = self._props(self.v)
        self.mech.relax(self.pos, self.R, self.K, bonds, self.intact, self.dij)   # wet equilibrium
        pos = self.pos
        self.l_bond = l_bond = np.hypot(*(pos[bonds[:, 0]] - pos[bonds[:, 1]]).T)
        cell = math.sqrt(3.0) / 2.0 * float(np.mean(l_bond)) ** 2
        self.rho = rho = math.sqrt(M * cell / math.pi)                      # area-equivalent radius
        self.omega0 = _exposure(pos, self.R)
        self.edge = edge = self.omega0 > 1e-9
        if transport == "continuum":
            self.g_cont = rho**2 * (2.0 / 3.0) / l_bond**2                 # hexagonal-lattice Laplacian
            # evaporation per unit exposure: 2 M Bi psi(1) in all through the outer edge; normalised by
            # the current exposure of the wet packing's edge beads (which grows a little as they
            # shrink), so that beads exposed later (crack faces) add to it
            self.evap_coef = 2.0 * float(np.sum(self.w))                   # see docs/physics.md 10
            # an edge bead's centre lies (rho - r_i)/rho inside r = 1: evaporate at the boundary value
            # psi_f = psi_i / (1 + Bi (rho - r_i)/rho), as a finite volume does (docs/physics.md 10)
            r_i = np.hypot(*(pos - pos.mean(axis=0)).T)
            self.edge_corr = np.where(edge, 1.0 / (1.0 + Bi * np.maximum(rho - r_i, 0.0) / rho), 1.0)
        self.hole_k = np.zeros(M)
        if hole_radius > 0 and hole_rate > 0:
            from labkit.params import dem_diffusivity_factor

            c_D = float(dem_diffusivity_factor(self.d_w)) if transport == "paper" else 1.0
            under = np.hypot(*(pos - pos.mean(axis=0)).T) < hole_radius * rho
            self.hole_k = np.where(under, hole_rate * c_D * self.w, 0.0)   # w dv/dtau = -k (v - v_dry)
        self._pattern = None
        self.rate = np.empty(M)
        self.g = np.empty(len(bonds))
        self.k = np.empty(M)
        self.tau = 0.0
        self.R0_pack = _packing_radius(pos, self.R, np.asarray(delta_hat(self.v, self.d_w)), edge)
        self.series = {k: [] for k in _SERIES}
        self.evaporated = 0.0
        self.frames = []
        self.breaks = []
        self.counters = {"steps": 0, "rejected_steps": 0, "cascade_breaks": 0}
        self._next_frame = 1.0
        self.dtau = None
        self.stranded = np.zeros(M, bool)
        self._sight = _Sight(fast=relaxation == "fast")
        self._n_broken_seen = -1
        self._omega = None
        self._dry_tol = None
        self.substeps = _FAST_SUBSTEPS if relaxation == "fast" else 1
        self._warm_start = None           # (displacement of the last relaxation, its dtau); "fast" only
        self.mech.relax(pos, self.R, self.K, bonds, self.intact, self.dij)
        self.record(frame=True)

    # ------------------------------------------------------------------ helpers

    def _props(self, v):
        R = self.r_wet * np.cbrt(v)
        K = np.asarray(k_hat(v, self.d_w))                                  # eqn:Khat
        b = self.bonds
        dij = np.asarray(delta_hat_pair(v[b[:, 0]], v[b[:, 1]], self.d_w))  # eqn:dimensionaldelta
        return R, K, dij

    @property
    def psi(self) -> np.ndarray:
        """Water content of each bead, ``(v - v_dry) / (1 - v_dry)``, shape (M,)."""
        return (self.v - self.v_dry) / (1 - self.v_dry)

    def _exposure_now(self):
        if self._omega is None:
            self._omega = self._sight.exposure(self.pos, self.R)
        return self._omega

    def dried(self, dry_tol: float) -> bool:
        """True when every bead that can dry has ``psi < dry_tol`` (sec:algorithm step 4).

        Beads cut off by broken bonds and hidden from the air cannot dry (no vapour
        transport, ``sec:transport``); they are counted in :attr:`stranded`.
        """
        self._dry_tol = dry_tol          # "fast": its transport steps stop where this run would end
        psi = self.psi
        if psi.max() < dry_tol:
            return True
        omega = self._exposure_now()
        live = self.intact == 1
        bi, bj = self.bonds[:, 0], self.bonds[:, 1]
        n_broken = len(self.bonds) - int(live.sum())
        if n_broken != self._n_broken_seen:                                  # components change only on breaks
            self._n_broken_seen = n_broken
            graph = sparse.csr_matrix((np.ones(int(live.sum())), (bi[live], bj[live])), shape=(self.M, self.M))
            _, self._comp = connected_components(graph, directed=False)
        comp = self._comp
        drains = np.zeros(comp.max() + 1, bool)
        drains[comp[(omega > 0) | (self.hole_k > 0)]] = True                 # open to the air: rim or hole
        self.stranded = ~drains[comp]
        return bool(np.all(psi[~self.stranded] < dry_tol))

    def _implicit_step(self, v, dtau):
        # backward Euler with the coefficients frozen at the start of the step:
        # (W + dtau A) v_new = W v + dtau k v_dry, A the weighted graph Laplacian plus diag(k);
        # the bond flows stay antisymmetric, so water is conserved to round-off
        from scipy.sparse.linalg import spsolve

        M, g, k, w = self.M, self.g, self.k, self.w
        if self.relaxation == "fast":
            # the same system by conjugate gradients from the present volumes (diagonally dominant:
            # dtau sum_j g_ij / w_i was below 0.07 in the runs profiled for issue 16; docs/physics.md 24)
            x = v.copy()
            if kernels.implicit_transport_cg(v, w, self.bonds, g, k, self.v_dry, dtau, _CG_RTOL, 2000, x) >= 0:
                return np.maximum(x, self.v_dry)
        if self._pattern is None:
            # the sparsity pattern (bonds and diagonal) is fixed: find once where each entry goes
            bi, bj = self.bonds[:, 0], self.bonds[:, 1]
            rows = np.concatenate([bi, bj, bi, bj, np.arange(M), np.arange(M)])
            cols = np.concatenate([bi, bj, bj, bi, np.arange(M), np.arange(M)])
            keys, slot = np.unique(cols * M + rows, return_inverse=True)   # column-major: CSC order
            indptr = np.concatenate([[0], np.cumsum(np.bincount(keys // M, minlength=M))])
            self._pattern = (slot, (keys % M).astype(np.int32), indptr.astype(np.int32), len(keys))
        slot, indices, indptr, nnz = self._pattern
        vals = np.concatenate([dtau * g, dtau * g, -dtau * g, -dtau * g, dtau * k, w])
        A = sparse.csc_matrix((np.bincount(slot, weights=vals, minlength=nnz), indices, indptr), shape=(M, M))
        return np.maximum(spsolve(A, w * v + dtau * k * self.v_dry), self.v_dry)

    # ------------------------------------------------------------------ the three stages

    def step(self) -> float:
        """Advance the bead volumes by one transport step and relax; return the step ``dtau``.

        The step is the largest that changes no radius by more than ``max_radius_change``
        (at most twice the previous one), halved while the relaxation overstretches an
        intact bond past ``gap_tol * delta_wet`` (``sec:algorithm`` steps 1-3). With
        ``relaxation="fast"``, :data:`_FAST_SUBSTEPS` such transport steps are taken before one
        relaxation; if it overstretches a bond, the run goes back and takes one step as above
        (docs/physics.md 24).
        """
        if self.substeps > 1:
            dtau = self._step_several(self.substeps)
            if dtau is not None:
                return dtau
        return self._step_one()

    def _transport_step(self, v, dtau_prev):
        """Coefficients, rates and the step ``dtau`` at ``v`` (positions fixed); ``(dtau, k)``."""
        omega = self._exposure_now()
        g, k = self.g, self.k
        if self.transport == "paper":
            kernels.coefficients_paper(v, self.R, self.bonds, self.intact, omega, self.S, self.d_w, self.Bi,
                                       self.rho, self.e_dry, g, k)
        else:
            g[:] = np.where(self.intact == 1, self.g_cont, 0.0)
            k[:] = self.evap_coef / float(np.sum(omega[self.edge])) * self.Bi * omega * self.edge_corr  # eqn:bc
        k += self.hole_k
        rate = self.rate
        kernels.rates(v, self.w, self.bonds, g, k, self.v_dry, rate)
        with np.errstate(divide="ignore"):
            # dR/R = dv/(3v): at most max_radius_change per step (sec:algorithm step 1)
            cap = float(np.min(np.where(rate != 0, 3.0 * self.max_radius_change * v / np.abs(rate), np.inf)))
        return (cap if dtau_prev is None else min(2.0 * dtau_prev, cap)), k

    def _step_several(self, n):
        """``n`` transport steps, then one relaxation from a warm start; None (and nothing done) if it overstretches."""
        start = (self.v, self.R, self.K, self.dij, self.tau, self.dtau, self.evaporated)
        saved = self.pos.copy()
        v, dtau_prev, total, evap = self.v, self.dtau, 0.0, 0.0
        for m in range(n):
            dtau, k = self._transport_step(v, dtau_prev)
            v_new = self._implicit_step(v, dtau)
            evap += dtau * float(np.sum(k * (v_new - self.v_dry)))              # eqn:volchange
            v, dtau_prev, total = v_new, dtau, total + dtau
            self.R, self.K, self.dij = self._props(v)                           # the next step's coefficients
            if m < n - 1 and self._dry_tol is not None and self._dries(v):
                n = m + 1                # the run ends here: relax now, as one step at a time would
                break
        guess = self._warm_start is not None
        while True:
            if guess:
                # warm start: a fraction of the last relaxation's displacement, scaled to this step
                self.pos += self._warm_start[0] * (_WARM_FRAC * total / self._warm_start[1])
            status, _fmax, _ = self.mech.relax(self.pos, self.R, self.K, self.bonds, self.intact, self.dij)
            if status == kernels.OVERSTRETCHED:
                self.pos[:] = saved
                if guess:            # the guess itself may overstretch a bond FIRE would not: retry without
                    guess = False
                    continue
                self.v, self.R, self.K, self.dij, self.tau, self.dtau, self.evaporated = start
                self.counters["rejected_steps"] += 1
                return None
            break
        self._warm_start = (self.pos - saved, total)
        self.evaporated += evap
        self.v = v
        self.tau += total
        self.dtau = dtau_prev
        self.counters["steps"] += n
        self._omega = None
        return total

    def _dries(self, v):
        # dried() at volumes v with the stranded beads of its last call (components change only on breaks)
        psi = (v - self.v_dry) / (1 - self.v_dry)
        return bool(np.all(psi[~self.stranded] < self._dry_tol))

    def _step_one(self) -> float:
        """One transport step and a relaxation, the step halved while a bond overstretches."""
        v = self.v
        dtau, k = self._transport_step(v, self.dtau)
        saved = self.pos.copy()
        while True:
            v_new = self._implicit_step(v, dtau)
            self.R, self.K, self.dij = self._props(v_new)
            status, _fmax, _ = self.mech.relax(self.pos, self.R, self.K, self.bonds, self.intact, self.dij)
            if status == kernels.OVERSTRETCHED and dtau > 1e-14:
                self.counters["rejected_steps"] += 1
                self.pos[:] = saved
                dtau *= 0.5
                continue
            break
        if self.substeps > 1:
            self._warm_start = None       # a step that needed halving: no smooth continuation either
        self.evaporated += dtau * float(np.sum(k * (v_new - self.v_dry)))   # eqn:volchange
        self.v = v_new
        self.tau += dtau
        self.dtau = dtau
        self.counters["steps"] += 1
        self._omega = None
        return dtau

    def break_bonds(self) -> int:
        """Break every intact bond past contact, relax, repeat (a cascade); return the number broken.

        A bond breaks when its beads separate past contact, ``|x_i - x_j| > R_i + R_j``
        (docs/physics.md 11); bonds released by a break at the same instant break in a
        cascade at the same ``tau``, recorded as such in :attr:`breaks`.
        """
        gaps = np.empty(len(self.bonds))
        first = True
        n = 0
        while kernels.bond_gaps(self.pos, self.R, self.bonds, self.intact, gaps) > 0.0:
            hit = np.flatnonzero(gaps > 0.0)
            for b in hit:
                self.breaks.append((self.tau, int(b), float(gaps[b]) / self.d_w, not first))
            self.counters["cascade_breaks"] += 0 if first else len(hit)
            self.intact[hit] = 0
            n += len(hit)
            first = False
            self.mech.relax(self.pos, self.R, self.K, self.bonds, self.intact, self.dij)
        if n:
            self._omega = None
            self._warm_start = None       # a break is no smooth continuation of the last step
        return n

    def strain_energy(self) -> float:
        """Elastic energy stored away from the bonds' equilibria (:func:`._kernels.strain_energy`)."""
        return kernels.strain_energy(self.pos, self.R, self.K, self.mech.pairs, self.bonds, self.intact, self.dij)

    def record(self, *, frame: bool | None = None) -> None:
        """Append one row to :attr:`series`; save a frame every ``1 / n_frames`` of ``psi_mean``.

        ``frame=True`` saves a frame whatever the water content, ``False`` never.
        """
        ts, v, w = self.series, self.v, self.w
        psi = self.psi
        ts["tau"].append(self.tau)
        d_self = np.asarray(delta_hat(v, self.d_w))
        ts["packing_radius"].append(_packing_radius(self.pos, self.R, d_self, self.edge) / self.R0_pack)
        ts["n_broken"].append(int(np.sum(self.intact == 0)))
        ts["strain_energy"].append(self.strain_energy())
        ts["psi_mean"].append(float(np.sum(w * psi) / np.sum(w)))
        ts["psi_min"].append(float(psi.min()))
        ts["psi_max"].append(float(psi.max()))
        ts["water"].append(float(np.sum(w * v)))          # bead water + solid, in V_wet
        ts["evaporated"].append(self.evaporated)
        if frame is None:
            frame = ts["psi_mean"][-1] <= self._next_frame - 1.0 / self.n_frames
            if frame:
                self._next_frame = ts["psi_mean"][-1]
        if frame:
            self.save_frame()

    def save_frame(self) -> None:
        """Append the current state to :attr:`frames` (``tau``, ``positions``, ``radii``, ``psi``, ``intact``)."""
        self.frames.append({"tau": self.tau, "positions": self.pos.copy(), "radii": self.R.copy(),
                            "psi": self.psi, "intact": self.intact.copy()})
