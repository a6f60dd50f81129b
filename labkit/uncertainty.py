"""Regime predictions with uncertainty (Monte Carlo over a protocol's inputs) and inverse design.

`predict_mc` draws every uncertain input of a protocol (``{value, std}`` in the YAML,
or a preset's measured spread) and maps each draw to the state variables and the
regime (``eqn:Smin``, ``eqn:SIC``, ``eqn:BiRC``, ``eqn:BiIC`` through
:func:`labkit.models.criteria.predict_regime`). Positive quantities are drawn
log-normally with the given mean and standard deviation (so a D_wet of
(8.6 +- 6.2) x 1e-7 cm^2/s never goes negative); ``S`` as ``1 + X`` with ``X``
log-normal (mean ``S - 1``), and ``delta_wet`` log-normally and redrawn above 2.
It reports P(NC), P(RC), P(IC) and, for each uncertain input, the share of draws
whose regime changes when that input alone is held at its value (each input has
its own random stream, so the other inputs' draws stay the same; the inputs that
matter most come first), the total-variation change of (P_NC, P_RC, P_IC), the
probability of the nominal regime with that input exact, and Spearman's rank
correlation between the input and the regime (NC < RC < IC).

`solve_for` answers the inverse question: over a range of the packing radius or
of the drying rate, where does the nominal protocol fall in a chosen regime.

Both take a :class:`labkit.protocol.Protocol` (resolved here, with the
measurements passed as ``analysis=`` / ``beads=``) or a
:class:`labkit.protocol.ResolvedProtocol`; the measured uncertainties
(docs/physics.md 18) enter the draws like the protocol's.
"""

from __future__ import annotations

import numpy as np

from labkit.errors import ParameterError
from labkit.models import criteria
from labkit.params import biot_number, friction_parameter, monolayer_bead_count
from labkit.protocol import Protocol, ResolvedProtocol, protocol_doc

__all__ = ["draw", "state_from_inputs", "predict_mc", "solve_for", "SOLVABLE", "resolved"]

#: Inputs `solve_for` can scan, with default ranges.
SOLVABLE = {"packing_radius_um": (50.0, 5.0e4), "h_um_s": (1e-3, 1e2), "Bi": (1e-3, 1e4)}


def _lognormal(rng, mean, std, n):
    if std <= 0:
        return np.full(n, float(mean))
    s2 = np.log1p((std / mean) ** 2)
    return rng.lognormal(np.log(mean) - s2 / 2, np.sqrt(s2), n)


def draw(inputs: dict, n: int, seed: int = 0, fixed: tuple = ()) -> dict:
    """``n`` draws of each input ``name: (value, std)``; names in ``fixed`` stay at their value.

    Positive inputs are log-normal with the given mean and standard deviation;
    ``S`` is ``1 + X`` with ``X`` log-normal of mean ``S - 1``; ``delta_wet``
    draws at or above 2 are redrawn; an input of value 0 with a spread is
    ``|N(0, std)|``. Each input has its own random stream (seeded by ``seed``
    and its name), so fixing one leaves the others' draws unchanged.

    Parameters
    ----------
    inputs : dict
        ``{name: (value, std)}``, e.g. :meth:`labkit.protocol.ResolvedProtocol.uncertain_inputs`.
    n : int
        Number of draws.
    seed : int
        Seed of the random streams.
    fixed : tuple of str
        Names held at their value.

    Returns
    -------
    dict
        ``{name: (n,) ndarray}``.

    References
    ----------
    docs/physics.md 15.

    Examples
    --------
    >>> x = draw({"S": (1.3, 0.0), "Bi": (10.0, 2.0)}, 4, seed=1)
    >>> x["S"].tolist(), bool((x["Bi"] > 0).all())
    ([1.3, 1.3, 1.3, 1.3], True)
    """
    import zlib

    out = {}
    for name in sorted(inputs):
        # one stream per input (seeded by the name): fixing one input leaves the others' draws as they were
        rng = np.random.default_rng([int(seed), zlib.crc32(name.encode())])
        v, sd = inputs[name]
        sd = 0.0 if name in fixed else sd
        if name == "S":
            x = 1.0 + _lognormal(rng, v - 1.0, sd, n)
        elif name == "delta_wet":
            x = _lognormal(rng, v, sd, n)
            for _ in range(100):                                     # redraw the few above 2
                bad = x >= 2.0
                if not bad.any():
                    break
                x[bad] = _lognormal(rng, v, sd, int(bad.sum()))
            x = np.minimum(x, 1.999)
        elif v == 0:
            x = np.zeros(n) if sd == 0 else np.abs(rng.normal(0.0, sd, n))
        else:
            x = _lognormal(rng, v, sd, n)
        out[name] = x
    return out


@protocol_doc
def resolved(proto, *, packing_radius_um=None, analysis=None, beads=None) -> ResolvedProtocol:
    """A :class:`~labkit.protocol.ResolvedProtocol` of ``proto`` (itself when already resolved).

    {params: }
    proto : Protocol or ResolvedProtocol
        The experiment.
    {entries: packing_radius_um, analysis+beads}

    {returns: ResolvedProtocol}

    Raises
    ------
    ParameterError
        If measurements are given beside an already resolved protocol, or as
        :meth:`labkit.protocol.Protocol.resolve`.

    Examples
    --------
    >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f"},
    ...                              "geometry": {"packing_radius_um": 800, "monolayers": 1},
    ...                              "drying": {"Bi": 12}})
    >>> resolved(p, packing_radius_um=900.0).packing_radius_um
    900.0
    """
    if isinstance(proto, ResolvedProtocol):
        if any(v is not None for v in (packing_radius_um, analysis, beads)):
            raise ParameterError("proto is already resolved: give packing_radius_um, analysis and beads to "
                                 "Protocol.resolve instead.")
        return proto
    if not isinstance(proto, Protocol):
        raise ParameterError(f"proto must be a labkit Protocol or ResolvedProtocol, got {type(proto).__name__}; "
                             "load one with labkit.protocol.load_protocol.")
    ov = None if packing_radius_um is None else {"packing_radius_um": packing_radius_um}
    return proto.resolve(analysis=analysis, beads=beads, overrides=ov)


def state_from_inputs(x: dict, proto) -> dict:
    """State variables ``S, Bi, delta_wet, f`` (arrays) from drawn inputs (see `draw`).

    Parameters
    ----------
    x : dict
        ``{name: (n,) ndarray}`` of the inputs of ``proto`` (as `draw` returns them).
    proto : Protocol or ResolvedProtocol
        The experiment (its bead count, monolayers and air-flow calibration).

    Returns
    -------
    dict
        ``{"S", "Bi", "delta_wet", "f"}``, each an ``(n,)`` ndarray.

    References
    ----------
    Cho et al. (2019), ``eqn:bc``, ``eqn:f``; docs/physics.md 8, 10, 15.

    Examples
    --------
    >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f"},
    ...                              "geometry": {"packing_radius_um": 856, "monolayers": 1, "M": 187},
    ...                              "drying": {"Bi": 20}, "substrate": {"F_fr_hat": 0.003}})
    >>> r = p.resolve()
    >>> s = state_from_inputs({k: np.array([v]) for k, (v, _) in r.inputs.items()}, r)
    >>> round(float(s["f"][0]), 4)
    0.041
    """
    r = resolved(proto)
    S, d = x["S"], x["delta_wet"]
    if "Bi" in x:
        Bi = x["Bi"]
    else:
        if "h_um_s" in x:
            h = x["h_um_s"]
        else:                                                        # draws beyond the calibration: its ends
            cal = r.air_flow_calibration
            h = cal.h_at(np.clip(x["flow_ml_min"], cal.flow_ml_min[0], cal.flow_ml_min[-1]))
        with np.errstate(invalid="ignore", divide="ignore"):
            Bi = np.asarray(biot_number(h, x["packing_radius_um"], x["D_wet_cm2_s"], S, d), float)
        # the DEM Biot number is undefined where eps_dry >= 0 (S barely above 1: the precompression
        # relaxes faster than the radius shrinks, docs/physics.md); such draws lie below S_NC, NC
        # whatever Bi is, and get Bi = 0
        Bi = np.where(np.isfinite(Bi) & (Bi >= 0), Bi, 0.0)
    M = (np.full_like(np.asarray(S, float), r.M) if r.M is not None
         else monolayer_bead_count(x["packing_radius_um"], x["R_wet_um"]))
    f = friction_parameter(M, x["F_fr_hat"], r.H)                                    # eqn:f
    return {"S": np.asarray(S, float), "Bi": np.asarray(Bi, float), "delta_wet": np.asarray(d, float),
            "f": np.asarray(f, float)}


def _probs(regimes):
    return {r: float(np.mean(regimes == r)) for r in criteria.REGIMES}


def predict_mc(proto, *, n: int | None = None, seed: int | None = None, packing_radius_um: float | None = None,
               analysis=None, beads=None) -> dict:
    """Monte Carlo regime probabilities of a protocol (see the module docstring).

    Parameters
    ----------
    proto : Protocol or ResolvedProtocol
        The experiment.
    n : int, optional
        Number of draws, 100 to 1e6 (default: the protocol's ``uncertainty.samples``).
    seed : int, optional
        Seed (default: the protocol's ``uncertainty.seed``).
    packing_radius_um : float, optional
        A wet packing radius (um) that replaces the protocol's (exact).
    analysis, beads : dict, str or path-like, optional
        Summaries of ``labkit analyze`` and ``labkit beads`` for the protocol's
        ``from_analysis`` / ``from_beads`` fields.

    Returns
    -------
    dict
        ``point`` (the criteria at the nominal values), ``n``, ``seed``, ``P``
        (``{NC, RC, IC}``), ``sensitivity`` (one entry per uncertain input, most
        influential first), ``state_ci95`` (2.5, 50 and 97.5 percentiles of S, Bi,
        delta_wet, f), ``inputs`` (``{name: {value, std}}``), ``provenance``
        (:attr:`labkit.protocol.ResolvedProtocol.provenance`), ``notes`` and
        ``monolayers`` (the H used and the nominal regime at H = 1 to 4: ``f``
        scales as ``1 / H``).

    Raises
    ------
    ParameterError
        If ``n`` is out of range, or as :meth:`labkit.protocol.Protocol.resolve`.

    References
    ----------
    Cho et al. (2019), ``eqn:Smin``, ``eqn:SIC``, ``eqn:BiRC``, ``eqn:BiIC``; docs/physics.md 15, 17.

    Examples
    --------
    >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f"},
    ...                              "geometry": {"packing_radius_um": 856, "monolayers": 1, "M": 187},
    ...                              "drying": {"Bi": 20}, "substrate": {"F_fr_hat": 0.003}})
    >>> r = predict_mc(p, n=500)
    >>> round(sum(r["P"].values()), 12)
    1.0
    """
    r = resolved(proto, packing_radius_um=packing_radius_um, analysis=analysis, beads=beads)
    n = r.samples if n is None else int(n)
    seed = r.seed if seed is None else int(seed)
    if not 100 <= n <= 1_000_000:
        raise ParameterError(f"n (Monte Carlo samples) must lie in [100, 1e6], got {n}; pass fewer or more draws.")
    inputs = r.uncertain_inputs()
    st = r.state()
    point = criteria.predict(st.S, st.Bi, st.delta_wet, st.f)
    x = draw(inputs, n, seed)
    s = state_from_inputs(x, r)
    reg = np.asarray(criteria.predict_regime(s["S"], s["Bi"], s["delta_wet"], s["f"]))
    P = _probs(reg)
    code = np.array([criteria.REGIMES.index(r) for r in reg])
    from scipy.stats import spearmanr

    sens = []
    for name, (v, sd) in inputs.items():
        if sd <= 0:
            continue
        xf = draw(inputs, n, seed, fixed=(name,))
        sf = state_from_inputs(xf, r)
        rf = np.asarray(criteria.predict_regime(sf["S"], sf["Bi"], sf["delta_wet"], sf["f"]))
        with np.errstate(invalid="ignore"):
            rho = spearmanr(x[name], code).statistic if np.ptp(code) > 0 else 0.0
        Pf = _probs(rf)
        sens.append({"input": name, "value": v, "std": sd,
                     "changed": float(np.mean(rf != reg)),                 # same draws of the others
                     "total_variation": 0.5 * sum(abs(Pf[r] - P[r]) for r in criteria.REGIMES),
                     "P_point_fixed": Pf[point.regime], "gain": Pf[point.regime] - P[point.regime],
                     "spearman": float(0.0 if not np.isfinite(rho) else rho)})
    sens.sort(key=lambda e: -e["changed"])
    q = {k: [float(v) for v in np.percentile(s[k], [2.5, 50, 97.5])] for k in ("S", "Bi", "delta_wet", "f")}
    notes = list(r.notes)
    if "flow_ml_min" in x:
        cal = r.air_flow_calibration
        out_of = float(np.mean((x["flow_ml_min"] < cal.flow_ml_min[0]) | (x["flow_ml_min"] > cal.flow_ml_min[-1])))
        if out_of > 0:
            notes.append(f"{out_of:.1%} of the air-flow draws lie outside the calibration and were taken at its ends")
    return {"point": point.to_dict(), "n": n, "seed": seed, "P": P, "sensitivity": sens, "notes": notes,
            "state_ci95": q, "inputs": {k: {"value": v, "std": sd} for k, (v, sd) in inputs.items()},
            "provenance": [dict(row) for row in r.provenance],
            "monolayers": {"H": r.H, "regime_by_H": [{"H": h, "regime": g} for h, g in
                                                      r.regime_by_monolayers((1, 2, 3, 4)).items()]}}


def solve_for(proto, target: str, variable: str, *, lo: float | None = None, hi: float | None = None,
              n_grid: int = 400, packing_radius_um: float | None = None, mc: int = 0, seed: int = 0,
              analysis=None, beads=None) -> dict:
    """Where, over ``variable`` in ``[lo, hi]`` (log grid), the nominal protocol is in ``target``.

    The scanned input replaces the protocol's (``h_um_s`` replaces an air flow;
    ``Bi`` replaces either); the others stay at their nominal values.

    Parameters
    ----------
    proto : Protocol or ResolvedProtocol
        The experiment.
    target : {"NC", "RC", "IC"}
        The regime wanted.
    variable : {"packing_radius_um", "h_um_s", "Bi"}
        The input to scan (``h_um_s`` needs a protocol that gives h or an air flow).
    lo, hi : float, optional
        The range (default: :data:`SOLVABLE`); the packing radius starts at 1.5 bead radii.
    n_grid : int
        Grid points.
    packing_radius_um : float, optional
        A wet packing radius (um) that replaces the protocol's.
    mc : int
        Monte Carlo draws per grid point for ``P_target`` (0: none).
    seed : int
        Seed of those draws.
    analysis, beads : dict, str or path-like, optional
        As in :func:`predict_mc`.

    Returns
    -------
    dict
        ``target``, ``variable``, ``range``, ``intervals`` (``[[a, b], ...]``
        where the nominal regime is ``target``), ``grid``, ``regime``; with
        ``mc > 0`` also ``P_target`` along the grid and ``best``.

    Raises
    ------
    ParameterError
        If ``target``, ``variable`` or the range is invalid.

    References
    ----------
    Cho et al. (2019), ``eqn:BiRC``, ``eqn:BiIC``, ``eqn:SIC``.

    Examples
    --------
    >>> p = Protocol.model_validate({"material": {"preset": "sephadex-g50f", "S": 1.4, "delta_wet": 0.22},
    ...                              "geometry": {"packing_radius_um": 856, "monolayers": 1, "M": 187},
    ...                              "drying": {"Bi": 20}, "substrate": {"F_fr_hat": 0.003}})
    >>> r = solve_for(p, "NC", "Bi", lo=0.01, hi=1e3)
    >>> r["intervals"][0][0]
    0.01
    """
    if target not in criteria.REGIMES:
        raise ParameterError(f"target regime must be one of {', '.join(criteria.REGIMES)}, got {target!r}.")
    if variable not in SOLVABLE:
        raise ParameterError(f"can solve for {', '.join(SOLVABLE)}, not {variable!r}.")
    r = resolved(proto, packing_radius_um=packing_radius_um, analysis=analysis, beads=beads)
    dlo, dhi = SOLVABLE[variable]
    lo, hi = float(dlo if lo is None else lo), float(dhi if hi is None else hi)
    if not 0 < lo < hi:
        raise ParameterError(f"the range of {variable} must satisfy 0 < lo < hi, got {lo}, {hi}.")
    if variable == "h_um_s" and r.drying == "Bi":
        raise ParameterError("solving for h_um_s needs a protocol that gives drying.h_um_s (or air_flow), not Bi.")
    inputs = r.uncertain_inputs()
    if variable == "packing_radius_um":                              # a packing is more than one bead
        lo = max(lo, 1.5 * inputs["R_wet_um"][0])
        if not lo < hi:
            raise ParameterError(f"the packing radius range must exceed 1.5 bead radii ({lo:g} um).")
    grid = np.geomspace(lo, hi, n_grid)
    # the scanned drying input replaces the protocol's (h replaces an air flow; Bi replaces either)
    replaced = {"h_um_s": ("flow_ml_min",), "Bi": ("h_um_s", "flow_ml_min")}.get(variable, ())
    others = {k: v for k, v in inputs.items() if k not in replaced and k != variable}
    nominal = {k: np.full(n_grid, v) for k, (v, _) in others.items()}
    nominal[variable] = grid
    s = state_from_inputs(nominal, r)
    reg = np.asarray(criteria.predict_regime(s["S"], s["Bi"], s["delta_wet"], s["f"]))
    hit = reg == target
    intervals, start = [], None
    for i, h in enumerate(hit):
        if h and start is None:
            start = i
        if start is not None and (not h or i == n_grid - 1):
            end = i if h else i - 1
            intervals.append([float(grid[start]), float(grid[end])])
            start = None
    out = {"target": target, "variable": variable, "range": [lo, hi], "intervals": intervals,
           "grid": grid.tolist(), "regime": reg.tolist()}
    if mc:
        P = np.empty(n_grid)
        for i, g in enumerate(grid):
            x = draw({**others, variable: (g, 0.0)}, int(mc), seed)
            si = state_from_inputs(x, r)
            P[i] = np.mean(np.asarray(criteria.predict_regime(si["S"], si["Bi"], si["delta_wet"], si["f"])) == target)
        k = int(np.argmax(P))
        out.update(P_target=P.tolist(), best={"value": float(grid[k]), "P_target": float(P[k])})
    return out
