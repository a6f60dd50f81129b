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
    # on the left). Radius about 5-6 px (12 px across). Measured: scale 5.4 px, bright, 90-91 found,
    # every circle on a bead in the overlay.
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
@pytest.mark.xfail(strict=True, reason="issue 15 not met: 50 of about 90 beads found (docs/beads.md)")
def test_dense_bright_beads_count():
    # counted by eye on the frame: about 90 beads fully or mostly visible (75 in the lit centre, 15 dim
    # ones at the vignetted rim). Measured 50 (range 52-98 px), a few circles in gaps; 40-65 with other
    # Hough shrinks and range widenings.
    _, d = _auto(_frame("dense_beads_mono.jpg"))
    assert 0.9 * 90 <= len(d) <= 90 / 0.95


@needs_real
@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="issue 15 not met: polydisperse beads, 45 circles, a third straddling")
def test_polydisperse_bright_beads_count():
    # dense_beads_poly.jpg: about 180 beads of radius 15-90 px by eye (many small ones in the gaps).
    # Measured: scale 63 px, range 43-98 px (the small beads are outside it), 45 circles, about 15 of
    # them drawn across several beads.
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
