"""Bead detection, sub-pixel sizing and tracking on swelling (or drying) stacks.

0. **Touching beads** (`separation_seeds`, the default when the polarity is known): the peaks of
   the distance transform of the beads' mask (a local threshold) are the candidates, one per bead
   however tightly packed; rays of those beads that meet a contact take the bottom of the dip
   between the two beads as their edge. When their circles cover under half of the mask, beads
   seen only by a closed rim (phase contrast: the interior at the background's level) are looked
   for in the filled mask of strong gradients (`labkit.measure._beadfill`); where those circles
   too cover under half of their mask (rings, whose filled mask is the packing), the rings' own
   seeds are used (`_ring_beads`): the peaks of the distance to the nearest rim pixel (the rims:
   a top-hat of the frame split by Otsu's threshold), one per ring's interior however tightly the
   rings touch, none across two; then the Hough candidates below, with a minimum centre distance
   of 0.6 of the smallest radius (a circle across two touching rings lies about one radius from
   each), only where no ring seed's circle is (rings cut by the frame or a wall); ring seeds'
   circles need a Hough candidate within half their radius, and circles that touch no other (the
   hardware around a tray) are dropped. A seed's depth is
   a lower bound of its bead's radius (a dim or shaded bead keeps only its centre in the mask):
   seeds whose rays find no edge are refined again from 1.6 and 2.5 times their depth. A second pass adds the
   seeds of two more masks (a local threshold over a smaller neighbourhood; at 0.65 of the local range, which
   splits small beads from the big ones they touch: `_extra_seeds`, `_more_seeds`). Where more
   than a fifth of the seeds' circles overlap a neighbour by more than a fifth of their summed
   radii, the mask is not one filled region per bead (a dark bead with a bright lensing core is a
   ring in it) and Hough's candidates are used instead. A filled rim's bead with an intensity edge
   of its own inside the rim (a colloid's dark ring around a bright core) is sized by that edge.
1. **Candidates**: OpenCV's circle Hough transform (``HOUGH_GRADIENT``) on the
   frame smoothed by 1 px (clean frames) or an eighth of the smallest radius (noisy ones), with every setting derived
   from the expected radius range or the image: the minimum centre distance 1.6
   times the smallest radius (touching beads), the accumulator threshold a tenth
   of the smallest circumference (touching beads show little of theirs), the
   Canny threshold from Otsu's split of the image's gradient magnitudes.
2. **Refinement**: along 64 rays from each candidate centre, the edge is the
   first crossing, going outward, of the level half-way between the bead's own
   interior plateau (the median profile at 0.5-0.7 r) and the background (the
   2nd percentile of the smoothed frame for bright beads, 98th for dark ones),
   interpolated linearly. A ray into a narrow gap between touching beads never
   reaches that level (the blurred gap is shallow) and is dropped, instead of
   giving an edge pulled inward as the steepest slope would; a bright halo
   outside a dark bead lies beyond the crossing. Rings and beads with a bright
   rim (the median ray peak beyond 0.7 r a quarter above the interior) are
   edged instead at the steepest descent of the rim's outer flank
   (`_rim_edges`). A robust circle fit to the edge points drops the
   remaining outliers (3 robust standard deviations), which removes the Hough
   radius bias (about -0.4 px on touching disks). The half-level contour of a
   blurred disk lies ``sigma^2 / (2 R)`` inside its edge; ``sigma`` is measured
   from the distance between the 75 % and 25 % crossings (``1.349 sigma`` for a
   Gaussian edge) and the radius corrected by that amount. Circles that moved by
   more than 1 px or used fewer than 40 rays are refined once more from the
   refined circle. From 400 candidates on, the refinement runs in two batches on two threads
   (identical rows: every frame-level quantity is computed once).
3. **Partly seen beads** (`_arc_circles`): a seed that fails every check, whose sharp edge (the
   steepest descent of each ray) is a circle over at least a third of its circumference on at
   least 20 rays (a consensus fit), with a radius like the wholly seen beads', is kept and flagged
   ``partial``: beads at the soft edge of a vignetted field, shaded spheres. On the rings' path each ray
   offers its three steepest descents (the next two where they stand out of the frame's noise), so that a bright band
   across a bead (specular glare), whose edges are steeper than the bead's, hides only the rays it
   covers. A ring seed's accepted circle that lies off such a consensus circle on more rays is
   replaced by it (a glare band's edges pull the refinement).
   **Selection**: see `detect_beads` (edge support, edge rms, an edge contrast of at least 6
   standard deviations of its noise in the frame's own noise (`noise_sigma`), one bead's
   interior: the rays' interior levels agree; no straddling: a circle covering the centres of two
   smaller ones is dropped; one circle per bead: no centre within half the summed radii of a circle
   with more edge rays, nor inside its disk, and within 0.8 of them (an overlap of more than a fifth) on the circles of
   the fallbacks of ``candidates="auto"`` (the filled rims', and Hough's at 0.6 of the smallest
   radius; not the ring seeds', one per ring's interior) and of ``candidates="filled"``; with
   ``candidates="hough"`` or ``polarity="auto"``, the
   half-sum); `radius_range_warnings` flags a radius range that the sized beads contradict.
4. **Forward model** (`forward_fit_radii`): beads whose profile has a rim (dye at the
   surface), clear of their neighbours, are sized by fitting a blurred disk with a
   blurred rim to their mean radial profile, which puts the edge on the rim's outer
   flank whatever the rim's height and width (from two starts, the lower cost kept).
5. **Tracking**: trackpy's ``link`` over frames on the position and the (weighted) radius,
   with memory so that beads missed in a frame keep their identity; `drop_short_tracks`
   removes stubs.

Images are ``(row, col)``; ``x`` is the column, ``y`` the row, pixel centres at integers.
"""

from __future__ import annotations

import contextlib
import functools
import threading
import warnings

import numpy as np

from labkit._validate import span_text
from labkit.errors import ParameterError

__all__ = ["bead_aspect", "detect_beads", "drop_short_tracks", "drop_transients", "exact_profile_radii",
           "hough_candidates", "hough_settings", "noise_sigma", "radius_range_warnings", "recover_missed",
           "refine_circles", "separation_seeds", "track_beads"]


_HOUGH_PX = 27.0  # Hough runs on the frame shrunk until the smallest radius is this many px
_MIN_COVER = 0.5  # seeds' circles cover at least this fraction of the beads' mask, or Hough is used (measured:
#                   0.84-1.0 on the dense bead photos, the sparse fluorescent beads and the benchmark's frames;
#                   0.03 on the disc video, 0.35 on the microgels of 2024-05-01)
_MAX_SPREAD = 0.5  # interior spread over the bead level above which a circle is not one bead's interior. Not
#                   higher: at 0.65 a circle across several discs under the disc video's glare stripes passed from
#                   frame 36 on (its spread 0.50-0.60; the beads' it would admit on the hand-listed photos
#                   0.51-0.59; docs/beads.md)
_RING_MIN_DIST = 0.6  # Hough's minimum centre distance over the smallest radius where the seeds and the filled rims
#                      fail (rings): a circle across two touching rings has its centre about one radius from
#                      each's, so the default 1.6 removed the rings' own candidates and no rule could prefer them
_OVERLAP = 0.8  # on the circles of candidates="auto"'s fallbacks (the filled rims', Hough's at _RING_MIN_DIST) and of
#                 candidates="filled", of two that overlap by more than a fifth of their summed radii (centres closer
#                 than 0.8 of it; touching beads in a monolayer overlap by a few per cent), the one with fewer edge
#                 rays is dropped (elsewhere 0.5: the seeds give one candidate per bead and clustered fluorescent
#                 beads overlap in projection; candidates="hough" and polarity="auto" use 0.5 too)
_RING_TOUCH = 0.05  # on the rings' fallback, a circle touching no other (centres closer than 1.05 times the summed
#                    radii: a gap under a twentieth of it, as the rim-flank radii err by a few px) is not part of a
#                    packing and is dropped. Measured on frame 0 of the disc video: every disc's circle has a neighbour
#                    within 0.96 of the summed radii (6 pairs closer than 0.8: rings in contact overlap in projection,
#                    and their rim-flank radii run large), Hough's circles on the hardware beside the tray none within
#                    1.15
_SNR_PX = 2.0  # the levels inside and outside a bead's edge are sampled this far from it on each ray: past the
#                1 px smoothing of the rays (white noise 2 px apart keeps a correlation of exp(-1) = 0.37 there)
_K_SNR = 6.0  # a bead's edge contrast is at least this many of its standard deviations in the frame's noise. In
#               white Gaussian noise, for a fixed circle, P(z >= 6) = 1e-9; a frame of A px^2 admits about
#               A (rmax - rmin + 1) distinct circles (1 px steps), 1.9e7 on a 1280 x 720 frame at radii 10-30 px,
#               so under 0.02 false beads a frame even there (5, P = 2.9e-7, would allow ~6). The search picks
#               circles that look like edges, so on noise z runs higher than for a fixed circle: 0.9 +- 0.9 refined
#               from random circles, at most 5.1 over the circles passing every other check on 30 frames of
#               80 x 90 px noise (docs/beads.md, Pipeline 4)
_SPLIT_MIN = 200  # refine_circles splits its candidates into two threads from twice this many (a choice, not a
#                   measured optimum: the benchmark's dense frame has 759 candidates, the sparse one 50)
_RETRY = (1.6, 2.5)  # seeds with no edge are refined again from these multiples of their depth (the scale search's
#                      step, 1.6, and about its square). Rays span 0.5-1.5 of the trial radius, so a bead's edge is
#                      within reach for a seed whose depth is 0.67-2 times the bead's radius as is, 0.42-1.25 at 1.6
#                      and 0.27-0.8 at 2.5; measured on dense_beads_poly.jpg: 1.6 alone 10 circles more, 2.5 alone 4,
#                      both 12
_SEED_OVERLAP = 0.2  # where more than this fraction of the seeds' circles overlap a neighbour by more than a fifth
#                      of their summed radii, the seeds failed and Hough's circles are used (measured: 0-0.13 on the
#                      real images and the benchmark's frames; 0.26-0.33 on packed dark beads with bright lensing
#                      cores and gaps of 0.5-5.5 px, 0.75-0.80 on touching ones)
_SMALL_Q = 6.0  # plain beads whose radius is under this many blur widths are sized by `small_bead_radii`: refine's
#                 half level, relative to the interior at 0.5-0.7 r, is then biased out by over 0.5 % of the radius
#                 on the exact profile of a blurred disk (+0.034 blurs at 5, +0.003 at 7.5; docs/beads.md)
_SMALL_QMIN = 1.2  # ... and over this many (a disk a little over a blur across is nearly the blur's own profile:
#                    its radius and blur trade; the sweep's smallest, radius 5 px at blur 3 px, is 1.6 with the 1 px
#                    smoothing; a circle on the crack photo, no bead, fitted 0.45)
_SMALL_RMS = 0.03  # ... with a fit's rms residual under this fraction of its contrast (measured: 0.0005-0.002 on
#                    synthetic disks, 0.002-0.007 (10th-90th percentile) on fluorescent_beads_sparse.bmp)
_SMALL_TOL = 0.3  # ... where the fitted radius lies within this fraction of the refined one (refine's bias on the
#                   exact profile: 15 % of the radius at 2 blurs, +0.306 blurs; 20 % measured at radius 5 px, blur
#                   2.2 px)
_SMALL_MIN_CLEAR = 5  # ... and, once this many of them are fitted, every other plain bead ...
_SMALL_BLUR_BAND = 1.33  # ... whose fitted blur lies within this factor of theirs (median): the blur is the optics',
#                          one per frame. 10th-90th percentile of the other beads' fits 0.82-1.27 of that median on the
#                          stress test's r = 4 px frames (benchmarks/stress_beads.py); on the bead photos' shaded
#                          spheres the "blur" is 12-29 px, a sixth to a third of the radius, and none touches no other
_ARC_MIN_DEG = 120.0  # a partly seen bead (its edge found on part of its circumference only: the vignetting's edge,
#                       a shaded side) is kept when its edge is a circle over at least this arc (a third of it) ...
_ARC_ALT = 3  # on the rings' path, each ray of a partly seen ring offers its this many steepest descents to the
#               consensus circle (a glare band's two edges and the ring's; see `_arc_circles`). Not on the other
#               paths: on fluorescent_beads_dense.png it turned 3 of 9 arcs away (740 circles to 737)
_ARC_MIN_RAYS = 20  # ... on at least this many of 64 rays (an arc of 112 degrees at one ray per 5.6 degrees), and
#                     its radius lies within 0.8 of the 5th to 1.25 of the 95th percentile of the wholly seen
#                     beads' radii. Measured on dense_beads_mono.jpg: 3 circles added, each on a dim bead at the
#                     vignetting's edge; at 110 degrees and 16 rays 2 more, one a small circle inside a dim bead



_SMOOTHED = threading.local()   # `_smoothed`'s cache, on within `detect_beads` only (per thread)


@contextlib.contextmanager
def _smoothing_cache():
    """Within it, `_smoothed` computes each smoothed copy of a frame once (`detect_beads`: `refine_circles` and
    `_arc_circles` run up to 14 times on one frame, each smoothing the whole of it by 1 or 1.5 px)."""
    prev = getattr(_SMOOTHED, "cache", None)
    _SMOOTHED.cache = {} if prev is None else prev
    try:
        yield
    finally:
        _SMOOTHED.cache = prev


def _smoothed(img, smooth_px):
    """``img`` (float32) smoothed by a Gaussian of ``smooth_px``; cached within `_smoothing_cache` (the same array
    object, which the cache holds, so that its id stays its own; callers only read the result)."""
    import cv2

    cache = getattr(_SMOOTHED, "cache", None)
    key = (id(img), float(smooth_px))
    if cache is not None and key in cache and cache[key][0] is img:
        return cache[key][1]
    g = cv2.GaussianBlur(np.asarray(img, dtype=np.float32), (0, 0), float(smooth_px))
    if cache is not None:
        cache[key] = (img, g)
    return g


def _u8(img, lo, hi):
    """8-bit copy of ``img`` stretched from ``lo`` to ``hi`` (saturating)."""
    import cv2

    a = 255.0 / max(hi - lo, 1e-12)
    if img.dtype != np.float32:
        return cv2.convertScaleAbs(np.maximum(img, lo), alpha=a, beta=-lo * a)  # (img - lo) a, saturated to 0..255
    # float32 frames: the pixels under lo (rounded to float32, as NumPy rounds it) set to 0 after, the same values
    # (NaN too: 255) in under half the time (0.33 against 0.73 ms on 1024 x 1024 px, measured; NumPy's maximum is slow)
    u8 = cv2.convertScaleAbs(img, alpha=a, beta=-lo * a)
    return cv2.subtract(u8, cv2.compare(img, float(lo), cv2.CMP_LT), dst=u8)   # (255 where under lo: saturates to 0)


def _row_nanmedian(a):
    """Median of each row of ``a`` ignoring NaN (NaN where a row is all NaN); faster than ``np.nanmedian``."""
    s = np.sort(a, axis=1)                                           # NaN sort last
    n = np.count_nonzero(~np.isnan(a), axis=1)
    rows = np.arange(len(a))                                         # (indexing: faster than take_along_axis)
    lo, hi = s[rows, np.maximum((n - 1) // 2, 0)], s[rows, np.maximum(n // 2, 0)]
    return np.where(n > 0, 0.5 * (lo + hi), np.nan)


def _median_last(a):
    """``np.median(a, axis=-1)`` of a float array, the same values, by one sort of the rows (`numpy.median` partitions
    each short row around three indices: 4 times slower on the refinement's (beads, rays, 25) interiors)."""
    if a.shape[-1] == 0:
        return np.median(a, axis=-1)
    return _median_sorted(np.sort(a, axis=-1))


def _median_sorted(s):
    """``np.median(a, axis=-1)`` from ``s = np.sort(a, axis=-1)``, a float array (not empty along that axis)."""
    n = s.shape[-1]
    m = s[..., n // 2] if n % 2 else (s[..., n // 2 - 1] + s[..., n // 2]) * s.dtype.type(0.5)   # (exact halving)
    return np.where(np.isnan(s[..., -1]), s.dtype.type(np.nan), m)   # (NaN sort last: NaN as numpy's, in its type)


def _median_all(a, overwrite=False):
    """``np.median(a)`` of a float array (over all its values), the same value, by one selection (`numpy.median`
    selects around ``n / 2 - 1``, ``n / 2`` and the last index, for NaN: 3 times slower on 65536 values).
    ``overwrite``: ``a`` (contiguous) may be reordered."""
    p = np.ravel(a) if overwrite else np.array(a).ravel()           # (partitioned in place: a copy, or ``a``)
    n = p.size
    if n == 0:
        return np.median(p)
    h = n // 2
    p.partition(h)
    if np.isnan(p[h:].max()):                                        # (NaN sort last: NaN as numpy's)
        return p.dtype.type(np.nan)
    return p[h] if n % 2 else (p[:h].max() + p[h]) * p.dtype.type(0.5)   # (the mean of two: exact halving)


def _percentile_sorted(s, q):
    """``np.percentile(a, q, axis=-1)`` (its default, linear method) from ``s = np.sort(a, axis=-1)``, a float array:
    the same values and types, by NumPy's own steps (`numpy.percentile` partitions a copy for each call; several
    percentiles of one sample, or of its shifted copy, then cost one sort).

    ``q`` a Python number (NumPy's result: the array's float type) or a list (float64, the percentiles first).
    """
    weak = type(q) in (int, float)                                   # (as numpy.percentile: weak promotion)
    n = s.shape[-1]
    v = (n - 1) * np.asarray(np.true_divide(q, 100))                 # the virtual index (H&F 7)
    lo = np.floor(v)
    hi = lo + 1
    lo = np.where(v >= n - 1, -1, np.where(v < 0, 0, lo)).astype(np.intp)
    hi = np.where(v >= n - 1, -1, np.where(v < 0, 0, hi)).astype(np.intp)
    gamma = v - np.floor(v)
    if weak:
        gamma = float(gamma)
        a, b = s[..., lo], s[..., hi]
    else:
        a, b = np.moveaxis(s[..., lo], -1, 0), np.moveaxis(s[..., hi], -1, 0)
        gamma = gamma.reshape(gamma.shape + (1,) * (s.ndim - 1))
    d = b - a                                                        # numpy's _lerp
    out = np.asarray(np.add(a, d * gamma))                           # (an array, even 0-d: out= below)
    np.subtract(b, d * (1 - gamma), out=out, where=gamma >= 0.5, casting="unsafe", dtype=out.dtype)
    nan = np.isnan(s[..., -1])                                       # (NaN sort last: NaN as numpy's)
    if np.any(nan):
        out = np.where(nan, np.nan, out)
    return out[()] if out.ndim == 0 else out


def hough_settings(img, rmin, rmax, min_dist=1.6):
    """The 8-bit image and the ``cv2.HoughCircles`` keywords that `hough_candidates` uses.

    Every setting comes from the radius range or the image, none is a free threshold
    (module docstring, step 1). The frame is used at its own size: `hough_candidates`
    shrinks large beads' frames before it calls this.

    Parameters
    ----------
    img : (M, N) array_like
        Grey frame, any real dtype (converted to float32); ``(row, col)``.
    rmin, rmax : float
        Expected radius range, px. Not validated here (`detect_beads` checks
        ``0 < rmin < rmax``).
    min_dist : float, optional
        The minimum distance between circle centres over the smallest radius
        (default 1.6: touching beads; `detect_beads` uses 0.6 for rings).

    Returns
    -------
    u8 : (M, N) uint8 ndarray
        The frame stretched linearly from its 0.5th to its 99.5th percentile onto 0-255
        (saturating), smoothed by a Gaussian of 1 px on clean frames, or of
        ``max(1, rmin / 8)`` px on noisy ones: those whose noise (the robust standard
        deviation of differences of neighbouring pixels over ``sqrt(2)``) exceeds 2 % of
        the frame's contrast (1st to 99th percentile). The statistics are taken on every
        8th row and column.
    kw : dict
        ``method=cv2.HOUGH_GRADIENT``, ``dp=1``;
        ``minDist = max(2, min_dist * rmin)``, px;
        ``param1``, Canny's high threshold: Otsu's split of the gradient magnitudes of
        ``u8`` (Sobel, on every other row and column) in grey levels, clipped to 5-250;
        ``param2``, the accumulator threshold: a tenth of the smallest circumference,
        ``max(8, int(0.2 * pi * rmin))`` votes (touching beads show little of theirs);
        ``minRadius = floor(rmin)`` and ``maxRadius = ceil(rmax)``, px.

    See Also
    --------
    hough_candidates : Runs ``cv2.HoughCircles(u8, **kw)`` and caps the number of circles.

    References
    ----------
    docs/beads.md, Pipeline 3 (candidates). Cho et al. (2019), ``sec:matmet`` (beads
    sized by a circle Hough transform).

    Examples
    --------
    >>> img = np.zeros((96, 200))
    >>> img[np.hypot(*np.mgrid[-48:48, -100:100]) < 25] = 1.0
    >>> u8, kw = hough_settings(img, 20.5, 30.2)
    >>> u8.dtype.name, u8.shape
    ('uint8', (96, 200))
    >>> round(kw["minDist"], 6), kw["param2"], kw["minRadius"], kw["maxRadius"]   # 1.6 x 20.5; 0.2 pi 20.5 = 12.9
    (32.8, 12, 20, 31)
    """
    import cv2

    f = np.asarray(img, dtype=np.float32)
    # smoothing: 1 px on clean frames, an eighth of the smallest radius on noisy ones. The noise is the
    # robust spread of differences of neighbouring pixels (/sqrt 2; edges are too few to move a median),
    # against the frame's contrast (1st to 99th percentile); statistics on every 8th row and column. (This is
    # scipy.stats.median_abs_deviation(d, scale="normal"), written out: scipy's costs 0.33 ms more a call, measured
    # on this machine, 1 % of the 30 ms a frame budget; every other robust spread in labkit calls scipy's.)
    d = (f[::8, 1::8] - f[::8, 0:-1:8]).ravel()
    noise = 1.4826 * float(_median_all(np.abs(d - _median_all(d)))) / np.sqrt(2)
    p005, p01, p99, p995 = (float(v) for v in _percentile_sorted(np.sort(f[::8, ::8], axis=None), [0.5, 1, 99, 99.5]))
    u8 = cv2.GaussianBlur(_u8(f, p005, p995), (0, 0), max(1.0, rmin / 8) if noise > 0.02 * (p99 - p01) else 1.0)
    # gradient magnitudes for Otsu on every other row and column (a quarter of the pixels is plenty);
    # Sobel there spans 2 px per step, hence the half
    sub = np.ascontiguousarray(u8[::2, ::2])
    mag = 0.5 * cv2.magnitude(cv2.Sobel(sub, cv2.CV_32F, 1, 0), cv2.Sobel(sub, cv2.CV_32F, 0, 1))
    # Canny's high threshold: Otsu's split of the gradient magnitudes (edges against flat regions)
    mag_max = mag.max()                                              # (float32, as the threshold below takes it)
    m8 = mag / max(float(mag_max), 1e-12)                            # (in place below: fewer copies)
    m8 *= 255
    m8 = np.clip(m8, 0, 255, out=m8).astype(np.uint8)
    t_otsu, _ = cv2.threshold(m8, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    canny_hi = float(np.clip(t_otsu / 255 * mag_max / 4, 5, 250))   # Sobel scale 4 -> grey levels
    votes = max(8, int(0.1 * 2 * np.pi * rmin))                     # a tenth of the smallest circumference
    return u8, dict(method=cv2.HOUGH_GRADIENT, dp=1, minDist=max(2.0, min_dist * rmin), param1=canny_hi,
                    param2=votes, minRadius=int(np.floor(rmin)), maxRadius=int(np.ceil(rmax)))


def hough_candidates(img, rmin, rmax, min_dist=1.6):
    """Circle candidates ``(x, y, r)`` from OpenCV's circle Hough transform.

    ``cv2.HoughCircles`` with the settings of `hough_settings`. Where the smallest radius is
    at least 1.5 times 27 px (40.5 px), the transform runs on the frame shrunk (area averaging) until
    the smallest radius is 27 px, which lowers the noise, the spurious candidates and the
    cost; the circles are mapped back to the full frame (pixel centres at integers), where
    `refine_circles` refines them. Hough's radii are biased (about -0.4 px on touching
    disks): use them as starting points, not as sizes.

    Parameters
    ----------
    img : (M, N) array_like
        Grey frame, any real dtype; ``(row, col)``.
    rmin, rmax : float
        Expected radius range, px; OpenCV's radius limits are ``floor(rmin)`` and
        ``ceil(rmax)`` (those of the shrunk frame's range, for large beads). Not validated
        here (`detect_beads` checks ``0 < rmin < rmax``).
    min_dist : float, optional
        The minimum distance between circle centres over the smallest radius (default
        1.6: touching beads; `detect_beads` uses 0.6 for rings, where a circle across two
        touching rings lies about one radius from each).

    Returns
    -------
    (n, 3) ndarray of float
        Rows ``(x, y, r)``, px (``x`` the column, ``y`` the row), in OpenCV's order
        (decreasing accumulator votes), at most ``max(16, 3 M N / (pi rmin^2))`` rows
        (three times as many beads of the smallest radius as could tile the frame: a
        grainy frame otherwise gives tens of thousands). ``(0, 3)`` when Hough finds none.

    See Also
    --------
    hough_settings : The 8-bit image and the ``cv2.HoughCircles`` keywords.
    refine_circles : Sub-pixel circles from these candidates.
    separation_seeds : Candidates for touching beads (one per bead, no circle across two).

    References
    ----------
    docs/beads.md, Pipeline 3 (candidates). Cho et al. (2019), ``sec:matmet`` (beads
    sized by a circle Hough transform).

    Examples
    --------
    Three bright disks of radius 12, 15.5 and 18.3 px, at sub-pixel centres, on a
    non-square noisy frame (300 photons per unit intensity, blur 1.2 px):

    >>> from labkit.synth import render_beads
    >>> pos = np.array([[40.3, 45.6], [100.7, 50.2], [160.2, 44.9]])
    >>> rad = np.array([12.0, 15.5, 18.3])
    >>> img, _ = render_beads(pos, rad, np.ones(3), (96, 200), seed=1)
    >>> c = hough_candidates(img, 9, 24)
    >>> d = np.hypot(c[:, None, 0] - pos[:, 0], c[:, None, 1] - pos[:, 1])   # (candidate, bead)
    >>> best = c[d.argmin(axis=0)]                                         # nearest candidate to each bead
    >>> # tolerance 1 px: measured at most 0.6 px (centres) and 0.7 px (radii) over noise seeds 0-9
    >>> bool(np.all(d.min(axis=0) < 1.0) and np.all(np.abs(best[:, 2] - rad) < 1.0))
    True
    """
    import cv2

    # large beads: Hough on the frame shrunk until the smallest radius is _HOUGH_PX (area averaging: less
    # noise, far fewer spurious candidates, and a fraction of the cost); the refinement is at full size
    fac = rmin / _HOUGH_PX if rmin >= 1.5 * _HOUGH_PX else 1.0       # (a slight shrink only blurs)
    if fac > 1.0:
        img = cv2.resize(np.asarray(img, dtype=np.float32), None, fx=1 / fac, fy=1 / fac, interpolation=cv2.INTER_AREA)
    u8, kw = hough_settings(img, rmin / fac, rmax / fac, min_dist)
    c = cv2.HoughCircles(u8, **kw)
    if c is None:
        return np.zeros((0, 3))
    # at most 3 times as many candidates as beads of the smallest radius could tile the frame (OpenCV
    # orders them by accumulator votes): a grainy frame otherwise gives tens of thousands
    c = c[0, :max(16, int(3 * img.size / (np.pi * (rmin / fac) ** 2)))].astype(float)
    if fac > 1.0:
        c[:, :2] = (c[:, :2] + 0.5) * fac - 0.5                       # pixel centres of the shrunk grid
        c[:, 2] *= fac
    return c


def separation_seeds(img, rmin, rmax, polarity):
    """Candidates ``(x, y, r)`` for touching beads: peaks of the distance transform of the beads' mask.

    The seeds of a distance-transform watershed: the frame is smoothed by a sixth of the smallest
    radius, turned so that beads are bright (``polarity``), its background (smoothed over twice
    the largest radius, on a frame shrunk for speed) subtracted, and split by Otsu's threshold.
    Touching beads merge in that mask only through their contacts, so the Euclidean distance to
    the nearest background pixel peaks at each bead's centre, at about its radius; peaks at least
    0.6 of the smallest radius apart and at least half of it deep are the candidates (a gap
    between three beads, or a contact, is shallower). Hough proposes circles across several
    touching beads; these seeds cannot span two beads, whose centres are two peaks.

    Parameters
    ----------
    img : ndarray, shape (rows, cols)
        Grey frame.
    rmin, rmax : float
        Expected radius range, px.
    polarity : {"bright", "dark"}
        Beads brighter or darker than the background.

    Returns
    -------
    ndarray, shape (n, 3)
        Rows ``(x, y, r)``, px (x the column).

    Raises
    ------
    ParameterError
        ``polarity`` not "bright" or "dark".

    Examples
    --------
    >>> yy, xx = np.mgrid[:80, :120]
    >>> img = ((np.hypot(xx - 40, yy - 40) < 20) | (np.hypot(xx - 80, yy - 40) < 20)).astype(float)
    >>> c = separation_seeds(img, 15, 25, "bright")
    >>> sorted(np.round(c[:, 0]).astype(int).tolist())    # two touching disks, two seeds
    [40, 80]
    """
    if polarity not in ("bright", "dark"):
        raise ParameterError(f"polarity must be 'bright' or 'dark', got {polarity!r}; separation_seeds does not "
                             "guess it (detect_beads does).")
    return _seeds(img, rmin, rmax, polarity)[0]


def _seeds(img, rmin, rmax, polarity, extra=False):
    """`separation_seeds` and the beads' mask (uint8, 255 in beads); with ``extra``, also a function of no argument
    that returns `_extra_seeds`' candidates (computed only where `detect_beads` needs them: `_mask_left_over`)."""
    import cv2

    f = np.asarray(img, dtype=np.float32)
    g = cv2.GaussianBlur(f, (0, 0), max(1.0, rmin / 6))
    if polarity == "dark":
        g = -g
    lo_f, hi_f = _local_range(g, rmax)
    # where the local range is under a quarter of the frame's (1st-99th percentile), there is no bead edge
    # to split (flat background, the dark surround of a vignetted field): no mask
    p1, p99 = (float(v) for v in np.percentile(g[::4, ::4], [1, 99]))
    mask = ((g > 0.5 * (lo_f + hi_f)) & (hi_f - lo_f > 0.25 * (p99 - p1))).astype(np.uint8) * 255
    cand = _dt_peaks(mask, rmin)
    if not extra:
        return cand, mask
    return cand, mask, functools.partial(_extra_seeds, g, rmin, rmax, p99 - p1)


def _local_range(g, R):
    """The darkest and brightest levels of ``g`` (float32) within 1.5 ``R`` of each point, smoothed over ``R``."""
    import cv2

    # a local threshold, half-way between the darkest and the brightest level within 1.5 rmax (a gap and
    # a bead's interior are both that close to every point of a packing): vignetting and uneven light
    # move both. Computed on the frame shrunk until R is about 8 px (smooth fields: cheap there).
    fac = max(1.0, R / 8)
    small = cv2.resize(g, None, fx=1 / fac, fy=1 / fac, interpolation=cv2.INTER_AREA) if fac > 1 else g
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * int(1.5 * R / fac) + 1,) * 2)
    lo_f, hi_f = cv2.erode(small, k), cv2.dilate(small, k)
    lo_f = cv2.GaussianBlur(lo_f, (0, 0), R / fac)
    hi_f = cv2.GaussianBlur(hi_f, (0, 0), R / fac)
    if fac > 1:
        lo_f = cv2.resize(lo_f, (g.shape[1], g.shape[0]), interpolation=cv2.INTER_LINEAR)
        hi_f = cv2.resize(hi_f, (g.shape[1], g.shape[0]), interpolation=cv2.INTER_LINEAR)
    return lo_f, hi_f


def _dt_peaks(mask, rmin):
    """Peaks ``(x, y, depth)`` of the distance transform of ``mask``, at least 0.6 rmin apart and 0.5 rmin deep."""
    import cv2

    dt = cv2.distanceTransform(mask, cv2.DIST_L2, 5)
    pk = _peak_local_max(dt, max(2, int(0.6 * rmin)), 0.5 * rmin)
    return np.column_stack([pk[:, 1], pk[:, 0], dt[pk[:, 0], pk[:, 1]]]).astype(float).reshape(-1, 3)


def _extra_seeds(g, rmin, rmax, frame_range):
    """More seeds ``(x, y, depth)`` for the beads that the mask of `_seeds` misses (`_more_seeds`).

    Two masks of ``g`` (`_seeds`' smoothed frame, beads bright) with a local threshold over a smaller neighbourhood,
    1.5 ``sqrt(rmin rmax)`` (the range's geometric middle) instead of 1.5 ``rmax``: a bead dimmer than the brightest
    ones within 1.5 ``rmax`` (vignetting, a shaded sphere deeper in a pile) falls under `_seeds`' half level but not
    under this one; and the same threshold at 0.65 of the local range instead of 0.5, which splits a small bead from
    the big ones it touches (merged with them at the half level: no peak of its own). Computed on the frame shrunk
    until ``rmin`` is about 7 px (the distance map's peaks stay 4 px apart there; a quarter of the time at full size).
    Measured on dense_beads_poly.jpg (each mask's seeds alone added to `_seeds`', at full size, before the rules of
    `_more_seeds`): the smaller neighbourhood 9 listed beads more, the level 0.65 (over 1.5 rmax) 6, 4 of them the
    same; the level 0.35 (for dim beads) 6, but 3 false circles on the lit part of dim beads of dense_beads_mono.jpg,
    so not used. Shrunk, the two masks take 17 ms there, and the second pass finds 1 listed bead fewer than at full
    size (128 against 129, both with 6 false).
    """
    import cv2

    q = max(1, int(rmin // 7))
    gs = cv2.resize(g, None, fx=1 / q, fy=1 / q, interpolation=cv2.INTER_AREA) if q > 1 else g
    lo, hi = _local_range(gs, float(np.sqrt(rmin * rmax)) / q)
    out = []
    for level in (0.5, 0.65):
        m = ((gs > lo + level * (hi - lo)) & (hi - lo > 0.25 * frame_range)).astype(np.uint8) * 255
        c = _dt_peaks(m, rmin / q)
        c *= q
        c[:, :2] += 0.5 * (q - 1)                                    # the shrunk pixel's centre, in the frame's px
        out.append(c)
    return np.concatenate(out)


def _peak_local_max(a, min_distance, threshold):
    """``skimage.feature.peak_local_max(a, min_distance=..., threshold_abs=..., exclude_border=False)``, the same
    rows in the same order, for a float32 image: its maximum filter (a square of side ``2 min_distance + 1``,
    nearest-edge) by ``cv2.dilate`` with a replicated border (0.1 of the time of ``scipy.ndimage.maximum_filter``
    on the benchmark's distance map, equal values), then its spacing rule: in order of decreasing value (ties
    in row-major order), a peak is kept unless an earlier kept one lies within a Chebyshev distance under
    ``min_distance``."""
    import cv2
    from scipy.spatial import cKDTree

    a = np.asarray(a, dtype=np.float32)
    k = cv2.getStructuringElement(cv2.MORPH_RECT, (2 * int(min_distance) + 1,) * 2)
    is_max = a == cv2.dilate(a, k, borderType=cv2.BORDER_REPLICATE)
    if is_max.all():                                                 # a flat image has no peak (as skimage)
        return np.zeros((0, 2), int)
    rc = np.argwhere(is_max & (a > threshold))                      # row-major, as np.nonzero
    rc = rc[np.argsort(-a[rc[:, 0], rc[:, 1]], kind="stable")]
    n = len(rc)
    keep = np.ones(n, bool)
    if n < 2 or min_distance <= 1:
        return rc
    # pairs closer than min_distance (integer coordinates: within min_distance - 0.5, Chebyshev)
    pairs = cKDTree(rc).query_pairs(min_distance - 0.5, p=np.inf, output_type="ndarray")
    if len(pairs):
        i, j = pairs.min(axis=1), pairs.max(axis=1)                 # i earlier than j
        order = np.argsort(j, kind="stable")
        i, j = i[order], j[order]
        starts = np.searchsorted(j, np.arange(n + 1))
        for m in np.unique(j):                                       # in increasing order: earlier ones final
            keep[m] = not keep[i[starts[m]:starts[m + 1]]].any()
    return rc[keep]


def noise_sigma(img):
    """The frame's per-pixel noise: the robust standard deviation of its finest diagonal Haar detail.

    ``(a - b - c + d) / 2`` over each 2 x 2 block ``[[a, b], [c, d]]`` has the standard deviation
    of white noise and is blind to constant levels and to linear ramps (edges wider than 2 px), so
    its median absolute value over 0.6745 is the noise (Donoho and Johnstone's estimate, that of
    ``skimage.restoration.estimate_sigma`` with the Haar wavelet; PyWavelets is not a dependency).
    On frames of over 10^5 blocks, every other block row and column (the median's relative error,
    about 1.1 / sqrt(blocks), stays under 0.5 %). Integer frames: the half-integer steps of the
    detail bias it up (uint8 noise of 2.0 grey levels reads 2.22), the safe side for a detection
    threshold. Over half the details exactly 0 (flat, compressed frames): 0.

    Parameters
    ----------
    img : (M, N) array_like
        Grey frame, any real dtype, at least 2 x 2 px.

    Returns
    -------
    float
        The noise's standard deviation, in the frame's grey levels.

    Raises
    ------
    ParameterError
        ``img`` not 2-D or smaller than 2 x 2 px.

    References
    ----------
    Donoho, D. L. and Johnstone, I. M. (1994), Biometrika 81, 425 (the median absolute deviation
    of the finest wavelet coefficients). docs/beads.md, Pipeline 4.

    Examples
    --------
    >>> img = 100 + 3.0 * np.random.default_rng(0).normal(size=(200, 300))
    >>> round(noise_sigma(img), 1)     # 3.0 drawn; the estimate's error is about 1.4 % here
    3.0
    """
    f = np.asarray(img)
    if f.ndim != 2 or min(f.shape) < 2:
        raise ParameterError(f"img must be a 2-D frame of at least 2 x 2 px, got shape {f.shape}; give one grey frame.")
    m, n = (f.shape[0] // 2) * 2, (f.shape[1] // 2) * 2
    # every other block row and column on frames of over 10^5 blocks (the median's relative error, about
    # 1.1 / sqrt(blocks), stays under 0.5 %)
    st = 4 if m * n > 4e5 else 2
    f = f[:m, :n]
    if f.dtype == np.float32:                                        # (in place: the same values, fewer copies)
        hh = f[0::st, 0::st].copy()
        hh -= f[0::st, 1::st]
        hh -= f[1::st, 0::st]
        hh += f[1::st, 1::st]
        hh *= 0.5
    else:
        hh = 0.5 * (f[0::st, 0::st].astype(np.float32) - f[0::st, 1::st] - f[1::st, 0::st] + f[1::st, 1::st])
    return float(_median_all(np.abs(hh, out=hh), overwrite=True)) / 0.6745    # Gaussian: median |z| = 0.6745 sigma


def _ring_var_bound(rho, n_rays, smooth_px):
    """Upper bound of the variance of the mean of smoothed white noise (unit variance per sample) over any
    ``n`` of ``n_rays`` equally spaced points at radius ``rho``, times ``n``: the row sum of their correlations.

    Smoothed by a Gaussian of ``s = smooth_px``, white noise has the correlation ``exp(-d^2 / (4 s^2))`` at a
    distance ``d``; two of the points ``k`` rays apart are ``2 rho sin(pi k / n_rays)`` apart (at least that on
    radii from ``rho`` on). The mean over ``n`` of them has a variance of at most ``(1 / n)`` times the largest row
    sum of the correlation matrix, which is at most the full ring's sum.
    """
    k = np.arange(n_rays)
    return np.sum(np.exp(-(np.asarray(rho, float)[:, None] * np.sin(np.pi * k / n_rays)[None, :]) ** 2
                         / smooth_px**2), axis=1)


def _ray_profiles(g, x0, y0, r0, ang, t):
    """``g`` sampled (bilinear) along rays at angles ``ang`` from ``(x0, y0)``, at radii ``r0 t``: ``(B, A, T)``."""
    import cv2

    rr = (np.asarray(r0)[:, None] * t[None, :]).astype(np.float32)[:, None, :]   # (B, 1, T), float32 for remap
    X = np.multiply(np.cos(ang).astype(np.float32)[None, :, None], rr)             # in place below: fewer copies
    X += np.asarray(x0).astype(np.float32)[:, None, None]
    Y = np.multiply(np.sin(ang).astype(np.float32)[None, :, None], rr)
    Y += np.asarray(y0).astype(np.float32)[:, None, None]
    B, A, T = len(rr), len(ang), len(t)
    Xf, Yf = X.reshape(B * A, T), Y.reshape(B * A, T)
    prof = np.empty((B * A, T), np.float32)
    step = 32000                                                     # cv2.remap maps must stay < 32767 rows
    for s in range(0, B * A, step):
        cv2.remap(g, Xf[s:s + step], Yf[s:s + step], cv2.INTER_LINEAR, dst=prof[s:s + step],
                  borderMode=cv2.BORDER_REPLICATE)
    return prof.reshape(B, A, T)


def _batched_circles(x, y, w, terms=None):
    """Algebraic (Kasa) circle fits of many point sets at once: rows of ``x, y`` with 0/1 weights ``w``.

    ``terms``: `_circle_terms` of ``x, y`` (computed here if None; `_robust_circle_fits` refits the same points
    with other weights)."""
    P = _circle_terms(x, y) if terms is None else terms
    S = np.sum(P * w.astype(float), axis=2)                          # (9, B): each row's weighted sums
    A = S[[0, 1, 2, 1, 3, 4, 2, 4, 5]].T.reshape(-1, 3, 3) + 1e-9 * np.eye(3)
    sol = np.linalg.solve(A, S[6:9].T[..., None])[..., 0]
    cx, cy = sol[:, 0] / 2, sol[:, 1] / 2
    return cx, cy, np.sqrt(np.maximum(sol[:, 2] + cx * cx + cy * cy, 0.0))


def _circle_terms(x, y):
    """The terms whose weighted row sums `_batched_circles` solves with: ``(9, B, n)``, ``x^2, x y, x, y^2, y, 1,
    x z, y z, z`` with ``z = x^2 + y^2``."""
    z = x * x + y * y
    return np.stack([x * x, x * y, x, y * y, y, np.ones_like(x), x * z, y * z, z])


def _rim_edges(p, t, r0, k_up, height):
    """Edges of rims along rays: ``(r_edge, ok, width)``, each ``(B, n_rays)``.

    ``p``: ray profiles ``(B, n_rays, T)`` at radius fractions ``t`` of ``r0``; ``k_up``: the first
    sample of each ray above half-way from the interior to the rim; ``height``: the rim's height
    above the interior. A rim's edge is the steepest descent of its outer flank: it needs no
    background level (what lies outside a ring is often a neighbour's rim or interior, not
    background) and does not move with the rim's height (a rim narrower than a few blur widths
    never reaches its full height). The ridge is the first point past the rise that no sample
    within 2 px beyond exceeds; the flank is searched from there over twice the rise-to-ridge
    distance plus 2 px, and counts only if it falls by three quarters of ``height`` (towards a
    contact, two rims leave only a shallow dip between them). ``width`` is ``1.349 sigma`` with the
    blur ``sigma`` from the flank's slope.
    """
    from scipy.ndimage import maximum_filter1d

    B, n_rays, T = p.shape
    idx = np.arange(T)[None, None, :]
    i0, i1 = np.meshgrid(np.arange(B), np.arange(n_rays), indexing="ij")
    dt_px = (t[1] - t[0]) * r0                                        # px per sample, per bead
    m = np.maximum(np.rint(2.0 / dt_px).astype(int), 2)
    ridge = np.full((B, n_rays), T - 1)
    for mb in np.unique(m):                                          # one pass per distinct window
        sel = m == mb
        fwd = maximum_filter1d(p[sel], size=mb + 1, axis=2, origin=-(mb // 2), mode="nearest")
        is_pk = (p[sel] >= fwd) & (idx >= k_up[sel][:, :, None])
        ridge[sel] = np.where(is_pk.any(axis=2), np.argmax(is_pk, axis=2), T - 1)
    reach = ridge + 2 * np.maximum(ridge - k_up, 0) + m[:, None]
    dp = np.diff(p, axis=2)                                          # dp[k] at t[k] + dt / 2
    win = (idx[:, :, :-1] >= ridge[:, :, None]) & (idx[:, :, :-1] < np.minimum(reach, T - 1)[:, :, None])
    kd = np.clip(np.argmin(np.where(win, dp, np.inf), axis=2), 1, T - 3)
    dm, d0, dpl = dp[i0, i1, kd - 1], dp[i0, i1, kd], dp[i0, i1, kd + 1]
    den = dm - 2 * d0 + dpl
    off = np.clip(np.where(den > 0, 0.5 * (dm - dpl) / np.where(den > 0, den, 1.0), 0.0), -0.5, 0.5)
    r_edge = (t[kd] + (0.5 + off) * (t[1] - t[0])) * r0[:, None]     # parabolic vertex of the slope
    span = (idx >= ridge[:, :, None]) & (idx <= reach[:, :, None])
    fall = p[i0, i1, ridge] - np.min(np.where(span, p, np.inf), axis=2)
    ok = (fall >= 0.75 * height[:, None]) & (ridge < T - 1) & (d0 < 0)
    # a Gaussian edge of height A has slope A / (sigma sqrt(2 pi))
    sig = fall / (np.sqrt(2 * np.pi) * np.maximum(-d0, 1e-12) / dt_px[:, None])
    return r_edge, ok, np.where(ok, 1.349 * sig, np.nan)


def _robust_circle_fits(x0, y0, ang, redge, valid, clip_sigma):
    """Robust circle fits to the edge points of many beads: ``(cx, cy, R, used, rms)``.

    The fit starts from the rays whose edge distance from the candidate's centre is typical (within
    3 robust standard deviations, at least 1/3 px: an off-centre candidate spreads them by its
    offset), as the algebraic fit is pulled far by outliers (a neighbour's rim, a dust speck), and
    drops points beyond ``clip_sigma`` robust standard deviations over up to 4 refits.
    """
    ex = x0[:, None] + np.cos(ang)[None, :] * redge
    ey = y0[:, None] + np.sin(ang)[None, :] * redge
    rv = np.where(valid, redge, np.nan)
    m0 = _row_nanmedian(rv)
    s0 = 1.4826 * _row_nanmedian(np.abs(rv - m0[:, None]))
    used = valid & (np.abs(redge - m0[:, None]) < 3 * np.maximum(s0, 1 / 3)[:, None])
    used = np.where(used.sum(axis=1)[:, None] >= 12, used, valid)
    terms = _circle_terms(ex, ey)
    cx, cy, R = _batched_circles(ex, ey, used, terms)
    act = np.arange(len(ex))    # the beads whose points changed at the last refit (the others' fits are final)
    for _ in range(4):  # robust refits, all (active) beads at once
        xa, ya, ua = ex[act], ey[act], used[act]
        res = np.hypot(xa - cx[act, None], ya - cy[act, None]) - R[act, None]
        rm = np.where(ua, res, np.nan)
        med = _row_nanmedian(rm)
        s = 1.4826 * _row_nanmedian(np.abs(rm - med[:, None])) + 1e-9
        new = valid[act] & (np.abs(res - med[:, None]) < clip_sigma * np.maximum(s, 0.05)[:, None])
        new = np.where(new.sum(axis=1)[:, None] >= 12, new, ua)
        moved = np.any(new != ua, axis=1)
        if not moved.any():
            break
        act, new = act[moved], new[moved]
        used[act] = new
        cx[act], cy[act], R[act] = _batched_circles(ex[act], ey[act], new, terms[:, act])
    n_used = used.sum(axis=1)
    res = np.hypot(ex - cx[:, None], ey - cy[:, None]) - R[:, None]
    rms = np.sqrt(np.sum(np.where(used, res, 0.0) ** 2, axis=1) / np.maximum(n_used, 1))
    return cx, cy, R, used, rms


def refine_circles(img, cand, *, polarity="auto", edge="auto", n_rays=64, smooth_px=1.0, clip_sigma=3.0,
                   contacts=False, gap_model=False, noise_grey=None):
    """Sub-pixel circles from candidate circles, by edges along rays and a robust circle fit.

    Along ``n_rays`` rays from each candidate's centre, from 0.5 to 1.5 of its radius, the edge
    is the first crossing, outward, of the level half-way between the bead's interior plateau
    (the median profile at 0.5-0.7 r) and the background, interpolated linearly; a ray that
    never reaches that level (into a narrow gap between touching beads) is dropped. Rings and
    beads with a bright rim are edged instead at the steepest descent of the rim's outer
    flank. A robust circle fit to the edge points drops the outliers, and the radius is
    corrected for the blur: the half-level contour of a blurred disk lies ``sigma^2 / (2 R)``
    inside its edge, with ``sigma`` from the distance between the rays' 75 % and 25 %
    crossings (``1.349 sigma``). The module docstring, step 2, gives the details.

    Parameters
    ----------
    img : (M, N) array_like
        Grey frame, any real dtype; ``(row, col)``.
    cand : (B, 3) ndarray
        Candidate circles, rows ``(x, y, r)``, px (``x`` the column), e.g. from
        `hough_candidates` or `separation_seeds`.
    polarity : {"auto", "bright", "dark"}, optional
        Beads brighter or darker than the background. ``"auto"`` (default): ``"bright"``
        if the smoothed frame's median at the candidates' (rounded) centres exceeds its
        median over every 8th row and column, else ``"dark"``. The background level is
        the 2nd percentile of the smoothed frame for bright beads, the 98th for dark ones.
    edge : {"auto", "plateau", "rim"}, optional
        ``"plateau"``: the half-level edge (filled beads); ``"rim"``: the outer flank of a
        bright rim (rings, hollow discs, dye at the surface); ``"auto"`` (default): per
        bead, ``"rim"`` where its median ray peak beyond 0.7 r exceeds its interior plateau
        by a quarter.
    n_rays : int, optional
        Rays per candidate (default 64). The fewest rays a fit uses, 12, does not scale
        with it.
    smooth_px : float, optional
        Width (sigma) of the Gaussian that smooths the frame before the rays sample it,
        px (default 1.0; must be > 0).
    clip_sigma : float, optional
        The circle fit drops edge points whose distance from the circle differs from the
        median by more than this many robust standard deviations (taken as at least
        0.05 px), over up to 4 refits (default 3.0).
    contacts : bool or (B,) array_like of bool, optional
        Where a ray never falls to the half level, take the bottom of the dip between the
        bead and a touching neighbour as its edge (if the dip lies between 0.7 and 1.3 r, at
        half to 0.9 of the bead's level, and the ray rises again beyond it by a tenth of that
        level; not on rim beads). For candidates from `separation_seeds`, i.e. packings of
        touching beads. Default False; one value for all candidates or one per candidate.
    gap_model : bool, optional
        Move that dip edge inward by half the gap ``w`` that a blurred gap between two flat
        plateaus of the bead's level would leave at the dip's depth,
        ``w = 2 sqrt(2) sigma erfinv(1 - dip / level)`` (``sigma`` the bead's blur from its
        half-level rays, else the median over the candidates). For beads seen as flat
        disks; on shaded spheres the dip is their limbs, not a gap. Default False; acts
        only on the rays that ``contacts`` gives an edge.
    noise_grey : float or None, optional
        The frame's noise per pixel, grey levels, for ``snr``; None (default): measured by
        `noise_sigma`.

    Returns
    -------
    out : (B, 9) ndarray
        One row per candidate, in their order: ``(x, y, r, n_used, contrast, rim, rms,
        spread, snr)``. ``x, y, r``: the refined circle, px (the candidate's, unchanged, where
        fewer than 12 rays were used); ``n_used``: rays whose edge the fit used (0 to
        ``n_rays``); ``contrast``: the bead's interior plateau (or rim peak) above the
        background, over the frame's contrast (99.5th percentile above the background);
        ``rim``: 1.0 where the rim-flank edge was used, else 0.0; ``rms``: the edge points'
        rms distance from the fitted circle, px; ``spread``: the interquartile spread of
        the rays' interior levels (0.5-0.7 r) over the bead's level; ``snr``: the edge's
        contrast over its noise, a Gaussian z: on the rays the fit used, the interior level
        (0.5-0.7 r; a rim bead's level 2 px inside its edge) less the level 2 px outside the
        edge, averaged, over an upper bound of the standard deviation of that mean in white
        noise of ``noise_grey`` per pixel smoothed by ``smooth_px`` (the mean over any ``n``
        of the rays at one radius has at most ``1 / n`` times the sum of a ray's correlations
        with all the others at the smallest radius sampled; the interior and the outside are
        positively correlated, so their variances add at most); infinite for a noiseless
        frame. ``(0, 9)`` for no candidate.
    polarity : str
        The polarity used: the one given, or the one measured for ``"auto"`` (``"auto"``
        is returned as given when ``cand`` is empty).

    See Also
    --------
    detect_beads : Candidates, this refinement twice, and the selection of beads.
    forward_fit_radii : Radii of rimmed beads from a model of the whole radial profile.

    Notes
    -----
    The arguments are not validated here (`detect_beads` validates its own): a
    ``polarity`` other than ``"auto"`` or ``"bright"`` acts as ``"dark"``, an ``edge``
    other than ``"auto"`` or ``"rim"`` as ``"plateau"``. From 400 candidates on, without
    ``gap_model``, the refinement runs in two batches on two threads, with identical rows
    (every frame-level quantity is computed once).

    References
    ----------
    docs/beads.md, Pipeline 4 (refinement and checks).

    Examples
    --------
    Two bright disks of radius 12 and 15.5 px, refined from candidates 1-2.5 px off:

    >>> from labkit.synth import render_beads
    >>> pos = np.array([[40.3, 45.6], [100.7, 50.2]])
    >>> rad = np.array([12.0, 15.5])
    >>> img, _ = render_beads(pos, rad, np.ones(2), (96, 160), seed=1)
    >>> out, polarity = refine_circles(img, np.array([[41.5, 44.5, 14.0], [99.0, 51.0, 13.0]]))
    >>> polarity, bool(np.all(out[:, 3] >= 60))           # rays used: 60-64 of 64 over noise seeds 0-9
    ('bright', True)
    >>> # tolerance 0.2 px: measured at most 0.08 px (radii) and 0.06 px (centres) over noise seeds 0-9
    >>> bool(np.all(np.abs(out[:, 2] - rad) < 0.2) and np.all(np.abs(out[:, :2] - pos) < 0.2))
    True
    """
    if len(cand) == 0:
        return np.zeros((0, 9)), polarity
    # one sample of the smoothed frame: white noise of sigma per pixel, smoothed by a Gaussian of s px, keeps
    # sigma / (2 sqrt(pi) s)
    sig_g = (noise_sigma(img) if noise_grey is None else float(noise_grey)) / (2 * np.sqrt(np.pi) * smooth_px)
    g = _smoothed(img, smooth_px)
    x0, y0, r0 = cand[:, 0], cand[:, 1], cand[:, 2]
    sample = np.sort(g[::8, ::8], axis=None)                         # (sorted once: its median and percentiles)
    if polarity == "auto":  # 'bright' if the candidates' centres are brighter than the frame's median
        xi = np.clip(np.rint(x0).astype(int), 0, g.shape[1] - 1)
        yi = np.clip(np.rint(y0).astype(int), 0, g.shape[0] - 1)
        polarity = "bright" if _median_all(g[yi, xi]) > _median_sorted(sample) else "dark"
    sign = 1.0 if polarity == "bright" else -1.0
    bg = float(_percentile_sorted(sample, 2 if polarity == "bright" else 98))
    ang = np.linspace(0, 2 * np.pi, n_rays, endpoint=False)
    # radius fractions along the ray, a quarter of a pixel apart at the largest candidate (linear interpolation
    # of a 1 px-smoothed profile and the rim-flank vertex need no finer step; 1/3 px moved a ring centre
    # by 0.07 px), 161 samples at most
    t = np.linspace(0.5, 1.5, int(np.clip(np.ceil(4 * float(r0.max())), 32, 160)) + 1)
    B = len(cand)
    contacts = np.broadcast_to(np.asarray(contacts, bool), (B,))
    # the frame's contrast (sign * (sample - bg) is sorted, or reversed for dark beads, unless NaN sorted last)
    shifted = sign * (sample - bg)
    shifted = shifted if sign > 0 else shifted[::-1]
    c995 = _percentile_sorted(shifted, 99.5) if not np.isnan(sample[-1]) else np.percentile(shifted, 99.5)
    norm = max(float(c995), 1e-12)

    def core(x0, y0, r0, contacts):
        """The refinement of one batch of candidates (rows of ``out``); every frame-level quantity is fixed above."""
        B, T = len(x0), len(t)
        p = _ray_profiles(g, x0, y0, r0, ang, t)
        p -= np.float32(bg)                                              # bead above 0, background at 0
        if sign < 0:
            np.negative(p, out=p)
        k07 = int(np.argmax(t > 0.7))
        inner = _median_last(p[:, ::2, :k07:2].reshape(B, -1))     # the bead's interior plateau
        flat = p.reshape(-1)                                             # (a view: ``p`` is contiguous)
        base = (np.arange(B * n_rays) * T).reshape(B, n_rays)            # ray starts: p[b, a, k] = flat[base + k]
        # a bright rim (rings, hollow discs, refraction) peaks beyond 0.7 r above the interior. Rim if the
        # bead's median ray peak exceeds its plateau by 25 % (noise on a 1 px smoothed profile moves the
        # peak of a flat interior by far less).
        peak = _median_last(p[:, :, k07:].max(axis=2))
        if edge == "auto":
            rim = peak > 1.25 * np.maximum(inner, 0)
        else:
            rim = np.full(B, edge == "rim")
        top = np.where(rim, peak, inner)                                 # the level the fractions refer to
        # the search starts at 0.7 r, or for a rim where the ray first rises above half-way to its peak
        # (the searches run on the samples from 0.7 r on: every start lies there)
        idx = np.arange(T)[None, None, :]
        up = (p >= 0.5 * (np.maximum(inner, 0) + peak)[:, None, None])[:, :, k07:]
        k_up = np.where(up.any(axis=2), k07 + np.argmax(up, axis=2), T - 1)
        rb = np.flatnonzero(rim)
        after_rim = idx[:, :, :T - k07] >= (k_up[rb] - k07)[:, :, None]   # (rims' samples from their start on)

        def crossing(fraction):
            level = fraction * top[:, None, None]
            below = p < level                                            # (on all of p: contiguous, faster)
            b07 = below[:, :, k07:]
            if len(rb):
                b07[rb] &= after_rim
            k = k07 + np.argmax(b07, axis=2)
            hit = np.take(below.reshape(-1), base + k)                   # (argmax is 0 where no sample is below)
            k = np.clip(np.where(hit, k, 1), 1, T - 1)                   # first sample below
            pa, pb = np.take(flat, base + k - 1), np.take(flat, base + k)
            lv = level[:, :, 0]
            f = np.clip((pa - lv) / np.where(pa != pb, pa - pb, 1.0), 0, 1)
            return (t[k - 1] + f * (t[1] - t[0])) * r0[:, None], hit, k

        redge, valid, _ = crossing(0.5)
        # touching beads: a ray into a contact never falls to the half level (the blurred contact is
        # shallow); the edge there is the bottom of the dip between the two beads (the contact, by symmetry,
        # for equal beads; the middle of the gap for a gap), if the ray rises again beyond it by a tenth of
        # the bead's level (a neighbour) and the dip is below 0.9 of that level (a real contact, not noise)
        k13 = min(int(np.searchsorted(t, 1.3)), T - 1)
        r75, h75, _ = crossing(0.75)
        r25, h25, _ = crossing(0.25)
        cand_dip = ~valid & ~rim[:, None] & contacts[:, None]
        if k13 - k07 >= 3 and cand_dip.any():
            bi, ai = np.nonzero(cand_dip)                                # only the rays without a half-level edge
            q = p[bi, ai]                                                # (n, T)
            km = k07 + np.argmin(q[:, k07:k13], axis=1)
            kc = np.clip(km, 1, T - 2)
            j = np.arange(len(q))
            pm, pa, pb = q[j, kc], q[j, kc - 1], q[j, kc + 1]
            beyond = np.max(np.where(idx[0] > km[:, None], q, -np.inf), axis=1)
            lv = top[bi]
            dip = (km > k07) & (km < k13 - 1) & (pm > 0.5 * lv) & (pm < 0.9 * lv)
            dip &= beyond - pm > 0.1 * lv
            den = pa - 2 * pm + pb
            off = np.clip(np.where(den > 0, 0.5 * (pa - pb) / np.where(den > 0, den, 1.0), 0.0), -0.5, 0.5)
            e_dip = (t[kc] + off * (t[1] - t[0])) * r0[bi]               # parabolic vertex of the dip
            if gap_model:
                # the dip is the middle of the gap, half the gap outside the bead's edge. A gap of width w between
                # two plateaus at the bead's level, blurred by sigma, keeps at its middle the level
                # 1 - erf(w / (2 sqrt 2 sigma)) of theirs, so w = 2 sqrt(2) sigma erfinv(1 - dip / level), with sigma
                # the bead's blur from its half-level rays (25-75 % crossings, 1.349 sigma), else the frame's
                # median; the edge is put where a half-level edge would lie (sigma^2 / (2 r) inside the edge: the
                # curvature term is added back to every ray's circle below)
                from scipy.special import erfinv

                sig_b = _row_nanmedian(np.where(valid & h75 & h25, r25 - r75, np.nan)) / 1.349
                fin = np.isfinite(sig_b)
                sig_b = np.where(fin, sig_b, np.median(sig_b[fin]) if fin.any() else 0.0)
                sg = sig_b[bi]
                w_gap = 2 * np.sqrt(2) * sg * erfinv(np.clip(1 - pm / lv, 0.0, 0.999))
                e_dip = e_dip - 0.5 * w_gap - sg**2 / (2 * np.maximum(r0[bi], 1e-6))
            redge[bi[dip], ai[dip]] = e_dip[dip]
            valid[bi[dip], ai[dip]] = True
        width = np.where(valid & h75 & h25, r25 - r75, np.nan)             # 1.349 sigma for a Gaussian edge
        if rim.any():  # rim beads only: their edges from the outer flank (see _rim_edges)
            rb = np.flatnonzero(rim)
            e, ok, w = _rim_edges(p[rb], t, r0[rb], k_up[rb], peak[rb] - np.maximum(inner[rb], 0))
            redge[rb], valid[rb], width[rb] = e, ok, w
        valid &= top[:, None] > 0
        contrast = top / norm
        cx, cy, R, used, rms = _robust_circle_fits(x0, y0, ang, redge, valid, clip_sigma)
        n_used = used.sum(axis=1)
        # the edge's contrast over its noise: on each ray the fit used, the level inside (the interior, 0.5-0.7
        # r; a rim bead's rim, _SNR_PX inside its edge) less the level _SNR_PX outside the edge (at most 1.5 r),
        # averaged over those rays, over an upper bound of that mean's standard deviation in the frame's white
        # noise (module docstring, step 3)
        dt = t[1] - t[0]
        k_out = np.clip(np.ceil(((redge + _SNR_PX) / r0[:, None] - t[0]) / dt).astype(int), 0, T - 1)
        k_in = np.clip(np.floor(((redge - _SNR_PX) / r0[:, None] - t[0]) / dt).astype(int), 0, T - 1)
        lv_out = np.take(flat, base + k_out)
        lv_in = np.where(rim[:, None], np.take(flat, base + k_in), p[:, :, :k07].mean(axis=2))
        nu = np.maximum(n_used, 1)
        d_lv = np.sum(np.where(used, lv_in - lv_out, 0.0), axis=1) / nu
        rho_out = np.min(np.where(used, t[k_out] * r0[:, None], np.inf), axis=1)
        rho_in = np.where(rim, np.min(np.where(used, t[k_in] * r0[:, None], np.inf), axis=1), t[0] * r0)
        rho_out = np.where(np.isfinite(rho_out), rho_out, t[0] * r0)
        rho_in = np.where(np.isfinite(rho_in), rho_in, t[0] * r0)
        var = sig_g**2 * (_ring_var_bound(rho_in, n_rays, smooth_px) + _ring_var_bound(rho_out, n_rays, smooth_px))
        snr = d_lv / np.sqrt(var / nu) if sig_g > 0 else np.full(len(x0), np.inf)   # (no noise: no false alarm)
        w = _row_nanmedian(np.where(used, width, np.nan))
        sigma = np.where(np.isfinite(w), w, 0.0) / 1.349
        few = n_used < 12
        with np.errstate(divide="ignore", invalid="ignore"):
            # the half-level contour of a blurred disk
            corr = np.where(R > 0, sigma**2 / (2 * np.where(R > 0, R, 1.0)), 0.0)
        # one bead's interior: the rays' levels at 0.5-0.7 r agree (a circle drawn in the gap between
        # beads, or across several, has rays in a bead and rays in a gap): their interquartile spread over
        # the plateau (or rim) level
        ray_in = _median_last(p[:, :, :k07])
        q25, q75 = _percentile_sorted(np.sort(ray_in, axis=1), [25, 75])
        spread = (q75 - q25) / np.maximum(np.abs(top), 1e-12)
        out = np.column_stack([np.where(few, x0, cx), np.where(few, y0, cy), np.where(few, r0, R + corr),
                               n_used, contrast, rim, rms, spread, snr])
        return out

    if B >= 2 * _SPLIT_MIN and not gap_model:
        # two batches on two threads (OpenCV's remap and NumPy's reductions release the GIL): measured 0.53-0.75 of
        # the time of one batch for the 759 seeds of the benchmark's 1280 x 720 frame, the same rows (every
        # frame-level quantity, the samples ``t`` among them, is fixed above; the gap model's fallback blur is a
        # median over the batch, so it runs in one)
        from concurrent.futures import ThreadPoolExecutor

        h = B // 2
        parts = (slice(0, h), slice(h, B))
        with ThreadPoolExecutor(2) as ex:
            outs = list(ex.map(lambda sl: core(x0[sl], y0[sl], r0[sl], contacts[sl]), parts))
        return np.concatenate(outs), polarity
    return core(x0, y0, r0, contacts), polarity


def _trimmed_mean(p, cut=0.25):
    """Mean over axis 1 of ``p`` after dropping the lowest and highest ``cut`` of the values (float64); sorts ``p``
    along that axis in place (a copy less)."""
    p.sort(axis=1)
    k = int(cut * p.shape[1])
    return p[:, k:p.shape[1] - k].mean(axis=1, dtype=float)


def _profile_model(q, r):
    """Radial profile of a blurred bead with a rim: ``q`` rows ``(b, a_core, a_rim, R, w, sigma)``, ``r`` (T,).

    ``b + a_core E(R) + a_rim (E(R) - E(R - w))``, with ``E(rho)`` the profile of a uniform disk of
    radius ``rho`` blurred by a Gaussian of width ``sigma``: ``Phi((rho' - r) / sigma)`` with the
    half-level contour ``rho' = rho - sigma^2 / (2 rho)`` (the curvature shift of a blurred disk).
    """
    from scipy.special import ndtr

    b, ac, ar, R, w, sg = (q[:, i:i + 1] for i in range(6))
    sg = np.maximum(np.abs(sg), 1e-3)
    Ri = np.maximum(R - np.abs(w), 0.5)
    eo = ndtr((R - sg**2 / (2 * R) - r[None, :]) / sg)
    ei = ndtr((Ri - sg**2 / (2 * Ri) - r[None, :]) / sg)
    return b + ac * eo + ar * (eo - ei)


def forward_fit_radii(img, circles, *, n_rays=64, smooth_px=1.0, n_iter=30, only_rimmed=False):
    """Radii from a forward model of each bead's radial profile: blurred disk with a rim and a core.

    The median profile over ``n_rays`` rays from each circle's centre (0.3 to 1.5 radii, a
    quarter of a pixel apart) is fitted, all beads at once by Levenberg-Marquardt, with
    `_profile_model`: background, core and rim amplitudes, outer radius, rim width and blur.
    A bright rim (dye at the surface) moves the half-level of a plain step outward; the model
    puts the edge where the rim's outer flank is, whatever the rim's height and width. Each
    bead is fitted from its given radius and from a tenth less, and the fit of lower cost
    kept: a rim blurred over about its width pushes an edge-based radius out by up to 8 %,
    and from there alone the fit can end in a second minimum (docs/beads.md, Pipeline 5).

    Parameters
    ----------
    img : (M, N) ndarray
        The frame.
    circles : (B, 3) ndarray
        Rows ``(x, y, r)``, px, from `refine_circles`.
    n_rays : int
        Rays per bead.
    smooth_px : float
        Gaussian smoothing of the frame before sampling, px.
    n_iter : int
        Levenberg-Marquardt iterations (per stage: all free, then the frame's blur fixed).
    only_rimmed : bool
        Fit only the beads whose profile rises by 5 % of the core's contrast beyond 0.6 r;
        the others keep their radius and a rim amplitude below any rim threshold.

    Returns
    -------
    (B, 6) ndarray
        Rows ``(b, a_core, a_rim, R, w, sigma)``; ``R`` the outer radius, px.

    Examples
    --------
    >>> from labkit.synth import render_beads
    >>> img, _ = render_beads(np.array([[50.3, 49.6]]), np.array([15.2]), np.ones(1), (100, 100), rim_px=3.0,
    ...                       interior=0.5, photons=0, read_noise=0)
    >>> q = forward_fit_radii(img, np.array([[50.3, 49.6, 15.6]]))
    >>> bool(abs(q[0, 3] - 15.2) < 0.05)
    True
    """
    c = np.asarray(circles, dtype=float).reshape(-1, 3)
    B = len(c)
    if B == 0:
        return np.zeros((0, 6))
    g = _smoothed(img, smooth_px)                                    # (the refinement's, within `detect_beads`)
    ang = np.linspace(0, 2 * np.pi, n_rays, endpoint=False)
    rmax = float(c[:, 2].max())
    T = int(np.clip(np.ceil(1.2 * rmax * 4), 16, 400))
    t = np.linspace(0.3, 1.5, T)
    # (B, T), a trimmed mean over the rays: a neighbour fills few. With ``only_rimmed``, the samples between 1.05 and
    # 1.3 r, which the selection below does not read, are taken only if every bead is fitted (a subset is fitted and
    # sampled anew): the same values, a fifth of the rays' samples less for beads without a rim
    need = (t < 0.6) | ((t > 0.6) & (t < 1.05)) | (t > 1.3) if only_rimmed else np.ones(T, bool)
    y = np.full((B, T), np.nan)
    y[:, need] = _trimmed_mean(_ray_profiles(g, c[:, 0], c[:, 1], c[:, 2], ang, t[need]))
    # fit in units of each bead's radius (r = t), so one step size suits all beads
    b0 = _median_last(y[:, t > 1.3])
    ac0 = _median_last(y[:, t < 0.6]) - b0
    pk = y[:, (t > 0.6) & (t < 1.05)]
    ar0 = np.where(ac0 < 0, pk.min(axis=1), pk.max(axis=1)) - b0 - ac0  # the rim's excess (darker for dark beads)
    s0 = np.full(B, 1.5) / c[:, 2]
    q = np.column_stack([b0, ac0, ar0, np.ones(B), np.full(B, 0.2), s0])
    if only_rimmed:
        # fit only the profiles that rise (in the bead's sense) by 5 % of the core's contrast beyond 0.6 r:
        # the others have no rim for the model to find (and keep their a_rim guess, below any threshold)
        sel = ar0 * np.sign(ac0) > 0.05 * np.abs(ac0)
        if not sel.all():
            out = q.copy()
            if sel.any():
                out[sel] = forward_fit_radii(img, c[sel], n_rays=n_rays, smooth_px=smooth_px, n_iter=n_iter,
                                             only_rimmed=False)
            out[~sel, 3:] = np.column_stack([c[~sel, 2], 0.2 * c[~sel, 2], s0[~sel] * c[~sel, 2]])
            return out
    if not need.all():
        y[:, ~need] = _trimmed_mean(_ray_profiles(g, c[:, 0], c[:, 1], c[:, 2], ang, t[~need]))

    def resid(q):
        return _profile_model(q, t) - np.tile(y, (len(q) // B, 1))     # (several starts: rows of y repeated)

    h = np.array([1e-4, 1e-4, 1e-4, 1e-5, 1e-4, 1e-5])

    def lm(q, free):
        lam = np.full(len(q), 1e-2)
        res = resid(q)
        cost = np.sum(res**2, axis=1)
        for _ in range(n_iter):
            J = np.stack([(resid(q + np.eye(6)[i] * h[i]) - res) / h[i] if free[i] else np.zeros_like(res)
                          for i in range(6)], axis=-1)                  # (B, T, 6)
            A = np.einsum("bti,btj->bij", J, J) + np.diag(~free)[None] * 1.0
            gvec = np.einsum("bti,bt->bi", J, res)
            D = A * np.eye(6)[None] * lam[:, None, None] + 1e-12 * np.eye(6)[None]
            qn = q - np.linalg.solve(A + D, gvec[..., None])[..., 0]
            rn = resid(qn)
            cn = np.sum(rn**2, axis=1)
            better = cn < cost
            q = np.where(better[:, None], qn, q)
            res = np.where(better[:, None], rn, res)
            cost = np.where(better, cn, cost)
            lam = np.where(better, lam / 3, lam * 4)
        return q, cost

    # the blur is the frame's (optics and smoothing), not the bead's: fit it, take the beads' median,
    # and refit with it fixed (a rim about as narrow as the blur otherwise trades width, height and blur).
    # Started from the given radius alone, a rim blurred over about its width falls into a second minimum: a wide,
    # faint "rim" and the outer radius at the half-level edge, which such a rim pushes out by 1-3 px (a bead of
    # 40 px with a 4 px rim blurred by 6 px: 43.3 px from 42-44, 40.6-40.9 from 38-40). So each bead is fitted
    # from its radius and from a tenth less (the largest push measured, 8 %), and the fit of lower cost kept
    starts = np.concatenate([q, q * np.array([1, 1, 1, 0.9, 1, 1])])
    qq, cost = lm(starts, np.ones(6, bool))
    q = np.where((cost[:B] <= cost[B:])[:, None], qq[:B], qq[B:])
    if B >= 3:
        q[:, 5] = np.median(np.abs(q[:, 5]) * c[:, 2]) / c[:, 2]
        q, _ = lm(q, np.array([True, True, True, True, True, False]))
    out = q.copy()
    out[:, 3] = q[:, 3] * c[:, 2]
    out[:, 4] = np.abs(q[:, 4]) * c[:, 2]
    out[:, 5] = np.abs(q[:, 5]) * c[:, 2]
    return out


@functools.lru_cache(maxsize=1)
def _blurred_disk_table():
    """The profile of a unit-contrast disk of radius ``Q`` blurred by a unit Gaussian, at ``Q + d`` from its
    centre, on a grid of ``(Q, d)`` (``Q`` 0.5-15, ``d`` -16 to 8, steps 0.025): ``(table, q0, d0, step)``.

    The level at distance ``u`` from the centre is the probability that a Gaussian point about ``u`` falls in
    the disk: a Rice law's CDF, ``P(chi'^2_2(u^2) <= Q^2)`` (`scipy.special.chndtr`). Interpolated linearly
    (`_blurred_disk`), its error is under ``step^2 / 8`` times the profile's curvature (at most 0.4 per blur
    squared): 3e-5 of the contrast.
    """
    from scipy.special import chndtr

    step = 0.025
    q = np.arange(0.5, 15.0 + step / 2, step)
    d = np.arange(-16.0, 8.0 + step / 2, step)
    qq, dd = np.meshgrid(q, d, indexing="ij")
    return chndtr(qq**2, 2, np.maximum(qq + dd, 0.0) ** 2), q[0], d[0], step


def _blurred_disk(Q, d, grad=False):
    """`_blurred_disk_table`'s profile at radii over blur ``Q`` and offsets ``d`` from the edge, in blurs
    (arrays of one shape; clamped to the table), interpolated bilinearly; with ``grad``, ``(F, dF/dQ, dF/dd)``,
    the derivatives the bilinear interpolant's (constant along each axis within a cell of the table)."""
    tab, q0, d0, step = _blurred_disk_table()
    nd = tab.shape[1]
    fq = np.clip((Q - q0) / step, 0, tab.shape[0] - 1.000001)
    fd = np.clip((d - d0) / step, 0, nd - 1.000001)
    iq, idd = fq.astype(np.intp), fd.astype(np.intp)
    wq, wd = fq - iq, fd - idd
    k = iq * nd + idd
    flat = tab.reshape(-1)
    f00, f01, f10, f11 = (np.take(flat, k + o) for o in (0, 1, nd, nd + 1))
    e0, e1 = f01 - f00, f11 - f10                                    # along d, at the cell's two Q
    lo = f00 + wd * e0
    hi = f10 + wd * e1
    F = lo + wq * (hi - lo)
    if not grad:
        return F
    return F, (hi - lo) / step, (e0 + wq * (e1 - e0)) / step


def _ray_median(p):
    """Median over axis 1 of ``p`` (B, A, T), by a sort (`numpy.median` partitions each of the B T short rows
    separately, several times slower here)."""
    s = np.sort(p, axis=1)
    n = p.shape[1]
    return 0.5 * (s[:, (n - 1) // 2] + s[:, n // 2])


def _edge_blur(y, t, r):
    """Background (median beyond 1.35 r), contrast (the centre's level above it) and blur, px, of median radial
    profiles ``y`` (B, T) at radius fractions ``t`` of ``r``: the blur from the 25-75 % crossings outward from
    0.3 r (``1.349 sigma`` for a blurred step; fewer on a small disk: 25 % small at a radius of 2 blurs on the
    exact profile), half the radius where they are not found."""
    b0 = _median_last(y[:, t > 1.35])
    a0 = y[:, 0] - b0
    z = (y - b0[:, None]) / np.where(a0 != 0, a0, 1.0)[:, None]
    after = t[None, :] >= 0.3
    k75 = np.argmax((z < 0.75) & after, axis=1)
    k25 = np.argmax((z < 0.25) & after, axis=1)
    return b0, a0, np.where(k25 > k75, (t[k25] - t[k75]) * r / 1.349, 0.5 * r)


def small_bead_radii(img, circles, *, others=None, n_rays=64, step_px=0.25, smooth_px=1.0, n_iter=30, max_q=None):
    """Radii of plain beads from the exact profile of a blurred disk: for beads a few blur widths across.

    The mean over ``n_rays`` rays from each circle's centre (0 to 1.6 radii, ``step_px``
    apart, on the frame smoothed as `refine_circles` smooths it; the samples near ``others`` left out)
    is fitted, all beads at once by
    Levenberg-Marquardt, with ``b + a F(r; R, sigma)``: background, contrast, radius and blur free, ``F``
    the profile of a uniform disk of radius ``R`` blurred by an isotropic Gaussian of width ``sigma``
    (`_blurred_disk`, a Rice law's CDF). The blur absorbs the smoothing, the pixels' integration and the
    rays' interpolation. Where the radius is under `_SMALL_Q` blurs, the interior at 0.5-0.7 r that
    `refine_circles` levels its edge by lies on the blurred edge's shoulder, and its radii come out large
    (+0.29 px at radius 6 px and blur 1.6 px); this model has no interior level to take.

    Parameters
    ----------
    img : (M, N) ndarray
        The frame.
    circles : (B, 3) ndarray
        Rows ``(x, y, r)``, px, from `refine_circles`.
    others : (K, 3) ndarray or None
        The frame's other beads' circles (may include ``circles``: a circle whose centre lies within
        half a bead's radius of its own is ignored for it). A ray's samples within a neighbour's
        radius plus two blurs (estimated from the 25-75 % crossings of the bead's median profile,
        at least 2 px) of its centre are left out of the bead's mean profile, and radii with no
        sample left out of the fit: a neighbour's blurred edge otherwise raises the background.
        None (default): no neighbour.
    n_rays : int
        Rays per bead.
    step_px : float
        Spacing of the samples along a ray, px (at the largest circle's scale).
    smooth_px : float
        Gaussian smoothing of the frame before sampling, px.
    n_iter : int
        Levenberg-Marquardt iterations, at most.
    max_q : float or None
        Fit only the beads whose profile's 25-75 % crossings (relative to the centre's level and the
        level beyond 1.35 r; ``1.349 sigma`` for a blurred step) give a radius under 1.5 times this
        many blurs, the others' rows NaN; None (default): all. The crossings' blur is at most 25 %
        small at a radius of 2 blurs, above 2 % small from 5 on, on the exact profile.

    Returns
    -------
    (B, 5) ndarray
        Rows ``(b, a, R, sigma, rms)``: background, contrast (negative for dark beads), radius and blur, px,
        and the fit's rms residual over ``|a|``.

    Examples
    --------
    >>> from labkit.synth import render_beads
    >>> img, _ = render_beads(np.array([[30.3, 29.6]]), np.array([6.0]), np.ones(1), (60, 60), blur_px=1.6,
    ...                       photons=0, read_noise=0)
    >>> q = small_bead_radii(img, np.array([[30.3, 29.6, 6.3]]))
    >>> bool(abs(q[0, 2] - 6.0) < 0.05)
    True
    """
    c = np.asarray(circles, dtype=float).reshape(-1, 3)
    B = len(c)
    if B == 0:
        return np.zeros((0, 5))
    img32 = np.asarray(img, dtype=np.float32)
    ang = np.linspace(0, 2 * np.pi, n_rays, endpoint=False)
    T = int(np.clip(np.ceil(1.6 * float(c[:, 2].max()) / step_px), 16, 400))
    t = np.linspace(0.0, 1.6, T)
    result = np.full((B, 5), np.nan)
    if max_q is not None:
        # a first look, on a quarter of the rays of the frame unsmoothed (the smoothing's blur added): most beads
        # are many blurs across, and are not sampled again
        _, a, s = _edge_blur(_ray_median(_ray_profiles(img32, c[:, 0], c[:, 1], c[:, 2], ang[::4], t[::2])),
                             t[::2], c[:, 2])
        fit = (a != 0) & (c[:, 2] < 1.5 * max_q * np.hypot(s, smooth_px))
        if not fit.any():
            return result
    else:
        fit = np.ones(B, bool)
    c = c[fit]
    B = len(c)
    g = _smoothed(img32, smooth_px)                                  # (the refinement's, within `detect_beads`)
    prof = _ray_profiles(g, c[:, 0], c[:, 1], c[:, 2], ang, t)                # (B, A, T)
    b0, a0, sig0 = _edge_blur(_ray_median(prof), t, c[:, 2])
    if others is not None and len(others):
        from scipy.spatial import cKDTree

        o = np.asarray(others, dtype=float).reshape(-1, 3)
        margin = np.maximum(2 * sig0, 2.0)
        reach = 1.6 * c[:, 2] + margin + o[:, 2].max()
        nb = cKDTree(o[:, :2]).query_ball_point(c[:, :2], reach)
        hit = np.zeros(prof.shape, bool)
        bi = np.repeat(np.arange(B), [len(ks) for ks in nb])
        ok_ = np.concatenate([np.asarray(ks, dtype=np.intp) for ks in nb]) if len(bi) else np.zeros(0, np.intp)
        self_ = np.hypot(o[ok_, 0] - c[bi, 0], o[ok_, 1] - c[bi, 1]) < 0.5 * c[bi, 2]      # the bead itself
        bi, ok_ = bi[~self_], ok_[~self_]
        # the stretch of each ray within a neighbour's radius plus the margin: ray p = c + rho u meets the disk
        # |p - o| < R' where rho^2 - 2 rho u.(o - c) + |o - c|^2 - R'^2 < 0 (pairs (bead, neighbour) in bead order)
        dx, dy = o[ok_, 0] - c[bi, 0], o[ok_, 1] - c[bi, 1]
        beta = np.cos(ang)[None, :] * dx[:, None] + np.sin(ang)[None, :] * dy[:, None]            # (P, A)
        disc = beta**2 - (dx**2 + dy**2 - (o[ok_, 2] + margin[bi]) ** 2)[:, None]
        sq = np.sqrt(np.maximum(disc, 0.0))
        lo, hi = beta - sq, beta + sq
        # only the (pair, ray)s whose stretch meets the sampled part of the ray, a ray's stretches joined
        pi, ai = np.nonzero((disc > 0) & (hi > 0) & (lo < c[bi, 2, None] * t[-1]))
        row = bi[pi] * len(ang) + ai
        order = np.argsort(row, kind="stable")
        row, pi, ai = row[order], pi[order], ai[order]
        if len(row):
            rho = c[bi[pi], 2, None] * t[None, :]                                              # (K, T)
            near = (rho > lo[pi, ai, None]) & (rho < hi[pi, ai, None])
            starts = np.flatnonzero(np.r_[True, row[1:] != row[:-1]])
            hit.reshape(-1, len(t))[row[starts]] = np.logical_or.reduceat(near, starts, axis=0)
        clean = ~hit
        n_clean = clean.sum(axis=1)
        y = np.where(n_clean > 0, np.sum(np.where(clean, prof, 0.0), axis=1) / np.maximum(n_clean, 1), 0.0)
        wt = (n_clean > 0).astype(float)
        enough = np.sum((n_clean >= 4) & (t > 1.35)[None, :], axis=1) >= 3   # a background left to fit
    else:
        enough = np.ones(B, bool)
        y = prof.mean(axis=1, dtype=float)
        wt = np.ones_like(y)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)              # (no clean sample beyond 1.35 r: kept)
        bo = np.nanmedian(np.where((wt > 0) & (t > 1.35)[None, :], y, np.nan), axis=1)
    b0 = np.where(np.isfinite(bo), bo, b0)
    q = np.column_stack([b0, a0, np.ones(B), np.full(B, 1.5) / c[:, 2]])

    def resid(q, y, wt):
        """Weighted residuals ``(B, T)`` of the parameters ``q`` (B, 4) and their Jacobian ``(B, 4, T)``: the
        table's derivatives by the chain rule (``Q = R / s``, ``d = (t - R) / s``, radii in units of ``r``)."""
        s = np.maximum(np.abs(q[:, 3:4]), 1e-3)
        R, a = q[:, 2:3], q[:, 1:2]
        F, FQ, Fd = _blurred_disk(np.broadcast_to(R / s, y.shape), (t[None, :] - R) / s, grad=True)
        J = np.stack([wt, F * wt, a * (FQ - Fd) / s * wt,
                      -a * (FQ * R + Fd * (t[None, :] - R)) / s**2 * np.sign(q[:, 3:4]) * wt], axis=1)
        return (q[:, 0:1] + a * F - y) * wt, J

    # Levenberg-Marquardt as in forward_fit_radii, with the analytic Jacobian, on the beads not yet converged
    lam = np.full(B, 1e-3)
    res, J = resid(q, y, wt)
    cost = np.sum(res**2, axis=1)
    act = np.arange(B)
    eye = np.eye(4)[None]
    for _ in range(n_iter):
        Ja, ra = J[act], res[act]
        A = np.matmul(Ja, Ja.transpose(0, 2, 1))
        gvec = np.matmul(Ja, ra[:, :, None])[:, :, 0]
        D = A * eye * lam[act, None, None] + 1e-12 * eye
        qn = q[act] - np.linalg.solve(A + D, gvec[..., None])[..., 0]
        rn, Jn = resid(qn, y[act], wt[act])
        cn = np.sum(rn**2, axis=1)
        better = cn < cost[act]
        # converged: a step that lowers the cost by under 1e-5 of it (on the fluorescent images the radii then lie
        # within 0.001 px of those converged to 1e-9, but one dense bead's 0.02 px; 1e-4: 0.0014 px), or lambda past
        # 1e3 (a run of refused steps)
        done = (better & (cost[act] - cn < 1e-5 * cost[act])) | (~better & (lam[act] * 4 > 1e3))
        b_ = act[better]
        q[b_], res[b_], J[b_], cost[b_] = qn[better], rn[better], Jn[better], cn[better]
        lam[act] = np.where(better, lam[act] / 3, lam[act] * 4)
        act = act[~done]
        if not len(act):
            break
    rms = np.sqrt(cost / np.maximum(wt.sum(axis=1), 1)) / np.maximum(np.abs(q[:, 1]), 1e-12)
    out = np.column_stack([q[:, 0], q[:, 1], q[:, 2] * c[:, 2], np.abs(q[:, 3]) * c[:, 2], rms])
    out[~enough] = np.nan
    result[fit] = out
    return result


def _pairs_within(x, y, reach):
    """The pairs ``i < j`` of points ``(x, y)`` at most ``reach`` apart (a k-d tree's), and their distances
    ``hypot(x_i - x_j, y_i - y_j)``: what every rule between neighbouring circles here starts from."""
    from scipy.spatial import cKDTree

    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    p = cKDTree(np.column_stack([x, y])).query_pairs(reach, output_type="ndarray").reshape(-1, 2)
    i, j = p[:, 0], p[:, 1]
    return i, j, np.hypot(x[i] - x[j], y[i] - y[j])


def _min_gap(x, y, r):
    """Each circle's smallest gap to another, ``|c_i - c_j| - r_i - r_j``, px (inf for none within ``2 max r``)."""
    g = np.full(len(x), np.inf)
    if len(x) < 2:
        return g
    i, j, d = _pairs_within(x, y, 2 * float(np.max(r)))
    d = d - r[i] - r[j]
    np.minimum.at(g, i, d)
    np.minimum.at(g, j, d)
    return g


def _small_passes(img, x, y, r, skip, polarity):
    """`small_bead_radii` on one frame's small plain beads, where its fit is sane: ``(radii, taken)``, the radii
    with the fit's where ``taken``.

    A fit is taken where it puts the radius at `_SMALL_QMIN`-`_SMALL_Q` blurs, within `_SMALL_TOL` of the refined
    one, with an rms residual under `_SMALL_RMS` of the contrast and a contrast of the beads' sign (``polarity``'s;
    for "auto", the fitted beads' majority). Beads in ``skip`` (rims, the forward model's, partly seen) are not
    fitted. First the beads that touch no other circle, twice (refine's large radii make close neighbours touch,
    which the first pass's radii may part). Their fits measure the frame's blur: where at least `_SMALL_MIN_CLEAR`
    are taken, the other beads' fits (their neighbours' samples left out) are taken too where the fitted blur
    also lies within a factor `_SMALL_BLUR_BAND` of those beads' median. Small beads at gaps under refine's bias
    (23-27 % of the radius at 2 blurs) seem to touch, and would keep refine's large radii.
    """
    r = np.array(r, dtype=float)
    taken = np.zeros(len(r), bool)
    blur = np.full(len(r), np.nan)
    tried = np.array(skip, dtype=bool)
    for clear in (True, True, False):
        if clear:
            use = (_min_gap(x, y, r) > 0) & ~tried
        elif taken.sum() >= _SMALL_MIN_CLEAR:
            use = ~tried
        else:
            break
        if not use.any():
            continue
        sel = np.flatnonzero(use)
        tried = tried | use
        qs = small_bead_radii(img, np.column_stack([x[sel], y[sel], r[sel]]), others=np.column_stack([x, y, r]),
                              max_q=_SMALL_Q)
        with np.errstate(invalid="ignore"):
            ok = (qs[:, 2] < _SMALL_Q * qs[:, 3]) & (qs[:, 2] > _SMALL_QMIN * qs[:, 3]) & (qs[:, 4] < _SMALL_RMS)
            ok &= np.abs(qs[:, 2] - r[sel]) < _SMALL_TOL * r[sel]
            sg = {"bright": 1.0, "dark": -1.0}.get(polarity, np.sign(np.median(qs[ok, 1])) if ok.any() else 0.0)
            ok &= np.sign(qs[:, 1]) == sg
            if not clear:
                ok &= np.abs(np.log(qs[:, 3] / np.median(blur[taken]))) < np.log(_SMALL_BLUR_BAND)
        r[sel[ok]] = qs[ok, 2]
        blur[sel[ok]] = qs[ok, 3]
        taken[sel[ok]] = True
    return r, taken


def exact_profile_radii(frame, beads, *, polarity="auto", flatten_px=None):
    """Radii of one frame's small, clear beads from the exact profile of a blurred disk; NaN for the others.

    What `detect_beads` does with ``small_model`` (`small_bead_radii` on the plain beads that touch no other
    circle, kept where its radius lies at 1.2-6 blur widths, within 30 % of the refined one, with an rms
    residual under 3 % of the contrast and the beads' sign of contrast; then, where at least 5 are kept, on the
    other plain beads, kept where their blur also lies within a factor 1.33 of those beads' median), on
    detections made without it, and
    returned instead of applied: `labkit.size_beads` applies it per track, to every frame of a track or to
    none, so that no track is sized by two methods.

    Parameters
    ----------
    frame : (M, N) ndarray
        The frame the beads were detected on.
    beads : pandas.DataFrame
        Its `detect_beads` table (``x_px``, ``y_px``, ``radius_px``, ``rim``, ``model``, ``partial``),
        detected with ``small_model=False``. Every row counts as a neighbour.
    polarity : {"auto", "bright", "dark"}
        The beads' contrast; "auto": the fitted beads' majority.
    flatten_px : float or None
        As given to `detect_beads`: the frame is flattened the same way before the fit.

    Returns
    -------
    (n,) ndarray
        The fitted radius, px, per row of ``beads``; NaN where the bead is not plain or its fit is not
        taken, and on every row of filled rims (``beads.attrs["filled"]``).

    Examples
    --------
    >>> from labkit.synth import render_beads
    >>> img, _ = render_beads(np.array([[30.3, 29.6]]), np.array([6.0]), np.ones(1), (60, 60), blur_px=1.6,
    ...                       photons=0, read_noise=0)
    >>> d = detect_beads(img, radius_range_px=(4, 9), small_model=False)
    >>> bool(abs(exact_profile_radii(img, d)[0] - 6.0) < 0.05)
    True
    """
    import cv2

    img = np.asarray(frame, dtype=np.float32)
    if flatten_px:
        img = img - cv2.GaussianBlur(img, (0, 0), float(flatten_px))
    if not len(beads):
        return np.zeros(0)
    if beads.attrs.get("filled"):                                    # filled rims: the rim band's middle, as there
        return np.full(len(beads), np.nan)
    x, y, r = (beads[k].to_numpy(dtype=float) for k in ("x_px", "y_px", "radius_px"))
    skip = beads["partial"].to_numpy(bool) | beads["rim"].to_numpy(bool) | beads["model"].to_numpy(bool)
    rf, taken = _small_passes(img, x, y, r, skip, polarity)
    return np.where(taken, rf, np.nan)


def _refine_select(img, cand, rmin, rmax, polarity, edge, contacts=False, gap_model=False, overlap=0.5,
                   noise=None, partial=False, depth=None, prior=None):
    """Refine the candidates and keep the beads (see `detect_beads`): arrays, the accepted ``idx`` and which circles
    are partly seen beads' (`_arc_circles`, tried on the failed seeds with ``partial``). ``depth``: the candidates
    are `_ring_seeds`' (see `_accept`). ``prior``: circles ``(x, y, r)`` kept already (the ring seeds'): a circle
    whose centre lies within ``overlap`` of the summed radii of one of them is dropped before the other rules."""
    if len(cand) == 0:
        e = np.zeros(0)
        return e, e, e, e, e, e, np.zeros(0, int), np.zeros(0, bool)
    contacts = np.broadcast_to(np.asarray(contacts, bool), (len(cand),))
    ref, pol = _refine_twice(img, cand, polarity, edge, contacts, gap_model, rmin, rmax, noise)
    n_edge = ref[:, 3]
    ok = _accept(ref, cand, rmin, rmax, depth, contacts, img.shape)
    # a seed's depth is a lower bound of its bead's radius: on a dim bead (vignetting) or a shaded sphere
    # the local threshold keeps only its brighter part, and the rays, from 0.5 to 1.5 of the depth, end
    # before the bead's edge (dense_beads_poly.jpg: 27 of 145 seeds with an edge on under 12 rays). Such
    # seeds are refined again from 1.6 and 2.5 times their depth (within the range); the first of these
    # that passes the checks replaces the seed's circle (the straddling and one-per-bead rules below then
    # judge it with the others)
    retry = np.flatnonzero(contacts & ~ok & (n_edge < 12))
    for f in _RETRY:
        if len(retry) == 0:
            break
        c2 = cand[retry].copy()
        c2[:, 2] = np.clip(c2[:, 2] * f, rmin, rmax)
        ref2, _ = _refine_twice(img, c2, pol, edge, contacts[retry], gap_model, rmin, rmax, noise)
        ok2 = _accept(ref2, c2, rmin, rmax, seeds=contacts[retry], shape=img.shape)
        ref[retry[ok2]] = ref2[ok2]
        cand = cand.copy()
        cand[retry[ok2]] = c2[ok2]
        ok[retry[ok2]] = True
        retry = retry[~ok2]
    part = np.zeros(len(cand), bool)
    if depth is not None and ok.any():
        # a ring crossed by a bright band (specular glare) can pass the checks with its circle pulled off by the
        # band's edges (frame 59 of the disc video: radii of 65-68 px on 14-18 rays against 58-59 px for the arc's
        # consensus through 20-29 rays); where the consensus circle of the rim's descents (`_arc_circles`, from the
        # refined circle) is a partly seen bead's on more rays than the refinement used, and the refined circle lies off
        # it (centre and radius over twice its inlier threshold apart: most of its rays off the refined circle; on
        # frames 0/10/30/59 of the disc video, 4/8/4/7 of 65/63/48/36 accepted ring circles), it is the ring's circle
        # (flagged ``partial``)
        j = np.flatnonzero(ok)
        a = _arc_circles(img, ref[j, :3], pol, n_alt=_ARC_ALT, noise=noise)
        off = np.hypot(np.hypot(a[:, 0] - ref[j, 0], a[:, 1] - ref[j, 1]), a[:, 2] - ref[j, 2])
        better = (a[:, 4] >= _ARC_MIN_DEG) & (a[:, 3] >= _ARC_MIN_RAYS) & (a[:, 3] > ref[j, 3])
        better &= off > 2 * np.maximum(1.5, 0.03 * a[:, 2])
        better &= (a[:, 2] > 0.7 * rmin) & (a[:, 2] < 1.3 * rmax)
        better &= (a[:, 0] >= 0) & (a[:, 0] <= img.shape[1] - 1) & (a[:, 1] >= 0) & (a[:, 1] <= img.shape[0] - 1)
        j, a = j[better], a[better]
        ref = ref.copy()
        ref[j, 0], ref[j, 1], ref[j, 2], ref[j, 3], ref[j, 6] = a[:, 0], a[:, 1], a[:, 2], a[:, 3], a[:, 5]
        part[j] = True
    x, y, r, n_edge, _, rim, rms, _, _ = ref.T
    idx = np.flatnonzero(ok)
    if prior is not None and len(prior) and len(idx):
        pr = np.asarray(prior, float).reshape(-1, 3)
        dd = np.hypot(x[idx, None] - pr[None, :, 0], y[idx, None] - pr[None, :, 1])
        idx = idx[~np.any(dd <= overlap * (r[idx, None] + pr[None, :, 2]), axis=1)]
    idx = _one_per_bead(idx, x, y, r, n_edge, overlap)
    # partly seen beads (`_arc_circles`): seeds that failed every check, whose sharp edge is a circle over a third of
    # their circumference, with a radius like the wholly seen beads', clear of every kept circle (by _OVERLAP)
    # (the ring seeds', ``depth``, too: on the disc video's frames crossed by glare, 11-14 of 50-66 circles a frame)
    fail = np.flatnonzero((contacts | (depth is not None)) & ~ok) if partial else np.zeros(0, int)
    if len(fail) and len(idx) >= 10:
        arc = _arc_circles(img, cand[fail], pol, n_alt=1 if depth is None else _ARC_ALT, noise=noise)
        lo, hi = 0.8 * np.percentile(r[idx], 5), 1.25 * np.percentile(r[idx], 95)
        good = (arc[:, 4] >= _ARC_MIN_DEG) & (arc[:, 3] >= _ARC_MIN_RAYS) & (arc[:, 2] >= lo) & (arc[:, 2] <= hi)
        good &= (arc[:, 0] >= 0) & (arc[:, 0] <= img.shape[1] - 1) & (arc[:, 1] >= 0) & (arc[:, 1] <= img.shape[0] - 1)
        if good.any():
            sel = fail[good]
            order = np.argsort(-arc[good, 3], kind="stable")
            sel, a = sel[order], arc[good][order]
            x, y, r, n_edge, rms = x.copy(), y.copy(), r.copy(), n_edge.copy(), rms.copy()
            part = part.copy()
            x[sel], y[sel], r[sel], n_edge[sel], rms[sel] = a[:, 0], a[:, 1], a[:, 2], a[:, 3], a[:, 5]
            both = np.concatenate([idx, sel])
            keep = _greedy_one_per_bead(x[both], y[both], r[both], _OVERLAP)
            keep[:len(idx)] = True                                   # the wholly seen beads stay
            idx = both[keep]
            part[sel] = True
            return x, y, r, n_edge, rms, rim, idx, part
    return x, y, r, n_edge, rms, rim, idx, part


def _refine_twice(img, cand, polarity, edge, contacts, gap_model, rmin, rmax, noise=None):
    """`refine_circles`, and a second pass from the refined circles where it can matter: ``(ref, polarity)``."""
    if noise is None:
        noise = noise_sigma(img)
    ref, pol = refine_circles(img, cand, polarity=polarity, edge=edge, contacts=contacts, gap_model=gap_model,
                              noise_grey=noise)
    # a second pass from the refined circles: rays from a centre a few px off (Hough's, on rings and
    # crowded frames) meet the edge obliquely and cross neighbours; from the refined centre they do not
    # (only where it can matter: the centre moved by more than 1 px, or under 40 of 64 rays were used)
    ok1 = (ref[:, 3] >= 12) & (ref[:, 2] > 0.5 * rmin) & (ref[:, 2] < 1.5 * rmax)
    # (seeds, the distance map's integer peaks: moved by more than a tenth of the radius; their first pass
    # has the contact rays, so a smaller offset changes the circle by far less than the contact's gap)
    moved = np.hypot(ref[:, 0] - cand[:, 0], ref[:, 1] - cand[:, 1])
    ok1 &= (moved > np.where(contacts, np.maximum(1.0, 0.1 * ref[:, 2]), 1.0)) | (ref[:, 3] < 40)
    if ok1.any():
        ref2, _ = refine_circles(img, ref[ok1, :3], polarity=pol, edge=edge, contacts=contacts[ok1],
                                 gap_model=gap_model, noise_grey=noise)
        ref[ok1] = ref2
    return ref, pol


def _accept(ref, cand, rmin, rmax, depth=None, seeds=None, shape=None):
    """Which refined circles are beads: a radius in range, an edge on at least 12 of 64 rays, an interior (or
    rim) at least 30 % of the frame's contrast, edge points within a tenth of the radius of their circle (rms; a
    circle drawn across several beads scatters more), an edge contrast of at least _K_SNR of its noise, one bead's
    interior, a refined centre near the candidate's: within half the candidate's radius, or for a ring seed
    (``depth``, `_ring_seeds`: a point of a ring's interior at ``depth`` px from the nearest rim pixel) such that the
    seed's empty disk lies inside the refined circle (its centre within ``r - depth`` of the refined one; a seed
    pushed off-centre by a glint in the interior moves by more than half its radius, and still lies inside). The
    seeds of `_seeds` (``seeds``, a boolean array over ``cand``; ``cand[:, 2]`` their depth, or the retry's trial
    radius) may pass either way, their refined centre inside the frame of ``shape`` (rows, cols): a dim bead beside
    brighter ones (vignetting, a shaded sphere deeper in a pile) falls under the local threshold on the side facing
    them, so its seed is the peak of the part left, off-centre and shallow, while its edge is sharp all round
    (dense_beads_poly.jpg: the bead at (165, 235) px, radius 48, its seed 24 px off-centre at a depth of 20 px; the
    refined circle within 10 px of the listed one, every other check passed). A refined centre outside the frame is
    a bead cut by the border, whose rays run along it: without the frame clause the rule added one circle more there,
    its centre 25 px below the bottom row, radius 82 px, on no listed bead. Not for rim-edged circles (rings: their
    mask holds the rim's band, and a seed there, where two rims merge near a contact, refined to a ring's circle 8 px
    off, across the gap, which then took the place of the ring's own: the square lattice of rings with an interior
    at 0.35 of tests/measure/test_beads.py)."""
    x, y, r, n_edge, contrast, rim, rms, spread, snr = ref.T
    ok = (r > 0.7 * rmin) & (r < 1.3 * rmax) & (n_edge >= 12) & (contrast > 0.3) & (rms <= 0.1 * r)
    ok &= snr >= _K_SNR
    ok &= spread < _MAX_SPREAD
    moved = np.hypot(x - cand[:, 0], y - cand[:, 1])
    if depth is not None:
        return ok & (moved + np.asarray(depth, float) <= r)
    near = moved < 0.5 * cand[:, 2]
    if seeds is not None and shape is not None:
        inside = (x >= 0) & (y >= 0) & (x <= shape[1] - 1) & (y <= shape[0] - 1)
        near |= np.asarray(seeds, bool) & (rim == 0) & inside & (moved + cand[:, 2] <= r)
    return ok & near


def _arc_circles(img, cand, polarity, n_rays=64, n_alt=1, noise=None):
    """Circles through the part of a bead's edge that is seen: ``(x, y, r, n_inliers, arc_deg, rms, z)`` per candidate.

    A bead at the edge of a vignetted field, or a sphere shaded on one side, shows a sharp edge on part of its
    circumference only; on the rest its level fades into the background, so the half-level rays of
    `refine_circles` scatter and the circle fails its checks. Here each of ``n_rays`` rays from the candidate's
    centre, from 0.4 to 2.2 of its radius (a seed's depth is a lower bound of its bead's radius), takes its
    steepest descent (of the frame smoothed by 1.5 px, turned so that beads are bright) as its edge; rays whose
    slope is under half the 75th percentile of the bead's are dropped (the fade), and a circle is fitted to the
    rest by consensus (`_consensus_circle`, residual threshold ``max(1.5, 0.03 r)`` px). A bright band across the
    bead (specular glare) puts a ray's steepest descent at the band's edge rather than at the bead's: each ray also
    offers its next ``n_alt - 1`` steepest descents (local ones, as steep as the kept rays' threshold and at least
    _K_SNR standard deviations of the descent in the frame's noise ``noise``, `noise_sigma` by default: in noise
    alone, three descents a ray would put 25-33 of 64 rays on some circle), and a ray is an inlier where any of its
    descents lies on the circle (`_consensus_circle`'s ``alt``). ``arc_deg`` is the arc
    the inliers span (360 less the largest angular gap between them, about the fitted centre); ``z`` the median
    over the inlier rays of the descent at their edge point over its standard deviation in the frame's noise (the
    ``sd_d`` below: an edge contrast as a Gaussian z, as `refine_circles`' ``snr`` is for whole beads). NaN rows
    where fewer than 12 rays remain or no circle is found.
    """
    out = np.full((len(cand), 7), np.nan)
    if len(cand) == 0:
        return out
    g = _smoothed(img, 1.5)
    if polarity == "dark":
        g = -g
    ang = np.linspace(0, 2 * np.pi, n_rays, endpoint=False)
    sigma = noise_sigma(img) if noise is None else float(noise)
    for b, (x0, y0, r0) in enumerate(np.asarray(cand, dtype=float)):
        t = np.linspace(0.4, 2.2, int(np.clip(7 * r0, 32, 700)) + 1)   # about a quarter of a pixel apart
        # the descent's standard deviation over a step h in white noise smoothed by s = 1.5 px: the smoothed
        # frame's covariance at distance h is K(h) = sigma^2 exp(-h^2 / (4 s^2)) / (4 pi s^2), the descent's
        # variance 2 (K(0) - K(h))
        h = (t[1] - t[0]) * r0
        sd_d = sigma * np.sqrt(2 * (1 - np.exp(-h**2 / 9.0)) / (9 * np.pi))
        prof = _ray_profiles(g, np.array([x0]), np.array([y0]), np.array([r0]), ang, t)[0]
        d = np.diff(prof, axis=1)
        k = np.argmin(d, axis=1)                                     # the steepest descent of each ray
        slope = -d[np.arange(n_rays), k]
        s_min = 0.5 * np.percentile(slope, 75)
        strong = slope >= s_min
        redge = (t[k] + 0.5 * (t[1] - t[0])) * r0
        pts = np.column_stack([x0 + np.cos(ang) * redge, y0 + np.sin(ang) * redge])[strong]
        if len(pts) < 12:
            continue
        alt = None
        if n_alt > 1:
            # each ray's steepest local descents (a local minimum of the derivative), as steep as s_min: its
            # steepest first, NaN where a ray has fewer
            loc = np.zeros_like(d, bool)
            loc[:, 1:-1] = (d[:, 1:-1] < d[:, :-2]) & (d[:, 1:-1] <= d[:, 2:])
            loc[np.arange(n_rays), k] = True
            sc = np.where(loc & (-d >= max(s_min, _K_SNR * sd_d)), -d, -np.inf)
            sc[np.arange(n_rays), k] = slope                         # (its steepest one stays, as without alt)
            top = np.argsort(-sc, axis=1, kind="stable")[:, :n_alt]
            valid = np.take_along_axis(sc, top, axis=1) > -np.inf
            ra = (t[top] + 0.5 * (t[1] - t[0])) * r0
            alt = np.stack([x0 + np.cos(ang)[:, None] * ra, y0 + np.sin(ang)[:, None] * ra], axis=-1)
            alt[~valid] = np.nan
            alt = alt[strong]
        fit = _consensus_circle(pts, max(1.5, 0.03 * r0), alt)
        if fit is None:
            continue
        xc, yc, rc, inl, used = fit
        a = np.sort(np.arctan2(used[inl, 1] - yc, used[inl, 0] - xc))
        gap = np.max(np.diff(np.concatenate([a, a[:1] + 2 * np.pi])))
        res = np.hypot(used[inl, 0] - xc, used[inl, 1] - yc) - rc
        # the descent at each inlier's edge point (its ray's step whose midpoint it is)
        ray = np.flatnonzero(strong)[inl]
        step = np.clip(np.rint(np.hypot(used[inl, 0] - x0, used[inl, 1] - y0) / r0 / (t[1] - t[0])
                               - t[0] / (t[1] - t[0]) - 0.5).astype(int), 0, d.shape[1] - 1)
        z = float(np.median(-d[ray, step])) / sd_d if sd_d > 0 else np.inf
        out[b] = xc, yc, rc, inl.sum(), np.degrees(2 * np.pi - gap), np.sqrt(np.mean(res**2)), z
    return out


def _consensus_circle(pts, thr, alt=None):
    """A RANSAC circle fit with deterministic samples: ``(xc, yc, r, inliers, points)`` or None.

    The points are edge points in angular order around a bead. The circles through every triple ``(i, i + s,
    i + 2 s)`` (indices modulo their number ``m``, for ``s = m // 6`` and ``m // 4``: points spread over a third
    to a half of the circumference, where a circle through three of them is well conditioned) are scored by
    their inliers (points within ``thr`` px of the circle), and the best one refitted (algebraic fit) to its
    inliers, twice. ``skimage.measure.ransac`` with ``CircleModel`` does the same with random samples; at 200
    trials it took 35-40 ms a bead here (Python-level fits), this 2m vectorized circles under 1 ms. ``alt``
    (``(m, k, 2)``, NaN where absent): other edge points of each point's ray; a ray is then an inlier where any
    of its points lies within ``thr``, and the fit uses its point nearest the circle. ``points``: the point of
    each ray used (``pts`` without ``alt``).
    """
    m = len(pts)
    if m < 12:
        return None
    i = np.arange(m)
    tri = np.concatenate([np.stack([i, (i + s) % m, (i + 2 * s) % m], 1) for s in {max(1, m // 6), max(1, m // 4)}])
    (ax, ay), (bx, by), (qx, qy) = (pts[tri[:, c]].T for c in range(3))
    d = 2 * (ax * (by - qy) + bx * (qy - ay) + qx * (ay - by))
    ok = np.abs(d) > 1e-9
    if not ok.any():
        return None
    a2, b2, q2 = ax**2 + ay**2, bx**2 + by**2, qx**2 + qy**2
    dd = np.where(ok, d, 1.0)
    ux = (a2 * (by - qy) + b2 * (qy - ay) + q2 * (ay - by)) / dd
    uy = (a2 * (qx - bx) + b2 * (ax - qx) + q2 * (bx - ax)) / dd
    rr = np.hypot(ax - ux, ay - uy)
    cands = pts[:, None, :] if alt is None else alt                 # (m, k, 2)

    def nearest(cx, cy, R):
        """Each ray's point nearest the circle(s) and its residual: ``(points, |residual|)``."""
        cx, cy, R = (np.atleast_1d(np.asarray(v, float))[:, None, None] for v in (cx, cy, R))
        res = np.abs(np.hypot(cands[None, :, :, 0] - cx, cands[None, :, :, 1] - cy) - R)
        res = np.where(np.isnan(res), np.inf, res)
        j = np.argmin(res, axis=2)
        return j, np.take_along_axis(res, j[..., None], axis=2)[..., 0]

    _, res = nearest(ux, uy, rr)
    score = np.where(ok, np.sum(res < thr, axis=1), -1)
    best = int(np.argmax(score))
    inl = res[best] < thr
    use = pts if alt is None else np.take_along_axis(cands, nearest(ux[best], uy[best], rr[best])[0][0][:, None, None],
                                                     axis=1)[:, 0]
    for _ in range(2):                                               # refit to the inliers
        if inl.sum() < 3:
            return None
        cx, cy, R = _batched_circles(use[None, :, 0], use[None, :, 1], inl[None, :])
        cx, cy, R = float(cx[0]), float(cy[0]), float(R[0])
        j, res = nearest(cx, cy, R)
        use = np.take_along_axis(cands, j[0][:, None, None], axis=1)[:, 0]
        inl = res[0] < thr
    return (cx, cy, R, inl, use) if inl.sum() >= 3 else None


def _mask_left_over(mask, x, y, r, rmin):
    """True where the beads' mask of `_seeds` (uint8, 255 in beads) holds, outside every circle ``(x, y, r)``, a
    region deep enough for a seed of `_dt_peaks` (0.5 rmin from its edge): beads the first pass left out, which the
    second pass of the seeds (`_more_seeds`) is for. Where the circles cover the mask, the pass is skipped (on
    `benchmarks/bench_beads.py`'s frame of 759 touching beads it found nothing and took 40 of 190 ms, the masks of
    `_extra_seeds`); a bead that no mask of the first pass holds (a dim one) is then not looked for either."""
    import cv2

    left = mask.copy()
    for xc, yc, rc in _rounded(x, y, r):
        cv2.circle(left, (xc, yc), rc, 0, -1)
    return bool(cv2.distanceTransform(left, cv2.DIST_L2, 5).max() >= 0.5 * rmin)


def _more_seeds(img, extra, cand, x, y, r, n_edge, rms, rim, idx, partial, rmin, rmax, polarity, edge, gap_model,
                noise):
    """The seeds' second pass (`detect_beads`): `_extra_seeds`' circles added to the first pass's, and the beads
    selected again from both. Arrays as `_refine_select`'s, the candidates ``cand`` first; returns them extended.

    An extra seed within 0.6 rmin of a first-pass seed (the seeds' own spacing) was refined already; one whose empty
    disk (its depth) lies inside a kept circle with an edge on at least _ARC_MIN_RAYS rays is that bead's (only to
    save time: on dense_beads_poly.jpg 38 extra seeds refined instead of 125, the same beads found; a kept circle on
    fewer rays may lie across two beads, and the seeds inside it are refined). The rest are refined and checked as
    the seeds are (no partly seen beads: their arcs on the dark surround gave 3 false circles there), and kept with a
    radius of at least rmin and an edge on at least _ARC_MIN_RAYS rays (the masks of `_extra_seeds` also have peaks
    in the gaps of a pile, on the grey of beads deeper in it: without either rule one false circle more there, of
    12 and 18 px). Then the rules of `_refine_select` on all the circles, in order of edge support (partly seen ones
    exempt from the straddling rule, as they were).
    """
    from scipy.spatial import cKDTree

    ex = extra[~np.isfinite(cKDTree(cand[:, :2]).query(extra[:, :2], distance_upper_bound=0.6 * rmin)[0])]
    if len(ex):
        ex = ex[_greedy_one_per_bead(ex[:, 0], ex[:, 1], np.full(len(ex), 0.3 * rmin), 1.0)]   # the two masks' twins
    strong = idx[n_edge[idx] >= _ARC_MIN_RAYS]
    if len(ex) and len(strong):
        pairs = cKDTree(ex[:, :2]).sparse_distance_matrix(cKDTree(np.column_stack([x[strong], y[strong]])),
                                                          float(np.max(r[strong])), output_type="ndarray")
        i, j, d = pairs["i"], pairs["j"], pairs["v"]
        inside = np.zeros(len(ex), bool)
        inside[i[d + ex[i, 2] <= r[strong][j]]] = True
        ex = ex[~inside]
    if len(ex) == 0:
        return cand, x, y, r, n_edge, rms, rim, idx, partial
    x2, y2, r2, n2, rms2, rim2, idx2, _ = _refine_select(img, ex, rmin, rmax, polarity, edge, True, gap_model,
                                                          noise=noise)
    idx2 = idx2[(r2[idx2] >= rmin) & (n2[idx2] >= _ARC_MIN_RAYS)]
    if len(idx2) == 0:
        return cand, x, y, r, n_edge, rms, rim, idx, partial
    n0 = len(x)
    cat = lambda a, b: np.concatenate([np.asarray(a, float), np.asarray(b, float)])     # noqa: E731
    cand = np.concatenate([cand, ex])
    x, y, r, n_edge, rms, rim = cat(x, x2), cat(y, y2), cat(r, r2), cat(n_edge, n2), cat(rms, rms2), cat(rim, rim2)
    partial = np.concatenate([partial, np.zeros(len(x2), bool)])
    idx = _one_per_bead(np.concatenate([idx, n0 + idx2]), x, y, r, n_edge, exempt=partial)
    return cand, x, y, r, n_edge, rms, rim, idx, partial


def _one_per_bead(idx, x, y, r, n_edge, overlap=0.5, exempt=None):
    """The circles ``idx`` (of the arrays ``x``, ``y``, ``r``, ``n_edge``) that `_refine_select`'s last two rules
    keep, in order of edge support. No straddling: a circle whose disk covers the centres of two smaller ones (within
    0.8 of its radius) is drawn across several beads (``exempt``, a boolean array over all circles, spares the partly
    seen ones). Then one circle per bead: a circle whose centre lies within ``overlap`` of the summed radii of one
    with more edge points is dropped (`_greedy_one_per_bead`)."""
    if len(idx) > 2:
        xs, ys, rs = x[idx], y[idx], r[idx]
        # the smaller circles whose centre lies within 0.8 of each circle's radius, counted over the pairs of a k-d
        # tree (a dense frame has ~1000 circles: the full matrix took 12 ms of the 759-bead frame's 125)
        a, b, dd = _pairs_within(xs, ys, 0.8 * float(np.max(rs)))
        n_in = (np.bincount(a[(dd < 0.8 * rs[a]) & (rs[b] < rs[a])], minlength=len(idx))
                + np.bincount(b[(dd < 0.8 * rs[b]) & (rs[a] < rs[b])], minlength=len(idx)))
        keep = n_in < 2
        idx = idx[keep | exempt[idx]] if exempt is not None else idx[keep]
    idx = idx[np.argsort(-n_edge[idx], kind="stable")]
    return idx[_greedy_one_per_bead(x[idx], y[idx], r[idx], overlap)]


def _greedy_one_per_bead(x, y, r, overlap=0.5):
    """Greedy keep mask, in the given order: a circle is dropped when its centre lies within ``overlap`` times
    the sum of radii (0.5: the half-sum) of an earlier kept circle, or inside its disk (pairs from a k-d tree: a
    dense frame has ~1000 circles)."""
    n = len(x)
    keep = np.ones(n, bool)
    if n < 2:
        return keep
    i, j, d = _pairs_within(x, y, max(2 * overlap, 1.0) * float(np.max(r)))   # i earlier than j
    if len(i) == 0:
        return keep
    # (and in any case a centre inside the other's disk: of two beads that far apart in a monolayer, the smaller
    # would be hidden; on dense_beads_poly.jpg a circle of 13 px in the gap beside one of 73 px)
    close = d <= np.maximum(overlap * (r[i] + r[j]), np.maximum(r[i], r[j]))
    i, j = i[close], j[close]
    order = np.argsort(j, kind="stable")
    i, j = i[order], j[order]
    starts = np.searchsorted(j, np.arange(n + 1))
    for k in np.unique(j):                                           # k in increasing order: earlier ones final
        keep[k] = not keep[i[starts[k]:starts[k + 1]]].any()
    return keep


def _rim_gradient_z(img, x, y, r, smooth_px, sigma):
    """Rims' gradient over the frame's noise, as a Gaussian z: one per circle ``(x, y, r)``, px.

    ``Q``, the mean squared gradient of the frame smoothed by ``smooth_px`` (Gaussian derivatives)
    at 64 points on each of the circles of radius ``r - 2``, ``r`` and ``r + 2`` px (the rim's band),
    is compared with its law in white noise of ``sigma`` per pixel: the gradient components are
    Gaussian with the covariances ``K(d) (1 / (2 s^2) - dx^2 / (4 s^4))`` (and ``- K dx dy / (4 s^4)``
    across), ``K(d) = sigma^2 exp(-d^2 / (4 s^2)) / (4 pi s^2)``, which give ``Q``'s mean and variance
    exactly; ``Q`` is then taken as a scaled chi-square of the same two moments (Satterthwaite), and its
    upper-tail probability returned as the Gaussian z of the same tail. Infinite where ``sigma`` is 0.
    """
    from scipy.ndimage import gaussian_filter
    from scipy.stats import chi2, norm

    f = np.asarray(img, dtype=np.float64)
    if sigma <= 0:
        return np.full(len(x), np.inf)
    s = float(smooth_px)
    gx = gaussian_filter(f, s, order=(0, 1))
    gy = gaussian_filter(f, s, order=(1, 0))
    ang = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    z = np.empty(len(x))
    for b in range(len(x)):
        rr = np.maximum(np.array([r[b] - 2.0, r[b], r[b] + 2.0]), 1.0)
        px = (x[b] + rr[:, None] * np.cos(ang)[None, :]).ravel()
        py = (y[b] + rr[:, None] * np.sin(ang)[None, :]).ravel()
        inside = (px >= 0) & (px <= f.shape[1] - 1) & (py >= 0) & (py <= f.shape[0] - 1)
        px, py = px[inside], py[inside]
        if len(px) < 12:
            z[b] = -np.inf
            continue
        xi, yi = np.rint(px).astype(int), np.rint(py).astype(int)
        q = np.mean(gx[yi, xi] ** 2 + gy[yi, xi] ** 2)
        dx, dy = xi[:, None] - xi[None, :], yi[:, None] - yi[None, :]   # the points sampled (nearest pixel)
        k = sigma**2 * np.exp(-(dx**2 + dy**2) / (4 * s**2)) / (4 * np.pi * s**2)
        cxx = k * (1 / (2 * s**2) - dx**2 / (4 * s**4))
        cyy = k * (1 / (2 * s**2) - dy**2 / (4 * s**4))
        cxy = -k * dx * dy / (4 * s**4)
        n = len(px)
        mean = (np.trace(cxx) + np.trace(cyy)) / n
        var = 2 * np.sum(cxx**2 + 2 * cxy**2 + cyy**2) / n**2          # Gaussian fourth moments (Isserlis)
        nu = 2 * mean**2 / var
        z[b] = norm.isf(max(float(chi2.sf(nu * q / mean, nu)), 1e-300))
    return z


def _ring_seeds(img, rmin, rmax, polarity):
    """Candidates for touching rings: peaks of the distance to the nearest rim pixel. ``(cand, depth, rim_mask)``.

    The rims are the thin bright (``polarity="dark"``: dark) structures of the frame smoothed by 1 px: its white
    (black) top-hat (``cv2.morphologyEx``) with a disk of diameter about half the smallest radius, wider than a rim
    and far narrower than a ring's interior, split by Otsu's threshold; pieces of that mask whose bounding box is under
    the smallest radius on both sides (glints, scratches and specks inside the rings) are removed
    (``cv2.connectedComponentsWithStats``): a ring's rim spans twice its radius. A ring's interior is then an empty
    region bounded by its rim, however tightly the rings touch (their rims separate them), so the Euclidean distance
    to the nearest rim pixel (``cv2.distanceTransform``) peaks in each ring's interior, at about its inner radius; the
    gaps between touching rings are far shallower (0.15 of the radius between three). Peaks at least 0.6 of the
    smallest radius apart and between half of it and the largest radius deep (deeper: the empty background) are the
    candidates, with the radius ``clip(depth, rmin, rmax)`` to refine from (the rim lies beyond the depth; rays
    from 0.5 to 1.5 of it). As with `separation_seeds`, no candidate spans two rings.
    """
    import cv2

    g = _smoothed(img, 1.0)
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * int(0.25 * rmin) + 1,) * 2)
    th = cv2.morphologyEx(g, cv2.MORPH_TOPHAT if polarity == "bright" else cv2.MORPH_BLACKHAT, k)
    lo, hi = (float(v) for v in np.percentile(th[::4, ::4], [0, 100]))
    _, m = cv2.threshold(_u8(th, lo, hi), 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    _, lab, st, _ = cv2.connectedComponentsWithStats(m, connectivity=8)
    small = np.maximum(st[:, cv2.CC_STAT_WIDTH], st[:, cv2.CC_STAT_HEIGHT]) < rmin
    small[0] = False                                                 # (the label of the unmasked pixels)
    m[small[lab]] = 0
    dt = cv2.distanceTransform(255 - m, cv2.DIST_L2, 5)
    pk = _peak_local_max(dt, max(2, int(0.6 * rmin)), 0.5 * rmin)
    depth = dt[pk[:, 0], pk[:, 1]].astype(float)
    sel = depth <= rmax
    pk, depth = pk[sel], depth[sel]
    cand = np.column_stack([pk[:, 1], pk[:, 0], np.clip(depth, rmin, rmax)]).astype(float).reshape(-1, 3)
    return cand, depth, m


def _touching(x, y, r):
    """Which circles touch another (centres closer than ``1 + _RING_TOUCH`` times the summed radii); all where fewer
    than half of them do (no packing to judge by: loose rings beside a small cluster are kept)."""
    out = _near_another(x, y, r, 1 + _RING_TOUCH)
    return out if len(out) and out.mean() >= 0.5 else np.ones(len(out), bool)


def _ring_beads(img, rmin, rmax, polarity, edge, noise):
    """Touching rings, for `detect_beads`' last fallback: ``(cand, x, y, r, n_edge, rms, rim, idx, partial)``.

    The peaks of the distance to the rims first (`_ring_seeds`: one per ring's interior, none across two, so the
    half-sum rule of one circle per bead), where Hough's transform agrees (one of its candidates within half the
    radius: a square packing's gap between four rings with interiors at the gaps' level is an empty region bounded
    by rims too, but by four arcs; on the square lattice of `tests/measure/test_beads.py` this drops its 12 gaps'
    circles and none of the 20 rings', on frame 0 of the disc video 1 of 64 discs' circles and the 2 on the
    hardware). Then Hough's circles (at ``_RING_MIN_DIST`` of the smallest radius) where no ring seed's circle is
    (none within ``_OVERLAP`` of the summed radii: rings cut by the frame or hidden in part, rims too faint for the rim
    mask). Last, circles that touch no other (`_touching`: in a frame of touching rings each touches one; the
    hardware around a tray) are dropped. A ring is seen by its rim, and whether the rim is brighter or darker than
    what surrounds it is not what the frame's polarity says (a ring's interior lies between its rim and the gaps:
    the scale search called bright-rimmed discs dark on frames 15, 30 and 59 of the disc video), so the seeds are
    tried with both polarities and the one with more circles is used (the given one on a tie). Seeds that fail
    every check are tried as partly seen rings (`_refine_select`'s ``partial``): a glare stripe across a disc hides
    part of its rim (frames 30-59 of the disc video: 11-14 such circles a frame, 3 on frame 0).
    """
    hcand = hough_candidates(img, rmin, rmax, _RING_MIN_DIST)
    best = None
    for pol in (polarity, "dark" if polarity == "bright" else "bright"):
        scand, depth, _ = _ring_seeds(img, rmin, rmax, pol)
        sel = _refine_select(img, scand, rmin, rmax, pol, edge, noise=noise, depth=depth, partial=True)
        sx, sy, sr, sidx = sel[0], sel[1], sel[2], sel[6]
        if len(sidx):
            # two cues agree: an empty interior bounded by rims, and a circle's worth of Hough's gradient votes (a
            # Hough candidate within half the radius): a square packing's gap between four rings whose interior is
            # at the gaps' level is bounded by rims too, but by four arcs, which give Hough no centre
            dh = np.hypot(sx[sidx, None] - hcand[None, :, 0], sy[sidx, None] - hcand[None, :, 1])
            sidx = sidx[np.min(dh, axis=1, initial=np.inf) < 0.5 * sr[sidx]]
        if best is None or len(sidx) > len(best[3]):
            best = (pol, scand, sel, sidx)
    pol, scand, (sx, sy, sr, sn, srms, srim, _, spart), sidx = best
    hx, hy, hr, hn, hrms, hrim, hidx, hpart = _refine_select(img, hcand, rmin, rmax, pol, edge, overlap=_OVERLAP,
                                                             noise=noise, prior=np.column_stack([sx[sidx], sy[sidx],
                                                                                                 sr[sidx]]))
    cand = np.concatenate([scand, hcand]).reshape(-1, 3)
    x, y, r, n_edge, rms, rim, partial = (np.concatenate([a, b]) for a, b in
                                          ((sx, hx), (sy, hy), (sr, hr), (sn, hn), (srms, hrms), (srim, hrim),
                                           (spart, hpart)))
    idx = np.concatenate([sidx, len(scand) + hidx]).astype(int)
    idx = idx[_touching(x[idx], y[idx], r[idx])]
    return cand, x, y, r, n_edge, rms, rim, idx, partial


def _filled_beads(img, rmin, rmax, noise=None):
    """Beads seen by their rim only: seeds and refinement on `edge_filled_image`, and the mask's cover.

    Returns the candidates, `_refine_select`'s arrays and the fraction of the filled mask the accepted
    circles cover.
    """
    from labkit.measure._beadfill import edge_filled_image

    ff, core = edge_filled_image(img, rmin, rmax, inner=True)
    fc, fmask = _seeds(ff, rmin, rmax, "bright")
    x, y, r, n_edge, rms, rim, idx, _ = _refine_select(ff, fc, rmin, rmax, "bright", "plateau",
                                                    np.ones(len(fc), bool), overlap=_OVERLAP, noise=0.0)
    if len(idx):
        # the filled mask holds no noise: the rim's gradient is judged on the frame, against the frame's noise
        # (the filled mask's threshold is relative to the frame's own gradients, so pure noise fills blobs too)
        from labkit.measure._beadfill import _SMOOTH_PX

        zg = _rim_gradient_z(img, x[idx], y[idx], r[idx], min(_SMOOTH_PX, max(1.0, rmin / 6)),
                             noise_sigma(img) if noise is None else noise)
        idx = idx[zg >= _K_SNR]
    cover = _covered(fmask, x[idx], y[idx], r[idx]) if len(idx) else 0.0
    if len(idx):
        # the filled mask's edge is the outer edge of the rim's gradient band; the core's the inner one: the
        # radius half-way (the rim's centre line), where the core's edge was found on at least 12 rays
        ref, _ = refine_circles(core, np.column_stack([x[idx], y[idx], r[idx]]), polarity="bright",
                                edge="plateau", contacts=True)
        ok = (ref[:, 3] >= 12) & (ref[:, 2] < r[idx]) & (ref[:, 2] > 0.5 * r[idx])
        r = r.copy()
        r[idx[ok]] = 0.5 * (r[idx[ok]] + ref[ok, 2])
    return fc, x, y, r, n_edge, rms, rim, idx, cover


def _near_another(x, y, r, factor):
    """Which circles ``(x, y, r)`` have another whose centre is closer than ``factor`` times their summed radii
    (circles with a non-finite coordinate have none)."""
    x, y, r = (np.asarray(v, dtype=float) for v in (x, y, r))
    out = np.zeros(len(x), bool)
    fin = np.flatnonzero(np.isfinite(x) & np.isfinite(y) & np.isfinite(r))
    if len(fin) < 2:
        return out
    i, j, d = _pairs_within(x[fin], y[fin], 2 * factor * float(np.max(r[fin])))
    near = d < factor * (r[fin][i] + r[fin][j])
    out[fin[i[near]]] = out[fin[j[near]]] = True
    return out


def _overlap_fraction(x, y, r):
    """Fraction of the circles ``(x, y, r)`` with a neighbour whose centre is closer than 0.8 of their summed radii
    (an overlap of more than a fifth; touching beads overlap by a few per cent at most)."""
    return float(_near_another(x, y, r, 0.8).mean()) if len(x) else 0.0


def _rounded(x, y, r):
    """``(round(x), round(y), round(r))`` per circle, Python ints for `cv2.circle` (round half to even, as `round`;
    at once: with `round` on each NumPy float, `_covered` took 7.7 ms on the benchmark's 759 beads, 1.8 ms so)."""
    return zip(*(np.rint(np.asarray(v, dtype=float)).astype(np.int64).tolist() for v in (x, y, r)), strict=True)


def _covered(mask, x, y, r):
    """Fraction of the mask's pixels inside the circles ``(x, y, r)``; 1 without a mask, 0 for an empty one."""
    import cv2

    if mask is None:
        return 1.0
    disk = np.zeros(mask.shape, np.uint8)
    for xi, yi, ri in _rounded(x, y, r):
        cv2.circle(disk, (xi, yi), ri, 255, -1)
    n = int(np.count_nonzero(mask))
    return float(np.count_nonzero(mask & disk)) / n if n else 0.0


def _smallest_gaps(x, y, r, ax, ay, ar):
    """Each circle ``(x, y, r)``'s smallest gap to another circle of ``(ax, ay, ar)`` (whose first ``len(x)`` are
    these, each itself skipped), ``hypot(dx, dy) - (r_i + r_j)``, px, wherever it is at most 0.15 ``r_i``; elsewhere a
    value above 0.15 ``r_i`` (inf for none within reach). The gaps of pairs within reach (a k-d tree's), those of the
    full matrix, bit for bit (`_forward_model_sizes` took 11.7 ms with the matrix on the benchmark's 759 beads, 0.75 ms
    so; measured). Up to 4096 pairs, or with non-finite circles, the matrix."""
    n = len(x)
    if n * len(ax) <= 4096 or not (np.all(np.isfinite(ax)) and np.all(np.isfinite(ay)) and np.all(np.isfinite(ar))):
        gap = np.hypot(x[:, None] - ax[None, :], y[:, None] - ay[None, :]) - (r[:, None] + ar[None, :])
        gap[np.arange(n), np.arange(n)] = np.inf
        return gap.min(axis=1, initial=np.inf)
    reach = 1.15 * float(np.max(r)) + float(np.max(ar))              # a gap of at most 0.15 r_i lies within
    i, j, d = _pairs_within(ax, ay, reach * (1 + 1e-6) + 1e-6)
    g = np.full(n, np.inf)
    if len(i):
        mine = i < n                                                 # (pairs of two others: not needed)
        i, j = i[mine], j[mine]
        d = d[mine] - (r[i] + ar[j])                                 # (symmetric bit for bit: the j < n too)
        np.minimum.at(g, i, d)
        jn = j < n
        np.minimum.at(g, j[jn], d[jn])
    return g


def _forward_model_sizes(img, xi, yi, ri, partial, forward_model, others=None):
    """`detect_beads`' forward model (``forward_model`` "auto" or "always") on the circles ``(xi, yi, ri)`` of one
    frame: ``(use, r)``, which circles it sizes and their radii. ``others``: the frame's other circles ``(K, 3)``,
    for the gaps (`recover_missed`'s circles among the found ones)."""
    # a bead whose profile has a rim (dye at its surface, refraction): the half-level and flank
    # edges are pulled by the rim; the forward model of the whole profile is not (see forward_fit_radii)
    # only beads clear of their neighbours (gap over 0.15 r): the profile runs to 1.5 r, and touching
    # neighbours fill too many of its rays for the trimmed mean (touching rings: the flank edge is better);
    # the others are not fitted at all (a dense packing has few clear beads: most of the cost saved)
    ox, oy, orr = (np.zeros(0),) * 3 if others is None or len(others) == 0 else np.asarray(others, float).T
    ax, ay, ar = np.concatenate([xi, ox]), np.concatenate([yi, oy]), np.concatenate([ri, orr])
    use = (_smallest_gaps(xi, yi, ri, ax, ay, ar) > 0.15 * ri) & ~np.asarray(partial, bool)   # (partly seen: none)
    if not use.any():
        return use, np.zeros(0)
    q = forward_fit_radii(img, np.column_stack([xi[use], yi[use], ri[use]]), only_rimmed=forward_model == "auto")
    # a rim: at least a tenth of the core's contrast beyond it, of the same sign (a halo outside a
    # brightfield bead is not a rim: the model has none outside the edge)
    rimmed = q[:, 2] * np.sign(q[:, 1]) > 0.1 * np.abs(q[:, 1])
    if forward_model == "always":
        rimmed[:] = True
    sane = (np.abs(q[:, 3] - ri[use]) < 0.1 * ri[use]) & (q[:, 5] < 0.3 * ri[use]) & (q[:, 4] < ri[use])
    sel = np.flatnonzero(use)
    use[sel[~(rimmed & sane)]] = False
    return use, q[rimmed & sane, 3]


def detect_beads(frame, *, radius_range_px, polarity="auto", edge="auto", flatten_px=None, refine=True,
                 forward_model="auto", candidates="auto", gap_model=False, small_model=True, dim_edge=True):
    """Beads in one frame: centres and sub-pixel radii, px, one row per bead.

    Candidates (distance-transform seeds, filled rims or Hough's circles), the ray refinement
    of `refine_circles` (twice where it can matter), a selection of the circles that are
    beads, and for rimmed beads clear of their neighbours the forward model of
    `forward_fit_radii` (module docstring, steps 0-4; docs/beads.md, Pipeline 3-5).

    Parameters
    ----------
    frame : (M, N) array_like
        One grey frame ``(row, col)``, any real dtype (converted to float32), at least
        3 x 3 px; e.g. ``stack[i]``.
    radius_range_px : (float, float)
        The expected radius range ``(rmin, rmax)``, px, ``0 < rmin < rmax``. Candidates
        are proposed within it; refined circles are kept with radii from 0.7 rmin to
        1.3 rmax. Keyword-only, as are all the others.
    polarity : {"auto", "bright", "dark"}, optional
        Beads brighter or darker than the background. ``"auto"`` (default): measured by
        `refine_circles` from the candidates, which for ``candidates="auto"`` are then
        Hough's (the seeds need a known polarity).
    edge : {"auto", "plateau", "rim"}, optional
        How `refine_circles` finds the edge: ``"plateau"`` the half-level crossing (filled
        beads), ``"rim"`` the outer flank of a bright rim (rings), ``"auto"`` (default) per
        bead.
    flatten_px : float or None, optional
        Subtract the frame smoothed by a Gaussian of this width (sigma, px, > 0) first, for
        uneven illumination (about 1.5 times the largest radius). Default None (off, as it
        lowers the interior of dense packings); 0 is off too.
    refine : bool, optional
        Default True. False: Hough's candidates (`hough_candidates`, minimum centre distance
        1.6 rmin) as they are, whatever ``candidates``, in OpenCV's order, with
        ``n_edge = 0``, ``edge_rms_px`` NaN and ``rim``, ``model`` False.
    forward_model : {"auto", "always", "never"}, optional
        ``"auto"`` (default): beads whose profile has a rim (dye at the surface, refraction),
        clear of their neighbours (gap over 0.15 r), are sized by `forward_fit_radii`, where
        the fitted rim is at least a tenth of the core's contrast, of the same sign;
        ``"always"``: every bead clear of its neighbours; ``"never"``: none. In all cases a
        fitted radius is used only if it lies within 0.1 r of the refined one, with a blur
        under 0.3 r and a rim narrower than r. Never on filled rims (no bead profile).
    candidates : {"auto", "seeds", "hough", "both", "filled", "rings"}, optional
        Where the candidates come from. ``"auto"`` (default): with a given polarity, the
        distance-transform seeds of `separation_seeds`; where the seeds' circles cover under
        half of the beads' mask, the beads outlined by closed rims of strong gradient
        (`labkit.measure._beadfill.edge_filled_image`, phase contrast) if their circles
        cover at least half of that filled mask, else touching rings' (`_ring_beads`: the peaks
        of the distance to their rims, then Hough's circles with a minimum centre distance of 0.6
        of the smallest radius where no ring is yet); with ``polarity="auto"``, Hough's.
        ``"seeds"``: the seeds alone (of both polarities with ``polarity="auto"``);
        ``"hough"``: Hough's alone; ``"both"``: seeds and Hough's together; ``"filled"``:
        the filled rims alone (no forward model; the radius half-way across the rim's
        gradient band); ``"rings"``: the touching rings' path alone (`_ring_beads`).
        The candidates used (``"auto"`` resolved to the path taken; still ``"auto"`` where
        that was the filled rims', which also sizes by the frame's own edges) are in the returned
        table's ``attrs["candidates"]``: rings stay rings, so `labkit.size_beads` gives
        ``"rings"`` to every frame of a stack whose first frame with beads took it (on the disc
        video, frame 57 of 60, crossed by glare, took Hough's alone, 24 circles, where the
        rings' path gives 59).
    gap_model : bool, optional
        Size touching beads by a model of the blurred gap at each contact instead of the
        dip's middle (see `refine_circles`; acts on the seeds' candidates only). For beads
        seen as flat disks: on the synthetic 1280 x 720 monolayer of the benchmark the
        median radius error falls from 1.15 to 0.17 px, while on the shaded spheres of
        ``dense_beads_poly.jpg`` 86 circles are kept instead of 105, hence off by default.
    small_model : bool, optional
        Default True: plain beads (no rim, not ``model``, not partly seen, touching no other
        circle) whose radius is under 6 blur widths are sized by `small_bead_radii`, the exact
        profile of a blurred disk, where its fit is sane (radius 1.2-6 blurs, within 30 % of
        the refined one, rms residual under 3 % of the contrast, contrast of the beads' sign):
        the refined radius is large there (+0.29 px at radius 6 px and blur 1.6 px). Where at
        least 5 such beads are fitted, they measure the frame's blur, and the plain beads that
        touch others are fitted too (their neighbours' samples left out), kept where their blur
        lies within a factor 1.33 of the first ones' median. The rule
        is per bead: on a stack, a bead clear on some frames and touching on others would be
        sized by two methods along its track, so `labkit.size_beads` detects with False and
        applies the fit per track (`exact_profile_radii`). Not with ``gap_model`` (the setting
        for packings, whose beads touch). False: the refined radii (also
        `labkit.measure.beadscale.estimate_bead_scale`'s trials on shrunk
        frames).
    dim_edge : bool, optional
        Default True: in a vignetted field of bright beads (their levels falling toward the
        packing's edge), the dim beads at the field's edge, which show only a lit cap, are
        added as partly seen beads (``partial``, ``n_edge`` 0): scale-space blobs of the log
        frame outside the kept beads' hull, each circle placed by the cap's sharp side
        (`labkit.measure._dimedge`). False: not looked for.

    Returns
    -------
    pandas.DataFrame
        One row per bead, sorted by ``y_px`` then ``x_px`` (except with ``refine=False``);
        an empty DataFrame with the same columns when none is found. Columns:

        - ``x_px``, ``y_px`` (float): the centre, px; ``x`` the column, ``y`` the row, pixel
          centres at integers.
        - ``radius_px`` (float): the radius, px: the refined edge's, corrected for the blur
          (``sigma^2 / (2 R)``); the forward model's outer radius where ``model``; for the
          filled rims, half-way across the rim's gradient band; `small_bead_radii`'s for
          plain beads under 6 blurs across (see ``small_model``).
        - ``hough_radius_px`` (float): the candidate's radius, px (Hough's, a seed's depth,
          or the multiple of it the refinement was retried from).
        - ``n_edge`` (int): rays whose edge the circle fit used, of 64 (at least 12; 0
          with ``refine=False``).
        - ``edge_rms_px`` (float): the edge points' rms distance from the refined circle,
          px (at most a tenth of its radius).
        - ``rim`` (bool): the bead was sized by its rim's outer flank.
        - ``model`` (bool): ``radius_px`` is `forward_fit_radii`'s.
        - ``partial`` (bool): a partly seen bead, its circle fitted to the arc of its edge
          that is seen (at least 120 degrees on at least 20 rays; ``n_edge`` counts those
          rays, ``edge_rms_px`` their rms): its radius is less certain (2-6 % small on the
          synthetic half-lit beads of ``tests/measure/test_beads_partial.py``). With ``n_edge``
          0 (and ``edge_rms_px`` NaN): a dim bead at a vignetted field's edge (``dim_edge``),
          its circle the scale-space blob's radius placed by the lit cap's sharp side (on the
          synthetic field stops there, 0.15-0.51 r off and 0.72-1.04 of the radius).

        ``attrs["filled"]`` is True where the beads are filled rims (radii half-way across the
        rim's band; `exact_profile_radii` fits none of them).

    Raises
    ------
    ParameterError
        ``radius_range_px`` not two finite radii ``0 < rmin < rmax``; ``flatten_px``
        negative or not finite; ``frame`` not 2-D or smaller than 3 x 3 px; ``polarity``,
        ``edge``, ``forward_model`` or ``candidates`` not one of the values above.

    See Also
    --------
    separation_seeds : The distance-transform seeds.
    hough_candidates : Hough's candidates.
    refine_circles : The ray refinement.
    forward_fit_radii : The forward model of rimmed beads.
    radius_range_warnings : Flags a radius range that the detections contradict.
    track_beads : Links the detections of a stack into tracks.
    labkit.measure.beadscale.estimate_bead_scale : The radius range and polarity, when not known.

    Notes
    -----
    A refined circle is a bead when its radius lies in 0.7 rmin to 1.3 rmax, its edge was
    found on at least 12 of 64 rays, its interior (or rim) is at least 30 % of the frame's
    contrast, its edge points lie within a tenth of its radius of it (rms; a circle across
    several beads scatters more), the rays' interior levels agree (interquartile spread
    under half the bead's level: one bead's interior, not a gap), its edge contrast is at
    least 6 standard deviations of its noise (``snr`` of `refine_circles`, in the frame's
    own noise, `noise_sigma`: pure noise gives no bead), and its centre lies
    within half the candidate's radius of the candidate's (for a ring seed: the seed's empty disk
    inside the refined circle). A filled rim's circle (whose
    mask holds no noise) needs instead a mean squared gradient of the frame on its rim's band
    (radii r - 2, r and r + 2 px) above that of the frame's noise with the same tail
    probability as 6 standard deviations (the law of that mean in white noise is computed,
    taken as a scaled chi-square). Seeds that fail with an edge on
    under 12 rays are refined again from 1.6 and then 2.5 times their depth, within the
    range (a seed's depth is a lower bound of its bead's radius). Then no straddling: a
    circle whose disk covers the centres of two smaller kept ones (within 0.8 of its
    radius) is dropped; and one circle per bead: in order of edge support, a circle whose
    centre lies within half the summed radii of a kept one, or inside its disk, is dropped
    (within 0.8 of the summed radii, an overlap of a fifth, on the circles of the fallbacks
    of ``candidates="auto"``, the filled rims' and Hough's at 0.6 rmin, and of
    ``candidates="filled"``; the ring seeds' circles, one per ring's interior, use the half-sum).
    On the rings' fallback a ring seed's circle needs a Hough candidate within half its radius, and,
    last, circles that touch no other (centres closer than 1.05 times the summed radii) are dropped.
    With the seeds (``"auto"``'s path or ``"seeds"``, one polarity), a second pass
    (`_more_seeds`) adds the seeds of two more masks (`_extra_seeds`: a local threshold over a
    smaller neighbourhood, for beads dimmer than their neighbourhood's brightest, and at 0.65 of the
    local range, which splits small beads from the big ones they touch), refined and checked alike,
    kept with a radius of at least rmin on at least 20 rays, and selects again from all the circles;
    it runs where the first pass's circles leave a part of the seeds' mask uncovered, deep enough for
    a seed (`_mask_left_over`).
    Seeds that fail every check are tried once more as partly seen
    beads (`_arc_circles`: the steepest descent of each of 64 rays from 0.4 to 2.2 of the
    seed's depth, the weak ones dropped, a consensus circle through the rest; on the rings'
    path each ray an inlier where one of its three steepest descents lies on it); such a circle
    is kept, flagged ``partial``, when its inliers span at least 120 degrees on at least 20
    rays, its radius lies within 0.8 of the 5th to 1.25 of the 95th percentile of the other
    beads' (at least 10 of them), its centre in the frame, and it overlaps no kept circle
    by a fifth. On the rings' path, an accepted circle that lies off its arcs' consensus
    circle (over twice the inliers' threshold) on fewer rays than the consensus holds is
    replaced by it, flagged ``partial`` (a glare band's edges pull the refinement). With
    ``candidates="auto"``, where more than a fifth of the seeds' circles
    overlap a neighbour by more than a fifth of their summed radii (a bead with a bright
    core of the other polarity is a ring in the beads' mask, and gives several seeds),
    Hough's candidates replace the seeds; and a filled rim's circle is replaced by the
    frame's own edge refined from it where that edge is found on at least 48 of 64 rays
    within 5 % rms, with the edge contrast above, the centre within a quarter of the radius
    and the radius 0.6-1 of the filled one.

    References
    ----------
    docs/beads.md, Pipeline 3-5 (candidates, refinement and checks, forward model).
    Cho et al. (2019), ``sec:matmet`` (beads sized by a circle Hough transform).

    Examples
    --------
    Three bright disks of radius 12, 15.5 and 18.3 px, at sub-pixel centres, on a
    non-square noisy frame (300 photons per unit intensity, blur 1.2 px):

    >>> from labkit.synth import render_beads
    >>> pos = np.array([[40.3, 45.6], [100.7, 50.2], [160.2, 44.9]])
    >>> rad = np.array([12.0, 15.5, 18.3])
    >>> img, _ = render_beads(pos, rad, np.ones(3), (96, 200), seed=1)
    >>> det = detect_beads(img, radius_range_px=(9, 24), polarity="bright").sort_values("x_px")
    >>> len(det), bool(det.model.any())                # flat disks: no rim, no forward model
    (3, False)
    >>> # tolerance 0.2 px: measured at most 0.07 px (radii) and 0.06 px (centres) over noise seeds 0-9
    >>> bool(np.all(np.abs(det.radius_px.to_numpy() - rad) < 0.2))
    True
    >>> bool(np.all(np.hypot(det.x_px.to_numpy() - pos[:, 0], det.y_px.to_numpy() - pos[:, 1]) < 0.2))
    True

    A frame with no bead gives an empty table:

    >>> len(detect_beads(np.zeros((50, 60)), radius_range_px=(5, 10)))
    0
    """
    with _smoothing_cache():
        return _detect_beads(frame, radius_range_px=radius_range_px, polarity=polarity, edge=edge,
                             flatten_px=flatten_px, refine=refine, forward_model=forward_model, candidates=candidates,
                             gap_model=gap_model, small_model=small_model, dim_edge=dim_edge)


def _detect_beads(frame, *, radius_range_px, polarity="auto", edge="auto", flatten_px=None, refine=True,
                  forward_model="auto", candidates="auto", gap_model=False, small_model=True, dim_edge=True):
    """`detect_beads` itself (within `_smoothing_cache`)."""
    import pandas as pd

    rr = np.asarray(radius_range_px, dtype=float).ravel()
    if rr.size != 2 or not (np.all(np.isfinite(rr)) and 0 < rr[0] < rr[1]):
        raise ParameterError(f"radius range must be two finite radii 0 < min < max (px), got {radius_range_px}; "
                             "give it with --radius-range in um.")
    rmin, rmax = float(rr[0]), float(rr[1])
    if flatten_px is not None and not (np.isfinite(flatten_px) and flatten_px >= 0):
        raise ParameterError(f"flatten_px must be a finite length >= 0 px, got {flatten_px}; about 1.5 times the "
                             "largest radius, or None (0) to not flatten.")
    img = np.asarray(frame, dtype=np.float32)
    if img.ndim != 2 or min(img.shape) < 3:
        raise ParameterError(f"frame must be a 2-D image of at least 3 x 3 px, got shape {img.shape}; give one frame "
                             "(rows, cols), e.g. stack[i].")
    if flatten_px:
        import cv2

        img = img - cv2.GaussianBlur(img, (0, 0), float(flatten_px))
    if polarity not in ("auto", "bright", "dark"):
        raise ParameterError(f"polarity must be 'auto', 'bright' or 'dark', got {polarity!r}.")
    if edge not in ("auto", "plateau", "rim"):
        raise ParameterError(f"edge must be 'auto', 'plateau' or 'rim', got {edge!r}.")
    if forward_model not in ("auto", "always", "never"):
        raise ParameterError(f"forward_model must be 'auto', 'always' or 'never', got {forward_model!r}.")
    if candidates not in ("auto", "hough", "seeds", "both", "filled", "rings"):
        raise ParameterError(f"candidates must be 'auto', 'hough', 'seeds', 'both', 'filled' or 'rings', got "
                             f"{candidates!r}.")
    cols = ["x_px", "y_px", "radius_px", "hough_radius_px", "n_edge", "edge_rms_px", "rim", "model", "partial"]
    if not refine or (polarity == "auto" and candidates in ("auto", "hough", "rings")):
        mode = "hough"                   # the seeds need the polarity; without it, Hough (refine_circles decides)
    else:
        mode = candidates
    path = mode                          # the candidates used, for ``attrs["candidates"]`` ("auto": set below)
    filled = False
    noise = noise_sigma(img) if refine else 0.0      # the frame's noise, for the edge-contrast rule
    if mode == "filled" and refine:
        cand, x, y, r, n_edge, rms, rim, idx, _ = _filled_beads(img, rmin, rmax, noise)
        partial = np.zeros(len(x), bool)
        filled = True
    elif mode == "rings":
        cand, x, y, r, n_edge, rms, rim, idx, partial = _ring_beads(img, rmin, rmax, polarity, edge, noise)
    elif mode == "hough" or not refine:
        cand = hough_candidates(img, rmin, rmax)
        mask = None
    else:
        pols = ("bright", "dark") if polarity == "auto" else (polarity,)
        seeded = [_seeds(img, rmin, rmax, p, extra=True) for p in pols]
        cand = np.concatenate([c for c, _, _ in seeded])
        mask = seeded[0][1] if len(pols) == 1 else None
        extra = seeded[0][2] if len(pols) == 1 and mode in ("auto", "seeds") else None
        n_seed = len(cand)
        if mode == "both":
            cand = np.concatenate([cand, hough_candidates(img, rmin, rmax)])
    if len(cand) == 0 and mode != "auto":
        return _with_path(pd.DataFrame(columns=cols), path)
    if not refine:
        return _with_path(pd.DataFrame({"x_px": cand[:, 0], "y_px": cand[:, 1], "radius_px": cand[:, 2],
                                        "hough_radius_px": cand[:, 2], "n_edge": 0, "edge_rms_px": np.nan,
                                        "rim": False, "model": False, "partial": False}), path)
    if not filled and mode != "rings":
        seeded = np.arange(len(cand)) < (0 if mode == "hough" else n_seed)   # refined with contact edges
        x, y, r, n_edge, rms, rim, idx, partial = _refine_select(img, cand, rmin, rmax, polarity, edge, seeded,
                                                                 gap_model, noise=noise, partial=True)
    if mode == "auto" and len(idx) >= 10 and _overlap_fraction(x[idx], y[idx], r[idx]) > _SEED_OVERLAP:
        # the seeds' circles overlap: the beads' mask is not one filled region per bead (a dark bead with a bright
        # lensing core is a ring in it, and its ring gives several seeds); Hough's circles instead
        cand = hough_candidates(img, rmin, rmax)
        x, y, r, n_edge, rms, rim, idx, partial = _refine_select(img, cand, rmin, rmax, polarity, edge, noise=noise)
        path = "hough"
    elif mode == "auto" and _covered(mask, x[idx], y[idx], r[idx]) < _MIN_COVER:
        # the seeds explain a packing of filled beads; where the circles they give leave most of the beads'
        # mask uncovered, the beads may be seen by their rim only (phase contrast: the interior at the
        # background's level): the filled mask of closed rims (`_filled_beads`), if its circles cover at least
        # half of it. Otherwise (rings and discs, whose filled mask also fills the gaps between them; irregular
        # blobs) Hough's candidates are used instead, alone (merged, the seeds' off-centre circles on rings
        # competed with Hough's)
        fcand, fx, fy, fr, fn, frms, frim, fidx, fcover = _filled_beads(img, rmin, rmax, noise)
        if len(fidx) and fcover >= _MIN_COVER:
            cand, x, y, r, n_edge, rms, rim, idx = fcand, fx, fy, fr, fn, frms, frim, fidx
            partial = np.zeros(len(x), bool)
            filled = True
            path = None                  # (not ``candidates="filled"``'s: the frame's own edges below too)
            if len(idx):
                # a bead with an intensity edge of its own inside the filled rim (a colloid's dark ring around its
                # bright core: the filled mask ends at the outer edge of the gradient band, 3-4 px beyond the ring)
                # is sized by that edge: refined on the frame from the filled circle, with an edge on at least 48 of
                # 64 rays, rms under 5 % of the radius, the edge contrast of the other beads, the centre within a
                # quarter of the radius and the radius 0.6-1 of the filled one (measured on trackpy's brightfield
                # colloids: 10.9-11.6 px against 14.4-15.3, every one; on the microgels none, whose frame edges
                # lie outside their filled rims or fail the checks)
                ref, _ = refine_circles(img, np.column_stack([x[idx], y[idx], r[idx]]), polarity=polarity, edge=edge,
                                        noise_grey=noise)
                own = (ref[:, 3] >= 48) & (ref[:, 6] <= 0.05 * ref[:, 2]) & (ref[:, 8] >= _K_SNR)
                own &= np.hypot(ref[:, 0] - x[idx], ref[:, 1] - y[idx]) < 0.25 * r[idx]
                own &= (ref[:, 2] > 0.6 * r[idx]) & (ref[:, 2] < r[idx])
                x, y, r, n_edge, rms = x.copy(), y.copy(), r.copy(), n_edge.copy(), rms.copy()
                sel = idx[own]
                x[sel], y[sel], r[sel], n_edge[sel], rms[sel] = (ref[own, c] for c in (0, 1, 2, 3, 6))
        else:
            # rings (their filled mask is the packing): `_ring_beads`
            cand, x, y, r, n_edge, rms, rim, idx, partial = _ring_beads(img, rmin, rmax, polarity, edge, noise)
            path = "rings"
    if mode == "auto":
        path = "seeds" if path == "auto" else path or "auto"
    if path == "seeds" and extra is not None and len(idx) and _mask_left_over(mask, x[idx], y[idx], r[idx], rmin):
        extra = extra()
        cand, x, y, r, n_edge, rms, rim, idx, partial = _more_seeds(img, extra, cand, x, y, r, n_edge, rms, rim, idx,
                                                                    partial, rmin, rmax, polarity, edge, gap_model,
                                                                    noise)
    if len(cand) == 0:
        return _with_path(pd.DataFrame(columns=cols), path)
    idx = idx[np.lexsort((x[idx], y[idx]))]
    r = r.copy()
    model = np.zeros(len(r), bool)
    if len(idx) and forward_model != "never" and not filled:   # (a filled mask has no bead profile)
        use, rq = _forward_model_sizes(img, x[idx], y[idx], r[idx], partial[idx], forward_model)
        r[idx[use]] = rq
        model[idx[use]] = True
    if len(idx) and not filled and small_model and not gap_model:
        # plain beads a few blur widths across: the exact blurred disk's radius (`_small_passes`)
        r[idx] = _small_passes(img, x[idx], y[idx], r[idx], partial[idx] | rim[idx].astype(bool) | model[idx],
                               polarity)[0]
    out = pd.DataFrame({"x_px": x[idx], "y_px": y[idx], "radius_px": r[idx],
                        "hough_radius_px": cand[idx, 2], "n_edge": n_edge[idx].astype(int),
                        "edge_rms_px": rms[idx], "rim": rim[idx].astype(bool), "model": model[idx],
                        "partial": partial[idx]})
    if path == "seeds" and polarity == "bright" and dim_edge and len(idx):
        # the dim beads at a vignetted field's edge, which no edge fit sizes (`labkit.measure._dimedge`): partly
        # seen beads, their circle placed by the lit cap's sharp side
        from labkit.measure._dimedge import dim_edge_beads

        add = dim_edge_beads(img, x[idx], y[idx], r[idx], partial[idx], noise)
        if len(add):
            out = pd.concat([out, pd.DataFrame({"x_px": add[:, 0], "y_px": add[:, 1], "radius_px": add[:, 2],
                                                "hough_radius_px": add[:, 3], "n_edge": 0, "edge_rms_px": np.nan,
                                                "rim": False, "model": False, "partial": True})], ignore_index=True)
            out = out.sort_values(["y_px", "x_px"], ignore_index=True)
    out = _with_path(out, path)
    out.attrs["filled"] = filled                # (filled rims' radii are the rim's band's middle: no small-bead fit)
    return out


def _with_path(df, path):
    """``df`` with the candidates `detect_beads` used in ``df.attrs["candidates"]`` (what to give it for the other
    frames of a stack: one kind of bead, one path)."""
    df.attrs["candidates"] = path
    return df


def track_beads(detections, *, search_range_px, memory=3, radius_weight=1.0):
    """Link detections into tracks with trackpy, by position and radius.

    Parameters
    ----------
    detections : pandas.DataFrame
        Columns ``frame``, ``x_px``, ``y_px``, ``radius_px`` (px; x the column, y the row).
    search_range_px : float
        The largest step between frames, px, in the space ``(x, y, radius_weight * r)``.
    memory : int
        Frames a bead may be missed and keep its identity.
    radius_weight : float
        Weight of the radius among the linking coordinates (trackpy's advice for linking by
        size: a scaled size column in ``pos_columns``). With 1, a change of 1 px in radius
        counts as a step of 1 px: a bead that swells by 30 % over 50 frames changes by
        0.6 % of its radius per frame, far inside the search range, while a neighbour of
        another size is pushed away. 0 links by position alone.

    Returns
    -------
    pandas.DataFrame
        ``detections`` with a ``particle`` column.

    Raises
    ------
    ParameterError
        A search range or weight that is not a finite positive number (weight >= 0).

    Examples
    --------
    >>> import pandas as pd
    >>> det = pd.DataFrame({"frame": [0, 0, 1, 1], "x_px": [10.0, 30.0, 11.0, 29.0],
    ...                     "y_px": [10.0, 10.0, 10.5, 10.0], "radius_px": [5.0, 8.0, 5.2, 8.1]})
    >>> track_beads(det, search_range_px=5).sort_values(["frame", "x_px"]).particle.tolist()
    [0, 1, 0, 1]
    """
    import trackpy as tp

    if not (np.isfinite(search_range_px) and search_range_px > 0):
        raise ParameterError(f"search_range_px must be a finite number > 0 px, got {search_range_px!r}; "
                             "use about half the smallest bead radius.")
    if not (np.isfinite(radius_weight) and radius_weight >= 0):
        raise ParameterError(f"radius_weight must be a finite number >= 0, got {radius_weight!r}; 1 weighs a "
                             "change in radius like a step in position, 0 ignores it.")
    tp.quiet()
    df = detections.rename(columns={"x_px": "x", "y_px": "y"})
    cols = ["y", "x"]
    if radius_weight > 0 and "radius_px" in df:
        df = df.assign(_r_scaled=df["radius_px"] * float(radius_weight))
        cols = ["y", "x", "_r_scaled"]
    linked = tp.link(df, search_range=search_range_px, memory=memory, pos_columns=cols)
    return linked.drop(columns=["_r_scaled"], errors="ignore").rename(columns={"x": "x_px", "y": "y_px"})


_ASPECT_WARN = 0.1  # bead_aspect: a median width over height farther than this from 1 is said (size_beads). Round
#                    beads measured 1.000-1.001 (fluorescent_beads_dense.png 599 beads, _sparse.bmp 66, trackpy's
#                    bulk_water 392, a biopixR ring-bead frame 29, benchmarks/bench_beads.py's 50 beads 47); that
#                    frame stretched 1.33 times along x, 1.329; the hydrogel video of particletracker, 1.375
_ASPECT_MIN_BEADS = 20  # ... over at least this many beads whose half-level region is their own


def bead_aspect(img, det, *, polarity):
    """The beads' median width over height: a check that the pixels are square.

    Each bead's region above the half level between its centre (the median over a fifth of its radius) and the
    5th percentile of the window 1.5 radii around it, the connected part holding its centre; a region that reaches
    the window's border (merged with its neighbours through the contacts, as in dense packings of soft-edged beads)
    is left out. Its width over height is the ratio of the standard deviations of its pixels' columns and rows
    (for an ellipse with axes along them, the ratio of its axes). Round beads give 1; beads that look stretched
    along x or y all alike (a video resized to another aspect ratio, a camera's non-square pixels) give the
    stretch, which a circle fit averages into its radius.

    Parameters
    ----------
    img : (M, N) array_like
        The frame.
    det : pandas.DataFrame
        Its circles: ``x_px``, ``y_px``, ``radius_px``.
    polarity : {"bright", "dark"}
        The beads' polarity.

    Returns
    -------
    aspect : float
        The median width over height (NaN where no bead could be measured).
    n : int
        The beads measured.

    Raises
    ------
    ParameterError
        ``polarity`` not ``"bright"`` or ``"dark"``.

    Examples
    --------
    >>> from labkit.measure.beadscale import _example_image
    >>> img = _example_image()            # 12 bright beads of radius 20 px
    >>> det = detect_beads(img, radius_range_px=(15, 30))
    >>> a, n = bead_aspect(img, det, polarity="bright")
    >>> bool(abs(a - 1) < 0.01), n
    (True, 12)
    """
    from skimage.measure import label

    if polarity not in ("bright", "dark"):
        raise ParameterError(f"polarity must be 'bright' or 'dark', got {polarity!r}: the beads' own (e.g. "
                             "estimate_bead_scale's).")
    g = _smoothed(np.asarray(img, np.float32), 1.0)
    if polarity == "dark":
        g = -g                                                       # (a new array: the cached one stays as it is)
    h, w = g.shape
    out = []
    for x, y, r in det[["x_px", "y_px", "radius_px"]].to_numpy(float):
        n, xi, yi, c = int(np.ceil(1.5 * r)), round(x), round(y), max(1, int(0.2 * r))
        if xi - n < 0 or yi - n < 0 or xi + n > w - 1 or yi + n > h - 1:
            continue
        win = g[yi - n:yi + n + 1, xi - n:xi + n + 1]
        half = 0.5 * (float(np.median(win[n - c:n + c + 1, n - c:n + c + 1])) + float(np.percentile(win, 5)))
        lab = label(win > half)
        m = lab == lab[n, n]
        if lab[n, n] == 0 or m[0].any() or m[-1].any() or m[:, 0].any() or m[:, -1].any():
            continue
        yy, xx = np.nonzero(m)
        out.append(float(np.std(xx) / np.std(yy)))
    return (float(np.median(out)) if out else float("nan")), len(out)


_TRANSIENT_AGREE = 0.1  # drop_transients: the bead's circles on the frames before and after agree within this fraction
#                        of their radius, in (x, y, r). On the hydrogel video (particletracker's testdata/hydrogel.mp4,
#                        50 frames, 635 beads of radius 13 px a frame) a circle and its bead's circles a frame before
#                        and after lie 0.057 / 0.166 / 0.405 r apart (median / 90th / 99th percentile, pairs agreeing)
_TRANSIENT_OFF = 0.25   # ... and the frame's circle lies farther than this fraction of the radius from theirs (and
#                        within one radius: the same bead). Measured there: the circles that broke tracks lay 0.4-0.5 r
#                        off (the centre 5-6 px toward a gap, the radius 3-4 px large, on one frame); a bead that swells
#                        by 20 % between two frames leaves the frames around it disagreeing, and is never dropped


def drop_transients(detections):
    """Detections that the same bead's circles on the frames around them contradict.

    A bead that stays still has about one circle from frame to frame. Where the circles of the nearest bead on the
    frame before and the frame after (on the first and last frames: the next two, the previous two) agree with
    each other within ``_TRANSIENT_AGREE`` (0.1) of their radius in ``(x, y, r)``, a circle of this frame that lies
    more than ``_TRANSIENT_OFF`` (0.25) of the radius from their mean (the nearer frame's at the ends), but within
    one radius, and is the nearest of its frame to it, is a failed fit of that bead on one frame: a circle pulled
    toward a gap, or across the bead and its neighbour's rim. Linked, it breaks its track (the next frame's circle
    lies beyond the search range from it) or moves its fit; dropped, the track is linked across the frame
    (`track_beads`' memory) and the bead looked for there at the track's prediction (`recover_missed`). A bead
    that moves by more than a tenth of its radius a frame, or that swells or dries fast, has disagreeing neighbours
    and is never dropped.

    Parameters
    ----------
    detections : pandas.DataFrame
        Columns ``frame``, ``x_px``, ``y_px``, ``radius_px``.

    Returns
    -------
    kept : pandas.DataFrame
        The other rows.
    n_dropped : int
        The rows dropped.

    Raises
    ------
    ParameterError
        A column above missing.

    Examples
    --------
    A still bead whose circle on frame 2 of 5 lies 5 px off with a radius 4 px large:

    >>> import pandas as pd
    >>> det = pd.DataFrame({"frame": range(5), "x_px": [50.0, 50.2, 55.0, 50.1, 49.9],
    ...                     "y_px": [40.0, 40.1, 43.0, 39.9, 40.0], "radius_px": [13.0, 13.1, 17.0, 13.0, 13.1]})
    >>> kept, n = drop_transients(det)
    >>> kept.frame.tolist(), n
    ([0, 1, 3, 4], 1)
    """
    from scipy.spatial import cKDTree

    missing = [c for c in ("frame", "x_px", "y_px", "radius_px") if c not in detections]
    if missing:
        raise ParameterError(f"detections lack the columns {missing}; give detect_beads' rows with a 'frame' column.")
    frames = {int(f): g for f, g in detections.groupby("frame")}
    order = sorted(frames)
    xyr = {f: g[["x_px", "y_px", "radius_px"]].to_numpy(float) for f, g in frames.items()}
    drop = []
    for k, f in enumerate(order if len(order) >= 3 else []):
        # the frames around it: the one before and the one after, or at either end the next (previous) two; only
        # frames one step apart, so that a gap in the frames (none detected) is not taken for a still bead
        pair = (order[k - 1], order[k + 1]) if 0 < k < len(order) - 1 else \
            ((order[1], order[2]) if k == 0 else (order[-2], order[-3]))
        if max(abs(p - f) for p in pair) > 2 or abs(pair[0] - pair[1]) > 2:
            continue
        c, a, b = xyr[f], xyr[pair[0]], xyr[pair[1]]
        a = a[cKDTree(a[:, :2]).query(c[:, :2])[1]]
        b = b[cKDTree(b[:, :2]).query(c[:, :2])[1]]
        ref = (a + b) / 2 if 0 < k < len(order) - 1 else a           # (a: the nearer frame at the ends)
        agree = np.linalg.norm(a - b, axis=1) <= _TRANSIENT_AGREE * ref[:, 2]
        off = np.linalg.norm(c - ref, axis=1)
        bad = agree & (off > _TRANSIENT_OFF * ref[:, 2]) & (np.hypot(*(c[:, :2] - ref[:, :2]).T) < ref[:, 2])
        if bad.any():
            # the bead's own circle of this frame: the nearest to the reference (else it is another bead's)
            near = cKDTree(c[:, :2]).query(ref[bad, :2])[1]
            idx = np.flatnonzero(bad)
            drop.extend(frames[f].index[idx[near == idx]])
    return detections.drop(index=drop), len(drop)


def drop_short_tracks(tracks, *, min_track):
    """Tracks of at least ``min_track`` frames, and the number of tracks dropped.

    Parameters
    ----------
    tracks : pandas.DataFrame
        Linked detections with ``particle`` and ``frame``.
    min_track : int
        The fewest frames a kept track spans (>= 1).

    Returns
    -------
    kept : pandas.DataFrame
        The rows of the tracks that are long enough.
    counts : dict
        ``n_tracks``, ``n_kept``, ``n_short`` (tracks), ``min_track``.

    Raises
    ------
    ParameterError
        ``min_track`` below 1.

    Examples
    --------
    >>> import pandas as pd
    >>> tr = pd.DataFrame({"particle": [0, 0, 0, 1], "frame": [0, 1, 2, 1]})
    >>> kept, counts = drop_short_tracks(tr, min_track=3)
    >>> counts
    {'n_tracks': 2, 'n_kept': 1, 'n_short': 1, 'min_track': 3}
    """
    if not (int(min_track) == min_track and min_track >= 1):
        raise ParameterError(f"min_track must be an integer >= 1 (frames), got {min_track!r}; the default is a "
                             "tenth of the stack, at least 3.")
    n = tracks.groupby("particle")["frame"].nunique()
    long = n.index[n >= min_track]
    kept = tracks[tracks["particle"].isin(long)]
    return kept, {"n_tracks": len(n), "n_kept": len(long), "n_short": len(n) - len(long),
                  "min_track": int(min_track)}


_REC_CENTRE = 0.1  # recover_missed: a recovered circle's centre lies within this fraction of the track's radius of its
#                   prediction (`_predict`). Measured on the disc video's 78 kept tracks, each found circle against
#                   the prediction from the track's other frames: within 0.030 / 0.062 / 0.093 r (75th / 90th / 95th
#                   percentile) inside the spans, 0.038 / 0.104 / 0.142 r at their ends (156 circles)
_REC_RADIUS = 0.05  # ... and its radius within this fraction of the predicted radius. Measured there: 0.014 / 0.034 /
#                     0.060 inside the spans, 0.020 / 0.049 / 0.093 at their ends; a swelling bead's radius changes by
#                     under 1 % a frame (the 30 % of test_beads_scale.py's stacks over 50 frames), which the
#                     interpolation carries over
_REC_ARC_RAYS = 16  # ... and an arc's circle is supported by at least this many of 64 rays (a quarter; a blind
#                     detection's partly seen bead needs _ARC_MIN_RAYS, 20, its centre and radius free). Measured on
#                     the disc video: of 3520 predictions moved off the discs into the gaps (clear of every circle by
#                     half the summed radii; frames 5, 35, 50, 59, both polarities), 1 passed on 14, 16 or 18 rays, none
#                     on 20; at 20 the tracks over all 60 frames came to 51, at 16 to 55


_REC_TEMPLATE = 0.9  # ... and where neither passes, the bead's own patch from the track's nearest frame found by the
#                      detection (`_template_at`) matches with a masked normalised correlation of at least this, its
#                      peak inside the offsets and the scales searched. Measured on the disc video (frames 5, 35, 50,
#                      59): the found discs against their own patch of the frame before, 0.994 / 0.996 / 0.999 (1st /
#                      5th percentile / median, 248 discs); patches of 20 found discs a frame matched at 40 points a
#                      frame in the gaps (clear of every circle by half the summed radii, the test of
#                      _REC_ARC_RAYS): 1937 of 1950 with no peak inside, the other 13 at most 0.49 (each missed
#                      bead tries up to three windows, see `recover_missed`); the discs missed under glare stripes
#                      0.87-0.999
_TPL_SCALES = (0.94, 0.97, 1.0, 1.03, 1.06)  # `_template_at`'s patch scales: a swelling bead grows by under 1 % a
#                                              frame (see _REC_RADIUS), so a patch up to 6 frames away is within
#                                              reach, and the best scale is refined between its neighbours (parabola)
_TPL_MASK = 1.05  # ... its mask: the disk within this many radii of the patch's circle (the bead and its edge's blur,
#                   not its neighbours': touching beads' centres lie two radii apart)


def _predict(f, v, m, k=3):
    """A track's value on frame ``m`` from its found frames ``f`` (sorted, ``m`` not among them) and values ``v``:
    ``(value, lo, hi)``. The medians of the values of the ``k`` found frames before ``m`` and of the ``k`` after it,
    each placed at the median of its frames, interpolated linearly to ``m`` (inside the span; a drift or a swelling
    carries over), or the one side's median outside it; ``lo`` and ``hi`` the smaller and the larger of the two
    sides' medians (the one side's outside the span). A median of three is not moved by one circle pulled off by
    glare: on the disc video a track's last circle before a glare band lay 9 px off its others (frame 45 of the disc
    at (356, 775)), the disc's arc on frame 47 within 4 px of their median."""
    b, a = f < m, f > m
    sides = [(np.median(f[b][-k:]), np.median(v[b][-k:]))] if b.any() else []
    sides += [(np.median(f[a][:k]), np.median(v[a][:k]))] if a.any() else []
    if len(sides) == 1:
        return (float(sides[0][1]),) * 3
    (f0, v0), (f1, v1) = sides
    return float(v0 + (v1 - v0) * (m - f0) / (f1 - f0)), float(min(v0, v1)), float(max(v0, v1))


def _search_at(img, pred, rmin, rmax, polarities, edge, noise):
    """The bead at each predicted circle ``pred`` of one frame (``(B, 5)``: x, y, r and the radius's ``lo``, ``hi``
    of `_predict`, px), or NaN rows: ``(x, y, r, n_edge, rms, partial)`` (see `recover_missed`)."""
    out = np.full((len(pred), 6), np.nan)
    best = np.full(len(pred), -1.0)                                  # rays of the best circle kept so far
    r_lo, r_hi = (1 - _REC_RADIUS) * pred[:, 3], (1 + _REC_RADIUS) * pred[:, 4]
    pred = pred[:, :3]

    def near_prior(x, y, r):
        return (np.hypot(x - pred[:, 0], y - pred[:, 1]) <= _REC_CENTRE * pred[:, 2]) & (r >= r_lo) & (r <= r_hi)

    for pol in polarities:
        # the whole edge: `refine_circles` from the prediction (twice where it can matter, `_refine_twice`, as
        # `detect_beads` refines), with `detect_beads`' checks of a bead (`_accept`:
        # edge rays, contrast, rms, edge contrast of _K_SNR, one interior, the centre near the candidate's), on at
        # least _ARC_MIN_RAYS rays, as a partly seen bead (`_accept`'s 12 rays: on the disc video, predictions moved
        # off the discs into the gaps between them, clear of every circle by half the summed radii, passed on 4 of
        # 1760 on frames 5, 35, 50 and 59, on 12-18 rays; on 20, one, a disc no detection had found on frame 5)
        ref, _ = _refine_twice(img, pred, pol, edge, np.zeros(len(pred), bool), False, rmin, rmax, noise)
        ok = _accept(ref, pred, rmin, rmax) & (ref[:, 3] >= _ARC_MIN_RAYS) & (ref[:, 3] > best)
        ok &= near_prior(ref[:, 0], ref[:, 1], ref[:, 2])
        out[ok] = np.column_stack([ref[ok, 0], ref[ok, 1], ref[ok, 2], ref[ok, 3], ref[ok, 6], np.zeros(ok.sum())])
        best[ok] = ref[ok, 3]
    whole = best >= 0
    for pol in polarities:
        # part of the edge (a glare band across the bead), where no whole edge passed (as `detect_beads` tries the
        # arcs on the seeds that fail every check): `_arc_circles`' consensus circle, each ray offering its
        # _ARC_ALT steepest descents, on _REC_ARC_RAYS rays over _ARC_MIN_DEG, its inliers' median descent at least
        # _K_SNR standard deviations of the frame's noise
        a = np.full((len(pred), 7), np.nan)
        a[~whole] = _arc_circles(img, pred[~whole], pol, n_alt=_ARC_ALT, noise=noise)
        with np.errstate(invalid="ignore"):
            ok = (a[:, 3] >= _REC_ARC_RAYS) & (a[:, 4] >= _ARC_MIN_DEG) & (a[:, 6] >= _K_SNR)
            ok &= near_prior(a[:, 0], a[:, 1], a[:, 2]) & (a[:, 3] > best) & ~whole
        out[ok] = np.column_stack([a[ok, 0], a[ok, 1], a[ok, 2], a[ok, 3], a[ok, 5], np.ones(ok.sum())])
        best[ok] = a[ok, 3]
    return out


def _template_at(img, src, circle, pred):
    """The bead of circle ``circle`` (x, y, r, px) of frame ``src``, looked for in ``img`` about the predicted circle
    ``pred`` (x, y, r): ``(x, y, r, score)``, NaN where the best match is not a peak inside the search.

    The patch of ``src`` about ``circle``, resampled at each of _TPL_SCALES about its centre, is matched to ``img``
    (``cv2.matchTemplate``, normalised correlation coefficient, masked to the disk of _TPL_MASK radii) at every
    offset of the predicted centre up to ``_REC_CENTRE`` of its radius; the best offset and scale are refined by a
    parabola through their neighbours. The circle found is the patch's circle moved there and scaled: a bead whose
    edge a glare band or a bar hides, whose interior and rim still look as on the frame its track found it on.
    ``score`` is the correlation at the best offset and scale; NaN where that lies on the border of the offsets or
    at an end of the scales (no peak: the bead's match lies farther off than the prediction allows)."""
    import cv2

    x0, y0, r0 = (float(v) for v in circle)
    px, py, pr = (float(v) for v in pred)
    src = np.asarray(src, np.float32)
    img = np.asarray(img, np.float32)
    s_max = int(np.ceil(_REC_CENTRE * pr))
    flags = cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP
    maps = []
    for s in _TPL_SCALES:
        h = int(np.ceil(_TPL_MASK * r0 * s)) + 1
        # the patch: src at (x0 + (u - h) / s, y0 + (v - h) / s) for u, v in 0..2h; the search window: img at
        # (px - h - s_max + u, ...), so an offset (i, j) of the match puts the patch's centre at (px + i - s_max, ...)
        tpl = cv2.warpAffine(src, np.array([[1 / s, 0, x0 - h / s], [0, 1 / s, y0 - h / s]]), (2 * h + 1,) * 2,
                             flags=flags)
        win = cv2.warpAffine(img, np.array([[1.0, 0, px - h - s_max], [0, 1.0, py - h - s_max]]),
                             (2 * (h + s_max) + 1,) * 2, flags=flags)
        yy, xx = np.mgrid[-h:h + 1, -h:h + 1]
        mask = (np.hypot(xx, yy) <= _TPL_MASK * r0 * s).astype(np.float32)
        maps.append(np.nan_to_num(cv2.matchTemplate(win, tpl, cv2.TM_CCOEFF_NORMED, mask=mask), nan=-1.0))
    maps = np.stack(maps)
    k, j, i = np.unravel_index(np.argmax(maps), maps.shape)
    n = maps.shape[1]
    if not (0 < k < len(_TPL_SCALES) - 1 and 0 < i < n - 1 and 0 < j < n - 1):
        return np.nan, np.nan, np.nan, np.nan

    def vertex(a, b, c):                                             # the parabola's vertex, from -0.5 to 0.5
        d = a - 2 * b + c
        return float(np.clip(0.5 * (a - c) / d, -0.5, 0.5)) if d < 0 else 0.0

    m = maps[k]
    di, dj = vertex(m[j, i - 1], m[j, i], m[j, i + 1]), vertex(m[j - 1, i], m[j, i], m[j + 1, i])
    ds = vertex(maps[k - 1, j, i], maps[k, j, i], maps[k + 1, j, i]) * (_TPL_SCALES[k + 1] - _TPL_SCALES[k])
    return px + i + di - s_max, py + j + dj - s_max, r0 * (_TPL_SCALES[k] + ds), float(m[j, i])


def recover_missed(frames, tracks, *, radius_range_px, polarity="auto", edge="auto", memory=3, n_frames=None):
    """Beads a track misses on some frames, looked for where the track says they are.

    For each track, on each frame it misses inside its span, and outward from its first and last frames (frame by
    frame, while the predicted circle lies wholly inside the frame, until ``memory`` frames in a row find nothing),
    the bead is searched for at the track's prediction: its centre and radius, the medians over its 3 found frames
    before the missed one and its 3 after, interpolated linearly (outside the span: the medians over its 3 found
    frames nearest, recovered ones included; `_predict`). From that circle, `refine_circles` (the whole edge, with
    `detect_beads`' checks of a bead) and `_arc_circles` (the consensus circle of the rays' steepest descents, each
    ray offering its _ARC_ALT steepest: a glare band across the bead hides only the rays it covers, with a partly
    seen bead's support, at least ``_REC_ARC_RAYS`` (16) rays over _ARC_MIN_DEG (120) degrees, and an edge contrast
    of at least _K_SNR standard deviations of the frame's noise; tried where no whole edge passes, which needs
    _ARC_MIN_RAYS, 20, rays; of either polarity, the circle on more rays). Where neither passes, the bead's patch
    from the track's nearest frame the detection found it on is matched about that frame's circle moved by the
    track's motion (`_template_at`: a masked normalised correlation over offsets up to ``_REC_CENTRE`` of the radius
    and scales of 0.94-1.06, kept at _REC_TEMPLATE, 0.9, or more): the circle found is the patch's circle moved and
    scaled, where the edge is hidden (glare stripes across a disc, a bar across half of it) or the track's circles
    follow either edge of a rim, so that its prediction misses the edge paths' windows. An edge path's circle is
    kept where its centre lies within
    ``_REC_CENTRE`` (0.1) of the radius of the predicted centre, its radius within ``_REC_RADIUS`` (5 %) of the
    predicted radius (inside a gap: of the range between the two sides' radii, as a bead that swells
    or dries in the gap does so monotonically; a linear interpolation across the onset of its swelling misses it by
    more), and its centre is not within half the summed radii of another circle of that
    frame (found or recovered: one circle per bead, the rule of `detect_beads`' ring seeds; touching rings overlap
    in projection by up to a fifth). A bead that is not there has no edge at the predicted circle, and nothing is
    recovered.

    Parameters
    ----------
    frames : sequence of (M, N) array_like, or callable
        The frames, ``frames[i]`` (a `labkit.io` stack, a ``(T, M, N)`` array), or a function of the frame index.
    tracks : pandas.DataFrame
        Linked detections: ``frame``, ``particle``, ``x_px``, ``y_px``, ``radius_px`` (px); other columns are kept.
    radius_range_px : (float, float)
        The radius range of the detection, px (a recovered circle whole-edged also passes its radius check: 0.7 of
        its bottom to 1.3 of its top).
    polarity : {"auto", "bright", "dark"}, optional
        The beads' polarity; ``"auto"`` (default) tries both (rings: their rims may be brighter or darker than what
        surrounds them, as `detect_beads`' rings' path tries both).
    edge : {"auto", "plateau", "rim"}, optional
        `refine_circles`' edge.
    memory : int, optional
        Outward from a track's ends, the search stops after this many frames in a row without the bead (default 3,
        `track_beads`' memory: a link across a longer gap is not made either).
    n_frames : int, optional
        The number of frames; default ``len(frames)``.

    Returns
    -------
    pandas.DataFrame
        ``tracks`` with the recovered rows added (the track's ``particle``; ``n_edge``, ``edge_rms_px`` their
        circle's, ``partial`` True for the arcs' and the patches' circles, ``n_edge`` 0 and ``edge_rms_px`` NaN for
        the patches'), a boolean column ``recovered`` and a boolean column ``patch`` (True for the rows recovered by
        the bead's patch: their circle is the patch frame's, moved and scaled by the match, not fitted to an edge
        of this frame), sorted by
        ``particle`` and ``frame``. Where ``tracks`` has a ``recovered`` column already (a second round), its flags
        are kept.

    See Also
    --------
    track_beads : Links the detections.
    labkit.size_beads : Calls this after linking and dropping the short tracks, then links again.

    Examples
    --------
    A bright disk found on frames 0, 1 and 3 of four, missed on frame 2 (it is there):

    >>> import pandas as pd
    >>> from labkit.synth import render_beads
    >>> frames = [render_beads(np.array([[60.0, 50.0]]), np.array([15.0]), np.ones(1), (100, 120), seed=s)[0]
    ...           for s in range(4)]
    >>> tr = pd.DataFrame({"frame": [0, 1, 3], "particle": 0, "x_px": 60.0, "y_px": 50.0, "radius_px": 15.0})
    >>> out = recover_missed(frames, tr, radius_range_px=(10, 20), polarity="bright")
    >>> out.frame.tolist(), out.recovered.tolist()
    ([0, 1, 2, 3], [False, False, True, False])
    """
    import pandas as pd

    get = frames if callable(frames) else (lambda i: frames[i])
    n = len(frames) if n_frames is None else int(n_frames)
    rmin, rmax = (float(v) for v in radius_range_px)
    pols = ("bright", "dark") if polarity == "auto" else (polarity,)
    tr = tracks.copy()
    for c in ("recovered", "patch"):
        if c not in tr:                                              # (a second round keeps the first's flags)
            tr[c] = False
        tr[c] = tr[c].astype(bool)
    if tr.empty:
        return tr
    found = {int(p): g.sort_values("frame") for p, g in tr.groupby("particle")}
    circles = {int(i): g[["x_px", "y_px", "radius_px"]].to_numpy(float) for i, g in tr.groupby("frame")}
    new = []
    cache = {}
    # each track's rows the detection found (not recovered): the patches `_template_at` matches; and its rows the
    # predictions use (the found ones, and outward from its ends those recovered on the way)
    seen = {pid: g[~g["recovered"]][["frame", "x_px", "y_px", "radius_px"]].to_numpy(float) for pid, g in found.items()}
    got = {pid: g[["frame", "x_px", "y_px", "radius_px"]].to_numpy(float) for pid, g in found.items()}
    src_cache = {}

    def frame(i):
        if i not in cache:
            cache.clear()                                            # (one frame kept: a stack may be large)
            img = np.asarray(get(i), dtype=np.float32)
            cache[i] = (img, noise_sigma(img))
        return cache[i]

    def search(i, preds):
        """Search frame ``i`` at ``preds`` (rows ``(particle, x, y, r, r_lo, r_hi)``); the rows of the beads found."""
        img, noise = frame(i)
        p = np.asarray(preds, float).reshape(-1, 6)
        res = _search_at(img, p[:, 1:], rmin, rmax, pols, edge, noise)
        for k in np.flatnonzero(~np.isfinite(res[:, 0])):
            # neither the whole edge nor an arc: the bead's patch from its track's nearest frame the detection found
            # on (the earlier of two as near), matched about its circle there moved to this frame (`_template_at`)
            a = seen[int(p[k, 0])]
            if not len(a):
                continue
            j = int(np.argmin(np.abs(a[:, 0] - i) + 1e-3 * (a[:, 0] > i)))
            q = a[j]
            # about the patch's circle moved by the track's motion from its frame to this one: the track's
            # prediction here less its prediction there (`_predict`, from its other rows), over the rows the
            # detection found, and over those the predictions use (outward from an end, the rows recovered on the
            # way follow a drift the found ones end before: the disc at (836, 382) of the disc video, found up to
            # frame 18, lay 8 px off by frame 41), and unmoved (where the track's circles jump, the motion they give
            # is off: the disc at (188, 530), 22 px between its circles of frames 57 and 58), the best match of the
            # three. A track's circles may follow either edge of a rim, whose centres differ by up to a fifth of the
            # radius (the disc video: 8-21 px between a track's prediction and its nearest circle at 43-63 px): the
            # patch is looked for where its own circle went, not at the median of the others
            if int(q[0]) not in src_cache:
                if len(src_cache) >= 8:                              # (a few frames kept: a stack may be large)
                    src_cache.pop(next(iter(src_cache)))
                src_cache[int(q[0])] = np.asarray(get(int(q[0])), dtype=np.float32)
            x, y, r, score = np.nan, np.nan, np.nan, -np.inf
            tried = []
            for b in (a, got[int(p[k, 0])], None):
                at = q[1:].copy()
                if b is not None:
                    b = b[np.argsort(b[:, 0], kind="stable")]
                    rest = b[b[:, 0] != q[0]]
                if b is not None and len(rest):
                    at[:2] += [_predict(b[:, 0], b[:, c], i)[0] - _predict(rest[:, 0], rest[:, c], q[0])[0]
                               for c in (1, 2)]
                if any(np.hypot(*(at[:2] - t)) < 1.0 for t in tried):
                    continue                                         # (the same window, within a pixel)
                tried.append(at[:2])
                m = _template_at(img, src_cache[int(q[0])], q[1:], at)
                if np.nan_to_num(m[3], nan=-np.inf) > score:
                    x, y, r, score = m
            if score >= _REC_TEMPLATE:
                res[k] = x, y, r, 0, np.nan, 1
        hit = []
        before = circles.get(i, np.zeros((0, 3)))
        for k in np.argsort(-np.nan_to_num(res[:, 3], nan=-1), kind="stable"):   # most edge rays first
            if not np.isfinite(res[k, 0]):
                continue
            x, y, r = res[k, :3]
            have = circles.get(i, np.zeros((0, 3)))
            # one circle per bead: no centre within half the summed radii of another circle of the frame (the ring
            # seeds' rule; touching rings overlap in projection by more than a fifth: on frame 33 of the disc video
            # a disc's recovered circle lay at 0.80 of the summed radii of its neighbour's, pulled large by glare)
            if np.any(np.hypot(have[:, 0] - x, have[:, 1] - y) < 0.5 * (have[:, 2] + r)):
                continue
            circles[i] = np.vstack([have, [[x, y, r]]])
            row = {"frame": i, "particle": int(p[k, 0]), "x_px": x, "y_px": y, "radius_px": r,
                   "n_edge": int(res[k, 3]), "edge_rms_px": res[k, 4], "partial": bool(res[k, 5]), "recovered": True,
                   "patch": bool(res[k, 3] == 0)}                  # (the patches' rows have no edge rays)
            hit.append(row)
        whole = [q for q in hit if not q["partial"]]
        if whole:
            # sized as `detect_beads` sizes the beads it finds whole: the forward model where the profile has a rim
            # and the bead is clear of its neighbours (its neighbours: the frame's circles found before)
            xr, yr, rr = (np.array([q[c] for q in whole]) for c in ("x_px", "y_px", "radius_px"))
            use, rq = _forward_model_sizes(img, xr, yr, rr, np.zeros(len(whole), bool), "auto", others=before)
            for q, v in zip([q for q, u in zip(whole, use, strict=True) if u], rq, strict=True):
                q["radius_px"] = float(v)
        new.extend(hit)
        return hit

    # inside the spans: every missed frame at once, frame by frame
    todo = {}
    for pid, g in found.items():
        f = g.frame.to_numpy()
        x, y, r = (g[c].to_numpy(float) for c in ("x_px", "y_px", "radius_px"))
        for m in np.setdiff1d(np.arange(f[0], f[-1] + 1), f):
            todo.setdefault(int(m), []).append((pid, _predict(f, x, m)[0], _predict(f, y, m)[0], *_predict(f, r, m)))
    for i in sorted(todo):
        search(i, todo[i])
    # outward from the ends, one frame a step, from the nearest frame found (recovered ones included)
    h, w = frame(0)[0].shape if n else (0, 0)
    # (particle, direction): (the last frame it was found on that way, the frames missed in a row since)
    state = {(pid, d): (int(g.frame.iloc[0 if d < 0 else -1]), 0) for pid, g in found.items() for d in (-1, 1)}
    while state:
        todo = {}
        for (pid, d), (last, miss) in state.items():
            m = last + d * (miss + 1)
            if not 0 <= m < n:
                continue
            a = got[pid]
            a = a[np.argsort(a[:, 0])]
            x, y, r = (_predict(a[:, 0], a[:, c], m)[0] for c in (1, 2, 3))
            if x - r < 0 or y - r < 0 or x + r > w - 1 or y + r > h - 1:
                continue                                             # (not wholly inside the frame)
            todo.setdefault(m, []).append((pid, d, x, y, r))
        nxt = {}
        for m in sorted(todo):
            hit = {row["particle"] for row in search(m, [(pid, x, y, r, r, r) for pid, _, x, y, r in todo[m]])}
            for pid, d, *_ in todo[m]:
                last, miss = state[(pid, d)]
                if pid in hit:
                    row = next(q for q in reversed(new) if q["particle"] == pid and q["frame"] == m)
                    got[pid] = np.vstack([got[pid], [[m, row["x_px"], row["y_px"], row["radius_px"]]]])
                    nxt[(pid, d)] = (m, 0)
                elif miss + 1 < memory:
                    nxt[(pid, d)] = (last, miss + 1)
        state = nxt
    if new:
        tr = pd.concat([tr, pd.DataFrame(new)], ignore_index=True)
        for c, v in (("n_edge", 0), ("partial", False)):
            if c in tr and tr[c].dtype == object:
                tr[c] = tr[c].fillna(v).astype(type(v))
    return tr.sort_values(["particle", "frame"], ignore_index=True)


def radius_range_warnings(det, radius_range_px, *, pixel_size_um=None):
    """Warnings (strings) when the detections suggest the expected radius range is wrong.

    Hough only proposes circles inside the range; the refined radii are free. If the median
    refined radius lies outside the range, or a third of the radii sit beyond 10 % of either
    end, the beads are probably bigger or smaller than the range (or the pixel size is
    wrong). If a third of the circles overlap a neighbour by more than a fifth of their
    summed radii (touching beads overlap by a few per cent at most), the range is probably
    too small: Hough is drawing circles inside bigger beads.

    Parameters
    ----------
    det : pandas.DataFrame
        Detections, as from `detect_beads`: columns ``x_px``, ``y_px``, ``radius_px`` (px),
        and optionally ``frame`` (the overlap test then compares circles of the same frame
        only; without it, all rows are one frame).
    radius_range_px : (float, float)
        The expected radius range ``(lo, hi)``, px. Not validated.
    pixel_size_um : float, optional
        Where given, the warnings give radii in um too (the user's unit with ``--radius-range``).

    Returns
    -------
    list of str
        Empty when nothing is suspicious, or when no radius is finite. At most one of

        - the median radius (NaN ignored) lies outside ``[lo, hi]``;
        - else, more than a third of the radii lie below ``0.9 lo``, or more than a third
          above ``1.1 hi``;

        and, independently,

        - more than a third of all circles have a neighbour whose centre is closer than
          0.8 times their summed radii.

        Each names the range and ends with the hint to check ``--radius-range`` and
        ``--pixel-size``.

    See Also
    --------
    labkit.measure.beadscale.check_radius_range : Checks a range against the scale measured on a frame.
    detect_beads : Gives ``det``.

    References
    ----------
    docs/beads.md, Pipeline 2 (a given range is checked).

    Examples
    --------
    Three beads of radius 15-16 px, 40 px apart (clear of each other):

    >>> import pandas as pd
    >>> det = pd.DataFrame({"x_px": [20.0, 60.0, 100.0], "y_px": [20.0, 20.0, 20.0],
    ...                     "radius_px": [15.0, 16.0, 15.5]})
    >>> radius_range_warnings(det, (12, 20))
    []
    >>> radius_range_warnings(det, (5, 10))[0].split(":")[0]
    'the median bead radius, 15.5 px, lies outside the expected range 5.0-10.0 px'

    The same circles 20 px apart: each overlaps its neighbours (20 < 0.8 x 31 px).

    >>> crowded = det.assign(x_px=[20.0, 40.0, 60.0])
    >>> radius_range_warnings(crowded, (12, 20))[0].split(":")[0]
    '3 of 3 circles overlap a neighbour by more than a fifth of their radii'
    """
    r = det["radius_px"].to_numpy(dtype=float)
    lo, hi = radius_range_px
    if not np.isfinite(r).any():
        return []
    med = float(np.nanmedian(r))
    out = []
    hint = "check --radius-range and --pixel-size."
    rng = _px_um(lo, hi, pixel_size_um)
    if not lo <= med <= hi:
        out.append(f"the median bead radius, {_px_um(med, None, pixel_size_um)}, lies outside the expected range "
                   f"{rng}: " + hint)
    elif np.mean(r < 0.9 * lo) > 1 / 3 or np.mean(r > 1.1 * hi) > 1 / 3:
        out.append(f"a third of the bead radii lie beyond 10 % of the expected range {rng}: " + hint)
    frames = det.groupby("frame") if "frame" in det else [(0, det)]
    n_all = n_over = 0
    for _, g in frames:
        x, y, rr = (g[c].to_numpy(dtype=float) for c in ("x_px", "y_px", "radius_px"))
        n_over += int(_near_another(x, y, rr, 0.8).sum())
        n_all += len(x)
    if n_all and n_over > n_all / 3:
        out.append(f"{n_over} of {n_all} circles overlap a neighbour by more than a fifth of their radii: the beads "
                   f"are probably larger than the expected range {rng}; " + hint)
    return out


def _px_um(lo, hi=None, pixel_size_um=None):
    """``"8.0-20.0 px = 4.0-10.0 um"``: a radius or a range in px, and in um where the pixel size is known.

    >>> _px_um(8, 20, 0.5), _px_um(15.5)
    ('8.0-20.0 px = 4.0-10.0 um', '15.5 px')
    """
    px = span_text(lo, hi) + " px"
    if not pixel_size_um:
        return px
    return f"{px} = {span_text(lo * pixel_size_um, None if hi is None else hi * pixel_size_um)} um"
