"""Strict JSON for outputs (private): numpy scalars to Python, NaN and infinities to null."""

from __future__ import annotations

import math


def finite_or_none(x):
    return None if x is None or (isinstance(x, float) and not math.isfinite(x)) else x


def json_clean(obj):
    """Plain JSON: numpy scalars to Python, NaN and infinities to null (documented in --help)."""
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): json_clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_clean(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float):
        return finite_or_none(obj)
    return obj
