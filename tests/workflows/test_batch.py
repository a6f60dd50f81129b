"""labkit.workflows.batch.analyze_batch and ``labkit batch``: many stacks on Dask, one table, resumable (issue 17)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import tifffile

from labkit.errors import ParameterError
from labkit.workflows.batch import RESULT_COLUMNS, analyze_batch, find_stacks

ROOT = Path(__file__).resolve().parents[2]
SAMPLE = ROOT / "sample_data"
RADII_PX = {"a": 40.0, "b": 34.0}
# segment_packing finds a rendered disk's radius within about 0.5 px (tests/measure); 1.5 px leaves room for
# the blur of render_disk (1.2 px)
RADIUS_TOL_PX = 1.5


def _stack(path, radius_px, n=3):
    from labkit.synth import render_disk

    frames = [render_disk((120, 120), center=(60.0, 59.0), radius_px=radius_px - k, seed=k)[0] for k in range(n)]
    tifffile.imwrite(path, (np.clip(np.stack(frames), 0, 1) * 255).astype(np.uint8), photometric="minisblack")


@pytest.fixture(scope="module")
def client():
    """An in-process Dask client (a process cluster takes ~10 s to start; the slow test below uses one)."""
    from distributed import Client

    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0") as c:
        yield c


@pytest.fixture(scope="module")
def batch(tmp_path_factory, client):
    """One batch over two good stacks and a damaged one."""
    d = tmp_path_factory.mktemp("data")
    for name, r in RADII_PX.items():
        _stack(d / f"{name}.tif", r)
    (d / "bad.tif").write_bytes(b"II*\x00 not a tiff")
    (d / "notes.txt").write_text("not a stack")
    out = tmp_path_factory.mktemp("batch") / "out"
    res = analyze_batch(d, out, client=client, pixel_size_um=2.0, interval_s=60.0, n_overlays=0, progress=False)
    return d, out, res


def test_one_row_per_stack_with_each_experiments_folder(batch):
    _, out, res = batch
    table = pd.read_csv(out / "results.csv")
    assert list(table.columns) == RESULT_COLUMNS
    assert table.name.tolist() == ["a", "b", "bad"]                    # sorted by file name; notes.txt is no stack
    assert table.status.tolist() == ["ok", "ok", "failed"]
    assert table.error[2].startswith("InputFileError")
    for row in table[table.status == "ok"].itertuples():
        s = json.loads((out / row.name / "summary.json").read_text())   # the folder labkit analyze writes
        assert row.frames == s["n_frames"] == 3
        assert abs(row.packing_radius_wet_px - RADII_PX[row.name]) < RADIUS_TOL_PX
        assert row.packing_radius_wet_um == pytest.approx(2.0 * row.packing_radius_wet_px, rel=1e-6)  # 7 digits
        assert row.observed_regime == s["observed_regime"]
    assert not (out / "bad").exists()
    assert res.summary == {"n_experiments": 3, "n_ok": 2, "n_failed": 1, "n_skipped": 0, "n_run": 3,
                           "regimes": {"NC": int((table.observed_regime == "NC").sum()),
                                       "RC": int((table.observed_regime == "RC").sum()),
                                       "IC": int((table.observed_regime == "IC").sum())}}


def test_a_second_run_skips_what_is_done_and_what_failed(batch):
    d, out, _ = batch
    stamp = (out / "a" / "summary.json").stat().st_mtime_ns
    res = analyze_batch(d, out, workers=1, pixel_size_um=2.0, interval_s=60.0, n_overlays=0, progress=False)
    assert (res.summary["n_skipped"], res.summary["n_run"]) == (3, 0)      # no cluster started, nothing rerun
    assert res.results.status.tolist() == ["ok", "ok", "failed"]
    assert (out / "a" / "summary.json").stat().st_mtime_ns == stamp
    assert len(json.loads((out / "batch.json").read_text())["history"]) == 2


def test_resuming_with_other_settings_warns_that_the_old_results_are_kept(batch):
    d, out, _ = batch
    with pytest.warns(UserWarning, match="other settings"):
        res = analyze_batch(d, out, pixel_size_um=3.0, interval_s=60.0, n_overlays=0, progress=False)
    assert res.results.packing_radius_wet_um[0] == pytest.approx(2.0 * res.results.packing_radius_wet_px[0])


def test_the_command_resumes_and_prints_one_line(batch):
    from click.testing import CliRunner

    from labkit.cli import main

    d, out, _ = batch
    r = CliRunner().invoke(main, ["batch", str(d / "*.tif"), "-o", str(out), "--pixel-size", "2", "--interval",
                                  "60", "--overlays", "0", "--workers", "1"])
    assert r.exit_code == 0, r.output
    assert "3 stacks: 2 analysed, 1 failed (3 found done or failed before, 0 run now)" in r.output
    assert "bad failed: InputFileError" in r.output


def test_retry_failed_runs_a_repaired_stack_again(tmp_path, client):
    d = tmp_path / "data"
    d.mkdir()
    (d / "a.tif").write_bytes(b"broken")
    out = tmp_path / "out"
    first = analyze_batch(d, out, client=client, pixel_size_um=2.0, n_overlays=0, progress=False)
    assert first.results.status.tolist() == ["failed"]
    _stack(d / "a.tif", 40.0, n=2)                                        # repaired
    assert analyze_batch(d, out, client=client, pixel_size_um=2.0, n_overlays=0, progress=False
                         ).results.status.tolist() == ["failed"]           # still stored as failed
    again = analyze_batch(d, out, client=client, pixel_size_um=2.0, n_overlays=0, retry_failed=True,
                          progress=False)
    assert again.results.status.tolist() == ["ok"] and again.summary["n_run"] == 1
    assert pd.read_csv(out / "results.csv").frames.tolist() == [2]


def test_bad_batches_are_refused_before_anything_is_written(tmp_path):
    with pytest.raises(ParameterError, match="match no stack"):
        analyze_batch(str(tmp_path / "*.tif"), tmp_path / "o1")
    (tmp_path / "x").mkdir()
    (tmp_path / "y").mkdir()
    (tmp_path / "x" / "a.tif").write_bytes(b"")
    (tmp_path / "y" / "a.tif").write_bytes(b"")
    with pytest.raises(ParameterError, match="share the name 'a'"):
        find_stacks([tmp_path / "x", tmp_path / "y"])
    with pytest.raises(ParameterError, match=r"ring_px is not an argument of labkit\.analyze"):
        analyze_batch(tmp_path / "x", tmp_path / "o2", ring_px=3)
    with pytest.raises(ParameterError, match="must not set"):
        analyze_batch(tmp_path / "x", tmp_path / "o2", progress=None, stack="a")
    with pytest.raises(ParameterError, match="holds the input"):
        analyze_batch(tmp_path / "x", tmp_path)
    with pytest.raises(ParameterError, match="workers"):
        analyze_batch(tmp_path / "x", tmp_path / "o3", workers=0)
    assert not any((tmp_path / n).exists() for n in ("o1", "o2", "o3"))


def test_a_second_batch_into_the_same_folder_is_refused(tmp_path, client):
    from labkit._atomic import folder_lock

    _stack(tmp_path / "a.tif", RADII_PX["a"], n=1)
    out = tmp_path / "out"
    out.mkdir()
    held = folder_lock(out, ".batch.lock", "batch")                  # as if another batch were running
    try:
        with pytest.raises(ParameterError, match="another labkit batch is writing to"):
            analyze_batch(tmp_path / "a.tif", out, client=client, pixel_size_um=2.0, interval_s=60.0,
                          n_overlays=0, progress=False)
        assert not (out / "a").exists()
    finally:
        held.close()
    res = analyze_batch(tmp_path / "a.tif", out, client=client, pixel_size_um=2.0, interval_s=60.0, n_overlays=0,
                        progress=False)                                  # free again
    assert res.summary["n_ok"] == 1


@pytest.mark.slow
def test_the_three_sample_stacks_in_one_table():
    """The bundled NC, RC and IC stacks, each with its own protocol, on the embedded process cluster.

    40 s alone on 2 cores, 140 s on the shared machine.
    """
    import tempfile

    truth = json.loads((SAMPLE / "truth.json").read_text())
    out = Path(tempfile.mkdtemp()) / "batch"
    proto = {n: str(SAMPLE / f"protocol_{n}.yaml") for n in ("nc", "rc", "ic")}
    res = analyze_batch([str(SAMPLE / f"{n}.tif") for n in ("nc", "rc", "ic")], out, protocol=proto, workers=2,
                        n_overlays=0, progress=False)
    table = pd.read_csv(out / "results.csv")
    assert table.name.tolist() == ["nc", "rc", "ic"] and table.status.tolist() == ["ok"] * 3
    for row in table.itertuples():
        t = truth[row.name]
        assert row.frames == len(t["radius_px"])
        # the rendered outline's radius (truth.json); 2 px: the outline of a disk of beads 9 px in radius
        assert abs(row.packing_radius_wet_px - t["radius_px"][0]) < 2.0
        assert row.observed_regime in ("NC", "RC", "IC")
        assert (out / row.name / "timeseries.csv").is_file()
    assert sum(res.summary["regimes"].values()) == 3
