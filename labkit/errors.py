"""Exceptions raised by labkit.

Every error labkit raises on bad input derives from :class:`LabkitError`, so a
caller (or the CLI, which turns it into a one-line message and exit status 2)
can catch them all at once. Messages name the input, the allowed range, the
value received and how to fix it.

Examples
--------
>>> from labkit.params import check_S
>>> try:
...     check_S(0.9)
... except LabkitError as exc:
...     print(type(exc).__name__, isinstance(exc, ValueError))
ParameterError True
"""

from __future__ import annotations

__all__ = ["LabkitError", "ParameterError", "InputFileError"]


class LabkitError(Exception):
    """Base class of every error labkit raises on bad input.

    Catch it to handle any bad parameter or input file at once; the CLI turns
    it into a one-line message and exit status 2.

    Examples
    --------
    >>> issubclass(ParameterError, LabkitError), issubclass(InputFileError, LabkitError)
    (True, True)
    """


class ParameterError(LabkitError, ValueError):
    """A parameter is out of range, NaN, of the wrong shape or unknown.

    A :class:`ValueError`, so code that catches ``ValueError`` keeps working.
    The message starts with the Python argument's name, then the allowed range,
    the value received and the fix.

    Examples
    --------
    >>> from labkit.models.continuum import water_content
    >>> water_content(1.5, 0.1, 2.0)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    labkit.errors.ParameterError: r must lie in [0, 1], got 1.5. r is the Lagrangian radius ...
    """


class InputFileError(LabkitError, OSError):
    """An input file is missing, unreadable, truncated or malformed.

    An :class:`OSError`, so code that catches ``OSError`` keeps working.

    Examples
    --------
    >>> raise InputFileError("rc.tif is not a TIFF file: pass a TIFF, OME-TIFF or ND2 time-lapse.")
    Traceback (most recent call last):
    ...
    labkit.errors.InputFileError: rc.tif is not a TIFF file: pass a TIFF, OME-TIFF or ND2 time-lapse.
    """
