"""The DEM time loop: transport, quasi-static relaxation, bond breaking, classification.

``sec:algorithm``: (1) bead volumes advance by the discrete transport laws with a
time step that changes no radius by more than 0.1 %; (2) the packing relaxes
quasi-statically (FIRE) until the largest unbalanced force is below 1 % of the
bond-breaking force (READINGS 3); (3) a bond whose beads separate past contact
by more than 1 % of ``delta_wet`` means the step was too long: it is retried
with half the step (hybrid event detection), so that each bond breaks when its
overstretch is within that tolerance; bonds past contact are then broken and
the packing relaxes again (further bonds that this releases break at the same
instant, as a cascade). (4) Until every bead is dry to ``dry_tol``.

Units: lengths over ``R_wet``, forces over ``2 pi gamma R_wet``, time
``tau = D_wet t / R_pack^2`` with ``R_pack = rho R_wet`` the area-equivalent
radius of the wet packing (``pi rho^2`` = the number of beads times the
hexagonal cell area). With ``transport="paper"`` ``Bi`` and ``tau`` are the
paper's (``eqn:discretetransportvol``, ``eqn:discreteboundaryflow``); with
``transport="continuum"`` the transport is rescaled so that its continuum limit
is ``eqn:simpletransport`` with ``eqn:bc``: ``Bi`` and ``tau`` then mean what they
mean in :mod:`labkit.models.continuum` (docs/physics.md section 10).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy import sparse
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import spsolve
from scipy.spatial import cKDTree

from labkit._validate import checked
from labkit.errors import ParameterError
from labkit.models.dem import kernels
from labkit.models.dem.packing import Packing, polydisperse_disk
from labkit.params import check_Bi, check_delta_wet, check_S, eps_dry, friction_parameter, k_hat_wet

__all__ = ["DEMResult", "simulate", "classify"]

_SKIN = 0.3          # Verlet-list skin, in R_wet
_REACH = 8.0         # beads farther than this are ignored in the line of sight, in R_wet


@dataclass
class DEMResult:
    """Outcome of :func:`simulate`.

    ``timeseries`` holds one entry per accepted step: ``tau``, ``packing_radius``
    (over its wet value), ``n_broken``, ``strain_energy``, ``psi_mean``,
    ``psi_min``, ``psi_max``, ``water`` (sum of bead volumes over ``V_wet``) and
    ``evaporated`` (cumulative, same unit). ``frames`` holds saved states (``tau``,
    ``positions`` (M, 2), ``radii`` (M,), ``psi`` (M,), ``intact`` (B,)).
    ``breaks`` lists every bond break as ``(tau, bond index, overstretch, cascade)``.
    """

    regime: str
    n_bonds: int
    n_broken: int
    tau_end: float
    wall_s: float
    inputs: dict
    f: float
    classification: dict
    timeseries: dict
    frames: list
    breaks: list
    bonds: np.ndarray
    counters: dict = field(default_factory=dict)

    def summary(self) -> dict:
        out = {
            "regime": self.regime, "n_bonds": self.n_bonds, "n_broken": self.n_broken,
            "tau_end": self.tau_end, "wall_s": self.wall_s, "f": self.f,
            **{f"class_{k}": v for k, v in self.classification.items()},
            "inputs": self.inputs, "counters": self.counters,
        }
        return out


def classify(n_bonds, broken_tau, energy_tau, energy, final_pos, bonds):
    """Regime by the rules of ``sec:demcracking``.

    NC if fewer than 1 % of the bonds broke. IC if, at the end, the standard
    deviation of the distances between originally bonded beads exceeds 10 % of
    their mean, or if the bonds broken after the point of maximum strain energy
    number more than three times those broken at it. Otherwise RC.

    Reading (docs/physics.md 11): the breaks "at the point of maximum strain
    energy" are those up to and including the burst that releases it, the first
    break event at or after the maximum (the energy is recorded after each
    step's relaxation, so the burst falls in the step after the peak).
    """
    n_broken = len(broken_tau)
    broken_tau = np.asarray(broken_tau, dtype=float)
    k = int(np.argmax(energy)) if len(energy) else 0
    t_max = float(energy_tau[k]) if len(energy) else 0.0
    later = broken_tau[broken_tau >= t_max]
    t_burst = float(later.min()) if later.size else t_max
    at = int(np.sum(broken_tau <= t_burst))
    after = n_broken - at
    d = np.hypot(*(final_pos[bonds[:, 0]] - final_pos[bonds[:, 1]]).T)
    cv = float(np.std(d) / np.mean(d)) if len(d) else 0.0
    info = {"broken_fraction": n_broken / max(n_bonds, 1), "tau_max_energy": t_max, "tau_burst": t_burst,
            "broken_at_max_energy": at, "broken_after_max_energy": after, "bond_distance_cv": cv}
    if n_broken < 0.01 * n_bonds:
        return "NC", info
    if cv > 0.10 or after > 3 * at:
        return "IC", info
    return "RC", info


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
    """Line-of-sight lists kept while no bead has moved by more than ``margin``."""

    def __init__(self, margin=0.5):
        self.margin = margin
        self.ref = None

    def exposure(self, pos, R):
        if self.ref is None or np.max(np.sum((pos - self.ref) ** 2, axis=1)) > self.margin**2:
            self.ptr, self.idx = _sight_lists(pos, _REACH + 2 * self.margin)
            self.ref = pos.copy()
        out = np.empty(len(pos))
        kernels.exposure(pos, R, self.ptr, self.idx, out)
        return out


class _Mechanics:
    """Relaxation with a Verlet list that is rebuilt when beads have moved."""

    def __init__(self, F_fr, ftol_frac, gap_tol, max_iter):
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

    def relax(self, pos, R, K, bonds, intact, dij):
        if self.pairs is None or np.max(np.sum((pos - self.ref) ** 2, axis=1)) > (0.5 * _SKIN) ** 2:
            self.pairs, self.ref = _pairs(pos, R), pos.copy()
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
            status, it, fmax, energy = kernels.fire_relax(
                pos, R, K, self.pairs, bonds, intact, dij, self.F_fr, ftol, self.gap_tol,
                left, dt_max, self.ref, _SKIN, self.F_ext(len(pos)))
            self.iterations += it
            left -= it
            if status == kernels.REBUILD and left > 0:
                self.pairs, self.ref = _pairs(pos, R), pos.copy()
                continue
            if status == kernels.MAX_ITER:
                self.not_converged += 1
            return status, fmax, energy


def _packing_radius(pos, R, d_self, edge):
    c = pos.mean(axis=0)
    return float(np.mean(np.hypot(*(pos[edge] - c).T) + R[edge] - 0.5 * d_self[edge]))


def simulate(
    S: float,
    Bi: float,
    delta_wet: float,
    *,
    M: int = 187,
    F_fr: float = 0.0,
    H: float = 1.0,
    polydispersity: float = 0.0,
    seed: int = 0,
    packing: Packing | None = None,
    transport: str = "paper",
    dry_tol: float = 1e-3,
    max_radius_change: float = 1e-3,
    gap_tol: float = 0.01,
    ftol: float = 0.01,
    n_frames: int = 60,
    max_steps: int = 200_000,
    max_relax_iter: int = 200_000,
    hole_radius: float = 0.0,
    hole_rate: float = 0.0,
    progress=None,
) -> DEMResult:
    """Dry a packing of shrinking beads and classify its cracking (NC, RC or IC).

    Parameters
    ----------
    S, Bi, delta_wet : float
        Shrink ratio (> 1), Biot number (labkit's public, the paper's, unless
        ``transport="continuum"``) and wet precompression.
    M : int
        Number of beads of the hexagonal disk (187: the paper's).
    F_fr : float
        Static friction threshold of a bead over ``2 pi gamma R_wet``.
    H : float
        Number of monolayers, for ``f = sqrt(M) F_fr / H`` (``eqn:f``).
    polydispersity : float
        Relative spread of the wet radii (0: identical beads).
    seed : int
        Seed of the random radii.
    packing : Packing, optional
        A packing to use instead (e.g. :func:`.packing.from_measured`); it is
        relaxed to the wet equilibrium first.
    transport : {"paper", "continuum"}
    dry_tol : float
        Stop when every bead's water content ``psi`` is below this.
    max_radius_change : float
        Largest relative change of a bead radius in one step (0.1 %).
    gap_tol : float
        Overstretch tolerance of the event detection, over ``delta_wet`` (1 %).
    ftol : float
        Relaxation tolerance over the bond-breaking force (1 %).
    n_frames : int
        Number of states saved in ``frames`` (about evenly spaced in psi_mean).
    hole_radius, hole_rate : float
        Interior drying through a hole in the top surface (sec:control): beads whose wet centre
        lies within ``hole_radius`` (over the wet packing radius) of the centre also evaporate
        as ``d psi / d tau_c = -hole_rate psi`` (``hole_rate`` in the continuum's units ``D/R^2``,
        the sink of :mod:`labkit.models.profiles`; with ``transport="paper"`` scaled by ``c_D``).
        ``Bi = 0`` seals the periphery.
    progress : callable, optional
        Called as ``progress(fraction_dried)`` after each step.
    """
    t_start = time.perf_counter()
    S = float(check_S(S))
    Bi = float(check_Bi(Bi))
    d_w = float(check_delta_wet(delta_wet))
    F_fr = float(checked("F_fr", F_fr, lo=0.0, fix="F_fr is the bead friction threshold over 2 pi gamma R_wet."))
    if transport not in ("paper", "continuum"):
        raise ParameterError(f"transport must be 'paper' or 'continuum', got {transport!r}.")
    if packing is None:
        packing = polydisperse_disk(M, delta_wet=d_w, polydispersity=polydispersity, seed=seed)
    pos = packing.positions.astype(float).copy()
    r_wet = packing.radii.astype(float).copy()
    bonds = packing.bonds.astype(np.int64)
    M = len(r_wet)
    if len(bonds) == 0:
        raise ParameterError("the packing has no bonds: beads must touch at the wet state.")
    w = r_wet**3
    e_dry = float(eps_dry(S, d_w))
    Kw = float(k_hat_wet(d_w))
    v_dry = S**-3.0
    intact = np.ones(len(bonds), np.uint8)
    mech = _Mechanics(F_fr, ftol, gap_tol * d_w, max_relax_iter)

    def props(v):
        R = r_wet * np.cbrt(v)
        K = Kw * v**-2.25                                                # eqn:Khat
        dij = 0.5 * d_w * (v[bonds[:, 0]] ** 2.25 + v[bonds[:, 1]] ** 2.25)  # eqn:dimensionaldelta
        return R, K, dij

    v = np.ones(M)
    R, K, dij = props(v)
    mech.relax(pos, R, K, bonds, intact, dij)                           # wet equilibrium
    l_bond = np.hypot(*(pos[bonds[:, 0]] - pos[bonds[:, 1]]).T)
    cell = math.sqrt(3.0) / 2.0 * float(np.mean(l_bond)) ** 2
    rho = math.sqrt(M * cell / math.pi)                                  # area-equivalent radius
    omega0 = _exposure(pos, R)
    edge = omega0 > 1e-9
    if transport == "continuum":
        g_cont = rho**2 * (2.0 / 3.0) / l_bond**2                       # hexagonal-lattice Laplacian
        # evaporation per unit exposure: 2 M Bi psi(1) in all through the outer edge; normalised by
        # the current exposure of the wet packing's edge beads (which grows a little as they
        # shrink), so that beads exposed later (crack faces) add to it
        evap_coef = 2.0 * float(np.sum(w))                               # see docs/physics.md 10
        # an edge bead's centre lies (rho - r_i)/rho inside r = 1: evaporate at the boundary value
        # psi_f = psi_i / (1 + Bi (rho - r_i)/rho), as a finite volume does (docs/physics.md 10)
        r_i = np.hypot(*(pos - pos.mean(axis=0)).T)
        edge_corr = np.where(edge, 1.0 / (1.0 + Bi * np.maximum(rho - r_i, 0.0) / rho), 1.0)
    f_param = float(friction_parameter(M, F_fr, H))
    hole_radius = float(checked("hole_radius", hole_radius, lo=0.0, hi=1.0, hi_open=True,
                                fix="The hole radius is a fraction of the wet packing radius, in [0, 1)."))
    hole_rate = float(checked("hole_rate", hole_rate, lo=0.0, fix="The hole's sink rate is >= 0 (units D/R^2)."))
    hole_k = np.zeros(M)
    if hole_radius > 0 and hole_rate > 0:
        from labkit.params import dem_diffusivity_factor

        c_D = float(dem_diffusivity_factor(d_w)) if transport == "paper" else 1.0
        under = np.hypot(*(pos - pos.mean(axis=0)).T) < hole_radius * rho
        hole_k = np.where(under, hole_rate * c_D * w, 0.0)            # w dv/dtau = -k (v - v_dry)

    rate = np.empty(M)
    g = np.empty(len(bonds))
    k = np.empty(M)
    bi, bj = bonds[:, 0], bonds[:, 1]

    def implicit_step(v, dtau):
        # backward Euler with the coefficients frozen at the start of the step:
        # (W + dtau A) v_new = W v + dtau k v_dry, A the weighted graph Laplacian plus diag(k);
        # the bond flows stay antisymmetric, so water is conserved to round-off
        rows = np.concatenate([bi, bj, bi, bj, np.arange(M)])
        cols = np.concatenate([bi, bj, bj, bi, np.arange(M)])
        vals = np.concatenate([g, g, -g, -g, k])
        A = sparse.csr_matrix((dtau * vals, (rows, cols)), shape=(M, M)) + sparse.diags(w)
        return np.maximum(spsolve(A.tocsc(), w * v + dtau * k * v_dry), v_dry)
    tau = 0.0
    R0_pack = _packing_radius(pos, R, d_w * v**2.25, edge)
    ts = {k: [] for k in ("tau", "packing_radius", "n_broken", "strain_energy", "psi_mean", "psi_min", "psi_max",
                          "water", "evaporated")}
    evaporated = 0.0
    frames = []
    breaks = []
    counters = {"steps": 0, "rejected_steps": 0, "cascade_breaks": 0}
    next_frame = 1.0

    def record(energy):
        psi = (v - v_dry) / (1 - v_dry)
        ts["tau"].append(tau)
        ts["packing_radius"].append(_packing_radius(pos, R, d_w * v**2.25, edge) / R0_pack)
        ts["n_broken"].append(int(np.sum(intact == 0)))
        ts["strain_energy"].append(energy)
        ts["psi_mean"].append(float(np.sum(w * psi) / np.sum(w)))
        ts["psi_min"].append(float(psi.min()))
        ts["psi_max"].append(float(psi.max()))
        ts["water"].append(float(np.sum(w * v)))          # bead water + solid, in V_wet
        ts["evaporated"].append(evaporated)

    def save_frame():
        frames.append({"tau": tau, "positions": pos.copy(), "radii": R.copy(),
                       "psi": (v - v_dry) / (1 - v_dry), "intact": intact.copy()})

    mech.relax(pos, R, K, bonds, intact, dij)
    record(kernels.strain_energy(pos, R, K, mech.pairs, bonds, intact, dij))
    save_frame()
    dtau = None
    stranded = np.zeros(M, bool)
    sight = _Sight()
    n_broken_seen = -1
    for _step in range(max_steps):
        psi = (v - v_dry) / (1 - v_dry)
        if psi.max() < dry_tol:
            break
        omega = sight.exposure(pos, R)
        # beads cut off by broken bonds and hidden from the air cannot dry (no vapour
        # transport, sec:transport): drying ends when every bead that can dry is dry
        live = intact == 1
        if int(M - live.sum()) != n_broken_seen:                         # components change only on breaks
            n_broken_seen = int(M - live.sum())
            graph = sparse.csr_matrix((np.ones(int(live.sum())), (bi[live], bj[live])), shape=(M, M))
            _, comp = connected_components(graph, directed=False)
        drains = np.zeros(comp.max() + 1, bool)
        drains[comp[(omega > 0) | (hole_k > 0)]] = True                  # open to the air: rim or hole
        stranded = ~drains[comp]
        if np.all(psi[~stranded] < dry_tol):
            break
        if transport == "paper":
            kernels.coefficients_paper(v, R, bonds, intact, omega, S, d_w, Bi, rho, e_dry, g, k)
        else:
            g[:] = np.where(intact == 1, g_cont, 0.0)
            k[:] = evap_coef / float(np.sum(omega[edge])) * Bi * omega * edge_corr  # eqn:bc
        k += hole_k
        kernels.rates(v, w, bonds, g, k, v_dry, rate)
        with np.errstate(divide="ignore"):
            # dR/R = dv/(3v): at most max_radius_change per step (sec:algorithm step 1)
            cap = float(np.min(np.where(rate != 0, 3.0 * max_radius_change * v / np.abs(rate), np.inf)))
        dtau = cap if dtau is None else min(2.0 * dtau, cap)
        saved = pos.copy()
        while True:
            v_new = implicit_step(v, dtau)
            R, K, dij = props(v_new)
            status, _fmax, _ = mech.relax(pos, R, K, bonds, intact, dij)
            if status == kernels.OVERSTRETCHED and dtau > 1e-14:
                counters["rejected_steps"] += 1
                pos[:] = saved
                dtau *= 0.5
                continue
            break
        evaporated += dtau * float(np.sum(k * (v_new - v_dry)))           # eqn:volchange
        v = v_new
        tau += dtau
        counters["steps"] += 1
        gaps = np.empty(len(bonds))
        first = True
        while kernels.bond_gaps(pos, R, bonds, intact, gaps) > 0.0:
            hit = np.flatnonzero(gaps > 0.0)
            for b in hit:
                breaks.append((tau, int(b), float(gaps[b]) / d_w, not first))
            counters["cascade_breaks"] += 0 if first else len(hit)
            intact[hit] = 0
            first = False
            mech.relax(pos, R, K, bonds, intact, dij)
        record(kernels.strain_energy(pos, R, K, mech.pairs, bonds, intact, dij))
        if ts["psi_mean"][-1] <= next_frame - 1.0 / n_frames:
            next_frame = ts["psi_mean"][-1]
            save_frame()
        if progress is not None:
            progress(1.0 - float(psi.max()))
    save_frame()
    counters["stranded_beads"] = int(stranded.sum())
    counters["relax_iterations"] = mech.iterations
    counters["relax_not_converged"] = mech.not_converged
    series = {k: np.asarray(x) for k, x in ts.items()}
    broken_tau = [b[0] for b in breaks]
    regime, info = classify(len(bonds), broken_tau, series["tau"], series["strain_energy"], pos, bonds)
    inputs = dict(S=S, Bi=Bi, delta_wet=d_w, M=M, F_fr=F_fr, H=H, polydispersity=polydispersity, seed=seed,
                  hole_radius=hole_radius, hole_rate=hole_rate,
                  transport=transport, dry_tol=dry_tol, max_radius_change=max_radius_change, gap_tol=gap_tol,
                  ftol=ftol, rho=rho, n_edge=int(edge.sum()),
                  edge_exposure=float(np.sum(omega0)) * float(np.mean(l_bond)) / (2 * math.pi * rho))
    return DEMResult(
        regime=regime, n_bonds=len(bonds), n_broken=int(np.sum(intact == 0)), tau_end=tau,
        wall_s=time.perf_counter() - t_start, inputs=inputs, f=f_param, classification=info,
        timeseries=series, frames=frames, breaks=breaks, bonds=bonds, counters=counters,
    )
