"""Measure every frame of a drying-packing time-lapse (the engine of ``labkit analyze``).

Frames are processed in blocks by worker processes, each reading its own frames
lazily from the file, so memory stays at a few frames whatever the stack length.
Per frame: outline (:mod:`.packing`), intensity gradient and radial profile
(:mod:`.fluorescence`), cracks on the ring (:mod:`.cracks`). A frame that cannot
be measured (empty, uniform) gives a row of NaN and an entry in ``failed``.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field

import numpy as np

__all__ = ["AnalysisOptions", "measure_frame", "measure_stack"]


@dataclass(frozen=True)
class AnalysisOptions:
    polarity: str = "auto"
    smooth_px: float = 1.0
    close_px: int = 2
    ring: float = 0.9
    split: float = 0.9
    min_crack_deg: float = 1.0
    n_bins: int = 40
    channel: object = None

    def to_dict(self):
        return asdict(self)


@dataclass
class FrameResult:
    frame: int
    center_x_px: float = np.nan
    center_y_px: float = np.nan
    radius_px: float = np.nan
    area_px: float = np.nan
    intensity_gradient: float = np.nan
    background: float = np.nan
    crack_angle_deg: float = np.nan
    n_cracks: int = 0
    cracks: list = field(default_factory=list)
    profile: np.ndarray | None = None
    error: str = ""


def measure_frame(img, index, opts: AnalysisOptions, *, keep=False):
    """All measurements of one frame; with ``keep`` also the segmentation (for overlays)."""
    from labkit.errors import LabkitError
    from labkit.measure.cracks import find_cracks
    from labkit.measure.fluorescence import _radius_map, intensity_gradient, radial_profile
    from labkit.measure.packing import segment_packing

    try:
        m = segment_packing(img, polarity=opts.polarity, smooth_px=opts.smooth_px, close_px=opts.close_px)
    except LabkitError as exc:
        return (FrameResult(index, error=str(exc)), None) if keep else FrameResult(index, error=str(exc))
    r_map = _radius_map(img.shape, m.center_x, m.center_y, m.radius_px)
    raw = img if m.polarity == "bright" else -img   # intensities of a dark packing are measured inverted
    grad, bg = intensity_gradient(raw, m.mask, m.center_x, m.center_y, m.radius_px, split=opts.split, r_map=r_map)
    _, prof = radial_profile(raw, m.mask, m.center_x, m.center_y, m.radius_px, background=bg, n_bins=opts.n_bins,
                             r_map=r_map)
    total, cracks = find_cracks(m.solid, m.center_x, m.center_y, m.radius_px, ring=opts.ring,
                                min_angle_deg=opts.min_crack_deg)
    res = FrameResult(index, m.center_x, m.center_y, m.radius_px, m.area_px, grad, bg, total, len(cracks),
                      [asdict(c) for c in cracks], prof)
    return (res, m) if keep else res


def _block(args):
    from labkit.io import open_stack

    path, channel, indices, opts = args
    with open_stack(path, channel=channel) as st:
        return [measure_frame(st[i], i, opts) for i in indices]


def measure_stack(path, opts: AnalysisOptions, *, n_frames, workers=2, block=16, progress=None):
    """Measure frames ``0 .. n_frames-1`` of the stack at ``path``; returns a list of FrameResult."""
    blocks = [list(range(s, min(s + block, n_frames))) for s in range(0, n_frames, block)]
    jobs = [(str(path), opts.channel, b, opts) for b in blocks]
    out = []
    if workers <= 1 or len(blocks) == 1:
        for j in jobs:
            out.extend(_block(j))
            if progress:
                progress(len(j[2]))
        return out
    with ProcessPoolExecutor(max_workers=workers) as ex:
        for res in ex.map(_block, jobs):
            out.extend(res)
            if progress:
                progress(len(res))
    return out
