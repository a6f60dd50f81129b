"""Filled masks of beads seen only by their rim (phase contrast, brightfield at focus): `edge_filled_image`.

A phase-contrast microgel differs from the background by a thin bright and dark rim and a faint
shading: its interior is at the background's level, so neither an intensity threshold nor a
half-level edge finds it. Its rim, however, is a closed curve of strong gradient. The frame's
gradient magnitude is thresholded, gaps in the rims closed, and the holes they enclose filled
(also against each border of the frame, for beads cut by it): each bead becomes a filled disk,
which the distance-transform seeds and the ray refinement of `labkit.measure.beads` size like
a bright bead. The disk's edge is the outer edge of the rim's gradient band; the band's inner
edge bounds the bead's core, and the radius is taken half-way between the two (the band's
centre line, the rim's, where the band is symmetric about it).

Images are ``(row, col)``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["edge_filled_image"]

_SMOOTH_PX = 2.0    # the frame is smoothed by 2 px before its gradient (rims 2-5 px wide on the microgels)
_K_MAD = 2.5        # a rim pixel's gradient exceeds the frame's median by 2.5 robust standard deviations (3: 22 of the
#                     27 microgels of 2024-01-30, 2.5: 24 and one false, 2: 24 and two false)
_CLOSE_PX = 15      # gaps in a rim up to 15 px are closed (where a relief rim turns from bright to dark, its gradient
#                     vanishes over 5-15 px on the two microgel images), but at most half the smallest radius


def _fill_holes_and_border_cuts(edge):
    """Holes of ``edge`` (bool) filled, and the regions it encloses with any one border of the frame."""
    from scipy.ndimage import binary_fill_holes

    out = binary_fill_holes(edge)
    for side in range(4):       # a bead cut by one border: its arc and that border enclose it
        p = np.pad(edge, 1, constant_values=False)
        if side == 0:
            p[0, :] = True
        elif side == 1:
            p[-1, :] = True
        elif side == 2:
            p[:, 0] = True
        else:
            p[:, -1] = True
        out |= binary_fill_holes(p)[1:-1, 1:-1]
    return out


def edge_filled_image(img, rmin, rmax, *, inner=False):
    """Float image, 1 inside beads outlined by a closed rim of strong gradient and 0 elsewhere (blurred 2 px).

    Parameters
    ----------
    img : ndarray, shape (rows, cols)
        Grey frame.
    rmin, rmax : float
        Expected radius range, px (rim gaps are closed over at most half of ``rmin``).

    inner : bool
        Also return the filled mask less the rims' gradient band (the beads' cores): the rim's
        centre line lies half-way between the outer edge of the filled mask and the core's edge.

    Returns
    -------
    ndarray, shape (rows, cols), float32
        The filled mask, smoothed by 2 px so that the ray refinement finds a sub-pixel edge (and,
        with ``inner``, the core, likewise).

    Examples
    --------
    >>> yy, xx = np.mgrid[:120, :160]
    >>> ring = np.abs(np.hypot(xx - 80, yy - 60) - 30) < 1.5      # a thin rim, interior at background
    >>> f = edge_filled_image(100 + 20 * ring.astype(float), 25, 35)
    >>> bool(f[60, 80] > 0.9), bool(f[5, 5] < 0.1)
    (True, True)
    """
    import cv2
    from scipy.stats import median_abs_deviation

    f = np.asarray(img, dtype=np.float32)
    g = cv2.GaussianBlur(f, (0, 0), min(_SMOOTH_PX, max(1.0, rmin / 6)))
    mag = cv2.magnitude(cv2.Sobel(g, cv2.CV_32F, 1, 0), cv2.Sobel(g, cv2.CV_32F, 0, 1))
    s = mag[::4, ::4]                       # statistics on every 4th row and column; most of the frame is background
    med = float(np.median(s))
    mad = float(median_abs_deviation(s, axis=None, scale="normal"))
    edge = (mag > med + _K_MAD * mad).astype(np.uint8)
    d = max(3, min(_CLOSE_PX, 2 * int(0.25 * rmin) + 1))
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (d, d))
    edge = cv2.morphologyEx(edge, cv2.MORPH_CLOSE, k).astype(bool)
    filled = _fill_holes_and_border_cuts(edge).astype(np.uint8)
    filled = cv2.morphologyEx(filled, cv2.MORPH_OPEN, k)   # spurs, dust and the unfilled rims' lines go
    if not inner:
        return cv2.GaussianBlur(filled.astype(np.float32), (0, 0), _SMOOTH_PX)
    core = (filled.astype(bool) & ~edge).astype(np.float32)  # inside the rim's gradient band
    return (cv2.GaussianBlur(filled.astype(np.float32), (0, 0), _SMOOTH_PX),
            cv2.GaussianBlur(core, (0, 0), _SMOOTH_PX))
