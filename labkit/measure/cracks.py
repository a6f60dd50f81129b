"""Cracks, voids and clusters of a bead packing as the eye sees them (Figs. 1 f-h and 2), and crack networks.

Definitions (docs/cracks.md, with a figure):

* **outline**: the packing's silhouette with gaps narrower than about one bead
  radius bridged (a morphological closing with a disk of ``0.6 R_b``, ``R_b``
  the bead scale) and its holes filled, joined with the fitted circle shrunk by
  one bead radius (so that a crack with a wide mouth still lies inside). The
  notches between the edge beads stay outside; the mouth of a crack is bridged.
* **void**: a pixel of the outline darker than the void level (the dip in the
  middle of a gap of a quarter bead radius under the image's blur, measured at
  the outline's edge; :class:`CrackThresholds`) of the way from the background
  to the local bead level (the brightest pixel in a square of half-side
  ``1.2 R_b``, floored at half the packing's median level so that a void wider
  than the beads still reads as void).
* **pore** and **crack**: each connected void is a pore (the gap between
  touching beads) unless it is longer than ``crack_length R_b`` (its major axis)
  or larger than ``crack_area R_b^2``: an opened contact joins the two pores on
  either side of it into one void about ``1.15 R_b`` long, a pore of touching
  beads is at most ``0.3 R_b`` across. A void that meets the outline's edge but
  reaches in by less than ``crack_depth R_b`` is a notch between edge beads.
* **rim**: the outline's outer ``max(2, 0.35 R_b)`` px, cut off the voids before
  they are joined into components, so that the notches along the edge do not
  join the cracks into a ring.
* **crack angle**: the angular sectors (seen from the outline's centre) where
  each crack meets the outline (its pixels within 1.5 px inside the rim),
  whatever its depth; the total is the sum over cracks, so the rows of
  ``cracks.csv`` add up to the headline total.
* **cluster**: a connected part of the outline minus the cracks and the rim's
  voids (pores do not separate; 4-connected, so a diagonal crack one pixel wide
  separates), of at least half a bead area.

:func:`crack_network` is the generic part: skeleton segments, junctions and
closed cells of any crack mask or image (mud cracks, coatings).
:func:`find_cracks` is the legacy readout on a ring ``r = ring R`` (issue 4),
kept for comparison only; nothing depends on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from labkit.errors import ParameterError

__all__ = ["Crack", "CrackFrame", "CrackNetwork", "CrackThresholds", "measure_cracks", "crack_network",
           "find_cracks", "crack_events", "observed_regime", "segment_crack_image"]

#: Stated uncertainty of the segmentation thresholds, moved together for the regime's sensitivity:
#: the smallest gap by +-25 % (the blur measured at the outline is within 10 % of the rendered one, and
#: the dip of a gap depends on it through erf), a fixed void level by +-0.1, the crack length and area
#: by +-25 % (the bead scale from the autocorrelation is within 10 % of the DEM radius; the shortest
#: opened contact is 1.15 R_b against the 0.8 R_b threshold).
THRESHOLD_UNCERTAINTY = {"min_gap": 0.25, "void_level": 0.1, "crack_length": 0.25, "crack_area": 0.25}


@dataclass(frozen=True)
class CrackThresholds:
    """Segmentation thresholds (see the module docstring); lengths over the bead scale ``R_b``.

    ``min_gap``: the narrowest gap between beads that counts as void (0.25 R_b, the issue's
    quarter of a bead radius). Under a Gaussian blur ``sigma`` the middle of a gap ``w`` wide dips
    to ``1 - erf(w / (2 sqrt(2) sigma))`` of the beads' level, so the void level is that dip at
    ``w = min_gap R_b`` (clipped to 0.15-0.55: at 8 px per bead radius the dips of 1.5 and 2 px
    gaps differ by less than the noise); ``void_level`` set fixes it instead (and is used
    where the blur is unknown, default 0.5).
    """

    min_gap: float = 0.25
    void_level: float | None = None
    crack_length: float = 0.8
    crack_area: float = 0.6
    outline_close: float = 0.6
    crack_depth: float = 0.5
    min_cluster_beads: float = 0.5

    def level(self, bead_radius_px, blur_sigma_px=None) -> float:
        """The void level: fixed, or the dip of a ``min_gap`` gap under the blur (class docstring)."""
        from scipy.special import erf

        if self.void_level is not None:
            return float(self.void_level)
        if blur_sigma_px is None or not np.isfinite(blur_sigma_px) or blur_sigma_px <= 0:
            return 0.5
        w = self.min_gap * bead_radius_px
        return float(np.clip(1.0 - erf(w / (2 * np.sqrt(2) * blur_sigma_px)), 0.15, 0.55))

    def moved(self, sign: int) -> CrackThresholds:
        """The thresholds moved by their stated uncertainty: ``sign=+1`` finds fewer cracks, ``-1`` more."""
        u = THRESHOLD_UNCERTAINTY
        vl = None if self.void_level is None else self.void_level - sign * u["void_level"]
        return CrackThresholds(min_gap=self.min_gap * (1 + sign * u["min_gap"]), void_level=vl,
                               crack_length=self.crack_length * (1 + sign * u["crack_length"]),
                               crack_area=self.crack_area * (1 + sign * u["crack_area"]),
                               outline_close=self.outline_close, crack_depth=self.crack_depth,
                               min_cluster_beads=self.min_cluster_beads)


@dataclass(frozen=True)
class Crack:
    """A legacy ring crack (:func:`find_cracks`)."""

    angle_deg: float
    width_deg: float
    depth: float   # how far inward from the periphery the void reaches on the centre line, over R


@dataclass
class CrackFrame:
    """Cracks, pores and clusters of one frame (pixel units; see the module docstring).

    ``cracks`` holds one dict per crack: ``crack``, ``angle_deg`` and
    ``width_deg`` (its sector at the outline, 0 if it does not meet it),
    ``meets_outline``, ``area_px``, ``length_px`` (skeleton), ``mean_width_px``,
    ``orientation_deg``, ``depth_px`` (deepest point from the outline's edge),
    ``centroid_x_px``, ``centroid_y_px``. ``clusters`` one dict per cluster:
    ``cluster``, ``area_px``, ``size_beads``.
    """

    bead_radius_px: float
    outline: np.ndarray
    void: np.ndarray
    crack_mask: np.ndarray
    cluster_labels: np.ndarray
    cracks: list = field(default_factory=list)
    clusters: list = field(default_factory=list)
    outline_area_px: float = 0.0
    crack_area_px: float = 0.0
    pore_area_px: float = 0.0
    crack_angle_deg: float = 0.0
    n_segments: int = 0
    n_junctions: int = 0
    skeleton_length_px: float = 0.0
    moved: dict = field(default_factory=dict)   # {sign: {"n_cracks", "n_clusters", "crack_area_fraction"}}
    sectors: list = field(default_factory=list)  # (crack, start_deg, width_deg): each mouth on the outline

    @property
    def n_cracks(self) -> int:
        return len(self.cracks)

    @property
    def n_clusters(self) -> int:
        return len(self.clusters)

    @property
    def crack_area_fraction(self) -> float:
        return self.crack_area_px / self.outline_area_px if self.outline_area_px > 0 else float("nan")


def _disk(r):
    import cv2

    r = max(round(r), 1)
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))


def _close_filled(mask, r):
    """Closing with a disk of radius ``r`` px (padded, so the frame's edge does not bias it), holes filled."""
    import cv2

    from labkit.measure.packing import _fill_holes

    p = round(r) + 2
    pad = cv2.copyMakeBorder(mask.astype(np.uint8), p, p, p, p, cv2.BORDER_CONSTANT, value=0)
    pad = cv2.morphologyEx(pad, cv2.MORPH_CLOSE, _disk(r))
    return _fill_holes(pad[p:-p, p:-p] > 0)


def measure_cracks(flat, solid, center_x, center_y, bead_radius_px, *, radius_px=None, level=None, parts=None,
                   blur_sigma_px=None, thresholds=CrackThresholds(), network=True, sensitivity=()) -> CrackFrame:
    """Cracks, pores and clusters inside a packing's outline in one frame.

    Parameters
    ----------
    flat : (M, N) ndarray
        The frame, background-flattened with the packing bright (``PackingMeasurement.flat``).
    solid : (M, N) bool ndarray
        The packing's pixels (``PackingMeasurement.solid``): the largest bright component.
    center_x, center_y : float
        The outline's centre (px), for the crack angles.
    bead_radius_px : float
        The bead scale ``R_b`` (px): given, or from :func:`labkit.measure.scale.bead_scale`.
    radius_px : float, optional
        The packing's fitted outer radius (px): the disk of radius ``radius_px - R_b`` joins the
        outline, so that a crack whose mouth is wider than the closing bridges is still inside.
    level : float, optional
        The packing's threshold in ``flat`` (``PackingMeasurement.level``): with it, the bright
        parts within ``1.5 R_b`` of ``solid`` join it (clusters that have separated from it).
    parts : (labels, areas), optional
        The components of ``flat > level`` if already labelled (``PackingMeasurement.parts``);
        used instead of labelling them again.
    blur_sigma_px : float, optional
        The image's blur (``PackingMeasurement.edge_sigma_px``), for the void level of
        :meth:`CrackThresholds.level`.
    thresholds : CrackThresholds
        Segmentation thresholds over ``R_b`` (module docstring).
    network : bool
        Also skeletonize the cracks (segment and junction counts, skeleton length).
    sensitivity : tuple of {-1, +1}
        Also count cracks and clusters with the thresholds moved by their stated
        uncertainty (:data:`THRESHOLD_UNCERTAINTY`; -1: more cracks, +1: fewer), into ``moved``.

    Returns
    -------
    CrackFrame

    Raises
    ------
    ParameterError
        ``bead_radius_px`` not a finite number > 0.5, or masks of the wrong shape.

    References
    ----------
    Cho et al., Soft Matter 2019, Fig. 1 f-h (crack patterns) and Fig. 2 (total
    crack angle at the periphery); docs/cracks.md.

    Examples
    --------
    >>> import numpy as np
    >>> from labkit.synth import render_beads
    >>> d = 16.0                        # a hexagonal patch of touching beads (R = 8 px), a column pulled apart
    >>> pos = np.array([[40 + d * i + d / 2 * (j % 2), 40 + d * np.sqrt(3) / 2 * j] for i in range(10)
    ...                 for j in range(11)])
    >>> pos[pos[:, 0] > 110, 0] += 6.0
    >>> img, _ = render_beads(pos, np.full(len(pos), 8.0), np.ones(len(pos)), (240, 240), seed=2)
    >>> from labkit.measure.packing import segment_packing
    >>> m = segment_packing(img)
    >>> cf = measure_cracks(m.flat, m.solid, m.center_x, m.center_y, 8.0, level=m.level,
    ...                     blur_sigma_px=m.edge_sigma_px)
    >>> cf.n_clusters, cf.n_cracks >= 1
    (2, True)
    """
    import cv2
    R = float(bead_radius_px)
    if not (np.isfinite(R) and R > 0.5):
        raise ParameterError(f"bead_radius_px must be a finite number > 0.5 px, got {bead_radius_px!r}; give "
                             "the bead radius (bead_radius_um) or let it be measured from the image.")
    g_full = np.asarray(flat, dtype=np.float32)
    solid_full = np.asarray(solid, bool)
    if g_full.shape != solid_full.shape or g_full.ndim != 2:
        raise ParameterError(f"flat and solid must be 2-D of the same shape, got {g_full.shape} and "
                             f"{solid_full.shape}.")
    th = thresholds
    shape = g_full.shape
    z = np.zeros(shape, bool)
    if not solid_full.any():
        return CrackFrame(R, z, z, z, np.zeros(shape, np.int32))
    if level is not None or parts is not None:
        k = 2 * round(1.5 * R) + 1
        # within solid's bounding box grown by the square's half-side: nothing outside it is near
        ry, rx = np.flatnonzero(solid_full.any(axis=1)), np.flatnonzero(solid_full.any(axis=0))
        h = k // 2
        win = (slice(max(ry[0] - h, 0), ry[-1] + h + 1), slice(max(rx[0] - h, 0), rx[-1] + h + 1))
        near = cv2.dilate(solid_full[win].astype(np.uint8), np.ones((k, k), np.uint8)) > 0   # a square: separable
        if parts is None:
            _, lab0, st0, _ = cv2.connectedComponentsWithStats((g_full > level).astype(np.uint8), connectivity=8)
            parts = (lab0, st0[:, cv2.CC_STAT_AREA])
        lab0, a0 = parts
        lab_w = lab0[win]
        ring = near & ~solid_full[win] & (lab_w > 0)
        if ring.any():
            ids = np.unique(lab_w[ring])
            ids = ids[a0[ids] >= 0.5 * np.pi * R * R]
            if ids.size:
                solid_full = solid_full | np.isin(lab0, ids)
    # work in the packing's bounding box (with a margin of 2 R_b + 6 px): most of a frame is background
    s2 = solid_full[::2, ::2]
    ys, xs = np.flatnonzero(s2.any(axis=1)), np.flatnonzero(s2.any(axis=0))   # the rows and columns it spans
    mg = int(2 * R + 6)
    y0, y1 = max(2 * ys[0] - mg, 0), min(2 * ys[-1] + mg + 2, shape[0])
    x0, x1 = max(2 * xs[0] - mg, 0), min(2 * xs[-1] + mg + 2, shape[1])
    box = (slice(y0, y1), slice(x0, x1))
    g, solid = g_full[box], solid_full[box]
    cy, cx = center_y - y0, center_x - x0
    sub = (slice(None, None, 4), slice(None, None, 4))
    outline = _close_filled(solid, th.outline_close * R)
    if radius_px is not None and np.isfinite(radius_px) and radius_px > 2 * R:
        rr2 = (np.arange(y0, y1)[:, None] - center_y) ** 2 + (np.arange(x0, x1)[None, :] - center_x) ** 2
        outline |= rr2 <= (radius_px - R) ** 2                          # the fitted circle, one bead in
    out_area = float(outline.sum())
    outside = ~outline[sub]
    bg = float(np.median(g[sub][outside])) if outside.any() else 0.0
    fg = float(np.median(g[sub][solid[sub]])) if solid[sub].any() else float(g.max())
    k = 2 * round(1.2 * R) + 1
    local = cv2.dilate(g, np.ones((k, k), np.uint8))                    # local bead level (a square: separable)
    local = np.maximum(local, bg + 0.5 * (fg - bg))                     # floor: voids wider than the beads
    dist = cv2.distanceTransform(np.pad(outline, 1).astype(np.uint8), cv2.DIST_L2, 3)[1:-1, 1:-1]
    mouth_px = max(2.0, 0.35 * R)                                      # the rim: an edge band cut off the voids
    span = local - bg                                                  # computed once for the three passes
    inner = dist > mouth_px
    v = _voids(g, outline, span, bg, inner, dist, mouth_px, R, th, blur_sigma_px)
    void, lab, ids, relabel = v["void"], v["lab"], v["ids"], v["relabel"]
    yy, xx, ll, dl, area, dmax = v["yy"], v["xx"], v["ll"], v["dl"], v["area"], v["dmax"]
    mx, my, cxx, cyy, cxy = v["mx"], v["my"], v["cxx"], v["cyy"], v["cxy"]
    clab = relabel[lab]
    crack = clab > 0
    pore_area = float(area[1:].sum() - area[ids].sum())
    # sectors where each crack meets the outline: its pixels within mouth_px of the edge, binned in angle
    nbin = int(min(max(2 * np.pi * np.sqrt(out_area / np.pi), 360), 2880))   # about a pixel of arc per bin
    sel = crack[yy, xx] & (dl <= mouth_px + 1.5)
    kb = (np.mod(np.arctan2(yy[sel] - cy, xx[sel] - cx), 2 * np.pi) / (2 * np.pi) * nbin).astype(np.int64) % nbin
    kc = relabel[ll[sel]]
    ncr = len(ids)
    occ = np.zeros((ncr + 1, nbin), bool)
    occ[kc, kb] = True                                  # the bins each crack's mouth pixels fall in
    occ = occ[1:]
    runs = _runs_rows(occ)
    counts = occ.sum(axis=1)
    # the major axis of every crack's ellipse at once (y up)
    cov = np.stack([np.stack([cxx[ids], cxy[ids]], -1), np.stack([cxy[ids], cyy[ids]], -1)], -2)
    _, ev = np.linalg.eigh(cov) if ncr else (None, np.zeros((0, 2, 2)))
    ori = np.degrees(np.arctan2(-ev[:, 1, 1], ev[:, 0, 1])) % 180.0
    rows, sectors = [], []
    polys = _outlines(clab, len(ids), x0, y0)
    for j, lid in enumerate(ids, start=1):
        rj = runs[j - 1]
        width, centre, n_mouths = 0.0, float("nan"), len(rj)
        if n_mouths:
            sectors += [(j, (360.0 * b0 / nbin) % 360.0, 360.0 * (b1 - b0 + 1) / nbin) for b0, b1 in rj]
            width = 360.0 * counts[j - 1] / nbin
            b0, b1 = max(rj, key=lambda r: r[1] - r[0])
            centre = (360.0 * ((b0 + b1) / 2 + 0.5) / nbin) % 360.0
        rows.append({"crack": j, "angle_deg": centre, "width_deg": width, "n_mouths": n_mouths,
                     "meets_outline": bool(n_mouths), "area_px": float(area[lid]), "depth_px": float(dmax[lid]),
                     "orientation_deg": float(ori[j - 1]),
                     "centroid_x_px": float(mx[lid] + x0), "centroid_y_px": float(my[lid] + y0),
                     "polygon": polys[j - 1]})
    rim_void = void & ~inner          # the rim's voids separate clusters too (not counted as cracks)
    clus, areas = _clusters(outline, crack | rim_void, R, th)
    clusters = [{"cluster": i + 1, "area_px": float(a), "size_beads": float(a / (np.pi * R * R))}
                for i, a in enumerate(areas)]
    moved = {}
    for sign in sensitivity:
        tm = th.moved(sign)
        vm = _voids(g, outline, span, bg, inner, dist, mouth_px, R, tm, blur_sigma_px)
        cm = vm["relabel"][vm["lab"]] > 0
        sep = cm | (vm["void"] & ~inner)
        moved[sign] = {"n_cracks": len(vm["ids"]), "n_clusters": len(_clusters(outline, sep, R, tm, labels=False)[1]),
                       "crack_area_fraction": float(cm.sum()) / out_area}
    for r in rows:
        r["length_px"], r["mean_width_px"] = float("nan"), float("nan")
    nseg = njun = 0
    sk_len = 0.0
    if network and crack.any():
        net = _skeleton_graph(crack, dt=cv2.distanceTransform(np.pad(crack, 1).astype(np.uint8), cv2.DIST_L2,
                                                               3)[1:-1, 1:-1], labels=clab)
        nseg, njun = len(net["segments"]), len(net["junctions"])
        per = np.bincount([s["component"] for s in net["segments"]], [s["length_px"] for s in net["segments"]],
                          minlength=len(ids) + 1)
        sk_len = float(per.sum())
        for r in rows:
            L = float(per[r["crack"]])
            r["length_px"], r["mean_width_px"] = L, (r["area_px"] / L if L > 0 else float("nan"))

    def full(a, dtype=bool):
        out = np.zeros(shape, dtype)
        out[box] = a
        return out

    return CrackFrame(R, full(outline), full(void), full(crack), full(clus, np.int32), rows, clusters, out_area,
                      float(crack.sum()), pore_area, float(sum(r["width_deg"] for r in rows)), nseg, njun, sk_len,
                      moved, sectors)


def _voids(g, outline, span, bg, inner, dist, mouth_px, R, th, blur_sigma_px):
    """Void pixels, their components and which are cracks (module docstring), with per-component moments.

    ``span`` is the local bead level minus ``bg``; ``inner`` is ``dist > mouth_px`` (off the rim)."""
    import cv2

    void = outline & (g < bg + th.level(R, blur_sigma_px) * span)
    # the outline's rim is cut off, so that the notches between edge beads do not join the voids into a
    # ring along the edge; a void reaching the rim meets the outline there
    vi = void & inner
    n, lab = cv2.connectedComponents(vi.astype(np.uint8), connectivity=8)
    # second moments of every void (bincount over the labels): the major axis of its ellipse
    yy, xx = np.nonzero(vi)
    ll = lab[yy, xx]
    area = np.bincount(ll, minlength=n).astype(float)
    a1 = np.maximum(area, 1)
    mx, my = np.bincount(ll, xx, n) / a1, np.bincount(ll, yy, n) / a1
    cxx = np.bincount(ll, xx * xx, n) / a1 - mx * mx + 1 / 12
    cyy = np.bincount(ll, yy * yy, n) / a1 - my * my + 1 / 12
    cxy = np.bincount(ll, xx * yy, n) / a1 - mx * my
    major = 4 * np.sqrt(0.5 * (cxx + cyy) + np.sqrt(0.25 * (cxx - cyy) ** 2 + cxy**2))   # as skimage's
    dl = dist[yy, xx]
    dmax = np.zeros(n)
    if ll.size:                                   # the deepest pixel of each void: a max over each label's run
        o = np.argsort(ll, kind="stable")
        lo = ll[o]
        starts = np.r_[0, np.flatnonzero(lo[1:] != lo[:-1]) + 1]
        dmax[lo[starts]] = np.maximum.reduceat(dl[o], starts)
    at_edge = np.bincount(ll, dl <= mouth_px + 1.5, n) > 0
    cand = (area >= th.crack_area * R * R) | (major >= th.crack_length * R)
    notch = at_edge & (dmax <= mouth_px + th.crack_depth * R)      # an edge void not reaching in: a notch
    is_crack = cand & ~notch
    is_crack[0] = False
    ids = np.flatnonzero(is_crack)
    relabel = np.zeros(n, np.int32)
    relabel[ids] = np.arange(1, len(ids) + 1)
    return {"void": void, "lab": lab, "n": n, "ids": ids, "relabel": relabel, "yy": yy, "xx": xx, "ll": ll, "dl": dl,
            "area": area, "dmax": dmax, "mx": mx, "my": my, "cxx": cxx, "cyy": cyy, "cxy": cxy}


def _clusters(outline, crack, R, th, *, labels=True):
    """Clusters: 4-connected parts of the outline minus the cracks of at least ``min_cluster_beads`` beads.

    Returns ``(labels or None, areas)``."""
    import cv2

    n, clus, st, _ = cv2.connectedComponentsWithStats((outline & ~crack).astype(np.uint8), connectivity=4)
    areas = st[1:, cv2.CC_STAT_AREA]
    keep = np.flatnonzero(areas >= th.min_cluster_beads * np.pi * R * R) + 1
    if not labels:
        return None, areas[keep - 1].astype(float)
    remap = np.zeros(n, np.int32)
    remap[keep] = np.arange(1, len(keep) + 1)
    return remap[clus], areas[keep - 1].astype(float)


def _runs_rows(occ):
    """Runs of True in each row of a 2-D boolean array, each row circular: a list (per row) of ``[(first, last),
    ...]``, joined across the end (``last`` may exceed the row length - 1: take it modulo the length), in the
    order met from the row's first False bin on."""
    nr, nb = occ.shape
    out = [[] for _ in range(nr)]
    if nr == 0:
        return out
    full = occ.all(axis=1)
    start = np.argmin(occ, axis=1)                                # each row rotated to start on False
    v = np.take_along_axis(occ, (np.arange(nb)[None, :] + start[:, None]) % nb, axis=1).astype(np.int8)
    d = np.diff(np.pad(v, ((0, 0), (1, 1))), axis=1)
    rb, cb = np.nonzero(d == 1)                                   # row-major: each row's runs in order
    _, ce = np.nonzero(d == -1)
    for r, b, e in zip(rb.tolist(), (cb + start[rb]).tolist(), (ce - 1 + start[rb]).tolist(), strict=True):
        if not full[r]:
            out[r].append((b, e))
    for r in np.flatnonzero(full):
        out[r] = [(0, nb - 1)]
    return out


# -- generic crack networks ----------------------------------------------------------------------------------

@dataclass(frozen=True)
class CrackNetwork:
    """Segments, junctions and closed cells of a crack network (:func:`crack_network`).

    ``segments``: ``segment``, ``length_px``, ``mean_width_px``, ``orientation_deg`` (0-180, from the
    image's x axis, counter-clockwise as seen with y up), ``x_px``, ``y_px`` (a point on the segment),
    ``n_px``; with ``pixel_size_um`` also ``length_um``, ``mean_width_um``. ``junctions``: ``junction``,
    ``x_px``, ``y_px``, ``degree``, ``kind`` (T, Y or X; ``X`` for degree 4 or more). ``cells``: ``cell``,
    ``area_px``, ``centroid_x_px``, ``centroid_y_px``, ``polygon`` (an ``(K, 2)`` array of x, y
    vertices); with ``pixel_size_um`` also ``area_um2``. ``mask`` is the crack mask used.
    """

    segments: object
    junctions: object
    cells: object
    mask: np.ndarray


_OFFSETS8 = [(dy, dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dy or dx]


def _at(img, y, x):
    """``img[y, x]`` at the given pixels, 0 where they fall outside the image."""
    ok = (y >= 0) & (y < img.shape[0]) & (x >= 0) & (x < img.shape[1])
    out = np.zeros(len(y), img.dtype)
    out[ok] = img[y[ok], x[ok]]
    return out


def _label_pixels(shape, y, x):
    """8-connected component labels (1, 2, ...) of the pixels ``(y, x)`` given in raster order, numbered in
    raster order of their first pixel (as ``skimage.measure.label``): OpenCV labels them, then renumbered."""
    import cv2

    if len(y) == 0:
        return np.zeros(0, np.int32)
    img = np.zeros(shape, np.uint8)
    img[y, x] = 1
    n, lab = cv2.connectedComponents(img, connectivity=8, ltype=cv2.CV_32S)
    lp = lab[y, x]
    first = np.full(n, len(y), np.int64)
    np.minimum.at(first, lp, np.arange(len(y)))                          # the first pixel of each label
    new = np.zeros(n, np.int32)
    new[np.argsort(first[1:], kind="stable") + 1] = np.arange(1, n, dtype=np.int32)
    return new[lp]


def _skeleton_graph(mask, *, dt=None, labels=None):
    """Skeleton segments and junctions of a boolean mask, as lists of dicts (pixel units).

    Segments are the 8-connected runs of skeleton pixels between junction pixels (those with 3 or
    more skeleton neighbours); a segment's length counts orthogonal steps 1 and diagonal steps
    sqrt(2) (a diagonal step is not counted where an orthogonal pair already joins the two pixels),
    plus one pixel; its width is ``2 d - 1`` averaged along it, ``d`` the distance to the mask's edge.
    ``labels`` (an int image) gives each segment the ``component`` it lies in.
    """
    import cv2
    from skimage.morphology import skeletonize

    mask = np.asarray(mask, bool)
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if rows.size == 0:
        return {"segments": [], "junctions": [], "skeleton": np.zeros(mask.shape, bool)}
    # the skeleton within the mask's bounding box and a 1 px margin (the same as on the whole image:
    # outside the box the mask is empty); everything after that works on the
    # skeleton's pixels (a few thousand), not on whole images
    oy, ox = max(int(rows[0]) - 1, 0), max(int(cols[0]) - 1, 0)
    crop = (slice(oy, int(rows[-1]) + 2), slice(ox, int(cols[-1]) + 2))
    sk = np.zeros(mask.shape, bool)
    sk[crop] = skeletonize(mask[crop])
    sy, sx = np.nonzero(sk[crop])                                        # raster order
    if sy.size == 0:
        return {"segments": [], "junctions": [], "skeleton": sk}
    cshape = sk[crop].shape
    if dt is None:         # on the whole mask: OpenCV's values on a crop differ from these in the last bits
        dt = cv2.distanceTransform(np.pad(mask, 1).astype(np.uint8), cv2.DIST_L2, 3)[1:-1, 1:-1]
    sy, sx = sy + oy, sx + ox
    nb = sum(_at(sk, sy + dy, sx + dx) for dy, dx in _OFFSETS8).astype(np.int64)   # skeleton neighbours
    isj = nb >= 3
    yy, xx = sy[~isj], sx[~isj]
    ll = _label_pixels(cshape, yy - oy, xx - ox)                          # the segments, 8-connected
    n = int(ll.max(initial=0)) + 1
    bl = np.zeros(sk.shape, np.int32)
    bl[yy, xx] = ll

    def same(dy, dx):
        return _at(bl, yy + dy, xx + dx) == ll

    right, down = same(0, 1), same(1, 0)
    dr = same(1, 1) & ~right & ~down
    dlft = same(1, -1) & ~same(0, -1) & ~down
    n_o = np.bincount(ll[right | down], minlength=n) + np.bincount(ll[right & down], minlength=n)
    n_d = np.bincount(ll[dr], minlength=n) + np.bincount(ll[dlft], minlength=n)
    npx = np.bincount(ll, minlength=n)
    a1 = np.maximum(npx, 1)
    mx, my = np.bincount(ll, xx, n) / a1, np.bincount(ll, yy, n) / a1
    cxx = np.bincount(ll, xx * xx, n) / a1 - mx * mx
    cyy = np.bincount(ll, yy * yy, n) / a1 - my * my
    cxy = np.bincount(ll, xx * yy, n) / a1 - mx * my
    ori = np.degrees(0.5 * np.arctan2(-2 * cxy, cxx - cyy)) % 180.0      # major axis, y up
    width = np.bincount(ll, 2 * dt[yy, xx] - 1, n) / a1
    # a point on each segment (its pixel nearest the centroid) and its component
    dd = (xx - mx[ll]) ** 2 + (yy - my[ll]) ** 2
    order = np.lexsort((dd, ll))
    first = order[np.r_[True, ll[order][1:] != ll[order][:-1]]]
    segs = []
    length = (n_o + np.sqrt(2) * n_d + 1.0).tolist()
    width, ori, npx_l = np.maximum(width, 1.0).tolist(), ori.tolist(), npx.tolist()
    comp = labels[yy[first], xx[first]].tolist() if labels is not None else [0] * len(first)
    for lb, cmp_, x_, y_ in zip(ll[first].tolist(), comp, xx[first].tolist(), yy[first].tolist(), strict=True):
        segs.append({"segment": len(segs), "length_px": length[lb], "mean_width_px": width[lb],
                     "orientation_deg": ori[lb] if npx_l[lb] > 1 else float("nan"),
                     "x_px": float(x_), "y_px": float(y_), "n_px": npx_l[lb], "component": int(cmp_)})
    juncs = []
    jy_px, jx_px = sy[isj], sx[isj]
    lj = _label_pixels(cshape, jy_px - oy, jx_px - ox)                            # the junctions, 8-connected
    nj = int(lj.max(initial=0))
    if nj:
        # the branches each junction touches: the labels of ``bl`` in its 8-neighbourhood (its 3 x 3 dilation),
        # all junctions at once; the centroid as regionprops' (the mean of its pixels' coordinates)
        cnt = np.bincount(lj, minlength=nj + 1)
        cen_y = np.bincount(lj, jy_px, nj + 1) / np.maximum(cnt, 1)
        cen_x = np.bincount(lj, jx_px, nj + 1) / np.maximum(cnt, 1)
        keys = []
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                ny, nx = jy_px + dy, jx_px + dx
                ok = (ny >= 0) & (ny < bl.shape[0]) & (nx >= 0) & (nx < bl.shape[1])
                b = bl[ny[ok], nx[ok]]
                keys.append(lj[ok][b > 0].astype(np.int64) * n + b[b > 0])
        pairs = np.unique(np.concatenate(keys))
        pj, pb = pairs // n, pairs % n                                   # sorted by junction, then branch
        degree = np.bincount(pj, minlength=nj + 1)
        first_pair = np.searchsorted(pj, np.arange(nj + 1))
        for q in range(1, nj + 1):
            deg = int(degree[q])
            if deg < 3:
                continue
            jy, jx = float(cen_y[q]), float(cen_x[q])
            if deg >= 4:
                kind = "X"
            else:
                # direction of each branch: the mean of its pixels within 6 px of the junction
                ya, xa = max(int(jy) - 6, 0), max(int(jx) - 6, 0)
                win = bl[ya:int(jy) + 7, xa:int(jx) + 7]
                dirs = []
                for lb in pb[first_pair[q]:first_pair[q] + deg]:
                    wy, wx = np.nonzero(win == lb)
                    dirs.append(math.atan2(wy.sum() / wy.size + ya - jy, wx.sum() / wx.size + xa - jx))
                a = np.sort(np.mod(dirs, 2 * np.pi))
                gaps = np.diff(np.concatenate([a, [a[0] + 2 * np.pi]]))
                kind = "T" if np.degrees(gaps.max()) > 150.0 else "Y"         # T: two branches in line
            juncs.append({"junction": len(juncs), "x_px": jx, "y_px": jy, "degree": deg, "kind": kind})
    return {"segments": segs, "junctions": juncs, "skeleton": sk}


def segment_crack_image(image, *, width_px=None):
    """A crack mask of a photograph or micrograph: thin structures darker than their surroundings.

    The image (colour as luminance) is flattened by a median background
    (``cv2.medianBlur`` at ``6 width_px + 1``), and a pixel is crack where it
    lies below the background by more than 4 robust standard deviations of the
    flattened image; components of fewer than ``4 width_px^2`` px, or round
    ones (axis ratio under 3: pores and dust), are dropped.

    Parameters
    ----------
    image : (M, N) or (M, N, 3) ndarray
        The picture; cracks darker than the matrix.
    width_px : float, optional
        A typical crack width (px); default ``max(M, N) / 100``.

    Returns
    -------
    (M, N) bool ndarray

    Examples
    --------
    >>> import numpy as np
    >>> img = np.full((120, 160), 200.0) + np.random.default_rng(0).normal(0, 5, (120, 160))
    >>> img[58:62, 10:150] = 60.0                     # a dark line 4 px wide
    >>> m = segment_crack_image(img, width_px=4)
    >>> bool(m[60, 80]), bool(m[20, 80])
    (True, False)
    """
    import cv2
    from scipy.stats import median_abs_deviation
    from skimage.measure import label, regionprops

    a = np.asarray(image, dtype=np.float32)
    if a.ndim == 3:
        from labkit.io._frames import LUMA

        a = a[..., :3] @ LUMA                                          # ITU-R BT.601 luma, as labkit.io reads colour
    if a.ndim != 2:
        raise ParameterError(f"image must be (M, N) or (M, N, 3), got shape {np.shape(image)}.")
    w = float(width_px) if width_px is not None else max(a.shape) / 100
    if not (np.isfinite(w) and w > 0):
        raise ParameterError(f"width_px must be a finite number > 0 (a crack width in px), got {width_px!r}.")
    lo, hi = np.percentile(a, [0.5, 99.5])
    u8 = np.clip((a - lo) / max(hi - lo, 1e-9) * 255, 0, 255).astype(np.uint8)
    k = int(6 * w) | 1
    bgd = cv2.medianBlur(u8, min(k, 255))
    d = bgd.astype(np.float32) - cv2.GaussianBlur(u8.astype(np.float32), (0, 0), max(w / 4, 0.7))
    s = median_abs_deviation(d, axis=None, scale="normal") + 1e-6
    m = d > 4 * s
    lab = label(m, connectivity=2)
    out = np.zeros(a.shape, bool)
    for p in regionprops(lab):
        if p.area < 4 * w * w:
            continue
        if p.axis_minor_length > 0 and p.axis_major_length / p.axis_minor_length < 3:
            continue
        out[p.slice] |= p.image
    return out


def crack_network(mask_or_image, *, pixel_size_um=None, width_px=None) -> CrackNetwork:
    """Segments, junctions (T, Y, X) and closed cells of a crack network in a mask or an image.

    Parameters
    ----------
    mask_or_image : (M, N) bool ndarray, or (M, N) / (M, N, 3) image
        A crack mask (True on cracks), or a picture in which cracks are darker
        than the matrix (segmented with :func:`segment_crack_image`).
    pixel_size_um : float, optional
        Adds ``length_um``, ``mean_width_um`` and ``area_um2`` columns.
    width_px : float, optional
        Typical crack width for :func:`segment_crack_image` (images only).

    Returns
    -------
    CrackNetwork
        ``segments``, ``junctions`` and ``cells`` as pandas DataFrames, and the mask.

    Raises
    ------
    ParameterError
        ``pixel_size_um`` not a finite number > 0, or an input that is not 2-D.

    Examples
    --------
    >>> import numpy as np
    >>> m = np.zeros((100, 100), bool)
    >>> m[49:52, 5:95] = True                       # a horizontal crack
    >>> m[5:50, 49:52] = True                       # a vertical one ending on it: a T
    >>> net = crack_network(m, pixel_size_um=2.0)
    >>> net.junctions["kind"].tolist(), len(net.segments)
    (['T'], 3)
    >>> m[5:95, 5:8] = m[5:95, 92:95] = m[5:8, 5:95] = m[92:95, 5:95] = True    # a frame around: closed cells
    >>> sorted(crack_network(m).cells["area_px"].astype(int).tolist())      # 40 x 41, 41 x 41, 40 x 84 px
    [1640, 1681, 3360]
    """
    import cv2
    import pandas as pd
    from skimage.measure import label, regionprops

    a = np.asarray(mask_or_image)
    if pixel_size_um is not None and not (np.isfinite(pixel_size_um) and pixel_size_um > 0):
        raise ParameterError(f"pixel_size_um must be a finite number > 0 (um per px), got {pixel_size_um!r}.")
    if a.dtype == bool:
        if a.ndim != 2:
            raise ParameterError(f"a crack mask must be 2-D, got shape {a.shape}.")
        mask = a
    else:
        mask = segment_crack_image(a, width_px=width_px)
    g = _skeleton_graph(mask)
    seg = pd.DataFrame(g["segments"], columns=["segment", "length_px", "mean_width_px", "orientation_deg", "x_px",
                                               "y_px", "n_px"])
    jun = pd.DataFrame(g["junctions"], columns=["junction", "x_px", "y_px", "degree", "kind"])
    # closed cells: the regions the cracks enclose (4-connected complement), not touching the border
    comp = label(~mask, connectivity=1)
    border = np.unique(np.concatenate([comp[0], comp[-1], comp[:, 0], comp[:, -1]]))
    cells = []
    for p in regionprops(comp):
        if p.label in border:
            continue
        sub = np.pad(p.image, 1).astype(np.uint8)
        cnt, _ = cv2.findContours(sub, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        c = max(cnt, key=cv2.contourArea)
        poly = cv2.approxPolyDP(c, 1.0, True)[:, 0, :].astype(float) + np.array([p.bbox[1] - 1, p.bbox[0] - 1])
        cells.append({"cell": len(cells), "area_px": float(p.area), "centroid_x_px": float(p.centroid[1]),
                      "centroid_y_px": float(p.centroid[0]), "polygon": poly})
    cel = pd.DataFrame(cells, columns=["cell", "area_px", "centroid_x_px", "centroid_y_px", "polygon"])
    if pixel_size_um is not None:
        seg["length_um"] = seg["length_px"] * pixel_size_um
        seg["mean_width_um"] = seg["mean_width_px"] * pixel_size_um
        cel["area_um2"] = cel["area_px"] * pixel_size_um**2
    return CrackNetwork(seg, jun, cel, mask)


# -- legacy ring readout ---------------------------------------------------------------------------------------

def _sample(mask, x, y):
    xi = np.clip(np.rint(x).astype(np.int64), 0, mask.shape[1] - 1)
    yi = np.clip(np.rint(y).astype(np.int64), 0, mask.shape[0] - 1)
    inside = (x >= -0.5) & (x <= mask.shape[1] - 0.5) & (y >= -0.5) & (y <= mask.shape[0] - 0.5)
    return mask[yi, xi] & inside


def find_cracks(mask, cx, cy, R, *, ring=0.9, min_angle_deg=1.0, n_samples=2880):
    """Legacy readout: void crossing the ring ``r = ring R``; returns ``(total_angle_deg, [Crack, ...])``.

    Kept for comparison with issue 4's measurement (the ``ring_crack_angle_deg``
    column); the crack measurement is :func:`measure_cracks`. ``total_angle_deg``
    sums the void on the ring, including runs narrower than ``min_angle_deg``
    (which are not counted as cracks).

    Parameters
    ----------
    mask : (M, N) bool ndarray
        The packing's pixels.
    cx, cy : float
        The centre (px).
    R : float
        The packing's radius (px), finite and > 0.
    ring : float
        The ring's radius over ``R``, finite and > 0.
    min_angle_deg : float
        Narrower void runs are not counted as cracks (degrees, >= 0).
    n_samples : int
        Points on the ring (>= 8).

    Returns
    -------
    (float, list of Crack)

    Raises
    ------
    ParameterError
        A centre, radius or ring that is not finite (a NaN radius would read as a 360-degree crack),
        ``R`` or ``ring`` not > 0, or ``mask`` not 2-D.

    Examples
    --------
    >>> import numpy as np
    >>> yy, xx = np.mgrid[:101, :101]
    >>> disk = np.hypot(xx - 50, yy - 50) <= 40
    >>> disk[50:53, 60:] = False                   # a slit from the edge inward
    >>> total, cracks = find_cracks(disk, 50, 50, 40)
    >>> len(cracks), 3 < total < 6
    (1, True)
    """
    mask = np.asarray(mask, bool)
    if mask.ndim != 2:
        raise ParameterError(f"mask must be a 2-D boolean image, got shape {mask.shape}.")
    for name, v in (("cx", cx), ("cy", cy), ("R", R), ("ring", ring), ("min_angle_deg", min_angle_deg)):
        if not isinstance(v, (int, float, np.integer, np.floating)) or not np.isfinite(v):
            raise ParameterError(f"{name} must be a finite number, got {v!r}; pass the packing's fitted centre and "
                                 "radius (segment_packing).")
    if R <= 0 or ring <= 0 or min_angle_deg < 0:
        raise ParameterError(f"R and ring must be > 0 and min_angle_deg >= 0, got R={R!r}, ring={ring!r}, "
                             f"min_angle_deg={min_angle_deg!r}; ring is a fraction of R, e.g. 0.9.")
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) or n_samples < 8:
        raise ParameterError(f"n_samples must be an integer >= 8, got {n_samples!r}; 2880 is the default.")
    th = np.arange(n_samples) * (2 * np.pi / n_samples)
    on = _sample(mask, cx + ring * R * np.cos(th), cy + ring * R * np.sin(th))
    void = ~on
    step = 360.0 / n_samples
    total = float(void.sum()) * step
    if not void.any():
        return 0.0, []
    if void.all():
        return 360.0, [Crack(0.0, 360.0, 1.0)]
    start = int(np.argmax(on))                     # rotate so that the sequence starts on packing
    v = np.roll(void, -start)
    d = np.diff(np.concatenate([[0], v.astype(np.int8), [0]]))
    begins, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    cracks = []
    rr = np.linspace(ring, 0.0, 200)
    for b, e in zip(begins, ends, strict=True):
        width = (e - b) * step
        if width < min_angle_deg:
            continue
        centre = np.deg2rad(((b + e - 1) / 2 * step + start * step) % 360.0)
        on_line = _sample(mask, cx + rr * R * np.cos(centre), cy + rr * R * np.sin(centre))
        first = int(np.argmax(on_line)) if on_line.any() else len(rr) - 1
        cracks.append(Crack(float(np.rad2deg(centre)), float(width), float(1.0 - rr[first])))
    return total, cracks


# -- over time -------------------------------------------------------------------------------------------------

def crack_events(time_s, total_angle_deg, *, crack_area_fraction=None, n_clusters=None, closed_fraction=0.1):
    """Opening, maximum and closure of the cracks over time.

    Parameters
    ----------
    time_s : (T,) array
        Frame times (s, or frame numbers).
    total_angle_deg : (T,) array
        Total crack angle at the periphery per frame (NaN: frame not measured).
    crack_area_fraction : (T,) array, optional
        Crack area over the outline's area; with it, a frame is cracked where it
        is above 0 (cracks inside the packing count), else where the angle is.
    n_clusters : (T,) array, optional
        Clusters per frame; a frame with more than one is cracked too.
    closed_fraction : float
        With the area or clusters: the cracks have closed at the first measured
        frame after the last cracked one. Angle only (issue 4's rule): at the first
        frame after the maximum where the angle falls below this fraction of it.

    Returns
    -------
    dict
        ``max_angle_deg``, ``time_max_angle_s``, ``opening_time_s``, ``closure_time_s`` (issue 4's keys),
        and ``first_opening_frame``, ``first_opening_time_s``, ``max_frame``, ``closure_frame``,
        ``max_crack_area_fraction``, ``n_cracked_frames``; None where there is no such event.

    Raises
    ------
    ParameterError
        A series whose shape differs from ``total_angle_deg``'s.

    Examples
    --------
    >>> ev = crack_events([0, 1, 2, 3, 4], [0, 3, 8, 0.5, 0])
    >>> ev["first_opening_frame"], ev["max_frame"], ev["closure_time_s"]     # 0.5 < 0.1 x 8: closed
    (1, 2, 3.0)
    """
    t = np.asarray(time_s, dtype=float)
    a = np.asarray(total_angle_deg, dtype=float)
    n = len(a)
    area = np.asarray(crack_area_fraction, float) if crack_area_fraction is not None else np.full(n, np.nan)
    ncl = np.asarray(n_clusters, float) if n_clusters is not None else np.full(n, np.nan)
    for name, v in (("time_s", t), ("crack_area_fraction", area), ("n_clusters", ncl)):
        if v.shape != a.shape:
            raise ParameterError(f"{name} must have one value per frame, shape {a.shape} like total_angle_deg, got "
                                 f"{v.shape}; pass the series of the same frames.")
    with np.errstate(invalid="ignore"):
        cracked = (a > 0) | (area > 0) | (ncl > 1)
    amax = float(np.nanmax(a)) if np.isfinite(a).any() else 0.0
    ev = {"max_angle_deg": amax, "time_max_angle_s": None, "opening_time_s": None, "closure_time_s": None,
          "first_opening_frame": None, "first_opening_time_s": None, "max_frame": None, "closure_frame": None,
          "max_crack_area_fraction": float(np.nanmax(area)) if np.isfinite(area).any() else None,
          "n_cracked_frames": int(cracked.sum())}
    if not cracked.any():
        return ev
    k0 = int(np.flatnonzero(cracked)[0])
    # the maximum: by crack area where measured (cracks inside count), else by angle
    score = area if np.isfinite(area).any() else a
    k = int(np.nanargmax(np.where(cracked, score, -np.inf)))
    if crack_area_fraction is None and n_clusters is None:
        after = np.flatnonzero((np.arange(n) > k) & (a < closed_fraction * a[k]))
        closure = int(after[0]) if after.size else None
    else:
        # closed from the first measured frame after the last cracked one (a crack that reopens is
        # not closed); None if the last measured frame is cracked
        last = int(np.flatnonzero(cracked)[-1])
        after = np.flatnonzero((np.arange(n) > max(last, k)) & np.isfinite(a))
        closure = int(after[0]) if after.size else None
    ev.update(first_opening_frame=k0, first_opening_time_s=float(t[k0]), opening_time_s=float(t[k0]), max_frame=k,
              time_max_angle_s=float(t[int(np.nanargmax(a))]) if amax > 0 else float(t[k]))
    if closure is not None:
        ev.update(closure_frame=closure, closure_time_s=float(t[closure]))
    return ev


def observed_regime(n_cracks, n_clusters, crack_area_fraction, *, valid=None) -> dict:
    """The regime the images show: NC, RC or IC, with the quantities each rule used.

    NC: no crack in any measured frame. RC: cracks opened, and the last
    measured frame shows one cluster and no crack. IC: clusters or open cracks
    remain in the last measured frame.

    Parameters
    ----------
    n_cracks, n_clusters, crack_area_fraction : (T,) arrays
        Per frame (NaN or ``valid`` False: not measured).
    valid : (T,) bool array, optional
        Frames to use (default: those with a finite crack area fraction).

    Returns
    -------
    dict
        ``regime``, ``rule`` (the sentence), ``n_cracked_frames``, ``last_frame``,
        ``final_n_cracks``, ``final_n_clusters``, ``final_crack_area_fraction``.

    Examples
    --------
    >>> observed_regime([0, 2, 1, 0], [1, 1, 1, 1], [0, 0.01, 0.002, 0])["regime"]
    'RC'
    >>> observed_regime([0, 2, 3], [1, 2, 3], [0, 0.01, 0.03])["regime"]
    'IC'
    """
    nc = np.asarray(n_cracks, float)
    ncl = np.asarray(n_clusters, float)
    af = np.asarray(crack_area_fraction, float)
    ok = np.isfinite(af) if valid is None else np.asarray(valid, bool) & np.isfinite(af)
    out = {"regime": None, "rule": "no measured frame", "n_cracked_frames": 0, "last_frame": None,
           "final_n_cracks": None, "final_n_clusters": None, "final_crack_area_fraction": None}
    if not ok.any():
        return out
    cracked = ok & ((nc > 0) | (ncl > 1))
    last = int(np.flatnonzero(ok)[-1])
    out.update(n_cracked_frames=int(cracked.sum()), last_frame=last, final_n_cracks=int(nc[last]),
               final_n_clusters=int(ncl[last]), final_crack_area_fraction=float(af[last]))
    if not cracked.any():
        out.update(regime="NC", rule="no crack in any measured frame")
    elif ncl[last] <= 1 and nc[last] == 0:
        out.update(regime="RC", rule=f"cracks in {int(cracked.sum())} frames; the last measured frame ({last}) "
                                     "shows one cluster and no crack")
    else:
        out.update(regime="IC", rule=f"the last measured frame ({last}) shows {int(ncl[last])} cluster(s) and "
                                     f"{int(nc[last])} open crack(s)")
    return out


def _outlines(labels, n, x0, y0):
    """The outer contour of every label ``1..n`` as a ``(K, 2)`` array of x, y px (frame coordinates, pixel centres).

    Traced by OpenCV on each label's bounding box only; the longest contour of a label split in parts.
    """
    import cv2
    from scipy import ndimage

    out = []
    for j, sl in enumerate(ndimage.find_objects(labels, max_label=n), start=1):
        if sl is None:
            out.append(np.zeros((0, 2)))
            continue
        patch = np.ascontiguousarray(labels[sl] == j, dtype=np.uint8)
        cs, _ = cv2.findContours(patch, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        c = max(cs, key=len).reshape(-1, 2).astype(float) if cs else np.zeros((0, 2))
        out.append(np.add(c, (sl[1].start + x0, sl[0].start + y0)))
    return out
