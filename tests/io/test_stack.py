"""Tests of the stack readers (labkit.io)."""

import numpy as np
import pytest
import tifffile

from labkit.errors import InputFileError, ParameterError
from labkit.io import open_stack


@pytest.fixture
def frames():
    rng = np.random.default_rng(0)
    return (rng.random((5, 40, 56)) * 4000).astype(np.uint16)   # non-square


def test_imagej_tiff_with_calibration(tmp_path, frames):
    p = tmp_path / "s.tif"
    tifffile.imwrite(p, frames, imagej=True, resolution=(1 / 0.65, 1 / 0.65),
                     metadata={"unit": "um", "finterval": 30.0, "axes": "TYX"})
    with open_stack(p) as st:
        assert len(st) == 5 and st.frame_shape == (40, 56)
        assert st.pixel_size_um == pytest.approx(0.65, rel=1e-6)   # TIFF stores 1/0.65 as a rational
        assert st.interval_s == 30.0
        np.testing.assert_array_equal(st[3], frames[3].astype(np.float32))
        assert st[3].dtype == np.float32


def test_ome_tiff_calibration(tmp_path, frames):
    p = tmp_path / "s.ome.tif"
    tifffile.imwrite(p, frames, metadata={"axes": "TYX", "PhysicalSizeX": 1.3, "PhysicalSizeXUnit": "µm",
                                          "TimeIncrement": 2.0, "TimeIncrementUnit": "min"})
    with open_stack(p) as st:
        assert st.pixel_size_um == pytest.approx(1.3, rel=1e-12)   # decimal text in the XML, float parse
        assert st.interval_s == pytest.approx(120.0, rel=1e-12)    # 2 min x 60


def test_calibration_override_and_missing(tmp_path, frames):
    p = tmp_path / "plain.tif"
    tifffile.imwrite(p, frames)
    st = open_stack(p)
    assert st.pixel_size_um is None and st.interval_s is None
    st = open_stack(p, pixel_size_um=2.0, interval_s=5.0)
    assert (st.pixel_size_um, st.interval_s) == (2.0, 5.0)
    assert st.calibration_source == {"pixel_size_um": "given", "interval_s": "given"}
    with pytest.raises(ParameterError, match=r"pixel_size_um \(--pixel-size\) must be a positive"):
        open_stack(p, pixel_size_um=-1)


def test_folder_in_natural_order(tmp_path, frames):
    import cv2

    d = tmp_path / "imgs"
    d.mkdir()
    for k in (0, 2, 10, 1):                      # img10 must come after img2
        cv2.imwrite(str(d / f"img{k}.png"), frames[k % 5])
    st = open_stack(d)
    assert len(st) == 4
    np.testing.assert_array_equal(st[3], frames[0].astype(np.float32))  # img10 -> frames[0]
    np.testing.assert_array_equal(st[2], frames[2].astype(np.float32))


def test_colour_channels(tmp_path):
    rgb = np.zeros((3, 20, 30, 3), np.uint8)
    rgb[..., 0] = 200
    rgb[..., 1] = 100
    p = tmp_path / "c.tif"
    tifffile.imwrite(p, rgb, photometric="rgb")
    assert open_stack(p, channel=1)[0][0, 0] == 100
    assert open_stack(p)[0][0, 0] == pytest.approx(0.299 * 200 + 0.587 * 100, rel=1e-6)  # BT.601 luma in float32


def test_video_round_trip(tmp_path):
    import cv2

    p = tmp_path / "v.avi"
    w = cv2.VideoWriter(str(p), cv2.VideoWriter_fourcc(*"MJPG"), 5.0, (64, 48))
    for k in range(6):
        f = np.full((48, 64, 3), 40 * k, np.uint8)
        w.write(f)
    w.release()
    st = open_stack(p)
    assert len(st) == 6 and st.frame_shape == (48, 64)
    assert st.interval_s == pytest.approx(0.2, rel=1e-6)   # 1 / fps from the AVI's rational rate
    means = [st[k].mean() for k in (0, 3, 5, 2)]           # random access after sequential reads
    np.testing.assert_allclose(means, [0, 120, 200, 80], atol=3)   # MJPG is lossy: a few grey levels


def test_missing_truncated_and_unknown(tmp_path, frames):
    with pytest.raises(InputFileError, match="no such file"):
        open_stack(tmp_path / "nope.tif")
    p = tmp_path / "t.tif"
    tifffile.imwrite(p, frames)
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 3])
    with pytest.raises(InputFileError, match=r"t\.tif"):
        st = open_stack(p)
        for k in range(len(st)):
            st[k]
    q = tmp_path / "x.xyz"
    q.write_text("hello")
    with pytest.raises(InputFileError, match="unknown format"):
        open_stack(q)
    e = tmp_path / "empty"
    e.mkdir()
    with pytest.raises(InputFileError, match="holds no images"):
        open_stack(e)
