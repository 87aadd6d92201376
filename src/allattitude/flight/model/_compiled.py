"""numba-compiled entry points of the flight model (compiled lazily, cached on disk).

Numba's on-disk cache only watches the file that defines the cached function; the physics
lives in other modules (tables, atmosphere, force law, formulations).  Every kernel here is
made by a factory that captures :func:`source_tag` (a hash of all flight-model sources) as a
closure constant, which numba puts in its cache key: editing any of those files recompiles
instead of serving stale machine code.
"""

from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path
from typing import Any

from numba import njit

__all__ = ["source_tag", "aero_forces_scalar", "JIT_OPTIONS"]

JIT_OPTIONS = {"cache": True, "error_model": "numpy", "fastmath": False}


@lru_cache(maxsize=1)
def source_tag() -> int:
    """Hash of every source file the compiled flight kernels are built from."""
    flight = Path(__file__).resolve().parent.parent
    files = sorted(flight.joinpath("model").glob("*.py")) + sorted(flight.joinpath("eom").glob("*.py"))
    files.append(flight / "atmosphere.py")
    h = hashlib.sha1()
    for f in files:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return int(h.hexdigest()[:15], 16)


@lru_cache(maxsize=1)
def _aero_forces_kernel() -> Any:
    from .forces import aero_forces, unpack_params

    tag = source_tag()

    def aero_forces_scalar(h_m, speed_mps, lift_coefficient, throttle, pv):
        if tag < 0:  # never true: keeps the source tag in numba's cache key
            return aero_forces(h_m, speed_mps, lift_coefficient, throttle, unpack_params(pv))
        return aero_forces(h_m, speed_mps, lift_coefficient, throttle, unpack_params(pv))

    return njit(**JIT_OPTIONS)(aero_forces_scalar)


def aero_forces_scalar(h_m: float, speed_mps: float, lift_coefficient: float, throttle: float,
                       pv: Any) -> tuple[float, ...]:
    """Compiled :func:`allattitude.flight.model.forces.aero_forces` on floats.

    ``pv`` is the packed parameter vector (:func:`allattitude.flight.model.forces.pack_params`).
    """
    return _aero_forces_kernel()(h_m, speed_mps, lift_coefficient, throttle, pv)
