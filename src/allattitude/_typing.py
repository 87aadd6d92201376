"""Type aliases for the package's numeric arguments (used in hints only; nothing here runs code).

``Numeric`` is what the backend-neutral formulas take and return: a float, a NumPy array, or a
CasADi ``SX``/``MX`` expression (the same function body builds the NumPy value, the numba kernel's
value and the CasADi graph). CasADi ships no type hints, so to a type checker its half of the
union is ``Any``; the alias still says to a reader what may be passed.
``ArrayLike`` is NumPy's: anything :func:`numpy.asarray` reads (a float, a sequence, an array).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, TypeAlias, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["ArrayLike", "FloatArray", "Numeric"]

#: A float64 NumPy array.
FloatArray: TypeAlias = NDArray[np.float64]

if TYPE_CHECKING:
    import casadi

    Numeric: TypeAlias = Union[float, np.ndarray, casadi.SX, casadi.MX]
else:  # casadi is imported only where a graph is built (it costs ~0.3 s)
    Numeric = Union[float, np.ndarray, "casadi.SX", "casadi.MX"]
