"""ImageJ ROI sets of an analysis folder: written with roifile, read back with roifile (issue 17, item 4)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import tifffile

from labkit.errors import InputFileError, ParameterError
from labkit.interop.rois import export_rois

roifile = pytest.importorskip("roifile")                  # the optional extra labkit[roifile]

# roifile stores sub-pixel vertices as float32: 2**-24 relative, about 1e-5 px at 200 px
F32_PX = 200 * 2.0**-23


def _analysis(folder, frames=((0, 50.0, 40.0, 30.0), (1, 50.5, 40.25, 29.0), (2, 51.0, 40.5, float("nan")))):
    folder.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(frames, columns=["frame", "center_x_px", "center_y_px", "radius_px"]).to_csv(
        folder / "timeseries.csv", index=False)
    (folder / "summary.json").write_text(json.dumps({"options": {"channel": None}}))
    return folder


def _by_name(path):
    return {r.name: r for r in roifile.roiread(path)}


def test_outline_circles_round_trip_with_their_frames(tmp_path):
    d = _analysis(tmp_path / "a")
    n = export_rois(d, tmp_path / "rois.zip")
    rois = _by_name(tmp_path / "rois.zip")
    assert n == 2 and sorted(rois) == ["outline_t0000", "outline_t0001"]      # frame 2 has no radius
    for name, (f, cx, cy, r) in (("outline_t0000", (0, 50.0, 40.0, 30.0)), ("outline_t0001", (1, 50.5, 40.25, 29.0))):
        roi = rois[name]
        assert roi.position == f + 1 and roi.t_position == 0             # ImageJ's 1-based slice of the frame
        assert roi.roitype == roifile.ROI_TYPE.POLYGON
        xy = roi.coordinates() - 0.5                                      # ImageJ's pixel corners -> centres
        assert np.allclose(np.hypot(xy[:, 0] - cx, xy[:, 1] - cy), r, atol=F32_PX)
        assert len(xy) >= 16


def test_crack_polygons_round_trip_exactly(tmp_path):
    d = _analysis(tmp_path / "a")
    rng = np.random.default_rng(3)
    rows, truth = [], {}
    for f, k in ((0, 1), (0, 2), (1, 1)):
        xy = rng.uniform(10, 90, (7, 2))
        truth[f"crack_t{f:04d}_{k:02d}"] = (f, xy)
        rows += [{"frame": f, "crack": k, "vertex": v, "x_px": x, "y_px": y} for v, (x, y) in enumerate(xy)]
    pd.DataFrame(rows).sample(frac=1, random_state=0).to_csv(d / "crack_polygons.csv", index=False)  # any order
    assert export_rois(d, tmp_path / "rois.zip") == 2 + 3
    rois = _by_name(tmp_path / "rois.zip")
    for name, (f, xy) in truth.items():
        assert rois[name].position == f + 1
        assert np.allclose(rois[name].coordinates() - 0.5, xy, atol=F32_PX)


def test_cracks_traced_from_a_label_stack_cover_their_pixels_in_imagej(tmp_path):
    d = _analysis(tmp_path / "a")
    lab = np.zeros((3, 60, 80), np.uint16)
    lab[1, 10:20, 5:15] = 3                                              # crack 3 of frame 1: rows 10-19, cols 5-14
    tifffile.imwrite(d / "crack_labels.tif", lab, photometric="minisblack")
    export_rois(d, tmp_path / "rois.zip")
    roi = _by_name(tmp_path / "rois.zip")["crack_t0001_03"]
    xy = roi.coordinates()
    # in ImageJ pixel (col c, row r) is the square [c, c+1) x [r, r+1): the block spans x 5..15, y 10..20;
    # the contour runs through the edges' midpoints, so its extremes touch those edges
    assert (xy[:, 0].min(), xy[:, 0].max(), xy[:, 1].min(), xy[:, 1].max()) == pytest.approx((5, 15, 10, 20))
    assert roi.position == 2


def test_without_crack_geometry_the_crack_centroids_are_points(tmp_path):
    d = _analysis(tmp_path / "a")
    pd.DataFrame({"frame": [1, 1], "crack": [1, 2], "centroid_x_px": [12.0, 30.25], "centroid_y_px": [7.5, 9.0]}
                 ).to_csv(d / "cracks.csv", index=False)
    export_rois(d, tmp_path / "rois.zip")
    rois = _by_name(tmp_path / "rois.zip")
    p = rois["crack_t0001_02"]
    assert p.roitype == roifile.ROI_TYPE.POINT and p.position == 2
    assert np.allclose(p.coordinates() - 0.5, [[30.25, 9.0]], atol=F32_PX)


def test_a_channel_of_a_hyperstack_is_tied_by_channel_and_time(tmp_path):
    d = _analysis(tmp_path / "a")
    (d / "summary.json").write_text(json.dumps({"options": {"channel": 1}}))
    export_rois(d, tmp_path / "rois.zip")
    roi = _by_name(tmp_path / "rois.zip")["outline_t0001"]
    assert (roi.position, roi.c_position, roi.t_position) == (0, 2, 2)


def test_a_real_analysis_exports_one_outline_per_frame(tmp_path):
    import labkit
    from labkit.synth import Crack, render_disk

    frames = [render_disk((160, 160), center=(80.0, 79.0), radius_px=60 - k, seed=k,
                          cracks=[Crack(angle_deg=30, width_deg=12, reach=0.5)] if k else ())[0] for k in range(3)]
    a = labkit.analyze(frames, pixel_size_um=2.0, interval_s=60.0, n_overlays=0)
    a.write(tmp_path / "an")
    export_rois(tmp_path / "an", tmp_path / "rois.zip")
    rois = _by_name(tmp_path / "rois.zip")
    for f in range(3):
        xy = rois[f"outline_t{f:04d}"].coordinates() - 0.5
        ts = a.timeseries.iloc[f]
        # atol: the circle is read back from timeseries.csv (7 significant digits, ~1e-5 px here) and stored
        # as float32 vertices; 1e-3 px is a loose bound above both
        assert np.allclose(np.hypot(xy[:, 0] - ts.center_x_px, xy[:, 1] - ts.center_y_px), ts.radius_px, atol=1e-3)
        assert abs(ts.radius_px - (60 - f)) < 1.5                       # the rendered radius, within the blur


def test_bad_outputs_and_inputs_are_refused(tmp_path):
    d = _analysis(tmp_path / "a")
    with pytest.raises(ParameterError, match=r"out_zip.*zip"):
        export_rois(d, tmp_path / "rois.roi")
    (tmp_path / "x.zip").write_bytes(b"old")
    with pytest.raises(ParameterError, match="exists"):
        export_rois(d, tmp_path / "x.zip")
    assert (tmp_path / "x.zip").read_bytes() == b"old"
    assert export_rois(d, tmp_path / "x.zip", overwrite=True) == 2
    b = tmp_path / "beads"
    b.mkdir()
    (b / "detections.csv").write_text("frame,particle,x_px,y_px,radius_px\n")
    with pytest.raises(InputFileError, match="nothing to export"):
        export_rois(b, tmp_path / "y.zip")
    with pytest.raises(InputFileError, match="not a folder"):
        export_rois(tmp_path / "missing", tmp_path / "y.zip")


def test_the_command_writes_the_zip_and_says_how_many(tmp_path):
    from click.testing import CliRunner

    from labkit.cli import main

    d = _analysis(tmp_path / "a")
    r = CliRunner().invoke(main, ["export-rois", str(d), "-o", str(tmp_path / "r.zip")])
    assert r.exit_code == 0, r.output
    assert "2 ROIs" in r.output and len(roifile.roiread(tmp_path / "r.zip")) == 2
    r = CliRunner().invoke(main, ["export-rois", str(d), "-o", str(tmp_path / "r.zip")])
    assert r.exit_code == 2 and "--overwrite" in r.output


def test_polygon_table_is_what_export_rois_reads(tmp_path):
    from labkit.interop.folder import polygon_table

    d = _analysis(tmp_path / "a")
    tri = np.array([[1.25, 2.0], [9.0, 2.5], [4.0, 7.75]])
    polygon_table([(2, 4, tri)], "crack").to_csv(d / "crack_polygons.csv", index=False)
    export_rois(d, tmp_path / "r.zip")
    roi = _by_name(tmp_path / "r.zip")["crack_t0002_04"]
    assert roi.position == 3 and np.allclose(roi.coordinates() - 0.5, tri, atol=F32_PX)


def test_a_selection_of_the_file_places_rois_on_the_files_frames_and_pixels(tmp_path):
    d = _analysis(tmp_path / "a")
    (d / "summary.json").write_text(json.dumps({"options": {"channel": None},
                                                "selection": {"frames": "10:40:3", "crop": [7, 4, 107, 94]}}))
    export_rois(d, tmp_path / "r.zip")
    roi = _by_name(tmp_path / "r.zip")["outline_t0001"]                 # analysis frame 1 = file frame 10 + 3
    assert roi.position == 13 + 1
    xy = roi.coordinates() - 0.5
    assert np.allclose(np.hypot(xy[:, 0] - (50.5 + 7), xy[:, 1] - (40.25 + 4)), 29.0, atol=F32_PX)


def test_the_beads_of_a_beads_folder_are_circles_on_their_frames(tmp_path):
    b = tmp_path / "beads"
    b.mkdir()
    pd.DataFrame({"frame": [0, 4], "particle": [7, 7], "x_px": [20.0, 21.5], "y_px": [30.0, 30.25],
                  "radius_px": [8.0, 9.5]}).to_csv(b / "detections.csv", index=False)
    assert export_rois(b, tmp_path / "b.zip") == 2
    roi = _by_name(tmp_path / "b.zip")["bead_t0004_p0007"]
    xy = roi.coordinates() - 0.5
    assert roi.position == 5 and np.allclose(np.hypot(xy[:, 0] - 21.5, xy[:, 1] - 30.25), 9.5, atol=F32_PX)
