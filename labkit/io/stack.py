"""Lazy frame stacks over the supported file formats (see :mod:`labkit.io`)."""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from labkit.errors import InputFileError, ParameterError

__all__ = ["Stack", "open_stack"]

IMAGE_SUFFIXES = {".tif", ".tiff", ".png", ".jpg", ".jpeg", ".bmp"}
VIDEO_SUFFIXES = {".mp4", ".avi", ".mov", ".mkv", ".m4v"}


def _natural_key(name: str):
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", name)]


def _to_grey(frame: np.ndarray, channel, source: str) -> np.ndarray:
    """A 2-D float32 frame from a grey or colour array (channel index or luminance)."""
    a = np.asarray(frame)
    if a.ndim == 3 and a.shape[-1] in (3, 4):
        if channel is None or channel == "grey":
            rgb = a[..., :3].astype(np.float32)
            a = rgb @ np.array([0.299, 0.587, 0.114], np.float32)  # ITU-R BT.601 luma
        else:
            c = int(channel)
            if not 0 <= c < a.shape[-1]:
                raise ParameterError(f"--channel must be in 0..{a.shape[-1] - 1} for {source}, got {channel}.")
            a = a[..., c]
    elif a.ndim == 3 and a.shape[0] in (2, 3, 4) and channel is not None and channel != "grey":
        a = a[int(channel)]                     # channel-first (C, Y, X)
    if a.ndim != 2:
        raise InputFileError(
            f"{source}: a frame has shape {a.shape}; expected (rows, cols) or (rows, cols, 3). "
            "Pick a channel with --channel or split the stack first."
        )
    if a.size == 0:
        raise InputFileError(f"{source}: a frame is empty (shape {a.shape}).")
    return np.ascontiguousarray(a, dtype=np.float32)


@dataclass
class Stack:
    """A lazily read time-lapse.

    Attributes
    ----------
    source : str
        The path it was opened from.
    n_frames : int
    frame_shape : (int, int)
        ``(rows, cols)``.
    pixel_size_um, interval_s : float or None
        Calibration; None when unknown (then pixels and frames are the units).
    calibration_source : dict
        Where each calibration value came from (``"metadata"``, ``"given"`` or ``None``).
    """

    source: str
    n_frames: int
    frame_shape: tuple
    _read: object = field(repr=False)
    pixel_size_um: float | None = None
    interval_s: float | None = None
    calibration_source: dict = field(default_factory=dict)
    _close: object = field(default=None, repr=False)

    def __len__(self) -> int:
        return self.n_frames

    def __getitem__(self, i: int) -> np.ndarray:
        if not -self.n_frames <= i < self.n_frames:
            raise IndexError(f"frame {i} out of range 0..{self.n_frames - 1}")
        return self._read(i % self.n_frames)

    def __iter__(self):
        for i in range(self.n_frames):
            yield self[i]

    def close(self):
        if self._close is not None:
            self._close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# ----------------------------------------------------------------- TIFF

def _tiff_calibration(tif) -> tuple[float | None, float | None]:
    px = dt = None
    if tif.is_ome and tif.ome_metadata:
        try:
            root = ET.fromstring(tif.ome_metadata)
            pix = next((el for el in root.iter() if el.tag.endswith("Pixels")), None)
            if pix is not None:
                if pix.get("PhysicalSizeX"):
                    unit = pix.get("PhysicalSizeXUnit", "µm")
                    scale = {"µm": 1.0, "um": 1.0, "nm": 1e-3, "mm": 1e3}.get(unit, 1.0)
                    px = float(pix.get("PhysicalSizeX")) * scale
                if pix.get("TimeIncrement"):
                    unit = pix.get("TimeIncrementUnit", "s")
                    scale = {"s": 1.0, "ms": 1e-3, "min": 60.0, "h": 3600.0}.get(unit, 1.0)
                    dt = float(pix.get("TimeIncrement")) * scale
        except ET.ParseError:
            pass
    ij = tif.imagej_metadata or {}
    if dt is None and ij.get("finterval"):
        dt = float(ij["finterval"])
    if px is None:
        page = tif.pages[0]
        tag = page.tags.get("XResolution")
        unit = str(ij.get("unit", "")).lower()
        if tag is not None and unit in ("micron", "um", "µm", "\\u00b5m"):
            num, den = tag.value
            if num:
                px = den / num
    return px, dt


def _open_tiff(path: Path, channel):
    import tifffile

    try:
        tif = tifffile.TiffFile(path)
        series = tif.series[0]
        shape, axes = series.shape, series.axes
    except Exception as exc:  # tifffile raises several types for broken files
        raise InputFileError(f"{path}: not a readable TIFF ({type(exc).__name__}: {exc}).") from None
    n_pages = len(series.pages) if hasattr(series, "pages") else len(tif.pages)
    spatial = [a for a in axes if a in "YXS"]
    per_frame = int(np.prod([s for s, a in zip(shape, axes, strict=True) if a in "YXS"]))
    n_frames = int(np.prod(shape)) // max(per_frame, 1)
    if n_frames == 0 or per_frame == 0:
        tif.close()
        raise InputFileError(f"{path}: the TIFF holds no frames (shape {shape}).")
    if "Y" not in spatial or "X" not in spatial:
        tif.close()
        raise InputFileError(f"{path}: TIFF axes {axes!r} have no Y and X; expected an image stack.")

    def read(i):
        try:
            if n_pages == n_frames:
                a = series.pages[i].asarray() if hasattr(series, "pages") else tif.pages[i].asarray()
            else:  # all frames in one page: read it and slice (small files only)
                a = series.asarray().reshape((n_frames, *[s for s, ax in zip(shape, axes, strict=True)
                                                          if ax in "YXS"]))[i]
        except Exception as exc:
            raise InputFileError(f"{path}: frame {i} cannot be read ({type(exc).__name__}: {exc}); "
                                 "the file may be truncated.") from None
        return _to_grey(a, channel, f"{path} frame {i}")

    first = read(0)
    px, dt = _tiff_calibration(tif)
    return Stack(str(path), n_frames, first.shape, read, px, dt, _close=tif.close)


# ----------------------------------------------------------------- folders

def _open_folder(path: Path, channel):
    files = [p for p in path.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES]
    files.sort(key=lambda p: _natural_key(p.name))
    if not files:
        raise InputFileError(f"{path}: the folder holds no images ({', '.join(sorted(IMAGE_SUFFIXES))}).")

    def read(i):
        f = files[i]
        if f.suffix.lower() in (".tif", ".tiff"):
            import tifffile

            try:
                a = tifffile.imread(f)
            except Exception as exc:
                raise InputFileError(f"{f}: not a readable TIFF ({exc}).") from None
        else:
            import cv2

            a = cv2.imread(str(f), cv2.IMREAD_UNCHANGED)
            if a is None:
                raise InputFileError(f"{f}: not a readable image.")
            if a.ndim == 3:
                a = a[..., ::-1]                 # OpenCV's BGR to RGB
        return _to_grey(a, channel, str(f))

    first = read(0)

    def read_checked(i):
        a = read(i)
        if a.shape != first.shape:
            raise InputFileError(f"{files[i]}: shape {a.shape} differs from the first image's {first.shape}.")
        return a

    return Stack(str(path), len(files), first.shape, read_checked)


# ----------------------------------------------------------------- video

def _open_video(path: Path, channel):
    import cv2

    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise InputFileError(f"{path}: OpenCV cannot open this video.")
    n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    fps = cap.get(cv2.CAP_PROP_FPS)
    ok, frame = cap.read()
    if not ok or n <= 0:
        cap.release()
        raise InputFileError(f"{path}: the video holds no readable frames.")
    state = {"next": 1}

    def read(i):
        if i != state["next"] - 1 and i != state["next"]:
            cap.set(cv2.CAP_PROP_POS_FRAMES, i)
            state["next"] = i
        if i == state["next"] - 1 and state.get("last") is not None:
            a = state["last"]
        else:
            ok, a = cap.read()
            if not ok:
                raise InputFileError(f"{path}: frame {i} of {n} cannot be read; the video may be truncated.")
            state["next"] = i + 1
            state["last"] = a
        return _to_grey(a[..., ::-1] if a.ndim == 3 else a, channel, f"{path} frame {i}")

    state["last"] = frame
    first = _to_grey(frame[..., ::-1], channel, f"{path} frame 0")
    dt = 1.0 / fps if fps and fps > 0 else None
    return Stack(str(path), n, first.shape, read, None, dt, _close=cap.release)


# ----------------------------------------------------------------- ND2

def _open_nd2(path: Path, channel):
    try:
        import nd2
    except ImportError:
        raise InputFileError(f"{path}: reading ND2 needs the optional extra: pip install 'labkit[nd2]'.") from None
    try:
        f = nd2.ND2File(path)
        arr = f.to_dask()
        sizes = dict(f.sizes)
    except Exception as exc:
        raise InputFileError(f"{path}: not a readable ND2 file ({exc}).") from None
    axes = list(sizes)
    if "C" in axes:
        c = 0 if channel in (None, "grey") else int(channel)
        arr = arr.take(c, axis=axes.index("C"))
        axes.remove("C")
    extra = [a for a in axes if a not in ("T", "Y", "X", "S")]
    for a in extra:                              # Z or positions: the first one
        arr = arr.take(0, axis=axes.index(a))
        axes.remove(a)
    n = sizes.get("T", 1)
    if "T" not in axes:
        arr = arr[None]
    px = None
    try:
        px = float(f.voxel_size().x)
    except Exception:
        pass

    def read(i):
        return _to_grey(np.asarray(arr[i]), channel, f"{path} frame {i}")

    first = read(0)
    return Stack(str(path), int(n), first.shape, read, px, None, _close=f.close)


def open_stack(path, *, channel=None, pixel_size_um: float | None = None, interval_s: float | None = None) -> Stack:
    """Open a time-lapse lazily.

    Parameters
    ----------
    path : str or Path
        A TIFF/OME-TIFF stack, an ND2 file, a folder of images (natural order:
        ``img2`` before ``img10``) or a video (mp4, avi, ...).
    channel : int or "grey", optional
        For colour frames: the channel index, or ``"grey"`` (luminance, default).
    pixel_size_um, interval_s : float, optional
        Calibration that overrides the file's metadata.
    """
    p = Path(os.fspath(path))
    if not p.exists():
        raise InputFileError(f"{p}: no such file or folder.")
    suffix = p.suffix.lower()
    if p.is_dir():
        st = _open_folder(p, channel)
    elif suffix in (".tif", ".tiff"):
        st = _open_tiff(p, channel)
    elif suffix == ".nd2":
        st = _open_nd2(p, channel)
    elif suffix in VIDEO_SUFFIXES:
        st = _open_video(p, channel)
    elif suffix in IMAGE_SUFFIXES:
        st = _open_folder_single(p, channel)
    else:
        raise InputFileError(f"{p}: unknown format {suffix!r}; give a TIFF, ND2, video or a folder of images.")
    src = {"pixel_size_um": "metadata" if st.pixel_size_um else None,
           "interval_s": "metadata" if st.interval_s else None}
    if pixel_size_um is not None:
        if not pixel_size_um > 0:
            raise ParameterError(f"--pixel-size must be a positive length in um per pixel, got {pixel_size_um}.")
        st.pixel_size_um, src["pixel_size_um"] = float(pixel_size_um), "given"
    if interval_s is not None:
        if not interval_s > 0:
            raise ParameterError(f"--interval must be a positive time in s per frame, got {interval_s}.")
        st.interval_s, src["interval_s"] = float(interval_s), "given"
    st.calibration_source = src
    return st


def _open_folder_single(p: Path, channel):
    import cv2

    a = cv2.imread(str(p), cv2.IMREAD_UNCHANGED)
    if a is None:
        raise InputFileError(f"{p}: not a readable image.")
    frame = _to_grey(a[..., ::-1] if a.ndim == 3 else a, channel, str(p))
    return Stack(str(p), 1, frame.shape, lambda i: frame)
