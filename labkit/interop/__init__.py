"""Exchange with other tools: ImageJ/Fiji ROI sets (:mod:`.rois`) and a napari reader (:mod:`.napari`).

Both read the folders the workflows write, not the images again:

* an analysis folder (:meth:`labkit.workflows.analysis.TimelapseAnalysis.write`):
  ``timeseries.csv`` (the outline's ``center_x_px``, ``center_y_px``,
  ``radius_px`` per frame), ``cracks.csv``, ``summary.json`` and, where the crack
  measurement writes them, the geometry files named in :mod:`.folder`;
* a beads folder (:meth:`labkit.workflows.beadsizing.BeadAnalysis.write`):
  ``detections.csv`` (``frame``, ``particle``, ``x_px``, ``y_px``, ``radius_px``)
  and ``summary.json``.

Pixel coordinates in labkit's tables have the centre of the top-left pixel at
``(0, 0)``; ImageJ puts that pixel's centre at ``(0.5, 0.5)`` (its integer
coordinates are pixel corners), so :mod:`.rois` adds half a pixel; napari uses
labkit's convention (pixel centres at integers) and gets the values unchanged.
"""

__all__: list[str] = []
