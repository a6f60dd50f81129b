"""Validation helpers used at labkit's public boundary (private)."""

from __future__ import annotations

import math

import numpy as np

from labkit.errors import ParameterError


def _fmt(x: float) -> str:
    return f"{x:g}"


def range_text(lo: float, hi: float, lo_open: bool = False, hi_open: bool = False) -> str:
    """The interval ``[lo, hi)`` as the error messages and docstrings write it.

    Parameters
    ----------
    lo, hi : float
        The ends (``inf`` allowed).
    lo_open, hi_open : bool
        Whether an end is excluded.

    Returns
    -------
    str
        E.g. ``"(0, inf)"``.

    Examples
    --------
    >>> range_text(0.0, math.inf, True, True)
    '(0, inf)'
    """
    return f"{'(' if lo_open else '['}{_fmt(lo)}, {_fmt(hi)}{')' if hi_open else ']'}"


def span_text(lo, hi=None):
    """``"25.3-98.0"``: a value or both ends of a range with one decimal (none from 100 on, two significant digits
    below 1), the same for both ends.

    >>> span_text(25.3, 98), span_text(120, 480), span_text(0.5, 3.2), span_text(5.41)
    ('25.3-98.0', '120-480', '0.50-3.20', '5.4')
    """
    d = 0 if lo >= 100 else 1 if lo >= 1 else 1 - math.floor(math.log10(lo)) if lo > 0 else 1
    return f"{lo:.{d}f}" if hi is None else f"{lo:.{d}f}-{hi:.{d}f}"


def checked(
    name: str,
    value,
    *,
    lo: float = -math.inf,
    hi: float = math.inf,
    lo_open: bool = False,
    hi_open: bool = False,
    meaning: str = "",
    fix: str = "",
) -> np.ndarray:
    """Return ``value`` as a float array after checking it lies in the range.

    NaN is always rejected; infinity is allowed only where the range includes it
    (``hi=inf`` and not ``hi_open``). The named checks of
    :mod:`labkit.params.validation` are built on it.

    Parameters
    ----------
    name : str
        The Python argument's name, for the message.
    value : float or array_like
        The value(s) to check.
    lo, hi : float
        The range's ends.
    lo_open, hi_open : bool
        Whether an end is excluded.
    meaning : str
        One sentence saying what the quantity is.
    fix : str
        One sentence saying how to get a valid value.

    Returns
    -------
    ndarray
        The checked values, as floats.

    Raises
    ------
    ParameterError
        Naming the parameter, the allowed range, the first offending value and the fix.

    Examples
    --------
    >>> float(checked("ring", 0.9, lo=0.0, hi=1.0, lo_open=True, hi_open=True))
    0.9
    >>> checked("ring", 1.5, lo=0.0, hi=1.0, fix="Pass a fraction of the radius.")
    Traceback (most recent call last):
    ...
    labkit.errors.ParameterError: ring must lie in [0, 1], got 1.5. Pass a fraction of the radius.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name} must be a number or an array of numbers, got {value!r}."
        ) from None
    rng = range_text(lo, hi, lo_open, hi_open)
    bad = np.isnan(arr)
    bad |= (arr <= lo) if lo_open else (arr < lo)
    bad |= (arr >= hi) if hi_open else (arr > hi)
    if np.any(bad):
        first = arr[bad].flat[0] if arr.ndim else float(arr)
        msg = f"{name} must lie in {rng}, got {_fmt(float(first))}"
        if arr.ndim and arr.size > 1:
            msg += f" (in an array of {arr.size} values, {int(bad.sum())} out of range)"
        msg += "."
        if meaning:
            msg += f" {meaning}"
        if fix:
            msg += f" {fix}"
        raise ParameterError(msg)
    return arr


def scalar_or_array(x: np.ndarray):
    """Return a Python float for 0-d arrays, the array otherwise.

    Parameters
    ----------
    x : ndarray
        A result of a broadcasting computation.

    Returns
    -------
    float or ndarray
        ``float(x)`` when ``x`` is 0-d, else ``x``.

    Examples
    --------
    >>> scalar_or_array(np.asarray(2.0))
    2.0
    """
    return float(x) if np.ndim(x) == 0 else x


def frame_series(time_s, values, *, name="radius_um"):
    """``(t, v)`` as float arrays, checked to be 1-D and of one length (one value per frame time).

    Parameters
    ----------
    time_s : (n,) array_like
        Frame times, s.
    values : (n,) array_like
        One value per frame (e.g. a radius, um).
    name : str
        The name of ``values`` in the error message.

    Returns
    -------
    t, v : (n,) ndarray
        The two series as floats.

    Raises
    ------
    ParameterError
        If either is not 1-D or their lengths differ.

    Examples
    --------
    >>> t, v = frame_series([0, 1], [5.0, 4.0])
    >>> t.tolist(), v.tolist()
    ([0.0, 1.0], [5.0, 4.0])
    """
    from labkit.errors import ParameterError

    t = np.asarray(time_s, dtype=float)
    v = np.asarray(values, dtype=float)
    if t.ndim != 1 or v.shape != t.shape:
        raise ParameterError(f"time_s and {name} must be 1-D arrays of one length (one value per frame time), got "
                             f"shapes {t.shape} and {v.shape}.")
    return t, v
