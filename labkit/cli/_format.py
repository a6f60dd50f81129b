"""Text for the terminal: predictions, Monte Carlo results, inverse answers (private)."""

from __future__ import annotations

import math

__all__ = ["describe_prediction", "measured"]


def _ratio(value, border):
    if not math.isfinite(border):
        return "   -   "
    return "x inf" if border == 0 else f"x{value / border:.3g}"


def _headline(p) -> list:
    P = p.probabilities
    if P is None:
        return [f"Predicted regime: {p.regime}  ({p.point.controlling})"]
    best = p.most_probable
    lines = [f"Most probable regime: {best} (P = {P[best]:.2f}; P(NC) = {P['NC']:.2f}, P(RC) = {P['RC']:.2f}, "
             f"P(IC) = {P['IC']:.2f})"]
    if best != p.regime:
        lines.append(f"  The nominal point is {p.regime} ({p.point.controlling}), but the inputs' spreads make "
                     f"{best} more probable.")
    else:
        lines.append(f"  The nominal point agrees: {p.regime} ({p.point.controlling}).")
    return lines


def describe_prediction(p) -> str:
    """The headline (probabilities first), the state, the four borders, the Monte Carlo and inverse answers."""
    pt = p.point
    lines = [*_headline(p), "",
             f"  S = {pt.S:.4g}   Bi = {pt.Bi:.4g}   delta_wet = {pt.delta_wet:.4g}   f = {pt.f:.4g}"]
    if p.source:
        i = p.inputs
        extra = (f", h = {i['h_um_s']:.3g} um/s, Bi_continuum = h R_pack / D_wet = {i['Bi_continuum']:.4g}"
                 if i.get("h_um_s") is not None else "")
        lines.append(f"  from {p.source} (R_pack = {i['packing_radius_um']:.4g} um, M = {i['M']:.1f} beads, "
                     f"H = {i['H']:g}, F_fr_hat = {i['F_fr_hat']:.3g}{extra})")
    lines += ["", "  border   value      point / border   meaning"]
    rows = [("S_NC", pt.S_NC, pt.S, "S above it: beads can separate past their precompression (Eq. 16)"),
            ("S_IC", pt.S_IC, pt.S, "S above it: friction breaks the packing into clusters (Eq. 14)"),
            ("Bi_RC", pt.Bi_RC, pt.Bi, "Bi above it: cracks open (RC) (Eq. 13)"),
            ("Bi_IC", pt.Bi_IC, pt.Bi, "Bi above it: cracks do not self-close (IC) (Eq. 15)")]
    for name, border, value, meaning in rows:
        shown = f"{border:.4g}" if math.isfinite(border) else "inf"
        lines.append(f"  {name:<7}  {shown:<9}  {_ratio(value, border):<15}  {meaning}")
    if p.monte_carlo is not None:
        lines += ["", _describe_mc(p.monte_carlo)]
    if p.solve is not None:
        lines += ["", _describe_solve(p.solve)]
    return "\n".join(lines)


def _describe_mc(r) -> str:
    P = r["P"]
    lines = [f"Monte Carlo over the measured spreads ({r['n']} draws, seed {r['seed']}):",
             f"  P(NC) = {P['NC']:.2f}   P(RC) = {P['RC']:.2f}   P(IC) = {P['IC']:.2f}",
             "  95 % ranges: " + ", ".join(f"{k} {v[0]:.3g}-{v[2]:.3g}" for k, v in r["state_ci95"].items())]
    if r["sensitivity"]:
        lines.append("  inputs that matter most (if that input alone were exact: share of draws whose regime "
                     f"changes; P({r['point']['regime']}), the point's regime):")
        for e in r["sensitivity"]:
            lines.append(f"    {e['input']:<18} {e['value']:.3g} +- {e['std']:.2g}:  {e['changed']:.0%} change; "
                         f"P -> {e['P_point_fixed']:.2f} ({e['gain']:+.2f}); rank correlation {e['spearman']:+.2f}")
    lines += [f"  note: {n}" for n in r.get("notes", [])]
    return "\n".join(lines)


def _describe_solve(r) -> str:
    iv = r["intervals"]
    span = "; ".join(f"{a:.4g} to {b:.4g}" for a, b in iv) if iv else "nowhere"
    return (f"Inverse: the protocol is {r['target']} for {r['variable']} from {span} "
            f"(scanned {r['range'][0]:.4g} to {r['range'][1]:.4g}, other inputs at their values).")


def measured(mean, std=None, unit: str = "", digits: int = 4) -> str:
    """``"65.49 +- 7.2 um"`` with ``digits`` significant digits (2 for the spread); ``"not measured"`` for None.

    Parameters
    ----------
    mean : float or None
        The measured value; None or a non-finite float is "not measured".
    std : float, optional
        Its spread, left out when None or not finite.
    unit : str
        The unit written after the value (none when empty).
    digits : int
        Significant digits of ``mean``.

    Returns
    -------
    str
        The value for a one-line CLI message.

    Examples
    --------
    >>> measured(65.4912, 7.21, "um")
    '65.49 +- 7.2 um'
    >>> measured(None, unit="um")
    'not measured'
    """
    if mean is None or (isinstance(mean, float) and not math.isfinite(mean)):
        return "not measured"
    text = f"{mean:.{digits}g}"
    if std is not None and isinstance(std, int | float) and math.isfinite(std):
        text += f" +- {std:.2g}"
    return f"{text} {unit}".rstrip()
