"""The parsers of the reader flags (--frames, --crop, --channel), frame times and check_frame."""

import numpy as np
import pytest

from labkit.errors import ParameterError
from labkit.io import check_frame, frame_times, parse_channel, parse_crop, parse_frames


@pytest.mark.parametrize("text, expected", [
    ("2:40:2", slice(2, 40, 2)),
    ("2:40", slice(2, 40)),
    (" 10 : ", slice(10, None)),
    (":50", slice(None, 50)),
    ("::3", slice(None, None, 3)),
    ("-5:", slice(-5, None)),
    ("7", slice(7, 8)),
    ("-1", slice(-1, None)),
    (7, slice(7, 8)),
    (range(1, 9, 2), slice(1, 9, 2)),
    (slice(np.int64(2), 5), slice(2, 5)),
    (None, None),
])
def test_parse_frames(text, expected):
    assert parse_frames(text) == expected


@pytest.mark.parametrize("text, match", [
    ("a:b", r"--frames must be START:STOP\[:STEP\] with integers.*got 'a:b'"),
    ("1:2:3:4", r"--frames must be START:STOP"),
    ("1.5:3", r"--frames must be START:STOP"),
    ("", r"--frames must be START:STOP"),
    ("0:10:0", r"--frames STEP must be an integer >= 1.*got 0"),
    ("10:0:-1", r"--frames STEP must be an integer >= 1.*got -1"),
    (slice(0, 2.5), r"--frames STOP must be an integer"),
    (True, r"--frames must be START:STOP"),
    (2.0, r"--frames must be START:STOP"),
])
def test_parse_frames_rejects(text, match):
    with pytest.raises(ParameterError, match=match):
        parse_frames(text)


@pytest.mark.parametrize("value, expected", [
    ("10 20 300 240", (10, 20, 300, 240)),
    ("10,20,300,240", (10, 20, 300, 240)),
    (" 0, 0 ,64 48 ", (0, 0, 64, 48)),
    (("0", "0", "64", "48"), (0, 0, 64, 48)),
    ([1, 2, 3, 4], (1, 2, 3, 4)),
    ((1.0, 2.0, 3.0, 4.0), (1, 2, 3, 4)),
    (None, None),
])
def test_parse_crop(value, expected):
    assert parse_crop(value) == expected


@pytest.mark.parametrize("value, match", [
    ("1 2 3", r"--crop must be four integers X0 Y0 X1 Y1 >= 0"),
    ("1 2 3 4 5", r"--crop must be four integers"),
    ("-1 2 3 4", r"--crop must be four integers"),
    ((0, 0, 1.5, 4), r"--crop must be four integers"),
    (("a", "b", "c", "d"), r"--crop must be four integers"),
    ((True, 0, 3, 4), r"--crop must be four integers"),
    ("10 0 5 8", r"--crop must have X0 < X1 and Y0 < Y1.*got 10 0 5 8"),
    ("0 8 5 8", r"--crop must have X0 < X1 and Y0 < Y1"),
])
def test_parse_crop_rejects(value, match):
    with pytest.raises(ParameterError, match=match):
        parse_crop(value)


@pytest.mark.parametrize("value, expected", [
    ("0", 0), ("12", 12), (" 2 ", 2), (3, 3), (np.int64(1), 1), ("grey", "grey"), ("GRAY", "grey"), (None, None),
])
def test_parse_channel(value, expected):
    assert parse_channel(value) == expected


@pytest.mark.parametrize("value", ["red", "-1", "1.5", "", -1, 1.0, True])
def test_parse_channel_rejects_with_the_flag_named(value):
    with pytest.raises(ParameterError, match=r"^--channel must be an integer index >= 0 or 'grey', got "):
        parse_channel(value)


def test_frame_times_in_seconds_from_frame_zero_of_the_file():
    ft = frame_times(np.array([3, 5, 7]), 12.5)
    np.testing.assert_array_equal(ft.time, [37.5, 62.5, 87.5])
    assert (ft.unit, ft.column, ft.interval_known, ft.note) == ("s", "time_s", True, None)
    assert len(ft) == 3


def test_frame_times_without_interval_are_frame_numbers_with_a_note():
    ft = frame_times(4, None)
    np.testing.assert_array_equal(ft.time, [0, 1, 2, 3])
    np.testing.assert_array_equal(ft.frame, [0, 1, 2, 3])
    assert ft.unit == "frame" and ft.column == "time_frame" and not ft.interval_known
    assert "--interval" in ft.note
    assert len(frame_times(0, None)) == 0


@pytest.mark.parametrize("frames, interval, match", [
    (3, 0.0, r"interval_s must be a positive finite"),
    (3, np.inf, r"interval_s must be a positive finite"),
    (3, np.nan, r"interval_s must be a positive finite"),
    (3, "30", r"interval_s must be a positive finite"),
    (-1, 1.0, r"frames must be a count >= 0"),
    ([0.5, 1.5], 1.0, r"frames must be a 1-D sequence of frame numbers"),
    ([[0, 1]], 1.0, r"frames must be a 1-D sequence"),
    ([-1, 2], 1.0, r"frames must be a 1-D sequence of frame numbers >= 0"),
])
def test_frame_times_rejects(frames, interval, match):
    with pytest.raises(ParameterError, match=match):
        frame_times(frames, interval)


def test_stack_times_follow_the_interval_set_after_opening(tmp_path):
    import tifffile

    from labkit.io import open_stack

    p = tmp_path / "s.tif"
    tifffile.imwrite(p, np.ones((6, 10, 12), np.uint8), photometric="minisblack")
    st = open_stack(p, frames="1::2")
    assert st.times().column == "time_frame"
    np.testing.assert_array_equal(st.times().time, [1, 3, 5])
    st = open_stack(p, frames="1::2", interval_s=10.0)
    assert st.interval_s == 20.0
    np.testing.assert_array_equal(st.times().time, [10.0, 30.0, 50.0])


def _with(value, at=(2, 3), shape=(5, 6)):
    a = np.arange(np.prod(shape), dtype=np.float64).reshape(shape)
    a[at] = value
    return a


@pytest.mark.parametrize("img, expected", [
    (np.arange(30.0).reshape(5, 6), None),
    (np.zeros((5, 6), np.uint8), "every pixel is 0"),
    (np.full((5, 6), 7, np.uint16), "every pixel has the same value (7)"),
    (np.full((5, 6), -0.25, np.float32), "every pixel has the same value (-0.25)"),
    (np.full((5, 6), np.nan), "every pixel is NaN"),
    (_with(np.nan), "1 pixel is NaN (of 30)"),
    (_with(np.inf), "1 pixel is infinite (of 30)"),
    (_with(-np.inf), "1 pixel is infinite (of 30)"),
    (np.full((5, 6), np.inf), "30 pixels are infinite (of 30)"),
    (np.zeros((0, 0)), "the frame has no pixels (0 x 0 px)"),
    (np.arange(20000.0)[None], "1 x 20000 px: a frame needs at least 2 rows and columns; crop less or "
                               "check the file's axes"),
    (np.ones((3, 4), bool) ^ np.eye(3, 4, dtype=bool), None),
])
def test_check_frame(img, expected):
    assert check_frame(img) == expected


def test_check_frame_min_side():
    assert check_frame(np.arange(12.0).reshape(3, 4), min_side_px=4).startswith("3 x 4 px")
    assert check_frame(np.arange(12.0).reshape(3, 4), min_side_px=3) is None


@pytest.mark.parametrize("img, kw, match", [
    (np.zeros(5), {}, r"img must be a 2-D frame.*got shape \(5,\)"),
    (np.zeros((2, 3, 4)), {}, r"img must be a 2-D frame"),
    (np.array([["a", "b"], ["c", "d"]]), {}, r"img must hold real numbers"),
    (np.ones((3, 3), complex), {}, r"img must hold real numbers"),
    (np.ones((3, 3)), {"min_side_px": 0}, r"min_side_px must be an integer >= 1"),
    (np.ones((3, 3)), {"min_side_px": 2.5}, r"min_side_px must be an integer >= 1"),
])
def test_check_frame_rejects(img, kw, match):
    with pytest.raises(ParameterError, match=match):
        check_frame(img, **kw)


@pytest.mark.parametrize("stamps", [[0.0, np.nan, 2.0], [[0.0, 1.0, 2.0]], [0.0, 1.0], ["a", "b", "c"]])
def test_frame_times_rejects_bad_timestamps(stamps):
    with pytest.raises(ParameterError, match=r"timestamps_s must be a 1-D array of finite times"):
        frame_times([0, 2], None, timestamps_s=stamps)
