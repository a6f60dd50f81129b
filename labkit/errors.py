"""Exceptions raised by labkit.

Every error labkit raises on bad input derives from :class:`LabkitError`, so a
caller (or the CLI, which turns it into a one-line message and exit status 2)
can catch them all at once. Messages name the input, the allowed range, the
value received and how to fix it.
"""

from __future__ import annotations

__all__ = ["LabkitError", "ParameterError", "InputFileError"]


class LabkitError(Exception):
    """Base class of every error labkit raises on bad input."""


class ParameterError(LabkitError, ValueError):
    """A parameter is out of range, NaN, of the wrong shape or unknown."""


class InputFileError(LabkitError, OSError):
    """An input file is missing, unreadable, truncated or malformed."""
