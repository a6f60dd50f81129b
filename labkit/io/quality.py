"""What is wrong with a frame, said before any measurement is tried on it."""

from __future__ import annotations

import numpy as np

from labkit.errors import ParameterError

__all__ = ["check_frame"]


def check_frame(img, *, min_side_px: int = 2) -> str | None:
    """Say what makes a frame unusable for image analysis, or None if nothing does.

    The reader does not look at pixel values (frames are read lazily, and a
    stack of constant frames is still a readable file); an analysis calls this on
    each frame and records the answer as that frame's failure, so a bad frame is
    reported by name instead of failing inside the segmentation, and a good frame
    beside it is still measured. The checks, in order: no pixels, too thin, every
    pixel NaN, some pixels NaN, infinite pixels, every pixel zero, every pixel
    equal.

    Parameters
    ----------
    img : (M, N) array_like
        One frame (any real dtype).
    min_side_px : int, optional
        The smallest number of rows and of columns a usable frame has (default 2:
        a single row or column is a line, not an image).

    Returns
    -------
    str or None
        A short phrase (``"every pixel is 0"``, ``"3 pixels are infinite"``,
        ``"1 x 20000 px: ..."``) or None when the frame is usable.

    Raises
    ------
    ParameterError
        If ``img`` is not 2-D or not real, or ``min_side_px`` is not an integer >= 1.

    Examples
    --------
    >>> import numpy as np
    >>> check_frame(np.zeros((40, 60)))
    'every pixel is 0'
    >>> a = np.arange(12.0).reshape(3, 4); a[1, 2] = np.inf
    >>> check_frame(a)
    '1 pixel is infinite (of 12)'
    >>> check_frame(np.arange(12.0).reshape(3, 4)) is None
    True
    """
    if isinstance(min_side_px, bool) or not isinstance(min_side_px, (int, np.integer)) or min_side_px < 1:
        raise ParameterError(f"min_side_px must be an integer >= 1 (rows and columns of a usable frame), "
                             f"got {min_side_px!r}.")
    a = np.asarray(img)
    if a.ndim != 2:
        raise ParameterError(f"img must be a 2-D frame (rows, cols), got shape {a.shape}; "
                             "read frames with labkit.io.open_stack, which gives 2-D frames.")
    if not (np.issubdtype(a.dtype, np.number) or a.dtype == bool) or np.iscomplexobj(a):
        raise ParameterError(f"img must hold real numbers, got dtype {a.dtype}.")
    rows, cols = a.shape
    if a.size == 0:
        return f"the frame has no pixels ({rows} x {cols} px)"
    if min(rows, cols) < min_side_px:
        return (f"{rows} x {cols} px: a frame needs at least {min_side_px} rows and columns; "
                "crop less or check the file's axes")
    if np.issubdtype(a.dtype, np.floating):
        nan = np.isnan(a)
        n_nan = int(nan.sum())
        if n_nan == a.size:
            return "every pixel is NaN"
        if n_nan:
            return f"{_pixels(n_nan)} NaN (of {a.size})"
        n_inf = int(np.isinf(a).sum())
        if n_inf:
            return f"{_pixels(n_inf)} infinite (of {a.size})"
    lo, hi = a.min(), a.max()
    if lo == hi:
        return "every pixel is 0" if lo == 0 else f"every pixel has the same value ({lo:.6g})"
    return None


def _pixels(n: int) -> str:
    return "1 pixel is" if n == 1 else f"{n} pixels are"
