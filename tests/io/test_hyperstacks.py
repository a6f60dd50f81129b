"""Hyperstacks read by their axes, frame ranges and crops (labkit.io.open_stack)."""

import pickle
import sys
import types

import numpy as np
import pytest
import tifffile

from labkit.errors import InputFileError, ParameterError
from labkit.io import open_stack


def _coded(shape):
    """uint16 data whose every plane is distinct: value = plane number * 1000 + pixel code."""
    n_planes = int(np.prod(shape[:-2]))
    rows, cols = shape[-2:]
    pix = (np.arange(rows)[:, None] * 7 + np.arange(cols)[None, :] * 3) % 997
    planes = np.arange(n_planes)[:, None, None] * 1000 + pix[None]
    assert planes.max() < 2**16
    return planes.reshape(shape).astype(np.uint16)


@pytest.fixture
def tc(tmp_path):
    """The case of issue 17: 24 time points x 2 channels, ImageJ hyperstack, 30 s apart."""
    data = _coded((24, 2, 30, 44))
    p = tmp_path / "tc.tif"
    tifffile.imwrite(p, data, imagej=True, metadata={"axes": "TCYX", "finterval": 30.0})
    return p, data


def _tzc(tmp_path, kind):
    data = _coded((4, 3, 2, 26, 34))
    if kind == "imagej":
        p = tmp_path / "tzc.tif"
        tifffile.imwrite(p, data, imagej=True, metadata={"axes": "TZCYX"})
    else:
        p = tmp_path / "tzc.ome.tif"
        tifffile.imwrite(p, data, ome=True, metadata={"axes": "TZCYX"})
    return p, data


def test_two_channel_hyperstack_gives_24_frames_of_the_chosen_channel(tc):
    p, data = tc
    for c in (0, 1):
        with open_stack(p, channel=c) as st:
            assert len(st) == 24 and st.frame_shape == (30, 44)
            assert st.interval_s == 30.0                    # not halved by the channels
            for i in (0, 13, 23):
                np.testing.assert_array_equal(st[i], data[i, c])


def test_two_channel_hyperstack_without_channel_is_an_error_naming_the_flag(tc):
    with pytest.raises(ParameterError, match=r"2 channels beside its 24 time points.*--channel 0\.\.1"):
        open_stack(tc[0])


def test_grey_is_not_a_channel_of_a_hyperstack(tc):
    with pytest.raises(ParameterError, match=r"luminance of a colour image.*index 0\.\.1"):
        open_stack(tc[0], channel="grey")


def test_channel_out_of_range(tc):
    with pytest.raises(ParameterError, match=r"channel \(--channel\) must be in 0\.\.1.*got 2"):
        open_stack(tc[0], channel=2)


def test_channel_string_as_the_cli_gives_it(tc):
    p, data = tc
    np.testing.assert_array_equal(open_stack(p, channel="1")[5], data[5, 1])


@pytest.mark.parametrize("kind", ["imagej", "ome"])
def test_tzc_hyperstack_is_4_frames_never_24(tmp_path, kind):
    p, data = _tzc(tmp_path, kind)
    with open_stack(p, z=2, channel=1) as st:
        assert len(st) == 4 and st.axes == "TZCYX"
        for t in range(4):
            np.testing.assert_array_equal(st[t], data[t, 2, 1])


@pytest.mark.parametrize("kind", ["imagej", "ome"])
def test_tzc_hyperstack_without_z_is_an_error_naming_the_flag(tmp_path, kind):
    p, _ = _tzc(tmp_path, kind)
    with pytest.raises(ParameterError, match=r"3 Z planes beside its 4 time points.*--z 0\.\.2"):
        open_stack(p, channel=0)


@pytest.mark.parametrize("kind", ["imagej", "ome"])
def test_tzc_hyperstack_z_out_of_range(tmp_path, kind):
    p, _ = _tzc(tmp_path, kind)
    with pytest.raises(ParameterError, match=r"z \(--z\) must be in 0\.\.2.*got 3"):
        open_stack(p, z=3, channel=0)


def test_plain_fiji_stack_of_slices_is_read_as_time_with_a_note(tmp_path):
    # Fiji saves a plain stack (no hyperstack) as slices: ImageJ 'ZYX'
    data = _coded((7, 20, 24))
    p = tmp_path / "fiji.tif"
    tifffile.imwrite(p, data, imagej=True, metadata={"axes": "ZYX"})
    st = open_stack(p)
    assert len(st) == 7 and "Z planes (Z) are read as 7 time points" in st.notes[0]
    np.testing.assert_array_equal(st[6], data[6])
    one = open_stack(p, z=4)                        # the user says they are Z planes: one of them
    assert len(one) == 1
    np.testing.assert_array_equal(one[0], data[4])


def test_z_and_c_without_t_need_both_flags(tmp_path):
    data = _coded((3, 2, 20, 24))
    p = tmp_path / "zc.tif"
    tifffile.imwrite(p, data, imagej=True, metadata={"axes": "ZCYX"})
    with pytest.raises(ParameterError, match=r"3 Z planes and 2 channels and no time axis.*--z.*--channel"):
        open_stack(p)
    np.testing.assert_array_equal(open_stack(p, z=1, channel=1)[0], data[1, 1])


def test_z_on_a_file_without_z(tc):
    with pytest.raises(ParameterError, match=r"z \(--z\) must be in 0\.\.0.*got 1"):
        open_stack(tc[0], channel=0, z=1)
    assert len(open_stack(tc[0], channel=0, z=0)) == 24


@pytest.mark.parametrize("z", [-1, 1.5, "0", True])
def test_z_must_be_a_non_negative_integer(tc, z):
    with pytest.raises(ParameterError, match=r"z \(--z\) must be an integer"):
        open_stack(tc[0], channel=0, z=z)


def test_interleaved_rgb_hyperstack_channel_picks_the_colour(tmp_path):
    rgb = np.zeros((5, 20, 24, 3), np.uint8)
    rgb[..., 0], rgb[..., 1], rgb[..., 2] = 10, 20, 30
    rgb[:, 0, 0, 1] = np.arange(5)                      # time-coded green pixel
    p = tmp_path / "rgb.tif"
    tifffile.imwrite(p, rgb, imagej=True, photometric="rgb", metadata={"axes": "TYXS"})
    st = open_stack(p, channel=1)
    assert len(st) == 5
    assert [st[k][0, 0] for k in range(5)] == [0, 1, 2, 3, 4]
    assert open_stack(p)[1][5, 5] == pytest.approx(0.299 * 10 + 0.587 * 20 + 0.114 * 30, rel=1e-6)  # BT.601; float32


# ----------------------------------------------------------- 3- or 4-plane stacks stored as planar RGB(A)

@pytest.mark.parametrize("n", [3, 4])
def test_planar_rgb_page_written_from_a_stack_is_read_as_frames(tmp_path, n):
    data = _coded((n, 30, 40))
    p = tmp_path / "p.tif"
    # what tifffile.imwrite(p, data) writes for a (3|4, Y, X) array (with a DeprecationWarning): one
    # planar RGB(A) page, the array's shape in the description; spelt out so a future tifffile keeps it
    tifffile.imwrite(p, data, photometric="rgb", planarconfig="separate")
    with tifffile.TiffFile(p) as t:                           # the premise: one planar RGB(A) page
        assert len(t.pages) == 1 and t.pages[0].photometric == tifffile.PHOTOMETRIC.RGB
    st = open_stack(p)
    assert len(st) == n and st.frame_shape == (30, 40)
    for k in range(n):
        np.testing.assert_array_equal(st[k], data[k])
    assert "read as frames" in st.notes[0]
    assert len(open_stack(p, channel=0)) == n               # following an old hint never drops frames
    with pytest.raises(ParameterError, match=r"must be in 0\.\.0"):
        open_stack(p, channel=1)


def test_planar_uint16_from_another_writer_is_frames(tmp_path):
    data = _coded((3, 30, 40))
    p = tmp_path / "p16.tif"
    tifffile.imwrite(p, data, photometric="rgb", planarconfig="separate", metadata=None)
    assert len(open_stack(p)) == 3


def test_planar_8_bit_rgb_from_another_writer_stays_colour(tmp_path):
    rgb = np.zeros((3, 30, 40), np.uint8)
    rgb[0], rgb[1], rgb[2] = 200, 100, 50
    p = tmp_path / "p8.tif"
    tifffile.imwrite(p, rgb, photometric="rgb", planarconfig="separate", metadata=None)
    st = open_stack(p)
    assert len(st) == 1
    # BT.601 luma, computed in float32 (relative rounding ~6e-8, so 1e-6)
    assert st[0][0, 0] == pytest.approx(0.299 * 200 + 0.587 * 100 + 0.114 * 50, rel=1e-6)
    assert open_stack(p, channel=2)[0][0, 0] == 50


# ----------------------------------------------------------- frames= and crop=

def test_frames_step_and_calibration(tc):
    p, data = tc
    st = open_stack(p, channel=0, frames="2:40:2")
    assert len(st) == 11                                    # 2, 4, ..., 22
    assert st.frame_indices.tolist() == list(range(2, 24, 2))
    assert st.interval_s == 60.0                            # 30 s x step 2
    np.testing.assert_array_equal(st[0], data[2, 0])
    np.testing.assert_array_equal(st[-1], data[22, 0])
    ft = st.times()
    np.testing.assert_array_equal(ft.time, np.arange(2, 24, 2) * 30.0)   # from frame 0 of the file
    assert ft.column == "time_s"
    assert "reaches past the 24 frames" in st.notes[-1]


def test_frames_as_slice(tc):
    st = open_stack(tc[0], channel=1, frames=slice(-3, None))
    assert st.frame_indices.tolist() == [21, 22, 23]


@pytest.mark.parametrize("frames, match", [
    ("30:40", r"selects none of the 24 frames"),
    ("5:2", r"selects none of the 24 frames"),
    ("0:10:0", r"STEP must be an integer >= 1"),
    ("a:b", r"--frames must be START:STOP"),
])
def test_bad_frames(tc, frames, match):
    with pytest.raises(ParameterError, match=match):
        open_stack(tc[0], channel=0, frames=frames)


def test_crop_is_applied_to_every_frame(tc):
    p, data = tc
    st = open_stack(p, channel=1, crop=(5, 3, 41, 27), frames="1:4")
    assert st.frame_shape == (24, 36) and st.crop == (5, 3, 41, 27)
    np.testing.assert_array_equal(st[2], data[3, 1, 3:27, 5:41])


@pytest.mark.parametrize("crop, match", [
    ((0, 0, 45, 30), r"must lie in the 44 x 30 px frames"),
    ((0, 0, 44, 31), r"must lie in the 44 x 30 px frames"),
    ((10, 0, 10, 30), r"X0 < X1 and Y0 < Y1"),
    ((-1, 0, 10, 10), r"four integers"),
    ((0, 0, 10), r"four integers"),
])
def test_bad_crop(tc, crop, match):
    with pytest.raises(ParameterError, match=match):
        open_stack(tc[0], channel=0, crop=crop)


def test_contiguous_imagej_file_with_one_ifd_is_read_lazily_with_crop(tmp_path):
    # ImageJ's layout for files > 4 GB: one IFD, then every frame's pixels (tifffile truncate=True)
    data = _coded((6, 20, 30))
    p = tmp_path / "one_ifd.tif"
    tifffile.imwrite(p, data, imagej=True, truncate=True, metadata={"axes": "TYX", "finterval": 2.0})
    with tifffile.TiffFile(p) as t:
        assert len(t.pages) == 1                            # the premise
    st = open_stack(p, crop=(3, 4, 10, 12), frames="1::2")
    assert len(st) == 3 and st.frame_shape == (8, 7) and st.interval_s == 4.0
    np.testing.assert_array_equal(st[1], data[3, 4:12, 3:10])


def test_open_kwargs_reopen_the_same_selection_in_another_process(tc):
    p, _ = tc
    st = open_stack(p, channel=1, frames="3:20:4", crop=(2, 2, 20, 20), interval_s=10.0)
    kw = pickle.loads(pickle.dumps(st.open_kwargs))         # what a worker process receives
    again = open_stack(st.source, **kw)
    assert len(again) == len(st) and again.interval_s == st.interval_s == 40.0
    for i in range(len(st)):
        np.testing.assert_array_equal(again[i], st[i])


def test_folder_and_video_take_frames_and_crop(tmp_path):
    import cv2

    d = tmp_path / "imgs"
    d.mkdir()
    data = (_coded((6, 24, 32)) % 256).astype(np.uint8)
    for k in range(6):
        cv2.imwrite(str(d / f"f{k}.png"), data[k])
    st = open_stack(d, frames="1:6:2", crop=(4, 2, 20, 12))
    assert st.frame_indices.tolist() == [1, 3, 5] and st.frame_shape == (10, 16)
    np.testing.assert_array_equal(st[2], data[5, 2:12, 4:20])
    v = tmp_path / "v.avi"
    w = cv2.VideoWriter(str(v), cv2.VideoWriter_fourcc(*"MJPG"), 4.0, (64, 48))
    for k in range(6):
        w.write(np.full((48, 64, 3), 40 * k, np.uint8))
    w.release()
    vs = open_stack(v, frames="::2", crop=(0, 0, 32, 16))
    # 2 / fps; OpenCV returns the AVI's rational frame rate as a double: 1e-6 relative
    assert len(vs) == 3 and vs.frame_shape == (16, 32) and vs.interval_s == pytest.approx(0.5, rel=1e-6)
    np.testing.assert_allclose([vs[k].mean() for k in range(3)], [0, 80, 160], atol=3)  # MJPG: a few grey levels


def _fake_nd2(monkeypatch, tmp_path, sizes, data):
    """A stand-in for nd2.ND2File with the sizes nd2 reports (no ND2 file can be written here)."""

    class FakeND2:
        def __init__(self, path):
            self.sizes = dict(sizes)

        def to_dask(self):
            return data

        def voxel_size(self):
            return types.SimpleNamespace(x=0.5)

        def close(self):
            pass

    monkeypatch.setitem(sys.modules, "nd2", types.SimpleNamespace(ND2File=FakeND2))
    p = tmp_path / "x.nd2"
    p.write_bytes(b"")
    return p


def test_nd2_axes_follow_the_same_rules(tmp_path, monkeypatch):
    data = _coded((4, 3, 2, 16, 20))
    p = _fake_nd2(monkeypatch, tmp_path, {"T": 4, "Z": 3, "C": 2, "Y": 16, "X": 20}, data)
    with pytest.raises(ParameterError, match=r"3 Z planes beside its 4 time points"):
        open_stack(p, channel=0)
    st = open_stack(p, channel=1, z=2)
    assert len(st) == 4 and st.pixel_size_um == 0.5
    np.testing.assert_array_equal(st[3], data[3, 2, 1])


@pytest.mark.parametrize("kw, match", [
    ({"photometric": "minisblack"}, r"do not say which is time"),                   # axes QQYX
    ({"photometric": "rgb", "planarconfig": "separate"}, r"more than one sequence axis"),  # tifffile's default
])
def test_two_unnamed_stack_axes_are_refused(tmp_path, kw, match):
    data = _coded((2, 3, 16, 20))
    p = tmp_path / "qq.tif"
    tifffile.imwrite(p, data, **kw)
    with pytest.raises(InputFileError, match=match):
        open_stack(p)


def test_positions_are_refused(tmp_path, monkeypatch):
    p = _fake_nd2(monkeypatch, tmp_path, {"T": 3, "P": 2, "Y": 16, "X": 20}, _coded((3, 2, 16, 20)))
    with pytest.raises(InputFileError, match=r"axis 'P' of size 2 .* is not supported"):
        open_stack(p)


def test_one_ifd_hyperstack_selects_z_and_channel(tmp_path):
    data = _coded((4, 3, 2, 16, 20))
    p = tmp_path / "one_ifd_tzc.tif"
    tifffile.imwrite(p, data, imagej=True, truncate=True, metadata={"axes": "TZCYX"})
    with tifffile.TiffFile(p) as t:
        assert len(t.pages) == 1                            # the premise: read through a memory map
    st = open_stack(p, z=1, channel=1, crop=(2, 3, 12, 9))
    assert len(st) == 4
    np.testing.assert_array_equal(st[2], data[2, 1, 1, 3:9, 2:12])
    with pytest.raises(ParameterError, match=r"3 Z planes beside its 4 time points"):
        open_stack(p, channel=1)


def _ome_with_delta_t(tmp_path, delta_t_s, unit="s"):
    # T x 2 C OME-TIFF whose planes carry DeltaT; channel 1 is recorded 1 s after channel 0
    n = len(delta_t_s)
    data = _coded((n, 2, 12, 16))
    dts = [v + c for v in delta_t_s for c in (0, 1)]        # OME plane order XYCZT here: C fastest
    p = tmp_path / "dt.ome.tif"
    tifffile.imwrite(p, data, ome=True, metadata={"axes": "TCYX", "Plane": {"DeltaT": dts,
                                                                              "DeltaTUnit": [unit] * len(dts)}})
    return p


def test_ome_per_frame_timestamps_give_the_times_of_an_uneven_recording(tmp_path):
    p = _ome_with_delta_t(tmp_path, [0.0, 10.0, 25.0, 40.0, 70.0])
    st = open_stack(p, channel=1, frames="1:")
    ft = st.times()
    np.testing.assert_array_equal(ft.time, [11.0, 26.0, 41.0, 71.0])    # channel 1's DeltaT, frames 1..4
    assert ft.source == "timestamps" and ft.column == "time_s"
    assert open_stack(p, channel=0).interval_s == 15.0                 # median of 10, 15, 15, 30
    assert any("unevenly spaced" in n for n in st.notes)


def test_ome_timestamps_in_minutes(tmp_path):
    p = _ome_with_delta_t(tmp_path, [0.0, 2.0, 4.0], unit="min")
    st = open_stack(p, channel=0)
    np.testing.assert_array_equal(st.times().time, [0.0, 120.0, 240.0])
    assert st.interval_s == 120.0 and not any("unevenly" in n for n in st.notes)


def test_a_given_interval_overrides_the_timestamps(tmp_path):
    p = _ome_with_delta_t(tmp_path, [0.0, 10.0, 25.0])
    st = open_stack(p, channel=0, interval_s=5.0)
    np.testing.assert_array_equal(st.times().time, [0.0, 5.0, 10.0])
    assert st.times().source == "interval"
