"""How every compiled flight kernel is compiled: the numba options and the source tag of its cache key.

Numba's on-disk cache only watches the file that defines the cached function; the physics
lives in other modules (tables, atmosphere, force law, formulations, the integrator's step).
Every flight kernel is made by a factory that captures :func:`source_tag` (a hash of all
those sources) as a closure constant, which numba puts in its cache key: editing any of those
files recompiles instead of serving stale machine code.  Private to :mod:`allattitude.flight`
(used by ``model/_compiled.py``, ``eom/model.py`` and ``_kernel.py``).
"""

from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path
from typing import Any

__all__ = ["JIT_OPTIONS", "source_tag"]

JIT_OPTIONS: dict[str, Any] = {"cache": True, "error_model": "numpy", "fastmath": False}


@lru_cache(maxsize=1)
def source_tag() -> int:
    """Hash of every source file the compiled flight kernels are built from."""
    flight = Path(__file__).resolve().parent
    files = sorted(flight.joinpath("model").glob("*.py")) + sorted(flight.joinpath("eom").glob("*.py"))
    files += [flight / "atmosphere.py", flight / "_kernel_model.py", flight / "_jit.py"]  # _jit: the options
    files += sorted(flight.parent.joinpath("integrate").glob("*.py"))  # the RK step, locator, select primitive
    files += sorted(flight.parent.joinpath("air").glob("*.py"))  # the wind fields the kernels evaluate
    h = hashlib.sha1()
    for f in files:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return int(h.hexdigest()[:15], 16)
