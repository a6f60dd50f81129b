"""TIFF, ImageJ hyperstacks and OME-TIFF: axes from the metadata, truncation checked before reading (private)."""

from __future__ import annotations

import json
import logging
import warnings
import xml.etree.ElementTree as ET
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from labkit.errors import InputFileError, ParameterError
from labkit.io._axes import AxisPlan, plan_axes
from labkit.io._frames import Raw, assemble, plane_sizes

_MAX_IN_MEMORY_BYTES = 1 << 30                        # a non-contiguous TIFF series read whole: at most 1 GiB
_LOAD = object()                                      # a series read whole at its first frame


class _Log(logging.Handler):
    def __init__(self):
        super().__init__(logging.DEBUG)
        self.records = []

    def emit(self, record):
        self.records.append(record)


@contextmanager
def quiet_tifffile():
    """Collect tifffile's log records and warnings instead of printing them."""
    log = logging.getLogger("tifffile")
    h = _Log()
    propagate = log.propagate
    log.addHandler(h)
    log.propagate = False
    try:
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            yield h.records, w
    finally:
        log.removeHandler(h)
        log.propagate = propagate


_BROKEN = ("offset", "corrupt", "truncat", "failed to read", "invalid")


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
        except (ET.ParseError, ValueError):
            pass
    ij = tif.imagej_metadata or {}
    if dt is None and ij.get("finterval"):
        try:
            dt = float(ij["finterval"])
        except (TypeError, ValueError):
            dt = None
    if px is None:
        page = tif.pages[0]
        tag = page.tags.get("XResolution")
        unit = str(ij.get("unit", "")).lower()
        if tag is not None and unit in ("micron", "um", "µm", "\\u00b5m"):
            num, den = tag.value
            if num:
                px = den / num
    return px, dt


_TIME_UNITS_S = {"s": 1.0, "ms": 1e-3, "µs": 1e-6, "us": 1e-6, "min": 60.0, "h": 3600.0}


def _ome_plane_times(tif, plan: AxisPlan) -> np.ndarray | None:
    """``DeltaT`` of the OME planes of the frames read (T axis, chosen Z and C), in s; None if incomplete."""
    if plan.time != "T" or not (tif.is_ome and tif.ome_metadata):
        return None
    try:
        root = ET.fromstring(tif.ome_metadata)
    except ET.ParseError:
        return None
    pix = next((el for el in root.iter() if el.tag.endswith("Pixels")), None)
    if pix is None:
        return None
    z, c = plan.fixed.get("Z", 0), plan.fixed.get("C", 0)
    out = np.full(plan.n_frames, np.nan)
    for el in pix:
        if not el.tag.endswith("Plane") or el.get("DeltaT") is None:
            continue
        try:
            t, tz, tc = (int(el.get(k, 0)) for k in ("TheT", "TheZ", "TheC"))
            scale = _TIME_UNITS_S.get(el.get("DeltaTUnit", "s"))
            if tz == z and tc == c and 0 <= t < out.size and scale is not None:
                out[t] = float(el.get("DeltaT")) * scale
        except ValueError:
            return None
    return out if np.isfinite(out).all() and out.size > 1 else None


def _planar_frames(tif, page) -> bool:
    """Are the planes of these planar RGB(A) pages grey frames rather than colours?

    tifffile writes a ``(..., 3, Y, X)`` or ``(..., 4, Y, X)`` array given without
    ``photometric`` as RGB(A) pages with separate planes, the array's shape in the
    description: those planes are frames, not colours. One planar page of more
    than 8 bits per sample without that description is read as frames too (16-bit
    colour comes from cameras as interleaved RGB). Decided from the tags and the
    description, not from the shape.
    """
    import tifffile

    if page.photometric != tifffile.PHOTOMETRIC.RGB:
        return False
    if page.planarconfig != tifffile.PLANARCONFIG.SEPARATE or not page.axes.startswith("S"):
        return False
    if tif.is_shaped:
        try:
            shape = json.loads(page.description).get("shape") or []
        except (ValueError, AttributeError):
            shape = []
        if len(shape) >= 3 and shape[-3] == page.samplesperpixel:
            return True
    return len(tif.pages) == 1 and not tif.is_imagej and not tif.is_ome and page.bitspersample > 8


def _tiff_pixels(path, series, byteorder, axes, shape, paxes, pshape, pages, size, broken):
    """Where a series' pixels are: one page per plane (``paged``), a memory map of
    contiguous data (ImageJ files with one IFD), or the series read whole once.
    Raises ``broken(...)`` when the pixels reach past the end of the file."""
    outer_axes, outer_shape = axes[: len(axes) - len(paxes)], shape[: len(shape) - len(pshape)]
    paged = (axes.endswith(paxes) and shape[len(outer_shape):] == pshape
             and len(pages) == int(np.prod(outer_shape)) and all(p is not None for p in pages))
    if paged:
        ends = [max((o + c for o, c in zip(p.dataoffsets, p.databytecounts, strict=True)), default=0)
                for p in pages]
        k_bad = next((k for k, e in enumerate(ends) if e > size), None)
        if k_bad is not None:
            raise broken(f"page {k_bad} of {len(pages)} ends at byte {ends[k_bad]}, the file has {size}")
        return True, None, outer_axes, outer_shape
    if series.dataoffset is not None:
        if series.dataoffset + series.nbytes > size:
            raise broken(f"its {series.nbytes} bytes of pixels from byte {series.dataoffset} "
                         f"exceed the file's {size}")
        arr = np.memmap(path, dtype=series.dtype.newbyteorder(byteorder), mode="r", offset=series.dataoffset,
                        shape=shape)
        return False, arr, outer_axes, outer_shape
    if series.nbytes <= _MAX_IN_MEMORY_BYTES:
        return False, _LOAD, outer_axes, outer_shape
    raise InputFileError(f"{path}: the TIFF's {len(pages)} pages do not match its shape {shape} and it is "
                         f"too large ({series.nbytes / 2**30:.1f} GiB) to read at once; re-save it "
                         "as an ImageJ hyperstack or OME-TIFF.")


def open_tiff(path: Path, channel, z) -> Raw:
    import tifffile

    def broken(why):
        return InputFileError(f"{path}: the TIFF is truncated or corrupted ({why}); copy the file again "
                              "from the microscope or re-export it.")

    with quiet_tifffile() as (log, _warned):
        try:
            tif = tifffile.TiffFile(path)
        except Exception as exc:  # tifffile raises several types for broken files
            raise InputFileError(f"{path}: not a readable TIFF ({type(exc).__name__}: {exc}).") from None
        try:
            len(tif.pages)                                  # parses every IFD: a broken chain is logged now
            all_series = tif.series
            series = all_series[0]
            axes, shape = series.axes, tuple(series.shape)
            page = series.keyframe
            paxes, pshape = page.axes, tuple(page.shape)
            pages = list(series.pages)
            size = tif.filehandle.size
            ij = tif.imagej_metadata or {}
            planar = _planar_frames(tif, page)
            px, dt = _tiff_calibration(tif)
        except Exception as exc:
            tif.close()
            if any(k in str(exc).lower() for k in _BROKEN):
                raise broken(f"{type(exc).__name__}: {exc}") from None
            if isinstance(exc, IndexError):
                # tifffile found no page or series to read (a microgel TIFF cut to its first 700 kB: "list index out
                # of range", which told a new user's trial nothing)
                raise broken("no image could be read from it") from None
            raise InputFileError(f"{path}: not a readable TIFF ({type(exc).__name__}: {exc}).") from None
    bad = [r.getMessage() for r in log if r.levelno >= logging.ERROR
           and any(k in r.getMessage().lower() for k in _BROKEN)]
    notes = [f"tifffile: {r.getMessage()}" for r in log if r.levelno >= logging.WARNING and r.getMessage() not in bad]
    try:
        if bad:
            raise broken(bad[0])
        if len(all_series) > 1:
            others = ", ".join(f"{x.axes} {tuple(x.shape)}" for x in all_series[1:4])
            if tif.is_ome:
                raise InputFileError(f"{path}: the OME-TIFF holds {len(all_series)} images (positions or wells: "
                                     f"{axes} {shape}, {others}); labkit reads one time-lapse per file: "
                                     "export each image to its own file.")
            notes.append(f"the TIFF holds {len(all_series)} series; the first ({axes} {shape}) is read, "
                         f"not {others}")
        if 0 in shape:
            raise InputFileError(f"{path}: the TIFF holds no pixels (shape {shape}, axes {axes!r}).")
        n_planes = int(np.prod([s for s, a in zip(shape, axes, strict=True) if a not in "YXS"]))
        images = ij.get("images")
        if isinstance(images, int) and images > n_planes:
            raise broken(f"its ImageJ metadata announces {images} images, the file holds {n_planes}")
        if planar:
            k = axes.index("S")
            axes, paxes = axes[:k] + "I" + axes[k + 1:], "I" + paxes[1:]
            notes.append(f"planar RGB page(s) of {shape[k]} {page.dtype} planes, as tifffile stores a "
                         f"({shape[k]}, Y, X) array: the planes are read as frames, not colours")
        plan = plan_axes(axes, shape, channel=channel, z=z, source=str(path))
        paged, arr, outer_axes, outer_shape = _tiff_pixels(path, series, tif.byteorder, axes, shape, paxes, pshape,
                                                           pages, size, broken)
        notes.extend(plan.notes)
    except Exception:
        tif.close()
        raise
    cache = {}
    sizes = dict(zip(axes, shape, strict=True))

    def read(t, region):
        idx = plan.index(t)
        try:
            with quiet_tifffile():
                if paged:
                    k = (int(np.ravel_multi_index(tuple(idx.get(a, 0) for a in outer_axes), outer_shape))
                         if outer_axes else 0)
                    a, a_axes = pages[k].asarray(), paxes
                else:
                    if arr is _LOAD:
                        if "a" not in cache:
                            cache["a"] = series.asarray()
                        a = cache["a"]
                    else:
                        a = arr
                    a_axes = axes
                a = np.asarray(a).reshape([sizes[c] for c in a_axes])      # squeezed dims of the page
                return assemble(a, a_axes, idx, region, plan.sample, f"{path} frame {t}")
        except (InputFileError, ParameterError):
            raise
        except Exception as exc:
            raise InputFileError(f"{path}: frame {t} cannot be read ({type(exc).__name__}: {exc}); "
                                 "the file may be truncated.") from None

    h, w = plane_sizes(plan)
    stamps = _ome_plane_times(tif, plan)
    return Raw(plan.n_frames, h, w, read, px, dt, axes, sizes, notes, tif.close, stamps)

