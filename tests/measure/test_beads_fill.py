"""Beads seen only by their rim (phase contrast): the filled gradient mask of `labkit.measure._beadfill`; and the
greedy one-circle-per-bead selection."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from labkit.measure.beads import _greedy_one_per_bead, detect_beads
from labkit.measure.beadscale import estimate_bead_scale
from labkit.synth import render_beads


def _relief_beads(seed=5, n=14, R=30.0, shape=(400, 560), noise=0.01):
    """Beads whose interior is at the background's level, seen by a relief rim (bright on one side, dark on the
    other, as in phase contrast or DIC): the x- and y-derivative of blurred disks on a slightly sloping background."""
    import cv2

    rng = np.random.default_rng(seed)
    pos = []
    while len(pos) < n:
        p = rng.uniform(R + 5, [shape[1] - R - 5, shape[0] - R - 5])
        if all(np.hypot(*(p - q)) > 2 * R + 10 for q in pos):
            pos.append(p)
    pos = np.array(pos)
    rad = R + rng.uniform(-3, 3, n)
    disk, _ = render_beads(pos, rad, np.ones(n), shape, background=0.0, blur_px=1.5, photons=0, read_noise=0)
    disk = disk.astype(np.float32)
    relief = np.gradient(cv2.GaussianBlur(disk, (0, 0), 1.0), axis=1) + 0.3 * np.gradient(disk, axis=0)
    img = 0.5 + 0.6 * relief + 0.02 * np.linspace(0, 1, shape[1])[None, :] + rng.normal(0, noise, shape)
    return img, pos, rad


def _score(df, pos, rad):
    if len(df) == 0:
        return 0.0, 0.0, df, np.zeros(0, int)
    d, k = cKDTree(pos).query(df[["x_px", "y_px"]].to_numpy())
    hit = d < 0.5 * rad[k]                                           # centre inside the bead's inner half
    return len(set(k[hit])) / len(pos), float(np.mean(~hit)), df[hit], k[hit]


def test_relief_beads_are_found_by_their_filled_rims():
    # issue 15's target on beads whose interior is the background's level: >= 90 % found, < 5 % of the detections
    # not beads, without a radius range. The intensity seeds do not reach it (measured: 2 circles, 1 on a bead), nor
    # Hough's circles here (12 of 14 in the range the scale gives, 26.8-38.9 px; all 14 on another seed's frame).
    img, pos, rad = _relief_beads()
    s = estimate_bead_scale(img)
    found, false, hit, k = _score(detect_beads(img, radius_range_px=s.radius_range_px, polarity=s.polarity),
                                  pos, rad)
    assert found >= 0.9 and false < 0.05, (found, false)
    # the radius: half-way between the outer and inner edges of the thresholded gradient band. The band is not
    # symmetric about the edge: the frame's smoothing (2 px) and the relief's own blur (1.5 + 1 px) widen its outer
    # side; measured +1.3 to +2.1 px (+0.1 to +2.2 px on seed 6's frame). 3.5 px: the sum of those widths.
    assert np.all(np.abs(hit.radius_px.to_numpy() - rad[k]) < 3.5)
    seeds = detect_beads(img, radius_range_px=s.radius_range_px, polarity=s.polarity, candidates="seeds")
    f_seeds, false_seeds, _, _ = _score(seeds, pos, rad)
    assert not (f_seeds >= 0.9 and false_seeds < 0.05)


def test_filled_candidates_can_be_forced_and_do_not_take_over_filled_beads():
    # candidates="filled" on the relief beads finds them with a hand range; on plain filled bright beads "auto" keeps
    # the intensity seeds (their circles cover the mask), so the radii stay those of the half-level edge (within
    # 0.3 px, the tolerance of test_touching_dark_beads_are_separated's neighbours for clear beads at 300 photons)
    img, pos, rad = _relief_beads(seed=6)
    found, false, _, _ = _score(detect_beads(img, radius_range_px=(22, 40), candidates="filled"), pos, rad)
    assert found >= 0.9 and false < 0.05
    R = 20.0
    grid = np.array([[40.0 + 60 * i, 40.0 + 60 * j] for i in range(5) for j in range(4)])
    rr = R + np.random.default_rng(1).uniform(-2, 2, len(grid))
    plain, _ = render_beads(grid, rr, np.ones(len(grid)), (260, 320), photons=300, seed=2)
    df = detect_beads(plain, radius_range_px=(14, 28), polarity="bright")
    f, fa, hit, k = _score(df, grid, rr)
    assert f == 1.0 and fa == 0.0
    assert np.median(np.abs(hit.radius_px.to_numpy() - rr[k])) < 0.3


@pytest.mark.parametrize("overlap, seed, sizes", [(0.5, 0, (0, 1, 2, 50, 400)), (0.8, 1, (2, 50, 400))])
def test_greedy_one_circle_per_bead_matches_the_pairwise_rule(overlap, seed, sizes):
    # the k-d tree version against the direct rule: in the given order, a circle is dropped when its centre lies
    # within ``overlap`` of the summed radii of an earlier kept one (0.5, the default: the half-sum; 0.8, the
    # Hough and filled-rim paths, which needs pairs up to 1.6 of the largest radius), or inside its disk (the
    # larger radius: for 0.5 that is always the wider rule)
    rng = np.random.default_rng(seed)
    for n in sizes:
        x, y = rng.uniform(0, 300, (2, n))
        r = rng.uniform(5, 20, n)
        d = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
        close = (d <= overlap * (r[:, None] + r[None, :])) | (d <= np.maximum(r[:, None], r[None, :]))
        keep = np.zeros(n, bool)
        for i in range(n):
            keep[i] = not (close[i] & keep).any()
        got = _greedy_one_per_bead(x, y, r) if overlap == 0.5 else _greedy_one_per_bead(x, y, r, overlap)
        assert np.array_equal(got, keep)


@pytest.mark.parametrize("bad", ["watershed", "fill"])
def test_unknown_candidates_still_refused(bad):
    from labkit.errors import ParameterError

    with pytest.raises(ParameterError, match="filled"):
        detect_beads(np.zeros((50, 50)), radius_range_px=(5, 10), candidates=bad)


def _shaded_packing():
    """8 x 8 hexagonal packing of flat bright beads (radius 23-25 px, gaps about 1 px) with 6 dim shaded spheres
    (peak 0.6 of the flat beads' level, falling as sqrt(1 - rho^2) to the background at the edge), blur 1.5 px."""
    import cv2

    R = 24.0
    pitch = 2 * R + 1.0
    pos = np.array([[40 + pitch * (j + 0.5 * (i % 2)), 40 + pitch * np.sqrt(3) / 2 * i] for i in range(8)
                    for j in range(8)])
    rng = np.random.default_rng(3)
    rad = R + rng.uniform(-1, 1, len(pos))
    dim = np.zeros(len(pos), bool)
    dim[[9, 20, 27, 36, 45, 50]] = True
    yy, xx = np.mgrid[:400, :450].astype(float)
    img = np.full(yy.shape, 0.05)
    for (x, y), r, dm in zip(pos, rad, dim, strict=True):
        rho = np.hypot(xx - x, yy - y) / r
        inside = rho < 1
        img[inside] = 0.05 + 0.6 * np.sqrt(1 - rho[inside] ** 2) if dm else 1.0
    img = cv2.GaussianBlur(img.astype(np.float32), (0, 0), 1.5) + rng.normal(0, 0.01, img.shape).astype(np.float32)
    return img, pos, rad, dim


@pytest.mark.parametrize("retry, arcs", [(True, True), (True, False), (False, True), (False, False)])
def test_dim_shaded_beads_are_found_from_larger_radii(monkeypatch, retry, arcs):
    # a dim shaded sphere among bright beads keeps only its centre above the local threshold (half-way between gap
    # and bright beads): its seed's depth is about half its radius and rays from it end before its edge. Two ways
    # find it: the seeds refined again from larger radii (beads._RETRY) and the arc fit of partly seen beads
    # (beads._arc_circles). Measured: both 6 of the 6 dim beads; the retry alone 5 (their radii 2.4-2.6 px short,
    # the half-level of a shaded profile); the arcs alone 6 (2.3-4.1 px short); neither 0 (the test can fail).
    import labkit.measure.beads as beads

    if not retry:
        monkeypatch.setattr(beads, "_RETRY", ())
    if not arcs:
        monkeypatch.setattr(beads, "_ARC_MIN_RAYS", 65)              # more rays than there are: no arc is kept
    img, pos, rad, dim = _shaded_packing()
    d = detect_beads(img, radius_range_px=(16, 34), polarity="bright")
    dist, k = cKDTree(pos).query(d[["x_px", "y_px"]].to_numpy())
    hit = dist < 0.5 * rad[k]                                         # half a radius: on the bead
    found = set(k[hit].tolist())
    assert set(np.flatnonzero(~dim).tolist()) <= found               # every bright bead, with or without
    assert not (~hit).any()                                           # no circle off a bead
    n_dim = sum(i in found for i in np.flatnonzero(dim))
    assert (n_dim >= 5) if (retry or arcs) else (n_dim == 0)


def test_peak_local_max_matches_scikit_image():
    # the seeds' local maxima (cv2.dilate and a k-d tree) against skimage.feature.peak_local_max itself: the same
    # rows in the same order, on smoothed noise rounded to 50 levels (plateaus and ties) and on a distance map of
    # touching disks
    import cv2
    from skimage.feature import peak_local_max

    from labkit.measure.beads import _peak_local_max

    rng = np.random.default_rng(0)
    for md in (2, 3, 6):
        im = np.round(cv2.GaussianBlur(rng.random((80, 90)).astype(np.float32), (0, 0), 2) * 50) / 50
        assert np.array_equal(_peak_local_max(im, md, 0.3),
                              peak_local_max(im, min_distance=md, threshold_abs=0.3, exclude_border=False))
    yy, xx = np.mgrid[:120, :200]
    disks = np.zeros(yy.shape, np.uint8)
    for x in (40, 80, 120, 160):
        disks[np.hypot(xx - x, yy - 60) < 20] = 255
    dt = cv2.distanceTransform(disks, cv2.DIST_L2, 5)
    got = _peak_local_max(dt, 9, 7.5)
    assert np.array_equal(got, peak_local_max(dt, min_distance=9, threshold_abs=7.5, exclude_border=False))
    assert len(got) == 4
    assert len(_peak_local_max(np.zeros((10, 10), np.float32), 2, -1.0)) == 0   # flat: none, as skimage


def test_bright_core_in_a_dark_ring_is_sized_by_the_ring():
    # six sparse colloids as in trackpy's brightfield example: a dark disk of radius 14 px (contrast 0.5, blur 1.5 px)
    # with a bright core (a Gaussian of height 1 and sigma 4.2 px) on a flat background. Their seeds' mask is the ring,
    # so detect_beads takes the filled rims, whose outer edge lies outside the ring; the ring's own edge, refined on
    # the frame, sizes them. Measured without the scale given: the scale 14.7 px, all 6 found, radii 14.50-14.62 px
    # (before the ring's edge was used: 19.4-19.6 px, the filled mask's edge; the test can fail). 1 px: the half-level
    # edge of a profile whose interior is not flat (the core's tail), 0.5-0.9 px out over core widths 0.3-0.4 R
    pos = np.array([[80, 90], [250, 60], [400, 150], [120, 300], [300, 330], [420, 400]], float)
    R = 14.0
    img, _ = render_beads(pos, np.full(len(pos), R), np.full(len(pos), 0.5), (480, 500), polarity="dark",
                          background=1.0, blur_px=1.5, photons=300, seed=1)
    yy, xx = np.mgrid[:480, :500]
    for x, y in pos:
        img += np.exp(-((xx - x) ** 2 + (yy - y) ** 2) / (2 * (0.3 * R) ** 2))
    s = estimate_bead_scale(img)
    d = detect_beads(img, radius_range_px=s.radius_range_px, polarity=s.polarity)
    dist, k = cKDTree(pos).query(d[["x_px", "y_px"]].to_numpy())
    assert len(d) == 6 and len(set(k.tolist())) == 6 and np.all(dist < 0.5)
    assert np.all(np.abs(d.radius_px.to_numpy() - R) < 1.0)
