"""`labkit watch`: frames fed one by one into a folder; the prediction from the early frames (issue 14)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import tifffile
from click.testing import CliRunner

from labkit.cli import main

DATA = Path(__file__).resolve().parents[2] / "sample_data"
TRUTH = json.loads((DATA / "truth.json").read_text())
# the early-prediction window: frames before tau = 0.1 (TAU_EARLY of labkit.inference.biot), before any crack
N_EARLY = 12


def _feed_and_watch(tmp_path, name, n):
    t = TRUTH[name]
    frames = tifffile.imread(DATA / f"{name}.tif")
    src, out = tmp_path / "microscope", tmp_path / "watch"
    src.mkdir()
    args = ["watch", str(src), "--protocol", str(DATA / t["protocol"]), "--pixel-size", str(t["pixel_size_um"]),
            "--interval", str(t["interval_s"]), "--once", "--settle", "0", "--mc", "300", "-o", str(out)]
    for k in range(n):                                   # the microscope writes one frame, labkit looks
        tifffile.imwrite(src / f"img{k}.tif", frames[k])   # natural order: img2 before img10
        r = CliRunner().invoke(main, args)
        assert r.exit_code == 0, r.output
        log = pd.read_csv(out / "watch.csv")
        assert len(log) == k + 1 and log.file.iloc[-1] == f"img{k}.tif"   # resumed: each frame measured once
    return log, json.loads((out / "prediction.json").read_text())


def test_watch_resumes_frame_by_frame_and_predicts_rc_from_the_early_frames(tmp_path):
    log, pred = _feed_and_watch(tmp_path, "rc", N_EARLY)
    assert abs(sum(pred["P"].values()) - 1) < 1e-9
    assert pred["most_probable"] == TRUTH["rc"]["regime"]
    # frame k at k times the interval given (7 significant digits in the CSV: rtol 1e-6)
    np.testing.assert_allclose(log.time_s, log.frame * TRUTH["rc"]["interval_s"], rtol=1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["nc", "ic"])
def test_the_early_prediction_gives_the_dem_regime(tmp_path, name):
    _, pred = _feed_and_watch(tmp_path, name, N_EARLY)
    assert pred["most_probable"] == TRUTH[name]["regime"]
