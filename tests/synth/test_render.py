"""The renderers of labkit.synth against exact geometry: coverage, outline, interpolation, camera effects."""

import math

import numpy as np
import pytest

from labkit.errors import ParameterError
from labkit.synth import dem_frames_at, outline_circle, render_beads, render_dem_frames, render_disk
from labkit.synth.swelling import swelling_stack

CLEAN = dict(photons=0, read_noise=0, blur_px=0.0, background=0.0)


def test_bead_coverage_matches_the_disk_areas():
    # noise-free, unblurred: the image sums to sum(brightness * pi r^2); supersampling 4 x 4 per px
    # leaves a boundary error of about one sub-pixel row along the perimeter, < 0.5 % here
    pos = np.array([[40.3, 52.7], [90.1, 60.2], [65.5, 110.9]])
    rad = np.array([12.0, 15.5, 9.25])
    bri = np.array([1.0, 2.0, 0.5])
    img, _ = render_beads(pos, rad, bri, (150, 130), supersample=4, **CLEAN)
    np.testing.assert_allclose(img.sum(), np.sum(bri * math.pi * rad**2), rtol=5e-3)


def test_outline_of_a_ring_of_touching_disks_is_its_outer_tangent_circle_within_the_valleys():
    # 12 unit disks on a circle of radius a, touching: the envelope lies between a + 1 (tips) and the
    # valley points; the robust fit drops no tip, so the fitted radius is between the two
    n = 12
    a = 1.0 / math.sin(math.pi / n)
    ang = 2 * math.pi * np.arange(n) / n
    pos = np.column_stack([a * np.cos(ang), a * np.sin(ang)]) + np.array([3.0, -2.0])
    cx, cy, R = outline_circle(pos, np.ones(n))
    valley = a * math.cos(math.pi / n)                 # tangent point of two neighbours, distance from centre
    assert abs(cx - 3.0) < 1e-9 and abs(cy + 2.0) < 1e-9   # symmetric: exact centre to round-off
    assert valley < R < a + 1.0


def test_render_truth_outline_is_the_outline_circle():
    pos = np.array([[60.0, 60.0], [80.0, 60.0], [70.0, 77.3]])
    rad = np.full(3, 10.0)
    _, tr = render_beads(pos, rad, np.ones(3), (140, 150), **CLEAN)
    assert tr["radius_px"] == pytest.approx(outline_circle(pos, rad)[2], abs=1e-12)


def test_disk_truth_radius_and_crack_angle():
    img, tr = render_disk((200, 210), center=(101.3, 98.6), radius_px=70.0, **CLEAN, supersample=4)
    # noise-free coverage: area over pi gives the radius (supersampling error < 0.1 px here)
    assert math.sqrt(img[img > 0].size / math.pi) == pytest.approx(70.0, abs=0.6)
    assert tr["radius_px"] == 70.0 and tr["n_cracks"] == 0


def test_vignetting_darkens_the_corners_by_the_given_fraction():
    # a small disk far from the centre and the corner, on a uniform background of 1
    img, _ = render_disk((101, 121), center=(100.0, 20.0), radius_px=2.0, background=1.0, photons=0,
                         read_noise=0, blur_px=0.0, vignetting=0.2)
    assert img[50, 60] == pytest.approx(1.0, abs=1e-6)          # frame centre: no fall-off
    assert img[0, 0] == pytest.approx(0.8, abs=1e-6)            # corner: 1 - vignetting


def test_noise_is_seeded():
    pos, rad = np.array([[30.0, 30.0]]), np.array([10.0])
    a, _ = render_beads(pos, rad, np.ones(1), (60, 64), seed=3)
    b, _ = render_beads(pos, rad, np.ones(1), (60, 64), seed=3)
    c, _ = render_beads(pos, rad, np.ones(1), (60, 64), seed=4)
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def _frames():
    pos0 = np.array([[0.0, 0.0], [2.0, 0.0]])
    f0 = {"tau": 0.0, "positions": pos0, "radii": np.ones(2), "psi": np.ones(2), "intact": np.ones(1, np.uint8)}
    f1 = {"tau": 0.5, "positions": 0.9 * pos0, "radii": np.full(2, 0.9), "psi": np.full(2, 0.5),
          "intact": np.zeros(1, np.uint8)}
    f2 = {"tau": 1.5, "positions": 0.8 * pos0, "radii": np.full(2, 0.8), "psi": np.zeros(2),
          "intact": np.zeros(1, np.uint8)}
    return [f0, f1, f2]


def test_dem_frames_at_is_exact_at_saved_frames_and_linear_between():
    fr = dem_frames_at(_frames(), [0.0, 0.25, 0.5, 1.0, 1.5])
    np.testing.assert_allclose([f["radii"][0] for f in fr], [1.0, 0.95, 0.9, 0.85, 0.8], atol=1e-12)
    np.testing.assert_allclose(fr[3]["positions"][1], [1.7, 0.0], atol=1e-12)
    assert fr[1]["intact"][0] == 1 and fr[3]["intact"][0] == 0   # a bond counts as broken from the next frame


def test_dem_frames_at_refuses_times_outside_the_run():
    with pytest.raises(ParameterError, match="tau must lie within"):
        dem_frames_at(_frames(), [2.0])


def test_render_dem_frames_drift_and_brightness():
    # the truth centre moves by drift_px per frame; beads brighten as 1 / V_hat
    S = 1.4
    fr = _frames()
    imgs, tr = render_dem_frames(fr, S=S, shape=(60, 80), px_per_R=8.0, drift_px=(0.5, -0.25), **CLEAN)
    np.testing.assert_allclose(np.diff([t["center_x"] for t in tr]), 0.5, atol=1e-9)
    np.testing.assert_allclose(np.diff([t["center_y"] for t in tr]), -0.25, atol=1e-9)
    v_dry = S**-3
    # the brightest pixel of the dry frame is 1 / V_dry (pixels fully inside a bead)
    assert imgs[2].max() == pytest.approx(1.0 / v_dry, rel=1e-5)
    assert [t["tau"] for t in tr] == [0.0, 0.5, 1.5]


def test_swelling_stack_ends_at_the_wet_radius():
    # long after t0 the sphere uptake is complete: each bead's area is pi (R_wet / px)^2
    frames, truth = swelling_stack(2, shape=(120, 130), times_s=np.array([0.0, 1e5]), pixel_size_um=2.0,
                                   R_wet_um=(30.0, 32.0), seed=1, **CLEAN)
    area = float(np.sum(frames[-1] > 0.5))
    expected = float(np.sum(math.pi * (truth["R_wet_um"] / 2.0) ** 2))
    assert area == pytest.approx(expected, rel=0.02)            # pixelation of two 15 px disks: < 2 %


def test_the_camera_keywords_are_in_both_signatures_and_others_are_refused():
    import inspect

    camera = ["background", "gradient", "blur_px", "photons", "read_noise", "polarity", "seed", "vignetting"]
    for fn in (render_disk, render_beads):
        params = inspect.signature(fn).parameters
        assert all(params[k].kind is inspect.Parameter.KEYWORD_ONLY for k in camera)
    assert inspect.signature(render_disk).parameters["blur_px"].default == 1.2    # the documented default
    with pytest.raises(TypeError, match=r"render_beads\(\) got an unexpected keyword argument 'bogus'"):
        render_beads(np.array([[5.0, 5.0]]), np.ones(1), np.ones(1), (10, 10), bogus=1)
    img, _ = render_disk((40, 40), center=(20.0, 20.0), radius_px=10.0, background=0.5, blur_px=0, photons=0,
                         read_noise=0)
    assert img[0, 0] == np.float32(0.5)                               # no noise: the corner is the background
