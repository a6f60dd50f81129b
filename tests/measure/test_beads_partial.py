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
    # the dim-edge pass's circles (n_edge 0: beads further out, mostly in the dark, placed by their lit cap's sharp
    # side) within 0.3 of the radius and 15 % of it (measured on seeds 0-2: 12 a frame, at most 0.27 r off, radii
    # 0.88-0.97); the rest as before
    dim = d[d.n_edge == 0]
    dd = np.hypot(dim.x_px.to_numpy()[:, None] - pos[None, :, 0], dim.y_px.to_numpy()[:, None] - pos[None, :, 1])
    kd = dd.argmin(axis=1)
    assert np.all(dd.min(axis=1) < 0.3 * rad[kd]) and np.all(np.abs(dim.radius_px.to_numpy() / rad[kd] - 1) < 0.15)
    d = d[d.n_edge > 0]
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


def _lit_field(lit=True, seed=0):
    """Bright beads of radius 30 px (5 % polydisperse, gaps 2 px) on 600 x 800 px, seen through a field stop: the
    light ``0.5 erfc((rho - 250) / 40)`` of the distance from the middle (``lit=False``: uniform), blur 2 px,
    300 photons, scaled to 8 bits; and the true centres and radii."""
    from scipy.special import erfc

    from labkit.synth import render_beads
    from labkit.synth._placement import dense_disks

    rng = np.random.default_rng(seed)
    shape = (600, 800)
    pos, rad = dense_disks(shape, 30.0, 0.05, rng, gap=2.0)
    clean, _ = render_beads(pos, rad, np.ones(len(pos)), shape, photons=0, read_noise=0, background=0.2, blur_px=2.0)
    yy, xx = np.mgrid[:shape[0], :shape[1]]
    light = 0.5 * erfc((np.hypot(xx - 400, yy - 300) - 250) / 40) if lit else np.ones(shape)
    img = rng.poisson(clean * light * 300) / 300 + rng.normal(0, 0.01, shape)
    return (img / img.max() * 255).astype(np.float32), pos, rad


def test_dim_beads_at_a_vignetted_field_s_edge_are_added_on_beads():
    # the dim-edge pass (labkit.measure._dimedge) on a synthetic field stop: every circle it adds lies on a true
    # bead in the fade (light under a half), its centre within 0.6 of the radius and its radius 0.7-1.15 of the
    # true one (measured on seed 0: 9 circles, 0.23-0.51 r off, the circle placed by the lit cap's sharp side, and
    # 0.72-1.04 of the radius); the same beads lit evenly get none (the pass's vignetting gate)
    from scipy.special import erfc

    from labkit.measure.beadscale import estimate_bead_scale

    img, pos, rad = _lit_field()
    s = estimate_bead_scale(img)
    det = detect_beads(img, radius_range_px=s.radius_range_px, polarity=s.polarity)
    add = det[det.n_edge == 0]
    assert len(add) >= 5 and add.partial.all()
    d = np.hypot(add.x_px.to_numpy()[:, None] - pos[:, 0], add.y_px.to_numpy()[:, None] - pos[:, 1])
    j = d.argmin(axis=1)
    assert np.all(d[np.arange(len(add)), j] < 0.6 * rad[j])
    assert np.all((add.radius_px.to_numpy() / rad[j] > 0.7) & (add.radius_px.to_numpy() / rad[j] < 1.15))
    assert np.all(0.5 * erfc((np.hypot(pos[j, 0] - 400, pos[j, 1] - 300) - 250) / 40) < 0.5)
    flat, _, _ = _lit_field(lit=False)
    s = estimate_bead_scale(flat)
    assert (detect_beads(flat, radius_range_px=s.radius_range_px, polarity=s.polarity).n_edge > 0).all()
