"""Tests of bead sizing, tracking and swelling fits (labkit.measure.beads, .swelling, `labkit beads`)."""

import json
import re

import numpy as np
import pandas as pd
import pytest
import tifffile
from click.testing import CliRunner
from scipy.spatial import cKDTree

from labkit.cli import main
from labkit.measure.beads import detect_beads
from labkit.measure.swelling import fit_swelling, sphere_uptake, swelling_radius
from labkit.params import friction_from_tilt, precompression_from_bridges
from labkit.synth import render_beads
from labkit.synth.swelling import swelling_stack


def _patch(gap, R=20.3, shape=(1024, 1000)):
    pos = []
    for i in range(-4, 5):
        for j in range(-3, 4):
            pos.append((500 + (i + 0.5 * (j % 2)) * (2 * R + gap), 512 + j * np.sqrt(3) / 2 * (2 * R + gap)))
    pos = np.array(pos)
    img, _ = render_beads(pos, np.full(len(pos), R), np.ones(len(pos)), shape, photons=0, read_noise=0,
                          supersample=4)
    return img, pos, R


@pytest.mark.parametrize("gap", [4.0, 1.0, 0.0])
def test_clean_radius_error_is_a_few_hundredths_of_a_pixel(gap):
    # the target: median radius error <= 0.05 px on clean images (Hough: about -0.4 px on
    # touching disks). Perfectly touching hexagonal beads leave clean edges only towards the small
    # interstices: 0.092 px measured, 0.10 allowed there
    img, pos, R = _patch(gap)
    df = detect_beads(img, radius_range_px=(15, 26))
    assert len(df) == len(pos)
    d, _ = cKDTree(pos).query(df[["x_px", "y_px"]].to_numpy())
    err = np.median(np.abs(df.radius_px - R))
    assert err <= (0.05 if gap > 0 else 0.10)
    assert np.median(np.abs(df.hough_radius_px - R)) > 3 * err       # the refinement matters
    assert np.median(d) < 0.05


def test_dark_beads_with_a_bright_halo():
    # brightfield: dark beads on a bright background, each with a bright ring outside its edge
    pos = np.array([[80.3, 90.6], [170.2, 95.1], [125.7, 170.4]])
    R = np.array([25.2, 22.7, 27.9])
    halo, _ = render_beads(pos, R + 3, np.full(3, 0.6), (260, 250), photons=0, read_noise=0, supersample=4,
                           background=1.0)
    core, _ = render_beads(pos, R, np.full(3, 1.3), (260, 250), photons=0, read_noise=0, supersample=4,
                           polarity="dark", background=1.0)
    img = core + (halo - 1.0) * (core > 0.95)                     # halo only where the bead is not
    df = detect_beads(img, radius_range_px=(18, 34), polarity="dark")
    d, k = cKDTree(pos).query(df[["x_px", "y_px"]].to_numpy())
    assert len(df) == 3 and np.all(d < 0.3)
    np.testing.assert_allclose(df.radius_px, R[k], atol=0.3)


def test_sphere_uptake_short_time_form_matches_the_series():
    x = np.array([1e-4, 0.01, 0.049999, 0.05, 0.3, 2.0])
    n = np.arange(1, 100_001)
    ref = 1 - 6 / np.pi**2 * np.sum(np.exp(-np.outer(x, n**2) * np.pi**2) / n**2, axis=1)
    np.testing.assert_allclose(sphere_uptake(x), ref, atol=1e-10)


@pytest.mark.parametrize("swelling", [True, False])
def test_fit_recovers_a_known_history(swelling):
    t = np.linspace(0, 150, 50)
    R = swelling_radius(t, 51.5, 67.0, 86.0, 12.0, swelling) + np.random.default_rng(1).normal(0, 0.1, 50)
    f = fit_swelling(t, R)
    assert f["good"]
    assert f["R_wet_um"] == pytest.approx(67.0, rel=0.005) and f["S"] == pytest.approx(1.3, abs=0.01)
    assert f["D_wet_cm2_s"] == pytest.approx(8.6e-7, rel=0.15)


def test_residual_is_judged_against_the_tracks_own_noise():
    # a change of 8 um measured with 0.5 um of white noise (touching beads scatter by about 0.25 px a frame): the rms
    # residual (about 0.5 um) is over 2 % of the change (0.16 um), which alone flagged it before, but not over twice
    # the noise the track's frame-to-frame differences show; a history the model cannot follow (the radius swells,
    # then falls back by 4 um) is flagged whatever the noise
    t = np.linspace(0, 60, 60)
    R = swelling_radius(t, 28.0, 36.0, 80.0, 5.0) + np.random.default_rng(2).normal(0, 0.5, 60)
    f = fit_swelling(t, R)
    assert f["good"] and "large residual" not in f["reason"]
    assert f["S"] == pytest.approx(36.0 / 28.0, abs=0.02)              # about 2 sigma of the fit's S (0.011) here
    bad = swelling_radius(t, 28.0, 36.0, 80.0, 5.0) - np.where(t > 40, 4.0, 0.0)
    bad = bad + np.random.default_rng(3).normal(0, 0.1, 60)
    assert "large residual" in fit_swelling(t, bad)["reason"]


def test_a_static_bead_with_one_outlying_frame_does_not_swell():
    # found in review on the disc video (static discs, 10 frames): radii of 51.7-52.5 px and one frame at 54.0 fitted
    # as a swelling from R_dry = 44.2 px, below every radius measured (S = 1.18), and passed the noise-relative
    # residual rule; an end state outside the measured radii (by three times the track's noise) is now flagged
    t = np.array([0, 1, 2, 3, 4, 5, 6, 8, 9], float)                # that track, as in its detections.csv (px = um)
    R = np.array([51.705, 52.508, 51.697, 51.683, 53.988, 51.722, 51.928, 51.763, 52.191])
    f = fit_swelling(t, R)
    assert f["R_dry_um"] < R.min() - 1                               # the fit still extrapolates (44.2) ...
    assert not f["good"] and "end state not observed" in f["reason"]  # ... and says so


def test_a_step_within_one_frame_is_not_a_resolved_diffusivity():
    # found by a new user's trial (2026-12-24) on the disc video's first 10 frames (static discs, 30 frames a second):
    # bead #38's radius steps from 55.4 to 54.4 um between frames 1 and 2, and the fit was "good" with D_wet =
    # 0.0042 cm^2/s, half its change in 0.2 ms. That track, as in its detections.csv; and the same change spread over
    # the record (D = 86 um^2/s), which stays good
    t = np.arange(10) / 30.0
    R = np.array([55.385, 55.343, 54.492, 54.242, 54.473, 54.419, 54.691, 53.781, 54.290, 54.642])
    f = fit_swelling(t, R)
    assert not f["good"] and "faster than the frames" in f["reason"]
    t = np.linspace(0, 150, 50)
    R = swelling_radius(t, 51.5, 67.0, 86.0, 12.0) + np.random.default_rng(1).normal(0, 0.1, 50)
    f = fit_swelling(t, R)
    assert f["good"], f["reason"]


def test_a_shrinking_bead_fitted_as_swelling_is_flagged_not_given_s_below_one():
    # a new user's trial run (2026-12-23) found S = 0.75 in beads.csv on the disc video: the bounds let R_wet fall
    # below R_dry (so that such a fit is seen, not forced). A bead drying from 67 to 51.5 um forced to the swelling
    # model: its S < 1 must come with a reason, and the fit not be good
    t = np.linspace(0, 150, 50)
    R = swelling_radius(t, 51.5, 67.0, 86.0, 12.0, False) + np.random.default_rng(1).normal(0, 0.1, 50)
    f = fit_swelling(t, R, direction="swelling")
    assert f["S"] < 1 and not f["good"] and "R_wet below R_dry" in f["reason"]
    assert fit_swelling(t, R)["good"]                                # read as drying (auto), the same track is good


def test_flat_history_is_flagged():
    f = fit_swelling(np.arange(10.0), np.full(10, 30.0))
    assert not f["good"]


def test_beads_cli_on_a_noisy_swelling_stack(tmp_path):
    # targets of the issue under realistic noise: per bead R_wet within 0.5 %, S within 0.01, D within 15 %
    frames, truth = swelling_stack(10, seed=2, photons=150, read_noise=0.01)
    p = tmp_path / "sw.tif"
    tifffile.imwrite(p, (np.stack(frames) * 1000).astype(np.uint16))
    out = tmp_path / "OUT"
    r = CliRunner().invoke(main, ["beads", str(p), "--pixel-size", "2", "--interval", "0.5", "--radius-range", "18",
                                  "50", "-o", str(out)])
    assert r.exit_code == 0, r.output
    det = pd.read_csv(out / "detections.csv")
    assert {"frame", "time_s", "particle", "x_px", "y_px", "radius_px", "radius_um"} <= set(det.columns)
    beads = pd.read_csv(out / "beads.csv")
    good = beads[beads.good]
    assert len(good) == len(truth)                 # spurious one-frame detections are flagged, not good
    d, k = cKDTree(truth[["x_px", "y_px"]].to_numpy()).query(good[["x_px", "y_px"]].to_numpy())
    assert np.all(d < 3)
    t = truth.iloc[k].reset_index(drop=True)
    g = good.reset_index(drop=True)
    assert np.all(np.abs(g.R_wet_um / t.R_wet_um - 1) < 0.005)
    assert np.all(np.abs(g.S - t.S) < 0.01)
    assert np.all(np.abs(g.D_wet_cm2_s / t.D_wet_cm2_s - 1) < 0.15)
    s = json.loads((out / "summary.json").read_text())
    assert s["n_beads"] == len(beads) and s["S"]["mean"] == pytest.approx(g.S.mean())
    assert (out / "fits.png").exists() and (out / "overlay_first.png").exists() and (out / "radii.png").exists()
    # the radii of the first and last frames, as in detections.csv; swelling beads end larger
    first, last = s["radius_um_first_frame"], s["radius_um_last_frame"]
    assert first["median"] == pytest.approx(det.radius_um[det.frame == 0].median())
    assert last["n"] == (det.frame == det.frame.max()).sum() and last["median"] > first["median"]


def test_calculators():
    # tilt: F = m g sin(angle); beads on the area A / (2 sqrt(3) R^2); over 2 pi gamma R
    m, a, A, R = 0.3, 20.0, 80.0, 67.0
    F = 0.3e-3 * 9.80665 * np.sin(np.deg2rad(a)) / (80e-6 / (2 * np.sqrt(3) * 67e-6**2)) / (2 * np.pi * 0.072 * 67e-6)
    assert friction_from_tilt(m, a, A, R) == pytest.approx(F, rel=1e-12)
    # eqn:capbridgeradius: a = sqrt(delta R / 2) -> a bridge of 2a = 2 sqrt(0.35 * 67 / 2) gives 0.35
    L = 2 * np.sqrt(0.35 * 67 * 67 / 2)
    mean, std, _ = precompression_from_bridges([L, L], 67.0)
    assert mean == pytest.approx(0.35) and std == 0.0


def test_beads_cli_rejects_a_bad_flatten_length(tmp_path):
    frames, _ = swelling_stack(3, seed=1, times_s=np.arange(4.0))
    p = tmp_path / "sw.tif"
    tifffile.imwrite(p, (np.stack(frames) * 1000).astype(np.uint16))
    r = CliRunner().invoke(main, ["beads", str(p), "--pixel-size", "2", "--interval", "1", "--radius-range", "18",
                                  "50", "--flatten", "-5", "-o", str(tmp_path / "OUT")])
    assert r.exit_code == 2 and "--flatten" in r.output
    assert not (tmp_path / "OUT").exists()


def test_beads_cli_speaks_the_users_units(tmp_path):
    # a new user's trial run (2026-12-23): a single photo demanded --interval; a range given in um was judged in px
    # only, twice; a range too small for any bead said "no beads found" without the scale the frames show; --frames
    # past the end was cut short silently. One image of 12 beads of radius 20 px (beadscale's example), 0.5 um a px
    from labkit.measure.beadscale import _example_image

    p = tmp_path / "one.tif"
    tifffile.imwrite(p, (_example_image() * 1000).astype(np.uint16))
    r = CliRunner().invoke(main, ["beads", str(p), "--pixel-size", "0.5", "-o", str(tmp_path / "A")])
    assert r.exit_code == 0, r.output                                # no --interval needed for one image
    assert "1 frame: 12 beads, radius median 10" in r.output          # 20 px x 0.5 um
    r = CliRunner().invoke(main, ["beads", str(p), "-o", str(tmp_path / "B")])
    assert r.exit_code == 2 and "has no calibration" in r.output and "--pixel-size" in r.output
    assert "--interval" not in r.output                              # (a single image has no time axis)
    # a range of 6-9 um (12-18 px) below beads of 10 um (refined radii are free: found): one warning, in um too
    r = CliRunner().invoke(main, ["beads", str(p), "--pixel-size", "0.5", "--radius-range", "6", "9", "-o",
                                  str(tmp_path / "C")])
    ranges = [ln for ln in r.output.splitlines() if ln.startswith("warning:") and "range" in ln]
    assert len(ranges) == 1 and "12.0-18.0 px = 6.0-9.0 um is too small" in ranges[0], r.output
    # a range where no bead is (1-2 um): the error says what the frame's beads measure
    r = CliRunner().invoke(main, ["beads", str(p), "--pixel-size", "0.5", "--radius-range", "1", "2", "-o",
                                  str(tmp_path / "D")])
    assert r.exit_code == 2 and re.search(r"beads measure about 10(\.\d)? um", r.output), r.output
    # --frames past the end of a 3-frame stack: said, not silent
    tifffile.imwrite(tmp_path / "three.tif", (np.stack([_example_image()] * 3) * 1000).astype(np.uint16))
    r = CliRunner().invoke(main, ["beads", str(tmp_path / "three.tif"), "--pixel-size", "0.5", "--interval", "1",
                                  "--frames", "0:10", "-o", str(tmp_path / "E")])
    assert r.exit_code == 0 and "reaches past the 3 frames" in r.output, r.output
    assert "3 frames: 12 tracks, 12 kept" in r.output
