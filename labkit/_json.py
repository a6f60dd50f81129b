"""Strict JSON for outputs (private): numpy scalars to Python, NaN and infinities to null."""

from __future__ import annotations

import math


def finite_or_none(x):
    return None if x is None or (isinstance(x, float) and not math.isfinite(x)) else x


def json_clean(obj, *, digits: int | None = None):
    """Plain JSON: numpy scalars to Python, NaN and infinities to null (documented in --help).

    ``digits``: round every float to that many significant digits (7 in written
    outputs: the precision that is meaningful for a measurement).
    """
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): json_clean(v, digits=digits) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_clean(v, digits=digits) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_clean(obj.tolist(), digits=digits)
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        obj = finite_or_none(obj)
        if obj is not None and digits is not None and obj != 0:
            obj = float(f"{obj:.{digits}g}")
        return obj
    return obj
