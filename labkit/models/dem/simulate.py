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

from labkit._validate import checked
from labkit.errors import ParameterError
from labkit.models.dem.classify import CLASSIFICATIONS, classify_closure, classify_paper
from labkit.models.dem.packing import Packing, polydisperse_disk
from labkit.models.dem.state import DryingState
from labkit.params import check_Bi, check_delta_wet, check_S, friction_parameter

__all__ = ["DEMResult", "simulate"]


@dataclass
class DEMResult:
    """Outcome of :func:`simulate`.

    ``timeseries`` holds one entry per accepted step: ``tau``, ``packing_radius``
    (over its wet value), ``n_broken``, ``strain_energy``, ``psi_mean``,
    ``psi_min``, ``psi_max``, ``water`` (sum of bead volumes over ``V_wet``) and
    ``evaporated`` (cumulative, same unit). ``frames`` holds saved states (``tau``,
    ``positions`` (M, 2), ``radii`` (M,), ``psi`` (M,), ``intact`` (B,)).
    ``breaks`` lists every bond break as ``(tau, bond index, overstretch, cascade)``.
    ``regime`` is the regime of the rule ``rule`` (``"closure"`` or ``"paper"``);
    ``regime_closure`` and ``regime_paper`` are both rules' (:mod:`.classify`), and
    ``classification`` holds every quantity they used.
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
    regime_closure: str = ""
    regime_paper: str = ""
    rule: str = "closure"

    def summary(self) -> dict:
        out = {
            "regime": self.regime, "classification": self.rule, "regime_closure": self.regime_closure,
            "regime_paper": self.regime_paper, "n_bonds": self.n_bonds, "n_broken": self.n_broken,
            "tau_end": self.tau_end, "wall_s": self.wall_s, "f": self.f,
            **{f"class_{k}": v for k, v in self.classification.items()},
            "inputs": self.inputs, "counters": self.counters,
        }
        return out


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
    classification: str = "closure",
    relaxation: str = "fire",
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
    classification : {"closure", "paper"}
        The rule that sets ``regime`` (:mod:`.classify`); both are always computed and reported
        (``regime_closure``, ``regime_paper``).
    relaxation : {"fire", "fast"}
        Quasi-static solver: ``"fire"`` (FIRE, each relaxation starting at a tenth of its
        largest time step, as before) or ``"fast"`` (FIRE from its largest time step with
        cheaper kernels, one relaxation per two transport steps, each started half the last
        relaxation's displacement ahead, conjugate-gradient transport solves and the exposure
        reused where no shadow has turned by 0.005 rad: 5-6 times faster at M = 187-1000, the
        same bond breaks in the same order on the Fig. 4 runs tested, break times within 3 %
        and final positions within 0.01 ``R_wet``; docs/physics.md 21 and 24).

    Returns
    -------
    DEMResult
        The regime, the time series, saved frames, bond breaks and counters.

    Raises
    ------
    ParameterError
        An input out of range (``S <= 1``, ``Bi < 0``, ``delta_wet`` outside (0, 2), ``F_fr < 0``,
        an unknown ``transport`` or ``classification``, a hole outside the packing), or a
        packing without bonds.

    References
    ----------
    Cho et al., Soft Matter 2019, ``sec:algorithm``, ``sec:demcracking``, ``eqn:f``.

    Examples
    --------
    >>> r = simulate(1.4, 0.3, 0.22, M=19, n_frames=2)
    >>> r.regime, r.n_broken, r.regime_paper
    ('NC', 0, 'NC')
    """
    t_start = time.perf_counter()
    S = float(check_S(S))
    Bi = float(check_Bi(Bi))
    d_w = float(check_delta_wet(delta_wet))
    F_fr = float(checked("F_fr", F_fr, lo=0.0, fix="F_fr is the bead friction threshold over 2 pi gamma R_wet."))
    if transport not in ("paper", "continuum"):
        raise ParameterError(f"transport must be 'paper' or 'continuum', got {transport!r}.")
    if classification not in CLASSIFICATIONS:
        raise ParameterError(f"classification must be 'closure' or 'paper', got {classification!r}.")
    hole_radius = float(checked("hole_radius", hole_radius, lo=0.0, hi=1.0, hi_open=True,
                                fix="The hole radius is a fraction of the wet packing radius, in [0, 1)."))
    hole_rate = float(checked("hole_rate", hole_rate, lo=0.0, fix="The hole's sink rate is >= 0 (units D/R^2)."))
    if packing is None:
        packing = polydisperse_disk(M, delta_wet=d_w, polydispersity=polydispersity, seed=seed)
    st = DryingState(S, Bi, d_w, packing=packing, F_fr=F_fr, transport=transport, gap_tol=gap_tol, ftol=ftol,
                     max_relax_iter=max_relax_iter, hole_radius=hole_radius, hole_rate=hole_rate,
                     max_radius_change=max_radius_change, n_frames=n_frames, relaxation=relaxation)
    for _step in range(max_steps):                                       # sec:algorithm
        if st.dried(dry_tol):
            break
        psi_max = float(st.psi.max())
        st.step()
        st.break_bonds()
        st.record()
        if progress is not None:
            progress(1.0 - psi_max)
    st.save_frame()
    return _result(st, classification, t_start, dict(
        S=S, Bi=Bi, delta_wet=d_w, M=st.M, F_fr=F_fr, H=H, polydispersity=polydispersity, seed=seed,
        hole_radius=hole_radius, hole_rate=hole_rate, transport=transport, dry_tol=dry_tol,
        max_radius_change=max_radius_change, gap_tol=gap_tol, ftol=ftol, relaxation=relaxation))


def _result(st: DryingState, classification: str, t_start: float, inputs: dict) -> DEMResult:
    """Classify the final state of a run (both rules) and pack the outcome."""
    counters = dict(st.counters, stranded_beads=int(st.stranded.sum()), relax_iterations=st.mech.iterations,
                    relax_not_converged=st.mech.not_converged)
    series = {k: np.asarray(x) for k, x in st.series.items()}
    bonds, intact = st.bonds, st.intact
    broken_tau = [b[0] for b in st.breaks]
    regime_paper, info = classify_paper(len(bonds), broken_tau, series["tau"], series["strain_energy"], st.pos, bonds)
    regime_closure, info_c = classify_closure(st.pos, st.R, bonds, intact == 1,
                                              contact_tol=inputs["gap_tol"] * inputs["delta_wet"])
    info.update({k: v for k, v in info_c.items() if k != "n_broken"})
    regime = regime_closure if classification == "closure" else regime_paper
    inputs = dict(inputs, rho=st.rho, n_edge=int(st.edge.sum()),
                  edge_exposure=float(np.sum(st.omega0)) * float(np.mean(st.l_bond)) / (2 * math.pi * st.rho))
    f_param = float(friction_parameter(st.M, inputs["F_fr"], inputs["H"]))   # eqn:f
    return DEMResult(
        regime=regime, n_bonds=len(bonds), n_broken=int(np.sum(intact == 0)), tau_end=st.tau,
        wall_s=time.perf_counter() - t_start, inputs=inputs, f=f_param, classification=info,
        timeseries=series, frames=st.frames, breaks=st.breaks, bonds=bonds, counters=counters,
        regime_closure=regime_closure, regime_paper=regime_paper, rule=classification,
    )
