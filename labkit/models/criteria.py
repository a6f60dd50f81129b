"""Cracking criteria and regime prediction (``sec:criteria``).

Four borders in the space of the state variables ``(S, Bi, delta_wet, f)``:

* ``S_NC`` (``eqn:Smin``): below it the packing cannot crack;
* ``S_IC`` (``eqn:SIC``): above it friction breaks the packing into clusters;
* ``Bi_RC`` (``eqn:BiRC``): the NC-RC border;
* ``Bi_IC`` (``eqn:BiIC``): the RC-IC border.

The regime follows READINGS 6: NC if ``S <= S_NC``; else IC if ``S >= S_IC``;
else NC if ``Bi <= Bi_RC``; else RC if ``Bi <= Bi_IC``; else IC. A Biot
threshold ``(-0.1 + X)^-1`` is a threshold only while ``X > 0.1``; otherwise the
drying stress can never win and the threshold is infinite.

``Bi`` is labkit's public (the paper's) Biot number, the one the constants 2.22,
0.192 and 1.35 were fitted to (docs/physics.md).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from labkit._validate import scalar_or_array
from labkit.params import check_Bi, check_delta_wet, check_f, check_S, e_hat, eps_dry, s_nc

__all__ = [
    "REGIMES",
    "C_RC",
    "C_IC",
    "C_SIC",
    "C_OFFSET",
    "s_nc",
    "s_ic",
    "bi_rc",
    "bi_ic",
    "predict_regime",
    "regime_codes",
    "Prediction",
    "predict",
]

#: Regimes in order of increasing damage.
REGIMES = ("NC", "RC", "IC")
#: Constants of the criteria fitted by the paper to DEM runs.
C_RC = 2.22     # eqn:BiRC
C_IC = 0.192    # eqn:BiIC
C_SIC = 1.35    # eqn:SIC
C_OFFSET = 0.1  # eqn:BiRC, eqn:BiIC (the 10 of eqn:genericstress)


def _inverse_threshold(x, offset=C_OFFSET):
    """``(x - offset)^-1`` where ``x > offset``, else ``inf`` (READINGS 6; offset 0.1)."""
    x = np.asarray(x, dtype=float)
    with np.errstate(divide="ignore"):
        return np.where(x > offset, 1.0 / np.where(x > offset, x - offset, 1.0), np.inf)


def _x_rc(S, delta_wet, c_rc=C_RC):
    with np.errstate(over="ignore", invalid="ignore"):           # huge S: X is inf, the border 0 (READINGS 6)
        return _x_rc_raw(S, delta_wet, c_rc)


def _x_rc_raw(S, delta_wet, c_rc):
    return -c_rc * np.asarray(e_hat(delta_wet)) * np.asarray(eps_dry(S, delta_wet)) * S ** (31 / 8) / np.sqrt(delta_wet)


def _x_ic(S, delta_wet, f, c_ic=C_IC):
    with np.errstate(over="ignore", invalid="ignore"):
        return _x_ic_raw(S, delta_wet, f, c_ic)


def _x_ic_raw(S, delta_wet, f, c_ic):
    return (-c_ic * np.asarray(e_hat(delta_wet)) * f ** (65 / 31) * S**12
            * np.asarray(eps_dry(S, delta_wet)) / delta_wet ** (48 / 31))


def s_ic(delta_wet, f):
    """NC-IC border, ``S_IC = 1.35 delta_wet^(4/31) / f^(8/31)`` (``eqn:SIC``); inf at f = 0."""
    d = check_delta_wet(delta_wet)
    f = check_f(f)
    with np.errstate(divide="ignore"):
        return scalar_or_array(C_SIC * d ** (4 / 31) / f ** (8 / 31))  # eqn:SIC


def bi_rc(S, delta_wet):
    """NC-RC border, ``eqn:BiRC`` (infinite where the stress can never win).

    ``Bi_RC = (-0.1 - 2.22 E_hat eps_dry S^(31/8) / delta_wet^(1/2))^-1`` with
    ``E_hat = 3 sqrt(6 K_hat_wet) / (32 pi)`` (READINGS 1).
    """
    S = check_S(S)
    d = check_delta_wet(delta_wet)
    return scalar_or_array(_inverse_threshold(_x_rc(S, d)))  # eqn:BiRC; READINGS 6


def bi_ic(S, delta_wet, f):
    """RC-IC border, ``eqn:BiIC`` (infinite where the bracket is not positive).

    ``Bi_IC = (-0.1 - 0.192 E_hat f^(65/31) S^12 eps_dry / delta_wet^(48/31))^-1``.
    """
    S = check_S(S)
    d = check_delta_wet(delta_wet)
    f = check_f(f)
    return scalar_or_array(_inverse_threshold(_x_ic(S, d, f)))  # eqn:BiIC; READINGS 6


def regime_codes(S, Bi, delta_wet, f, constants=None):
    """Regime codes (0 NC, 1 RC, 2 IC) and the four borders of every point (READINGS 6).

    Parameters
    ----------
    S, Bi, delta_wet, f : float or ndarray
        State variables; arrays broadcast.
    constants : dict, optional
        Replacements of ``C_RC, C_IC, C_SIC, C_OFFSET`` (keys of those names),
        for refits to DEM sweeps.

    Returns
    -------
    code : ndarray of int
        0 NC, 1 RC, 2 IC.
    borders : dict of ndarray
        ``S_NC`` (eqn:Smin), ``S_IC`` (eqn:SIC), ``Bi_RC`` (eqn:BiRC), ``Bi_IC`` (eqn:BiIC).

    Examples
    --------
    >>> code, b = regime_codes(1.4, 3.0, 0.22, 0.3)
    >>> int(code), round(float(b["Bi_RC"]), 3)
    (1, 1.788)
    """
    c = {"C_RC": C_RC, "C_IC": C_IC, "C_SIC": C_SIC, "C_OFFSET": C_OFFSET, **(constants or {})}
    S, Bi, d, f = np.broadcast_arrays(check_S(S), check_Bi(Bi), check_delta_wet(delta_wet), check_f(f))
    snc = np.asarray(s_nc(d))
    with np.errstate(divide="ignore"):
        sic = c["C_SIC"] * d ** (4 / 31) / f ** (8 / 31)                         # eqn:SIC
    brc = _inverse_threshold(_x_rc(S, d, c["C_RC"]), c["C_OFFSET"])             # eqn:BiRC
    bic = _inverse_threshold(_x_ic(S, d, f, c["C_IC"]), c["C_OFFSET"])          # eqn:BiIC
    code = np.where(Bi <= bic, 1, 2)              # RC if Bi <= Bi_IC, else IC
    code = np.where(Bi <= brc, 0, code)           # NC if Bi <= Bi_RC
    code = np.where(S >= sic, 2, code)            # IC if S >= S_IC
    code = np.where(S <= snc, 0, code)            # NC if S <= S_NC   (READINGS 6)
    return code, dict(S_NC=snc, S_IC=sic, Bi_RC=brc, Bi_IC=bic)


_regime_codes = regime_codes  # the former private name, for callers not yet updated


def predict_regime(S, Bi, delta_wet, f):
    """Predicted cracking regime, ``"NC"``, ``"RC"`` or ``"IC"`` (READINGS 6).

    Arrays broadcast; a scalar input returns a ``str``, an array input an array
    of strings.
    """
    code, _ = regime_codes(S, Bi, delta_wet, f)
    out = np.asarray(REGIMES)[code]
    return str(out) if out.ndim == 0 else out


@dataclass(frozen=True)
class Prediction:
    """A point in the state space, its regime, the borders and the margins.

    The margins are signed log10 ratios to each border: positive when the point
    lies on the cracking side of it (``Bi > Bi_RC``, ``S > S_NC`` ...), so
    ``margin_Bi_RC = -0.3`` means Bi is a factor 10^0.3 = 2 below the NC-RC
    border. ``-inf`` where a border is infinite.
    """

    regime: str
    S: float
    Bi: float
    delta_wet: float
    f: float
    S_NC: float
    S_IC: float
    Bi_RC: float
    Bi_IC: float
    margin_S_NC: float
    margin_S_IC: float
    margin_Bi_RC: float
    margin_Bi_IC: float
    controlling: str

    def to_dict(self) -> dict:
        return asdict(self)


def _log_ratio(a, b):
    """log10(a / b), without overflow: -inf where b is infinite or a is 0, +inf where b is 0."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if np.isinf(b) or a == 0:
            return -np.inf
        if b == 0:
            return np.inf
        return float(np.log10(a) - np.log10(b))


def predict(S: float, Bi: float, delta_wet: float, f: float) -> Prediction:
    """Regime, borders and margins of one state point (scalars)."""
    for name, v in (("S", S), ("Bi", Bi), ("delta_wet", delta_wet), ("f", f)):
        if np.ndim(v) != 0:
            from labkit.errors import ParameterError

            raise ParameterError(f"{name} must be a scalar for predict(); use predict_regime() for arrays.")
    code, b = regime_codes(S, Bi, delta_wet, f)
    S, Bi, delta_wet, f = float(S), float(Bi), float(delta_wet), float(f)
    border = {k: float(v) for k, v in b.items()}
    regime = REGIMES[int(code)]
    if S <= border["S_NC"]:
        controlling = "S <= S_NC: beads cannot separate past their precompression"
    elif S >= border["S_IC"]:
        controlling = "S >= S_IC: friction breaks the packing into clusters"
    elif Bi <= border["Bi_RC"]:
        controlling = "Bi <= Bi_RC: drying stress below the capillary cohesion"
    elif Bi <= border["Bi_IC"]:
        controlling = "Bi_RC < Bi <= Bi_IC: cracks open and self-close"
    else:
        controlling = "Bi > Bi_IC: drying stress overcomes friction on clusters"
    return Prediction(
        regime=regime, S=S, Bi=Bi, delta_wet=delta_wet, f=f, **border,
        margin_S_NC=_log_ratio(S, border["S_NC"]),
        margin_S_IC=_log_ratio(S, border["S_IC"]),
        margin_Bi_RC=_log_ratio(Bi, border["Bi_RC"]),
        margin_Bi_IC=_log_ratio(Bi, border["Bi_IC"]),
        controlling=controlling,
    )
