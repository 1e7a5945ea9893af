"""JSON text that every reader parses: NumPy scalars made plain, non-finite numbers null."""

from __future__ import annotations

import json
import math

import numpy as np


def plain(value):
    """``value`` with NumPy scalars made plain and non-finite numbers made None, recursively."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value) if math.isfinite(value) else None
    return value


def json_text(value, **dumps_options) -> str:
    """``json.dumps`` of :func:`plain` ``value`` (strict JSON: no NaN or Infinity)."""
    return json.dumps(plain(value), allow_nan=False, **dumps_options)
