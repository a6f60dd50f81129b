"""Radial fluorescence-intensity profile and intensity gradient of a packing (Fig. 2)."""

from __future__ import annotations

import math

import numpy as np

from labkit._docs import fill_doc
from labkit.errors import ParameterError

__all__ = ["radial_profile", "intensity_gradient"]

#: The parameters both readouts take (see :mod:`labkit._docs`).
_DOC = fill_doc({
    "frame": ("(M, N) array_like", "One grey frame (intensity, any units)."),
    "mask": ("(M, N) array_like of bool", "The packing's pixels."),
    "cx+cy": ("float", "The packing's centre, px."),
    "R": ("float", "The packing's radius, px (> 0)."),
})


def _radius_map(shape, cx, cy, R):
    rows, cols = shape
    y = (np.arange(rows, dtype=np.float32) - cy) ** 2
    x = (np.arange(cols, dtype=np.float32) - cx) ** 2
    return np.sqrt(np.add.outer(y, x)) / R


def _checked(frame, mask, cx, cy, R, r_map):
    """The frame and mask as arrays of one 2-D shape, after checking the circle (one-line ParameterErrors)."""
    img = np.asarray(frame, dtype=np.float32)
    if img.ndim != 2 or img.size == 0:
        raise ParameterError(f"frame must be a non-empty 2-D array (rows, cols), got shape {img.shape}.")
    m = np.asarray(mask)
    if m.shape != img.shape:
        raise ParameterError(f"mask must have the frame's shape {img.shape}, got {m.shape}; pass the mask of "
                             "this frame (segment_packing(frame).mask).")
    for name, v in (("cx", cx), ("cy", cy)):
        if not (isinstance(v, (int, float, np.number)) and math.isfinite(v)):
            raise ParameterError(f"{name} must be a finite number (px), got {v!r}.")
    if not (isinstance(R, (int, float, np.number)) and math.isfinite(R) and R > 0):
        raise ParameterError(f"R must be a finite packing radius > 0 (px), got {R!r}; pass the radius of the "
                             "packing's outline.")
    if r_map is not None and np.shape(r_map) != img.shape:
        raise ParameterError(f"r_map must have the frame's shape {img.shape}, got {np.shape(r_map)}.")
    return img, m.astype(bool, copy=False)


@_DOC
def intensity_gradient(frame, mask, cx, cy, R, *, split=0.9, rim_px=2.0, r_map=None):
    """``(mean I[r >= split R] - mean I[r < split R]) / mean I[r < split R]``, background-subtracted.

    Means are over packing pixels (``mask`` and ``r <= R - rim_px``: the outermost
    ``rim_px`` are blurred into the background and would bias the outer mean);
    the background is the median of the pixels outside the packing (outside
    ``mask`` dilated by 5 px).

    {params: frame, mask, cx+cy, R}
    split : float
        Inner/outer split, over R, in (0, 1).
    rim_px : float
        Outermost pixels left out, px (>= 0).
    r_map : (M, N) ndarray, optional
        ``r / R`` of every pixel, if already computed.

    Returns
    -------
    gradient : float
        Relative excess of the outer mean over the inner one (NaN when either is empty).
    background : float
        The background level, in the frame's units.

    Raises
    ------
    ParameterError
        A mask of another shape, a centre that is not finite, R not finite and > 0,
        ``split`` outside (0, 1) or ``rim_px`` negative.

    Examples
    --------
    >>> yy, xx = np.mgrid[:40, :40]
    >>> r = np.hypot(yy - 20, xx - 20)
    >>> g, bg = intensity_gradient(np.where(r < 15, 1.0 + (r >= 12), 0.0), r < 15, 20.0, 20.0, 15.0, split=0.8)
    >>> round(g, 2), bg
    (1.0, 0.0)
    """
    import cv2

    img, mask = _checked(frame, mask, cx, cy, R, r_map)
    if not 0 < split < 1:
        raise ParameterError(f"split must lie in (0, 1) as a fraction of R, got {split!r}; 0.9 is the default.")
    if not (math.isfinite(rim_px) and rim_px >= 0):
        raise ParameterError(f"rim_px must be a finite number >= 0 (px), got {rim_px!r}; 2.0 is the default.")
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


@_DOC
def radial_profile(frame, mask, cx, cy, R, *, background=0.0, n_bins=40, r_map=None):
    """Mean background-subtracted intensity of packing pixels in ``n_bins`` bins of ``r / R`` in [0, 1].

    {params: frame, mask, cx+cy, R}
    background : float
        Subtracted from every pixel, in the frame's units.
    n_bins : int
        Number of bins of ``r / R`` (>= 1).
    r_map : (M, N) ndarray, optional
        ``r / R`` of every pixel, if already computed.

    Returns
    -------
    r_centres : (n_bins,) ndarray
        Bin centres, over R.
    profile : (n_bins,) ndarray
        Mean intensity in each bin, in the frame's units; NaN where a bin is empty.

    Raises
    ------
    ParameterError
        A mask of another shape, a centre that is not finite, R not finite and > 0,
        or ``n_bins`` not an integer >= 1.

    Examples
    --------
    >>> yy, xx = np.mgrid[:40, :40]
    >>> r_c, prof = radial_profile(np.ones((40, 40)), np.hypot(yy - 20, xx - 20) < 15, 20.0, 20.0, 15.0, n_bins=3)
    >>> r_c.round(3).tolist(), prof.tolist()
    ([0.167, 0.5, 0.833], [1.0, 1.0, 1.0])
    """
    img, mask = _checked(frame, mask, cx, cy, R, r_map)
    if isinstance(n_bins, bool) or not isinstance(n_bins, (int, np.integer)) or n_bins < 1:
        raise ParameterError(f"n_bins must be an integer >= 1, got {n_bins!r}; 40 is the default.")
    if not math.isfinite(background):
        raise ParameterError(f"background must be a finite intensity, got {background!r}.")
    r = _radius_map(img.shape, cx, cy, R) if r_map is None else r_map
    sel = mask & (r <= 1.0)
    k = np.minimum((r[sel] * n_bins).astype(np.int64), n_bins - 1)
    s = np.bincount(k, weights=img[sel] - background, minlength=n_bins)
    c = np.bincount(k, minlength=n_bins)
    with np.errstate(invalid="ignore", divide="ignore"):
        prof = np.where(c > 0, s / c, np.nan)
    return (np.arange(n_bins) + 0.5) / n_bins, prof
