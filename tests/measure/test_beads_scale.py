"""Automatic bead scale, the forward model of rimmed beads, radius-aware tracking and stub tracks."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.spatial import cKDTree

import labkit
from labkit.errors import ParameterError
from labkit.measure.beads import detect_beads, drop_short_tracks, exact_profile_radii, track_beads
from labkit.measure.beadscale import _example_image, check_radius_range, estimate_bead_scale
from labkit.synth import render_beads
from labkit.synth.swelling import swelling_stack


def _grid(R, shape, pitch, seed=3, jitter=0.5):
    rng = np.random.default_rng(seed)
    ny, nx = int((shape[0] - 2 * R) // pitch), int((shape[1] - 2 * R) // pitch)
    pos = np.array([[R + 10 + pitch * i, R + 10 + pitch * j] for i in range(nx) for j in range(ny)], float)
    pos = pos[(pos[:, 0] < shape[1] - R - 5) & (pos[:, 1] < shape[0] - R - 5)]
    return pos + rng.uniform(-jitter, jitter, pos.shape)


@pytest.mark.parametrize("polarity, rim_px, R", [("bright", 0.0, 12.0), ("dark", 0.0, 25.0), ("bright", 5.0, 40.0)])
def test_scale_of_bright_dark_and_ringed_beads(polarity, rim_px, R):
    # filled bright beads, dark (brightfield) beads on a bright background, rings (bright rim, dark
    # interior): the measured radius within 10 % of the truth (the trials are 1.6 apart; the median of
    # the sized beads, not the trial, is returned) and the polarity found
    shape = (int(12 * R), int(14 * R))
    pos = _grid(R, shape, 2.6 * R)
    img, _ = render_beads(pos, np.full(len(pos), R), np.ones(len(pos)), shape, polarity=polarity, rim_px=rim_px,
                          interior=0.2, background=1.2 if polarity == "dark" else 0.15, photons=300, seed=1)
    s = estimate_bead_scale(img)
    assert s.radius_px == pytest.approx(R, rel=0.1)
    assert s.radius_range_px[0] < R < s.radius_range_px[1]
    assert s.polarity == ("bright" if polarity == "bright" else "dark")


def _packed_dark_beads(shape=(400, 640), R=18.0, seed=1, core=0.0, loose=False):
    """Touching dark beads on a bright background (a brightfield monolayer, as the issue's video of ~600 hydrogel
    beads): a hexagonal packing of pitch 2 R + 0.5 px, radii R - 1 to R + 1 px, blur 3 px; with ``core``, a bright
    lensing spot of that height (Gaussian, sigma R / 4) at each bead's centre; ``loose``: radii R - 2.5 to R px and
    centres jittered by up to 1.5 px, so that the beads do not quite touch."""
    rng = np.random.default_rng(seed)
    pitch = 2 * R + 0.5
    pos = np.array([[20 + pitch * (j + 0.5 * (i % 2)), 20 + pitch * np.sqrt(3) / 2 * i]
                    for i in range(int(shape[0] / pitch * 1.2) + 1) for j in range(int(shape[1] / pitch) + 1)])
    pos = pos[(pos[:, 0] < shape[1] - 10) & (pos[:, 1] < shape[0] - 10)]
    if loose:                                                        # gaps of 0.5-5.5 px, centres jittered
        pos = pos + rng.uniform(-1.5, 1.5, pos.shape)
        rad = np.minimum(R + rng.uniform(-2.5, 0.0, len(pos)), 0.5 * pitch - 1.6)
    else:
        rad = np.minimum(R + rng.uniform(-1.0, 1.0, len(pos)), 0.5 * pitch - 0.1)
    img, _ = render_beads(pos, rad, np.full(len(pos), 0.6), shape, polarity="dark", background=1.0, blur_px=3.0,
                          photons=300, read_noise=0.01, supersample=2, seed=seed)
    if core:
        yy, xx = np.mgrid[:shape[0], :shape[1]]
        for (x, y), r in zip(pos, rad, strict=True):
            sl = (slice(max(0, int(y - r)), int(y + r)), slice(max(0, int(x - r)), int(x + r)))
            img[sl] += core * np.exp(-((xx[sl] - x) ** 2 + (yy[sl] - y) ** 2) / (2 * (0.25 * r) ** 2))
    return img, pos, rad


@pytest.mark.parametrize("overlap_rule", [True, False])
def test_scale_of_touching_dark_beads_is_not_their_bright_gaps(monkeypatch, overlap_rule):
    # the first case without a radius range: the bright gaps around each packed dark bead read as a bright
    # ring of the bead's radius plus the gap (24.5 px for beads of 18 px), overlapping its neighbours' by a quarter.
    # Measured on this frame (and at 540 x 960 and 720 x 1280, noise seeds 1-3): with the trials' no-overlap rule,
    # dark, radius 16.5-17.1 px, and the detection in the measured range finds every bead, at most 3 false ones (of
    # 434, at 540 x 960); without it (monkeypatched off), bright and 24.3-24.5 px (the test can fail)
    import labkit.measure.beadscale as bs

    if not overlap_rule:
        monkeypatch.setattr(bs, "_NO_OVERLAP", 0.0)                 # only a centre inside another's disk overlaps
    img, pos, rad = _packed_dark_beads()
    s = estimate_bead_scale(img)
    if not overlap_rule:
        assert s.polarity == "bright"
        return
    assert s.polarity == "dark"
    assert s.radius_range_px[0] < 17 and s.radius_range_px[1] > 19
    assert s.radius_px == pytest.approx(18, rel=0.1)                 # the trials are 1.6 apart; within 10 %
    d = detect_beads(img, radius_range_px=s.radius_range_px, polarity=s.polarity)
    dist, k = cKDTree(pos).query(d[["x_px", "y_px"]].to_numpy())
    hit = dist < 0.5 * rad[k]
    assert len(set(k[hit].tolist())) >= 0.9 * len(pos) and (~hit).sum() < 0.05 * len(d)


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_packed_dark_beads_with_bright_cores_without_a_range(seed):
    # brightfield beads that focus light: a bright spot of 0.4 (the beads' contrast is 0.6) at each centre, so the
    # beads' mask is a ring per bead and its seeds overlap (26-33 % of their circles by more than a fifth, measured
    # on seeds 1-4); detect_beads then takes Hough's circles. Measured: 202-203 of the 204 beads found, none false,
    # median radius error 0.77-0.85 px; the seeds alone (candidates="seeds") find 72-78 of them, with 224-243 false
    # circles (the test can fail). The target: at least 90 % found and fewer than 5 % false
    img, pos, rad = _packed_dark_beads(seed=seed, core=0.4, loose=True)
    s = estimate_bead_scale(img)
    assert s.polarity == "dark" and s.radius_range_px[0] < 15.5 and s.radius_range_px[1] > 18
    d = detect_beads(img, radius_range_px=s.radius_range_px, polarity=s.polarity)
    dist, k = cKDTree(pos).query(d[["x_px", "y_px"]].to_numpy())
    hit = dist < 0.5 * rad[k]
    assert len(set(k[hit].tolist())) >= 0.9 * len(pos) and (~hit).sum() < 0.05 * len(d)


@pytest.mark.xfail(strict=True, reason="issue 15 not met for touching beads with bright cores: the scale reads the "
                   "bright gaps and cores as bright beads (400 x 640); at 720 x 1280 the scale is right but 396 of 759 "
                   "beads are found (measured)")
def test_touching_dark_beads_with_bright_cores_without_a_range():
    img, pos, rad = _packed_dark_beads(seed=1, core=0.4)
    s = estimate_bead_scale(img)
    d = detect_beads(img, radius_range_px=s.radius_range_px, polarity=s.polarity)
    dist, k = cKDTree(pos).query(d[["x_px", "y_px"]].to_numpy())
    hit = dist < 0.5 * rad[k]
    assert s.polarity == "dark"
    assert len(set(k[hit].tolist())) >= 0.9 * len(pos) and (~hit).sum() < 0.05 * len(d)


def test_packed_rimmed_polydisperse_beads_keep_their_range():
    # a packing of dye-rimmed beads (rim 3 px at full level, interior at half), radii 15-45 px (30 % polydisperse
    # about 30 px), blur 2 px, contrast over noise 10: benchmarks/stress_beads.py's dense_rim3_poly30_r30 frame.
    # The seeds' extension of the range to small beads (step 4) read the rims' masks as small filled beads and took
    # the lower end to 6.4 px: 13 px circles drawn inside the large beads, 85 % found and 43.5 % of the detections
    # false (2026-12-24). The best trial's circles are rim-edged (0.92 of them), so the extension is skipped: range
    # 20.0-37.7 px (measured), 99.6 % found, none false. The bar is the issue's: 90 % found, under 5 % false, the
    # same matching as the real-image tests (centre within half the radius, radius within 25 %).
    from labkit.synth._placement import dense_disks

    rng = np.random.default_rng(20261271)
    shape = (1024, 1024)
    pos, rad = dense_disks(shape, 30, 0.3, rng)
    bri = rng.uniform(0.9, 1.1, len(rad))
    img, _ = render_beads(pos, rad, bri, shape, rim_px=3, interior=0.5, background=0.15, polarity="bright",
                          blur_px=2.0, photons=1.15 / (0.8 * 0.01), read_noise=float(np.sqrt(0.2) * 0.1),
                          seed=20261271)
    s = estimate_bead_scale(img)
    assert s.radius_range_px[0] > 0.7 * rad.min()          # not down at the rims' small "beads" (6.4 px before)
    d = detect_beads(img, radius_range_px=s.radius_range_px, polarity=s.polarity)
    dist, k = cKDTree(pos).query(d[["x_px", "y_px"]].to_numpy())
    on = (dist < 0.5 * rad[k]) & (np.abs(d.radius_px.to_numpy() / rad[k] - 1) <= 0.25)
    assert len(np.unique(k[on])) >= 0.9 * len(pos)
    assert (~on).sum() < 0.05 * len(d)


def test_wrong_explicit_range_is_caught_both_ways():
    R = 20.0
    pos = _grid(R, (300, 360), 2.6 * R)
    img, _ = render_beads(pos, np.full(len(pos), R), np.ones(len(pos)), (300, 360), seed=2)
    assert check_radius_range(img, (14, 30)) == []
    small = check_radius_range(img, (4, 9))
    large = check_radius_range(img, (45, 90))
    assert len(small) == 1 and "too small" in small[0]
    assert len(large) == 1 and "too large" in large[0]


def test_scale_rejects_a_bad_frame():
    with pytest.raises(ParameterError, match="2-D image"):
        estimate_bead_scale(np.zeros((3, 40, 40)))
    # a frame too small for the default trial radii is named as such, with the fix (not the API's bounds)
    with pytest.raises(ParameterError, match=r"frame of 20 x 20 px is too small.*--radius-range.*25 px"):
        estimate_bead_scale(np.zeros((20, 20)))
    with pytest.raises(ParameterError, match="min_radius_px and max_radius_px"):
        estimate_bead_scale(np.zeros((40, 40)), min_radius_px=5, max_radius_px=4)


def _rimmed_beads(rim_px, interior, *, blur_px=1.2, rng_seed=1):
    """Dye-rimmed beads of radius 15 +- 0.3 px on a 45 px grid, 700 photons: ``(frame, centres, radii)``."""
    rng = np.random.default_rng(rng_seed)
    pos = _grid(15.0, (300, 400), 45.0)
    R = 15.0 + rng.uniform(-0.3, 0.3, len(pos))
    img, _ = render_beads(pos, R, np.ones(len(pos)), (300, 400), rim_px=rim_px, interior=interior, blur_px=blur_px,
                          photons=700, seed=1)
    return img, pos, R


def _median_radius_error(df, pos, R):
    _, k = cKDTree(pos).query(df[["x_px", "y_px"]].to_numpy())
    return float(np.median(df.radius_px - R[k]))


@pytest.mark.parametrize("rim_px, interior", [(2.0, 0.6), (3.0, 0.5)])
def test_dye_rimmed_beads_within_a_tenth_of_a_pixel(rim_px, interior):
    # the issue: dye-rimmed beads of radius 15 px at 700 photons within 0.1 px. Measured median errors
    # 0.02-0.06 px with the forward model (seeds 0-2), 0.14-0.75 px with the half-level/flank edges alone
    img, pos, R = _rimmed_beads(rim_px, interior, rng_seed=3)
    df = detect_beads(img, radius_range_px=(10, 22))
    assert len(df) >= len(pos) - 1 and df.model.mean() > 0.9
    assert abs(_median_radius_error(df, pos, R)) < 0.1
    plain = detect_beads(img, radius_range_px=(10, 22), forward_model="never")
    assert _median_radius_error(plain, pos, R) > 0.1                 # the model is what makes the difference


@pytest.mark.parametrize("rim_px, interior", [(3.0, 0.5), (3.8, 0.4)])
def test_dye_rimmed_beads_blurred_over_their_rim_width(rim_px, interior):
    # a rim blurred over about its own width (blur 3 px, radius 15 px, 700 photons) pushes the half-level edge out by
    # 1.4-1.6 px; the forward model started from there fell into a second minimum (a wide faint "rim", the radius at
    # that edge) on half the beads, and left the others out: median error +1.16 to +1.56 px (seeds 1-3, this
    # layout). Fitted from the radius and from a tenth less, the lower cost kept: +0.43 to +0.61 px, every bead
    # modelled. Not the 0.1 px of a sharper rim: at this blur the rim's width, height and the blur trade (fits
    # started from 0.85-1 of the radius end from -0.38 to +0.55 px). Bound 0.8 px: above every seed's error now,
    # under 0.7 of the smallest before
    img, pos, R = _rimmed_beads(rim_px, interior, blur_px=3.0)
    df = detect_beads(img, radius_range_px=(10, 22))
    assert len(df) >= len(pos) - 1 and df.model.mean() > 0.9
    assert abs(_median_radius_error(df, pos, R)) < 0.8


@pytest.mark.xfail(strict=True, reason="a rim blurred beyond its width (2 px, blur 3 px) shows no bump for the forward "
                   "model's gate (under 2 % of the core's contrast): the half-level edge, about 1 px (7 %) large")
def test_dye_rimmed_beads_blurred_beyond_their_rim_width():
    # measured 2026-12-23: radius 15 px, rim 2 px at 0.6 of the interior, blur 3 px, 700 photons: median error
    # +1.01 px, no bead modelled (+1.1 px at radius 40 px); the target of the sharper rims, 0.1 px
    img, pos, R = _rimmed_beads(2.0, 0.6, blur_px=3.0)
    assert abs(_median_radius_error(detect_beads(img, radius_range_px=(10, 22)), pos, R)) < 0.1


@pytest.mark.slow
def test_swelling_stack_of_dye_rimmed_beads_without_a_radius_range():
    # the targets per bead: R_wet within 0.5 %, S within 0.01, D_wet within 15 %, no stub track
    # in the beads table. Measured (seed 4): R_wet +0.06 to +0.22 %, S within 0.002, D_wet within 7 %;
    # one one-frame track dropped and counted. Takes about 20 s (81 frames, scale measured twice).
    frames, truth = swelling_stack(10, R_wet_um=(28.0, 34.0), rim_px=3.0, interior=0.5, photons=700, seed=4)
    b = labkit.size_beads(np.stack(frames), pixel_size_um=2.0, interval_s=0.5)
    s = b.summary
    assert s["radius_range_source"] == "measured" and s["polarity"] == "bright"
    assert s["n_beads"] == len(truth) == s["n_tracks"] - s["n_short"]
    assert (b.beads.n_frames >= s["min_track"]).all()
    assert b.detections.particle.nunique() == len(b.beads)
    d, k = cKDTree(truth[["x_px", "y_px"]].to_numpy()).query(b.beads[["x_px", "y_px"]].to_numpy())
    assert np.all(d < 3) and len(set(k)) == len(truth)
    t = truth.iloc[k].reset_index(drop=True)
    g = b.beads.reset_index(drop=True)
    assert g.good.all()
    assert np.all(np.abs(g.R_wet_um / t.R_wet_um - 1) < 0.005)
    assert np.all(np.abs(g.S - t.S) < 0.01)
    assert np.all(np.abs(g.D_wet_cm2_s / t.D_wet_cm2_s - 1) < 0.15)


def test_linking_by_radius_keeps_two_crossing_beads_apart():
    # two beads of radii 10 and 16 px pass within 3 px of each other; by position alone trackpy may swap
    # them at the crossing, with the radius (weight 1) each track keeps its radius
    rows = []
    for f in range(12):
        rows.append((f, 50.0 + 2.0 * f, 60.0, 10.0 * 1.01**f))      # swelling 1 % per frame
        rows.append((f, 72.0 - 2.0 * f, 61.5, 16.0 * 1.01**f))
    det = pd.DataFrame(rows, columns=["frame", "x_px", "y_px", "radius_px"])
    tr = track_beads(det, search_range_px=5.0)
    assert tr.particle.nunique() == 2
    spread = tr.groupby("particle").radius_px.agg(lambda r: r.max() / r.min())
    assert np.all(spread < 1.2)                                      # 1.01^11 = 1.12: no jump between beads


def test_short_tracks_are_dropped_and_counted():
    tr = pd.DataFrame({"particle": [0] * 6 + [1] * 2 + [2], "frame": [0, 1, 2, 3, 4, 5, 0, 1, 4]})
    kept, c = drop_short_tracks(tr, min_track=3)
    assert set(kept.particle) == {0} and c == {"n_tracks": 3, "n_kept": 1, "n_short": 2, "min_track": 3}
    with pytest.raises(ParameterError, match="min_track"):
        drop_short_tracks(tr, min_track=0)


def _swelling_packed_dark_beads(shape=(300, 420), R_wet=18.0, S=1.3, D_um2_s=80.0, t0_s=5.0, px=2.0, seed=0):
    """Dark beads on a hexagonal lattice that touch once swollen (pitch 2 R_wet + 0.5 px), blur 3 px, swelling from
    R_wet / S by sphere diffusion (`labkit.measure.swelling.swelling_radius`), one frame a second for 40 s."""
    from labkit.measure.swelling import swelling_radius

    rng = np.random.default_rng(seed)
    pitch = 2 * R_wet + 0.5
    pos = np.array([[20 + pitch * (j + 0.5 * (i % 2)), 20 + pitch * np.sqrt(3) / 2 * i]
                    for i in range(int(shape[0] / pitch * 1.2) + 1) for j in range(int(shape[1] / pitch) + 1)])
    pos = pos[(pos[:, 0] < shape[1] - 10) & (pos[:, 1] < shape[0] - 10)]
    r_wet = np.minimum(R_wet + rng.uniform(-1, 1, len(pos)), 0.5 * pitch - 0.1)
    times = np.arange(0, 40, 1.0)
    frames = []
    for t in times:
        r = np.array([swelling_radius(np.array([t]), w / S * px, w * px, D_um2_s, t0_s)[0] / px for w in r_wet])
        img, _ = render_beads(pos, r, np.full(len(pos), 0.6), shape, polarity="dark", background=1.0, blur_px=3.0,
                              photons=300, read_noise=0.01, supersample=2, seed=int(t))
        frames.append(img)
    return np.stack(frames).astype(np.float32), pos, r_wet


@pytest.mark.parametrize("gap_model", ["auto", False])
def test_swelling_beads_that_come_to_touch_without_a_range(gap_model):
    # the first case as a swelling stack: touching dark beads once swollen (S = 1.3, D = 80 um^2/s), no radius
    # range. Measured here (300 x 420 px, 99 beads): one track per bead; with the gap model (auto: on, as it keeps
    # every bead on the first frame) S = 1.2906 +- 0.009 over the 75 good fits, D_wet 8 % high; without it S = 1.36,
    # the touching beads' radii 6 % large at the wet state only (the test can fail: S within 0.01 is the issue's
    # target, met here by a small margin: R_dry and R_wet both come out about 0.27 px large). Before the residual
    # was judged against the track's own noise, 9 good fits (S = 1.294); at 400 x 640 px (204 beads) S = 1.2989
    frames, pos, _ = _swelling_packed_dark_beads()
    res = labkit.size_beads(frames, pixel_size_um=2.0, interval_s=1.0, gap_model=gap_model)
    assert res.summary["n_beads"] == len(pos) and res.summary["polarity"] == "dark"
    assert res.summary["gap_model"] is (gap_model == "auto")
    s_mean = res.summary["S"]["mean"]
    if gap_model == "auto":
        assert abs(s_mean - 1.3) < 0.01 and res.summary["n_good"] >= 3
    else:
        assert abs(s_mean - 1.3) > 0.03


def _swelling_small_bright_beads(R_wet=7.8, S=1.3, D_um2_s=5.0, t0_s=3.0, blur_px=1.6, n_t=30, seed=0):
    """Bright beads swelling from radius R_wet / S = 6 px to R_wet = 7.8 px at blur 1.6 px (4-5 blurs across,
    where refine's radius is large), one frame a second: on a grid of 30 x 45 px, either one bead (jittered by up
    to 1 px) or a pair of beads of radius R_wet whose centres lie 2 R_wet apart: they touch once swollen."""
    from labkit.measure.swelling import swelling_radius

    rng = np.random.default_rng(seed)
    pos, r_wet, pair = [], [], []
    for iy, yc in enumerate(np.arange(20, 200, 30.0)):
        for ix, xc in enumerate(np.arange(20, 300, 45.0)):
            if (ix + iy) % 2:
                pos += [[xc, yc], [xc + 2 * R_wet, yc]]
                r_wet += [R_wet, R_wet]
                pair += [True, True]
            else:
                pos.append([xc + rng.uniform(-1, 1), yc + rng.uniform(-1, 1)])
                r_wet.append(R_wet + rng.uniform(-0.3, 0.3))
                pair.append(False)
    pos, r_wet, pair = np.array(pos), np.array(r_wet), np.array(pair)
    frames = []
    for t in np.arange(n_t, dtype=float):
        r = np.array([swelling_radius(np.array([t]), w / S, w, D_um2_s, t0_s)[0] for w in r_wet])
        img, _ = render_beads(pos, r, np.ones(len(pos)), (210, 320), blur_px=blur_px, photons=3000, read_noise=0.01,
                              seed=int(t) + 100 * seed)
        frames.append(img)
    return np.stack(frames).astype(np.float32), pos, r_wet, pair


def test_small_swelling_beads_are_sized_by_one_method_along_each_track():
    # a bead sized by the exact blurred disk while clear and by refine once it touches a neighbour would take
    # refine's bias (+0.2-0.3 px at 4-5 blurs across) on its late frames only: per bead in detect_beads (the
    # prototype), the pairs' S came out 1.330, against 1.270 with refine on every frame. Measured here (63 beads,
    # gap model off): the 21 single beads are sized by the fit on all their frames, S = 1.3011 (mean; each within
    # 0.0093), R_wet +0.005 px. The 42 paired beads touch once swollen; until 2026-12-24 they got no fit (touching
    # beads' fits were not taken) and kept refine's radii on all their frames, S = 1.270. Since the single beads'
    # fits set the frame's blur, the pairs' fits whose blur agrees are taken (`_small_passes`): on all their
    # frames, S = 1.3063 (mean; each within 0.0147), R_wet +0.04 px. Tolerance: S within 0.01 (mean), the issue's
    # target, and each track within 0.02 (1.4 times the worst measured); the radii compared with the two methods'
    # exactly (the same calls on the same frames)
    frames, pos, _, pair = _swelling_small_bright_beads()
    res = labkit.size_beads(frames, pixel_size_um=1.0, interval_s=1.0, polarity="bright", gap_model=False)
    det = res.detections
    assert res.summary["n_beads"] == len(pos)
    assert (det.groupby("particle").exact_profile.nunique() == 1).all()
    d, k = cKDTree(pos).query(res.beads[["x_px", "y_px"]].to_numpy())
    assert np.all(d < 2) and len(set(k)) == len(pos)
    tracks = res.beads.assign(pair=pair[k]).merge(det.groupby("particle").exact_profile.first().reset_index())
    assert tracks.exact_profile.all()                                   # the single beads and the pairs fitted
    for p in (False, True):
        t = tracks[(tracks.pair == p) & tracks.good]
        assert len(t) == (pair == p).sum() and abs(t.S.mean() - 1.3) < 0.01 and np.all(np.abs(t.S - 1.3) < 0.02)
    # each track's radii are one method's on its first frame (every bead clear) and its last (the pairs touch)
    rng_px = tuple(res.summary["radius_range_um"])
    for f in (0, len(frames) - 1):
        ref = detect_beads(frames[f], radius_range_px=rng_px, polarity="bright", small_model=False)
        fit = exact_profile_radii(frames[f], ref, polarity="bright")
        got = det[det.frame == f]
        dd, j = cKDTree(ref[["x_px", "y_px"]].to_numpy()).query(got[["x_px", "y_px"]].to_numpy())
        assert np.all(dd < 1e-9)
        want = np.where(got.exact_profile, fit[j], ref.radius_px.to_numpy()[j])
        np.testing.assert_allclose(got.radius_px, want, rtol=0, atol=1e-9)


def test_a_single_image_keeps_its_beads(tmp_path):
    # the default min_track is a tenth of the stack, at least 3, but at most the stack: on one image every bead is a
    # one-frame track and is kept (with min_track 3 all 12 were dropped and detections.csv was empty)
    img = _example_image()
    res = labkit.size_beads(img[None], pixel_size_um=1.0, interval_s=1.0)
    assert res.summary["min_track"] == 1 and res.summary["n_beads"] == 12 and len(res.detections) == 12
    # its radii are the measurement: in the summary (the example's beads have radius 20 px, 1 um a px: within the
    # 0.2 px of detect_beads' own doctest) and drawn as a histogram; no fits.png (no history) and no second overlay
    q = res.summary["radius_um_first_frame"]
    assert q["n"] == 12 and abs(q["median"] - 20) < 0.2 and q["q25"] <= q["median"] <= q["q75"]
    assert res.summary["radius_um_last_frame"] == q
    out = res.write(tmp_path / "one")
    assert sorted(p.name for p in out.iterdir()) == [".labkit-output", "beads.csv", "detections.csv",
                                                      "overlay_first.png", "radii.png", "summary.json"]


def test_a_scale_resting_on_one_bead_is_said():
    # a scale measured from one bead (a frame with one bead in its middle) gets a warning naming the fix; the
    # example image's 12 beads none (on 24 public frames 3 of the 5 scales that rested on one bead were wrong:
    # `labkit.workflows.beadsizing._SCALE_FEW`)
    one, _ = render_beads(np.array([[130.0, 100.0]]), np.array([15.0]), np.ones(1), (200, 260), seed=3)
    res = labkit.size_beads(one[None], pixel_size_um=1.0, interval_s=1.0)
    assert res.summary["n_beads"] == 1
    assert any("rests on 1 bead of its best trial" in w and "--radius-range" in w for w in res.summary["warnings"])
    res = labkit.size_beads(_example_image()[None], pixel_size_um=1.0, interval_s=1.0)
    assert not any("rests on" in w for w in res.summary["warnings"])


def test_no_track_long_enough_is_a_clear_outcome(tmp_path):
    # found by a new user's trial (2026-12-24): a stack whose beads jump between frames, or a min_track longer than
    # the stack, crashed in trackpy's link on an empty table (IndexError). A min_track over the stack's frames is
    # refused, naming the allowed 1-N; beads that jump further than the search range (0.75 of their radius) on every
    # frame leave no track, which is said, and the outputs are written with no bead
    grid = np.array([[40.0 + 60 * i, 40.0 + 60 * j] for i in range(4) for j in range(3)])
    offsets = [(0, 0), (0, 30), (30, 0), (30, 30), (15, 15)]           # each frame's 21-42 px from the others'
    frames = np.stack([render_beads(grid + o, np.full(12, 12.0), np.ones(12), (200, 260), seed=f)[0]
                       for f, o in enumerate(offsets)])
    with pytest.raises(ParameterError, match=r"min_track must be 1-5 frames .* got 6"):
        labkit.size_beads(frames, pixel_size_um=1.0, interval_s=1.0, min_track=6)
    res = labkit.size_beads(frames, pixel_size_um=1.0, interval_s=1.0)
    s = res.summary
    assert s["n_beads"] == 0 and s["n_tracks"] == s["n_short"] > 0 and s["n_good"] == 0
    assert any("no track spans 3 frames" in w for w in s["warnings"])
    out = res.write(tmp_path / "none")
    assert (out / "beads.csv").read_text().startswith("particle,")


def test_a_crop_too_small_for_the_scale_names_the_crop(tmp_path):
    # found by a new user's trial (2026-12-24): --crop 0 0 10 10 said "frame must be a 2-D image of at least 16 x 16
    # px", naming neither the file nor the crop
    import tifffile

    p = tmp_path / "one.tif"
    tifffile.imwrite(p, (_example_image() * 1000).astype(np.uint16))
    with pytest.raises(ParameterError, match=r"crop \(--crop\) leaves 10 x 10 px of .*one\.tif; .* at least 16 x 16"):
        labkit.size_beads(p, pixel_size_um=1.0, crop=(0, 0, 10, 10))


@pytest.mark.parametrize("bad", [5, (1, 2, 3), "ab", (40, None)])
def test_a_radius_range_that_is_not_two_numbers_is_one_clear_error(bad):
    # found by a new user's trial (2026-12-24): radius_range_um=5 raised Python's "'int' object is not iterable"
    with pytest.raises(ParameterError, match=r"radius_range_um must be two numbers \(min, max\), um, got"):
        labkit.size_beads(_example_image()[None], radius_range_um=bad, pixel_size_um=1.0)


def test_a_blank_first_frame_does_not_choose_the_path():
    # the rings' path is kept from the first frame with beads: a blank first frame (before the beads come
    # into view) has none, and its path (the rings', the last fallback) cost the filled beads of sample_data's
    # swelling stack most of their circles: 2-3 of 8 a frame and 3 tracks kept (found in review). Now as without it
    from labkit.io import open_stack

    st = open_stack(Path(__file__).resolve().parents[2] / "sample_data" / "swelling.tif")
    a = np.stack([np.asarray(st[i]) for i in range(0, 51, 5)])
    blank = a.copy()
    blank[0] = np.median(a[0])
    kw = dict(radius_range_um=(80, 240), polarity="bright", pixel_size_um=4.0, interval_s=1.0)
    without = labkit.size_beads(a[1:], **kw).detections.groupby("frame").size().tolist()
    res = labkit.size_beads(blank, **kw)
    assert res.detections.groupby("frame").size().tolist() == without and res.summary["n_beads"] == 8
    assert res.summary["radius_um_first_frame"] == {"n": 0, "median": None, "q25": None, "q75": None}



def test_beads_that_develop_bright_cores_keep_choosing_their_path():
    # filled beads choose their detection path on each frame (only rings keep the first frame's): dry hydrogel beads
    # are dark disks (the seeds' path), swollen ones may focus light into a bright core (their seeds' circles overlap,
    # Hough's candidates are used). A stack of the same packed dark beads without, then with, a core of 0.4, in the
    # cored frame's measured range (13.3-20.2 px). Measured: the plain frame takes the seeds (204 circles), the cored
    # one Hough's, 203 of the 204 found and none false, as on its own; with the first frame's path forced on it (the
    # seeds alone) 57 found and 307 false
    (plain, pos, rad), (cored, _, _) = (_packed_dark_beads(seed=1, core=c, loose=True) for c in (0.0, 0.4))
    rr = estimate_bead_scale(cored).radius_range_px
    assert detect_beads(plain, radius_range_px=rr, polarity="dark").attrs["candidates"] == "seeds"
    res = labkit.size_beads(np.stack([plain, cored]), radius_range_um=tuple(rr), polarity="dark", pixel_size_um=1.0,
                            interval_s=1.0, min_track=1, gap_model=False)
    d = res.detections[res.detections.frame == 1]
    dist, k = cKDTree(pos).query(d[["x_px", "y_px"]].to_numpy())
    hit = dist < 0.5 * rad[k]
    assert len(set(k[hit].tolist())) >= 0.9 * len(pos) and (~hit).sum() < 0.05 * len(d)


def test_beads_stretched_along_x_are_said():
    # a frame whose beads all look 1.33 times as wide as tall (the example's beads resized to 4:3 along x, as a video
    # of 960 px resized to 1280 would show them; the hydrogel video of particletracker measures 1.375): a warning
    # naming the stretch and the fix, the aspect in the summary; the frame itself measures 1 and has no warning
    import cv2

    pos = np.array([[40.0 + 45 * i, 40.0 + 45 * j] for i in range(7) for j in range(5)])
    img, _ = render_beads(pos, np.full(len(pos), 15.0), np.ones(len(pos)), (240, 360), seed=2)
    res = labkit.size_beads(img[None], pixel_size_um=1.0, interval_s=1.0)
    assert abs(res.summary["bead_aspect"] - 1) < 0.01
    assert not any("times as wide as tall" in w for w in res.summary["warnings"])
    wide = cv2.resize(img, None, fx=1.33, fy=1.0, interpolation=cv2.INTER_LINEAR)
    res = labkit.size_beads(wide[None], pixel_size_um=1.0, interval_s=1.0)
    assert abs(res.summary["bead_aspect"] - 1.33) < 0.03                     # within the stretch's interpolation
    assert any("times as wide as tall" in w and "square pixels" in w for w in res.summary["warnings"])
