"""Scale-space blobs of the log frame as the circles of the dim beads at the vignetting's edge (docs/beads.md, dense
packings): the variants tried on 2026-12-24, and the numbers quoted there. The ``valley`` variant, with three more
gates (a vignetted field, candidates outside the kept centres' hull, a radius of at least 0.6 of the median, the
contrast in noise standard deviations), became `detect_beads`' dim-edge pass (`labkit.measure._dimedge`, whose log
frame, candidate test and valley circle this script uses).

    python benchmarks/dim_edge_blobs.py [--others]

After `detect_beads(dim_edge=False)` (the range and polarity of `estimate_bead_scale`, as the tests' ``_auto``):

1. the log frame ``log(max(f - p1, 0) + 0.02 (p99 - p1))`` of the frame quartered by area averaging (the log turns
   the vignetting's factor into an offset; the averaging first, so that the small offset does not lift the noise of
   the dark surround), the kept circles filled with the 10th percentile of the rest;
2. `skimage.feature.blob_log` on it (sigma ``0.4-1.2 r / sqrt 2``, ``r`` the median radius of the wholly seen kept
   beads; 12 scales, threshold 0.05 of the normalised log frame, overlap 0.3), the circle ``r = sqrt 2 sigma``;
3. a blob is a candidate when kept circles cover under a fifth of its disk, its radius is at least half of ``r``
   and the median of the quartered frame inside half its radius exceeds the 20th percentile of the ring 1-1.5 of its
   radius (kept circles masked) by more than 10 grey levels (the gaps' blobs between kept beads, and the blobs of
   the dark surround's grain, are under it; the level was read off these two photos);
4. the candidate's circle, four ways (printed in turn):

   - ``blob``: the blob itself;
   - ``valley``: the blob's radius, its centre moved outward along the line from the kept circles' centroid (the lit
     field's middle) so that its inner edge lies on the deepest point of the frame (smoothed 2 px) between the blob's
     centre and 1.5 radii inward (stopping 3 px into a kept circle): the sharp inner side of the lit cap taken as the
     bead's own edge; dropped when that point is the blob's centre (no valley inward) or the blob's centre lies
     within half its radius of the frame's border;
   - ``chords``: the half-level ends of the chords across the blob normal to that line (each chord's level halfway
     from the ring's level to its own maximum, so the light's fall along the line cancels), a RANSAC circle through
     them (3 px, 300 trials), kept with a radius within 0.5-1.5 of the blob's;
   - ``agree``: the ``valley`` circle where the ``chords`` circle agrees with it (centre within 0.35 of the radius,
     radius within 20 %): two estimates whose biases point opposite ways.

Also printed: a disk template's normalised cross-correlation (``ncc``, 15 radii 0.5-1.2 ``r``, on the same log frame,
peaks over 0.5 or 0.7, the same gates). ``--others`` runs the ``valley`` pass on the other real images too and
prints the circles it would add.
"""

import sys
import time
import warnings
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
from skimage.feature import blob_log, peak_local_max
from skimage.measure import CircleModel, ransac

from labkit.io import open_stack
from labkit.measure._dimedge import _QUARTER, _log_frame, _ring_level, _valley_circle
from labkit.measure.beads import detect_beads
from labkit.measure.beadscale import estimate_bead_scale

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "measure"))
from test_beads_real import REAL, _eye, _score

F = _QUARTER        # the quartering (the pass's)


def log_frame(img, d):
    """The quartered frame, its log frame with the kept circles filled (0-1), their mask (full and quartered), ``r``:
    `labkit.measure._dimedge._log_frame`, the pass's own."""
    part = d.partial.to_numpy(bool) if "partial" in d else np.zeros(len(d), bool)
    return _log_frame(np.asarray(img, np.float32), *(d[c].to_numpy(float) for c in ("x_px", "y_px", "radius_px")),
                      part)


def gated(s, ms, cy, cx, rad, med):
    """The candidate's circle on the full frame and its ring's level, or None: the pass's own test
    (`labkit.measure._dimedge._ring_level`) with this script's gates, a radius of half the median and a contrast of
    10 grey levels (the pass's: 0.6 and 13 noise standard deviations)."""
    bg = _ring_level(s, ms, cy, cx, rad, med, 0.5, 10.0)
    return None if bg is None else dict(x=cx * F + (F - 1) / 2, y=cy * F + (F - 1) / 2, r=rad * F, bg=bg)


def blob_candidates(img, d):
    s, lg, m, ms, med = log_frame(img, d)
    b = blob_log(lg, min_sigma=0.4 * med / np.sqrt(2) / F, max_sigma=1.2 * med / np.sqrt(2) / F, num_sigma=12,
                 threshold=0.05, overlap=0.3)
    c = [gated(s, ms, cy, cx, sg * np.sqrt(2), med) for cy, cx, sg in b]
    return pd.DataFrame([x for x in c if x is not None], columns=["x", "y", "r", "bg"]), m, med


def ncc_candidates(img, d, thr):
    s, lg, _, ms, med = log_frame(img, d)
    best = np.full(lg.shape, -1, np.float32)
    brad = np.zeros(lg.shape, np.float32)
    for q in np.linspace(0.5, 1.2, 15):
        R = q * med / F
        h = int(np.ceil(1.5 * R))
        yy, xx = np.mgrid[-h:h + 1, -h:h + 1]
        T = cv2.GaussianBlur(np.clip(R + 0.5 - np.hypot(xx, yy), 0, 1).astype(np.float32), (0, 0), 1.0)
        c = cv2.matchTemplate(cv2.copyMakeBorder(lg, h, h, h, h, cv2.BORDER_REFLECT), T, cv2.TM_CCOEFF_NORMED)
        up = c > best
        best[up], brad[up] = c[up], R
    pk = peak_local_max(best, min_distance=int(0.4 * med / F), threshold_abs=thr)
    c = [gated(s, ms, i, j, brad[i, j], med) for i, j in pk]
    return pd.DataFrame([x for x in c if x is not None], columns=["x", "y", "r", "bg"])


def _outward(c0, bx, by):
    e = np.array([bx - c0[0], by - c0[1]], float)
    e /= np.hypot(*e)
    return e, np.array([-e[1], e[0]])


def chord_circle(g, m, c0, bx, by, br, bg):
    e, t = _outward(c0, bx, by)
    n = int(1.6 * br)
    u = np.arange(-n, n + 1, dtype=float)
    U, V = np.meshgrid(u, u, indexing="ij")
    X, Y = (bx + U * e[0] + V * t[0]).astype(np.float32), (by + U * e[1] + V * t[1]).astype(np.float32)
    P = cv2.remap(g, X, Y, cv2.INTER_LINEAR, borderValue=np.nan)
    P[cv2.remap(m, X, Y, cv2.INTER_NEAREST, borderValue=255) > 0] = np.nan
    pts, w = [], int(0.5 * br)
    for i in range(len(u)):
        p = P[i]
        seg = p[n - w:n + w + 1]
        if not np.isfinite(seg).any():
            continue
        j = n - w + int(np.nanargmax(seg))
        if p[j] - bg < 6 * 0.741:                     # 6 noise sigmas (noise_sigma on both photos: 0.741)
            continue
        h, ends = bg + 0.5 * (p[j] - bg), []
        for sg in (-1, 1):
            k = j
            while 0 <= k + sg < len(p) and np.isfinite(p[k + sg]) and p[k + sg] >= h:
                k += sg
            if not (0 <= k + sg < len(p)) or not np.isfinite(p[k + sg]):
                break
            ends.append(u[k] + sg * (p[k] - h) / max(p[k] - p[k + sg], 1e-9))
        if len(ends) == 2:
            pts += [(u[i], ends[0]), (u[i], ends[1])]
    if len(pts) < 10:
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model, _ = ransac(np.array(pts), CircleModel, min_samples=3, residual_threshold=3, max_trials=300, rng=0)
    if model is None:
        return None
    (uc, vc), r = model.center, model.radius
    if not 0.5 * br < r < 1.5 * br:
        return None
    return bx + uc * e[0] + vc * t[0], by + uc * e[1] + vc * t[1], r


def added(img, d, how):
    C, m, _ = blob_candidates(img, d)
    g = cv2.GaussianBlur(img, (0, 0), 2.0)
    c0 = (d.x_px.mean(), d.y_px.mean())
    out = []
    for b in C.itertuples():
        if how == "blob":
            out.append((b.x, b.y, b.r))
            continue
        if min(b.x, b.y, img.shape[1] - 1 - b.x, img.shape[0] - 1 - b.y) < 0.5 * b.r and how != "chords":
            continue
        v = _valley_circle(g, m, np.asarray(c0, float), b.x, b.y, b.r) if how != "chords" else None
        c = chord_circle(g, m, c0, b.x, b.y, b.r, b.bg) if how != "valley" else None
        if how == "valley" and v is not None:
            out.append(v)
        elif how == "chords" and c is not None:
            out.append(c)
        elif how == "agree" and v is not None and c is not None and \
                np.hypot(v[0] - c[0], v[1] - c[1]) < 0.35 * v[2] and abs(c[2] / v[2] - 1) < 0.2:
            out.append(v)
    return pd.DataFrame(out, columns=["x_px", "y_px", "radius_px"])


def _auto(img):
    s = estimate_bead_scale(img)
    return detect_beads(img, radius_range_px=s.radius_range_px, polarity=s.polarity, dim_edge=False)


def main():
    for name in ("dense_beads_mono", "dense_beads_poly"):
        img = np.asarray(open_stack(REAL / f"{name}.jpg", pixel_size_um=1.0, interval_s=1.0)[0], np.float32)
        d, eye = _auto(img), _eye(name)
        found, false = _score(d, eye)
        print(f"{name}: detect_beads {found}, {false} false of {len(d)}")
        for how in ("blob", "valley", "chords", "agree"):
            t = time.perf_counter()
            a = added(img, d, how)
            t = time.perf_counter() - t
            found, false = _score(pd.concat([d, a]), eye)
            print(f"  {how:7s} +{len(a):2d}: {found}, {false} false of {len(d) + len(a)} ({t:.2f} s)")
        for thr in (0.5, 0.7):
            a = ncc_candidates(img, d, thr)[["x", "y", "r"]].set_axis(["x_px", "y_px", "radius_px"], axis=1)
            found, false = _score(pd.concat([d, a]), eye)
            print(f"  ncc>{thr} +{len(a):2d}: {found}, {false} false of {len(d) + len(a)}")
    if "--others" in sys.argv:
        for n in ("fluorescent_beads_sparse.bmp", "fluorescent_beads_dense.png", "microgels_20240130_102159_01.tif",
                  "microgels_20240501_153509_01.tif", "particletracker_discs.mp4"):
            img = np.asarray(open_stack(REAL / n, pixel_size_um=1.0, interval_s=1.0)[0], np.float32)
            d = _auto(img)
            a = added(img, d, "valley")
            print(f"{n}: {len(d)} detected, the valley pass adds {len(a)}", a.round(0).to_numpy().tolist()[:8])


if __name__ == "__main__":
    main()
