"""A napari reader (npe2 plugin ``labkit``): open an analysis or beads folder as layers.

Install with ``pip install "labkit[napari]"``, then drop a folder written by
``labkit analyze`` or ``labkit beads`` on napari (or ``napari OUT/``). The
layers, all ``(t, y, x)`` in pixels scaled to um where the pixel size is known:

* analysis folder: ``image`` (the analysed stack, if the path in
  ``summary.json`` exists), ``outline`` (shapes: one polygon per frame),
  ``cracks`` (labels from ``crack_labels.tif``, else shapes from
  ``crack_polygons.csv``, else points at the crack centroids of ``cracks.csv``),
  ``clusters`` (labels from ``cluster_labels.tif``, else shapes from
  ``cluster_polygons.csv``, where written);
* beads folder: ``image``, ``beads`` (points sized to the bead diameter) and
  ``tracks`` (a Tracks layer, rows ``[track_id, t, y, x]``).

This module does not import napari: the reader returns napari's layer data
tuples ``(data, kwargs, layer_type)``, so it runs (and is tested) without it.
The file names are those of :mod:`labkit.interop.folder`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from labkit.interop.folder import (
    CLUSTER_LABELS,
    CLUSTER_POLYGONS,
    CRACK_LABELS,
    folder_kind,
    read_crack_points,
    read_crack_polygons,
    read_labels,
    read_outlines,
    read_polygons,
    read_summary,
)

__all__ = ["get_reader", "read_folder"]


def get_reader(path):
    """npe2 reader hook: :func:`read_folder` if ``path`` is a folder labkit wrote, else None.

    Parameters
    ----------
    path : str, Path or list of one of them
        What napari was asked to open.

    Returns
    -------
    callable or None

    Examples
    --------
    >>> get_reader("/no/such/folder") is None
    True
    """
    if isinstance(path, list | tuple):
        if len(path) != 1:
            return None
        path = path[0]
    try:
        folder_kind(path)
    except Exception:          # not ours: napari tries the next reader
        return None
    return read_folder


def _scale(summary):
    px = (summary.get("calibration") or {}).get("pixel_size_um") or summary.get("pixel_size_um")   # analysis, beads
    return (1.0, float(px), float(px)) if px else (1.0, 1.0, 1.0)


def _image(summary, scale):
    src = summary.get("input")
    if not src or src == "<array>" or not Path(src).exists():
        return []
    from labkit.interop.folder import selection
    from labkit.io import open_stack

    ch = (summary.get("options") or {}).get("channel", summary.get("channel"))
    try:
        sel = selection(summary)
        with open_stack(src, channel=ch, **{k: v for k, v in sel.items() if v is not None}) as st:
            data = np.stack([np.asarray(st[i]) for i in range(len(st))])
    except Exception:           # the input moved or changed since the analysis: the layers without it
        return []
    return [(data, {"name": "image", "scale": scale, "colormap": "gray", "metadata": {"source": str(src)}},
             "image")]


def _analysis_layers(folder, scale):
    layers = []
    outlines = read_outlines(folder)
    if outlines:
        layers.append(_polygon_layer([(f, None, xy) for f, xy in sorted(outlines.items())], "outline", "yellow",
                                     scale, edge_width=1.0))
    lab = read_labels(folder, CRACK_LABELS)
    if lab is not None:
        layers.append((lab, {"name": "cracks", "scale": scale}, "labels"))
    else:
        polys = read_crack_polygons(folder)
        if polys:
            layers.append(_polygon_layer(polys, "cracks", "red", scale, id_name="crack"))
        elif polys is None:
            pts = read_crack_points(folder)
            if len(pts):
                data = pts[["frame", "centroid_y_px", "centroid_x_px"]].to_numpy(float)
                layers.append((data, {"name": "cracks", "face_color": "red", "size": 4.0, "scale": scale,
                                      "properties": {"crack": pts["crack"].to_numpy(int)}}, "points"))
    cl = read_labels(folder, CLUSTER_LABELS)
    if cl is not None:
        layers.append((cl, {"name": "clusters", "scale": scale, "opacity": 0.4}, "labels"))
    elif (polys := read_polygons(folder, CLUSTER_POLYGONS, "cluster")):
        layers.append(_polygon_layer(polys, "clusters", "cyan", scale, id_name="cluster"))
    return layers


def _polygon_layer(polys, name, edge_color, scale, *, id_name=None, **style):
    """A napari shapes layer of ``[(frame, id, (K, 2) x, y)]`` polygons, one per frame and id.

    Vertices become ``(frame, y, x)`` rows; the layer's properties hold each polygon's frame
    and, with ``id_name``, its id; ``style`` adds layer keywords (``edge_width``).
    """
    shapes = [np.column_stack([np.full(len(xy), float(f)), xy[:, 1], xy[:, 0]]) for f, _, xy in polys]
    props = {"frame": np.array([f for f, _, _ in polys], dtype=int)}
    if id_name is not None:
        props[id_name] = np.array([k for _, k, _ in polys], dtype=int)
    return shapes, {"name": name, "shape_type": "polygon", "edge_color": edge_color, "face_color": "transparent",
                    **style, "scale": scale, "properties": props}, "shapes"


def _beads_layers(folder, scale):
    from labkit.interop.folder import _csv

    det = _csv(Path(folder) / "detections.csv", ["frame", "particle", "x_px", "y_px", "radius_px"])
    det = det[np.isfinite(det[["frame", "particle", "x_px", "y_px"]].to_numpy(float)).all(axis=1)]
    if not len(det):
        return []
    det = det.sort_values(["particle", "frame"], kind="stable")
    tyx = det[["frame", "y_px", "x_px"]].to_numpy(float)
    size = 2 * det["radius_px"].to_numpy(float)
    size = np.where(np.isfinite(size) & (size > 0), size, 4.0)
    tracks = np.column_stack([det["particle"].to_numpy(float), tyx])
    return [(tyx, {"name": "beads", "size": size, "face_color": "transparent", "border_color": "cyan",
                   "scale": scale, "properties": {"particle": det["particle"].to_numpy(int)}}, "points"),
            (tracks, {"name": "tracks", "scale": scale}, "tracks")]          # scale of (t, y, x), not the id


def read_folder(path):
    """The layers of an analysis or beads folder, as napari layer data tuples ``(data, kwargs, layer_type)``.

    Parameters
    ----------
    path : str, Path or list of one of them
        A folder written by ``labkit analyze`` or ``labkit beads``.

    Returns
    -------
    list of tuple
        ``(data, kwargs, layer_type)`` with ``layer_type`` one of ``"image"``,
        ``"shapes"``, ``"labels"``, ``"points"``, ``"tracks"``; coordinates
        ``(t, y, x)`` in px (tracks ``(track_id, t, y, x)``), ``kwargs["scale"]``
        the pixel size in um (1 without one).

    Raises
    ------
    InputFileError
        ``path`` is not a folder labkit wrote, or a table is unreadable.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "timeseries.csv").write_text("frame,center_x_px,center_y_px,radius_px\\n0,50,40,30\\n")
    >>> [(kw["name"], kind) for _, kw, kind in read_folder(d)]
    [('outline', 'shapes')]
    """
    if isinstance(path, list | tuple):
        path = path[0]
    kind = folder_kind(path)
    summary = read_summary(path)
    scale = _scale(summary)
    layers = _image(summary, scale)
    if kind == "analysis":
        layers += _analysis_layers(path, scale)
    else:
        layers += _beads_layers(path, scale)
    return layers
