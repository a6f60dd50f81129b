"""The reader cases of issue 18: truncated files, odd shapes, bad pixels, bad arguments."""

import logging

import numpy as np
import pytest
import tifffile

from labkit.errors import InputFileError, LabkitError, ParameterError
from labkit.io import check_frame, open_stack

N_FRAMES = 6


def _write(p, kind):
    rng = np.random.default_rng(1)
    data = (rng.random((N_FRAMES, 40, 56)) * 4000).astype(np.uint16)
    if kind == "plain":
        tifffile.imwrite(p, data, photometric="minisblack")
    elif kind == "imagej":
        tifffile.imwrite(p, data, imagej=True, metadata={"axes": "TYX"})
    elif kind == "imagej_one_ifd":
        tifffile.imwrite(p, data, imagej=True, truncate=True, metadata={"axes": "TYX"})
    elif kind == "ome":
        tifffile.imwrite(p, data, ome=True, metadata={"axes": "TYX"})
    elif kind == "hyperstack":
        tifffile.imwrite(p, np.stack([data, data], 1), imagej=True, metadata={"axes": "TCYX"})
    return data


KINDS = ["plain", "imagej", "imagej_one_ifd", "ome", "hyperstack"]


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("keep", [0.05, 0.33, 0.6, 0.9])
def test_truncated_uncompressed_tiff_is_an_error_when_opened(tmp_path, kind, keep):
    p = tmp_path / "t.tif"
    _write(p, kind)
    data = p.read_bytes()
    p.write_bytes(data[: int(len(data) * keep)])
    with pytest.raises(InputFileError, match=r"t\.tif: .*(truncated|not a readable TIFF)"):
        open_stack(p, channel=0 if kind == "hyperstack" else None)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("cut", [1, 7, 64, 1000])
def test_a_file_cut_near_its_end_never_loses_frames(tmp_path, kind, cut):
    # cut a few bytes off the end: either an error, or every frame, equal to what was written
    p = tmp_path / "t.tif"
    data = _write(p, kind)
    b = p.read_bytes()
    p.write_bytes(b[:-cut])
    try:
        st = open_stack(p, channel=0 if kind == "hyperstack" else None)
        frames = [st[k] for k in range(len(st))]
    except InputFileError:
        return
    assert len(frames) == N_FRAMES
    for k, f in enumerate(frames):
        np.testing.assert_array_equal(f, data[k])


def test_tifffile_messages_do_not_reach_the_user(tmp_path, caplog):
    p = tmp_path / "t.tif"
    _write(p, "imagej")
    p.write_bytes(p.read_bytes()[:5000])
    with caplog.at_level(logging.DEBUG):
        with pytest.raises(InputFileError):
            open_stack(p)
    assert not [r for r in caplog.records if r.name.startswith("tifffile")]


@pytest.mark.parametrize("src, match", [
    (None, r"src must be the path of a stack.*got None"),
    (3, r"src must be the path of a stack.*got 3 of type int"),
    (np.zeros((3, 4, 5)), r"src must be the path of a stack"),
])
def test_src_that_is_not_a_path(src, match):
    with pytest.raises(ParameterError, match=match):
        open_stack(src)


@pytest.mark.parametrize("content", [b"", b"II*\x00" + bytes(range(256)) * 4, b"MM\x00*" + b"\xff" * 64])
def test_empty_and_garbage_tiffs(tmp_path, content):
    p = tmp_path / "g.tif"
    p.write_bytes(content)
    with pytest.raises(InputFileError, match=r"g\.tif: .*(not a readable TIFF|truncated)"):
        open_stack(p)


def test_empty_string_is_not_the_current_folder():
    with pytest.raises(ParameterError, match="got an empty string"):
        open_stack("")


def test_zero_by_zero_frame_is_an_error(tmp_path):
    p = tmp_path / "z.tif"
    with pytest.warns(UserWarning, match="zero-size"):        # tifffile writes it, warning
        tifffile.imwrite(p, np.zeros((0, 0), np.uint8))
    with pytest.raises(InputFileError, match=r"holds no pixels"):
        open_stack(p)


def test_one_by_20000_frame_is_read_and_flagged(tmp_path):
    p = tmp_path / "line.tif"
    tifffile.imwrite(p, np.arange(20000, dtype=np.uint16)[None])
    st = open_stack(p)
    assert len(st) == 1 and st.frame_shape == (1, 20000)
    assert check_frame(st[0]).startswith("1 x 20000 px")


BAD_STACKS = {
    "zeros": (np.zeros((4, 20, 30), np.float32), "every pixel is 0"),
    "constant": (np.full((4, 20, 30), 1234, np.uint16), "every pixel has the same value (1234)"),
    "nan": (np.full((4, 20, 30), np.nan, np.float32), "every pixel is NaN"),
}


@pytest.mark.parametrize("name", BAD_STACKS)
def test_bad_pixel_stacks_are_read_whole_and_reported_per_frame(tmp_path, name):
    data, message = BAD_STACKS[name]
    p = tmp_path / f"{name}.tif"
    tifffile.imwrite(p, data, photometric="minisblack")
    st = open_stack(p)
    assert len(st) == 4                                      # read, not dropped
    assert [check_frame(st[k]) for k in range(4)] == [message] * 4


def test_one_inf_pixel_is_reported_for_its_frame_only(tmp_path):
    rng = np.random.default_rng(2)
    data = rng.random((3, 20, 30)).astype(np.float32)
    data[1, 5, 7] = np.inf
    p = tmp_path / "inf.tif"
    tifffile.imwrite(p, data, photometric="minisblack")
    st = open_stack(p)
    assert [check_frame(st[k]) for k in range(3)] == [None, "1 pixel is infinite (of 600)", None]


@pytest.mark.parametrize("kw, match", [
    ({"pixel_size_um": np.inf}, r"pixel_size_um \(--pixel-size\) must be a positive finite"),
    ({"pixel_size_um": np.nan}, r"pixel_size_um \(--pixel-size\) must be a positive finite"),
    ({"pixel_size_um": 0}, r"pixel_size_um \(--pixel-size\) must be a positive finite"),
    ({"pixel_size_um": "1"}, r"pixel_size_um \(--pixel-size\) must be a positive finite"),
    ({"interval_s": -5}, r"interval_s \(--interval\) must be a positive finite"),
    ({"interval_s": np.inf}, r"interval_s \(--interval\) must be a positive finite"),
    ({"channel": "red"}, r"--channel must be an integer index >= 0 or 'grey', got 'red'"),
    ({"channel": -1}, r"--channel must be an integer index >= 0 or 'grey', got -1"),
    ({"frames": 1.5}, r"--frames must be START:STOP"),
    ({"crop": "1 2 3"}, r"--crop must be four integers"),
])
def test_bad_arguments_are_one_line_parameter_errors(tmp_path, kw, match):
    p = tmp_path / "s.tif"
    tifffile.imwrite(p, np.ones((3, 20, 30), np.uint8), photometric="minisblack")
    with pytest.raises(ParameterError, match=match) as info:
        open_stack(p, **kw)
    assert "\n" not in str(info.value)


def test_metadata_calibration_that_is_not_finite_is_ignored_with_a_note(tmp_path):
    p = tmp_path / "s.tif"
    tifffile.imwrite(p, np.ones((3, 20, 30), np.uint8), imagej=True, metadata={"axes": "TYX", "finterval": -1.0})
    st = open_stack(p)
    assert st.interval_s is None and st.calibration_source["interval_s"] is None
    assert any("interval_s = -1.0" in n for n in st.notes)


def test_folder_with_a_frame_of_another_size_raises_at_that_frame(tmp_path):
    import cv2

    d = tmp_path / "imgs"
    d.mkdir()
    cv2.imwrite(str(d / "a0.png"), np.ones((20, 30), np.uint8))
    cv2.imwrite(str(d / "a1.png"), np.ones((20, 31), np.uint8))
    st = open_stack(d)
    assert len(st) == 2
    with pytest.raises(InputFileError, match=r"a1\.png: shape \(20, 31\) differs"):
        st[1]


def test_indexing_keeps_pythons_errors(tmp_path):
    p = tmp_path / "s.tif"
    tifffile.imwrite(p, np.ones((3, 20, 30), np.uint8), photometric="minisblack")
    st = open_stack(p)
    with pytest.raises(IndexError):
        st[3]
    with pytest.raises(TypeError):
        st[1.0]


@pytest.mark.parametrize("bad", [{"z": 2}, {"channel": 1}, {"frames": "9:"}, {"crop": (0, 0, 31, 20)}])
def test_selections_out_of_range_are_labkit_errors(tmp_path, bad):
    p = tmp_path / "s.tif"
    tifffile.imwrite(p, np.ones((3, 20, 30), np.uint8), photometric="minisblack")
    with pytest.raises(LabkitError):
        open_stack(p, **bad)


def test_ome_with_several_images_is_refused_not_cut_to_the_first(tmp_path):
    p = tmp_path / "two.ome.tif"
    with tifffile.TiffWriter(p, ome=True) as w:
        w.write(np.ones((3, 20, 30), np.uint8), metadata={"axes": "TYX"})
        w.write(np.ones((3, 20, 30), np.uint8), metadata={"axes": "TYX"})
    with pytest.raises(InputFileError, match=r"holds 2 images"):
        open_stack(p)


def test_a_second_series_is_noted(tmp_path):
    p = tmp_path / "thumb.tif"
    with tifffile.TiffWriter(p) as w:
        w.write(np.ones((3, 20, 30), np.uint8), photometric="minisblack")
        w.write(np.ones((8, 8), np.uint8))                  # e.g. a thumbnail
    st = open_stack(p)
    assert len(st) == 3 and "holds 2 series" in st.notes[0]


def test_a_broken_video_is_one_error_without_ffmpeg_messages(tmp_path):
    # in a fresh process: FFmpeg's log level is fixed by the first video OpenCV opens
    import subprocess
    import sys

    p = tmp_path / "broken.mp4"
    p.write_bytes(b"not a video" * 100)
    code = ("import sys\nfrom labkit.io import open_stack\nfrom labkit.errors import InputFileError\n"
            "try:\n    open_stack(sys.argv[1])\nexcept InputFileError as e:\n    print(e)\n")
    r = subprocess.run([sys.executable, "-c", code, str(p)], capture_output=True, text=True, timeout=60)
    assert "OpenCV cannot open this video" in r.stdout
    assert r.stderr == ""


def test_a_truncated_jpeg_is_refused_not_read_with_grey_rows(tmp_path):
    # found by a new user's trial (2026-12-24): OpenCV decodes a JPEG cut short with the missing rows grey and only
    # libjpeg's "Premature end of JPEG file" on stderr; 5 "beads" were measured on the first 100 kB of a photo. In a
    # fresh process, so that libjpeg's message would be seen on stderr
    import subprocess
    import sys

    import cv2

    rng = np.random.default_rng(0)
    img = cv2.GaussianBlur(rng.uniform(0, 255, (400, 600)).astype(np.uint8), (0, 0), 3)
    whole = tmp_path / "whole.jpg"
    cv2.imwrite(str(whole), img)
    cut = tmp_path / "cut.jpg"
    cut.write_bytes(whole.read_bytes()[: whole.stat().st_size // 2])
    assert open_stack(whole, pixel_size_um=1.0)[0].shape == (400, 600)          # the whole file reads
    code = ("import sys\nfrom labkit.io import open_stack\nfrom labkit.errors import InputFileError\n"
            "try:\n    open_stack(sys.argv[1], pixel_size_um=1.0)\nexcept InputFileError as e:\n    print(e)\n")
    r = subprocess.run([sys.executable, "-c", code, str(cut)], capture_output=True, text=True, timeout=60)
    assert "cut.jpg: the JPEG is truncated or corrupted" in r.stdout and "copy the file again" in r.stdout
    assert r.stderr == ""


def test_the_readme_s_sample_data_paths_run_elsewhere_say_where_the_data_are(tmp_path, monkeypatch):
    # found by a new user's trial (2026-12-24): the README's `labkit beads sample_data/swelling.tif` run outside the
    # repository said only "no such file or folder"; the installed copy's place is now named
    from labkit.workflows.demo import sample_data_dir

    monkeypatch.chdir(tmp_path)
    with pytest.raises(InputFileError, match="bundled sample data are in") as e:
        open_stack("sample_data/swelling.tif")
    assert str(sample_data_dir()) in str(e.value) and (sample_data_dir() / "swelling.tif").is_file()
    with pytest.raises(InputFileError, match=r"elsewhere\.tif: no such file or folder\.$"):
        open_stack("elsewhere.tif")


def test_a_tiff_cut_before_its_first_image_says_it_is_truncated(tmp_path):
    # found by a new user's trial (2026-12-24): the microgel TIFF cut to its first 700 kB said "not a readable TIFF
    # (IndexError: list index out of range)"; tifffile finds no image in it
    from pathlib import Path

    real = Path(__file__).resolve().parents[3] / "shared" / "real_data" / "microgels_20240130_102159_01.tif"
    if not real.is_file():
        pytest.skip("../shared/real_data not present")
    cut = tmp_path / "cut.tif"
    cut.write_bytes(real.read_bytes()[:700_000])
    with pytest.raises(InputFileError, match=r"cut\.tif: the TIFF is truncated or corrupted \(no image could be read"):
        open_stack(cut, pixel_size_um=1.0, interval_s=1.0)
