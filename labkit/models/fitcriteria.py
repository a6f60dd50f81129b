"""Refit the constants of the cracking criteria to DEM runs (``labkit fit-criteria``).

The paper fitted 2.22 (``eqn:BiRC``), 0.192 (``eqn:BiIC``), 1.35 (``eqn:SIC``) and
the offset 0.1 (``eqn:genericstress``, shared by both Biot borders) to several
thousand DEM runs. The regime rule (READINGS 6) is a decision tree of four hard
comparisons, so the share of agreeing runs is a step function of the constants.
The fit makes each comparison soft: the probability that a run lies past a
border is a logistic function of its log10 distance from it, with a width ``w_Bi``
(decades of Bi) for the Biot borders and ``w_S`` for the S borders,

    p(Bi > Bi_X) = 1 / (1 + exp(-log10(Bi / Bi_X) / w_Bi)),

and the tree gives P(NC), P(RC), P(IC) for every run. The default objective is the
mean of 1 - P(DEM regime) with narrow fixed widths: the share of disagreeing runs,
made continuous. The alternative maximises the likelihood with the widths fitted.
Confidence intervals come from a bootstrap over runs (percentiles of the refits).
``S_NC`` has no fitted constant (``eqn:Smin`` is geometry) and stays as it is.
"""

from __future__ import annotations

import numpy as np

from labkit.errors import ParameterError
from labkit.models import criteria

__all__ = ["PAPER", "regime_probabilities", "fit_criteria"]

#: The paper's constants.
PAPER = {"C_RC": criteria.C_RC, "C_IC": criteria.C_IC, "C_SIC": criteria.C_SIC, "C_OFFSET": criteria.C_OFFSET}
#: Smallest border widths (decades) of the "likelihood" objective: cleanly separated runs would
#: otherwise drive the widths to 0 and leave the constants anywhere in the gap.
W_MIN = {"w_Bi": 0.02, "w_S": 0.002}


def _sig(x):
    return 0.5 * (1 + np.tanh(0.5 * x))                               # logistic, overflow-free


def regime_probabilities(S, Bi, delta_wet, f, constants, *, w_Bi=0.1, w_S=0.01):
    """``(P_NC, P_RC, P_IC)`` of runs under soft borders (see the module docstring)."""
    _, b = criteria.regime_codes(S, Bi, delta_wet, f, constants=constants)
    S, Bi = np.broadcast_arrays(np.asarray(S, float), np.asarray(Bi, float))

    def past(x, border, w):  # probability that x lies past a finite border; 0 past an infinite one
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.log10(x / np.where(np.isfinite(border) & (border > 0), border, 1.0)) / w
        return np.where(np.isfinite(border), _sig(z), np.where(border > 0, 0.0, 1.0))

    p_snc = past(S, b["S_NC"], w_S)
    p_sic = past(S, b["S_IC"], w_S)
    p_rc = past(Bi, b["Bi_RC"], w_Bi)
    p_ic = past(Bi, b["Bi_IC"], w_Bi)
    P_IC = p_snc * (p_sic + (1 - p_sic) * p_rc * p_ic)
    P_RC = p_snc * (1 - p_sic) * p_rc * (1 - p_ic)
    return 1 - P_IC - P_RC, P_RC, P_IC


def _params(theta, free, fix, objective):
    """Constants and widths from the free log-parameters ``theta``."""
    p = dict(zip(free, np.exp(theta), strict=True))
    p.update(fix)
    if objective == "likelihood":
        for k, w in W_MIN.items():
            p[k] = p[k] + w
    else:
        p.update(W_AGREE)
    return p


def _loss(theta, free, fix, objective, S, Bi, dw, f, code):
    p = _params(theta, free, fix, objective)
    probs = regime_probabilities(S, Bi, dw, f, {k: p[k] for k in PAPER}, w_Bi=p["w_Bi"], w_S=p["w_S"])
    P = np.choose(code, probs)
    if objective == "likelihood":
        return -np.sum(np.log(np.clip(P, 1e-12, 1.0)))
    return float(np.mean(1.0 - P))                                   # smoothed share of disagreeing runs


#: Fixed smoothing widths of the "agreement" objective (decades): 0.05 in Bi (a factor 1.12) and
#: 0.005 in S (1.2 %), below the spacing of the sweeps' grids, so the loss is close to the share of
#: disagreeing runs while staying continuous.
W_AGREE = {"w_Bi": 0.05, "w_S": 0.005}
#: Search bounds of the constants (log-uniform), for the global stage of the fit.
BOUNDS = {"C_RC": (0.05, 200.0), "C_IC": (1e-3, 20.0), "C_SIC": (0.5, 3.0), "C_OFFSET": (1e-3, 2.0),
          "w_Bi": (1e-3, 3.0), "w_S": (1e-4, 0.3)}


def fit_criteria(df, *, n_boot: int = 100, seed: int = 0, fix: dict | None = None, objective: str = "agreement",
                 progress=None, regime_column: str = "regime") -> dict:
    """Refit the criteria constants to DEM runs; returns estimates, 95 % intervals and agreements.

    ``df``: sweep results with ``S, Bi, delta_wet, f, regime`` and ``status``; only ``status == "ok"``
    runs with a regime are used. ``fix``: constants held at given values (e.g. ``{"C_OFFSET": 0.1}``).

    ``objective="agreement"`` (default) minimises the share of runs whose regime the criteria get
    wrong, smoothed by the fixed widths `W_AGREE`: the paper's aim, and bounded, so runs that the
    criteria cannot describe at all (a regime the decision tree has no region for) count once each
    instead of dominating. ``"likelihood"`` maximises the likelihood of the soft tree with the two
    widths fitted too; it reads disagreements as noise around the borders, which widens them.
    The global stage is differential evolution over `BOUNDS` (log scale), polished by Nelder-Mead;
    each bootstrap refit (``n_boot`` resamples of the runs) is a local search started from the
    estimate, so the intervals are approximate: they miss other minima of a loss with plateaus.
    ``progress``: called with the number of bootstrap refits done. ``regime_column``: the
    column holding the DEM regime to fit: ``"regime"`` (the sweep's rule, closure by default),
    ``"regime_closure"`` or ``"regime_paper"`` (docs/physics.md 17).
    """
    from scipy.optimize import differential_evolution, minimize

    if objective not in ("agreement", "likelihood"):
        raise ParameterError(f"objective must be 'agreement' or 'likelihood', got {objective!r}.")
    if regime_column not in df:
        raise ParameterError(f"regime_column {regime_column!r} is not a column of the sweep; use 'regime', "
                             "'regime_closure' or 'regime_paper' (the last two from sweeps since issue 16).")
    df = df.assign(regime=df[regime_column])
    d = df[(df.status == "ok") & df.regime.isin(criteria.REGIMES)]
    if "transport" in d:                                              # the constants belong to the paper's Bi
        d = d[d.transport.astype(str) == "paper"]
    if len(d) < 10:
        raise ParameterError(f"fit-criteria needs at least 10 finished runs with a regime, got {len(d)}.")
    fix = dict(fix or {})
    bad = set(fix) - set(PAPER)
    if bad:
        raise ParameterError(f"cannot fix {sorted(bad)}; fixable constants: {', '.join(PAPER)}.")
    for k, v in fix.items():
        lo, hi = BOUNDS[k]
        if not lo <= v <= hi:
            raise ParameterError(f"--fix {k}={v}: must lie in [{lo:g}, {hi:g}] (the paper's value is {PAPER[k]:g}).")
    S, Bi, dw, f = (d[c].to_numpy(float) for c in ("S", "Bi", "delta_wet", "f"))
    code = d.regime.map({r: i for i, r in enumerate(criteria.REGIMES)}).to_numpy(int)
    names = list(PAPER) + (["w_Bi", "w_S"] if objective == "likelihood" else [])
    free = [n for n in names if n not in fix]
    bounds = [tuple(np.log(BOUNDS[n])) for n in free]

    def loss_on(idx):
        return lambda th: _loss(th, free, fix, objective, S[idx], Bi[idx], dw[idx], f[idx], code[idx])

    def polish(fun, x0):
        best = None
        for shift in (0.0, 0.2, -0.2):                               # restarts: the loss has plateaus
            r = minimize(fun, np.asarray(x0) + shift, method="Nelder-Mead",
                         options={"maxiter": 3000, "xatol": 1e-4, "fatol": 1e-7})
            if best is None or r.fun < best.fun:
                best = r
        return best

    all_idx = np.arange(len(d))
    fun = loss_on(all_idx)
    x_paper = np.log([{**PAPER, "w_Bi": 0.1, "w_S": 0.01}[n] for n in free])
    de = differential_evolution(fun, bounds, seed=seed, tol=1e-7, polish=False, maxiter=300,
                                x0=np.clip(x_paper, [b[0] for b in bounds], [b[1] for b in bounds]))
    best = polish(fun, de.x)
    est = {n: v for n, v in _params(best.x, free, fix, objective).items() if n in free}
    rng = np.random.default_rng(seed)
    boots = []
    for i in range(n_boot):
        r = polish(loss_on(rng.integers(0, len(d), len(d))), best.x)
        p = _params(r.x, free, fix, objective)
        boots.append([p[n] for n in free])
        if progress:
            progress(i + 1)
    boots = np.array(boots) if boots else np.zeros((0, len(free)))
    consts = {k: est.get(k, fix.get(k)) for k in PAPER}

    def agree(c):
        pc, _ = criteria.regime_codes(S, Bi, dw, f, constants=c)
        return float(np.mean(pc == code))

    out = {"n_runs": len(d), "n_boot": int(n_boot), "objective": objective, "loss": float(best.fun),
           "constants": {}, "widths": {}, "agreement_paper": agree(PAPER), "agreement_fitted": agree(consts)}
    if objective == "agreement":
        out["widths"] = {k: {"estimate": v, "fixed": True} for k, v in W_AGREE.items()}
    for j, n in enumerate(free):
        lo, hi = (np.percentile(boots[:, j], [2.5, 97.5]) if len(boots) else (np.nan, np.nan))
        entry = {"estimate": float(est[n]), "ci95": [float(lo), float(hi)]}
        if n in PAPER:
            entry["paper"] = PAPER[n]
            out["constants"][n] = entry
        else:
            out["widths"][n] = entry
    for n, v in fix.items():
        out["constants"][n] = {"estimate": float(v), "ci95": [float(v), float(v)], "paper": PAPER[n], "fixed": True}
    return out
