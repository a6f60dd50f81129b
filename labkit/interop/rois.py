"""The outline and cracks of every frame of an analysis as an ImageJ/Fiji ROI set (a ``.zip`` of ``.roi`` files).

Open it in Fiji with the analysed stack: *Analyze > Tools > ROI Manager >
More > Open...*, then *Show All*; each ROI is tied to its frame, so stepping
through the stack shows that frame's outline and cracks. Names are
``outline_t0012`` and ``crack_t0012_03`` (frame 12 counted from 0 as in the
CSV tables, i.e. Fiji's slice 13; crack 3 of ``cracks.csv`` in that frame).

Where the analysis read part of the file (``summary.json`` ``selection``: frames,
crop), the ROIs are placed on the file's frames and pixels, so they match the
file opened in Fiji; their names keep the analysis' frame numbers.

Written with the ``roifile`` package. Polygons keep sub-pixel vertices, shifted
by half a pixel into ImageJ's coordinates (see :mod:`labkit.interop`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from labkit.errors import InputFileError, ParameterError
from labkit.interop.folder import folder_kind, read_crack_points, read_crack_polygons, read_outlines, read_summary

__all__ = ["export_rois", "to_imagej_xy", "from_imagej_xy", "OUTLINE_COLOR", "CRACK_COLOR"]

#: ImageJ's coordinates of labkit's pixel-centre coordinates: half a pixel more (pixel corners at integers).
IMAGEJ_OFFSET_PX = 0.5
#: Stroke colours, ARGB: the outline yellow, the cracks red (as in labkit's overlays).
OUTLINE_COLOR = b"\xff\xff\xff\x00"
CRACK_COLOR = b"\xff\xff\x00\x00"


def to_imagej_xy(xy):
    """labkit's ``(K, 2)`` x, y (pixel centres at integers) in ImageJ's coordinates (pixel corners at integers).

    Parameters
    ----------
    xy : (K, 2) array_like
        x, y (px) in labkit's convention.

    Returns
    -------
    (K, 2) ndarray of float
        ``xy`` plus :data:`IMAGEJ_OFFSET_PX` (px).

    Examples
    --------
    >>> to_imagej_xy([[0.0, 2.0]])
    array([[0.5, 2.5]])
    """
    return np.asarray(xy, dtype=float) + IMAGEJ_OFFSET_PX


def from_imagej_xy(xy):
    """ImageJ's ``(K, 2)`` x, y in labkit's coordinates: the inverse of :func:`to_imagej_xy`.

    Parameters
    ----------
    xy : (K, 2) array_like
        x, y (px) in ImageJ's convention (pixel corners at integers).

    Returns
    -------
    (K, 2) ndarray of float
        ``xy`` minus :data:`IMAGEJ_OFFSET_PX` (px).

    Examples
    --------
    >>> from_imagej_xy(to_imagej_xy([[3.0, 4.0]]))
    array([[3., 4.]])
    """
    return np.asarray(xy, dtype=float) - IMAGEJ_OFFSET_PX


def _roifile():
    try:
        import roifile
    except ImportError:
        from labkit.errors import LabkitError

        raise LabkitError("export_rois needs the roifile package, which is not installed; pip install "
                          "'labkit[roifile]' (or pip install roifile).") from None
    return roifile


def _roi(xy, name, frame, hyperstack, channel, color, point=False, sel=None):
    roifile = _roifile()

    if sel is not None:                                  # the analysis read part of the file: its frames, pixels
        fr, crop = sel["frames"], sel["crop"]
        if fr is not None:
            frame = (fr.start or 0) + frame * (fr.step or 1)
        if crop is not None:
            xy = np.asarray(xy, dtype=float) + np.array([crop[0], crop[1]], dtype=float)
    pos = {"c": channel, "t": frame} if hyperstack else {"position": frame}
    roi = roifile.ImagejRoi.frompoints(to_imagej_xy(xy), name=name, **pos)
    if point:
        roi.roitype = roifile.ROI_TYPE.POINT
    else:
        roi.roitype = roifile.ROI_TYPE.POLYGON if len(xy) > 2 else roifile.ROI_TYPE.POLYLINE
    roi.stroke_color = color
    return roi


def _bead_rois(folder, hyperstack, ch, sel):
    from labkit.interop.folder import _csv, circle_polygon

    det = _csv(Path(folder) / "detections.csv", ["frame", "particle", "x_px", "y_px", "radius_px"])
    det = det[np.isfinite(det[["frame", "particle", "x_px", "y_px", "radius_px"]].to_numpy(float)).all(axis=1)]
    return [_roi(circle_polygon(x, y, r), f"bead_t{int(f):04d}_p{int(p):04d}", int(f), hyperstack, ch,
                 OUTLINE_COLOR, sel=sel)
            for f, p, x, y, r in det[["frame", "particle", "x_px", "y_px", "radius_px"]].itertuples(index=False)
            if r > 0]


def export_rois(analysis_dir, out_zip, *, overwrite: bool = False, hyperstack: bool | None = None,
                cracks: bool = True) -> int:
    """Write the outline and the cracks of every frame of an analysis folder as an ImageJ ROI zip.

    Of a beads folder (``labkit beads``), each detected bead is written as a
    circle named ``bead_t0012_p0007`` (particle 7 of ``detections.csv``).

    The outline is the folder's ``outline_polygons.csv``, else the circle of
    ``timeseries.csv`` (centre and radius of each frame); the cracks are
    ``crack_polygons.csv``, else traced around ``crack_labels.tif``, else the
    crack centroids of ``cracks.csv`` as point ROIs (see
    :mod:`labkit.interop.folder`).

    Parameters
    ----------
    analysis_dir : str or Path
        A folder written by ``labkit analyze`` (:meth:`TimelapseAnalysis.write`)
        or ``labkit beads``.
    out_zip : str or Path
        The ROI set to write, ending in ``.zip``; written atomically.
    overwrite : bool
        Replace an existing file.
    hyperstack : bool, optional
        Tie each ROI to its frame by the hyperstack position (channel, time;
        for a multi-channel ImageJ hyperstack) instead of the stack position
        (slice; for a plain time-lapse stack). Default: hyperstack when the
        analysis read one channel of a multi-channel file (``summary.json``
        ``options.channel`` set).
    cracks : bool
        Also write the cracks.

    Returns
    -------
    int
        The number of ROIs written.

    Raises
    ------
    InputFileError
        ``analysis_dir`` is not an analysis or beads folder, or a table is unreadable.
    ParameterError
        ``out_zip`` does not end in ``.zip``, or exists and ``overwrite`` is False.
    LabkitError
        The ``roifile`` package is not installed (``pip install "labkit[roifile]"``).

    Examples
    --------
    >>> import tempfile, pathlib, roifile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "timeseries.csv").write_text("frame,center_x_px,center_y_px,radius_px\\n0,50,40,30\\n1,50,40,29\\n")
    >>> export_rois(d, d / "rois.zip")
    2
    >>> [(r.name, r.position) for r in roifile.roiread(d / "rois.zip")]
    [('outline_t0000', 1), ('outline_t0001', 2)]
    """
    from labkit._atomic import atomic_path

    out_zip = Path(out_zip)
    if out_zip.suffix.lower() != ".zip":
        raise ParameterError(f"out_zip (-o) must end in .zip (an ImageJ ROI set), got {str(out_zip)!r}; "
                             "e.g. -o rois.zip.")
    if out_zip.is_dir():
        raise ParameterError(f"out_zip (-o) {str(out_zip)!r} is a folder; give a file name ending in .zip.")
    if out_zip.exists() and not overwrite:
        raise ParameterError(f"out_zip (-o) {str(out_zip)!r} exists; choose another name or pass --overwrite "
                             "(overwrite=True).")
    _roifile()
    kind = folder_kind(analysis_dir)
    summary = read_summary(analysis_dir)
    channel = (summary.get("options") or {}).get("channel")
    if hyperstack is None:
        hyperstack = isinstance(channel, int)
    ch = int(channel) if isinstance(channel, int) else 0
    from labkit.interop.folder import selection

    sel = selection(summary)
    if sel["frames"] is not None and (sel["frames"].start or 0) < 0:
        sel["frames"] = None                             # counted from the end: the file's length is not known here
    if kind == "beads":
        rois = _bead_rois(analysis_dir, hyperstack, ch, sel)
    else:
        rois = [_roi(xy, f"outline_t{f:04d}", f, hyperstack, ch, OUTLINE_COLOR, sel=sel) for f, xy in
                sorted(read_outlines(analysis_dir).items())]
    if cracks and kind == "analysis":
        polys = read_crack_polygons(analysis_dir)
        if polys is not None:
            rois += [_roi(xy, f"crack_t{f:04d}_{k:02d}", f, hyperstack, ch, CRACK_COLOR, sel=sel)
                     for f, k, xy in polys if len(xy) >= 2]
        else:
            pts = read_crack_points(analysis_dir)
            rois += [_roi(np.array([[x, y]]), f"crack_t{int(f):04d}_{int(k):02d}", int(f), hyperstack, ch,
                          CRACK_COLOR, point=True, sel=sel) for f, k, x, y in pts.itertuples(index=False)]
    if not rois:
        raise InputFileError(f"{analysis_dir} has no frame with an outline or a bead (timeseries.csv radius_px or "
                             "detections.csv empty); nothing to export.")
    roifile = _roifile()
    with atomic_path(out_zip) as tmp:
        tmp.unlink()                                     # roiwrite appends to an existing zip
        roifile.roiwrite(tmp, rois, mode="w")
    return len(rois)
