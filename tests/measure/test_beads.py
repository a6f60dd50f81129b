"""Rings, radius-range warnings and the real images of ``../shared/real_data`` (labkit.measure.beads)."""

import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.spatial import cKDTree

from labkit.measure.beads import (
    detect_beads,
    hough_candidates,
    noise_sigma,
    radius_range_warnings,
    refine_circles,
    separation_seeds,
    track_beads,
)
from labkit.synth import render_beads

# ../shared/real_data beside the clone (or $LABKIT_REAL_DATA): not in the repository
REAL = next((p for p in (Path(os.environ.get("LABKIT_REAL_DATA", "/nonexistent")),
                         Path(__file__).resolve().parents[3] / "shared" / "real_data",
                         Path("/work/shared/real_data")) if p.is_dir()), Path("/nonexistent"))


def _ring_patch(rim_px, photons, seed=1):
    """6 x 5 hexagonal patch of touching rings (radius 38.4-40 px, gaps 0-3 px), as in the note."""
    rng = np.random.default_rng(seed)
    R = 40.0
    pos = np.array([[80 + 2 * R * j + (R if i % 2 else 0), 80 + np.sqrt(3) * R * i]
                    for i in range(6) for j in range(5)])
    pos = pos + rng.normal(0, 0.3, pos.shape)
    rad = R * (1 + rng.uniform(-0.04, 0.0, len(pos)))
    img, _ = render_beads(pos, rad, np.ones(len(pos)), (560, 560), rim_px=rim_px, interior=0.35, photons=photons,
                          blur_px=1.5, background=0.05, seed=seed)
    return img, pos, rad


@pytest.mark.parametrize("rim_px", [6.0, 12.0])
def test_isolated_clean_ring_is_sized_by_its_outer_edge(rim_px):
    # measured -0.009 px (6 px rim) and 0.012 px (12 px rim); 0.05 px is the clean-image target.
    # The half-level of the interior plateau lies 1.7 px outside (the rim is brighter than the interior).
    R = 40.3
    img, _ = render_beads(np.array([[100.2, 100.7]]), np.array([R]), np.ones(1), (240, 240), rim_px=rim_px,
                          interior=0.35, photons=0, read_noise=0, blur_px=1.5, background=0.05)
    cand = hough_candidates(img, 30, 50)[:1]
    out, _ = refine_circles(img, cand)                               # edge="auto" must pick the rim
    assert out[0, 5] == 1
    assert abs(out[0, 2] - R) < 0.05
    assert np.hypot(out[0, 0] - 100.2, out[0, 1] - 100.7) < 0.05
    plateau, _ = refine_circles(img, cand, edge="plateau")
    assert plateau[0, 2] - R > 1.0


@pytest.mark.parametrize("rim_px", [6.0, 12.0])
def test_touching_noisy_rings(rim_px):
    # measured median |error| 0.13 px (6 px rim) and 0.17 px (12 px rim) at 300 photons; 0.25 allowed.
    # With a 12 px rim 2-3 of the 30 beads (seeds 1-3) get a wrong circle, 10-14 px off, edge rms
    # 1.7-4.4 px against 0.2 px for the others: allowed here, reported in the note.
    # Rays towards a contact see only a shallow dip between two rims: those whose outer flank does not
    # fall by three quarters of the rim height are dropped (a quarter gave -0.27 px, in the note).
    img, pos, rad = _ring_patch(rim_px, photons=300)
    df = detect_beads(img, radius_range_px=(30, 50))
    d, k = cKDTree(pos).query(df[["x_px", "y_px"]].to_numpy())
    near = d < 1.0
    assert len(df) <= len(pos) and near.sum() >= len(pos) - (0 if rim_px < 10 else 3)
    assert df.rim.all()
    assert np.median(np.abs(df.radius_px[near] - rad[k[near]])) < 0.25


def test_radius_range_warnings():
    # beads of radius 40 px: a range of 15-30 px gives refined radii outside it; the right range gives
    # no warning. (Not caught: 10-25 px, where 60 small circles sit inside the 30 beads; see the note.)
    img, _, _ = _ring_patch(40.0, photons=300)                      # rim as wide as the bead: filled disks
    good = detect_beads(img, radius_range_px=(30, 50))
    assert radius_range_warnings(good.assign(frame=0), (30, 50)) == []
    bad = detect_beads(img, radius_range_px=(15, 30))
    w = radius_range_warnings(bad.assign(frame=0), (15, 30))
    assert w and all("--radius-range" in s for s in w)


def test_flatten_removes_a_strong_illumination_gradient():
    # filled beads on a background ramp twice their contrast across the frame: the global half-level
    # misplaces edges; subtracting the frame smoothed over 1.5 x the largest radius restores them
    pos = np.array([[60.0 + 90 * i, 60.0 + 90 * j] for i in range(5) for j in range(5)]) + 0.37
    rad = np.full(len(pos), 25.0)
    img, _ = render_beads(pos, rad, np.full(len(pos), 0.5), (480, 480), gradient=(0.004, 0.0), photons=0,
                          read_noise=0, background=0.2)
    df = detect_beads(img, radius_range_px=(18, 32), flatten_px=40)
    _, k = cKDTree(pos).query(df[["x_px", "y_px"]].to_numpy())
    assert len(df) == len(pos)
    assert np.median(np.abs(df.radius_px - rad[k])) < 0.3           # measured in the note


needs_real = pytest.mark.skipif(not REAL.is_dir(), reason="../shared/real_data is not on this machine")


@needs_real
def test_real_disc_video_counts_and_tracks():
    # No ground truth: the first 10 frames show about 70 touching ring-shaped discs (counted by eye on
    # frame 0, partial discs at the left edge included). Checks: plausible counts per frame, tracks that
    # persist, and a radius that a tracked disc keeps (measured: 64-70 per frame, 52 full tracks,
    # median within-track radius std 0.61 px).
    from labkit.io import open_stack

    st = open_stack(REAL / "particletracker_discs.mp4", pixel_size_um=1.0, interval_s=1.0)
    det = pd.concat([detect_beads(st[i], radius_range_px=(40, 70)).assign(frame=i) for i in range(10)])
    counts = det.groupby("frame").size()
    assert counts.min() >= 55 and counts.max() <= 80
    tr = track_beads(det, search_range_px=20)
    n = tr.groupby("particle").size()
    full = n[n == 10].index
    assert len(full) >= 40
    assert tr[tr.particle.isin(full)].groupby("particle").radius_px.std().median() < 1.0
    assert radius_range_warnings(det, (40, 70)) == []


@needs_real
def test_real_microgels_no_crash_and_plausible_counts():
    # microgels_20240501: about 10 large beads fully or mostly in view (by eye), radius about 120 px
    # (measured: 11 found, 9 of them 115-131 px). microgels_20240130: about 30 phase-contrast beads
    # on an uneven background; unflattened only 5 are found, flattened over 100 px 18 (56-96 px).
    import tifffile

    a = detect_beads(tifffile.imread(REAL / "microgels_20240501_153509_01.tif"), radius_range_px=(90, 140))
    assert 7 <= len(a) <= 15
    assert 100 < np.median(a.radius_px) < 140
    b = tifffile.imread(REAL / "microgels_20240130_102159_01.tif")
    plain = detect_beads(b, radius_range_px=(50, 85))
    flat = detect_beads(b, radius_range_px=(50, 85), flatten_px=100)
    assert len(flat) > 2 * len(plain) and 12 <= len(flat) <= 40
    assert 55 < np.median(flat.radius_px) < 85


def _dense_dark_patch(seed=3):
    """A hexagonal monolayer of touching dark beads (radius 17-18.15 px, gaps 0.2-2.5 px, blur 3 px).

    The dense frame of benchmarks/bench_beads.py (issue 15's brightfield monolayer), cut to 480 x 300 px.
    """
    rng = np.random.default_rng(seed)
    R, pitch = 18.0, 36.5
    pos = np.array([[20 + pitch * (j + 0.5 * (i % 2)), 20 + pitch * np.sqrt(3) / 2 * i]
                    for i in range(9) for j in range(13)])
    pos = pos[(pos[:, 0] < 480 - 10) & (pos[:, 1] < 300 - 10)]
    rad = np.minimum(R + rng.uniform(-1.0, 1.0, len(pos)), 0.5 * pitch - 0.1)
    img, _ = render_beads(pos, rad, np.full(len(pos), 0.6), (300, 480), polarity="dark", background=1.0,
                          blur_px=3.0, photons=300, read_noise=0.01, supersample=2, seed=seed)
    return img, pos, rad


def test_touching_dark_beads_are_separated():
    # issue 15's target: >= 90 % of the beads found, < 5 % of the detections not beads. Hough alone on
    # the full 1280 x 720 frame found 273 of 759; here Hough alone finds under 90 % (measured 50 of 113,
    # 2 false), the distance-transform seeds all of them (measured 113 of 113, no false one).
    img, pos, rad = _dense_dark_patch()
    for cands, should_pass in (("auto", True), ("hough", False)):
        df = detect_beads(img, radius_range_px=(12, 26), polarity="dark", candidates=cands)
        d, k = cKDTree(pos).query(df[["x_px", "y_px"]].to_numpy())
        hit = d < 0.5 * rad[k]                                       # centre inside the bead's inner half
        found = len(set(k[hit])) / len(pos)
        false = float(np.mean(~hit)) if len(df) else 0.0
        assert (found >= 0.9 and false < 0.05) == should_pass, (cands, found, false)
    # radii: the edge of a bead touching a neighbour lies at the bottom of the blurred dip, half the gap
    # (0.1-1.25 px) outside the bead; measured median +1.3 px here, +1.2 px on the 1280 x 720 frame. 2 px: the gap plus
    # the curvature term sigma^2 / (2 R) = 0.25 px, with margin.
    df = detect_beads(img, radius_range_px=(12, 26), polarity="dark")
    d, k = cKDTree(pos).query(df[["x_px", "y_px"]].to_numpy())
    assert np.median(np.abs(df.radius_px.to_numpy() - rad[k])) < 2.0
    assert np.median(d) < 1.0                                        # centres: the dips are symmetric


def test_gap_model_sizes_touching_flat_beads():
    # gap_model=True: the edge of a ray into a contact is moved inward by half the gap that a blurred gap between
    # two flat plateaus leaves at the dip's depth. Measured on this patch: median |error| 0.27 px (1.25 px without,
    # every bead too large by 0.7-1.6 px, 5th-95th percentile). 0.5 px lies below the smallest error without the
    # model (0.71 px, 5th percentile), so the test fails if the correction is not applied; all beads still found.
    img, pos, rad = _dense_dark_patch()
    df = detect_beads(img, radius_range_px=(12, 26), polarity="dark", gap_model=True)
    d, k = cKDTree(pos).query(df[["x_px", "y_px"]].to_numpy())
    hit = d < 0.5 * rad[k]
    assert len(set(k[hit])) == len(pos) and hit.all()
    assert np.median(np.abs(df.radius_px.to_numpy() - rad[k])) < 0.5


def test_separation_seeds_need_no_hough():
    # two touching disks give two seeds, one at each centre, within 1 px (integer peaks of the distance map)
    from labkit.measure.beads import separation_seeds

    yy, xx = np.mgrid[:100, :160]
    img = ((np.hypot(xx - 50.3, yy - 50.0) < 25) | (np.hypot(xx - 100.3, yy - 50.0) < 25)).astype(float)
    c = separation_seeds(img, 18, 32, "bright")
    assert len(c) == 2
    c = c[np.argsort(c[:, 0])]
    assert np.allclose(c[:, :2], [[50.3, 50.0], [100.3, 50.0]], atol=1.0)
    assert np.all(np.abs(c[:, 2] - 25) < 2.5)                       # the smoothing (3 px) and Otsu's level
    dark = separation_seeds(1 - img, 18, 32, "dark")
    assert len(dark) == 2


def test_unknown_candidate_source_is_refused():
    from labkit.errors import ParameterError

    img, _, _ = _dense_dark_patch()
    with pytest.raises(ParameterError, match="candidates"):
        detect_beads(img, radius_range_px=(12, 26), polarity="dark", candidates="watershed")
    # a flat frame: no seed, no Hough circle, an empty table with the columns (not an error)
    flat = detect_beads(np.full((100, 100), 0.5, np.float32), radius_range_px=(12, 26), polarity="dark")
    assert len(flat) == 0 and "radius_px" in flat.columns


@pytest.mark.parametrize("rim_px", [6.0, 12.0])
def test_touching_rings_with_a_known_polarity_all_found(rim_px):
    # with the polarity given, rings go to Hough's candidates after the seeds and the filled rims (they cover under
    # half of their masks); there Hough's minimum centre distance is 0.6 of the smallest radius and circles
    # overlapping by more than a fifth of their summed radii are thinned. Measured: 30 of 30 for both rims, none
    # off (with the minimum distance 1.6 of the smallest radius, 29 of 30 for the 12 px rim)
    img, pos, rad = _ring_patch(rim_px, 300)
    d = detect_beads(img, radius_range_px=(30, 50), polarity="bright")
    dist, k = cKDTree(pos).query(d[["x_px", "y_px"]].to_numpy())
    hit = dist < 0.5 * rad[k]                                          # half a radius: on the ring
    assert len(set(k[hit].tolist())) == len(pos) and hit.all()
    assert np.median(np.abs(d.radius_px[hit] - rad[k[hit]])) < 0.25    # 0.10-0.16 px measured; 0.25 as for Hough alone


def test_refinement_on_two_threads_gives_the_same_rows(monkeypatch):
    # refine_circles splits its candidates over two threads from 2 * _SPLIT_MIN of them; every frame-level quantity
    # is computed once, so the rows must be identical (not merely close) to one batch's
    import labkit.measure.beads as beads

    img, _, _ = _ring_patch(6.0, 300)
    cand = hough_candidates(img, 30, 50)
    monkeypatch.setattr(beads, "_SPLIT_MIN", 10**9)
    one, pol1 = refine_circles(img, cand, contacts=True)
    monkeypatch.setattr(beads, "_SPLIT_MIN", 5)
    two, pol2 = refine_circles(img, cand, contacts=True)
    assert len(cand) >= 10 and pol1 == pol2
    assert np.array_equal(one, two, equal_nan=True)


@pytest.mark.parametrize("polarity", ["bright", "dark", "auto"])
def test_pure_noise_gives_no_bead(polarity):
    # a frame of white Gaussian noise holds no bead. Before the edge-contrast rule (edge contrast at least
    # _K_SNR = 6 of its standard deviations in the frame's noise) seeds 0-2 gave 3, 1 and 11 "beads"
    # (polarity="bright"; 3, 1, 11 dark; 6, 9, 8 auto), some of radius 3.7 px: through the filled rims
    # (whose threshold is relative to the frame's own gradients) and through Hough's circles
    for seed in range(6):
        img = np.random.default_rng(seed).normal(size=(80, 90))
        assert len(detect_beads(img, radius_range_px=(5, 10), polarity=polarity)) == 0, seed
        if polarity != "auto":
            for cand in ("hough", "filled"):
                assert len(detect_beads(img, radius_range_px=(5, 10), polarity=polarity, candidates=cand)) == 0


@pytest.mark.parametrize("polarity", ["bright", "dark", pytest.param("auto", marks=pytest.mark.xfail(
    strict=True, reason="polarity='auto' uses Hough's candidates alone: on noise seeds 0 and 1 they give 5 circles of "
                        "radius 13.5-16.6 px instead of the 8 beads (13 and 10 circles without the edge-contrast "
                        "rule, the others of radius 5.6-8.1 px); seed 2 gives the 8"))])
def test_faint_beads_at_three_sigma_per_pixel_are_found(polarity):
    # 8 beads of radius 10 px (blur 1 px), 3 noise standard deviations above (below) the background per
    # pixel: faint to the eye, but averaged over the rays their edge contrast is about 26 standard deviations
    # of its (bounded) noise (3 / sqrt((sum of the two rings' correlations) / 64) / 0.282 with the 1 px
    # smoothing), far above the threshold of 6
    rng = np.random.default_rng(7)
    pos = np.array([[30.0 + 45 * j + rng.uniform(-1, 1), 30.0 + 45 * i + rng.uniform(-1, 1)]
                    for i in range(2) for j in range(4)])
    rad = np.full(len(pos), 10.0)
    clean, _ = render_beads(pos, rad, np.ones(len(pos)), (120, 200), photons=0, read_noise=0, background=0.0,
                            blur_px=1.0)
    sign = -1.0 if polarity == "dark" else 1.0
    for seed in range(3):
        img = sign * 3.0 * clean + np.random.default_rng(seed).normal(size=clean.shape)
        det = detect_beads(img, radius_range_px=(7, 14), polarity=polarity)
        d, _ = cKDTree(pos).query(det[["x_px", "y_px"]].to_numpy())
        assert len(det) == len(pos), (seed, len(det))
        # 1 px: the centre's error from 64 edge points at this noise is about 0.2 px (edge rms ~1 px / sqrt(32))
        assert np.all(d < 1.0)
        # 1 px: measured +0.3 to +0.6 px at this noise (bright and dark, seeds 0-2), the radius's only check here
        assert np.all(np.abs(det.radius_px.to_numpy() - 10.0) < 1.0)


@pytest.mark.parametrize("call, match", [
    (lambda img: detect_beads(img, radius_range_px=(5, np.inf)), "radius range"),
    (lambda img: detect_beads(img, radius_range_px=(5, 10, 20)), "radius range"),
    (lambda img: detect_beads(img, radius_range_px=(5, 10), flatten_px=-3.0), "flatten_px"),
    (lambda img: detect_beads(img, radius_range_px=(5, 10), flatten_px=np.nan), "flatten_px"),
    (lambda img: separation_seeds(img, 5, 10, "auto"), "polarity"),
    (lambda img: noise_sigma(img[0]), "2-D"),
])
def test_bad_input_is_one_parameter_error(call, match):
    # each of these raised a bare OpenCV error, OverflowError, ValueError or IndexError, or (the polarity)
    # silently sized the frame as bright beads
    from labkit.errors import ParameterError

    with pytest.raises(ParameterError, match=match):
        call(np.zeros((50, 50)))


@pytest.mark.parametrize("interior", [0.0, 0.35])
def test_touching_rings_on_a_square_lattice_not_in_the_gaps(interior):
    # rings on a square lattice (4 x 5, radius 29 px, rim 5 px, gaps 2 px). With the interior at the gaps' level
    # (``interior=0``) each gap between four rings is an empty region bounded by rims as a ring's interior is, of
    # depth 0.41 R + 1 px: the rings' fallback takes the peaks of the distance to the rims only where a Hough candidate
    # lies within half the radius (the gaps' four arcs give Hough no centre). Measured: 20 of 20 rings, none off, for
    # both interiors (without the Hough agreement, 12 circles in the gaps for ``interior=0``)
    R, a = 29.0, 60.0
    pos = np.array([[40 + a * i, 40 + a * j] for i in range(5) for j in range(4)], float)
    img, _ = render_beads(pos, np.full(len(pos), R), np.ones(len(pos)), (300, 360), rim_px=5.0, interior=interior,
                          photons=300, blur_px=1.2, background=0.05, seed=3)
    d = detect_beads(img, radius_range_px=(20, 35), polarity="bright")
    dist, k = cKDTree(pos).query(d[["x_px", "y_px"]].to_numpy())
    hit = dist < 0.25 * R
    assert hit.all() and len(set(k.tolist())) == len(pos) == len(d)


def test_the_touching_rule_keeps_loose_rings_beside_a_pair():
    # found in review: on the rings' fallback, once one pair of circles touched, every isolated circle was dropped
    # (10 circles in, 2 kept); the rule (hardware beside a packing) now acts only where most circles touch
    from labkit.measure.beads import _touching

    x = np.array([50.0 + 120 * i for i in range(9)] + [50.0 + 120 * 8 + 41.0])
    y = np.full(10, 100.0)
    r = np.full(10, 20.0)
    assert _touching(x, y, r).all()                                  # 2 of 10 touch: no packing to judge by
    xp = np.array([50.0 + 41 * i for i in range(9)] + [2000.0])      # 9 in a row, touching, and one far off
    assert _touching(xp, np.full(10, 100.0), r).tolist() == [True] * 9 + [False]


def test_the_path_taken_is_recorded_and_can_be_given_again():
    # a stack holds one kind of bead: `detect_beads` says in attrs["candidates"] which candidates it used, and
    # given them it takes that path alone (size_beads gives frame 0's to the other frames). Touching rings with a
    # known polarity take the rings' fallback (test_touching_rings_with_a_known_polarity_all_found); the same
    # table, row for row, with candidates="rings"; filled dark beads take the seeds
    import pandas as pd

    img, _, _ = _ring_patch(6.0, 300)
    d = detect_beads(img, radius_range_px=(30, 50), polarity="bright")
    assert d.attrs["candidates"] == "rings"
    again = detect_beads(img, radius_range_px=(30, 50), polarity="bright", candidates="rings")
    pd.testing.assert_frame_equal(d, again)
    dense, _, _ = _dense_dark_patch()
    assert detect_beads(dense, radius_range_px=(12, 26), polarity="dark").attrs["candidates"] == "seeds"
    assert detect_beads(dense, radius_range_px=(12, 26), polarity="dark", candidates="hough").attrs["candidates"] \
        == "hough"


def test_small_blurred_beads_are_sized_within_a_tenth_of_a_pixel():
    # found 2026-12-23 by a sweep of radius and blur on noise-free flat disks (63 beads of radius 6 px on a grid of
    # 2.6 radii): refine_circles alone gave median errors of +0.07, +0.15, +0.29, +0.69 px at blur 0.8, 1.2, 1.6,
    # 2.2 px (its interior level, at 0.5-0.7 r, lies on the blurred edge's shoulder). With small_bead_radii (the
    # exact blurred disk's profile, fitted where the radius is under 6 blurs): +0.004, +0.006, +0.008, +0.015 px
    # (the same grid on 166 x 220 px). Tolerance 0.1 px: the target, twelve times the error measured at 1.6 px
    rng = np.random.default_rng(0)
    ys, xs = np.arange(9.0, 115.0, 15.6), np.arange(9.0, 139.0, 15.6)
    pos = np.array([[x, y] for y in ys for x in xs]) + rng.uniform(-1, 1, (len(ys) * len(xs), 2))
    img, _ = render_beads(pos, np.full(len(pos), 6.0), np.ones(len(pos)), (124, 148), blur_px=1.6, photons=0,
                          read_noise=0, seed=1)
    d = detect_beads(img, radius_range_px=(4.2, 8.4), polarity="bright")
    assert len(d) == len(pos)
    assert abs(np.median(d.radius_px) - 6.0) < 0.1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_small_blurred_beads_in_close_pairs_are_sized_by_the_frame_s_blur(seed):
    # found 2026-12-24 by benchmarks/stress_beads.py: beads of radius 4 px at blur 2 px, 1 px apart, seem to touch
    # at refine's radii (+0.9 px, 22 %), so only the lone ones got the exact blurred disk's fit. The lone ones'
    # fits measure the frame's blur, and a close bead's fit (its neighbour's samples left out) is taken where its
    # blur agrees (`_small_passes`). Measured on seeds 0-2: the paired beads' median radius 4.88-4.89 px before,
    # 4.07-4.08 px with it, the lone ones' 4.00-4.01. Tolerance 0.2 px: 2.5 times the error measured, a quarter of
    # refine's bias there
    rng = np.random.default_rng(seed)
    pos, pair = [], []
    for cy in np.arange(16.0, 240, 26):
        for cx in np.arange(16.0, 240, 26):
            c = np.array([cx, cy]) + rng.uniform(-1, 1, 2)
            if rng.random() < 0.25:
                pos.append(c)
                pair.append(False)
            else:
                a = rng.uniform(0, np.pi)
                u = 4.5 * np.array([np.cos(a), np.sin(a)])                  # centres 9 px apart: a 1 px gap
                pos += [c - u, c + u]
                pair += [True, True]
    pos, pair = np.array(pos), np.array(pair)
    img, _ = render_beads(pos, np.full(len(pos), 4.0), np.ones(len(pos)), (256, 256), blur_px=2.0, photons=2000,
                          seed=seed)
    d = detect_beads(img, radius_range_px=(2.5, 7), polarity="bright")
    dist, j = cKDTree(d[["x_px", "y_px"]].to_numpy()).query(pos)
    assert np.all(dist < 2)
    r = d.radius_px.to_numpy()[j]
    assert abs(np.median(r[pair]) - 4.0) < 0.2
    assert abs(np.median(r[~pair]) - 4.0) < 0.2
