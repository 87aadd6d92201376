"""One BLAS thread while an optimizer runs small dense linear algebra.

SciPy's SLSQP (1.16 and later) solves its tiny QP subproblems (tens of variables) through the
OpenBLAS that SciPy bundles; with OpenBLAS's default of one thread per core, its worker threads
spin between those calls.  Measured on the min-time climb by shooting (21 nodal points, SLSQP,
2-core machine shared with other jobs): 19.1 s CPU with the default threads, 8.1 s with one
(``OPENBLAS_NUM_THREADS=1``), the same optimum.  :func:`single_threaded_blas` sets every OpenBLAS
loaded in the process (NumPy's, SciPy's, CasADi's) to one thread for the duration of a block and
restores the previous counts afterwards; where no OpenBLAS is found (another BLAS, another OS) it
does nothing.
"""

from __future__ import annotations

import ctypes
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["single_threaded_blas"]

#: (set, get) symbol pairs of the OpenBLAS builds in use: plain, SciPy's 32-bit and NumPy's 64-bit-integer
_SYMBOLS = (("openblas_set_num_threads", "openblas_get_num_threads"),
            ("scipy_openblas_set_num_threads", "scipy_openblas_get_num_threads"),
            ("scipy_openblas_set_num_threads64_", "scipy_openblas_get_num_threads64_"))


def _loaded_openblas() -> list[str]:
    """Paths of the OpenBLAS shared objects mapped into this process (Linux: /proc/self/maps)."""
    if not sys.platform.startswith("linux"):
        return []
    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as fh:
            paths = {line.split(maxsplit=5)[-1].strip() for line in fh if "openblas" in line}
    except OSError:
        return []
    return sorted(p for p in paths if p.startswith("/"))


def _controls() -> list[tuple[Any, Any]]:
    """(set, get) functions of every loaded OpenBLAS."""
    out = []
    for path in _loaded_openblas():
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for set_name, get_name in _SYMBOLS:
            setter, getter = getattr(lib, set_name, None), getattr(lib, get_name, None)
            if setter is not None and getter is not None:
                setter.argtypes, setter.restype, getter.restype = [ctypes.c_int], None, ctypes.c_int
                out.append((setter, getter))
                break
    return out


@contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Every loaded OpenBLAS at one thread inside the block (see module); restored on exit."""
    saved = []
    for setter, getter in _controls():
        n = int(getter())
        if n != 1:
            setter(1)
            saved.append((setter, n))
    try:
        yield
    finally:
        for setter, n in saved:
            setter(n)
