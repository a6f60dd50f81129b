"""Radial fluorescence-intensity profile and intensity gradient of a packing (Fig. 2)."""

from __future__ import annotations

import numpy as np

__all__ = ["radial_profile", "intensity_gradient"]


def _radius_map(shape, cx, cy, R):
    rows, cols = shape
    y = (np.arange(rows, dtype=np.float32) - cy) ** 2
    x = (np.arange(cols, dtype=np.float32) - cx) ** 2
    return np.sqrt(np.add.outer(y, x)) / R


def intensity_gradient(frame, mask, cx, cy, R, *, split=0.9, rim_px=2.0, r_map=None):
    """``(mean I[r >= split R] - mean I[r < split R]) / mean I[r < split R]``, background-subtracted.

    Means are over packing pixels (``mask`` and ``r <= R - rim_px``: the outermost
    ``rim_px`` are blurred into the background and would bias the outer mean);
    the background is the median of the pixels outside the packing (outside
    ``mask`` dilated by 5 px). Returns ``(gradient, background)``.
    """
    import cv2

    img = np.asarray(frame, dtype=np.float32)
    r = _radius_map(img.shape, cx, cy, R) if r_map is None else r_map
    outside = ~(cv2.dilate(mask.astype(np.uint8), np.ones((11, 11), np.uint8)) > 0)
    bg = float(np.median(img[::2, ::2][outside[::2, ::2]])) if outside.any() else 0.0
    pack = mask & (r <= 1.0 - rim_px / R)
    inner = pack & (r < split)
    outer = pack & (r >= split)
    if not inner.any() or not outer.any():
        return float("nan"), bg
    i_in = float(img[inner].mean()) - bg
    i_out = float(img[outer].mean()) - bg
    return (i_out - i_in) / i_in, bg


def radial_profile(frame, mask, cx, cy, R, *, background=0.0, n_bins=40, r_map=None):
    """Mean background-subtracted intensity of packing pixels in ``n_bins`` bins of ``r / R`` in [0, 1].

    Returns ``(r_centres, profile)``; empty bins are NaN.
    """
    img = np.asarray(frame, dtype=np.float32)
    r = _radius_map(img.shape, cx, cy, R) if r_map is None else r_map
    sel = mask & (r <= 1.0)
    k = np.minimum((r[sel] * n_bins).astype(np.int64), n_bins - 1)
    s = np.bincount(k, weights=img[sel] - background, minlength=n_bins)
    c = np.bincount(k, minlength=n_bins)
    with np.errstate(invalid="ignore", divide="ignore"):
        prof = np.where(c > 0, s / c, np.nan)
    return (np.arange(n_bins) + 0.5) / n_bins, prof
