"""One JSON sanitizer for every file the package writes.

NumPy scalars and arrays become plain Python values; NaN and infinities become ``None``
(JSON has no NaN, and a silent ``NaN`` literal would make the file unreadable by strict
parsers), so a missing number is always visible as ``null``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["to_jsonable"]


def to_jsonable(x: Any) -> Any:
    """Return ``x`` with containers converted recursively and non-finite floats as ``None``.

    Parameters
    ----------
    x : Any
        Nested dicts, lists, tuples, NumPy arrays and scalars, and plain values.

    Returns
    -------
    Any
        A value ``json.dumps(..., allow_nan=False)`` accepts (dict keys become ``str``).
    """
    if isinstance(x, dict):
        return {str(k): to_jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [to_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return to_jsonable(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        v = float(x)
        return v if math.isfinite(v) else None
    return x
