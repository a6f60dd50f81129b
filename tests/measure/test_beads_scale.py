"""Automatic bead scale, the forward model of rimmed beads, radius-aware tracking and stub tracks."""

import numpy as np
import pandas as pd
import pytest
from scipy.spatial import cKDTree

import labkit
from labkit.errors import ParameterError
from labkit.measure.beads import detect_beads, drop_short_tracks, track_beads
from labkit.measure.beadscale import check_radius_range, estimate_bead_scale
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


@pytest.mark.parametrize("rim_px, interior", [(2.0, 0.6), (3.0, 0.5)])
def test_dye_rimmed_beads_within_a_tenth_of_a_pixel(rim_px, interior):
    # the issue: dye-rimmed beads of radius 15 px at 700 photons within 0.1 px. Measured median errors
    # 0.02-0.06 px with the forward model (seeds 0-2), 0.14-0.75 px with the half-level/flank edges alone
    rng = np.random.default_rng(3)
    pos = _grid(15.0, (300, 400), 45.0)
    R = 15.0 + rng.uniform(-0.3, 0.3, len(pos))
    img, _ = render_beads(pos, R, np.ones(len(pos)), (300, 400), rim_px=rim_px, interior=interior, photons=700,
                          seed=1)
    df = detect_beads(img, radius_range_px=(10, 22))
    _, k = cKDTree(pos).query(df[["x_px", "y_px"]].to_numpy())
    assert len(df) >= len(pos) - 1 and df.model.mean() > 0.9
    assert abs(np.median(df.radius_px - R[k])) < 0.1
    plain = detect_beads(img, radius_range_px=(10, 22), forward_model="never")
    _, k = cKDTree(pos).query(plain[["x_px", "y_px"]].to_numpy())
    assert np.median(plain.radius_px - R[k]) > 0.1                  # the model is what makes the difference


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
