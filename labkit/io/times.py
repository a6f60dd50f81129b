"""The time of every frame, in seconds when the interval is known, else in frame numbers."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from labkit.errors import ParameterError

__all__ = ["FrameTimes", "frame_times"]


@dataclass(frozen=True)
class FrameTimes:
    """Times of the frames of a stack.

    Attributes
    ----------
    frame : (n,) ndarray of int64
        Frame numbers in the file, counted from 0 (with ``frames=`` they are the
        selected frames' numbers, not 0..n-1).
    time : (n,) ndarray of float64
        ``frame * interval_s`` in seconds when the interval is known, else the
        frame numbers themselves.
    unit : {"s", "frame"}
        The unit of ``time``.
    column : {"time_s", "time_frame"}
        The name a table column holding ``time`` should carry.
    interval_known : bool
        False when ``time`` holds frame numbers.
    note : str or None
        Why ``time`` is in frames and how to get seconds; None when it is in seconds.
    source : {"interval", "timestamps", "frame numbers"}
        What ``time`` was computed from.
    """

    frame: np.ndarray
    time: np.ndarray
    unit: str
    column: str
    interval_known: bool
    note: str | None = None
    source: str = "interval"

    def __len__(self) -> int:
        return len(self.frame)


def frame_times(frames, interval_s: float | None, *, timestamps_s=None) -> FrameTimes:
    """The time of every frame: its timestamp, ``frame * interval_s``, or frame numbers with a note.

    Time zero is frame 0 of the file (the start of the recording), also when only
    later frames are analysed: frame ``k`` of a file recorded every ``interval_s``
    seconds is at ``k * interval_s``. Timestamps the file holds for each frame
    (OME ``Plane/@DeltaT``) take precedence over the interval, so an uneven
    recording keeps its true times.

    Parameters
    ----------
    frames : int or (n,) array_like of int
        The number of frames (then frames ``0 .. n-1``) or the frame numbers in the
        file, e.g. :attr:`labkit.io.Stack.frame_indices`.
    interval_s : float or None
        Time between consecutive frames of the file in s; None when unknown.
    timestamps_s : (n_file,) array_like of float, optional
        The time of every frame of the file in s, indexed by frame number.

    Returns
    -------
    FrameTimes
        ``time`` is always filled: seconds when ``interval_s`` is given, else
        frame numbers with ``unit == "frame"`` and a ``note`` saying so.

    Raises
    ------
    ParameterError
        If ``interval_s`` is not a positive finite number or None, ``frames``
        is not a count >= 0 or a 1-D sequence of integers >= 0, or
        ``timestamps_s`` is not a 1-D finite array covering every frame.

    Examples
    --------
    >>> ft = frame_times([2, 4, 6], 30.0)
    >>> ft.time.tolist(), ft.column
    ([60.0, 120.0, 180.0], 'time_s')
    >>> ft = frame_times(3, None)
    >>> ft.time.tolist(), ft.column, ft.interval_known
    ([0.0, 1.0, 2.0], 'time_frame', False)
    >>> frame_times([1, 2], None, timestamps_s=[0.0, 9.5, 21.0]).time.tolist()
    [9.5, 21.0]
    """
    if isinstance(frames, numbers.Integral) and not isinstance(frames, bool):
        if frames < 0:
            raise ParameterError(f"frames must be a count >= 0 or frame numbers, got {frames}.")
        idx = np.arange(int(frames), dtype=np.int64)
    else:
        a = np.asarray(frames)
        if a.ndim != 1 or (a.size and (not np.issubdtype(a.dtype, np.integer) or a.min() < 0)):
            raise ParameterError(f"frames must be a 1-D sequence of frame numbers >= 0 (integers), "
                                 f"got {a.dtype} of shape {a.shape}.")
        idx = a.astype(np.int64)
    if timestamps_s is not None:
        ts = np.asarray(timestamps_s, dtype=np.float64) if _is_real_array(timestamps_s) else None
        if ts is None or ts.ndim != 1 or not np.isfinite(ts).all() or (idx.size and idx.max() >= ts.size):
            raise ParameterError("timestamps_s must be a 1-D array of finite times in s with one value per frame "
                                 f"of the file (frames up to {idx.max() if idx.size else 0}), got "
                                 f"{np.shape(timestamps_s)}.")
        return FrameTimes(idx, ts[idx], "s", "time_s", True, None, "timestamps")
    if interval_s is None:
        return FrameTimes(idx, idx.astype(np.float64), "frame", "time_frame", False,
                          "the frame interval is unknown, so times are frame numbers; "
                          "give --interval (s per frame) or use a file with the interval in its metadata",
                          "frame numbers")
    if isinstance(interval_s, bool) or not isinstance(interval_s, numbers.Real) or not (
            math.isfinite(interval_s) and interval_s > 0):
        raise ParameterError(f"interval_s must be a positive finite time in s per frame or None, got {interval_s!r}.")
    return FrameTimes(idx, idx * float(interval_s), "s", "time_s", True, None)


def _is_real_array(x) -> bool:
    a = np.asarray(x)
    return np.issubdtype(a.dtype, np.number) and not np.iscomplexobj(a)
