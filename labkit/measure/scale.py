"""The bead scale of a packing from its image: half the nearest-neighbour distance of the autocorrelation.

The beads of a packing repeat at their centre-to-centre distance ``d``: the
radially averaged autocorrelation of the packing's interior (high-passed, so
the slow intensity gradient of drying does not dominate) has its highest
side peak at ``d``. The bead scale is ``d / 2``: the bead radius of a packing
of touching beads, a little less than it where the beads are pressed together
(``d = 1.78 R`` at ``delta_wet = 0.22`` in labkit's DEM packings; the DEM
radius is meant as the radius of the free bead). Where the beads are not seen
(wet beads of uniform brightness, only the pores show) the peak is low and the
scale is reported as NaN with its ``contrast``, so that a caller can fall back
to a given radius.
"""

from __future__ import annotations

import functools

import numpy as np

from labkit.errors import ParameterError

__all__ = ["BeadScale", "bead_scale"]

#: Smallest autocorrelation side peak (over the zero-lag value) that counts as a measured scale.
#: Measured on labkit's DEM renders at 8-16 px per bead radius: 0.11-0.21 where the beads are seen
#: (dried beads brighter than their pores), 0.007-0.028 on wet frames where only the pores show.
MIN_CONTRAST = 0.05


class BeadScale(tuple):
    """``(radius_px, contrast)``: the bead scale in px (NaN if not measured) and the peak height."""

    __slots__ = ()

    def __new__(cls, radius_px, contrast):
        return super().__new__(cls, (float(radius_px), float(contrast)))

    @property
    def radius_px(self) -> float:
        return self[0]

    @property
    def contrast(self) -> float:
        return self[1]


@functools.lru_cache(maxsize=8)
def _window_and_rings(n):
    """The ``n x n`` Hann window (float32) and each pixel's ring (distance from the centre of the shifted
    autocorrelation, rounded) for the radial average; the same for every frame of a stack, so kept."""
    win = np.outer(np.hanning(n), np.hanning(n)).astype(np.float32)
    yy, xx = np.indices((n, n))
    k = np.rint(np.hypot(yy - n // 2, xx - n // 2)).astype(np.int64).ravel()
    win.flags.writeable = False
    k.flags.writeable = False
    return win, k


def bead_scale(image, center_x, center_y, radius_px, *, max_half_px=128, min_contrast=MIN_CONTRAST) -> BeadScale:
    """Half the bead centre-to-centre distance, from the autocorrelation of the packing's interior.

    Parameters
    ----------
    image : (M, N) ndarray
        The frame, background-flattened or not (a high-pass removes slow gradients).
    center_x, center_y, radius_px : float
        The packing's outline (px), e.g. from :func:`labkit.measure.packing.segment_packing`.
    max_half_px : int
        Half-size of the square crop around the centre (px); the crop also stays
        within ``0.7 radius_px / sqrt(2)`` of the centre.
    min_contrast : float
        Smallest side peak over the zero-lag value that counts (see :data:`MIN_CONTRAST`).

    Returns
    -------
    BeadScale
        ``(radius_px, contrast)``; ``radius_px`` is NaN where the peak is below ``min_contrast``.

    Raises
    ------
    ParameterError
        ``radius_px`` not a positive finite number, or ``center_x`` / ``center_y`` not finite.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.synth import render_beads
    >>> d = 16.0                                          # touching beads of radius 8 px on a hexagonal lattice
    >>> pos = np.array([[30 + d * i + d / 2 * (j % 2), 30 + d * np.sqrt(3) / 2 * j]
    ...                 for i in range(16) for j in range(18)])
    >>> img, _ = render_beads(pos, np.full(len(pos), 8.0), np.ones(len(pos)), (320, 320), seed=1)
    >>> s = bead_scale(img, 160.0, 160.0, 130.0)
    >>> round(s.radius_px)
    8
    """
    import cv2

    if not (np.isfinite(radius_px) and radius_px > 0):
        raise ParameterError(f"radius_px must be a finite number > 0 (the packing radius in px), got {radius_px!r}.")
    for name, v in (("center_x", center_x), ("center_y", center_y)):
        if not np.isfinite(v):
            raise ParameterError(f"{name} must be a finite number (the packing's centre in px), got {v!r}; pass "
                                 "the centre of a segmented outline.")
    img = np.asarray(image, dtype=np.float32)
    h = int(min(max_half_px, 0.7 * radius_px / np.sqrt(2)))
    r0, c0 = round(center_y), round(center_x)
    crop = img[max(r0 - h, 0):r0 + h, max(c0 - h, 0):c0 + h]
    if min(crop.shape) < 16:
        return BeadScale(np.nan, 0.0)
    n = min(crop.shape)
    crop = crop[:n, :n] - cv2.GaussianBlur(crop[:n, :n], (0, 0), n / 8)   # high-pass: the drying gradient out
    win, k = _window_and_rings(n)
    crop = (crop - crop.mean()) * win
    f = cv2.dft(crop, flags=cv2.DFT_COMPLEX_OUTPUT)
    power = f[..., 0] ** 2 + f[..., 1] ** 2                                # Wiener-Khinchin: |F|^2
    ac = cv2.idft(np.stack([power, np.zeros_like(power)], -1), flags=cv2.DFT_SCALE | cv2.DFT_REAL_OUTPUT)
    ac = np.fft.fftshift(ac)
    prof = np.bincount(k, ac.ravel()) / np.maximum(np.bincount(k), 1)
    prof = prof[: n // 2] / prof[0]
    lag = np.arange(len(prof))
    peak = (lag >= 3) & (lag < len(prof) - 1)
    peak[1:-1] &= (prof[1:-1] > prof[:-2]) & (prof[1:-1] >= prof[2:])
    peak[[0, -1]] = False
    if not peak.any():
        return BeadScale(np.nan, 0.0)
    i = int(np.flatnonzero(peak)[np.argmax(prof[peak])])
    c = float(prof[i])
    y0, y1, y2 = prof[i - 1], prof[i], prof[i + 1]
    den = y0 - 2 * y1 + y2
    d = i + (0.5 * (y0 - y2) / den if den != 0 else 0.0)                   # parabolic sub-pixel peak
    return BeadScale(d / 2 if c >= min_contrast else np.nan, c)
