"""Studies built on the library: the 2006 comparison study reproduced (:mod:`.shin2006`).

A study only calls the public API (``allattitude.propagate``, the reference solution, the
rotation library); it never reaches into an integrator's internals.
"""

from __future__ import annotations

__all__ = ["shin2006"]
