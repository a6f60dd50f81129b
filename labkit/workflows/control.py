"""``labkit.control``: does a drying profile open or close a pre-cut crack? (what ``labkit control`` does)"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from labkit.workflows._base import Result, save_figure, version, write_csv, write_json

__all__ = ["ControlResult", "control"]


@dataclass(frozen=True)
class ControlResult(Result):
    """Finite elements on a pre-cracked disk under one drying profile.

    Attributes
    ----------
    summary : dict
        ``profile``, ``opening`` (the signed crack-mouth opening over R_pack at
        its largest magnitude: + opens, - closes), ``tau_at_opening``, rim hoop
        stresses and the inputs (``summary.json``).
    opening : pandas.DataFrame
        The opening and the rim hoop stresses at every time step (``opening.csv``).
    """

    summary: dict
    opening: object
    _disk: object = field(default=None, repr=False, compare=False)
    _psi: object = field(default=None, repr=False, compare=False)

    def plot_opening(self):
        """Crack-mouth opening and rim hoop stress against tau, a matplotlib Figure."""
        import matplotlib.pyplot as plt

        s, df = self.summary, self.opening
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(5.6, 5.0), sharex=True, constrained_layout=True)
        a1.plot(df["tau"], df["opening_mean"], "o-", ms=3)
        a1.axhline(0, color="k", lw=0.8)
        a1.set_ylabel("crack-mouth opening / R_pack\n(+ opens, - closes)")
        a1.set_title(f"{s['profile']} drying, Bi_c = {s['Bi_continuum']:.3g}, {s['slits']} slit(s) of "
                     f"{s['slit_length']:g} R", fontsize=9)
        a2.plot(df["tau"], df["rim_hoop_stress_max"], label="max")
        a2.plot(df["tau"], df["rim_hoop_stress_min"], label="min")
        a2.axhline(0, color="k", lw=0.8)
        a2.set_ylabel("rim hoop stress / E\n(away from the slits)")
        a2.set_xlabel(r"$\tau = D t / R^2$")
        a2.set_xscale("log")
        a2.legend(fontsize=7)
        return fig

    def plot_fields(self):
        """Water content, displacement and stresses at the time of the largest opening, a Figure."""
        from labkit.plot.fem import field_figure

        s = self.summary
        tau_k = s["tau_at_opening"]

        def psi_k(r, t):
            return self._psi(r, t, tau_k)

        u = self._disk.solve(psi_k, eps_dry=s["eps_dry"])
        return field_figure(self._disk, u, psi_k, eps_dry=s["eps_dry"],
                            title=f"{s['profile']} drying at tau = {tau_k:.3g}: opening {s['opening']:+.3g} R")

    def _write_into(self, folder: Path) -> None:
        write_csv(folder / "opening.csv", self.opening)
        save_figure(self.plot_opening(), folder / "opening.png")
        save_figure(self.plot_fields(), folder / "fields.png")
        write_json(folder / "summary.json", self.summary)


def _check(profile, hole_radius, hole_bi, slit_length, n_slits, S, delta_wet, Bi, Bi_c, tau_max, steps, n_mesh):
    """The inputs' ranges; returns (eps_dry, Bi_continuum)."""
    from labkit.errors import ParameterError
    from labkit.params import biot_dem_to_continuum, check_delta_wet, check_S, eps_dry

    check_S(S)
    check_delta_wet(delta_wet)
    if profile not in ("periphery", "interior", "hole"):
        raise ParameterError(f"profile must be 'periphery', 'interior' or 'hole', got {profile!r}.")
    if not (isinstance(n_slits, int) and 1 <= n_slits <= 12):
        raise ParameterError(f"n_slits must be 1 to 12, got {n_slits}.")
    if not (0 < slit_length < 1):
        raise ParameterError(f"slit_length must lie in (0, 1) over R_pack, got {slit_length}.")
    if not 2 <= steps <= 2000 or not (math.isfinite(tau_max) and tau_max > 1e-4):
        raise ParameterError(f"steps must be 2 to 2000 and tau_max finite and > 1e-4, got {steps}, {tau_max}.")
    for name, v in (("Bi", Bi), ("Bi_continuum", Bi_c), ("hole_bi", hole_bi)):
        if v is not None and not (math.isfinite(v) and v >= 0):
            raise ParameterError(f"{name} must be a finite number >= 0, got {v}.")
    if not 4 <= n_mesh <= 80:
        raise ParameterError(f"n_mesh must be 4 to 80 rings, got {n_mesh}.")
    if profile != "periphery" and not 0 < hole_radius < 1 - slit_length:
        raise ParameterError(f"hole_radius must lie in (0, 1 - slit length) = (0, {1 - slit_length:g}), "
                             f"got {hole_radius}.")
    e = float(eps_dry(S, delta_wet))
    if not e < 0:
        raise ParameterError(f"eps_dry(S={S}, delta_wet={delta_wet}) = {e:.3g} >= 0: the beads do not shrink past "
                             "their precompression (raise S or lower delta_wet); nothing can crack.")
    bi_c = float(Bi_c) if Bi_c is not None else float(biot_dem_to_continuum(Bi, S, delta_wet))
    if profile == "periphery" and not bi_c > 0:
        raise ParameterError("periphery drying needs Bi > 0 (the rim's mass-transfer coefficient).")
    if profile == "hole" and not bi_c > 0:
        raise ParameterError("profile 'hole' keeps the rim open and needs Bi > 0; use 'interior' for a sealed rim.")
    return e, bi_c


def control(*, profile="periphery", hole_radius=0.25, hole_bi=None, slit_length=0.2, n_slits=1, S=1.3,
            delta_wet=0.35, Bi=30.7, Bi_continuum=None, tau_max=3.0, steps=40, n_mesh=20,
            progress=None) -> ControlResult:
    """Finite elements on a pre-cracked disk: does a drying profile open or close the cracks (sec:control)?

    Parameters
    ----------
    profile : {"periphery", "interior", "hole"}
        periphery: drying at the rim; interior: only through a hole over the
        centre (rim sealed); hole: both.
    hole_radius : float
        Hole radius over R_pack.
    hole_bi : float, optional
        Sink rate under the hole, in D/R^2 (default 2 Bi_c / a^2: as much water as the rim).
    slit_length : float
        Slit length over R_pack; ``n_slits`` equally spaced slits (1 to 12).
    S, delta_wet : float
        Shrink ratio (eqn:S) and wet precompression (eqn:deltawet).
    Bi : float
        Biot number (the paper's; converted to the continuum's, docs/physics.md 10),
        or ``Bi_continuum`` (h R / D) directly.
    tau_max, steps : float, int
        Last time tau = D t / R^2, and the number of log-spaced steps from 1e-4.
    n_mesh : int
        Mesh rings (4 to 80; finer: more).
    progress : callable, optional
        Called with 1 after each time step.

    Returns
    -------
    ControlResult

    Raises
    ------
    ParameterError
        An input out of range, or beads that do not shrink past their precompression.

    Examples
    --------
    >>> import labkit
    >>> c = labkit.control(profile="interior", hole_radius=0.25, steps=4, n_mesh=6)
    >>> c.summary["opens"]
    False
    """
    import numpy as np
    import pandas as pd

    from labkit.models import fem, profiles

    e, bi_c = _check(profile, hole_radius, hole_bi, slit_length, n_slits, S, delta_wet, Bi, Bi_continuum, tau_max,
                     steps, n_mesh)
    taus = np.geomspace(1e-4, tau_max, steps)
    slits = tuple(fem.Slit(360.0 * k / n_slits, slit_length) for k in range(n_slits))
    psi = profiles.make_profile(profile, Bi=bi_c, hole_radius=hole_radius, Bi_hole=hole_bi, taus=taus)
    disk = fem.PrecrackedDisk(slits, n=n_mesh)
    res = fem.run(disk, psi, taus, eps_dry=e, progress=(lambda k: progress(1)) if progress else None)
    op = res["opening"]
    mean_op = op.mean(axis=1)
    k = int(np.argmax(np.abs(mean_op)))
    summary = {"labkit_version": version(), "profile": profile, "opening": float(mean_op[k]),
               "tau_at_opening": float(taus[k]), "opens": bool(mean_op[k] > 0),
               "opening_per_slit": [float(v) for v in op[k]], "max_opening": float(mean_op.max()),
               "min_opening": float(mean_op.min()), "rim_hoop_stress_max": float(res["rim_hoop_max"].max()),
               "rim_hoop_stress_min": float(res["rim_hoop_min"].min()), "S": S, "delta_wet": delta_wet,
               "Bi": None if Bi_continuum is not None else Bi, "Bi_continuum": bi_c, "eps_dry": e,
               "slit_length": slit_length, "slits": n_slits, "hole_radius": None if profile == "periphery" else
               hole_radius, "hole_bi": None if profile == "periphery" else float(psi.q), "mesh_rings": n_mesh,
               "dofs": int(disk.basis.N), "units": "openings over R_pack; stresses over the effective modulus"}
    df = pd.DataFrame({"tau": taus, "opening_mean": mean_op,
                       **{f"opening_slit{j}": op[:, j] for j in range(op.shape[1])},
                       "rim_hoop_stress_max": res["rim_hoop_max"], "rim_hoop_stress_min": res["rim_hoop_min"]})
    return ControlResult(summary, df, disk, psi)
