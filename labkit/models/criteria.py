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

References
----------
Cho et al., Soft Matter 15, 4689 (2019), ``sec:criteria`` (``eqn:BiRC``,
``eqn:SIC``, ``eqn:BiIC``, ``eqn:Smin``), ``eqn:effmodulus``, ``eqn:edry``;
READINGS 1 and 6; docs/physics.md section 7.

Examples
--------
The paper's Sephadex packing (S = 1.3, delta_wet = 0.35) without friction
cracks and self-closes above Bi_RC = 18.7 (READINGS 1):

>>> round(bi_rc(1.3, 0.35), 1)
18.7
>>> predict_regime(1.3, 30.0, 0.35, 0.0)
'RC'
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from labkit._docs import fill_doc
from labkit._validate import scalar_or_array
from labkit.params import check_Bi, check_delta_wet, check_f, check_S, e_hat, eps_dry, s_nc

_doc = fill_doc()  # the Raises / References / Examples headings (labkit._docs)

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

#: Regimes in order of increasing damage (the codes 0, 1, 2 of :func:`regime_codes`).
REGIMES = ("NC", "RC", "IC")
#: Constant of the NC-RC border fitted by the paper to DEM runs (``eqn:BiRC``).
C_RC = 2.22     # eqn:BiRC
#: Constant of the RC-IC border fitted by the paper to DEM runs (``eqn:BiIC``).
C_IC = 0.192    # eqn:BiIC
#: Constant of the NC-IC border fitted by the paper to DEM runs (``eqn:SIC``).
C_SIC = 1.35    # eqn:SIC
#: Offset of both Biot borders (``eqn:BiRC``, ``eqn:BiIC``): the 10 of ``eqn:genericstress`` over 100.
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


@_doc
def s_ic(delta_wet, f):
    """NC-IC border, ``S_IC = 1.35 delta_wet^(4/31) / f^(8/31)`` (``eqn:SIC``); inf at f = 0.

    Above it friction breaks the packing into clusters (IC) whatever the Biot number.

    {params: }
    delta_wet : float or ndarray
        Wet precompression over the wet bead radius (nondimensional), in (0, 2).
    f : float or ndarray
        Packing friction parameter ``sqrt(M) F_fr_hat / H`` (``eqn:f``,
        nondimensional), >= 0; broadcasts with ``delta_wet``.

    Returns
    -------
    S_IC : float or ndarray
        The shrink ratio of the border, of the broadcast shape; ``inf`` where ``f = 0``.

    {raises: If ``delta_wet`` lies outside (0, 2) or ``f`` is negative, infinite or NaN.}

    {refs: ``eqn:SIC`` (``sec:criteria``), ``eqn:f``.}

    {examples}
    The border falls as friction grows and vanishes to infinity without it:

    >>> s_ic(0.22, 0.0)
    inf
    >>> f = np.array([0.1, 1.0])
    >>> bool(np.allclose(s_ic(0.22, f) * f ** (8 / 31), 1.35 * 0.22 ** (4 / 31), rtol=1e-14))
    True
    """
    d = check_delta_wet(delta_wet)
    f = check_f(f)
    with np.errstate(divide="ignore"):
        return scalar_or_array(C_SIC * d ** (4 / 31) / f ** (8 / 31))  # eqn:SIC


@_doc
def bi_rc(S, delta_wet):
    """NC-RC border, ``eqn:BiRC`` (infinite where the stress can never win).

    ``Bi_RC = (-0.1 - 2.22 E_hat eps_dry S^(31/8) / delta_wet^(1/2))^-1`` with
    ``E_hat = 3 sqrt(6 K_hat_wet) / (32 pi)`` (READINGS 1). Where the bracket is
    not positive the drying stress never overcomes the capillary cohesion and
    the border is infinite (READINGS 6).

    {params: }
    S : float or ndarray
        Shrink ratio ``R_wet / R_dry`` of a bead, > 1.
    delta_wet : float or ndarray
        Wet precompression over the wet bead radius (nondimensional), in (0, 2);
        broadcasts with ``S``.

    Returns
    -------
    Bi_RC : float or ndarray
        The paper's Biot number of the NC-RC border (nondimensional), of the
        broadcast shape; ``inf`` where no Biot number cracks the packing.

    {raises: If ``S <= 1`` or ``delta_wet`` lies outside (0, 2), or either is NaN.}

    {refs: ``eqn:BiRC`` (``sec:criteria``), ``eqn:effmodulus``, ``eqn:edry``; READINGS 1 and 6.}

    {examples}
    The value of READINGS 1 for the paper's Sephadex beads, and no border for
    beads that barely shrink (``S < S_NC``, where ``eps_dry > 0``):

    >>> round(bi_rc(1.3, 0.35), 1)
    18.7
    >>> bi_rc(1.05, 0.35)
    inf
    """
    S = check_S(S)
    d = check_delta_wet(delta_wet)
    return scalar_or_array(_inverse_threshold(_x_rc(S, d)))  # eqn:BiRC; READINGS 6


@_doc
def bi_ic(S, delta_wet, f):
    """RC-IC border, ``eqn:BiIC`` (infinite where the bracket is not positive).

    ``Bi_IC = (-0.1 - 0.192 E_hat f^(65/31) S^12 eps_dry / delta_wet^(48/31))^-1``
    (READINGS 6 for the infinite case, e.g. without friction).

    {params: }
    S : float or ndarray
        Shrink ratio ``R_wet / R_dry`` of a bead, > 1.
    delta_wet : float or ndarray
        Wet precompression over the wet bead radius (nondimensional), in (0, 2).
    f : float or ndarray
        Packing friction parameter ``sqrt(M) F_fr_hat / H`` (``eqn:f``,
        nondimensional), >= 0. The three broadcast.

    Returns
    -------
    Bi_IC : float or ndarray
        The paper's Biot number of the RC-IC border (nondimensional), of the
        broadcast shape; ``inf`` where friction can never hold clusters.

    {raises: If an input is out of its range or NaN.}

    {refs: ``eqn:BiIC`` (``sec:criteria``), ``eqn:effmodulus``, ``eqn:edry``; READINGS 1 and 6.}

    {examples}
    No border without friction; and the paper chose the constants so that the
    three borders meet where ``S = S_IC``: there the brackets of ``eqn:BiIC``
    and ``eqn:BiRC`` stand in the ratio ``(0.192 / 2.22) 1.35^(65/8) = 0.9906``
    for every ``delta_wet`` and ``f``:

    >>> bi_ic(1.3, 0.35, 0.0)
    inf
    >>> S = s_ic(0.22, 0.72)
    >>> x_rc, x_ic = 0.1 + 1 / bi_rc(S, 0.22), 0.1 + 1 / bi_ic(S, 0.22, 0.72)
    >>> round(x_ic / x_rc, 4)
    0.9906
    """
    S = check_S(S)
    d = check_delta_wet(delta_wet)
    f = check_f(f)
    return scalar_or_array(_inverse_threshold(_x_ic(S, d, f)))  # eqn:BiIC; READINGS 6


@_doc
def regime_codes(S, Bi, delta_wet, f, constants=None):
    """Regime codes (0 NC, 1 RC, 2 IC) and the four borders of every point (READINGS 6).

    {params: }
    S, Bi, delta_wet, f : float or ndarray
        State variables (nondimensional): shrink ratio (> 1), the paper's Biot
        number (>= 0), wet precompression (in (0, 2)) and friction parameter
        (>= 0); arrays broadcast, e.g. ``S`` of shape ``(N, 1)`` against ``Bi`` of
        shape ``(M,)`` gives ``(N, M)`` codes.
    constants : dict, optional
        Replacements of ``C_RC, C_IC, C_SIC, C_OFFSET`` (keys of those names),
        for refits to DEM sweeps.

    Returns
    -------
    code : ndarray of int
        0 NC, 1 RC, 2 IC (indices into :data:`REGIMES`), of the broadcast shape.
    borders : dict of ndarray
        ``S_NC`` (eqn:Smin), ``S_IC`` (eqn:SIC), ``Bi_RC`` (eqn:BiRC), ``Bi_IC`` (eqn:BiIC),
        each of the broadcast shape.

    {raises: If a state variable is out of its range or NaN.}

    {refs: ``sec:criteria`` (``eqn:Smin``, ``eqn:SIC``, ``eqn:BiRC``, ``eqn:BiIC``); READINGS 6.}

    {examples}
    >>> code, b = regime_codes(1.4, 3.0, 0.22, 0.3)
    >>> int(code), round(float(b["Bi_RC"]), 3)
    (1, 1.788)

    With the RC constant doubled the bracket of ``eqn:BiRC``, ``1 / Bi_RC + 0.1``,
    doubles: the border falls below 1 and the point stays RC:

    >>> code2, b2 = regime_codes(1.4, 3.0, 0.22, 0.3, constants={"C_RC": 2 * C_RC})
    >>> bool(abs(1 / b2["Bi_RC"] + 0.1 - 2 * (1 / b["Bi_RC"] + 0.1)) < 1e-12), bool(b2["Bi_RC"] < 1), int(code2)
    (True, True, 1)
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


@_doc
def predict_regime(S, Bi, delta_wet, f):
    """Predicted cracking regime, ``"NC"``, ``"RC"`` or ``"IC"`` (READINGS 6).

    Arrays broadcast; a scalar input returns a ``str``, an array input an array
    of strings.

    {params: }
    S, Bi, delta_wet, f : float or ndarray
        State variables (nondimensional): shrink ratio (> 1), the paper's Biot
        number (>= 0), wet precompression (in (0, 2)) and friction parameter (>= 0).

    Returns
    -------
    regime : str or ndarray of str
        ``"NC"``, ``"RC"`` or ``"IC"``; an array of the broadcast shape for array inputs.

    {raises: If ``S``, ``Bi``, ``delta_wet`` or ``f`` is out of its range or NaN.}

    {refs: ``sec:criteria``; READINGS 6, the rule of :func:`regime_codes`.}

    {examples}
    Below ``S_NC = 1 / (1 - delta_wet / 2) = 1.21`` nothing cracks; above it a
    frictionless packing cracks and self-closes once ``Bi > Bi_RC = 18.7``:

    >>> predict_regime([1.1, 1.3, 1.3], [30.0, 10.0, 30.0], 0.35, 0.0).tolist()
    ['NC', 'NC', 'RC']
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

    Attributes
    ----------
    regime : str
        ``"NC"``, ``"RC"`` or ``"IC"`` (READINGS 6).
    S, Bi, delta_wet, f : float
        The state variables (nondimensional; ``Bi`` the paper's).
    S_NC, S_IC, Bi_RC, Bi_IC : float
        The borders at this point (``eqn:Smin``, ``eqn:SIC``, ``eqn:BiRC``,
        ``eqn:BiIC``); ``inf`` where a border does not exist.
    margin_S_NC, margin_S_IC, margin_Bi_RC, margin_Bi_IC : float
        Signed ``log10`` ratios of the state variable to each border.
    controlling : str
        One sentence naming the criterion that decides the regime.

    References
    ----------
    Cho et al. (2019), ``sec:criteria``; READINGS 6.

    Examples
    --------
    >>> p = predict(1.3, 30.0, 0.35, 0.0)
    >>> p.regime, bool(abs(p.margin_Bi_RC - np.log10(30.0 / p.Bi_RC)) < 1e-12)
    ('RC', True)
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

    @_doc
    def to_dict(self) -> dict:
        """The fields as a plain dict (for JSON summaries).

        {returns: dict | ``{field name: value}``, in the order of the fields.}

        {examples}
        >>> d = predict(1.3, 30.0, 0.35, 0.0).to_dict()
        >>> d["regime"], d["S_IC"]
        ('RC', inf)
        """
        return asdict(self)


def _log_ratio(a, b):
    """log10(a / b), without overflow: -inf where b is infinite or a is 0, +inf where b is 0."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if np.isinf(b) or a == 0:
            return -np.inf
        if b == 0:
            return np.inf
        r = a / b
        return float(np.log10(r)) if np.isfinite(r) and r > 0 else float(np.log10(a) - np.log10(b))


@_doc
def predict(S: float, Bi: float, delta_wet: float, f: float) -> Prediction:
    """Regime, borders and margins of one state point (scalars).

    {params: }
    S : float
        Shrink ratio ``R_wet / R_dry`` of a bead, > 1.
    Bi : float
        The paper's Biot number (nondimensional), >= 0.
    delta_wet : float
        Wet precompression over the wet bead radius, in (0, 2).
    f : float
        Packing friction parameter ``sqrt(M) F_fr_hat / H`` (``eqn:f``), >= 0.

    {returns: Prediction | The regime, the four borders, the margins and the controlling criterion.}

    {raises: If an input is not a scalar (use :func:`predict_regime` for arrays), or out of its range.}

    {refs: ``sec:criteria`` (``eqn:Smin``, ``eqn:SIC``, ``eqn:BiRC``, ``eqn:BiIC``); READINGS 6.}

    {examples}
    The paper's DEM state (S = 1.4, delta_wet = 0.22, M = 187, F_fr_hat = 0.053)
    dried fast breaks into clusters; its S lies above S_NC = 1 / (1 - 0.11):

    >>> p = predict(1.4, 1e3, 0.22, np.sqrt(187) * 0.053)
    >>> p.regime, round(p.S_NC, 4), p.margin_S_NC > 0
    ('IC', 1.1236, True)
    """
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
