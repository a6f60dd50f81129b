"""Read the geometry of an analysis or beads folder: outlines, cracks, clusters, tracks (pixel units).

The file names below are the contract between the crack measurement (which
writes them into the analysis folder) and the exporters. Each is optional; a
reader uses the most detailed one present:

========================  ===================================================  =============================
file                      content                                              used for
========================  ===================================================  =============================
``outline_polygons.csv``  ``frame, vertex, x_px, y_px``: the outline of every  outline ROIs and shapes
                          frame as a closed polygon (vertices in order)
``timeseries.csv``        ``frame, center_x_px, center_y_px, radius_px``       the outline as a circle,
                                                                               without the file above
``crack_polygons.csv``    ``frame, crack, vertex, x_px, y_px``: each crack of  crack ROIs and shapes
                          ``cracks.csv`` as a closed polygon
``crack_labels.tif``      ``(T, Y, X)`` integers: 0 outside cracks, ``k`` on   the cracks as a Labels layer;
                          crack ``k`` of ``cracks.csv`` in that frame          polygons traced from it
``cluster_labels.tif``    ``(T, Y, X)`` integers: 0 outside clusters, ``k``    the clusters as a Labels layer
                          on cluster ``k`` of ``clusters.csv``
``cluster_polygons.csv``  ``frame, cluster, vertex, x_px, y_px``: each         the clusters as shapes, without
                          cluster's outer boundary                             ``cluster_labels.tif``
``cracks.csv``            ``frame, crack, centroid_x_px, centroid_y_px``       crack points, without any of
                                                                               the geometry above
``detections.csv``        ``frame, particle, x_px, y_px, radius_px``           beads and their tracks
========================  ===================================================  =============================

`polygon_table` makes the polygon tables from ``(frame, id, (K, 2) x, y)``
items. Write a label stack with ``tifffile.imwrite(path, labels, photometric="minisblack")``
(without it tifffile stores a ``(3, Y, X)`` stack as one RGB image).

``summary.json`` may record what of the input file was analysed, ``"selection":
{"frames": "START:STOP:STEP", "crop": [x0, y0, x1, y1], "z": k}`` (each optional):
the napari image layer is read with it, and the ROIs are placed on the file's
frames and pixels.

Coordinates are labkit's: ``x`` the column and ``y`` the row, the centre of the
top-left pixel at ``(0, 0)``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from labkit._docs import fill_doc
from labkit.errors import InputFileError

__all__ = ["OUTLINE_POLYGONS", "CRACK_POLYGONS", "CRACK_LABELS", "CLUSTER_LABELS", "folder_kind", "read_summary",
           "CLUSTER_POLYGONS", "selection", "read_outlines", "read_crack_polygons", "read_crack_points", "read_labels",
           "read_polygons", "polygon_table", "circle_polygon"]

OUTLINE_POLYGONS = "outline_polygons.csv"
CRACK_POLYGONS = "crack_polygons.csv"
CRACK_LABELS = "crack_labels.tif"
CLUSTER_LABELS = "cluster_labels.tif"
CLUSTER_POLYGONS = "cluster_polygons.csv"

#: Largest distance between a circle and the polygon that stands for it, px (well under a pixel).
CIRCLE_TOLERANCE_PX = 0.05


#: Docstring entries of the readers (see :mod:`labkit._docs`).
_folder_doc = fill_doc({"folder": ("str or Path", "An analysis folder (written by ``labkit analyze -o``).")})


def _example_folder(files: dict) -> Path:
    """A new temporary folder holding ``{name: text}``: the analysis folder of the examples."""
    import tempfile

    d = Path(tempfile.mkdtemp())
    for name, text in files.items():
        (d / name).write_text(text)
    return d


def folder_kind(path) -> str:
    """``"analysis"`` (``timeseries.csv``) or ``"beads"`` (``detections.csv``) for a folder labkit wrote.

    Parameters
    ----------
    path : str or Path
        A folder written by ``labkit analyze`` or ``labkit beads``.

    Returns
    -------
    str
        The folder's kind, from the table it holds.

    Raises
    ------
    InputFileError
        ``path`` is not a folder or holds neither table.

    Examples
    --------
    >>> folder_kind(_example_folder({"timeseries.csv": "frame\\n0\\n"}))
    'analysis'
    """
    p = Path(path)
    if not p.is_dir():
        raise InputFileError(f"analysis_dir {str(p)!r} is not a folder; give the folder written by labkit analyze "
                             "(-o) or labkit beads.")
    if (p / "timeseries.csv").is_file():
        return "analysis"
    if (p / "detections.csv").is_file():
        return "beads"
    raise InputFileError(f"{str(p)!r} holds neither timeseries.csv (labkit analyze) nor detections.csv (labkit "
                         "beads); give a folder one of them wrote.")


def selection(summary: dict) -> dict:
    """What of the input file an analysis read: ``{"frames": slice or None, "crop": (x0, y0, x1, y1) or None,
    "z": int or None}``, from ``summary.json``'s ``selection`` (absent: the whole file).

    Examples
    --------
    >>> selection({"selection": {"frames": "2:10:2", "crop": [5, 6, 50, 60]}})
    {'frames': slice(2, 10, 2), 'crop': (5, 6, 50, 60), 'z': None}
    >>> selection({})
    {'frames': None, 'crop': None, 'z': None}
    """
    from labkit.io.options import parse_crop, parse_frames

    sel = summary.get("selection") or {}
    fr, crop, z = sel.get("frames"), sel.get("crop"), sel.get("z")
    return {"frames": parse_frames(fr) if fr is not None else None,
            "crop": parse_crop(crop) if crop is not None else None, "z": int(z) if z is not None else None}


def read_summary(folder) -> dict:
    """``summary.json`` of a folder as a dict (empty if absent)."""
    f = Path(folder) / "summary.json"
    if not f.is_file():
        return {}
    try:
        return json.loads(f.read_text(encoding="utf-8"))
    except ValueError as exc:
        raise InputFileError(f"{f} is not valid JSON ({exc}); write the folder again with labkit analyze.") from None


def _csv(path, columns):
    import pandas as pd

    try:
        df = pd.read_csv(path)
    except (OSError, ValueError) as exc:
        raise InputFileError(f"cannot read {path} ({type(exc).__name__}: {exc}); write the folder again.") from None
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise InputFileError(f"{path} lacks the columns {missing} (it has {list(df.columns)}); write the folder "
                             "again with this labkit version.")
    return df


def circle_polygon(cx, cy, r, *, tolerance_px=CIRCLE_TOLERANCE_PX):
    """The vertices ``(K, 2)`` (x, y) of a polygon inscribed in a circle, within ``tolerance_px`` of it.

    ``K`` is the fewest vertices whose sagitta ``r (1 - cos(pi / K))`` is at most
    ``tolerance_px`` (at least 16).

    Parameters
    ----------
    cx, cy, r : float
        Centre and radius, px.
    tolerance_px : float
        Largest gap between the circle and the polygon's edges, px.

    Returns
    -------
    (K, 2) ndarray of float

    Examples
    --------
    >>> p = circle_polygon(10.0, 20.0, 5.0)
    >>> p.shape[1], bool(np.allclose(np.hypot(p[:, 0] - 10, p[:, 1] - 20), 5))
    (2, True)
    """
    k = 16
    if r > tolerance_px:
        k = max(k, math.ceil(math.pi / math.acos(1 - tolerance_px / r)))
    th = np.arange(k) * (2 * math.pi / k)
    return np.column_stack([cx + r * np.cos(th), cy + r * np.sin(th)])


@_folder_doc
def read_outlines(folder) -> dict:
    """The outline of every measured frame: ``{frame: (K, 2) array of x, y}``, px.

    From ``outline_polygons.csv`` if present, else the circle of
    ``timeseries.csv`` (centre and radius; frames without a radius are left out).

    {params: folder}

    Returns
    -------
    dict of int to (K, 2) ndarray
        The outline's vertices of each frame, x and y in px.

    Raises
    ------
    InputFileError
        If ``timeseries.csv`` is missing (and there are no polygons) or a table lacks its columns.

    Examples
    --------
    >>> o = read_outlines(_example_folder(
    ...     {"timeseries.csv": "frame,center_x_px,center_y_px,radius_px\\n0,50,40,30\\n1,50,40,\\n"}))
    >>> sorted(o), bool(np.allclose(o[0].mean(axis=0), [50, 40]))
    ([0], True)
    """
    folder = Path(folder)
    poly = folder / OUTLINE_POLYGONS
    if poly.is_file():
        df = _csv(poly, ["frame", "vertex", "x_px", "y_px"]).sort_values(["frame", "vertex"], kind="stable")
        return {int(f): g[["x_px", "y_px"]].to_numpy(float) for f, g in df.groupby("frame", sort=True)}
    ts = folder / "timeseries.csv"
    if not ts.is_file():
        raise InputFileError(f"{folder} has no timeseries.csv; give a folder written by labkit analyze.")
    df = _csv(ts, ["frame", "center_x_px", "center_y_px", "radius_px"])
    out = {}
    for f, cx, cy, r in df[["frame", "center_x_px", "center_y_px", "radius_px"]].itertuples(index=False):
        if np.isfinite(cx) and np.isfinite(cy) and np.isfinite(r) and r > 0:
            out[int(f)] = circle_polygon(float(cx), float(cy), float(r))
    return out


def read_labels(folder, name):
    """A ``(T, Y, X)`` integer label stack of the folder (``crack_labels.tif``, ``cluster_labels.tif``), or None."""
    f = Path(folder) / name
    if not f.is_file():
        return None
    import tifffile

    try:
        a = tifffile.imread(f)
    except Exception as exc:   # tifffile raises several types for a damaged file
        raise InputFileError(f"cannot read {f} ({type(exc).__name__}); write the folder again.") from None
    if a.ndim == 2:
        a = a[None]
    if a.ndim != 3 or not np.issubdtype(a.dtype, np.integer):
        raise InputFileError(f"{f} must be a (T, Y, X) integer label stack, got shape {a.shape} of {a.dtype}; "
                             "write the folder again.")
    return a


def _trace(labels):
    """``[(frame, label, (K, 2) x, y)]``: the outer boundary of each label of a ``(T, Y, X)`` stack.

    The boundary runs along the pixel edges' midpoints (skimage.measure.find_contours at
    level 0.5 of the padded mask); of several pieces the longest is kept.
    """
    from skimage.measure import find_contours, regionprops

    out = []
    for t, img in enumerate(labels):
        for reg in regionprops(img):
            r0, c0 = reg.bbox[:2]
            m = np.pad(reg.image.astype(float), 1)
            cs = find_contours(m, 0.5)
            if not cs:
                continue
            c = max(cs, key=len)[:-1]                                   # closed: drop the repeated vertex
            out.append((t, int(reg.label), np.column_stack([c[:, 1] + c0 - 1, c[:, 0] + r0 - 1])))
    return out


def polygon_table(items, id_name):
    """The table of ``crack_polygons.csv`` / ``cluster_polygons.csv``: one row per vertex.

    Parameters
    ----------
    items : iterable of (int, int, (K, 2) array)
        ``(frame, id, vertices)``, the vertices as x, y in px (labkit's pixel-centre coordinates).
    id_name : str
        The id column, ``"crack"`` or ``"cluster"``.

    Returns
    -------
    pandas.DataFrame
        Columns ``frame, <id_name>, vertex, x_px, y_px``.

    Examples
    --------
    >>> polygon_table([(2, 1, [[0.0, 0.0], [3.0, 0.0], [3.0, 2.5]])], "crack").values.tolist()
    [[2.0, 1.0, 0.0, 0.0, 0.0], [2.0, 1.0, 1.0, 3.0, 0.0], [2.0, 1.0, 2.0, 3.0, 2.5]]
    """
    import pandas as pd

    rows = [(int(f), int(k), v, float(x), float(y)) for f, k, xy in items
            for v, (x, y) in enumerate(np.asarray(xy, dtype=float).reshape(-1, 2))]
    return pd.DataFrame(rows, columns=["frame", id_name, "vertex", "x_px", "y_px"])


def read_polygons(folder, name, id_name):
    """``[(frame, id, (K, 2) x, y)]`` from a polygon table of the folder, or None if it is absent."""
    f = Path(folder) / name
    if not f.is_file():
        return None
    df = _csv(f, ["frame", id_name, "vertex", "x_px", "y_px"]).sort_values(["frame", id_name, "vertex"],
                                                                           kind="stable")
    return [(int(fr), int(k), g[["x_px", "y_px"]].to_numpy(float))
            for (fr, k), g in df.groupby(["frame", id_name], sort=True)]


@_folder_doc
def read_crack_polygons(folder):
    """Each crack as a polygon: ``[(frame, crack, (K, 2) array of x, y)]`` px, or None without crack geometry.

    From ``crack_polygons.csv``, else traced around the labels of ``crack_labels.tif``.

    {params: folder}

    Returns
    -------
    list of (int, int, (K, 2) ndarray), or None
        ``(frame, crack, vertices)`` of each crack, the vertices x and y in px.

    Raises
    ------
    InputFileError
        If ``crack_polygons.csv`` lacks its columns or ``crack_labels.tif`` is unreadable.

    Examples
    --------
    >>> d = _example_folder({"crack_polygons.csv":
    ...                      "frame,crack,vertex,x_px,y_px\\n3,1,0,0,0\\n3,1,1,4,0\\n3,1,2,4,1\\n"})
    >>> [(f, k, p.shape) for f, k, p in read_crack_polygons(d)]
    [(3, 1, (3, 2))]
    """
    polys = read_polygons(folder, CRACK_POLYGONS, "crack")
    if polys is not None:
        return polys
    lab = read_labels(folder, CRACK_LABELS)
    if lab is None:
        return None
    return _trace(lab)


def read_crack_points(folder):
    """The cracks of ``cracks.csv`` as points: a DataFrame ``frame, crack, centroid_x_px, centroid_y_px``."""
    f = Path(folder) / "cracks.csv"
    if not f.is_file():
        import pandas as pd

        return pd.DataFrame(columns=["frame", "crack", "centroid_x_px", "centroid_y_px"])
    df = _csv(f, ["frame", "crack", "centroid_x_px", "centroid_y_px"])
    df = df[np.isfinite(df.centroid_x_px.to_numpy(float)) & np.isfinite(df.centroid_y_px.to_numpy(float))]
    return df[["frame", "crack", "centroid_x_px", "centroid_y_px"]].reset_index(drop=True)
