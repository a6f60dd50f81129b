"""A second pass for the dim beads at the vignetting's edge of the dense bead photos (docs/beads.md, dense packings).

    python benchmarks/dim_edge_beads.py [--seed-radius-range]

Tried on 2026-12-23 and not taken into `detect_beads`; this script gives the numbers quoted in docs/beads.md. After
`detect_beads` (the range and polarity of `estimate_bead_scale`, as the tests' ``_auto``), on the frame's log
(``log(f - p1 + 0.05 (p99 - p1))`` of the frame halved by area averaging, which turns the vignetting's factor into an
offset):

1. seeds: the maxima of the negative Laplacian of Gaussian (sigma ``0.6 r / sqrt 2``, ``r`` the kept beads' median
   radius; on the log quartered again) that lie more than ``0.3 r`` outside every kept circle;
2. edge points: scikit-image's Canny (sigma 1.5 px of the halved frame) within ``1.2 r`` of the seed, outside every
   kept circle by more than 4 px;
3. a RANSAC circle (2048 random triples, vectorised; inliers within 3 px; refitted twice to its inliers), its radius
   within 0.5-1.1 ``r`` (or, with ``--seed-radius-range``, 0.8 of the kept radii's 5th to 1.25 of their 95th
   percentile, the range of `_arc_circles`), its centre within ``0.5 r`` of the seed and in the frame;
4. kept when its inliers span at least 180 degrees, it overlaps no kept or added circle by a fifth of the summed
   radii, and the median of the frame (smoothed by 2 px) inside ``0.7 R`` exceeds that of the ring ``R - 1.5 R``
   (kept circles masked) by at least ``k`` times the frame's noise (`noise_sigma`), for each ``k`` printed.

Printed per photo and ``k``: the circles added, the beads of the hand list found (`_score` of
tests/measure/test_beads_real.py) and the false detections, and the pass's time.
"""

import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
from skimage.feature import canny, peak_local_max

from labkit.io import open_stack
from labkit.measure.beads import _batched_circles, detect_beads, noise_sigma
from labkit.measure.beadscale import estimate_bead_scale

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "measure"))
from test_beads_real import REAL, _eye, _score


def ransac_circle(pts, thr, x0, y0, rlo, rhi, dmax, n=2048, seed=0):
    """``(xc, yc, R, inliers)`` of a RANSAC circle through ``pts`` (radius rlo-rhi, centre within dmax of (x0, y0)),
    or None. ``n`` random triples: with 256 the counts below moved by up to 3 beads and 3 false detections between
    the generator's seeds 0, 1 and 2; with 2048 they were the same on all three (2026-12-23)."""
    m = len(pts)
    if m < 12:
        return None
    rng = np.random.default_rng(seed)
    tri = rng.integers(0, m, (n, 3))
    (ax, ay), (bx, by), (qx, qy) = (pts[tri[:, c]].T for c in range(3))
    d = 2 * (ax * (by - qy) + bx * (qy - ay) + qx * (ay - by))
    ok = np.abs(d) > 1e-9
    d = np.where(ok, d, 1.0)
    a2, b2, q2 = ax**2 + ay**2, bx**2 + by**2, qx**2 + qy**2
    ux = (a2 * (by - qy) + b2 * (qy - ay) + q2 * (ay - by)) / d
    uy = (a2 * (qx - bx) + b2 * (ax - qx) + q2 * (bx - ax)) / d
    rr = np.hypot(ax - ux, ay - uy)
    ok &= (rr >= rlo) & (rr <= rhi) & (np.hypot(ux - x0, uy - y0) <= dmax)
    if not ok.any():
        return None
    ux, uy, rr = ux[ok], uy[ok], rr[ok]
    res = np.abs(np.hypot(pts[None, :, 0] - ux[:, None], pts[None, :, 1] - uy[:, None]) - rr[:, None])
    inl = res[int(np.argmax((res < thr).sum(1)))] < thr
    for _ in range(2):
        if inl.sum() < 3:
            return None
        cx, cy, R = (float(v[0]) for v in _batched_circles(pts[None, :, 0], pts[None, :, 1], inl[None]))
        inl = np.abs(np.hypot(pts[:, 0] - cx, pts[:, 1] - cy) - R) < thr
    return cx, cy, R, inl


def dim_edge_beads(img, kept, noise, k, seed_range=False):
    """The circles the pass adds to the kept ones (``kept``: x, y, r columns): rows ``(x, y, r, arc_deg, z)``."""
    h_, w_ = img.shape
    kx, ky, kr = kept.T
    rm = float(np.median(kr))
    lo, hi = (0.8 * np.percentile(kr, 5), 1.25 * np.percentile(kr, 95)) if seed_range else (0.5 * rm, 1.1 * rm)
    half = cv2.resize(img.astype(np.float32), None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA)
    p1, p99 = np.percentile(half, [1, 99])
    log = np.log(np.clip(half - p1, 0, None) + 0.05 * (p99 - p1)).astype(np.float32)
    quarter = cv2.resize(log, None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA)
    resp = -cv2.Laplacian(cv2.GaussianBlur(quarter, (0, 0), 0.6 * rm / np.sqrt(2) / 4), cv2.CV_32F)
    pk = peak_local_max(resp, min_distance=max(1, int(0.6 * rm / 4)), threshold_abs=0, exclude_border=False)
    py, px = pk[:, 0] * 4 + 1.5, pk[:, 1] * 4 + 1.5
    free = np.all(np.hypot(px[:, None] - kx, py[:, None] - ky) > kr + 0.3 * rm, axis=1)
    g = cv2.GaussianBlur(img.astype(np.float32), (0, 0), 2)
    h = int(0.6 * rm) + 4
    new = []
    for x0, y0 in zip(px[free], py[free], strict=True):
        xa, ya = max(0, int(x0 / 2) - h), max(0, int(y0 / 2) - h)
        win = log[ya:int(y0 / 2) + h, xa:int(x0 / 2) + h]
        if min(win.shape) < 8:
            continue
        ey, ex = np.nonzero(canny(win, sigma=1.5))
        ex, ey = (ex + xa) * 2 + 0.5, (ey + ya) * 2 + 0.5
        near = np.hypot(kx - x0, ky - y0) < kr + 2.5 * rm            # the kept circles that can reach the window
        sel = (np.hypot(ex - x0, ey - y0) < 1.2 * rm) & np.all(
            np.hypot(ex[:, None] - kx[near], ey[:, None] - ky[near]) > kr[near] + 4, axis=1)
        pts = np.column_stack([ex[sel], ey[sel]])
        fit = ransac_circle(pts, 3.0, x0, y0, lo, hi, 0.5 * rm)
        if fit is None:
            continue
        cx, cy, R, inl = fit
        if not (lo <= R <= hi and 0 <= cx < w_ and 0 <= cy < h_):
            continue
        a = np.sort(np.arctan2(pts[inl, 1] - cy, pts[inl, 0] - cx))
        arc = 360 - np.degrees(np.max(np.diff(np.concatenate([a, a[:1] + 2 * np.pi]))))
        if arc < 180 or np.any(np.hypot(kx - cx, ky - cy) < 0.8 * (kr + R)):
            continue
        if any(np.hypot(x - cx, y - cy) < 0.8 * (r + R) for x, y, r, *_ in new):
            continue
        y1, y2, x1, x2 = int(max(0, cy - 1.5 * R)), int(min(h_, cy + 1.5 * R)), int(max(0, cx - 1.5 * R)), int(
            min(w_, cx + 1.5 * R))
        yy, xx = np.ogrid[y1:y2, x1:x2]
        rho = np.hypot(xx - cx, yy - cy)
        own = np.ones(rho.shape, bool)
        for x, y, r in kept[np.hypot(kx - cx, ky - cy) < kr + 1.5 * R]:
            own &= np.hypot(xx - x, yy - y) >= r
        inside, ring = (rho < 0.7 * R) & own, (rho > R) & (rho < 1.5 * R) & own
        if not (inside.any() and ring.any()):
            continue
        z = (np.median(g[y1:y2, x1:x2][inside]) - np.median(g[y1:y2, x1:x2][ring])) / noise
        if z >= k:
            new.append((cx, cy, R, arc, z))
    return np.array(new).reshape(-1, 5)


def main():
    seed_range = "--seed-radius-range" in sys.argv
    for name in ("dense_beads_mono", "dense_beads_poly"):
        img = np.asarray(open_stack(REAL / f"{name}.jpg", pixel_size_um=1.0, interval_s=1.0)[0], dtype=np.float32)
        s = estimate_bead_scale(img)
        d = detect_beads(img, radius_range_px=s.radius_range_px, polarity=s.polarity)
        eye = _eye(name)
        found, false = _score(d, eye)
        print(f"{name}: detect_beads {found}, {false} false of {len(d)}")
        kept = d[["x_px", "y_px", "radius_px"]].to_numpy(float)
        noise = noise_sigma(img)
        for k in (6, 8, 10, 12):
            t = time.perf_counter()
            new = dim_edge_beads(img, kept, noise, k, seed_range)
            ms = 1000 * (time.perf_counter() - t)
            both = pd.concat([d[["x_px", "y_px", "radius_px"]],
                              pd.DataFrame(new[:, :3], columns=["x_px", "y_px", "radius_px"])], ignore_index=True)
            found, false = _score(both, eye)
            print(f"  k {k:2d}: {len(new)} added, {found}, {false} false of {len(both)}, {ms:.0f} ms")


if __name__ == "__main__":
    main()
