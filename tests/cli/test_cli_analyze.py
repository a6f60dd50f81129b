"""Tests of `labkit analyze` (labkit.cli) on small synthetic stacks."""

import json

import numpy as np
import pandas as pd
import pytest
import tifffile
from click.testing import CliRunner

from labkit.cli import main
from labkit.synth import Crack, render_disk


@pytest.fixture(scope="module")
def stack(tmp_path_factory):
    """8 frames: a shrinking, drifting disk whose two cracks open then close.

    Cracks are drawn only while at least 6 degrees wide: at R = 90 px that is 8 px on the 0.9 R
    ring, above the default closing of gaps narrower than about 2 close_px + 1 = 5 px.
    """
    d = tmp_path_factory.mktemp("stack")
    frames, truth = [], []
    for k in range(8):
        w = 10 * np.sin(np.pi * k / 7)
        cr = (Crack(35, w, 0.3), Crack(190, 0.8 * w, 0.3)) if 0.8 * w > 6 else ()
        img, tr = render_disk(shape=(240, 260), center=(131.2 + 0.4 * k, 118.7 - 0.3 * k),
                              radius_px=90 * (1 - 0.01 * k), cracks=cr, supersample=2, seed=k)
        frames.append(img)
        truth.append(tr)
    p = d / "s.tif"
    tifffile.imwrite(p, (np.stack(frames) * 1000).astype(np.uint16), imagej=True,
                     resolution=(1 / 2.5, 1 / 2.5), metadata={"unit": "um", "finterval": 30.0, "axes": "TYX"})
    return p, truth


def test_analyze_writes_every_output(stack, tmp_path):
    p, truth = stack
    out = tmp_path / "OUT"
    r = CliRunner().invoke(main, ["analyze", str(p), "-o", str(out), "--workers", "1", "--overlays", "3"])
    assert r.exit_code == 0, r.output
    ts = pd.read_csv(out / "timeseries.csv")
    for col in ("frame", "time_s", "center_x_px", "center_y_px", "radius_px", "radius_um", "area_px",
                "intensity_gradient", "crack_angle_deg", "n_cracks"):
        assert col in ts.columns
    R = np.array([t["radius_px"] for t in truth])
    np.testing.assert_allclose(ts["radius_px"], R, rtol=0.01)                 # target: 1 %
    np.testing.assert_allclose(ts["radius_um"], 2.5 * ts["radius_px"], rtol=1e-6)  # ImageJ calibration; 7 digits
    np.testing.assert_allclose(ts["time_s"], 30.0 * np.arange(8))
    true_deg = np.array([t["crack_angle_deg"] for t in truth])               # at 0.9 R; a wedge's is the same at R
    np.testing.assert_allclose(ts["ring_crack_angle_deg"], true_deg, atol=3.0)  # the legacy 0.9 R ring readout
    # at the outline the blurred edge (1.2 px) widens each mouth by about 1.5 px, 1 degree at R = 90 px, per side
    assert np.all(ts["crack_angle_deg"] >= true_deg - 1.0) and np.all(ts["crack_angle_deg"] <= true_deg + 4.0)
    assert list(ts["n_cracks"]) == [t["n_cracks"] for t in truth]
    cr = pd.read_csv(out / "cracks.csv")
    assert set(cr.columns) >= {"frame", "angle_deg", "width_deg", "depth"}
    prof = pd.read_csv(out / "radial_profiles.csv")
    assert len(prof) == 8 * 40
    s = json.loads((out / "summary.json").read_text())
    assert s["calibration"]["pixel_size_um"] == pytest.approx(2.5)
    assert s["crack_events"]["opening_time_s"] > 0 and s["crack_events"]["closure_time_s"] is not None
    assert {"Bi", "ci95", "method", "paper_formula", "continuum_velocity"} <= set(s["biot"])
    drawn = {int(f.stem.split("_")[1]) for f in (out / "overlays").glob("*.png")}
    ev = s["crack_events"]                                        # 3 evenly spaced frames and every event frame
    assert {0, 7} <= drawn and {ev["first_opening_frame"], ev["max_frame"], ev["closure_frame"]} <= drawn
    assert (out / "contact_sheet.png").exists()


def test_two_workers_give_the_same_numbers(stack, tmp_path):
    p, _ = stack
    a, b = tmp_path / "a", tmp_path / "b"
    for o, w in ((a, "1"), (b, "2")):
        args = ["analyze", str(p), "-o", str(o), "--workers", w, "--overlays", "1"]
        assert CliRunner().invoke(main, args).exit_code == 0
    pd.testing.assert_frame_equal(pd.read_csv(a / "timeseries.csv"), pd.read_csv(b / "timeseries.csv"))


def test_missing_calibration_is_reported(stack, tmp_path):
    p, _ = stack
    plain = tmp_path / "plain.tif"
    tifffile.imwrite(plain, tifffile.imread(p))
    r = CliRunner().invoke(main, ["analyze", str(plain), "-o", str(tmp_path / "o"), "--workers", "1",
                                  "--overlays", "1"])
    assert r.exit_code == 0
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["calibration"]["units"] == "px and frames"
    assert any("pixel size" in n for n in s["notes"]) and "biot" not in s
    ts = pd.read_csv(tmp_path / "o" / "timeseries.csv")                 # a time column always: frame numbers
    assert "time_s" not in ts and ts["time_frame"].tolist() == list(range(len(ts)))
    assert any("frame numbers" in n for n in s["notes"])


def test_bad_input_is_one_line(tmp_path):
    bad = tmp_path / "bad.tif"
    bad.write_bytes(b"II*\x00garbage")
    r = CliRunner().invoke(main, ["analyze", str(bad), "-o", str(tmp_path / "o")])
    assert r.exit_code == 2
    assert r.output.strip().splitlines()[-1].startswith("labkit: error:") and "bad.tif" in r.output
    assert not (tmp_path / "o" / "summary.json").exists()
