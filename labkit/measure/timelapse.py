"""Measure every frame of a drying-packing time-lapse (the engine of ``labkit analyze``).

Frames are processed in blocks by worker processes, each reading its own frames
lazily from the file, so memory stays at a few frames whatever the stack length.
Per frame: outline (:mod:`labkit.measure.packing`), intensity gradient and radial profile
(:mod:`.fluorescence`), the bead scale (:mod:`.scale`), cracks, pores and
clusters inside the outline (:func:`.cracks.measure_cracks`) with the crack
counts at the thresholds moved by their uncertainty, and the legacy ring
readout (:func:`.cracks.find_cracks`, column ``ring_crack_angle_deg`` only).

Every frame gets a ``status``: ``ok``; ``no packing`` (nothing found: the row
is NaN and the reason is in ``error``); ``all cracks`` (no cluster of packing
is left, or cracks cover more than half the outline: the numbers are kept but
are not a packing's).
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field

import numpy as np

__all__ = ["AnalysisOptions", "FrameResult", "measure_frame", "measure_stack", "ALL_CRACKS_FRACTION"]

#: A frame whose cracks cover more than this fraction of the outline is flagged ``all cracks``.
ALL_CRACKS_FRACTION = 0.5


@dataclass(frozen=True)
class AnalysisOptions:
    """Settings of the per-frame measurement (``labkit analyze``'s options).

    ``bead_radius_px``: the bead scale used by the crack thresholds in every frame (None: measured in
    each frame from the autocorrelation, else ``fallback_bead_radius_px``). ``min_gap``, ``void_level``,
    ``crack_length``, ``crack_area``: the thresholds of :class:`labkit.measure.cracks.CrackThresholds`.
    ``ring``, ``min_crack_deg``: the legacy ring readout only.
    """

    polarity: str = "auto"
    smooth_px: float = 1.0
    close_px: int = 2
    ring: float = 0.9
    split: float = 0.9
    min_crack_deg: float = 1.0
    n_bins: int = 40
    channel: object = None
    bead_radius_px: float | None = None
    fallback_bead_radius_px: float | None = None
    min_gap: float = 0.25
    void_level: float | None = None
    crack_length: float = 0.8
    crack_area: float = 0.6
    sensitivity: bool = True

    def to_dict(self):
        return asdict(self)

    def thresholds(self):
        from labkit.measure.cracks import CrackThresholds

        return CrackThresholds(min_gap=self.min_gap, void_level=self.void_level, crack_length=self.crack_length,
                               crack_area=self.crack_area)


@dataclass
class FrameResult:
    """The measurements of one frame (pixel units; see the module docstring for ``status``)."""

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
    status: str = "ok"
    bead_radius_px: float = np.nan
    bead_scale_px: float = np.nan
    bead_scale_contrast: float = np.nan
    outline_area_px: float = np.nan
    crack_area_px: float = np.nan
    crack_area_fraction: float = np.nan
    pore_area_px: float = np.nan
    n_clusters: int = 0
    mean_cluster_beads: float = np.nan
    largest_cluster_fraction: float = np.nan
    n_segments: int = 0
    n_junctions: int = 0
    skeleton_length_px: float = np.nan
    ring_crack_angle_deg: float = np.nan
    clusters: list = field(default_factory=list)
    moved: dict = field(default_factory=dict)
    hull_radius_px: float = np.nan      # the tip outline (segment_packing's hull circle), for the Biot fit


def measure_frame(img, index, opts: AnalysisOptions, *, keep=False):
    """All measurements of one frame; with ``keep`` also ``(PackingMeasurement, CrackFrame)`` for overlays.

    Parameters
    ----------
    img : (M, N) ndarray
        The frame.
    index : int
        Its frame number.
    opts : AnalysisOptions
    keep : bool
        Return ``(FrameResult, (packing, cracks))`` instead of the FrameResult alone.

    Returns
    -------
    FrameResult, or (FrameResult, tuple or None)

    Examples
    --------
    >>> from labkit.synth import render_disk
    >>> img, _ = render_disk((200, 200), center=(99.5, 100.2), radius_px=80)
    >>> r = measure_frame(img, 0, AnalysisOptions(bead_radius_px=6.0))
    >>> r.status, r.n_cracks, r.n_clusters
    ('ok', 0, 1)
    >>> measure_frame(img * 0, 1, AnalysisOptions()).status
    'no packing'
    """
    from labkit.errors import LabkitError
    from labkit.measure.cracks import find_cracks, measure_cracks
    from labkit.measure.fluorescence import _radius_map, intensity_gradient, radial_profile
    from labkit.measure.packing import segment_packing
    from labkit.measure.scale import bead_scale

    try:
        m = segment_packing(img, polarity=opts.polarity, smooth_px=opts.smooth_px, close_px=opts.close_px)
    except LabkitError as exc:
        res = FrameResult(index, error=str(exc), status="no packing")
        return (res, None) if keep else res
    r_map = _radius_map(img.shape, m.center_x, m.center_y, m.radius_px)
    raw = img if m.polarity == "bright" else -img   # intensities of a dark packing are measured inverted
    grad, bg = intensity_gradient(raw, m.mask, m.center_x, m.center_y, m.radius_px, split=opts.split, r_map=r_map)
    _, prof = radial_profile(raw, m.mask, m.center_x, m.center_y, m.radius_px, background=bg, n_bins=opts.n_bins,
                             r_map=r_map)
    ring_total, _ = find_cracks(m.solid, m.center_x, m.center_y, m.radius_px, ring=opts.ring,
                                min_angle_deg=opts.min_crack_deg)
    scale = bead_scale(m.flat, m.center_x, m.center_y, m.radius_px)
    rb = opts.bead_radius_px
    if rb is None:
        rb = scale.radius_px if np.isfinite(scale.radius_px) else opts.fallback_bead_radius_px
    if rb is None or not np.isfinite(rb):
        rb = 0.06 * m.radius_px   # nothing better: about a 187-bead disk's bead (R_pack / R_b = 15)
    cf = measure_cracks(m.flat, m.solid, m.center_x, m.center_y, rb, radius_px=m.radius_px, parts=m.parts,
                        blur_sigma_px=m.edge_sigma_px,
                        thresholds=opts.thresholds(),
                        sensitivity=(-1, 1) if opts.sensitivity else ())
    areas = np.array([c["area_px"] for c in cf.clusters])
    status = "ok"
    if cf.n_clusters == 0 or cf.crack_area_fraction > ALL_CRACKS_FRACTION:
        status = "all cracks"
    res = FrameResult(index, m.center_x, m.center_y, m.radius_px, m.area_px, grad, bg, cf.crack_angle_deg,
                      cf.n_cracks, cf.cracks, prof, "", status, float(rb), scale.radius_px, scale.contrast,
                      cf.outline_area_px, cf.crack_area_px, cf.crack_area_fraction, cf.pore_area_px, cf.n_clusters,
                      float(areas.mean() / (np.pi * rb * rb)) if areas.size else np.nan,
                      float(areas.max() / cf.outline_area_px) if areas.size else np.nan,
                      cf.n_segments, cf.n_junctions, cf.skeleton_length_px, ring_total, cf.clusters,
                      {str(k): v for k, v in cf.moved.items()}, m.hull_radius_px)
    return (res, (m, cf)) if keep else res


def _block(args):
    from labkit.io import open_stack

    path, open_kwargs, indices, opts = args
    with open_stack(path, **open_kwargs) as st:            # the same selection (channel, z, frames, crop)
        return [measure_frame(st[i], i, opts) for i in indices]


def measure_stack(path, opts: AnalysisOptions, *, n_frames, workers=2, block=16, progress=None, frames=None,
                  open_kwargs=None):
    """Measure frames 0 to n_frames - 1 (or the given ``frames``) of the stack at ``path``; a list of FrameResult.

    ``open_kwargs`` reopen the stack in each worker with the caller's selection
    (:attr:`labkit.io.Stack.open_kwargs`: channel, z, frames, crop).
    """
    idx = list(range(n_frames)) if frames is None else [int(i) for i in frames]
    blocks = [idx[s:s + block] for s in range(0, len(idx), block)]
    kw = {"channel": opts.channel} if open_kwargs is None else dict(open_kwargs)
    jobs = [(str(path), kw, b, opts) for b in blocks]
    out = []
    if workers <= 1 or len(blocks) == 1:
        for j in jobs:
            out.extend(_block(j))
            if progress:
                progress(len(j[2]))
        return out
    ex = ProcessPoolExecutor(max_workers=workers)
    try:
        for res in ex.map(_block, jobs):
            out.extend(res)
            if progress:
                progress(len(res))
    except BaseException:
        # Ctrl-C (or an error): the queued blocks dropped, and the workers interrupted in the blocks they are
        # measuring, as a Ctrl-C at a terminal does (the whole process group gets it). Leaving the pool's context
        # instead waits for those blocks (`labkit analyze` took 1.2-2.0 s to stop; 0.3-0.4 s so). Not terminated:
        # a worker killed under the pool's manager thread raised InvalidStateError there, once in eight runs
        import os
        import signal

        pids = list(getattr(ex, "_processes", None) or {})                # (shutdown forgets them)
        ex.shutdown(wait=False, cancel_futures=True)
        for pid in pids:
            try:
                os.kill(pid, signal.SIGINT)
            except (ProcessLookupError, OSError):                        # (already gone)
                pass
        raise
    ex.shutdown()
    return out
