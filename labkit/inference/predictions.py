"""Model predictions for an analysed experiment, as the report overlays them (Fig. 2, 3a, 5b-c).

Times. The DEM's time is ``tau = D_wet t / R_pack^2`` (the paper's, with ``R_pack``
the wet packing radius); a measured time ``t`` maps onto it with the protocol's
``D_wet`` and the measured ``R_pack``. The continuum curves are the DEM's
continuum limit (docs/physics.md section 10): the Bessel series and the numerical
model at ``Bi_c = K Bi`` and ``tau_c = c_D tau`` (`params.biot_dem_to_continuum`,
`params.tau_dem_to_continuum`), plotted against the same ``tau``.

The DEM's prediction of what the microscope sees (crack angle, intensity
gradient) comes from rendering its saved frames as a fluorescence stack
(`synth.render_dem_frames`: brightness ``1 / V_hat``) and measuring them with the
same code as the experiment (`measure.timelapse.measure_frame`). Its outline radius is what
a microscope sees: the outer edge of the edge beads. The DEM's own ``packing_radius``
uses their contact radius (``R - d_self / 2``) and falls more slowly; both are drawn.

The observed regime of an experiment (:func:`observed_regime`): NC if no crack wider than
the analysis' minimum opened; RC if the cracks closed again (the total angle fell
below a tenth of its maximum, ``measure.cracks.crack_events``); IC if they stayed open.

References
----------
Cho et al., Soft Matter 15, 4689 (2019): ``sec:scaling`` (``tau``), ``sec:DEM``,
``eqn:f``, ``sec:criteria`` (Fig. 2, 3a, 5b-c); docs/physics.md sections 10 and 15.

Examples
--------
>>> observed_regime({"crack_events": {"max_angle_deg": 12.0, "closure_time_s": 3600.0}})
('RC', 'cracks opened (up to 12.0 deg) and closed by t = 3600 s')
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["observed_regime", "dem_prediction", "dem_from_run", "continuum_prediction"]

#: Largest DEM packing a report runs (M = 400 takes about 10 s); larger packings keep their f.
DEM_MAX_BEADS = 400


def observed_regime(summary: dict) -> tuple[str, str]:
    """``(regime, reason)`` from a ``labkit analyze`` summary (see the module docstring).

    Parameters
    ----------
    summary : dict
        The ``summary`` of an analysis (``labkit.analyze(...).summary``); only
        ``summary["crack_events"]`` is read: ``max_angle_deg`` (the largest total
        crack angle, degrees; 0 or missing when no crack opened) and
        ``closure_time_s`` (s, ``None`` when the cracks stayed open).

    Returns
    -------
    regime : str
        ``"NC"``, ``"RC"`` or ``"IC"``.
    reason : str
        One sentence saying why.

    Raises
    ------
    TypeError, ValueError
        If ``summary["crack_events"]["max_angle_deg"]`` is not a number.

    References
    ----------
    Cho et al. (2019), ``sec:demcracking`` (the regimes), Fig. 2.

    Examples
    --------
    >>> observed_regime({"crack_events": {"max_angle_deg": 0.0}})[0]
    'NC'
    >>> observed_regime({"crack_events": {"max_angle_deg": 8.0, "closure_time_s": None}})
    ('IC', 'cracks opened (up to 8.0 deg) and stayed open')
    """
    if summary.get("observed_regime") in ("NC", "RC", "IC"):       # labkit analyze's own rule (docs/cracks.md)
        rule = summary.get("observed_regime_rule") or {}
        return summary["observed_regime"], str(rule.get("rule", "") if isinstance(rule, dict) else rule)
    ev = summary.get("crack_events") or {}
    if not ev.get("max_angle_deg"):
        return "NC", "no crack opened at the analysis ring"
    if ev.get("closure_time_s") is not None:
        return "RC", (f"cracks opened (up to {ev['max_angle_deg']:.1f} deg) and closed by "
                      f"t = {ev['closure_time_s']:.0f} s")
    return "IC", f"cracks opened (up to {ev['max_angle_deg']:.1f} deg) and stayed open"


def dem_prediction(state, *, seed: int = 0, n_frames: int = 24, render_shape=(220, 220), px_per_R=8.0,
                   analysis_options=None):
    """Run the DEM at a protocol's state and measure its rendered frames; a dict of arrays.

    Packings above :data:`DEM_MAX_BEADS` beads run at that size with the same
    ``f`` (``F_fr = f H / sqrt(M)``, ``eqn:f``); packings below 7 beads at 7.
    The frames are rendered as a fluorescence stack (brightness ``1 / V_hat``)
    and measured like an experiment.

    Parameters
    ----------
    state : labkit.params.StateVariables
        The state variables (``S``, ``Bi`` the paper's, ``delta_wet``, ``f``)
        and ``M``, ``H``.
    seed : int
        Seed of the DEM and of the rendering noise.
    n_frames : int
        Number of saved DEM frames (>= 2).
    render_shape : (int, int)
        Smallest rendered image shape ``(rows, cols)``, pixels; enlarged to hold the packing.
    px_per_R : float
        Pixels per wet bead radius in the rendering.
    analysis_options : labkit.measure.timelapse.AnalysisOptions, optional
        Options of the measurement; the defaults by default.

    Returns
    -------
    dict
        ``regime``, ``M``, ``F_fr``, ``n_broken``, ``n_bonds``, ``wall_s``
        (s), ``classification``; ``tau`` and ``packing_radius`` (over the wet
        radius, the edge beads' contact radius) of every DEM step; and per saved
        frame ``frame_tau``, ``crack_angle_deg`` (degrees),
        ``intensity_gradient`` (edge / centre - 1) and ``radius_measured`` (the
        outline radius over the first frame's).

    Raises
    ------
    ParameterError
        If a state variable is out of the DEM's range.

    References
    ----------
    Cho et al. (2019), ``sec:DEM``, ``sec:algorithm``, ``eqn:f``; docs/physics.md section 15.

    Examples
    --------
    A small packing (the DEM runs at least 7 beads) at the friction of ``f``:

    >>> from labkit.params import StateVariables
    >>> st = StateVariables(S=1.4, Bi=20.0, delta_wet=0.22, f=0.05, M=3, F_fr_hat=0.03, H=1)
    >>> d = dem_prediction(st, n_frames=4)
    >>> d["M"], bool(abs(d["F_fr"] - 0.05 / np.sqrt(7)) < 1e-15), float(d["radius_measured"][0])
    (7, True, 1.0)
    >>> bool(d["packing_radius"][-1] < d["packing_radius"][0])  # the packing shrank
    True
    """
    from labkit.models.dem.simulate import simulate

    M = int(min(max(round(state.M), 7), DEM_MAX_BEADS))
    F_fr = state.f * state.H / math.sqrt(M)                             # eqn:f at the DEM's size
    r = simulate(state.S, state.Bi, state.delta_wet, M=M, F_fr=F_fr, H=state.H, seed=seed, n_frames=n_frames)
    meas = _measure_frames(r.frames, state.S, M, seed=seed, px_per_R=px_per_R, render_shape=render_shape,
                           analysis_options=analysis_options)
    return {"regime": r.regime, "M": M, "F_fr": F_fr, "n_broken": r.n_broken, "n_bonds": r.n_bonds,
            "wall_s": r.wall_s, "tau": np.asarray(r.timeseries["tau"]),
            "packing_radius": np.asarray(r.timeseries["packing_radius"]), **meas, "classification": r.classification}


def _measure_frames(frames, S, M, *, seed, px_per_R, render_shape, analysis_options):
    """Render DEM frames as a fluorescence stack and measure them like an experiment."""
    from labkit.measure.timelapse import AnalysisOptions, measure_frame
    from labkit.synth import render_dem_frames

    side = int(2.4 * math.sqrt(M) * px_per_R) + 20
    shape = (max(render_shape[0], side), max(render_shape[1], side))
    imgs, _ = render_dem_frames(frames, S=S, shape=shape, px_per_R=px_per_R, photons=300, read_noise=0.01,
                                seed=seed + 7)
    opts = analysis_options or AnalysisOptions()
    meas = [measure_frame(im, k, opts) for k, im in enumerate(imgs)]
    return {"frame_tau": np.array([f["tau"] for f in frames]),
            "crack_angle_deg": np.array([m.crack_angle_deg for m in meas], float),
            "intensity_gradient": np.array([m.intensity_gradient for m in meas], float),
            "radius_measured": np.array([m.radius_px for m in meas], float) / meas[0].radius_px}


def dem_from_run(run_dir, state, *, analysis_options=None, px_per_R=8.0, render_shape=(220, 220), tol=1e-6):
    """The same as :func:`dem_prediction` from a ``labkit simulate`` folder.

    The folder holds ``summary.json``, ``timeseries.csv`` and ``trajectory.npz``;
    its inputs must be the state's (``S``, ``Bi``, ``delta_wet``, ``f`` within
    ``tol`` relative).

    Parameters
    ----------
    run_dir : str or pathlib.Path
        The folder written by ``labkit simulate`` (``labkit.simulate(...).write(run_dir)``).
    state : labkit.params.StateVariables
        The experiment's state variables.
    analysis_options : labkit.measure.timelapse.AnalysisOptions, optional
        Options of the measurement of the rendered frames.
    px_per_R : float
        Pixels per wet bead radius in the rendering.
    render_shape : (int, int)
        Smallest rendered image shape ``(rows, cols)``, pixels.
    tol : float
        Relative tolerance of the comparison of the inputs.

    Returns
    -------
    dict
        The keys of :func:`dem_prediction` (without ``classification``) and
        ``source``, the folder.

    Raises
    ------
    InputFileError
        If the folder is not a ``labkit simulate`` folder.
    ParameterError
        If the run's inputs differ from the state's.

    References
    ----------
    Cho et al. (2019), ``sec:DEM``, ``eqn:f``.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import labkit
    >>> from labkit.params import StateVariables
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     run = labkit.simulate(1.4, 20.0, 0.22, M=7, F_fr=0.02, n_frames=4).write(Path(tmp) / "run")
    ...     f = 0.02 * np.sqrt(7)                                    # eqn:f with H = 1
    ...     same = StateVariables(S=1.4, Bi=20.0, delta_wet=0.22, f=f, M=7, F_fr_hat=0.02, H=1)
    ...     d = dem_from_run(run, same)
    ...     try:
    ...         dem_from_run(run, StateVariables(S=1.5, Bi=20.0, delta_wet=0.22, f=f, M=7, F_fr_hat=0.02, H=1))
    ...     except labkit.errors.ParameterError as exc:
    ...         print(str(exc).split("(")[1].split(":")[0])
    S
    >>> d["M"], float(d["radius_measured"][0])
    (7, 1.0)
    """
    import json
    from pathlib import Path

    import pandas as pd

    from labkit.errors import InputFileError, ParameterError

    d = Path(run_dir)
    try:
        summ = json.loads((d / "summary.json").read_text())
        ts = pd.read_csv(d / "timeseries.csv")
        tr = np.load(d / "trajectory.npz")
        frames = [{"tau": float(t), "positions": p, "radii": r, "psi": q}
                  for t, p, r, q in zip(tr["tau"], tr["positions"], tr["radii"], tr["psi"], strict=True)]
    except (OSError, ValueError, KeyError) as exc:
        raise InputFileError(f"{d} is not a labkit simulate folder (summary.json, timeseries.csv, trajectory.npz): "
                             f"{exc}.") from None
    inp = summ["inputs"]
    mine = {"S": state.S, "Bi": state.Bi, "delta_wet": state.delta_wet, "f": state.f}
    theirs = {"S": inp["S"], "Bi": inp["Bi"], "delta_wet": inp["delta_wet"], "f": summ["f"]}
    off = [k for k in mine if abs(theirs[k] - mine[k]) > tol * max(abs(mine[k]), 1e-12)]
    if off:
        raise ParameterError(f"the DEM run in {d} has other inputs than the experiment ({', '.join(off)}: "
                             + ", ".join(f"{k} {theirs[k]:.6g} vs {mine[k]:.6g}" for k in off)
                             + "); run labkit simulate at the protocol's state or leave --dem out.")
    meas = _measure_frames(frames, state.S, int(inp["M"]), seed=int(inp.get("seed", 0)), px_per_R=px_per_R,
                           render_shape=render_shape, analysis_options=analysis_options)
    return {"regime": summ["regime"], "M": int(inp["M"]), "F_fr": float(inp["F_fr"]), "n_broken": summ["n_broken"],
            "n_bonds": summ["n_bonds"], "wall_s": summ["wall_s"], "tau": ts["tau"].to_numpy(float),
            "packing_radius": ts["packing_radius"].to_numpy(float), **meas, "source": str(d)}


def continuum_prediction(state, tau):
    """Packing radius over its wet value of the DEM's continuum limit at the paper's ``tau``.

    The Bessel series (``eqn:analyticalur``) and the numerical continuum model
    (:func:`labkit.models.fullcontinuum.fig3a_curves`) at ``Bi_c = K Bi`` and
    ``tau_c = c_D tau`` (:func:`labkit.params.biot_dem_to_continuum`,
    :func:`labkit.params.tau_dem_to_continuum`; docs/physics.md section 10).

    Parameters
    ----------
    state : labkit.params.StateVariables
        The state variables (``S``, ``Bi`` the paper's, ``delta_wet``).
    tau : (T,) array_like
        The paper's Fourier numbers ``D_wet t / R_pack^2`` (nondimensional), >= 0.

    Returns
    -------
    dict
        ``tau`` ``(T,)``; ``Bi_c``, the continuum Biot number; ``series``,
        ``gold`` (the numerical model with ``D ~ V^-7/4``) and ``purple`` (with
        the nonlinear shrinkage strain ``eqn:actualshrinkagestrain``), each
        ``(T,)``, the packing radius over its wet value.

    Raises
    ------
    ParameterError
        If a state variable is out of range.

    References
    ----------
    Cho et al. (2019), ``eqn:analyticalur``, ``eqn:fullcontinuumappendix``,
    ``eqn:actualshrinkagestrain`` (Fig. 3a); docs/physics.md sections 9-10.

    Examples
    --------
    All three curves end at the dry size ``1 + eps_dry`` (``eqn:edry``):

    >>> from labkit.params import StateVariables, eps_dry
    >>> st = StateVariables(S=1.4, Bi=20.0, delta_wet=0.22, f=0.05, M=187, F_fr_hat=0.004, H=1)
    >>> c = continuum_prediction(st, [0.1, 100.0])
    >>> dry = 1 + eps_dry(1.4, 0.22)
    >>> [bool(abs(c[k][-1] - dry) < 1e-6) for k in ("series", "gold", "purple")]  # 1e-6: solver tolerance
    [True, True, True]
    """
    from labkit.models.fullcontinuum import fig3a_curves
    from labkit.params import biot_dem_to_continuum, tau_dem_to_continuum

    Bi_c = float(biot_dem_to_continuum(state.Bi, state.S, state.delta_wet))
    tau_c = np.asarray(tau_dem_to_continuum(np.asarray(tau, float), state.delta_wet))
    cur = fig3a_curves(np.maximum(tau_c, 1e-6), Bi=Bi_c, S=state.S, delta_wet=state.delta_wet, n_cells=120)
    return {"tau": np.asarray(tau, float), "Bi_c": Bi_c, **{k: cur[k] for k in ("series", "gold", "purple")}}
