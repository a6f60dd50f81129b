"""The pieces every format reader shares: what it returns, and how a frame is cut out (private)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from labkit.errors import InputFileError
from labkit.io._axes import AxisPlan

LUMA = np.array([0.299, 0.587, 0.114], np.float32)   # ITU-R BT.601 luma weights of R, G, B


@dataclass
class Raw:
    """What a format reader returns: the file's frames before ``frames=``."""

    n: int
    height: int
    width: int
    read: object               # read(t, (y0, y1, x0, x1)) -> 2-D float32
    pixel_size_um: float | None = None
    interval_s: float | None = None
    axes: str = "TYX"
    sizes: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    close: object = None
    timestamps_s: np.ndarray | None = None      # time of every frame of the file, s (OME DeltaT)


def assemble(a, axes: str, idx: dict, region, sample, source: str) -> np.ndarray:
    """Index an array with ``axes`` down to a 2-D float32 frame: ``idx`` for the
    stack axes, ``region = (y0, y1, x0, x1)`` for Y and X, ``sample`` (or luminance) for S."""
    key = []
    kept = []
    y0, y1, x0, x1 = region
    for ax in axes:
        if ax == "Y":
            key.append(slice(y0, y1))
            kept.append(ax)
        elif ax == "X":
            key.append(slice(x0, x1))
            kept.append(ax)
        elif ax == "S":
            key.append(slice(None))
            kept.append(ax)
        else:
            key.append(idx.get(ax, 0))
    f = np.asarray(a[tuple(key)])
    order = [kept.index(c) for c in "YXS" if c in kept]
    f = np.transpose(f, order)
    if f.ndim == 3:
        f = f[..., sample] if sample is not None else f[..., :3].astype(np.float32) @ LUMA  # ITU-R BT.601 luma
    if f.ndim != 2 or f.size == 0:
        raise InputFileError(f"{source}: a frame has shape {f.shape}; expected (rows, cols) with pixels.")
    with np.errstate(over="ignore"):                 # float64 beyond float32: inf, which check_frame reports
        return np.ascontiguousarray(f, dtype=np.float32)


def plane_sizes(plan: AxisPlan) -> tuple[int, int]:
    s = dict(zip(plan.axes, plan.shape, strict=True))
    return s["Y"], s["X"]


