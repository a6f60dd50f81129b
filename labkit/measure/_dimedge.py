"""Dim beads at the edge of a vignetted field (private): a pass after `labkit.measure.beads.detect_beads`' own.

A packing lit through a field stop fades out at the stop's edge: the beads there show only a lit cap, its sharp
edge facing the field's middle and its other side fading into the dark over most of a radius. No edge fit sizes
them (every fit finds the lit cap's inner edge, about 0.6 of the radius: docs/beads.md), and the seeds' mask ends
at the lit field. This pass finds them as scale-space blobs of the log frame and places each by its sharp side:

1. **Only in a vignetted field of bright beads**: at least ``_MIN_KEPT`` beads kept, and their interior levels
   falling toward the packing's edge, ``exp(b) < _VIGNETTED`` in a fit ``log(level) = a + b q^2`` (``q`` a kept
   bead's distance from the kept beads' centroid over the largest). Measured: 0.66 and 0.58 on the two dense bead
   photos, 0.55-0.66 on four more photos of that rig; 0.91-1.28 on the fluorescent beads, the microgels and the
   disc video, where a pass without this gate added 11 circles on no bead.
2. **Candidates**: `skimage.feature.blob_log` on the log frame ``log(max(f - p1, 0) + 0.02 (p99 - p1))`` of the
   frame quartered by area averaging (the log turns the vignetting's factor into an offset; averaging first keeps
   the offset from lifting the noise of the dark surround), the kept circles filled with its 10th percentile,
   sigma ``0.4-1.2 r / sqrt 2`` (``r`` the median radius of the wholly seen kept beads). A blob is a candidate
   where kept circles cover under a fifth of its disk, its radius is at least ``_MIN_RADIUS`` (0.6) ``r``, the
   median of the quartered frame inside half its radius exceeds the 20th percentile of its ring (1-1.5 radii,
   kept circles masked) by ``_CONTRAST`` noise standard deviations (the gaps' blobs between kept beads and the
   dark surround's grain fall under it), and its centre lies outside the convex hull of the kept centres (the
   field's edge, not a gap inside the packing).
3. **The circle**: the blob's radius, its centre moved outward along the line from the kept beads' centroid so
   that its inner edge lies on the deepest point of the frame (smoothed 2 px) between the blob's centre and 1.5
   radii inward (stopping 3 px into a kept circle): the sharp side of the lit cap, the gap to the lit neighbour,
   taken as the bead's edge. Dropped without such a valley, or with its centre within half its radius of the
   frame's border; of two added circles closer than 0.8 of their summed radii, the first kept.

Measured against the hand lists (2026-12-24; `benchmarks/dim_edge_blobs.py` holds the variants tried): on
``dense_beads_mono.jpg`` 9 of the 13 dim beads both raters count are found this way, and 2 clear ones at the
bottom border.
"""

from __future__ import annotations

import numpy as np

_MIN_KEPT = 20        # the vignetting's fit needs a packing's worth of kept beads
_VIGNETTED = 0.8      # exp(b) under this: a vignetted field (measured 0.55-0.66 vignetted, 0.91-1.28 not; step 1)
_MIN_RADIUS = 0.6    # a candidate's radius is at least this of the kept beads' median: at 0.5, on the synthetic field
#                      stops of tests/measure/test_beads_partial.py (light 0.5 erfc((rho - 140) / 25)), 6 of 17 circles
#                      a frame were 0.53-0.57 r across beads mostly in the dark (light 0.09), half a radius off; on
#                      dense_beads_mono.jpg the one false circle of 40 px (0.56 of 72)
_GATE_BEADS = 200    # the vignetting's fit uses at most this many kept beads, evenly through the list (on the dense
#                      fluorescent image's 741 the gate took 60 ms; its exp(b) 1.13 with all, 1.14 with 200)
_QUARTER = 4          # the log frame is the frame averaged over 4 x 4 px
_CONTRAST = 13.0      # a candidate's inside over its ring, in noise standard deviations of the frame (13 x 0.741
#                      grey levels on both dense bead photos: the 10 grey levels the variants were measured with)


def _vignetting(img, x, y, r):
    """``exp(b)`` of the fit ``log(level) = a + b q^2`` to the kept beads' interior levels (step 1)."""
    h, w = img.shape
    if len(x) > _GATE_BEADS:                                         # (a fit of 3 numbers: a sample is enough)
        k = np.linspace(0, len(x) - 1, _GATE_BEADS).astype(int)
        x, y, r = x[k], y[k], r[k]
    lv = np.empty(len(x))
    for k, (xk, yk, rk) in enumerate(zip(x, y, r, strict=True)):
        # the median inside half its radius (its window only)
        q = max(1, round(0.5 * rk))
        cx, cy = round(xk), round(yk)
        x0, x1, y0, y1 = max(cx - q, 0), min(cx + q + 1, w), max(cy - q, 0), min(cy + q + 1, h)
        yy, xx = np.ogrid[y0:y1, x0:x1]
        win = img[y0:y1, x0:x1][(xx - cx) ** 2 + (yy - cy) ** 2 <= q * q]
        lv[k] = np.median(win) if win.size else np.nan
    ok = np.isfinite(lv)
    x, y, lv = x[ok], y[ok], lv[ok]
    lv = np.maximum(lv - np.percentile(img, 1), 1e-3)
    q = np.hypot(x - x.mean(), y - y.mean())
    q = q / max(q.max(), 1e-9)
    a = np.c_[np.ones_like(q), q**2]
    return float(np.exp(np.linalg.lstsq(a, np.log(lv), rcond=None)[0][1]))


def _log_frame(img, x, y, r, partial):
    """The quartered frame ``s``, its log with the kept circles filled and scaled to 0-1 (step 2), the kept
    circles' mask at full size and quartered, and the median radius of the wholly seen kept beads; None where the
    kept circles cover the whole quartered frame."""
    import cv2

    whole = ~np.asarray(partial, bool)
    med = float(np.median(r[whole] if whole.any() else r))
    m = np.zeros(img.shape, np.uint8)
    for xk, yk, rk in zip(x, y, r, strict=True):
        cv2.circle(m, (round(xk), round(yk)), round(rk), 255, -1)
    p1, p99 = np.percentile(img, [1, 99])
    f = _QUARTER
    s = cv2.resize(img, None, fx=1 / f, fy=1 / f, interpolation=cv2.INTER_AREA)
    ms = cv2.resize(m, None, fx=1 / f, fy=1 / f, interpolation=cv2.INTER_AREA) > 0
    if ms.all():
        return None
    lg = np.log(np.maximum(s - p1, 0) + 0.02 * (p99 - p1)).astype(np.float32)
    lg[ms] = np.percentile(lg[~ms], 10)
    lg = (lg - lg.min()) / max(float(lg.max() - lg.min()), 1e-9)
    return s, lg, m, ms, med


def _ring_level(s, ms, cy, cx, rad, med, min_radius, min_contrast):
    """The 20th percentile of a blob's ring (1-1.5 radii, kept circles masked) where the blob at ``(cx, cy)``,
    radius ``rad`` (quartered px) is a candidate (step 2: covered under a fifth by kept circles, radius at least
    ``min_radius`` of ``med``, inside half its radius over the ring by more than ``min_contrast`` grey levels);
    else None."""
    yy, xx = np.ogrid[:s.shape[0], :s.shape[1]]
    q = (yy - cy) ** 2 + (xx - cx) ** 2
    dsk, inner = q <= rad**2, (q <= (0.5 * rad) ** 2) & ~ms
    ring = (q <= (1.5 * rad) ** 2) & ~dsk & ~ms
    if not inner.any() or not ring.any() or ms[dsk].mean() >= 0.2 or rad * _QUARTER < min_radius * med:
        return None
    bg = float(np.percentile(s[ring], 20))
    return bg if np.median(s[inner]) - bg > min_contrast else None


def _valley_circle(g, m, c0, bx, by, br):
    """The blob's circle ``(x, y, r)`` moved outward from ``c0`` (the kept beads' centroid) until its inner edge
    lies on the deepest point of ``g`` (the frame smoothed 2 px) between its centre and 1.5 radii inward, stopping
    3 px into the kept circles' mask ``m`` (step 3); None without such a valley."""
    import cv2

    e = np.array([bx, by], float) - c0
    e /= max(np.hypot(*e), 1e-9)
    step = np.arange(0, 1.5 * br, 1.0)
    px = (bx - step * e[0]).astype(np.float32)[None]
    py = (by - step * e[1]).astype(np.float32)[None]
    prof = cv2.remap(g, px, py, cv2.INTER_LINEAR, borderValue=np.nan)[0]
    into = cv2.remap(m, px, py, cv2.INTER_NEAREST, borderValue=255)[0] > 0
    if into.any():
        prof = prof[:np.argmax(into) + 3]
    if len(prof) < 3 or not np.isfinite(prof).any():
        return None
    j = int(np.nanargmin(prof))
    if j == 0:                                                       # no valley inward
        return None
    return bx + (br - step[j]) * e[0], by + (br - step[j]) * e[1], br


def dim_edge_beads(img, x, y, r, partial, noise):
    """The circles of the dim beads at a vignetted field's edge, ``(K, 4)`` rows ``(x, y, r, blob_r)``, px.

    ``x, y, r, partial``: the bright beads `detect_beads` kept; ``noise``: the frame's noise standard deviation
    (`labkit.measure.beads.noise_sigma`). Empty where the field is not vignetted (the module docstring).
    """
    from scipy.spatial import Delaunay
    from skimage.feature import blob_log

    from labkit.measure.beads import _smoothed

    none = np.empty((0, 4))
    img = np.asarray(img, np.float32)
    x, y, r = (np.asarray(v, float) for v in (x, y, r))
    if len(x) < _MIN_KEPT or _vignetting(img, x, y, r) >= _VIGNETTED:
        return none
    prep = _log_frame(img, x, y, r, partial)
    if prep is None:
        return none
    s, lg, m, ms, med = prep
    f, (h, w) = _QUARTER, img.shape
    blobs = blob_log(lg, min_sigma=0.4 * med / np.sqrt(2) / f, max_sigma=1.2 * med / np.sqrt(2) / f, num_sigma=12,
                     threshold=0.05, overlap=0.3)
    hull = Delaunay(np.c_[x, y]) if len(x) >= 3 else None
    g = _smoothed(img, 2.0)
    c0 = np.array([x.mean(), y.mean()])
    out = []
    for cy, cx, sg in blobs:
        rad = sg * np.sqrt(2)
        if _ring_level(s, ms, cy, cx, rad, med, _MIN_RADIUS, _CONTRAST * noise) is None:
            continue
        bx, by, br = cx * f + (f - 1) / 2, cy * f + (f - 1) / 2, rad * f
        if hull is not None and hull.find_simplex([bx, by]) >= 0:   # inside the packing: a gap, not the field's edge
            continue
        if min(bx, by, w - 1 - bx, h - 1 - by) < 0.5 * br:
            continue
        c = _valley_circle(g, m, c0, bx, by, br)
        if c is not None:
            out.append((*c, br))
    kept = []
    for c in out:                                                    # one circle a bead among the added ones
        if all(np.hypot(c[0] - k[0], c[1] - k[1]) >= 0.8 * (c[2] + k[2]) for k in kept):
            kept.append(c)
    return np.array(kept, float).reshape(-1, 4)
