"""What every workflow result shares: writing a folder as a whole, tables, figures, stacks (private)."""

from __future__ import annotations

import json
import os
from pathlib import Path

__all__ = ["Result", "as_stack", "write_csv", "write_png", "write_json", "save_figure", "version"]


def version() -> str:
    from labkit import __version__

    return __version__


class Result:
    """Mixin of the frozen workflow results: ``write(out, *, overwrite=False)`` as one transaction.

    A subclass implements ``_write_into(folder)`` (the files, written into a
    fresh temporary folder) and ``_inputs()`` (the paths it read, which the
    output folder must not hold).
    """

    def _inputs(self) -> tuple:
        return ()

    def _write_into(self, folder: Path) -> None:  # pragma: no cover - every result defines it
        raise NotImplementedError

    def write(self, out, *, overwrite: bool = False) -> Path:
        """Write the result's files into the folder ``out``, replacing it as a whole.

        Parameters
        ----------
        out : str or Path
            The output folder. It is written into a temporary sibling folder
            and swapped in at the end, so an interruption leaves the earlier
            folder (or none), never a mix.
        overwrite : bool
            Replace an existing, non-empty folder.

        Returns
        -------
        Path
            ``out``.

        Raises
        ------
        ParameterError
            ``out`` holds outputs and ``overwrite`` is False, is a file, or
            holds one of the inputs.
        """
        from labkit._atomic import atomic_folder

        with atomic_folder(out, overwrite=overwrite, inputs=self._inputs()) as tmp:
            self._write_into(tmp)
        return Path(out)


#: Significant digits of the numbers in written tables and summaries: what a measurement means,
#: not the float's 16 (issue 17); an integer column stays an integer.
DIGITS = 7


def write_csv(path, df) -> None:
    """Write a DataFrame without its index, floats to :data:`DIGITS` significant digits."""
    df.to_csv(path, index=False, float_format=f"%.{DIGITS}g")


def write_json(path, obj) -> None:
    """Strict JSON (NaN and inf as null), indented, floats to :data:`DIGITS` significant digits."""
    from labkit._json import json_clean

    text = json.dumps(json_clean(obj, digits=DIGITS), indent=2, allow_nan=False)
    Path(path).write_text(text + "\n", encoding="utf-8")


def write_png(path, rgb) -> None:
    """An RGB uint8 picture as PNG (encoded in memory: a non-UTF-8 folder name cannot crash OpenCV)."""
    import cv2

    from labkit.errors import InputFileError

    ok, buf = cv2.imencode(".png", rgb[..., ::-1])
    if not ok:
        raise InputFileError(f"cannot encode the picture for {path}")
    Path(path).write_bytes(buf.tobytes())


def save_figure(fig, path) -> None:
    """Save a matplotlib figure and close it."""
    from labkit.plot.diagrams import save_figure as _save

    _save(fig, path)


def as_stack(stack, *, channel=None, pixel_size_um=None, interval_s=None, z=None, frames=None, crop=None):
    """A :class:`labkit.io.Stack` from a path or a ``(T, Y, X)`` array; returns ``(stack, path or None)``.

    ``channel``, ``z``, ``frames`` and ``crop`` select what is read of a file (see
    :func:`labkit.io.open_stack`); ``frames`` and ``crop`` also apply to an array.
    """
    import numpy as np

    from labkit.errors import ParameterError
    from labkit.io import open_stack
    from labkit.io.options import parse_channel
    from labkit.io.stack import Stack

    if isinstance(stack, Stack):
        return stack, Path(stack.source) if Path(stack.source).exists() else None
    if isinstance(stack, str | os.PathLike):
        st = open_stack(stack, channel=parse_channel(channel), z=z, frames=frames, crop=crop,
                        pixel_size_um=pixel_size_um, interval_s=interval_s)
        return st, Path(stack)
    a = np.asarray(stack)
    if a.ndim == 2:
        a = a[None]
    if a.ndim != 3 or min(a.shape) < 1 or not np.issubdtype(a.dtype, np.number):
        raise ParameterError(f"stack must be a path or a numeric (T, Y, X) array, got shape {a.shape} of "
                             f"{a.dtype}; give a file path or stack frames on the first axis.")
    if frames is not None:
        from labkit.io.options import parse_frames

        sel = np.arange(a.shape[0])[parse_frames(frames)]
        if not len(sel):
            raise ParameterError(f"frames (--frames) {frames!r} selects none of the {a.shape[0]} frames.")
        a = a[sel]
    if crop is not None:
        from labkit.io.options import parse_crop

        x0, y0, x1, y1 = parse_crop(crop)
        if not (0 <= x0 < x1 <= a.shape[2] and 0 <= y0 < y1 <= a.shape[1]):
            raise ParameterError(f"crop (--crop) must lie in the {a.shape[2]} x {a.shape[1]} px frames, "
                                 f"got {x0} {y0} {x1} {y1}.")
        a = a[:, y0:y1, x0:x1]
    data = np.ascontiguousarray(a, dtype=np.float32)
    st = Stack("<array>", data.shape[0], data.shape[1:], lambda i: data[i])
    src = {"pixel_size_um": None, "interval_s": None}
    for name, v in (("pixel_size_um", pixel_size_um), ("interval_s", interval_s)):
        if v is not None:
            if not (np.isfinite(v) and v > 0):
                raise ParameterError(f"{name} must be a finite number > 0, got {v!r}.")
            setattr(st, name, float(v))
            src[name] = "given"
    st.calibration_source = src
    return st, None
