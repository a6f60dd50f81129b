"""Bead sizing without a hand-set radius range on the real images of ``../shared/real_data`` (issue 15).

No ground truth: each test states what a person sees in the image (counted by eye on the image and
on the overlays in docs/beads.md) and checks the detections against it. The issue's target is at
least 90 % of the counted beads found and fewer than 5 % of the detections not beads. Where the
code does not meet it yet the test is marked ``xfail(strict=True)`` with what it measures, so it
turns into a failure (to be unmarked) the day it passes.
"""

import os
from pathlib import Path

import numpy as np
import pytest

from labkit.measure.beads import detect_beads
from labkit.measure.beadscale import estimate_bead_scale

REAL = next((p for p in (Path(os.environ.get("LABKIT_REAL_DATA", "/nonexistent")),
                         Path(__file__).resolve().parents[3] / "shared" / "real_data",
                         Path("/work/shared/real_data")) if p.is_dir()), Path("/nonexistent"))
needs_real = pytest.mark.skipif(not REAL.is_dir(), reason="../shared/real_data is not on this machine")


def _frame(name, i=0):
    from labkit.io import open_stack

    return open_stack(REAL / name, pixel_size_um=1.0, interval_s=1.0)[i]


def _auto(img):
    s = estimate_bead_scale(img)
    return s, detect_beads(img, radius_range_px=s.radius_range_px, polarity=s.polarity)


@needs_real
def test_sparse_fluorescent_beads():
    # fluorescent_beads_sparse.bmp (376 x 492): counted by eye on the frame enlarged twice, 97 beads
    # with their centre in the frame (6 of them cut by the border, 3 saturated white ones in clusters
    # on the left). Radius about 5-6 px (12 px across). Measured: scale 5.4 px, bright, 95 found (seeds;
    # 90-91 with Hough alone), every circle on a bead in the overlay.
    s, d = _auto(_frame("fluorescent_beads_sparse.bmp"))
    assert s.polarity == "bright" and 4 < s.radius_px < 7
    assert 0.9 * 97 <= len(d) <= 97 / 0.95                         # >= 90 % found, < 5 % extra
    assert 4 < np.median(d.radius_px) < 7


@needs_real
@pytest.mark.slow
def test_dense_fluorescent_beads_in_a_counted_window():
    # fluorescent_beads_dense.png (1032 x 1384, about 700 beads: too many to count whole). Counted by
    # eye in the window x 500-900, y 300-600 px, enlarged twice: 46 beads with the centre inside and 6
    # cut by the window's edge. Measured: scale 5.4 px, 722 beads in the frame, 47 in the window, all
    # 46 circled.
    s, d = _auto(_frame("fluorescent_beads_dense.png"))
    assert s.polarity == "bright" and 4 < s.radius_px < 8
    win = d[(d.x_px >= 500) & (d.x_px < 900) & (d.y_px >= 300) & (d.y_px < 600)]
    assert 0.9 * 46 <= len(win) <= (46 + 6) / 0.95                 # the cut ones may have their centre inside
    assert 600 <= len(d) <= 900


@needs_real
@pytest.mark.slow
def test_dense_bright_beads_scale_and_polarity():
    # dense_beads_mono.jpg: touching bright beads on dark, vignetted; beads 120-170 px across (r 60-85)
    # by eye. What holds now: the scale (72 px) and the polarity (bright: the gaps are not sized).
    s, d = _auto(_frame("dense_beads_mono.jpg"))
    assert s.polarity == "bright" and 55 < s.radius_px < 90
    assert 55 < np.median(d.radius_px) < 90


@needs_real
@pytest.mark.slow
def test_dense_bright_beads_in_the_lit_centre():
    # dense_beads_mono.jpg, counted by eye on the overlay (docs/figures/beads_dense_beads_mono.png) and on
    # the frame with a 0.4 gamma: 61 beads in the lit disc, every one circled; the others are dim and cut
    # by the vignetting's edge. Measured 63 circles (2 more on half-lit beads at the rim), none
    # across two beads, none in a gap (the distance-transform seeds; Hough alone found 50, a few in gaps).
    _, d = _auto(_frame("dense_beads_mono.jpg"))
    assert 0.9 * 61 <= len(d) <= 61 / 0.95 + 2                     # + 2: the half-lit ones
    # no circle across two beads: no circle's disk holds another's centre
    xy, r = d[["x_px", "y_px"]].to_numpy(), d.radius_px.to_numpy()
    dist = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1)) + np.diag(np.full(len(d), np.inf))
    assert not np.any(dist < r[:, None])


@needs_real
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="issue 15 not met: 63 of about 90 beads found (the dim ones at the vignetted "
                   "rim are missed; docs/beads.md)")
def test_dense_bright_beads_count():
    # counted by eye on the frame: about 90 beads fully or mostly visible (75 in the lit centre, 15 dim
    # ones at the vignetted rim; on the overlay with the seeds 61 in the lit disc, the rest dim and cut by
    # the vignetting). Measured 63 (range 52-98 px, distance-transform seeds); 50 with Hough alone.
    _, d = _auto(_frame("dense_beads_mono.jpg"))
    assert 0.9 * 90 <= len(d) <= 90 / 0.95


@needs_real
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="issue 15 not met: polydisperse beads, 79 of about 180 circled, about 5 "
                   "straddling (the small beads lie outside the measured range)")
def test_polydisperse_bright_beads_count():
    # dense_beads_poly.jpg: about 180 beads of radius 15-90 px by eye (many small ones in the gaps).
    # Measured: scale 63 px, range 43-98 px (the small beads are outside it), 79 circles with the
    # distance-transform seeds, about 5 of them across several beads by eye (Hough alone: 45, about 15 across).
    _, d = _auto(_frame("dense_beads_poly.jpg"))
    assert 0.9 * 180 <= len(d) <= 180 / 0.95


@needs_real
@pytest.mark.slow
def test_microgels_scale():
    # microgels_20240501: about 14 large microgels (radius 115-130 px by eye), 10 of them whole. What
    # holds: the scale (measured 135 px) and at least 8 of them found (measured 9-11, with 2 large
    # false circles in the empty background).
    s, d = _auto(_frame("microgels_20240501_153509_01.tif"))
    assert 100 < s.radius_px < 150
    assert len(d) >= 8


@needs_real
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="issue 15 not met: 2-3 of about 30 phase-contrast microgels found")
def test_phase_contrast_microgels_count():
    # microgels_20240130: about 30 phase-contrast microgels (radius about 65 px) on an uneven
    # background, 27 of them at least half in view (by eye). Measured: scale 79 px, 2-3 found.
    _, d = _auto(_frame("microgels_20240130_102159_01.tif"))
    assert len(d) >= 0.9 * 27


@needs_real
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="issue 15 not met: 58 circles, about 13 off or across two discs")
def test_disc_video_count_without_a_range():
    # particletracker_discs.mp4 frame 0: about 70 ring-shaped discs (radius about 60 px,
    # partial ones at the left edge included; by eye on frame 0). Measured: scale 62 px, range 46-74 px,
    # 58 circles, about 13 of them off a disc or across two, 3 on the frame's hardware (with the hand
    # range 40-70 px: 64-70, tests/measure/test_beads.py).
    _, d = _auto(_frame("particletracker_discs.mp4"))
    assert 0.9 * 70 <= len(d) <= 70 / 0.95
