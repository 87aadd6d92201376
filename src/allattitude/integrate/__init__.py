"""Fixed-step integrators as data: Butcher tableaux, Adams–Bashforth rows, Lie-group steppers.

The schemes here are numbers and scalar formulas only.  The one fixed-step driver that
reads them (stages from ``A, b, c``; Adams–Bashforth history ``beta`` with an explicit
start-up tableau and an explicit history state passed in and out; the Lie-group update
``q ⊗ Exp(σ)``) is :func:`allattitude.attitude._kernels._additive_body` /
``_lie_body``, compiled by numba per (method, scheme).
"""

from .lie import LIE_SCHEMES, LieScheme
from .tableaus import (
    ADAMS_BASHFORTH,
    ADDITIVE_INTEGRATORS,
    STARTUP_RULES,
    TABLEAUS,
    AdamsBashforth,
    ButcherTableau,
    ab_order_conditions,
    get_adams_bashforth,
    get_tableau,
    real_stability_limit,
    rk_order_conditions,
)

__all__ = [
    "ADAMS_BASHFORTH",
    "ADDITIVE_INTEGRATORS",
    "LIE_SCHEMES",
    "STARTUP_RULES",
    "TABLEAUS",
    "AdamsBashforth",
    "ButcherTableau",
    "LieScheme",
    "ab_order_conditions",
    "get_adams_bashforth",
    "get_tableau",
    "real_stability_limit",
    "rk_order_conditions",
]
