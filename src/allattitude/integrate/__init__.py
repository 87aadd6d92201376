"""Fixed-step integrators as data: Butcher tableaux, Adams–Bashforth rows, Lie-group steppers."""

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
