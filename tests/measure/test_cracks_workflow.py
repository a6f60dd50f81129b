"""`labkit.analyze` with the crack measurement: tables, summary keys, overlays, flagged frames, sample stacks."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import labkit

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data"


@pytest.fixture(scope="module")
def rc_stack():
    """An RC DEM run rendered at 8 px per bead radius (every 3rd saved frame), with an empty frame appended."""
    from labkit.models.dem.simulate import simulate
    from labkit.synth import render_dem_frames

    run = simulate(1.4, 20.0, 0.22, M=187, F_fr=0.003, n_frames=60)
    frames = run.frames[::3]
    imgs, _ = render_dem_frames(frames, S=1.4, shape=(300, 300), px_per_R=8.0, photons=300, read_noise=0.01,
                                seed=4)
    return np.stack([*imgs, np.full_like(imgs[0], 0.15)])     # the last frame: background only


@pytest.fixture(scope="module")
def rc_analysis(rc_stack):
    return labkit.analyze(rc_stack, pixel_size_um=8.4, interval_s=60.0, n_overlays=4)


def test_tables_and_summary(rc_analysis):
    a = rc_analysis
    ts, s = a.timeseries, a.summary
    n = len(ts)
    # the empty last frame is flagged, not a crash, and left out of the regime
    assert ts["status"].iloc[-1] == "no packing" and (ts["status"].iloc[:-1] == "ok").all()
    assert s["flagged_frames"] == {str(n - 1): "no packing"} and s["n_flagged"]["no packing"] == 1
    assert s["observed_regime"] == "RC", s["observed_regime_rule"]
    assert s["observed_regime_rule"]["last_frame"] == n - 2
    ev = s["crack_events"]
    assert ev["first_opening_frame"] is not None and ev["first_opening_time_s"] == 60.0 * ev["first_opening_frame"]
    assert ev["first_opening_frame"] <= ev["max_frame"] < ev["closure_frame"]
    assert s["regime_sensitivity"]["regime_more_cracks"] in ("RC", "IC")
    assert isinstance(s["regime_sensitivity"]["changed"], bool)
    # the bead scale is measured (8 px per radius, 0.89 wet to about 0.72 dry: 5.8-7.1 px) and in um
    b = s["bead_scale"]
    assert b["source"].startswith("measured") and 5.5 < b["bead_radius_px"] < 7.5
    assert b["bead_radius_um"] == pytest.approx(8.4 * b["bead_radius_px"])
    # cracks.csv adds up to the headline angle, frame by frame
    per = a.cracks.groupby("frame")["width_deg"].sum()
    ok = ts["status"] == "ok"
    np.testing.assert_allclose(ts.loc[ok, "crack_angle_deg"], per.reindex(ts.loc[ok, "frame"]).fillna(0).values,
                               atol=1e-9)   # the same widths summed in another order: float round-off only
    # physical units alongside the pixels
    np.testing.assert_allclose(ts["crack_area_um2"], ts["crack_area_px"] * 8.4**2)
    np.testing.assert_allclose(a.cracks["length_um"], a.cracks["length_px"] * 8.4)
    assert set(a.clusters.columns) >= {"frame", "cluster", "area_px", "area_um2", "size_beads"}
    assert (a.clusters.groupby("frame").size().reindex(ts.loc[ok, "frame"]).values == ts.loc[ok, "n_clusters"]).all()


def test_overlays_include_the_events(rc_analysis, tmp_path):
    a = rc_analysis
    ev = a.summary["crack_events"]
    for k in ("first_opening_frame", "max_frame", "closure_frame"):
        assert ev[k] in a.overlay_frames
    a.write(tmp_path / "out")
    names = {p.name for p in (tmp_path / "out" / "overlays").glob("*.png")}
    assert f"frame_{ev['first_opening_frame']:05d}.png" in names
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["observed_regime"] == "RC"
    cr = pd.read_csv(tmp_path / "out" / "cracks.csv")
    assert {"angle_deg", "width_deg", "n_mouths", "length_um", "mean_width_um", "orientation_deg"} <= set(cr.columns)
    assert (tmp_path / "out" / "clusters.csv").exists()
    # the crack mask is drawn in red on the first opening
    pic = a.overlay(ev["first_opening_frame"])
    red = (pic[..., 0] == 255) & (pic[..., 1] == 0) & (pic[..., 2] == 0)
    assert red.sum() > 5


def test_bad_settings_are_one_line_errors(rc_stack):
    from labkit.errors import ParameterError

    with pytest.raises(ParameterError, match="min_gap"):
        labkit.analyze(rc_stack[:2], min_gap=-1)
    with pytest.raises(ParameterError, match="void_level"):
        labkit.analyze(rc_stack[:2], void_level=1.5)
    with pytest.raises(ParameterError, match="bead_radius_um"):
        labkit.analyze(rc_stack[:2], bead_radius_um=0)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["nc", "rc", "ic"])
def test_sample_stacks(name):
    truth = json.loads((SAMPLE / "truth.json").read_text())[name]
    a = labkit.analyze(SAMPLE / f"{name}.tif", protocol=SAMPLE / f"protocol_{name}.yaml", n_overlays=0)
    if name == "rc" and truth["widest_gap_bead_radii"][-1] >= 0.25:
        pytest.skip(f"rc.tif ends with broken pairs {truth['widest_gap_bead_radii'][-1]:.2f} bead radii apart: "
                    "the stack stops before the closure (docs/cracks.md, limits)")
    assert a.summary["observed_regime"] == truth["regime"], a.summary["observed_regime_rule"]
    if truth["regime"] != "NC":
        gaps = np.array(truth["widest_gap_bead_radii"])
        first_true = int(np.argmax(gaps >= 0.25))
        assert abs(a.summary["crack_events"]["first_opening_frame"] - first_true) <= 2
