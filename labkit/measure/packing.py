"""Segmentation of a disk packing in one frame: sub-pixel centre, outer radius, area.

Pipeline (per frame, ``(row, col)`` images; ``x`` = column, ``y`` = row, pixel
centres at integers):

1. Smooth (Gaussian, ``smooth_px``) and flatten uneven illumination: a
   second-order polynomial surface fitted to the background pixels is
   subtracted.
2. Polarity: bright-on-dark (fluorescence) or dark-on-bright (photographs),
   detected from the centre against the border unless given.
3. Threshold midway between the background and packing levels (the
   half-maximum of the edge); keep the largest component, close gaps narrower
   than ``close_px`` (between beads), fill interior holes.
4. Outer edge along ``n_rays`` rays from the centre: the outermost crossing of
   the threshold, interpolated to sub-pixel.
5. Robust circle fit to the edge points: points that dip inward (crack mouths)
   or stick out by more than 3 robust standard deviations are excluded and the
   fit repeated, so crack gaps do not bias the radius.
6. The tip outline (``hull_radius_px``): the circle fitted to the convex hull of
   the kept edge points, sampled along the rays (:func:`hull_circle`). The hull
   runs over the edge beads' tips and bridges the valleys between them, which
   blur fills in and which deepen as the beads shrink, so it moves with the
   beads' outer edge where the half-level circle moves 0.6-0.8 times as much
   (docs/physics.md 23). It is the outline the Biot fit uses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from labkit.errors import InputFileError, ParameterError

__all__ = ["PackingMeasurement", "segment_packing", "fit_circle", "hull_circle"]


@dataclass
class PackingMeasurement:
    """Outline of the packing in one frame (pixel units)."""

    center_x: float
    center_y: float
    radius_px: float
    area_px: float
    level: float
    polarity: str
    mask: np.ndarray          # the packing, interior holes filled (outline, area, intensities)
    solid: np.ndarray         # the packing before hole filling (interior voids kept: cracks on the ring)
    flat: np.ndarray
    edge_angle: np.ndarray
    edge_radius: np.ndarray
    edge_used: np.ndarray
    edge_sigma_px: float = float("nan")   # Gaussian blur of the outer edge in ``flat`` (px), see segment_packing
    parts: tuple | None = None            # (labels, areas) of every component of ``flat > level`` (clusters apart)
    hull_radius_px: float = float("nan")  # circle through the convex hull of the kept edge points (bead tips)


def _lsq(A, b):
    """Least squares by the normal equations (a few columns, well conditioned: the columns are centred
    or of the same scale); ``np.linalg.lstsq``'s SVD costs 10 ms per call on a busy machine."""
    A = np.asarray(A, dtype=np.float64)
    try:
        return np.linalg.solve(A.T @ A, A.T @ np.asarray(b, dtype=np.float64))
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(A, b, rcond=None)[0]


def fit_circle(x, y):
    """Algebraic least-squares circle (Kasa) through the points ``(x, y)``.

    Parameters
    ----------
    x, y : (N,) ndarray
        The points (N >= 3), any length unit.

    Returns
    -------
    cx, cy, r : float
        Centre and radius, in the unit of the input.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    >>> [round(v, 6) for v in fit_circle(1 + 2 * np.cos(a), -3 + 2 * np.sin(a))]
    [1.0, -3.0, 2.0]
    """
    A = np.column_stack([x, y, np.ones_like(x)])
    b = x * x + y * y
    sol = _lsq(A, b)
    cx, cy = sol[0] / 2, sol[1] / 2
    return float(cx), float(cy), float(np.sqrt(sol[2] + cx * cx + cy * cy))


def hull_circle(x, y, center, *, n_rays=360):
    """Circle fitted to the convex hull of the points ``(x, y)``, sampled along ``n_rays`` rays from ``center``.

    The hull is the outline over the tips of a ring of beads (it bridges the valleys between them
    and crack mouths); sampling it along equally spaced rays weights every direction alike.

    Parameters
    ----------
    x, y : (N,) array_like
        Edge points (N >= 3, not all on a line), any length unit.
    center : (2,) array_like
        Origin of the rays, inside the hull.
    n_rays : int
        Number of rays.

    Returns
    -------
    cx, cy, radius : float
        The fitted circle (Kasa), in the unit of the input.

    Raises
    ------
    ParameterError
        With fewer than 3 points, or points all on a line.

    Examples
    --------
    The hull of a square's corners and of points inside it is the square; its circle lies
    between the inscribed (1) and circumscribed (1.41) ones:

    >>> cx, cy, r = hull_circle([1, -1, -1, 1, 0.2], [1, 1, -1, -1, 0.1], (0.0, 0.0))
    >>> round(cx, 6) == 0 and 1.0 < r < 1.41
    True
    """
    import cv2

    pts = np.column_stack([np.asarray(x, dtype=float), np.asarray(y, dtype=float)])
    if len(pts) < 3:
        raise ParameterError(f"hull_circle needs at least 3 edge points, got {len(pts)}.")
    c = np.asarray(center, dtype=float)
    q = pts - c
    v = q[cv2.convexHull(q.astype(np.float32), returnPoints=False)[:, 0]]   # hull vertices, in order
    if len(v) < 3:
        raise ParameterError(f"hull_circle needs edge points that are not all on a line, got {len(pts)} on one "
                             "line: no outline to fit.")
    if np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]) < 0:
        v = v[::-1]                                                          # counter-clockwise
    phi = np.arctan2(v[:, 1], v[:, 0])
    k0 = int(np.argmin(phi))
    v, phi = np.roll(v, -k0, axis=0), np.roll(phi, -k0)                      # increasing angles
    ang = np.linspace(-np.pi, np.pi, int(n_rays), endpoint=False)
    k = (np.searchsorted(phi, ang, side="right") - 1) % len(v)              # the hull edge each ray crosses
    a, b = v[k], v[(k + 1) % len(v)]
    e = b - a
    ux, uy = np.cos(ang), np.sin(ang)
    den = ux * e[:, 1] - uy * e[:, 0]                                        # ray t u against edge a + s e
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (a[:, 0] * e[:, 1] - a[:, 1] * e[:, 0]) / den
    ok = np.isfinite(t) & (t > 0)
    return fit_circle(c[0] + ux[ok] * t[ok], c[1] + uy[ok] * t[ok])


def _poly_background(img, mask, step=6):
    """Second-order polynomial surface fitted to the pixels outside ``mask`` (subsampled)."""
    from scipy.stats import median_abs_deviation

    rows, cols = img.shape
    yy, xx = np.mgrid[0:rows:step, 0:cols:step]
    sel = ~mask[::step, ::step]
    if sel.sum() < 12:
        return np.full(img.shape, float(np.median(img[~mask])) if (~mask).any() else 0.0, np.float32)
    xs, ys = xx[sel] / cols - 0.5, yy[sel] / rows - 0.5
    z = img[::step, ::step][sel]
    A = np.column_stack([np.ones_like(xs), xs, ys, xs * xs, xs * ys, ys * ys])
    coef = _lsq(A, z)
    # a few rounds of clipping against outliers (dust, neighbouring objects)
    for _ in range(2):
        res = z - A @ coef
        s = median_abs_deviation(res, scale="normal") + 1e-12
        keep = np.abs(res) < 3 * s
        coef = _lsq(A[keep], z[keep])
    X = (np.arange(cols) / cols - 0.5).astype(np.float32)
    Y = (np.arange(rows) / rows - 0.5).astype(np.float32)
    # separable evaluation: (c0 + c2 Y + c5 Y^2) + (c1 X + c3 X^2) + c4 Y X
    surf = np.add.outer(coef[0] + coef[2] * Y + coef[5] * Y * Y, coef[1] * X + coef[3] * X * X)
    surf += coef[4] * np.multiply.outer(Y, X)
    return surf.astype(np.float32)


def _outer_crossing(prof, rr, level):
    """Per ray (row of ``prof`` sampled at radii ``rr``): the outermost crossing of ``level``.

    Linear interpolation between the last sample above the level and the next one;
    ``ok`` is False where no sample is above it or the crossing is off the end.
    """
    n = prof.shape[0]
    above = prof > level[:, None]
    has = above.any(axis=1)
    last = np.where(has, above.shape[1] - 1 - np.argmax(above[:, ::-1], axis=1), 0)
    nxt = np.minimum(last + 1, len(rr) - 1)
    v0 = prof[np.arange(n), last]
    v1 = prof[np.arange(n), nxt]
    frac = np.clip((v0 - level) / np.where(v0 - v1 != 0, v0 - v1, 1), 0, 1)
    return rr[last] + frac * (rr[nxt] - rr[last]), has & (last < len(rr) - 1)


def _fill_holes(mask):
    """Fill the holes of a binary mask: flood the background from the border (OpenCV)."""
    import cv2

    pad = np.zeros((mask.shape[0] + 2, mask.shape[1] + 2), np.uint8)
    pad[1:-1, 1:-1] = mask
    ff = pad.copy()
    cv2.floodFill(ff, np.zeros((ff.shape[0] + 2, ff.shape[1] + 2), np.uint8), (0, 0), 1)
    return (pad | (ff == 0))[1:-1, 1:-1].astype(bool)


def _largest_component(binary, *, parts=False):
    """The largest 8-connected component; with ``parts`` also ``(labels, areas)`` of all of them."""
    import cv2

    n, lab, stats, _ = cv2.connectedComponentsWithStats(binary.astype(np.uint8), connectivity=8)
    if n <= 1:
        z = np.zeros_like(binary, bool)
        return (z, (lab, stats[:, cv2.CC_STAT_AREA])) if parts else z
    k = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    return (lab == k, (lab, stats[:, cv2.CC_STAT_AREA])) if parts else lab == k


def segment_packing(frame, *, polarity: str = "auto", smooth_px: float = 1.0, close_px: int = 2,
                    n_rays: int = 360, clip_sigma: float = 3.0) -> PackingMeasurement:
    """Find the packing's outline in one frame.

    Parameters
    ----------
    frame : (M, N) ndarray
        One frame (any dtype); grey.
    polarity : {"auto", "bright", "dark"}
        ``bright``: packing brighter than the background (fluorescence);
        ``dark``: darker (brightfield, photographs on a bright background).
    smooth_px : float
        Gaussian smoothing before thresholding, px.
    close_px : int
        Gaps narrower than about ``2 close_px + 1`` px (between beads) are closed
        in the mask; wider gaps (cracks) are kept.
    n_rays : int
        Number of rays for the sub-pixel edge.
    clip_sigma : float
        Robust outlier threshold of the circle fit.

    Returns
    -------
    PackingMeasurement
        Centre and radius of the half-level circle (px), the tip outline ``hull_radius_px``
        (NaN where no tip outline is found), the masks and the per-ray edge.

    Raises
    ------
    ParameterError
        A frame that is not 2-D, or an unknown ``polarity``.
    InputFileError
        A frame smaller than 3 x 3 px, holding NaN or infinite values, uniform, or
        with nothing above the background.

    Examples
    --------
    >>> from labkit.synth import render_disk
    >>> img, _ = render_disk((200, 200), center=(99.5, 100.2), radius_px=80.0)
    >>> m = segment_packing(img)
    >>> abs(m.radius_px - 80.0) < 0.5, abs(m.hull_radius_px - 80.0) < 0.5
    (True, True)
    """
    import cv2
    from scipy.stats import median_abs_deviation

    img = np.asarray(frame, dtype=np.float32)
    if img.ndim != 2:
        raise ParameterError(f"frame must be 2-D (rows, cols), got shape {img.shape}.")
    if min(img.shape) < 3:
        raise InputFileError(f"frame must be at least 3 x 3 px to hold a packing, got shape {img.shape}; check the "
                             "image (or --crop).")
    if not np.all(np.isfinite(img)):
        raise InputFileError("frame holds NaN or infinite values; clean or drop that frame.")
    if polarity not in ("auto", "bright", "dark"):
        raise ParameterError(f"polarity must be 'auto', 'bright' or 'dark', got {polarity!r}.")
    g = cv2.GaussianBlur(img, (0, 0), smooth_px) if smooth_px > 0 else img.copy()
    rows, cols = g.shape
    if polarity == "auto":
        c = g[rows // 3: 2 * rows // 3, cols // 3: 2 * cols // 3]
        border = np.concatenate([g[:4].ravel(), g[-4:].ravel(), g[:, :4].ravel(), g[:, -4:].ravel()])
        polarity = "bright" if np.median(c) >= np.median(border) else "dark"
    if polarity == "dark":
        g = -g
    if float(g.max() - g.min()) <= 0:
        raise InputFileError("frame is uniform: there is no packing to find (empty frame?).")
    # first pass: Otsu on the smoothed image, then flatten with the background outside it
    lo, hi = float(g.min()), float(g.max())
    u8 = ((g - lo) / (hi - lo) * 255).astype(np.uint8)
    t, _ = cv2.threshold(u8, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    obj = u8 > t
    grown = cv2.dilate(obj.astype(np.uint8), np.ones((9, 9), np.uint8)) > 0
    flat = g - _poly_background(g, grown)
    sub4 = (slice(None, None, 4), slice(None, None, 4))               # medians on a 1/16 subsample
    out4, obj4 = ~grown[sub4], obj[sub4]
    bg_level = float(np.median(flat[sub4][out4])) if out4.any() else 0.0
    fg_level = float(np.median(flat[sub4][obj4])) if obj4.any() else float(flat.max())
    level = 0.5 * (bg_level + fg_level)
    mask, parts = _largest_component(flat > level, parts=True)
    if not mask.any():
        raise InputFileError("no packing found in the frame (nothing above the background).")
    if close_px > 0:
        k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * close_px + 1, 2 * close_px + 1))
        mask = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE, k) > 0
    solid = mask
    mask = _fill_holes(mask)
    mom = cv2.moments(mask.astype(np.uint8), binaryImage=True)
    area = float(mom["m00"])
    cx0, cy0 = mom["m10"] / area, mom["m01"] / area
    r0 = float(np.sqrt(area / np.pi))
    # sub-pixel outer edge along rays: outermost crossing of the level
    ang = np.linspace(0, 2 * np.pi, n_rays, endpoint=False)
    rr = np.arange(0.7 * r0, 1.3 * r0 + 4, 0.5)
    X = cx0 + np.cos(ang)[:, None] * rr[None, :]
    Y = cy0 + np.sin(ang)[:, None] * rr[None, :]
    prof = cv2.remap(flat, X.astype(np.float32), Y.astype(np.float32), cv2.INTER_LINEAR,
                     borderMode=cv2.BORDER_REPLICATE)                   # bilinear samples along the rays
    redge, ok = _outer_crossing(prof, rr, np.full(n_rays, level))
    ex = cx0 + np.cos(ang) * redge
    ey = cy0 + np.sin(ang) * redge
    used = ok.copy()
    cx, cy, R = fit_circle(ex[used], ey[used])
    # second pass: the level of each ray is half-way between its own packing plateau
    # just inside the edge and its background just outside (the half-maximum of the
    # local step, so an intensity gradient inside the packing does not shift the edge)
    # plateaus 3-6 px beyond the edge's blur on either side (close to the edge, so that
    # an intensity step inside the packing does not enter the inner plateau)
    w = 3.0 * smooth_px + 3.0
    rin = (rr > R - w - 3.0) & (rr < R - w)
    rout = (rr > R + w) & (rr < R + w + 6.0)
    bg_ray = np.median(prof[:, rout], axis=1) if rout.any() else None   # each ray's background
    if rin.any() and rout.any():
        lev = 0.5 * (np.median(prof[:, rin], axis=1) + bg_ray)
        redge, ok = _outer_crossing(prof, rr, lev)
        ok &= lev > bg_level
        ex = cx0 + np.cos(ang) * redge
        ey = cy0 + np.sin(ang) * redge
        used = ok.copy()
        cx, cy, R = fit_circle(ex[used], ey[used])
    for _ in range(4):
        res = np.hypot(ex - cx, ey - cy) - R
        s = median_abs_deviation(res[used], scale="normal") + 1e-6
        new = ok & (np.abs(res) < clip_sigma * max(s, 0.1))
        if new.sum() < 8:
            break
        if np.array_equal(new, used):
            break
        used = new
        cx, cy, R = fit_circle(ex[used], ey[used])
    # the tips: per ray, the level half-way between the brightest part of the edge bead it crosses
    # (the 90th percentile of the profile within the inner band up to the edge) and the background,
    # so that neither the valleys between edge beads nor their brightening as they dry (1 / V) move it
    tip_band = (rr > R - w - 3.0) & (rr < R)
    if tip_band.any() and bg_ray is not None:
        band = np.sort(prof[:, tip_band], axis=1)
        peak = band[:, int(0.9 * (band.shape[1] - 1))]                   # the 90th percentile (lower sample)
        lev_t = 0.5 * (peak + bg_ray)
        rt, okt = _outer_crossing(prof, rr, lev_t)
        # a ray on a tip sees a bead brighter than the global half level, and its tip edge lies within the
        # edge's blur of the half-level edge (a ray into a gap between edge beads does neither)
        okt &= used & (peak > level) & (np.abs(rt - redge) < w)
        tx, ty = cx0 + np.cos(ang) * rt, cy0 + np.sin(ang) * rt
    else:
        okt, tx, ty = used, ex, ey
    try:
        hull_r = hull_circle(tx[okt], ty[okt], (cx, cy), n_rays=n_rays)[2]
    except ParameterError:   # fewer than 3 points, or all on a line: no tip outline
        hull_r = float("nan")
    return PackingMeasurement(cx, cy, R, area, level, polarity, mask, solid, flat, ang,
                              np.hypot(ex - cx, ey - cy), used, _edge_sigma(prof, rr, redge, used), parts, hull_r)


def _edge_sigma(prof, rr, redge, used):
    """The blur of the outer edge: a Gaussian-blurred step of height ``h`` has slope ``h / (sigma sqrt(2 pi))``
    at its half-maximum. Per ray, ``h`` is the drop from 4 px inside the edge to 4 px outside and the slope
    the steepest within 2 px of the edge; the 25th percentile over the rays (rays that graze a bead's side
    see a wider edge)."""
    if used.sum() < 8:
        return float("nan")
    p = prof[used]
    e = redge[used][:, None]
    step = rr[1] - rr[0]
    slope = -np.gradient(p, step, axis=1)
    near = np.abs(rr[None, :] - e) <= 2.0
    smax = np.where(near, slope, -np.inf).max(axis=1)
    inner = np.array([np.interp(x - 4.0, rr, q) for x, q in zip(e[:, 0], p, strict=True)])
    outer = np.array([np.interp(x + 4.0, rr, q) for x, q in zip(e[:, 0], p, strict=True)])
    ok = (smax > 0) & (inner > outer)
    if ok.sum() < 8:
        return float("nan")
    sig = (inner[ok] - outer[ok]) / (smax[ok] * np.sqrt(2 * np.pi))
    return float(np.percentile(sig, 25))
