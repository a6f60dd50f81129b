"""Round-trip tests of the packing measurements on synthetic frames with known truth."""

import numpy as np
import pytest

from labkit.measure.cracks import crack_events, find_cracks
from labkit.measure.fluorescence import intensity_gradient
from labkit.measure.packing import segment_packing
from labkit.synth import Crack, render_disk

# varied looks so that the code is not tuned to one: sizes, offsets, noise, background
# gradients, blur, polarity, non-square frames
LOOKS = [
    dict(shape=(448, 448), center=(223.7, 224.3), radius_px=150.0, photons=300, gradient=(0.0, 0.0)),
    dict(shape=(400, 520), center=(270.2, 190.6), radius_px=131.3, photons=80, gradient=(6e-4, -4e-4)),
    dict(shape=(512, 512), center=(250.5, 262.9), radius_px=201.7, photons=40, blur_px=2.0, read_noise=0.03),
    dict(shape=(448, 480), center=(231.1, 220.4), radius_px=160.2, polarity="dark", background=1.6,
         gradient=(-5e-4, 3e-4)),
]
CRACKS = [(), (Crack(40, 9, 0.3),), (Crack(-100, 6, 0.2), Crack(75, 12, 0.35), Crack(170, 5, 0.25))]


@pytest.mark.parametrize("look", range(len(LOOKS)))
@pytest.mark.parametrize("cracks", range(len(CRACKS)))
def test_outline_radius_crack_angle_and_count(look, cracks):
    img, truth = render_disk(**LOOKS[look], cracks=CRACKS[cracks], supersample=2, seed=look * 7 + cracks)
    m = segment_packing(img)
    # targets of the issue: radius within 1 %, crack angle within 3 degrees, crack count right
    assert m.radius_px == pytest.approx(truth["radius_px"], rel=0.01)
    assert abs(m.center_x - truth["center_x"]) < 0.5 and abs(m.center_y - truth["center_y"]) < 0.5
    total, found = find_cracks(m.solid, m.center_x, m.center_y, m.radius_px)
    assert abs(total - truth["crack_angle_deg"]) < 3.0
    assert len(found) == truth["n_cracks"]
    for c in found:  # positions within 2 degrees of a true crack
        assert min(abs((c.angle_deg - t.angle_deg + 180) % 360 - 180) for t in CRACKS[cracks]) < 2.0


def test_radius_is_subpixel_on_a_clean_image():
    # no noise, mild blur: the half-maximum edge with a robust circle fit, ~0.05 px
    img, truth = render_disk(shape=(300, 340), center=(170.3, 149.6), radius_px=97.4, photons=0, read_noise=0,
                             supersample=4)
    m = segment_packing(img)
    assert m.radius_px == pytest.approx(truth["radius_px"], abs=0.1)


@pytest.mark.parametrize("inner,outer,profile", [(1.0, 1.0, "step"), (1.0, 1.3, "step"), (1.2, 1.0, "step"),
                                                 (0.8, 1.4, "smooth"), (1.0, 2.0, "smooth"), (1.3, 1.0, "smooth")])
def test_intensity_gradient_within_0_03(inner, outer, profile):
    # a sharp step at 0.9 R is blurred across the 15 px outer band (its bias grows with the step:
    # -0.045 for a 0.8 -> 1.4 step at R = 150 px); drying packings have smooth profiles
    img, truth = render_disk(inner=inner, outer=outer, profile=profile, cracks=(Crack(10, 8, 0.3),),
                             gradient=(3e-4, 2e-4), supersample=2, seed=3)
    m = segment_packing(img)
    g, _ = intensity_gradient(img, m.mask, m.center_x, m.center_y, m.radius_px)
    assert abs(g - truth["intensity_gradient"]) < 0.03   # the target


def test_translation_moves_only_the_centre():
    a, _ta = render_disk(center=(200.2, 210.7), supersample=2, seed=1)
    b, _tb = render_disk(center=(231.9, 187.3), supersample=2, seed=1)
    ma, mb = segment_packing(a), segment_packing(b)
    assert mb.radius_px == pytest.approx(ma.radius_px, abs=0.1)
    assert mb.center_x - ma.center_x == pytest.approx(31.7, abs=0.1)


def test_empty_frame_is_a_clear_error():
    from labkit.errors import InputFileError

    with pytest.raises(InputFileError, match="uniform"):
        segment_packing(np.zeros((50, 60), np.float32))


def test_colour_photograph_dark_disk_on_bright_background():
    # a camera-like frame: dark disk on a bright, unevenly lit background, as RGB then luminance
    img, _truth = render_disk(shape=(420, 500), center=(251.3, 207.8), radius_px=140.0, polarity="dark",
                             background=2.0, inner=1.2, outer=1.2, gradient=(8e-4, 0.0), photons=150,
                             supersample=2, seed=5)
    rgb = np.stack([img * 0.9, img, img * 0.8], axis=-1)
    from labkit.io.stack import _to_grey

    m = segment_packing(_to_grey(rgb, None, "test"))
    assert m.polarity == "dark"
    assert m.radius_px == pytest.approx(140.0, rel=0.01)


def test_crack_events():
    t = np.arange(10.0)
    a = np.array([0, 0, 3, 8, 12, 9, 4, 1, 0, 0])
    ev = crack_events(t, a)
    # angle only (issue 4's keys): closed when the angle falls below a tenth of its maximum (1 < 1.2)
    assert {k: ev[k] for k in ("max_angle_deg", "time_max_angle_s", "opening_time_s", "closure_time_s")} == \
        {"max_angle_deg": 12.0, "time_max_angle_s": 4.0, "opening_time_s": 2.0, "closure_time_s": 7.0}
    assert (ev["first_opening_frame"], ev["max_frame"], ev["closure_frame"]) == (2, 4, 7)




