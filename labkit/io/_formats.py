"""Folders of images, single images, videos and ND2 files (private)."""

from __future__ import annotations

import os
import re
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from labkit.errors import InputFileError
from labkit.io._axes import plan_axes
from labkit.io._frames import Raw, assemble, plane_sizes
from labkit.io._tiff import quiet_tifffile

IMAGE_SUFFIXES = {".tif", ".tiff", ".png", ".jpg", ".jpeg", ".bmp"}
VIDEO_SUFFIXES = {".mp4", ".avi", ".mov", ".mkv", ".m4v"}


def _natural_key(name: str):
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", name)]


def _imread_any(f: Path) -> np.ndarray:
    if f.suffix.lower() in (".tif", ".tiff"):
        import tifffile

        try:
            with quiet_tifffile():
                return tifffile.imread(f)
        except Exception as exc:
            raise InputFileError(f"{f}: not a readable TIFF ({type(exc).__name__}: {exc}).") from None
    import cv2

    if f.suffix.lower() in (".jpg", ".jpeg"):
        # OpenCV decodes a truncated JPEG with a warning on stderr only, the missing rows grey (a new user's trial:
        # the first 100 kB of a 1600 x 1200 photo gave 5 "beads"); Pillow's decoder refuses it
        from PIL import Image

        try:
            with Image.open(f) as im:
                im.load()
        except (OSError, SyntaxError) as exc:
            raise InputFileError(f"{f}: the JPEG is truncated or corrupted ({exc}); copy the file again.") from None
    a = cv2.imread(str(f), cv2.IMREAD_UNCHANGED)
    if a is None:
        raise InputFileError(f"{f}: not a readable image.")
    if a.ndim == 3:
        a = a[..., 2::-1] if a.shape[-1] == 3 else a[..., [2, 1, 0, 3]]   # OpenCV's BGR(A) to RGB(A)
    return a


def _frame_axes(a: np.ndarray, source) -> str:
    if a.ndim == 2:
        return "YX"
    if a.ndim == 3 and a.shape[-1] in (3, 4):
        return "YXS"
    raise InputFileError(f"{source}: an image of shape {a.shape} is not one frame (rows, cols) or (rows, cols, 3); "
                         "give a multi-page file as a stack, not inside a folder.")


def open_images(files: list[Path], channel, z, source: Path) -> Raw:
    first = _imread_any(files[0])
    faxes = _frame_axes(first, files[0])
    plan = plan_axes("I" + faxes, (len(files), *first.shape), channel=channel, z=z, source=str(source))

    def read(t, region):
        a = first if t == 0 else _imread_any(files[t])
        if a.shape != first.shape:
            raise InputFileError(f"{files[t]}: shape {a.shape} differs from the first image's {first.shape}; "
                                 "a folder must hold frames of one size.")
        return assemble(a, faxes, {}, region, plan.sample, str(files[t]))

    notes = list(plan.notes)
    if plan.sample is None and first.ndim == 3 and not (first[..., :3] == first[..., :1]).all():
        # colour that is colour (not grey saved as RGB): said, as a new user's trial found a red-only fluorescence
        # PNG read at 0.3 of its red values, unsaid (2026-12-24)
        notes.append(f"{files[0].name}: colour frames are read as their luminance (0.299 R + 0.587 G + 0.114 B); "
                     "give channel= (--channel 0, 1 or 2: red, green, blue) to read one colour")
    return Raw(len(files), first.shape[0], first.shape[1], read, axes="I" + faxes,
               sizes=dict(zip("I" + faxes, (len(files), *first.shape), strict=True)), notes=notes)


def open_folder(path: Path, channel, z) -> Raw:
    files = [p for p in path.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file()]
    files.sort(key=lambda p: _natural_key(p.name))
    if not files:
        raise InputFileError(f"{path}: the folder holds no images ({', '.join(sorted(IMAGE_SUFFIXES))}).")
    return open_images(files, channel, z, path)


# ----------------------------------------------------------------- video

@contextmanager
def _quiet_ffmpeg():
    """Keep FFmpeg's messages ("moov atom not found") off stderr: labkit's error says it in one line.

    OpenCV reads ``OPENCV_FFMPEG_LOGLEVEL`` when it first opens a video; a value
    the user set is kept.
    """
    old = os.environ.get("OPENCV_FFMPEG_LOGLEVEL")
    if old is None:
        os.environ["OPENCV_FFMPEG_LOGLEVEL"] = "-8"       # AV_LOG_QUIET
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("OPENCV_FFMPEG_LOGLEVEL", None)


def open_video(path: Path, channel, z) -> Raw:
    import cv2

    with _quiet_ffmpeg():
        cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise InputFileError(f"{path}: OpenCV cannot open this video.")
    n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
    fps = cap.get(cv2.CAP_PROP_FPS)
    ok, frame = cap.read()
    if not ok or n <= 0 or frame is None:
        cap.release()
        raise InputFileError(f"{path}: the video holds no readable frames.")
    faxes = _frame_axes(frame, path)
    try:
        plan = plan_axes("T" + faxes, (n, *frame.shape), channel=channel, z=z, source=str(path))
    except Exception:
        cap.release()
        raise
    state = {"next": 1, "last": frame, "last_i": 0}

    def read(i, region):
        if i == state["last_i"]:
            a = state["last"]
        else:
            if i != state["next"]:
                cap.set(cv2.CAP_PROP_POS_FRAMES, i)
            ok, a = cap.read()
            if not ok or a is None:
                raise InputFileError(f"{path}: frame {i} of {n} cannot be read; the video may be truncated.")
            state.update(next=i + 1, last=a, last_i=i)
        if a.ndim == 3:
            a = a[..., 2::-1]                                       # OpenCV's BGR to RGB
        return assemble(a, faxes, {}, region, plan.sample, f"{path} frame {i}")

    dt = 1.0 / fps if fps and fps > 0 else None
    return Raw(n, frame.shape[0], frame.shape[1], read, None, dt, "T" + faxes,
                dict(zip("T" + faxes, (n, *frame.shape), strict=True)), [], cap.release)


# ----------------------------------------------------------------- ND2

def open_nd2(path: Path, channel, z) -> Raw:
    try:
        import nd2
    except ImportError:
        raise InputFileError(f"{path}: reading ND2 needs the optional extra: pip install 'labkit[nd2]'.") from None
    try:
        f = nd2.ND2File(path)
        arr = f.to_dask()
        sizes = dict(f.sizes)
    except Exception as exc:
        raise InputFileError(f"{path}: not a readable ND2 file ({type(exc).__name__}: {exc}).") from None
    axes = "".join(sizes)
    try:
        plan = plan_axes(axes, tuple(sizes.values()), channel=channel, z=z, source=str(path))
    except Exception:
        f.close()
        raise
    px = None
    try:
        px = float(f.voxel_size().x)
    except Exception:
        pass

    def read(t, region):
        return assemble(arr, axes, plan.index(t), region, plan.sample, f"{path} frame {t}")

    h, w = plane_sizes(plan)
    return Raw(plan.n_frames, h, w, read, px, None, axes, sizes, list(plan.notes), f.close)

