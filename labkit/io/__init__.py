"""Reading microscope time-lapses: TIFF / OME-TIFF, ND2, image folders and videos.

:func:`open_stack` returns a :class:`Stack`: frames are read lazily, one at a
time, as 2-D float32 arrays ``(row, col)``; memory does not grow with the length
of the stack. Calibration (``pixel_size_um``, ``interval_s``) comes from OME or
ImageJ metadata when present and can be overridden.
"""

from labkit.io.stack import Stack, open_stack

__all__ = ["Stack", "open_stack"]
