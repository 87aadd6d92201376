"""allattitude: singularity-free aircraft attitude and flight-path computation.

Conventions (see docs/conventions.md): SI units inside; reference frame local horizon,
x north, y east, z down; quaternions Hamilton, scalar first, rotating the
reference frame into the body frame, so ``v_body = dcm_from_quat(q) @ v_ref``.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

from .errors import *  # noqa: F401,F403

__version__ = "0.1.0"

# Heavy submodules are imported on first use so that `allattitude --version` stays instant.
_LAZY = {
    "propagate": ("allattitude.attitude.propagate", "propagate"),
    "propagate_batch": ("allattitude.attitude.batch", "propagate_batch"),
    "rotation": ("allattitude.rotation", None),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        mod, attr = _LAZY[name]
        m = import_module(mod)
        return m if attr is None else getattr(m, attr)
    raise AttributeError(f"module 'allattitude' has no attribute {name!r}")
