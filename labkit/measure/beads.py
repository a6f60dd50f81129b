"""Bead detection, sub-pixel sizing and tracking on swelling (or drying) stacks.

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
   refined circle.
3. **Selection**: see `detect_beads`; `radius_range_warnings` flags a radius
   range that the sized beads contradict.
4. **Tracking**: trackpy's ``link`` over frames, search range from the radius
   range, with memory so that beads missed in a frame keep their identity.

Images are ``(row, col)``; ``x`` is the column, ``y`` the row, pixel centres at integers.
"""

from __future__ import annotations

import numpy as np

from labkit.errors import ParameterError

__all__ = ["detect_beads", "hough_candidates", "hough_settings", "radius_range_warnings", "refine_circles",
           "track_beads"]


def _u8(img, lo, hi):
    """8-bit copy of ``img`` stretched from ``lo`` to ``hi`` (saturating)."""
    import cv2

    a = 255.0 / max(hi - lo, 1e-12)
    return cv2.convertScaleAbs(np.maximum(img, lo), alpha=a, beta=-lo * a)  # (img - lo) a, saturated to 0..255


def _row_nanmedian(a):
    """Median of each row of ``a`` ignoring NaN (NaN where a row is all NaN); faster than ``np.nanmedian``."""
    s = np.sort(a, axis=1)                                           # NaN sort last
    n = np.sum(~np.isnan(a), axis=1)
    lo = np.take_along_axis(s, np.maximum((n - 1) // 2, 0)[:, None], axis=1)[:, 0]
    hi = np.take_along_axis(s, np.maximum(n // 2, 0)[:, None], axis=1)[:, 0]
    return np.where(n > 0, 0.5 * (lo + hi), np.nan)


def hough_settings(img, rmin, rmax):
    """The 8-bit image and the ``cv2.HoughCircles`` keywords that `hough_candidates` uses.

    Every setting comes from the radius range or the image (see the module docstring).
    """
    import cv2

    f = np.asarray(img, dtype=np.float32)
    # smoothing: 1 px on clean frames, an eighth of the smallest radius on noisy ones. The noise is the
    # robust spread of differences of neighbouring pixels (/sqrt 2; edges are too few to move a median),
    # against the frame's contrast (1st to 99th percentile); statistics on every 8th row and column.
    d = (f[::8, 1::8] - f[::8, 0:-1:8]).ravel()
    noise = 1.4826 * float(np.median(np.abs(d - np.median(d)))) / np.sqrt(2)
    p005, p01, p99, p995 = (float(v) for v in np.percentile(f[::8, ::8], [0.5, 1, 99, 99.5]))
    u8 = cv2.GaussianBlur(_u8(f, p005, p995), (0, 0), max(1.0, rmin / 8) if noise > 0.02 * (p99 - p01) else 1.0)
    # gradient magnitudes for Otsu on every other row and column (a quarter of the pixels is plenty);
    # Sobel there spans 2 px per step, hence the half
    sub = np.ascontiguousarray(u8[::2, ::2])
    mag = 0.5 * cv2.magnitude(cv2.Sobel(sub, cv2.CV_32F, 1, 0), cv2.Sobel(sub, cv2.CV_32F, 0, 1))
    # Canny's high threshold: Otsu's split of the gradient magnitudes (edges against flat regions)
    m8 = np.clip(mag / max(float(mag.max()), 1e-12) * 255, 0, 255).astype(np.uint8)
    t_otsu, _ = cv2.threshold(m8, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    canny_hi = float(np.clip(t_otsu / 255 * mag.max() / 4, 5, 250))  # Sobel scale 4 -> grey levels
    votes = max(8, int(0.1 * 2 * np.pi * rmin))                     # a tenth of the smallest circumference
    return u8, dict(method=cv2.HOUGH_GRADIENT, dp=1, minDist=max(2.0, 1.6 * rmin), param1=canny_hi,
                    param2=votes, minRadius=int(np.floor(rmin)), maxRadius=int(np.ceil(rmax)))


def hough_candidates(img, rmin, rmax):
    """Circle candidates ``(x, y, r)`` (rows) from OpenCV's Hough transform, settings from `hough_settings`."""
    import cv2

    u8, kw = hough_settings(img, rmin, rmax)
    c = cv2.HoughCircles(u8, **kw)
    if c is None:
        return np.zeros((0, 3))
    return c[0].astype(float)


def _batched_circles(x, y, w):
    """Algebraic (Kasa) circle fits of many point sets at once: rows of ``x, y`` with 0/1 weights ``w``."""
    w = w.astype(float)
    z = x * x + y * y
    S = lambda a: np.sum(w * a, axis=1)  # noqa: E731
    A = np.stack([np.stack([S(x * x), S(x * y), S(x)], -1), np.stack([S(x * y), S(y * y), S(y)], -1),
                  np.stack([S(x), S(y), S(np.ones_like(x))], -1)], -2)
    b = np.stack([S(x * z), S(y * z), S(z)], -1)
    A = A + 1e-9 * np.eye(3)
    sol = np.linalg.solve(A, b[..., None])[..., 0]
    cx, cy = sol[:, 0] / 2, sol[:, 1] / 2
    return cx, cy, np.sqrt(np.maximum(sol[:, 2] + cx * cx + cy * cy, 0.0))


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


def refine_circles(img, cand, *, polarity="auto", edge="auto", n_rays=64, smooth_px=1.0, clip_sigma=3.0):
    """Sub-pixel circles from Hough candidates (see the module docstring).

    Returns ``(out, polarity)``: ``out`` has rows ``(x, y, r, n_used, contrast, rim, rms)``
    (``rms``: the edge points' rms distance from the fitted circle, px); ``edge`` is
    ``"plateau"`` (filled beads), ``"rim"`` (a bright rim, e.g. rings) or ``"auto"`` (per bead).
    """
    import cv2

    if len(cand) == 0:
        return np.zeros((0, 7)), polarity
    g = cv2.GaussianBlur(np.asarray(img, dtype=np.float32), (0, 0), smooth_px)
    x0, y0, r0 = cand[:, 0], cand[:, 1], cand[:, 2]
    sample = g[::8, ::8]
    if polarity == "auto":  # 'bright' if the candidates' centres are brighter than the frame's median
        xi = np.clip(np.rint(x0).astype(int), 0, g.shape[1] - 1)
        yi = np.clip(np.rint(y0).astype(int), 0, g.shape[0] - 1)
        polarity = "bright" if np.median(g[yi, xi]) > np.median(sample) else "dark"
    sign = 1.0 if polarity == "bright" else -1.0
    bg = float(np.percentile(sample, 2 if polarity == "bright" else 98))
    ang = np.linspace(0, 2 * np.pi, n_rays, endpoint=False)
    t = np.linspace(0.5, 1.5, 161)                                  # radius fractions along the ray
    rr = (r0[:, None] * t[None, :]).astype(np.float32)[:, None, :]   # (B, 1, T), float32 for cv2.remap
    X = x0.astype(np.float32)[:, None, None] + np.cos(ang).astype(np.float32)[None, :, None] * rr
    Y = y0.astype(np.float32)[:, None, None] + np.sin(ang).astype(np.float32)[None, :, None] * rr
    B, T = len(cand), len(t)
    Xf, Yf = X.reshape(B * n_rays, T), Y.reshape(B * n_rays, T)
    step = 32000                                                     # cv2.remap maps must stay < 32767 rows
    prof = np.concatenate([cv2.remap(g, Xf[s:s + step], Yf[s:s + step], cv2.INTER_LINEAR,
                                     borderMode=cv2.BORDER_REPLICATE) for s in range(0, B * n_rays, step)])
    prof = prof.reshape(B, n_rays, T)
    p = sign * (prof - bg)                                           # bead above 0, background at 0
    k07 = int(np.argmax(t > 0.7))
    inner = np.median(p[:, ::2, :k07:2].reshape(B, -1), axis=1)     # the bead's interior plateau
    i0, i1 = np.meshgrid(np.arange(B), np.arange(n_rays), indexing="ij")
    # a bright rim (rings, hollow discs, refraction) peaks beyond 0.7 r above the interior. Rim if the
    # bead's median ray peak exceeds its plateau by 25 % (noise on a 1 px smoothed profile moves the
    # peak of a flat interior by far less).
    peak = np.median(p[:, :, k07:].max(axis=2), axis=1)
    if edge == "auto":
        rim = peak > 1.25 * np.maximum(inner, 0)
    else:
        rim = np.full(B, edge == "rim")
    top = np.where(rim, peak, inner)                                 # the level the fractions refer to
    # the search starts at 0.7 r, or for a rim where the ray first rises above half-way to its peak
    idx = np.arange(T)[None, None, :]
    up = (p >= 0.5 * (np.maximum(inner, 0) + peak)[:, None, None]) & (idx >= k07)
    k_up = np.where(up.any(axis=2), np.argmax(up, axis=2), T - 1)
    start = np.where(rim[:, None], k_up, k07)
    after = idx >= start[:, :, None]

    def crossing(fraction):
        level = fraction * top[:, None, None]
        below = (p < level) & after
        hit = below.any(axis=2)
        k = np.clip(np.where(hit, np.argmax(below, axis=2), 1), 1, T - 1)  # first sample below
        pa, pb = p[i0, i1, k - 1], p[i0, i1, k]
        lv = level[:, :, 0]
        f = np.clip((pa - lv) / np.where(pa != pb, pa - pb, 1.0), 0, 1)
        return (t[k - 1] + f * (t[1] - t[0])) * r0[:, None], hit, k

    redge, valid, _ = crossing(0.5)
    r75, h75, _ = crossing(0.75)
    r25, h25, _ = crossing(0.25)
    width = np.where(valid & h75 & h25, r25 - r75, np.nan)             # 1.349 sigma for a Gaussian edge
    if rim.any():  # rim beads only: their edges from the outer flank (see _rim_edges)
        rb = np.flatnonzero(rim)
        e, ok, w = _rim_edges(p[rb], t, r0[rb], k_up[rb], peak[rb] - np.maximum(inner[rb], 0))
        redge[rb], valid[rb], width[rb] = e, ok, w
    valid &= top[:, None] > 0
    ex = x0[:, None] + np.cos(ang)[None, :] * redge
    ey = y0[:, None] + np.sin(ang)[None, :] * redge
    contrast = top / max(float(np.percentile(sign * (sample - bg), 99.5)), 1e-12)
    # start the robust fit from the rays whose edge distance from the candidate's centre is typical
    # (within 3 robust standard deviations, at least 1 px: an off-centre candidate spreads them by
    # its offset): the algebraic fit is pulled far by outliers (a neighbour's rim, a dust speck)
    rv = np.where(valid, redge, np.nan)
    m0 = _row_nanmedian(rv)
    s0 = 1.4826 * _row_nanmedian(np.abs(rv - m0[:, None]))
    used = valid & (np.abs(redge - m0[:, None]) < 3 * np.maximum(s0, 1 / 3)[:, None])
    used = np.where(used.sum(axis=1)[:, None] >= 12, used, valid)
    cx, cy, R = _batched_circles(ex, ey, used)
    for _ in range(4):  # robust refits, all beads at once
        res = np.hypot(ex - cx[:, None], ey - cy[:, None]) - R[:, None]
        rm = np.where(used, res, np.nan)
        med = _row_nanmedian(rm)
        s = 1.4826 * _row_nanmedian(np.abs(rm - med[:, None])) + 1e-9
        new = valid & (np.abs(res - med[:, None]) < clip_sigma * np.maximum(s, 0.05)[:, None])
        new = np.where(new.sum(axis=1)[:, None] >= 12, new, used)
        if np.array_equal(new, used):
            break
        used = new
        cx, cy, R = _batched_circles(ex, ey, used)
    w = _row_nanmedian(np.where(used, width, np.nan))
    sigma = np.where(np.isfinite(w), w, 0.0) / 1.349
    n_used = used.sum(axis=1)
    res = np.hypot(ex - cx[:, None], ey - cy[:, None]) - R[:, None]
    rms = np.sqrt(np.sum(np.where(used, res, 0.0) ** 2, axis=1) / np.maximum(n_used, 1))
    few = n_used < 12
    with np.errstate(divide="ignore", invalid="ignore"):
        corr = np.where(R > 0, sigma**2 / (2 * np.where(R > 0, R, 1.0)), 0.0)  # half-level contour of a blurred disk
    out = np.column_stack([np.where(few, x0, cx), np.where(few, y0, cy), np.where(few, r0, R + corr),
                           n_used, contrast, rim, rms])
    return out, polarity


def detect_beads(frame, *, radius_range_px, polarity="auto", edge="auto", flatten_px=None, refine=True):
    """Beads in one frame: a DataFrame with ``x_px, y_px, radius_px``.

    Also ``hough_radius_px``, ``n_edge`` (rays used of 64), ``edge_rms_px`` and ``rim`` (the bead
    was sized by its rim's outer flank). ``edge``: ``"auto"``, ``"plateau"`` or ``"rim"`` (see
    `refine_circles`). ``flatten_px``: subtract the frame smoothed by a Gaussian of this width
    (px) first, for uneven illumination (about 1.5 times the largest radius; off by default, as
    it lowers the interior of dense packings).
    """
    import pandas as pd

    rmin, rmax = (float(v) for v in radius_range_px)
    if not 0 < rmin < rmax:
        raise ParameterError(f"radius range must satisfy 0 < min < max (px), got {radius_range_px}; "
                             "give it with --radius-range in um.")
    img = np.asarray(frame, dtype=np.float32)
    if flatten_px:
        import cv2

        img = img - cv2.GaussianBlur(img, (0, 0), float(flatten_px))
    cand = hough_candidates(img, rmin, rmax)
    cols = ["x_px", "y_px", "radius_px", "hough_radius_px", "n_edge", "edge_rms_px", "rim"]
    if len(cand) == 0:
        return pd.DataFrame(columns=cols)
    if not refine:
        return pd.DataFrame({"x_px": cand[:, 0], "y_px": cand[:, 1], "radius_px": cand[:, 2],
                             "hough_radius_px": cand[:, 2], "n_edge": 0, "edge_rms_px": np.nan, "rim": False})
    if polarity not in ("auto", "bright", "dark"):
        raise ParameterError(f"polarity must be 'auto', 'bright' or 'dark', got {polarity!r}.")
    if edge not in ("auto", "plateau", "rim"):
        raise ParameterError(f"edge must be 'auto', 'plateau' or 'rim', got {edge!r}.")
    ref, pol = refine_circles(img, cand, polarity=polarity, edge=edge)
    # a second pass from the refined circles: rays from a centre a few px off (Hough's, on rings and
    # crowded frames) meet the edge obliquely and cross neighbours; from the refined centre they do not
    # (only where it can matter: the centre moved by more than 1 px, or under 40 of 64 rays were used)
    ok1 = (ref[:, 3] >= 12) & (ref[:, 2] > 0.5 * rmin) & (ref[:, 2] < 1.5 * rmax)
    ok1 &= (np.hypot(ref[:, 0] - cand[:, 0], ref[:, 1] - cand[:, 1]) > 1.0) | (ref[:, 3] < 40)
    if ok1.any():
        ref2, _ = refine_circles(img, ref[ok1, :3], polarity=pol, edge=edge)
        ref[ok1] = ref2
    x, y, r, n_edge, contrast, rim, rms = ref.T
    # keep candidates that are beads: a radius in range, an edge on at least 12 of 64 rays, an
    # interior (or rim) at least 30 % of the frame's contrast, edge points within a tenth of the
    # radius of their circle (rms; a circle drawn across several beads scatters more), a refined
    # centre near the Hough one
    ok = (r > 0.7 * rmin) & (r < 1.3 * rmax) & (n_edge >= 12) & (contrast > 0.3) & (rms <= 0.1 * r)
    ok &= np.hypot(x - cand[:, 0], y - cand[:, 1]) < 0.5 * cand[:, 2]
    idx = np.flatnonzero(ok)
    idx = idx[np.argsort(-n_edge[idx], kind="stable")]
    # one circle per bead: drop a circle whose centre lies within the half-sum of radii of a
    # circle with more edge points (greedy, in order of edge support)
    xi, yi, ri = x[idx], y[idx], r[idx]
    close = np.hypot(xi[:, None] - xi[None, :], yi[:, None] - yi[None, :]) <= 0.5 * (ri[:, None] + ri[None, :])
    keep = np.zeros(len(idx), bool)
    for i in range(len(idx)):
        keep[i] = not (close[i] & keep).any()
    idx = idx[keep]
    idx = idx[np.lexsort((x[idx], y[idx]))]
    return pd.DataFrame({"x_px": x[idx], "y_px": y[idx], "radius_px": r[idx], "hough_radius_px": cand[idx, 2],
                         "n_edge": n_edge[idx].astype(int), "edge_rms_px": rms[idx], "rim": rim[idx].astype(bool)})


def track_beads(detections, *, search_range_px, memory=3):
    """Link detections (columns ``frame, x_px, y_px``) into tracks with trackpy; adds ``particle``."""
    import trackpy as tp

    tp.quiet()
    df = detections.rename(columns={"x_px": "x", "y_px": "y"})
    linked = tp.link(df, search_range=search_range_px, memory=memory)
    return linked.rename(columns={"x": "x_px", "y": "y_px"})


def radius_range_warnings(det, radius_range_px):
    """Warnings (strings) when the detections suggest the expected radius range is wrong.

    ``det``: detections with ``x_px, y_px, radius_px`` (and ``frame``). Hough only proposes circles
    inside the range; the refined radii are free. If the median refined radius lies outside the
    range, or a third of the radii sit beyond 10 % of either end, the beads are probably bigger or
    smaller than the range (or the pixel size is wrong). If a third of the circles overlap a
    neighbour by more than a fifth of their summed radii (touching beads overlap by a few per cent
    at most), the range is probably too small: Hough is drawing circles inside bigger beads.
    """
    r = det["radius_px"].to_numpy(dtype=float)
    lo, hi = radius_range_px
    if not np.isfinite(r).any():
        return []
    med = float(np.nanmedian(r))
    out = []
    hint = "check --radius-range and --pixel-size."
    if not lo <= med <= hi:
        out.append(f"the median bead radius, {med:.1f} px, lies outside the expected range {lo:.1f}-{hi:.1f} px: "
                   + hint)
    elif np.mean(r < 0.9 * lo) > 1 / 3 or np.mean(r > 1.1 * hi) > 1 / 3:
        out.append(f"a third of the bead radii lie beyond 10 % of the expected range {lo:.1f}-{hi:.1f} px: " + hint)
    frames = det.groupby("frame") if "frame" in det else [(0, det)]
    n_all = n_over = 0
    for _, g in frames:
        x, y, rr = (g[c].to_numpy(dtype=float) for c in ("x_px", "y_px", "radius_px"))
        d = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :]) + np.diag(np.full(len(x), np.inf))
        n_over += int(np.sum(np.any(d < 0.8 * (rr[:, None] + rr[None, :]), axis=1)))
        n_all += len(x)
    if n_all and n_over > n_all / 3:
        out.append(f"{n_over} of {n_all} circles overlap a neighbour by more than a fifth of their radii: the beads "
                   f"are probably larger than the expected range {lo:.1f}-{hi:.1f} px; " + hint)
    return out
