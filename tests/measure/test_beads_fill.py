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


def test_greedy_one_circle_per_bead_matches_the_pairwise_rule():
    # the k-d tree version against the direct rule: in the given order, a circle is dropped when its centre lies
    # within the half-sum of radii of an earlier kept one
    rng = np.random.default_rng(0)
    for n in (0, 1, 2, 50, 400):
        x, y = rng.uniform(0, 300, (2, n))
        r = rng.uniform(5, 20, n)
        close = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :]) <= 0.5 * (r[:, None] + r[None, :])
        keep = np.zeros(n, bool)
        for i in range(n):
            keep[i] = not (close[i] & keep).any()
        assert np.array_equal(_greedy_one_per_bead(x, y, r), keep)


@pytest.mark.parametrize("bad", ["watershed", "fill"])
def test_unknown_candidates_still_refused(bad):
    from labkit.errors import ParameterError

    with pytest.raises(ParameterError, match="filled"):
        detect_beads(np.zeros((50, 50)), radius_range_px=(5, 10), candidates=bad)
