"""Cracks, pores, clusters and crack networks (labkit.measure.cracks), on drawn masks, rendered
packings, labkit's own DEM runs of Fig. 4 and a real photograph with a hand mask."""

import os
from pathlib import Path

import numpy as np
import pytest

from labkit.measure.cracks import CrackThresholds, crack_events, crack_network, measure_cracks, observed_regime
from labkit.measure.packing import segment_packing
from labkit.measure.scale import bead_scale
from labkit.measure.timelapse import AnalysisOptions, measure_frame
from labkit.synth import render_beads

# ../shared/real_data beside the clone (or $LABKIT_REAL_DATA): not in the repository
REAL = next((p for p in (Path(os.environ.get("LABKIT_REAL_DATA", "/nonexistent")),
                         Path(__file__).resolve().parents[3] / "shared" / "real_data",
                         Path("/work/shared/real_data")) if p.is_dir()), Path("/nonexistent"))


# -- crack networks on drawn masks ---------------------------------------------------------------------

def test_network_junction_kinds_and_cells():
    m = np.zeros((200, 300), bool)
    m[99:102, 10:290] = True            # a horizontal crack
    m[10:100, 79:82] = True             # ends on it from above: T
    assert crack_network(m).junctions["kind"].tolist() == ["T"]
    m = np.zeros((200, 300), bool)
    cx, cy = 150, 100                   # three branches 120 degrees apart: Y
    for a in (90, 210, 330):
        t = np.linspace(0, 60, 400)
        x = np.rint(cx + t * np.cos(np.radians(a))).astype(int)
        y = np.rint(cy - t * np.sin(np.radians(a))).astype(int)
        for d in (-1, 0, 1):
            m[y + d, x] = True
    j = crack_network(m).junctions
    assert j["kind"].tolist() == ["Y"]
    # found at its centre, within the crack's half width + 2 px
    assert np.hypot(j["x_px"].iloc[0] - cx, j["y_px"].iloc[0] - cy) < 4
    # X: two crossing cracks
    x = np.zeros((120, 120), bool)
    x[59:62, 5:115] = True
    x[5:115, 59:62] = True
    assert crack_network(x).junctions["kind"].tolist() == ["X"]


def test_network_cells_are_the_enclosed_regions():
    m = np.zeros((100, 140), bool)
    m[10:13, 10:130] = m[87:90, 10:130] = True   # a 3 px wide frame
    m[10:90, 10:13] = m[10:90, 127:130] = True
    m[10:90, 69:72] = True                       # split in two
    cells = crack_network(m, pixel_size_um=0.5).cells
    # the two rooms: rows 13..86 (74) x cols 13..68 (56) and 72..126 (55), counted by hand
    assert sorted(cells["area_px"].astype(int)) == [74 * 55, 74 * 56]
    np.testing.assert_allclose(cells["area_um2"], cells["area_px"] * 0.25)
    poly = cells["polygon"].iloc[0]
    assert poly.shape[1] == 2 and len(poly) == 4   # a rectangle: four vertices


def test_network_segment_length_width_and_orientation():
    m = np.zeros((200, 200), bool)
    for d in range(-2, 3):                       # a 45 degree line, about 5 / sqrt(2) ... 5 px wide
        idx = np.arange(30, 170)
        m[np.clip(200 - idx + d, 0, 199), idx] = True
    seg = crack_network(m, pixel_size_um=2.0).segments
    s = seg.iloc[seg["length_px"].idxmax()]
    # drawn from (30, 170) to (169, 31): 139 sqrt(2) = 196.6 px; the skeleton loses up to a half
    # width at each end (2.5 px)
    assert s["length_px"] == pytest.approx(139 * np.sqrt(2), abs=6)
    assert s["orientation_deg"] == pytest.approx(45, abs=2)   # y up: rising to the right
    assert 2.5 < s["mean_width_px"] < 5.5                    # 5 rows thick along the vertical: 3.5 px across
    assert s["length_um"] == pytest.approx(2 * s["length_px"])


def test_network_of_an_empty_mask_is_empty():
    net = crack_network(np.zeros((50, 50), bool))
    assert len(net.segments) == 0 and len(net.junctions) == 0 and len(net.cells) == 0


def test_network_rejects_bad_pixel_size():
    from labkit.errors import ParameterError

    with pytest.raises(ParameterError, match="pixel_size_um"):
        crack_network(np.zeros((10, 10), bool), pixel_size_um=-1)


@pytest.mark.skipif(not (REAL / "crackenpy_slag_crack.png").exists(), reason="../shared/real_data not found")
def test_real_slag_crack_overlaps_the_hand_mask():
    import cv2
    import tifffile

    img = cv2.imread(str(REAL / "crackenpy_slag_crack.png"))[..., ::-1]
    truth = tifffile.imread(REAL / "crackenpy_slag_crack_mask.tiff") == 2       # class 2: crack
    net = crack_network(img)
    iou = (net.mask & truth).sum() / (net.mask | truth).sum()
    # measured IoU 0.66 (precision 0.91, recall 0.71: the hand mask is wider than the dark core of the
    # thin branch); 0.55 leaves room for library versions without letting a broken segmentation pass
    assert iou > 0.55
    # the photo shows one Y-shaped network: a junction where the thin branch meets the wide crack
    assert len(net.junctions) >= 1 and net.segments["length_px"].max() > 150


# -- packings drawn from beads ------------------------------------------------------------------------

def _patch(shift_px=0.0, R=8.0, seed=2):
    d = 2 * R
    pos = np.array([[40 + d * i + R * (j % 2), 40 + d * np.sqrt(3) / 2 * j] for i in range(10) for j in range(11)])
    pos[pos[:, 0] > 110, 0] += shift_px
    img, _ = render_beads(pos, np.full(len(pos), R), np.ones(len(pos)), (240, 260), seed=seed)
    return img


@pytest.mark.parametrize("shift", [0.0, 1.0])
def test_touching_beads_have_pores_not_cracks(shift):
    # touching (and 1 px = R/8 apart: below the quarter-radius gap) beads: pores only, one cluster
    m = segment_packing(_patch(shift))
    cf = measure_cracks(m.flat, m.solid, m.center_x, m.center_y, 8.0, level=m.level, blur_sigma_px=m.edge_sigma_px)
    assert cf.n_cracks == 0 and cf.n_clusters == 1
    assert cf.pore_area_px > 0


def test_parts_further_apart_than_the_outline_bridges_are_two_clusters():
    # 14 px = 1.75 R: wider than the outline's closing bridges (1.2 R), so the gap lies outside the
    # outline (no crack), but the two parts are still two clusters
    m = segment_packing(_patch(14.0))
    cf = measure_cracks(m.flat, m.solid, m.center_x, m.center_y, 8.0, level=m.level, blur_sigma_px=m.edge_sigma_px)
    assert cf.n_clusters == 2


@pytest.mark.parametrize("shift", [4.0, 8.0])
def test_a_pulled_apart_column_is_a_crack_between_two_clusters(shift):
    m = segment_packing(_patch(shift))
    cf = measure_cracks(m.flat, m.solid, m.center_x, m.center_y, 8.0, level=m.level, blur_sigma_px=m.edge_sigma_px)
    assert cf.n_clusters == 2
    sizes = sorted(c["size_beads"] for c in cf.clusters)
    # 50 and 60 beads (x <= 110 before the shift: 5 per even row, 4 per odd row, of 11 rows); a
    # cluster's area over pi R^2 counts the pores of a hexagonal patch, 2 sqrt(3) / pi = 1.10 bead
    # areas per bead, less the scalloped edge: within 10 %
    assert sizes[0] == pytest.approx(1.10 * 50, rel=0.1) and sizes[1] == pytest.approx(1.10 * 60, rel=0.1)
    # the crack runs top to bottom and meets the outline at both ends
    big = max(cf.cracks, key=lambda c: c["area_px"])
    assert big["n_mouths"] == 2 and big["meets_outline"]
    assert 60 < big["orientation_deg"] < 120


def test_bead_scale_of_a_hexagonal_patch():
    for R in (6.0, 9.0, 14.0):
        d = 2 * R
        pos = np.array([[20 + d * i + R * (j % 2), 20 + d * np.sqrt(3) / 2 * j] for i in range(int(300 / d))
                        for j in range(int(300 / d / 0.87))])
        img, _ = render_beads(pos, np.full(len(pos), R), np.ones(len(pos)), (340, 340), seed=3)
        s = bead_scale(img, 170.0, 170.0, 150.0)
        # half the lattice spacing: within 5 % (the parabolic peak on a 1 px grid)
        assert s.radius_px == pytest.approx(R, rel=0.05)


@pytest.mark.parametrize("centre", [(float("nan"), 50.0), (50.0, float("inf"))])
def test_bead_scale_refuses_a_centre_that_is_not_finite(centre):
    from labkit.errors import ParameterError

    with pytest.raises(ParameterError, match=r"center_[xy] must be a finite number"):
        bead_scale(np.zeros((100, 100)), *centre, 40.0)


@pytest.mark.parametrize("kw", [{"time_s": [0, 1]}, {"crack_area_fraction": [0.0, 0.1]}, {"n_clusters": [1, 2]}])
def test_crack_events_refuses_series_of_other_lengths(kw):
    from labkit.errors import ParameterError

    args = {"time_s": [0, 1, 2], "total_angle_deg": [0.0, 3.0, 8.0], **kw}
    with pytest.raises(ParameterError, match=next(iter(kw))):
        crack_events(args.pop("time_s"), args.pop("total_angle_deg"), **args)


def test_no_packing_and_all_cracks_are_flagged():
    r = measure_frame(np.zeros((80, 80), np.float32), 3, AnalysisOptions())
    assert r.status == "no packing" and r.error
    # a frame of scattered beads far apart: the packing is all voids
    rng = np.random.default_rng(4)
    pos = rng.uniform(30, 230, (12, 2))
    img, _ = render_beads(pos, np.full(12, 6.0), np.ones(12), (260, 260), seed=1)
    r = measure_frame(img, 0, AnalysisOptions(bead_radius_px=6.0))
    assert r.status in ("all cracks", "ok")
    assert np.isfinite(r.crack_area_fraction)


def test_events_and_regime_rules():
    ev = crack_events(np.arange(6) * 10.0, [0, 0, 5, 9, 2, 0], crack_area_fraction=[0, 0, .01, .03, .005, 0],
                      n_clusters=[1, 1, 1, 1, 1, 1])
    assert (ev["first_opening_frame"], ev["max_frame"], ev["closure_frame"]) == (2, 3, 5)
    assert ev["first_opening_time_s"] == 20.0
    # reopening after a closed frame is not a closure
    ev = crack_events(np.arange(5.0), [0, 3, 0, 4, 4], crack_area_fraction=[0, .01, 0, .02, .02])
    assert ev["closure_frame"] is None
    assert observed_regime([0, 0], [1, 1], [0, 0])["regime"] == "NC"
    assert observed_regime([0, 3, 0], [1, 1, 1], [0, .01, 0])["regime"] == "RC"
    assert observed_regime([0, 3, 0], [1, 1, 2], [0, .01, 0])["regime"] == "IC"    # clusters remain
    assert observed_regime([0, 3, 1], [1, 1, 1], [0, .01, .002])["regime"] == "IC"  # a crack stays open
    # an unmeasured last frame is skipped
    assert observed_regime([0, 3, 0, 9], [1, 1, 1, 0], [0, .01, 0, .9], valid=[1, 1, 1, 0])["regime"] == "RC"


def test_thresholds_move_in_the_stated_direction():
    t = CrackThresholds()
    more, fewer = t.moved(-1), t.moved(+1)
    assert more.min_gap < t.min_gap < fewer.min_gap
    assert more.level(8.0, 1.6) > t.level(8.0, 1.6) > fewer.level(8.0, 1.6)   # a higher level: more void
    # the dip of a quarter-radius gap: 1 - erf(2 / (2 sqrt(2) 1.6)) = 1 - erf(0.442) = 0.532 at R = 8 px, sigma = 1.6 px
    assert t.level(8.0, 1.6) == pytest.approx(0.532, abs=1e-3)


# -- labkit's own DEM runs of Fig. 4, rendered --------------------------------------------------------------

RUNS = {"NC": dict(Bi=0.3, F_fr=0.003), "RC": dict(Bi=20.0, F_fr=0.003), "IC": dict(Bi=20.0, F_fr=0.05),
        "IC-clusters": dict(Bi=5.0, F_fr=0.1)}


@pytest.fixture(scope="module")
def dem_runs():
    """The DEM runs (S = 1.4, delta_wet = 0.22, M = 187), about 3-8 s each, computed once."""
    from labkit.models.dem.simulate import simulate

    return {k: simulate(1.4, v["Bi"], 0.22, M=187, F_fr=v["F_fr"], n_frames=60) for k, v in RUNS.items()}


def _gaps(fr, bonds):
    """Gaps of the bonded pairs over their mean radius, and which are broken."""
    p, R = fr["positions"], fr["radii"]
    d = np.hypot(*(p[bonds[:, 0]] - p[bonds[:, 1]]).T)
    return (d - R[bonds[:, 0]] - R[bonds[:, 1]]) / (0.5 * (R[bonds[:, 0]] + R[bonds[:, 1]])), fr["intact"] == 0


def _dem_clusters(fr, bonds, max_gap):
    """Clusters of the DEM's contact graph: intact bonds and pairs closer than ``max_gap`` bead radii."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    g, _ = _gaps(fr, bonds)
    e = (fr["intact"] == 1) | (g <= max_gap)
    n = len(fr["radii"])
    return connected_components(coo_matrix((np.ones(e.sum()), (bonds[e, 0], bonds[e, 1])), shape=(n, n)),
                                directed=False)[0]


def _measure(run, px_per_R, frames=None, seed=5):
    """Render the run's frames (noise, blur) and measure them as ``labkit analyze`` does: the bead scale
    is the median over 9 evenly spaced frames of the whole run, then every frame is measured with it."""
    from labkit.synth import render_dem_frames

    side = int(2.4 * np.sqrt(187) * px_per_R) + 20

    def render(ks):
        return render_dem_frames([run.frames[k] for k in ks], S=1.4, shape=(side, side), px_per_R=px_per_R,
                                 photons=300, read_noise=0.01, blur_px=1.2, seed=seed)[0]

    ks = list(range(len(run.frames))) if frames is None else list(frames)
    probe = np.linspace(0, len(run.frames) - 1, 9).round().astype(int)
    base = AnalysisOptions(sensitivity=False)
    rb = float(np.nanmedian([measure_frame(im, 0, base).bead_scale_px for im in render(probe)]))
    opts = AnalysisOptions(bead_radius_px=rb, sensitivity=False)
    return [measure_frame(im, k, opts) for k, im in enumerate(render(ks))], rb


def _first_true(run, frames):
    """First frame (index into ``frames``) where a broken pair's gap reaches a quarter bead radius."""
    for i, k in enumerate(frames):
        g, br = _gaps(run.frames[k], run.bonds)
        if br.any() and g[br].max() >= 0.25:
            return i
    return None


def _check_regime_and_first_crack(run, name, px_per_R, frames):
    res, rb = _measure(run, px_per_R, frames)
    # the bead scale is half the DEM's centre distance: 0.89 of the wet radius down to the dry 0.71
    assert 0.65 * px_per_R < rb < 0.95 * px_per_R
    reg = observed_regime([r.n_cracks for r in res], [r.n_clusters for r in res], [r.crack_area_fraction for r in res])
    assert reg["regime"] == name.split("-")[0], reg
    first = next((i for i, r in enumerate(res) if r.n_cracks > 0 or r.n_clusters > 1), None)
    true = _first_true(run, frames)
    if true is None:
        assert first is None
    else:
        assert first is not None and abs(first - true) <= 2, (first, true)   # the target: 2 frames
    return res


def test_dem_rc_run_is_rc_and_the_first_crack_is_on_time(dem_runs):
    # the fast representative: the RC run at 8 px per bead radius, every other saved frame
    run = dem_runs["RC"]
    _check_regime_and_first_crack(run, "RC", 8.0, list(range(0, len(run.frames), 2)))


@pytest.mark.slow
@pytest.mark.parametrize("px_per_R", [8.0, 12.0, 16.0])
@pytest.mark.parametrize("name", ["NC", "RC", "IC"])
def test_dem_runs_observed_regime_and_first_crack(dem_runs, name, px_per_R):
    run = dem_runs[name]
    _check_regime_and_first_crack(run, name, px_per_R, list(range(len(run.frames))))


@pytest.mark.slow
@pytest.mark.parametrize("name,px_per_R", [("IC", 12.0), ("IC-clusters", 12.0), ("IC-clusters", 16.0)])
def test_dem_ic_final_clusters_match_the_contact_graph(dem_runs, name, px_per_R):
    run = dem_runs[name]
    last = len(run.frames) - 1
    res, _ = _measure(run, px_per_R, [last])
    measured = res[0].n_clusters
    # pairs the image can tell apart: gaps of a quarter bead radius (the first-crack criterion)
    seen = _dem_clusters(run.frames[last], run.bonds, 0.25)
    assert abs(measured - seen) <= 0.1 * seen, (measured, seen)              # the 10 %
    if name == "IC-clusters":
        # and the DEM's own contact graph (contact_tol = 0.0022 R_wet): 15 clusters, one of them a pair
        # of beads 0.1-0.25 R apart that the image does not resolve
        strict = _dem_clusters(run.frames[last], run.bonds, 0.0022)
        assert abs(measured - strict) <= 0.1 * strict, (measured, strict)


# -- the pieces behind the speed-ups (issue 13 item 7) and bad input to the legacy ring readout --------------

def test_runs_of_each_row_are_joined_across_the_end():
    from labkit.measure.cracks import _runs_rows

    occ = np.zeros((4, 10), bool)
    occ[0, [0, 1, 8, 9]] = True          # one run across the end: bins 8, 9, 10, 11 (= 8, 9, 0, 1)
    occ[1, [2, 3, 6]] = True             # two runs
    occ[2] = True                        # the whole circle
    assert _runs_rows(occ) == [[(8, 11)], [(2, 3), (6, 6)], [(0, 9)], []]


def test_pixel_labels_are_numbered_as_skimage_numbers_them():
    # the reference is scikit-image's own labelling (raster order of each component's first pixel),
    # on random masks where OpenCV's block scan meets components in another order
    from skimage.measure import label

    from labkit.measure.cracks import _label_pixels

    rng = np.random.default_rng(3)
    for _ in range(50):
        m = rng.random((int(rng.integers(1, 40)), int(rng.integers(1, 40)))) < rng.random() * 0.6
        y, x = np.nonzero(m)
        assert np.array_equal(_label_pixels(m.shape, y, x), label(m, connectivity=2)[y, x])


def test_network_degree_of_a_plus_is_four_and_a_corner_is_not_a_junction():
    m = np.zeros((120, 120), bool)
    m[59:62, 5:115] = True
    m[5:115, 59:62] = True               # a plus: one X junction, four branches
    net = crack_network(m)
    assert net.junctions["kind"].tolist() == ["X"] and net.junctions["degree"].tolist() == [4]
    assert abs(net.junctions["x_px"].iloc[0] - 60) <= 1.5 and abs(net.junctions["y_px"].iloc[0] - 60) <= 1.5
    m = np.zeros((120, 120), bool)
    m[59:62, 5:62] = True
    m[5:62, 59:62] = True                # an L: two branches meet, no junction
    assert crack_network(m).junctions.empty


@pytest.mark.parametrize("kw", [{"R": float("nan")}, {"R": 0.0}, {"cx": float("nan")}, {"ring": float("nan")},
                                {"n_samples": 3}])
def test_legacy_ring_rejects_a_nan_radius_instead_of_a_full_circle_crack(kw):
    from labkit.errors import ParameterError
    from labkit.measure.cracks import find_cracks

    args = {"cx": 25.0, "cy": 25.0, "R": 20.0} | {k: v for k, v in kw.items() if k in ("cx", "cy", "R")}
    opt = {k: v for k, v in kw.items() if k not in ("cx", "cy", "R")}
    with pytest.raises(ParameterError, match=next(iter(kw))):
        find_cracks(np.ones((50, 50), bool), args["cx"], args["cy"], args["R"], **opt)
