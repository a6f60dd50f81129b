"""Lazy frame stacks over the supported file formats (see :mod:`labkit.io`)."""

from __future__ import annotations

import math
import numbers
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from labkit.errors import InputFileError, ParameterError
from labkit.io._formats import IMAGE_SUFFIXES, VIDEO_SUFFIXES, open_folder, open_images, open_nd2, open_video
from labkit.io._frames import LUMA, Raw
from labkit.io._tiff import open_tiff
from labkit.io.options import parse_channel, parse_crop, parse_frames
from labkit.io.times import FrameTimes, frame_times

__all__ = ["Stack", "open_stack"]


def _to_grey(frame: np.ndarray, channel, source: str) -> np.ndarray:
    """A 2-D float32 frame from a grey ``(Y, X)`` or colour ``(Y, X, 3|4)`` array.

    ``channel`` None or ``"grey"``: luminance (ITU-R BT.601) of a colour frame; an
    int: that colour sample.
    """
    a = np.asarray(frame)
    if a.ndim == 3 and a.shape[-1] in (3, 4):
        if channel is None or channel == "grey":
            a = a[..., :3].astype(np.float32) @ LUMA       # ITU-R BT.601 luma
        else:
            c = int(channel)
            if not 0 <= c < a.shape[-1]:
                raise ParameterError(f"channel (--channel) must be in 0..{a.shape[-1] - 1} for {source}, "
                                     f"got {channel}.")
            a = a[..., c]
    if a.ndim != 2:
        raise InputFileError(f"{source}: a frame has shape {a.shape}; expected (rows, cols) or (rows, cols, 3).")
    if a.size == 0:
        raise InputFileError(f"{source}: a frame has no pixels (shape {a.shape}).")
    return np.ascontiguousarray(a, dtype=np.float32)

@dataclass
class Stack:
    """A lazily read time-lapse: ``len(st)`` frames, ``st[i]`` a 2-D float32 ``(row, col)`` array.

    Attributes
    ----------
    source : str
        The path it was opened from.
    n_frames : int
        Number of frames (after ``frames=``).
    frame_shape : (int, int)
        ``(rows, cols)`` of a frame (after ``crop=``).
    pixel_size_um : float or None
        Pixel size in um; None when unknown (then pixels are the unit).
    interval_s : float or None
        Time between consecutive frames of this stack in s (the file's interval
        times the ``frames=`` step); None when unknown.
    calibration_source : dict
        Where each calibration value came from (``"metadata"``, ``"given"`` or None).
    axes : str
        The file's axes (tifffile letters, e.g. ``"TZCYX"``).
    sizes : dict
        Size of each of the file's axes.
    frame_indices : (n_frames,) ndarray of int64
        The frame number in the file (along its time axis) of each frame.
    frame_step : int
        The step of ``frames=`` (1 without it).
    crop : (x0, y0, x1, y1) or None
        The crop in pixels of the file's frames; positions in a frame of this
        stack are offset by ``(x0, y0)`` from the file's.
    notes : list of str
        What the reader decided that a user should know (an axis read as time,
        frames clipped to the file, metadata ignored).
    open_kwargs : dict
        Keywords of :func:`open_stack` that open the same selection again, e.g.
        in a worker process: ``open_stack(st.source, **st.open_kwargs)``.
    timestamps_s : ndarray or None
        The time in s of every frame of the file (indexed by frame number) when
        the file records one per frame (OME ``DeltaT``); :meth:`times` uses it
        unless ``interval_s`` was given.

    Examples
    --------
    >>> import pathlib, tempfile, numpy as np, tifffile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "s.tif"
    >>> tifffile.imwrite(p, np.ones((10, 32, 48), np.uint8), imagej=True, metadata={"axes": "TYX"})
    >>> with open_stack(p, frames="4:") as st:
    ...     print(len(st), st.frame_indices.tolist()[:3], st[0].dtype, st.axes, st.interval_s)
    6 [4, 5, 6] float32 TYX None
    """

    source: str
    n_frames: int
    frame_shape: tuple
    _read: object = field(repr=False)
    pixel_size_um: float | None = None
    interval_s: float | None = None
    calibration_source: dict = field(default_factory=dict)
    _close: object = field(default=None, repr=False)
    axes: str = "TYX"
    sizes: dict = field(default_factory=dict)
    frame_indices: np.ndarray | None = field(default=None, repr=False)
    frame_step: int = 1
    crop: tuple | None = None
    notes: list = field(default_factory=list)
    open_kwargs: dict = field(default_factory=dict, repr=False)
    timestamps_s: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self):
        if self.frame_indices is None:
            self.frame_indices = np.arange(self.n_frames, dtype=np.int64)
        self.frame_shape = tuple(int(s) for s in self.frame_shape)

    def __len__(self) -> int:
        return self.n_frames

    def __getitem__(self, i) -> np.ndarray:
        if isinstance(i, bool) or not isinstance(i, numbers.Integral):
            raise TypeError(f"a Stack is indexed by an integer frame number, got {type(i).__name__}")
        i = int(i)
        if not -self.n_frames <= i < self.n_frames:
            raise IndexError(f"frame {i} out of range 0..{self.n_frames - 1}")
        return self._read(i % self.n_frames)

    def __iter__(self):
        for i in range(self.n_frames):
            yield self[i]

    def times(self) -> FrameTimes:
        """The time of every frame (:func:`labkit.io.frame_times`): s from frame 0 of the file, or frame numbers.

        Returns
        -------
        FrameTimes
            The file's timestamps of the frames (when it has them and
            ``interval_s`` was not given), else ``frame_indices * interval_s /
            frame_step`` in s, else the frame numbers with a note.

        Examples
        --------
        >>> import numpy as np
        >>> st = Stack("<array>", 3, (4, 5), lambda i: np.zeros((4, 5), np.float32), interval_s=60.0)
        >>> st.times().time.tolist(), st.times().column
        ([0.0, 60.0, 120.0], 'time_s')
        """
        if self.timestamps_s is not None and self.calibration_source.get("interval_s") != "given":
            return frame_times(self.frame_indices, None, timestamps_s=self.timestamps_s)
        dt = None if self.interval_s is None else self.interval_s / self.frame_step
        return frame_times(self.frame_indices, dt)

    def close(self):
        if self._close is not None:
            self._close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# ----------------------------------------------------------------- open_stack

def _positive(name: str, flag: str, v, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not (math.isfinite(v) and v > 0):
        raise ParameterError(f"{name} ({flag}) must be a positive finite {what}, got {v!r}.")
    return float(v)


def open_stack(src, *, channel=None, z=None, frames=None, crop=None, pixel_size_um: float | None = None,
               interval_s: float | None = None) -> Stack:
    """Open a time-lapse lazily, reading its time axis from the file's metadata.

    Parameters
    ----------
    src : str or os.PathLike
        A TIFF, ImageJ hyperstack or OME-TIFF, an ND2 file, a folder of images
        (natural order: ``img2`` before ``img10``), one image, or a video (mp4,
        avi, ...).
    channel : int, "grey" or None, optional
        The channel (C axis) of a multi-channel hyperstack, or the sample of a
        colour image (0 red, 1 green, 2 blue); ``"grey"`` or None: the luminance
        (ITU-R BT.601) of colour frames. A file with several channels needs an
        index. Strings as :func:`labkit.io.parse_channel` takes them are accepted.
    z : int, optional
        The Z plane of a stack with several Z planes (required for one that also
        has a time axis).
    frames : slice, str or int, optional
        The frames to read, ``"START:STOP[:STEP]"`` as :func:`labkit.io.parse_frames`
        takes it; the stack's ``interval_s`` is the file's times the step.
    crop : (x0, y0, x1, y1), optional
        A rectangle of the frames in pixels (columns ``x0..x1-1``, rows
        ``y0..y1-1``); it must lie inside the frame.
    pixel_size_um : float, optional
        Pixel size in um; overrides the file's metadata.
    interval_s : float, optional
        Time between consecutive frames of the file in s; overrides the metadata.

    Returns
    -------
    Stack
        ``len(st)`` frames; ``st[i]`` is frame ``st.frame_indices[i]`` of the
        file as a 2-D float32 ``(row, col)`` array, read when asked for.

    Raises
    ------
    InputFileError
        If the file is missing, of an unknown format, unreadable, truncated
        (checked against its metadata and its size before any frame is read), or
        has axes that do not say which is time.
    ParameterError
        If ``src`` is not a path; ``channel``, ``z``, ``frames`` or ``crop`` is
        malformed or out of range for the file; a Z or C axis is left unpicked
        beside a time axis; or a calibration value is not positive and finite.

    Notes
    -----
    How the time axis is found is documented in :mod:`labkit.io`. Pixel values
    are not checked: :func:`labkit.io.check_frame` says what is wrong with a frame.

    Examples
    --------
    A 24 time points x 2 channels ImageJ hyperstack, every other frame of channel 1:

    >>> import pathlib, tempfile, numpy as np, tifffile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "h.tif"
    >>> data = np.arange(24 * 2 * 30 * 40, dtype=np.uint16).reshape(24, 2, 30, 40)
    >>> tifffile.imwrite(p, data, imagej=True, metadata={"axes": "TCYX", "finterval": 30.0})
    >>> with open_stack(p, channel=1, frames="0:24:2", crop=(10, 5, 40, 25)) as st:
    ...     print(len(st), st.frame_shape, st.interval_s, st.times().time[:3].tolist())
    ...     print(bool((st[1] == data[2, 1, 5:25, 10:40]).all()))
    12 (20, 30) 60.0 [0.0, 60.0, 120.0]
    True
    """
    if src is None or not isinstance(src, str | os.PathLike):
        raise ParameterError(f"src must be the path of a stack (TIFF, ND2, video or folder of images), "
                             f"got {src!r} of type {type(src).__name__}.")
    if not str(os.fspath(src)).strip():
        raise ParameterError("src must be the path of a stack (TIFF, ND2, video or folder of images), got an "
                             "empty string.")
    p = Path(os.fspath(src))
    if not p.exists():
        hint = ""
        if not p.is_absolute() and p.parts[:1] == ("sample_data",):     # the README's examples, run elsewhere
            from labkit.workflows.demo import sample_data_dir

            try:
                hint = f"; labkit's bundled sample data are in {sample_data_dir()}"
            except InputFileError:
                pass
        raise InputFileError(f"{p}: no such file or folder{hint}.")
    channel = parse_channel(channel) if isinstance(channel, str) else channel
    if channel is not None and channel != "grey":
        parse_channel(channel)                                  # an int >= 0
    if z is not None and (isinstance(z, bool) or not isinstance(z, numbers.Integral) or z < 0):
        raise ParameterError(f"z (--z) must be an integer index >= 0 of a Z plane, got {z!r}.")
    sl = parse_frames(frames)
    box = parse_crop(crop)
    given_px = None if pixel_size_um is None else _positive("pixel_size_um", "--pixel-size", pixel_size_um,
                                                             "length in um per pixel")
    given_dt = None if interval_s is None else _positive("interval_s", "--interval", interval_s,
                                                          "time in s per frame")
    suffix = p.suffix.lower()
    if p.is_dir():
        raw = open_folder(p, channel, z)
    elif suffix in (".tif", ".tiff"):
        raw = open_tiff(p, channel, z)
    elif suffix == ".nd2":
        raw = open_nd2(p, channel, z)
    elif suffix in VIDEO_SUFFIXES:
        raw = open_video(p, channel, z)
    elif suffix in IMAGE_SUFFIXES:
        raw = open_images([p], channel, z, p)
    else:
        raise InputFileError(f"{p}: unknown format {suffix!r}; give a TIFF, ND2, video, single image (PNG, JPEG, "
                             "BMP) or a folder of images.")
    try:
        return _finish(p, raw, channel, z, sl, box, given_px, given_dt)
    except Exception:
        if raw.close is not None:
            raw.close()
        raise


def _finish(p, raw: Raw, channel, z, sl, box, given_px, given_dt) -> Stack:
    notes = list(raw.notes)
    if raw.height < 1 or raw.width < 1:
        raise InputFileError(f"{p}: the frames have no pixels ({raw.height} x {raw.width} px).")
    if box is None:
        region = (0, raw.height, 0, raw.width)
    else:
        x0, y0, x1, y1 = box
        if x1 > raw.width or y1 > raw.height:
            raise ParameterError(f"crop (--crop) must lie in the {raw.width} x {raw.height} px frames of {p} "
                                 f"(0 <= X0 < X1 <= {raw.width}, 0 <= Y0 < Y1 <= {raw.height}), "
                                 f"got {x0} {y0} {x1} {y1}.")
        region = (y0, y1, x0, x1)
    if sl is None:
        indices, step = np.arange(raw.n, dtype=np.int64), 1
    else:
        indices = np.arange(raw.n, dtype=np.int64)[sl]
        step = sl.step or 1
        if indices.size == 0:
            raise ParameterError(f"frames (--frames) {_fmt(sl)} selects none of the {raw.n} frames of {p} "
                                 f"(0..{raw.n - 1}); give START < STOP within them.")
        if sl.stop is not None and sl.stop > raw.n:
            notes.append(f"--frames {_fmt(sl)} reaches past the {raw.n} frames of the file: "
                         f"frames {indices[0]}..{indices[-1]} are read")
    px, dt = raw.pixel_size_um, raw.interval_s
    src = {"pixel_size_um": None, "interval_s": None}
    for name, v in (("pixel_size_um", px), ("interval_s", dt)):
        if v is not None and not (math.isfinite(v) and v > 0):
            notes.append(f"the file's {name} = {v!r} is not a positive finite number and is ignored")
            v = None
        if v is not None:
            src[name] = "metadata"
        if name == "pixel_size_um":
            px = v
        else:
            dt = v
    stamps = raw.timestamps_s
    if stamps is not None:
        steps = np.diff(stamps)
        if not (steps > 0).all():
            notes.append("the file's per-frame timestamps (DeltaT) do not increase and are ignored")
            stamps = None
        else:
            if dt is None:
                dt, src["interval_s"] = float(np.median(steps)), "metadata"
                notes.append(f"interval_s = {dt:.4g} s is the median step of the file's per-frame timestamps")
            if steps.max() - steps.min() > 0.01 * np.median(steps):   # 1 %: beyond a camera clock's jitter
                notes.append(f"the frames are unevenly spaced in time (steps {steps.min():.4g} to {steps.max():.4g} "
                             "s): use Stack.times() for their times")
    if given_px is not None:
        px, src["pixel_size_um"] = given_px, "given"
    if given_dt is not None:
        dt, src["interval_s"] = given_dt, "given"
    read = raw.read

    def read_frame(i):
        return read(int(indices[i]), region)

    first = read_frame(0)                              # fail now on an unreadable file, not at frame 0 later
    kw = {"channel": channel, "z": z, "frames": sl, "crop": box, "pixel_size_um": given_px, "interval_s": given_dt}
    return Stack(str(p), int(indices.size), first.shape, read_frame, px, None if dt is None else dt * step, src,
                 raw.close, raw.axes, raw.sizes, indices, step, box, notes, kw, stamps)


def _fmt(sl: slice) -> str:
    s = f"{'' if sl.start is None else sl.start}:{'' if sl.stop is None else sl.stop}"
    return s + (f":{sl.step}" if sl.step is not None else "")
