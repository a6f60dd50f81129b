"""Reading microscope time-lapses: TIFF, ImageJ hyperstacks, OME-TIFF, ND2, image folders and videos.

:func:`open_stack` returns a :class:`Stack`: frames are read lazily, one at a
time, as 2-D float32 arrays ``(row, col)``; memory does not grow with the length
of the stack. Calibration (``pixel_size_um``, ``interval_s``) comes from OME or
ImageJ metadata when present and can be overridden.

Which axis is time
------------------
The axes come from the file's metadata (tifffile's ``series.axes``: ImageJ's
``frames/slices/channels``, OME's ``DimensionOrder`` and sizes, ND2's sizes),
never from the shape alone:

* T is time. A Z axis (size > 1) beside it needs ``z=`` and a C axis needs
  ``channel=``; without them :func:`open_stack` raises
  :class:`~labkit.errors.ParameterError` naming the flag (there is no implicit
  reduction such as a maximum projection). A 4 T x 3 Z x 2 C hyperstack is 4
  frames, never 24.
* With no T, the one axis of size > 1 that is left (the slices of a plain Fiji
  stack, the channels tifffile writes for an ImageJ stack without ``axes``, the
  pages of a plain multi-page TIFF) is time, and :attr:`Stack.notes` says so.
* One planar RGB(A) page that tifffile wrote from a ``(3, Y, X)`` or
  ``(4, Y, X)`` array without ``photometric`` (its shape in the description), or
  one with more than 8 bits per sample from another writer, is 3 or 4 grey
  frames, with a note. Interleaved RGB ``(Y, X, 3)`` is colour: luminance, or
  ``channel=`` for one colour.
* Any other axis of size > 1 (positions, angles) is an
  :class:`~labkit.errors.InputFileError`.

A truncated TIFF (data past the end of the file, an IFD chain that breaks, fewer
pages than ImageJ's ``images``) is an :class:`~labkit.errors.InputFileError` at
:func:`open_stack`, and frames are never dropped: a frame that cannot be read
raises when it is read. Pixel values are not checked when reading (a constant
stack is a readable file): :func:`check_frame` says what is wrong with a frame
(no pixels, a single row, NaN, inf, all zeros, constant) so an analysis can
record it as that frame's failure.

Selections and times
--------------------
``frames="START:STOP[:STEP]"`` and ``crop=(x0, y0, x1, y1)`` are applied when a
frame is read; ``Stack.interval_s`` is the file's interval times the step, and
:meth:`Stack.times` (:func:`frame_times`) gives each frame's time from frame 0 of
the file: the file's own per-frame timestamps (OME ``Plane/@DeltaT``) when it has
them and no interval was given, else frame number times the interval, else frame
numbers with a note when the interval is unknown. Use it rather than
``i * st.interval_s``, which is wrong after ``frames=`` with a START and for
unevenly spaced recordings.
:func:`parse_frames`, :func:`parse_crop`, :func:`parse_channel` turn the command
line's strings into these values.
"""

from labkit.io.options import parse_channel, parse_crop, parse_frames
from labkit.io.quality import check_frame
from labkit.io.stack import Stack, open_stack
from labkit.io.times import FrameTimes, frame_times

__all__ = ["Stack", "open_stack", "parse_frames", "parse_crop", "parse_channel", "check_frame", "FrameTimes",
           "frame_times"]
