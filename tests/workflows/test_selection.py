"""--frames and --crop reach the workflows: what is analysed, and the times that follow the step (issue 17)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import labkit

DATA = Path(__file__).resolve().parents[2] / "sample_data"


def test_size_beads_on_every_second_frame_of_a_crop():
    full = labkit.size_beads(DATA / "swelling.tif", radius_range_um=(40, 110))
    sel = labkit.size_beads(DATA / "swelling.tif", radius_range_um=(40, 110), frames="0:40:2", crop=(0, 0, 200, 256))
    n = full.summary["n_frames"]
    assert sel.summary["n_frames"] == len(range(0, min(40, n), 2))
    dt = full.summary["interval_s"]
    d = sel.detections
    np.testing.assert_allclose(d["time_s"], d["frame"] * 2 * dt)        # the interval follows the step
    assert d["x_px"].max() < 200                                        # only beads inside the crop


def test_analyze_on_a_frame_range():
    a = labkit.analyze(DATA / "nc.tif", protocol=DATA / "protocol_nc.yaml", frames="5:15", n_overlays=0)
    assert a.timeseries["frame"].tolist() == list(range(5, 15))         # the file's frame numbers
    dt = a.summary["calibration"]["interval_s"]
    np.testing.assert_allclose(a.timeseries["time_s"], a.timeseries["frame"] * dt)   # s from the file's frame 0
