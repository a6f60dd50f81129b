"""Partly seen beads (issue 15): beads at the soft edge of a vignetted field keep a sharp edge on one side only.

The frame is a hexagonal monolayer of touching bright beads (radius 18-19 px, gaps of about 3 px) seen through a
round aperture whose illumination falls as ``erfc`` over 25 px around a radius of 140 px: the beads whose centre
lies about on that radius are half lit, their outer half fading into the dark. Their half-level rays scatter and
the circles fail the checks; `labkit.measure.beads._arc_circles` fits the arc of sharp edge that is seen.
"""

import numpy as np
import pytest
from scipy.special import erfc

from labkit.measure.beads import _arc_circles, detect_beads
from labkit.synth import render_beads


def _aperture_frame(seed, R=20.0, n=420, ap=140.0, w=25.0):
    rng = np.random.default_rng(seed)
    pts = [(n / 2 + (i + 0.5 * (j % 2)) * (2 * R + 1.0), n / 2 + j * (2 * R + 1.0) * np.sqrt(3) / 2)
           for j in range(-12, 13) for i in range(-12, 13)]
    pos = np.array([p for p in pts if -R < p[0] < n + R and -R < p[1] < n + R]) + rng.uniform(-0.3, 0.3, (1, 2))
    rad = R - 1 + rng.uniform(-1.0, 0.0, len(pos))
    img, _ = render_beads(pos, rad, np.ones(len(pos)), (n, n), photons=1e6, read_noise=0.0, background=0.0,
                          seed=seed)
    yy, xx = np.mgrid[:n, :n]
    lit = 0.5 * erfc((np.hypot(xx - n / 2, yy - n / 2) - ap) / w)
    img = 0.05 + img * lit + 0.01 * rng.normal(size=img.shape)
    return img, pos, rad, np.hypot(pos[:, 0] - n / 2, pos[:, 1] - n / 2)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_half_lit_beads_at_the_aperture_edge_are_found_by_their_arc(seed):
    img, pos, rad, rho = _aperture_frame(seed)
    d = detect_beads(img, radius_range_px=(14, 28), polarity="bright")
    dist = np.hypot(d.x_px.to_numpy()[:, None] - pos[None, :, 0], d.y_px.to_numpy()[:, None] - pos[None, :, 1])
    k, dmin = dist.argmin(axis=1), dist.min(axis=1)
    on_bead = dmin < 0.25 * rad[k]
    assert on_bead.all()                                   # no circle off a bead
    lit = rho <= 140                                       # centres inside the half-illumination radius
    assert set(np.flatnonzero(lit)) <= set(k)              # every lit bead found
    part = d.partial.to_numpy()
    # measured on seeds 0-2: 6 partly seen beads each, their centres on the half-illumination radius (142 px from
    # the aperture's centre), within 0.05 r of the truth, radii 0.4-1.1 px (2-6 %) small: the steepest descent of
    # the edge times the falling illumination lies inside the edge (the fall adds to the edge's slope there). Hence
    # 8 % for their radii, against 0.35 px for the wholly seen beads (measured at most 0.33 px)
    assert part.sum() >= 4
    assert np.all(np.abs(rho[k[part]] - 140) < 25)         # on the aperture's edge, not in the lit centre
    assert np.all(dmin[part] < 0.1 * rad[k[part]])
    assert np.all(np.abs(d.radius_px.to_numpy()[part] - rad[k[part]]) < 0.08 * rad[k[part]])
    assert np.all(np.abs(d.radius_px.to_numpy()[~part] - rad[k[~part]]) < 0.35)


def test_arc_of_a_half_lit_disk_and_nothing_on_noise():
    # one disk of radius 30 px, its left half fading out: the arc fit's centre within 1 px, radius within 1.5 px;
    # on pure noise no arc spans a third of a circle with 20 rays
    n = 160
    yy, xx = np.mgrid[:n, :n]
    disk = (np.hypot(xx - 80.3, yy - 79.6) < 30).astype(float)
    from scipy.ndimage import gaussian_filter

    img = gaussian_filter(disk, 1.2) * np.clip((xx - 50) / 60, 0, 1) + 0.01 * np.random.default_rng(3).normal(
        size=(n, n))
    out = _arc_circles(img, np.array([[90.0, 80.0, 20.0]]), "bright")[0]
    assert abs(out[0] - 80.3) < 1 and abs(out[1] - 79.6) < 1 and abs(out[2] - 30) < 1.5
    assert out[4] >= 120 and out[3] >= 20
    noise = np.random.default_rng(4).normal(size=(n, n))
    arcs = _arc_circles(noise, np.array([[80.0, 80.0, 20.0], [60.0, 90.0, 15.0]]), "bright")
    assert not np.any((arcs[:, 4] >= 120) & (arcs[:, 3] >= 20))
    # nor with three descents a ray (the rings' path): the next two must stand out of the noise (without that
    # rule, 25 and 33 rays of 64 lay on some circle here)
    arcs = _arc_circles(noise, np.array([[80.0, 80.0, 20.0], [60.0, 90.0, 15.0]]), "bright", n_alt=3)
    assert not np.any((arcs[:, 4] >= 120) & (arcs[:, 3] >= 20))
    out = _arc_circles(img, np.array([[90.0, 80.0, 20.0]]), "bright", n_alt=3)[0]
    assert abs(out[0] - 80.3) < 1 and abs(out[1] - 79.6) < 1 and abs(out[2] - 30) < 1.5


@pytest.mark.parametrize("level", [0.35, 0.4])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_dim_bead_beside_bright_ones_is_found_from_its_off_centre_seed(level, seed):
    # a bead at 0.35-0.4 of its three bright neighbours' level, touching one of them: on its side facing them it
    # falls under the seeds' local threshold (half-way to the bright level within 1.5 rmax), so its seed is the
    # peak of the part left, off-centre (27 px at 0.4) and shallow (18 px for a radius of 48); its edge is sharp
    # all round and its refined circle right (0.05 px), but the centre moves by over half the seed's depth. The
    # seed's empty disk lies inside the refined circle, which is enough (`_accept`). Measured with seeds 0-3: found
    # at levels 0.35-0.5 (radius within 0.05 px), missed at 0.3 (and at 0.35-0.4 without the rule), no circle off a
    # bead.
    pos = np.array([[80.0, 100.0], [80.0, 200.0], [170.0, 150.0], [268.0, 150.0]])
    rad = np.array([50.0, 50.0, 50.0, 48.0])
    img, _ = render_beads(pos, rad, np.array([1.0, 1.0, 1.0, level]), (300, 520), photons=1e5, read_noise=0.01,
                          background=0.05, seed=seed)
    d = detect_beads(img, radius_range_px=(20, 60), polarity="bright")
    dist = np.hypot(d.x_px.to_numpy()[:, None] - pos[None, :, 0], d.y_px.to_numpy()[:, None] - pos[None, :, 1])
    k = dist.argmin(axis=1)
    assert len(d) == 4 and (dist.min(axis=1) < 2.0).all() and set(k) == {0, 1, 2, 3}
    assert np.abs(d.radius_px.to_numpy() - rad[k]).max() < 0.5
