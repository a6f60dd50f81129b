"""``labkit.simulate``: dry a packing in the discrete-element model (what ``labkit simulate`` does)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from labkit.workflows._base import Result, save_figure, version, write_csv, write_json

__all__ = ["DemRun", "simulate", "MAX_BEADS"]

#: The largest packing a run accepts: beyond it a run takes hours on a workstation.
MAX_BEADS = 20_000


@dataclass(frozen=True)
class DemRun(Result):
    """A DEM run: its regime, summary, time series and saved frames as arrays.

    Attributes
    ----------
    regime : str
        ``"NC"``, ``"RC"`` or ``"IC"``.
    summary : dict
        Inputs, regime, bond counts and every quantity the classification used
        (``summary.json``), with ``predicted_regime`` (the criteria at the same
        state, paper transport only).
    timeseries : pandas.DataFrame
        One row per accepted step: ``tau``, ``packing_radius`` (over its wet
        value), ``n_broken``, ``strain_energy``, water content statistics.
    frames : dict of ndarray
        ``tau`` (T,), ``positions`` (T, M, 2) and ``radii`` (T, M) over the wet
        bead radius, ``psi`` (T, M), ``intact`` (T, B) bonds.
    bonds : (B, 2) ndarray
        The bead pairs of the bonds.
    result : DEMResult
        The model's own result (:func:`labkit.models.dem.simulate.simulate`).
    """

    regime: str
    summary: dict
    timeseries: object
    frames: dict
    bonds: object
    S: float
    result: object = field(repr=False, compare=False, default=None)

    def frame_list(self) -> list:
        """The saved frames as a list of dicts (``tau``, ``positions``, ``radii``, ``psi``, ``intact``)."""
        f = self.frames
        return [{k: (float(f[k][i]) if k == "tau" else f[k][i]) for k in f} for i in range(len(f["tau"]))]

    def plot_montage(self, n: int = 8):
        """``n`` saved frames with the beads coloured by their water content, a matplotlib Figure."""
        from labkit.plot import dem_render

        i = self.summary["inputs"]
        title = (f"S={i['S']:g} Bi={i['Bi']:g} delta_wet={i['delta_wet']:g} M={i['M']} F_fr={i['F_fr']:g}: "
                 f"{self.regime}")
        return dem_render.montage(self.frame_list(), S=self.S, n=n, title=title)

    def write(self, out, *, overwrite: bool = False, movie: bool = False) -> Path:
        """Write ``summary.json``, ``timeseries.csv``, ``trajectory.npz`` (and with ``movie`` the montage
        and GIF) into the folder ``out``, replacing it as a whole (see :meth:`Result.write`)."""
        from labkit._atomic import atomic_folder

        with atomic_folder(out, overwrite=overwrite) as tmp:
            self._write_into(tmp, movie=movie)
        return Path(out)

    def _write_into(self, folder: Path, movie: bool = False) -> None:
        import numpy as np

        write_json(folder / "summary.json", self.summary)
        write_csv(folder / "timeseries.csv", self.timeseries)
        with open(folder / "trajectory.npz", "wb") as fh:
            np.savez_compressed(fh, **self.frames, bonds=self.bonds, S=self.S)
        if movie:
            from labkit.plot import dem_render

            save_figure(self.plot_montage(), folder / "montage.png")
            dem_render.movie(self.frame_list(), folder / "movie.gif", S=self.S, title=self.regime)


def simulate(S, Bi, delta_wet, *, M=187, F_fr=0.0, H=1.0, polydispersity=0.0, seed=0, transport="paper",
             n_frames=60, hole_radius=0.0, hole_rate=0.0, classification="closure", relaxation="fire",
             progress=None) -> DemRun:
    """Dry a packing of shrinking beads in the DEM and classify its cracking (NC, RC or IC).

    Parameters
    ----------
    S, Bi, delta_wet : float
        Shrink ratio R_wet / R_dry (> 1, eqn:S), Biot number (the paper's,
        unless ``transport="continuum"``) and wet precompression over the bead
        radius (eqn:deltawet), in (0, 2).
    M : int
        Number of beads of the hexagonal disk (187: the paper's).
    F_fr : float
        Bead friction threshold over 2 pi gamma R_wet (eqn:Ffrhat).
    H : float
        Number of monolayers, for the friction parameter f = sqrt(M) F_fr / H (eqn:f).
    polydispersity : float
        Relative spread of the wet radii (0 to 0.5); ``seed`` draws them.
    transport : {"paper", "continuum"}
        The paper's laws as written, or Bi and tau as in the continuum model.
    n_frames : int
        Number of saved frames (>= 2).
    hole_radius, hole_rate : float
        Interior drying through a hole over the centre (docs/control.md).
    classification : {"closure", "paper"}
        The rule that sets ``regime``: by closure (clusters and broken pairs still
        open at the end, docs/physics.md 17) or the paper's literal rule; both are
        in the summary (``regime_closure``, ``regime_paper``).
    relaxation : {"fire", "fast"}
        FIRE as published, or the fast quasi-static solver (docs/physics.md 21, 24:
        the same bond breaks in the same order on the Fig. 4 runs tested, about
        5 times faster).
    progress : callable, optional
        Called with the fraction done, 0 to 1.

    Returns
    -------
    DemRun

    Raises
    ------
    ParameterError
        An input out of range.

    Examples
    --------
    >>> import labkit
    >>> run = labkit.simulate(1.4, 0.3, 0.22, M=37, F_fr=0.003, n_frames=5)
    >>> run.regime, run.frames["positions"].shape[1:]
    ('NC', (37, 2))
    """
    import numpy as np
    import pandas as pd

    from labkit.errors import ParameterError
    from labkit.models import criteria
    from labkit.models.dem.simulate import simulate as run_dem

    if not (isinstance(M, int | np.integer) and 1 <= M <= MAX_BEADS):
        raise ParameterError(f"M must be a whole number of beads from 1 to {MAX_BEADS}, got {M!r}: M = 5000 takes "
                             "about 10 min on 2 cores and the cost grows as M^1.5 (docs/benchmarks.md).")
    if not math.isfinite(Bi):
        raise ParameterError(f"Bi must be finite for the DEM, got {Bi!r}: an infinite Biot number dries the rim "
                             "instantly; give a large finite value, e.g. 1e4.")
    if not (isinstance(n_frames, int | np.integer) and n_frames >= 2):
        raise ParameterError(f"n_frames must be a whole number >= 2, got {n_frames!r}.")
    res = run_dem(S, Bi, delta_wet, M=int(M), F_fr=F_fr, H=H, polydispersity=polydispersity, seed=seed,
                  hole_radius=hole_radius, hole_rate=hole_rate, transport=transport, n_frames=int(n_frames),
                  classification=classification, relaxation=relaxation, progress=progress)
    summary = res.summary()
    summary["labkit_version"] = version()
    if transport == "paper":
        summary["predicted_regime"] = criteria.predict_regime(S, Bi, delta_wet, res.f)
    fr = res.frames
    frames = {"tau": np.array([f["tau"] for f in fr]), "positions": np.stack([f["positions"] for f in fr]),
              "radii": np.stack([f["radii"] for f in fr]), "psi": np.stack([f["psi"] for f in fr]),
              "intact": np.stack([f["intact"] for f in fr])}
    ts = pd.DataFrame({k: np.asarray(v, dtype=float) for k, v in res.timeseries.items()})
    return DemRun(res.regime, summary, ts, frames, res.bonds, float(S), res)
