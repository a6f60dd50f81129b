"""Parsers and validators of the reader options (``--frames``, ``--crop``, ``--channel``, ``--z``).

The parsers turn the command line's strings into the values :func:`labkit.io.open_stack`
takes; the validators check those values against a stack. Both raise
:class:`labkit.errors.ParameterError` with one line naming the flag, the allowed
values, the value received and the fix.
"""

from __future__ import annotations

import numbers
import re

from labkit.errors import ParameterError

__all__ = ["parse_frames", "parse_crop", "parse_channel"]

_FRAMES_RE = re.compile(r"^\s*(-?\d+)?\s*:\s*(-?\d+)?\s*(?::\s*(-?\d+)?\s*)?$")
_GREY = {"grey", "gray"}


def parse_frames(text) -> slice | None:
    """Parse a frame range ``START:STOP[:STEP]`` (the ``--frames`` flag) into a slice.

    The range follows Python's slice rules over the frames of the file, counted
    from 0: ``STOP`` is excluded, an omitted ``START`` or ``STOP`` means the first
    or the end, and a negative ``START`` or ``STOP`` counts from the end. A single
    integer ``N`` selects frame ``N`` alone.

    Parameters
    ----------
    text : str, int, slice, range or None
        ``"2:40:2"``, ``"10:"``, ``":50"``, ``"7"``; a slice, range or integer is
        accepted as is; None means every frame.

    Returns
    -------
    slice or None
        None for every frame.

    Raises
    ------
    ParameterError
        If ``text`` is not of that form or ``STEP`` is not a positive integer.

    Examples
    --------
    >>> parse_frames("2:40:2")
    slice(2, 40, 2)
    >>> parse_frames("10:")
    slice(10, None, None)
    >>> parse_frames("7")
    slice(7, 8, None)
    """
    if text is None:
        return None
    if isinstance(text, range):
        text = slice(text.start, text.stop, text.step)
    if isinstance(text, slice):
        sl = text
        for name, v in (("START", sl.start), ("STOP", sl.stop), ("STEP", sl.step)):
            if v is not None and (isinstance(v, bool) or not isinstance(v, numbers.Integral)):
                raise ParameterError(f"--frames {name} must be an integer, got {v!r} in {sl!r}; "
                                     "give START:STOP[:STEP] with integers, e.g. 2:40:2.")
        sl = slice(*(None if v is None else int(v) for v in (sl.start, sl.stop, sl.step)))
    elif isinstance(text, numbers.Integral) and not isinstance(text, bool):
        k = int(text)
        sl = slice(k, k + 1 if k != -1 else None)
    elif isinstance(text, str):
        s = text.strip()
        if re.fullmatch(r"-?\d+", s):
            return parse_frames(int(s))
        m = _FRAMES_RE.match(s)
        if not m:
            raise ParameterError(f"--frames must be START:STOP[:STEP] with integers (e.g. 2:40:2, 10: or :50), "
                                 f"got {text!r}.")
        sl = slice(*(None if g is None else int(g) for g in m.groups()))
    else:
        raise ParameterError(f"--frames must be START:STOP[:STEP] (a string), a slice or an integer, "
                             f"got {text!r} of type {type(text).__name__}.")
    if sl.step is not None and sl.step < 1:
        raise ParameterError(f"--frames STEP must be an integer >= 1 (frames are read forward in time), "
                             f"got {sl.step} in {text!r}.")
    return sl


def parse_crop(value) -> tuple[int, int, int, int] | None:
    """Parse a crop rectangle ``X0 Y0 X1 Y1`` in pixels (the ``--crop`` flag).

    ``X`` counts columns and ``Y`` rows from the top-left corner of the frame, from
    0; ``X1`` and ``Y1`` are excluded, so the cropped frame is ``Y1 - Y0`` rows by
    ``X1 - X0`` columns. Whether the rectangle fits the frame is checked by
    :func:`labkit.io.open_stack`, which knows the frame size.

    Parameters
    ----------
    value : str, sequence of 4 or None
        ``"10 20 300 240"`` or ``"10,20,300,240"``, or four integers (or integer
        strings, as click's ``nargs=4`` gives them); None means no crop.

    Returns
    -------
    tuple of 4 int or None
        ``(x0, y0, x1, y1)`` in pixels.

    Raises
    ------
    ParameterError
        If there are not four non-negative integers with ``X0 < X1`` and ``Y0 < Y1``.

    Examples
    --------
    >>> parse_crop("10 20 300 240")
    (10, 20, 300, 240)
    >>> parse_crop(("0", "0", "64", "48"))
    (0, 0, 64, 48)
    """
    if value is None:
        return None
    parts = re.split(r"[\s,]+", value.strip()) if isinstance(value, str) else list(value)
    out = []
    for p in parts:
        if isinstance(p, str) and re.fullmatch(r"\s*\d+\s*", p):
            out.append(int(p))
        elif isinstance(p, numbers.Integral) and not isinstance(p, bool) and p >= 0:
            out.append(int(p))
        elif isinstance(p, float) and p.is_integer() and p >= 0:
            out.append(int(p))
        else:
            out = None
            break
    if out is None or len(out) != 4:
        raise ParameterError(f"--crop must be four integers X0 Y0 X1 Y1 >= 0 in pixels (columns, then rows), "
                             f"got {value!r}.")
    x0, y0, x1, y1 = out
    if not (x0 < x1 and y0 < y1):
        raise ParameterError(f"--crop must have X0 < X1 and Y0 < Y1 (X1, Y1 excluded), got {x0} {y0} {x1} {y1}; "
                             "give the top-left corner first.")
    return x0, y0, x1, y1


def parse_channel(value) -> int | str | None:
    """Parse the ``--channel`` flag: a channel index, ``"grey"``, or nothing.

    Parameters
    ----------
    value : str, int or None
        ``"0"``, ``"2"`` or an integer >= 0: that channel of a multi-channel
        hyperstack (its C axis) or of a colour image (0 red, 1 green, 2 blue);
        ``"grey"`` (or ``"gray"``): the luminance of a colour image; None: the
        reader's default (luminance for colour, an error for several channels).

    Returns
    -------
    int, "grey" or None

    Raises
    ------
    ParameterError
        For anything else (``"red"``, ``"-1"``, ``"1.5"``).

    Examples
    --------
    >>> parse_channel("1"), parse_channel("Grey"), parse_channel(None)
    (1, 'grey', None)
    """
    if value is None:
        return None
    if isinstance(value, numbers.Integral) and not isinstance(value, bool) and value >= 0:
        return int(value)
    if isinstance(value, str):
        s = value.strip()
        if s.lower() in _GREY:
            return "grey"
        if re.fullmatch(r"\d+", s):
            return int(s)
    raise ParameterError(f"--channel must be an integer index >= 0 or 'grey', got {value!r}; "
                         "e.g. --channel 0 for the first channel of a hyperstack or the red of a colour image.")
