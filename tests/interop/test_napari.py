"""The napari reader through npe2, without napari or a display (issue 17, item 4)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import tifffile

import labkit.interop

pytest.importorskip("npe2")                      # the optional extra labkit[napari]; napari itself is not needed

MANIFEST = Path(labkit.interop.__file__).with_name("napari.yaml")


@pytest.fixture
def pm():
    from npe2 import PluginManager, PluginManifest

    mf = PluginManifest.from_file(MANIFEST)
    mf.validate_imports()                                   # every python_name of the manifest resolves
    m = PluginManager()
    m.register(mf)
    m.activate("labkit")                                    # registers the manifest's commands in m.commands
    return m


def _read(pm, path):
    """What napari does: find the compatible readers, take labkit's, call it."""
    readers = [r for r in pm.iter_compatible_readers([str(path)]) if r.plugin_name == "labkit"]
    assert readers, "labkit's reader does not accept the folder"
    fn = readers[0].exec(kwargs={"path": [str(path)], "stack": False}, _registry=pm.commands)
    assert fn is not None
    return {kw["name"]: (data, kw, kind) for data, kw, kind in fn([str(path)], stack=False)}


def _analysis(d, stack_path=None):
    d.mkdir()
    pd.DataFrame({"frame": [0, 1], "center_x_px": [30.0, 31.0], "center_y_px": [20.0, 21.0],
                  "radius_px": [10.0, 9.0]}).to_csv(d / "timeseries.csv", index=False)
    pd.DataFrame({"frame": [1], "crack": [1], "centroid_x_px": [35.0], "centroid_y_px": [22.0]}).to_csv(
        d / "cracks.csv", index=False)
    (d / "summary.json").write_text(json.dumps({"input": str(stack_path) if stack_path else "<array>",
                                                "calibration": {"pixel_size_um": 2.5}, "options": {}}))
    return d


def test_the_manifest_names_the_package_and_reads_folders(pm):
    mf = pm.get_manifest("labkit")
    (rdr,) = mf.contributions.readers
    assert rdr.accepts_directories and rdr.command == "labkit.get_reader"


def test_an_analysis_folder_opens_as_image_outline_and_cracks(pm, tmp_path):
    stack = np.random.default_rng(0).integers(0, 255, (2, 40, 60), dtype=np.uint8)
    tifffile.imwrite(tmp_path / "s.tif", stack, photometric="minisblack")
    layers = _read(pm, _analysis(tmp_path / "an", tmp_path / "s.tif"))
    assert list(layers) == ["image", "outline", "cracks"]
    img, kw, kind = layers["image"]
    assert kind == "image" and np.array_equal(img, stack) and kw["scale"] == (1.0, 2.5, 2.5)
    shapes, kw, kind = layers["outline"]
    assert kind == "shapes" and kw["shape_type"] == "polygon" and len(shapes) == 2
    for (t, cx, cy, r), s in zip(((0, 30, 20, 10), (1, 31, 21, 9)), shapes, strict=True):
        assert np.all(s[:, 0] == t)                          # (t, y, x) rows, all on the shape's frame
        assert np.allclose(np.hypot(s[:, 2] - cx, s[:, 1] - cy), r)
    pts, kw, kind = layers["cracks"]
    assert kind == "points" and pts.tolist() == [[1.0, 22.0, 35.0]]


def test_label_stacks_become_labels_layers(pm, tmp_path):
    d = _analysis(tmp_path / "an")
    cracks = np.zeros((2, 30, 40), np.uint16)
    cracks[1, 5:8, 10:20] = 1
    clusters = np.ones((2, 30, 40), np.uint16)
    clusters[1, :, 20:] = 2
    tifffile.imwrite(d / "crack_labels.tif", cracks, photometric="minisblack")
    tifffile.imwrite(d / "cluster_labels.tif", clusters, photometric="minisblack")
    layers = _read(pm, d)
    assert [layers[n][2] for n in ("cracks", "clusters")] == ["labels", "labels"]
    assert np.array_equal(layers["cracks"][0], cracks) and np.array_equal(layers["clusters"][0], clusters)
    assert "image" not in layers                             # the input was an array: no image to show


def test_a_beads_folder_opens_as_points_and_tracks(pm, tmp_path):
    d = tmp_path / "beads"
    d.mkdir()
    det = pd.DataFrame({"frame": [0, 1, 2, 0, 1], "time_s": 0.0, "particle": [7, 7, 7, 3, 3],
                        "x_px": [10.0, 11, 12, 50, 51], "y_px": [20.0, 20, 21, 5, 6], "radius_px": [4.0, 4, 5, 6, 6],
                        "radius_um": np.nan})
    det.to_csv(d / "detections.csv", index=False)
    (d / "summary.json").write_text(json.dumps({"input": "<array>", "pixel_size_um": 0.65}))   # as size_beads writes
    layers = _read(pm, d)
    assert layers["tracks"][1]["scale"] == layers["beads"][1]["scale"] == (1.0, 0.65, 0.65)
    tracks, _, kind = layers["tracks"]
    assert kind == "tracks"
    # napari's Tracks rows: [track_id, t, y, x], each track's rows in time order
    assert tracks.tolist() == [[3, 0, 5, 50], [3, 1, 6, 51], [7, 0, 20, 10], [7, 1, 20, 11], [7, 2, 21, 12]]
    pts, kw, kind = layers["beads"]
    assert kind == "points" and pts.shape == (5, 3) and list(kw["size"]) == [12, 12, 8, 8, 10]


def test_other_paths_are_left_to_other_readers(tmp_path):
    from labkit.interop.napari import get_reader

    (tmp_path / "x.txt").write_text("x")
    assert get_reader(str(tmp_path)) is None and get_reader(str(tmp_path / "x.txt")) is None
    assert get_reader([str(tmp_path), str(tmp_path)]) is None


def test_reading_does_not_import_napari(tmp_path):
    from labkit.interop.napari import read_folder

    before = "napari" in sys.modules
    read_folder(_analysis(tmp_path / "an"))
    assert ("napari" in sys.modules) == before


def test_cluster_polygons_become_shapes_on_their_frames(pm, tmp_path):
    from labkit.interop.folder import polygon_table

    d = _analysis(tmp_path / "an")
    square = np.array([[5.0, 5.0], [15.0, 5.0], [15.0, 12.0], [5.0, 12.0]])
    polygon_table([(1, 1, square), (1, 2, square + 20)], "cluster").to_csv(d / "cluster_polygons.csv", index=False)
    shapes, kw, kind = _read(pm, d)["clusters"]
    assert kind == "shapes" and kw["properties"]["cluster"].tolist() == [1, 2]
    assert shapes[1].tolist() == [[1, y, x] for x, y in (square + 20).tolist()]      # (t, y, x) rows


def test_a_folder_written_by_analyze_opens_with_its_stack(pm, tmp_path):
    import labkit
    from labkit.synth import render_disk

    frames = np.stack([render_disk((120, 120), center=(60.0, 58.0), radius_px=40 - k, seed=k)[0] for k in range(2)])
    tifffile.imwrite(tmp_path / "s.tif", frames.astype(np.float32), photometric="minisblack")
    labkit.analyze(tmp_path / "s.tif", pixel_size_um=2.0, interval_s=60.0, n_overlays=0).write(tmp_path / "an")
    layers = _read(pm, tmp_path / "an")
    assert np.allclose(layers["image"][0], frames) and layers["image"][1]["scale"] == (1.0, 2.0, 2.0)
    outline = layers["outline"][0]
    # the rendered radius, within 1.5 px (segment_packing finds a blurred disk's edge within ~0.5 px)
    assert [abs(np.hypot(s[:, 2] - 60.0, s[:, 1] - 58.0).mean() - (40 - k)) < 1.5 for k, s in enumerate(outline)] \
        == [True, True]
