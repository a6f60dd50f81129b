"""The tip outline of segment_packing (``hull_radius_px``, issue 14): it follows the edge beads' tips as they
shrink, where the half-level circle (``radius_px``) lags; ``radius_px`` itself is unchanged."""

import numpy as np
import pytest

from labkit.errors import ParameterError
from labkit.inference.outline import tip_outline
from labkit.measure.packing import hull_circle, segment_packing
from labkit.models.dem.packing import hexagonal_disk_count
from labkit.synth import outline_circle, render_beads, render_disk

PX = 8.0          # px per bead radius: the round trips' coarse case (docs/biot.md)
LOOK = dict(photons=300.0, read_noise=0.01, blur_px=1.2, gradient=(3e-4, -2e-4), vignetting=0.15)


def _frame(R, seed):
    # the 187-bead wet disk (delta_wet = 0.22) with every bead shrunk to radius R (centres fixed: the valleys
    # between edge beads deepen) and brightened as 1 / V, as a drying bead's dye concentrates
    p = hexagonal_disk_count(187, delta_wet=0.22)
    c = np.array([121.3, 124.6])
    img, _ = render_beads(p.positions * PX + c, np.full(p.M, R * PX), np.full(p.M, R**-3.0), (250, 244),
                          seed=seed, **LOOK)
    return segment_packing(img), p


def test_tip_outline_follows_shrinking_edge_beads():
    m0, p = _frame(1.0, seed=1)
    tip0 = tip_outline(p.positions, np.ones(p.M)) * PX
    env0 = outline_circle(p.positions, np.ones(p.M))[2] * PX
    for R in (0.95, 0.9, 0.85):
        m, _ = _frame(R, seed=2)
        d_tip = tip_outline(p.positions, np.full(p.M, R)) * PX - tip0
        d_env = outline_circle(p.positions, np.full(p.M, R))[2] * PX - env0
        # the hull moves with the exact tips: measured 0.95-1.02 of their motion (0.4-1.5 px); 15 % allows
        # the camera noise (a hull vertex sits on single rays, about 0.05 px each)
        assert (m.hull_radius_px - m0.hull_radius_px) / d_tip == pytest.approx(1.0, abs=0.15)
        # the half-level circle lags the exact envelope (0.62-0.88 measured): the reason for the hull
        assert (m.radius_px - m0.radius_px) / d_env < 0.92


def test_tip_outline_of_a_smooth_disk_is_its_radius():
    # no beads, no valleys: the hull of a disk's edge is the disk (within 0.3 px: the half-level edge of a
    # blurred disk of 80 px sits within 0.2 px of it; the hull's chords between 360 rays cut 0.003 px;
    # measured 80.01)
    img, _ = render_disk((200, 210), center=(101.3, 98.7), radius_px=80.0, seed=3)
    assert segment_packing(img).hull_radius_px == pytest.approx(80.0, abs=0.3)


def test_hull_circle_needs_three_points():
    with pytest.raises(ParameterError, match="at least 3"):
        hull_circle([0.0, 1.0], [0.0, 1.0], (0.5, 0.5))


def test_hull_circle_of_points_on_a_line_is_a_parameter_error():
    # a line has no hull to fit a circle to (it used to return a radius of 0)
    with pytest.raises(ParameterError, match="on a line"):
        hull_circle([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 2.0, 3.0], (1.5, 1.5))
