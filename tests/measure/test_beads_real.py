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


def _a_disk_holds_another_centre(d):
    """True where some detected circle's disk holds another detection's centre (a circle across two beads)."""
    xy, r = d[["x_px", "y_px"]].to_numpy(), d.radius_px.to_numpy()
    dist = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1)) + np.diag(np.full(len(d), np.inf))
    return bool(np.any(dist < r[:, None]))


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


def _eye(name):
    """The hand list of ``tests/measure/data/<name>_eye.csv``: ``x_px``, ``y_px``, ``r_px``, ``cls`` (clear, dim, cut,
    doubtful; how each was counted, and the second, blind rating that made some doubtful, is in the file's header).
    The beads a person counts are the clear and dim ones: those both raters count."""
    import pandas as pd

    return pd.read_csv(Path(__file__).parent / "data" / f"{name}_eye.csv", comment="#")


def _score(d, eye):
    """Listed beads found, by class, and detections on no listed bead.

    A detection is on a listed bead when its centre lies within half the bead's listed radius of the listed centre
    and its radius within 25 % of the listed one (the lists' radii are read to 5-10 %; a circle drawn across two beads
    or fitted to the lit part of one fails either rule); one detection per bead, the nearest, the others false. A
    detection on a cut or doubtful entry is not false, and those entries are not required.
    Returns ``(found, false)``: ``found`` a dict of class -> number found, ``false`` the number of false detections.
    """
    ex, ey, er = (eye[c].to_numpy(float) for c in ("x_px", "y_px", "r_px"))
    best = {}
    for x, y, r in d[["x_px", "y_px", "radius_px"]].to_numpy(float):
        dist = np.hypot(ex - x, ey - y)
        j = int(np.argmin(dist / er))
        if dist[j] < 0.5 * er[j] and abs(r / er[j] - 1) <= 0.25 and (j not in best or dist[j] < best[j]):
            best[j] = dist[j]
    hit = np.zeros(len(eye), bool)
    hit[list(best)] = True
    found = {c: int(hit[eye.cls.to_numpy() == c].sum()) for c in ("clear", "dim", "cut", "doubtful")}
    return found, len(d) - len(best)


@needs_real
@pytest.mark.slow
def test_dense_bright_beads_the_clear_ones():
    # dense_beads_mono.jpg against its hand list (tests/measure/data/dense_beads_mono_eye.csv: 63 clear beads, 13
    # dim ones at the vignetting's edge, 3 cut, 1 doubtful since the second rating). What holds: the clear ones are
    # found, and no circle lies across two beads or in a gap. Measured 2026-12-23: 60 of the 63 clear and 2 of the
    # 14 dim (13 since) found, 1 false of 63 (a circle fitted to the lit right part of the large vignetted bead at
    # (122, 403)); the 3 clear ones missed are that one and
    # two at the bottom border whose lower side is dark.
    _, d = _auto(_frame("dense_beads_mono.jpg"))
    eye = _eye("dense_beads_mono")
    found, false = _score(d, eye)
    assert found["clear"] >= 0.9 * np.sum(eye.cls == "clear")
    assert false < 0.05 * len(d)
    assert not _a_disk_holds_another_centre(d)


@needs_real
@pytest.mark.slow
def test_dense_bright_beads_count():
    # the target on dense_beads_mono.jpg: at least 90 % of the clear and dim beads of the hand list (76 since
    # the second, blind rating of 2026-12-24: 63 clear, 13 dim), fewer than 5 % of the detections false. Measured
    # 2026-12-23: 62 found (60 clear, 2 dim), 1 false of 63: the dim beads at the vignetting's edge had no seed
    # (the seeds' mask ends at the lit field) and every edge fit found the lit cap's inner edge. With the dim-edge
    # pass (labkit.measure._dimedge, 2026-12-24): 71 of the 76 (62 clear, 9 dim; 93 %), 2 false of 73 (2.7 %):
    # the circle on the lit part of the large bead at (122, 403), 26 % small, and one 0.61 of its radius off the dim
    # bead (60, 745) (the second rater put that bead's centre 22 px from the listed one, toward this circle).
    # Without the pass (dim_edge=False) this fails.
    _, d = _auto(_frame("dense_beads_mono.jpg"))
    eye = _eye("dense_beads_mono")
    found, false = _score(d, eye)
    assert found["clear"] + found["dim"] >= 0.9 * np.sum(eye.cls.isin(["clear", "dim"]))
    assert false < 0.05 * len(d)


@needs_real
@pytest.mark.slow
def test_polydisperse_bright_beads_count():
    # the target on dense_beads_poly.jpg against its hand list (tests/measure/data/dense_beads_poly_eye.csv):
    # at least 90 % of the beads a person counts found, fewer than 5 % of the detections false. The list's first
    # rating had 139 clear beads of radius 13-90 px and 11 dim (and 9 cut); a second, blind rating (2026-12-24, the
    # file's header) did not count 9 of them (now doubtful, neither required nor false), moved two centres and
    # added one doubtful bead: 141 beads both raters count (134 clear, 7 dim). The earlier count of "about 180" was a
    # rough whole-frame estimate.
    # Measured against the first rating: 2026-12-23, 118 found (117 clear, 1 dim), 6 false of 125; with the seeds'
    # second pass (`_more_seeds`) 128, 6 false of 135; 2026-12-24, with a seed's refined centre allowed off by more
    # than half its depth where the seed's disk lies inside the refined circle, 129 (127 clear, 2 dim), 6 false of
    # 136 (86 %). Against the 141 both count (2026-12-24, OpenCV 5.1, scikit-image 0.26): 128 (127 clear, 1 dim), 91
    # %, and 3 false of 136 (2.2 %): across two small beads and a gap at (290, 861), one 17 px larger than the dim
    # bead at (1350, 370) at (1324, 363), one in a gap at (773, 90). Of the first rating's false ones, two were on
    # beads whose listed centres were off (now moved: (989, 74), (1221, 344)) and one on the small bead deeper in
    # the pile at (1077, 358), which the second rater counts. With the dim-edge pass (2026-12-24): 130 (128 clear,
    # 2 dim; 92 %), 5 false of 143 (3.5 %); of its 7 circles 2 are on listed beads, 3 on beads the third batch's
    # rater counts (doubtful, header), 2 false: (1354, 1058), "no", and (1213, 97), "doubtful". Library versions
    # have moved this photo's count by up to 7 circles (the test below).
    _, d = _auto(_frame("dense_beads_poly.jpg"))
    eye = _eye("dense_beads_poly")
    found, false = _score(d, eye)
    assert found["clear"] + found["dim"] >= 0.9 * np.sum(eye.cls.isin(["clear", "dim"]))
    assert false < 0.05 * len(d)


@needs_real
@pytest.mark.slow
def test_polydisperse_bright_beads_range_reaches_the_small_ones():
    # what holds on dense_beads_poly.jpg: the smallest beads (radius 13-20 px in the hand list) lie inside the
    # measured range; most of the clear beads of the hand list are found, fewer than 5 % of the detections are false,
    # and no circle's disk holds another's centre. Measured 2026-12-23: 117 of the 139 clear ones, 6 false of 125; with
    # the seeds' second pass 126, 6 false of 135; 2026-12-24, with off-centre seeds whose disk lies inside their
    # circle, 127, 6 false of 136; against the second rating's list (134 clear), 127, 3 false of 136.
    # At least 119: 126 less the 7 circles the count moved by between library versions (OpenCV 4 and scikit-image
    # 0.25 to OpenCV 5.1 and scikit-image 0.26, nothing pinned); above the 117 before the second pass, so losing the
    # pass fails here.
    s, d = _auto(_frame("dense_beads_poly.jpg"))
    found, false = _score(d, _eye("dense_beads_poly"))
    assert s.radius_range_px[0] < 20
    assert found["clear"] >= 119
    assert false < 0.05 * len(d)
    assert not _a_disk_holds_another_centre(d)


def _hits(d, eye_xy, tol_px, margin_px, shape):
    """Eye-listed beads found (a detection within ``tol_px``) and detections on no listed bead, counting only
    detections whose centre lies at least ``margin_px`` inside the frame (as the listed beads do)."""
    h, w = shape
    d = d[(d.x_px >= margin_px) & (d.x_px < w - margin_px) & (d.y_px >= margin_px) & (d.y_px < h - margin_px)]
    xy = d[["x_px", "y_px"]].to_numpy()
    dist = np.hypot(*(xy[:, None, :] - np.asarray(eye_xy, float)[None]).transpose(2, 0, 1)).reshape(len(xy), -1)
    found = int(np.sum(dist.min(axis=0, initial=np.inf) < tol_px))
    off = int(np.sum(dist.min(axis=1, initial=np.inf) >= tol_px))
    return found, off, len(d)


# Microgels, counted by eye on the overlays (docs/figures/beads_microgels_*.png, 720 px wide) and on crops of the
# frame at full size: the centres below (x, y in px of the frame, read to about 5 px) of the beads whose centre lies
# at least half a radius inside the frame. A bead cut by the border leaves only an arc, and whether its centre (and
# so half of it) is in view cannot be told by eye; the code's centre for those lies within 10 px of the border either
# way. The earlier whole-frame counts ("about 14", "about 30") include them.
MG0501 = [(220, 150), (260, 410), (525, 500), (780, 505), (285, 685), (745, 780), (970, 890), (1005, 250),
          (1120, 445), (205, 925)]      # 10 beads of radius about 120 px (by a profile across one: 120 px)
MG0130 = [(115, 100), (525, 125), (740, 55), (775, 260), (980, 295), (260, 355), (535, 330), (140, 480), (640, 500),
          (845, 515), (1085, 480), (410, 605), (900, 650), (180, 745), (695, 740), (1120, 745), (870, 845), (505, 915),
          (710, 950)]   # 19 of radius about 70 px; not listed: a speckled disc without a rim at (300, 870) and a
#                         diffuse light patch at (930, 750), neither a microgel's rim


@needs_real
@pytest.mark.slow
def test_microgels_scale():
    # microgels_20240501: about 14 large microgels (radius 115-130 px by eye), 10 of them whole. What
    # holds: the scale (measured 135 px) and at least 8 of them found (measured 9-11, with 2 large
    # false circles in the empty background; 10, none false, since the filled rims are used).
    s, d = _auto(_frame("microgels_20240501_153509_01.tif"))
    assert 100 < s.radius_px < 150
    assert len(d) >= 8


@needs_real
@pytest.mark.slow
def test_brightfield_microgels_found_by_their_rims():
    # microgels_20240501, the 10 listed beads (MG0501): at least 90 % found and fewer than 5 % of the detections
    # (centres half a radius inside the frame) on no listed bead. Measured: 9 of 10 (the one at the bottom border,
    # its rim open there, is missed), none off; the radii 109-126 px (a profile across (780, 505): 120 px).
    img = _frame("microgels_20240501_153509_01.tif")
    _, d = _auto(img)
    found, off, n = _hits(d, MG0501, 0.5 * 120, 60, img.shape)      # tolerance: half a radius, as for the beads above
    assert found >= 0.9 * len(MG0501)
    assert off < 0.05 * n
    assert 100 < np.median(d.radius_px) < 135                        # 115-130 by eye


@needs_real
@pytest.mark.slow
def test_phase_contrast_microgels_count():
    # microgels_20240130: about 30 phase-contrast microgels (radius about 70 px) on an uneven background; the 19 of
    # MG0130. Measured: 2-3 found before (scale 79 px); with the filled rims 18 of 19, and 1 of the 19 detections
    # half a radius inside the frame on the light patch at (930, 750), 25 circles in the frame. Since circles of the
    # filled rims that overlap a neighbour by more than a fifth of their summed radii are dropped (the one with fewer
    # edge rays): 18 of 19, none off, 24 in the frame (the light patch's circle, which overlapped the microgel
    # beside it, is gone).
    img = _frame("microgels_20240130_102159_01.tif")
    _, d = _auto(img)
    found, off, n = _hits(d, MG0130, 0.5 * 75, 40, img.shape)
    assert found >= 0.9 * len(MG0130) and off < 0.05 * n


@needs_real
@pytest.mark.slow
def test_phase_contrast_microgels_found_by_their_rims():
    # what holds on microgels_20240130 (see the count above): at least 17 of the 19 listed (measured 18), at
    # most one detection off them (measured 1, the light patch, before the overlap rule; 0 since), radii 60-80 px
    # (a profile across (695, 740): the rim at 68-71 px from the centre; measured there 69.5)
    img = _frame("microgels_20240130_102159_01.tif")
    _, d = _auto(img)
    found, off, _ = _hits(d, MG0130, 0.5 * 75, 40, img.shape)
    assert found >= 17 and off <= 1
    assert 60 < np.median(d.radius_px) < 80


# The disc video, frame 0, counted by eye on crops enlarged 2-3 times with a 50 px grid: the centres (x, y in px, to
# about 5 px) of the 72 discs whose centre is in the frame, 66 whole and 6 cut by the tray's left wall (x under 215; the
# last two, at (192, 430) and (188, 530), mostly hidden under it). The circles of `detect_beads` with the hand range
# 40-70 px that lie on a disc were checked one by one on the crops, and the discs they missed placed by their rims.
DISCS0 = [(439, 86), (738, 91), (538, 93), (197, 97), (840, 100), (644, 122), (942, 123), (281, 155), (773, 175),
          (391, 176), (873, 193), (1028, 194), (502, 199), (603, 224), (198, 225), (952, 236), (707, 253), (307, 257),
          (813, 276), (416, 285), (521, 307), (1021, 312), (627, 331), (209, 336), (338, 345), (728, 361), (836, 382),
          (451, 389), (930, 404), (556, 412), (275, 413), (1026, 416), (362, 440), (677, 453), (852, 479), (481, 496),
          (1019, 505), (291, 512), (588, 513), (764, 515), (388, 527), (846, 567), (673, 574), (930, 590), (1014,
          592), (539, 599), (244, 611), (444, 612), (340, 598), (797, 650), (696, 679), (588, 681), (896, 682), (995,
          684), (310, 692), (492, 695), (408, 703), (206, 711), (750, 765), (547, 768), (643, 770), (844, 773), (455,
          776), (360, 777), (1015, 779), (274, 781), (1036, 97), (912, 307), (932, 503), (930, 775), (192, 430), (188,
          530)]


@needs_real
@pytest.mark.slow
def test_disc_video_count_without_a_range():
    # particletracker_discs.mp4 frame 0: the 72 discs of DISCS0 (radius about 45-63 px). Before the ring seeds
    # (Hough's candidates alone on this path): scale 62 px, range 46-74 px, 58 circles, 55 of the 72 found, 3 on the
    # frame's hardware. With the peaks of the distance to the rims as the candidates where a Hough candidate agrees
    # (`_ring_beads`), Hough's circles only where no seed's circle is, and circles touching no other dropped: 69
    # circles, 69 of the 72 found (missed: the whole disc at (275, 413), which has no Hough candidate within 25 px,
    # and the two mostly under the tray's wall), none off, none holding another's centre.
    img = _frame("particletracker_discs.mp4")
    _, d = _auto(img)
    found, off, n = _hits(d, DISCS0, 30, 0, img.shape)               # 30 px: half a radius
    assert found >= 0.9 * len(DISCS0) and off < 0.05 * n
    assert not _a_disk_holds_another_centre(d)


HYDROGEL = Path(os.environ.get("LABKIT_HYDROGEL", "/nonexistent"))


@pytest.mark.slow
@pytest.mark.skipif(not HYDROGEL.is_file(), reason="set LABKIT_HYDROGEL to particletracker's testdata/hydrogel.mp4")
def test_hydrogel_video_found_and_tracked_without_a_range():
    # the dense monolayer of swelling hydrogel beads: particletracker's testdata/hydrogel.mp4
    # (github.com/MikeSmithLabTeam/particletracker, MIT; 1280 x 720, 50 frames; not shipped here), about 640 dark
    # beads with soft edges, which barely move. The issue: 62-210 circles a frame, most across two or three beads,
    # no bead fitted. Frame 0 against the rater's two crops (tests/measure/data/hydrogel_frame0_eye.csv, 75 and 68
    # beads): measured 74 of 75 and 68 of 68 found, 2 of 76 and 1 of 69 detections in the crops on no listed bead
    # (their centres on the crops' borders, x = 500.0, 754.8, 900.4), 635 in the frame, none holding another's
    # centre; the beads 1.375 times as wide as tall (said in a warning). The 50 frames: 631-643 circles a frame,
    # 655 tracks kept, 616 from the first frame to the last (150 of them missing a frame), median radius 12.9 px on
    # frame 0 and 13.7 px on frame 49 (the beads swell; the video ends before they stop: no good fit)
    import pandas as pd

    import labkit

    eye = pd.read_csv(Path(__file__).parent / "data" / "hydrogel_frame0_eye.csv", comment="#")
    res = labkit.size_beads(HYDROGEL, pixel_size_um=1.0, interval_s=1.0)
    det = res.detections
    f0 = det[det.frame == 0]
    for crop, (x0, y0) in (("A", (500, 200)), ("B", (900, 400))):
        e = eye[eye.crop == crop]
        inside = f0[(f0.x_px >= x0) & (f0.x_px < x0 + 256) & (f0.y_px >= y0) & (f0.y_px < y0 + 256)]
        found, off, _ = _hits(inside, e[["x_px", "y_px"]].to_numpy(), 6.5, 0, (720, 1280))   # half a radius
        assert found >= 0.9 * len(e) and off < 0.05 * len(inside)
    assert not _a_disk_holds_another_centre(f0)
    assert 1.3 < res.summary["bead_aspect"] < 1.45
    assert any("times as wide as tall" in w for w in res.summary["warnings"])
    n = det.frame.nunique()
    g = det.groupby("particle")
    per_frame = det.groupby("frame").size()
    assert per_frame.min() >= 0.9 * 643                                          # 643: the most measured a frame
    assert ((g.frame.min() == 0) & (g.frame.max() == n - 1)).sum() >= 0.9 * per_frame.median()   # measured 0.97


TRACKPY_BF = Path(os.environ.get("LABKIT_TRACKPY_BF", "/nonexistent"))


@pytest.mark.slow
@pytest.mark.skipif(not TRACKPY_BF.is_dir(), reason="set LABKIT_TRACKPY_BF to trackpy-examples/sample_data/brightfield")
def test_trackpy_brightfield_colloids_tracked_without_a_range():
    # trackpy's brightfield example (github.com/soft-matter/trackpy-examples, sample_data/brightfield, 50 frames of
    # 500 x 500 px; not shipped here, BSD-3): five colloids, each a bright core in a dark ring, on a flat grey
    # background, all five in view throughout (by eye on frames 0, 25 and 49); the dark ring's outer edge about 11 px
    # from the centre (a profile across the one at (295, 128), and the overlay enlarged 8 times). The issue: 22-32
    # detections a frame, about 20 on empty background, 2 real particles missed, no track spanning the video.
    # Measured: the scale 10.4 px, range 8.9-12.1 px; 5 detections in 49 frames and 4 in one; 7 tracks, the 5 kept
    # run from the first frame to the last, one with a frame missed; radii 10.9-11.6 px (track medians), steady to
    # 0.06-0.12 px (std; 0.50 for the one with a frame at 14.9 px, the filled rim's outer edge); no warning but that
    # the scale rests on 1 bead of its best trial (since 2026-12-24: true here, and said)
    import cv2

    import labkit

    frames = np.stack([cv2.imread(str(f), cv2.IMREAD_GRAYSCALE) for f in sorted(TRACKPY_BF.glob("*.png"))])
    res = labkit.size_beads(frames, pixel_size_um=1.0, interval_s=1.0)
    det = res.detections
    assert res.summary["n_beads"] == 5 and all("rests on" in w for w in res.summary["warnings"])
    g = det.groupby("particle")
    assert (g.frame.min() == 0).all() and (g.frame.max() == len(frames) - 1).all()
    assert (g.frame.nunique() >= len(frames) - 2).all()
    q25, q75 = g.radius_px.quantile(0.25), g.radius_px.quantile(0.75)
    assert ((q75 - q25) < 0.3).all()                                  # one radius a track (robust spread)
    assert g.radius_px.median().between(10, 12.5).all()               # the dark ring's outer edge, about 11 px


@needs_real
@pytest.mark.slow
@pytest.mark.parametrize("polarity", ["bright", "dark"])
def test_disc_video_every_tenth_frame_either_polarity_runs(polarity):
    # a crash found on frame 30 with polarity "dark" (the arc fit's consensus circle kept no inlier after its
    # refit): every 10th frame, either polarity, a table of circles on the discs' scale
    from labkit.io import open_stack

    st = open_stack(REAL / "particletracker_discs.mp4", pixel_size_um=1.0, interval_s=1.0)
    for i in range(0, len(st), 10):
        d = detect_beads(st[i], radius_range_px=(45.6, 74.3), polarity=polarity)
        assert 30 <= len(d) <= 80 and d.radius_px.between(0.7 * 45.6, 1.3 * 74.3).all()


@needs_real
@pytest.mark.slow
def test_disc_video_tracked_without_a_range():
    # size_beads on the first 10 frames of the disc video, no range (about 70 discs in view throughout, the 72 of
    # DISCS0 on frame 0). The last frame's scale reads the discs' dark interiors (dark, 47.5 px, its range extended to
    # 6.8 px by the seeds), the first frame's their bright rims (61.7 px): the union of the two ranges gave 272-359
    # circles on 8 of the 10 frames (a test that can fail). With the scales of frames 0, 2, 4, 6 and 9, the
    # majority's (bright, 45.4-74.3 px): 64-71 circles a frame, 73 tracks, 60 of them over all 10 frames, the
    # median within-track radius std 0.47 px (with the hand range 40-70 px and Hough alone, test_beads.py: 52)
    import labkit
    from labkit.io import open_stack

    st = open_stack(REAL / "particletracker_discs.mp4", pixel_size_um=1.0, interval_s=1.0)
    res = labkit.size_beads(np.stack([st[i] for i in range(10)]), pixel_size_um=1.0, interval_s=1.0)
    det = res.detections
    counts = det.groupby("frame").size()
    assert counts.between(0.9 * 70, 80).all()
    g = det.groupby("particle")
    assert (g.frame.nunique() == 10).sum() >= 50
    assert g.radius_px.std().median() < 1.0
    assert res.summary["radius_range_um"][0] > 30


@pytest.fixture(scope="module")
def disc_video_60():
    """`labkit.size_beads` on the 60 frames of the disc video, no range (about 50 s): ``(result, n_frames, last)``."""
    import labkit
    from labkit.io import open_stack

    st = open_stack(REAL / "particletracker_discs.mp4", pixel_size_um=1.0, interval_s=1.0)
    frames = np.stack([st[i] for i in range(len(st))])
    return labkit.size_beads(frames, pixel_size_um=1.0, interval_s=1.0), len(frames), frames[-1]


@needs_real
@pytest.mark.slow
def test_disc_video_tracked_over_all_60_frames(disc_video_60):
    # size_beads on all 60 frames of the disc video, no range (the discs stay in view and barely move; from about
    # frame 30 glare stripes cross them). The range is the majority's of five frames (dark, 34.1-60.9 px; the rings'
    # path tries both polarities and reads the bright rims on every frame either way). Before (each frame choosing
    # its own path, ring seeds never tried as partly seen rings): frame 57 took Hough's candidates alone, 19 circles
    # kept (median radius 50 px, the interiors) against 44-46 on frames 54-59, which capped the tracks over all 60
    # frames at 14; 40 ran first to last frame; DISCS0 found on frame 59: 43, 1 off; median within-track radius std
    # 1.51 px. Then (frame 0's path, the rings', on every frame; failed ring seeds tried as arcs): 50-72 circles a
    # frame, DISCS0 found on frames 30, 45 and 59: 63, 55 and 51 (2, 1 and 1 off), 33 tracks over all 60 frames, 49
    # first to last, median within-track radius std 1.20 px. Measured now (each arc ray offers its three steepest
    # descents, so a glare band's edges hide only the rays it covers; a ring's accepted circle off its arc's
    # consensus circle on more rays is replaced by it): 54-73 circles a frame, DISCS0 found on frames 30, 45 and 59:
    # 64, 62 and 57 (2, 1 and 1 off), 78 tracks kept, 37 over all 60 frames, 54 first to last, median within-track
    # radius std 1.06 px. Measured now (track-guided recovery, `recover_missed`: each kept track's missed frames
    # searched at its prediction, two rounds of recovery and linking): 62-74 circles a frame, 317 rows recovered,
    # DISCS0 found on frame 59: 61 (1 off), 74 tracks kept, 57 over all 60 frames, 62 first to last, median
    # within-track radius std 1.07 px. Measured now (where neither edge path passes, the disc's patch from its
    # track's nearest frame found, matched about that frame's circle moved by the track's motion, `_template_at`):
    # 72-74 circles a frame, 536 rows recovered, DISCS0 found on frame 59: 70 (2 off, the tray's hardware below
    # the discs), 74 tracks kept, 72 over all 60 frames (70 of DISCS0's discs and 2 tracks on the hardware), 72
    # first to last, median within-track radius std 1.07 px. The bounds lie between the last two runs
    res, n, last = disc_video_60
    det = res.detections
    counts = det.groupby("frame").size().reindex(range(n), fill_value=0)
    assert counts.between(45, 80).all()                              # 45: 0.9 of the fewest measured before (50)
    f59, off59, n59 = _hits(det[det.frame == n - 1], DISCS0, 30, 0, last.shape)   # 30 px: half a radius
    assert f59 >= 65 and off59 < 0.05 * n59                          # 65: between 61 (before) and 70
    g = det.groupby("particle")
    assert (g.frame.nunique() == n).sum() >= 64                      # 64: between 57 (before) and 72
    assert ((g.frame.min() == 0) & (g.frame.max() == n - 1)).sum() >= 67   # between 62 (before) and 72
    assert g.radius_px.std().median() < 1.13                         # between 1.06 (before) and 1.20 (earlier)
    assert det.recovered.sum() == res.summary["n_recovered"] > 0
    assert det.patch.sum() == res.summary["n_patch"] > 0 and (det.recovered & det.partial)[det.patch].all()


@needs_real
@pytest.mark.slow
def test_disc_video_most_discs_tracked_over_the_whole_video(disc_video_60):
    # the target: the discs stay in view (they barely move), so tracks should span the video: at least 90 %
    # of the 72 discs of frame 0's list (DISCS0) tracked over all 60 frames. Measured 2026-12-23: 33, then 37,
    # then 57 (track-guided recovery), then 72 (the recovery's patches, `_template_at`). The count is over all
    # tracks, and 2 of the 72 lie on the tray's hardware below the discs, so DISCS0's own discs are counted too:
    # 70 of the 72 tracked over all 60 frames (a frame-0 circle within 30 px, half a radius, on a full track)
    res, n, _ = disc_video_60
    det = res.detections
    g = det.groupby("particle")
    full = g.frame.nunique() == n
    assert full.sum() >= 0.9 * len(DISCS0)
    f0 = det[det.frame == 0]
    xy = np.array(DISCS0, float)
    d = np.hypot(f0.x_px.to_numpy()[:, None] - xy[:, 0], f0.y_px.to_numpy()[:, None] - xy[:, 1])
    on_full = full.reindex(f0.particle).to_numpy()[d.argmin(axis=0)] & (d.min(axis=0) < 30)
    assert on_full.sum() >= 0.9 * len(DISCS0)


@needs_real
def test_a_photo_without_beads_is_not_passed_off_silently():
    # found in review: on the crack photo (no beads), the measured range was widened to the refined radii of its
    # circles, which silenced the only warning (the median radius outside the range); widening now warns itself
    import labkit

    img = _frame("crackenpy_slag_crack.png")
    res = labkit.size_beads(img[None], pixel_size_um=1.0, interval_s=1.0)
    assert res.summary["radius_range_widened"]
    assert any("widened" in w for w in res.summary["warnings"])
