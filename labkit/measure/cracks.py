"""Cracks at the periphery: angular intervals where the ring r = 0.9 R(t) crosses void (Figs. 1-2).

The ring is sampled on the packing mask of :func:`labkit.measure.packing.segment_packing`
before hole filling (``solid``: gaps between beads closed, voids inside the
packing kept, so a crack that has not reached the edge counts where it crosses
the ring); runs of void wider than ``min_angle_deg``
are cracks. For each crack: its centre angle, width and its depth, how far
inward from the periphery the void reaches along its centre line (over R).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Crack", "find_cracks", "crack_events"]


@dataclass(frozen=True)
class Crack:
    angle_deg: float
    width_deg: float
    depth: float   # how far inward from the periphery the void reaches on the centre line, over R


def _sample(mask, x, y):
    xi = np.clip(np.rint(x).astype(np.int64), 0, mask.shape[1] - 1)
    yi = np.clip(np.rint(y).astype(np.int64), 0, mask.shape[0] - 1)
    inside = (x >= -0.5) & (x <= mask.shape[1] - 0.5) & (y >= -0.5) & (y <= mask.shape[0] - 0.5)
    return mask[yi, xi] & inside


def find_cracks(mask, cx, cy, R, *, ring=0.9, min_angle_deg=1.0, n_samples=2880):
    """Cracks crossing the ring ``r = ring R``; returns ``(total_angle_deg, [Crack, ...])``.

    ``total_angle_deg`` sums the void on the ring, including runs narrower than
    ``min_angle_deg`` (which are not counted as cracks).
    """
    th = np.arange(n_samples) * (2 * np.pi / n_samples)
    on = _sample(mask, cx + ring * R * np.cos(th), cy + ring * R * np.sin(th))
    void = ~on
    step = 360.0 / n_samples
    total = float(void.sum()) * step
    if not void.any():
        return 0.0, []
    if void.all():
        return 360.0, [Crack(0.0, 360.0, 1.0)]
    # runs of void, joined across 0/360
    start = int(np.argmax(on))                     # rotate so that the sequence starts on packing
    v = np.roll(void, -start)
    d = np.diff(np.concatenate([[0], v.astype(np.int8), [0]]))
    begins, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    cracks = []
    rr = np.linspace(ring, 0.0, 200)
    for b, e in zip(begins, ends, strict=True):
        width = (e - b) * step
        if width < min_angle_deg:
            continue
        centre = np.deg2rad(((b + e - 1) / 2 * step + start * step) % 360.0)
        on_line = _sample(mask, cx + rr * R * np.cos(centre), cy + rr * R * np.sin(centre))
        first = int(np.argmax(on_line)) if on_line.any() else len(rr) - 1
        cracks.append(Crack(float(np.rad2deg(centre)), float(width), float(1.0 - rr[first])))
    return total, cracks


def crack_events(time_s, total_angle_deg, *, closed_fraction=0.1):
    """Opening and self-closing over time from the total crack angle.

    Returns a dict: ``time_max_angle_s`` and ``max_angle_deg`` (the largest total
    angle), ``opening_time_s`` (first frame with any crack angle) and
    ``closure_time_s`` (first time after the maximum when the total angle falls
    below ``closed_fraction`` of the maximum; None if it never does).
    """
    t = np.asarray(time_s, dtype=float)
    a = np.asarray(total_angle_deg, dtype=float)
    ok = np.isfinite(a)
    if not ok.any() or np.nanmax(a) <= 0:
        return {"max_angle_deg": 0.0, "time_max_angle_s": None, "opening_time_s": None, "closure_time_s": None}
    k = int(np.nanargmax(a))
    opening = t[np.flatnonzero(a > 0)[0]]
    after = np.flatnonzero((np.arange(len(a)) > k) & (a < closed_fraction * a[k]))
    return {"max_angle_deg": float(a[k]), "time_max_angle_s": float(t[k]), "opening_time_s": float(opening),
            "closure_time_s": float(t[after[0]]) if after.size else None}
