"""Kernel inputs of a fixed-step scheme: its arrays, its rate nodes and their table lookup.

The compiled drivers (:mod:`._kernels`, :mod:`._lie_kernels`) read the rates of a stage either
from a named profile evaluated in the kernel or from a table sampled here (:func:`rate_inputs`):
row = step index (+1 for a node at c = 1), column = the node's index among the scheme's
distinct fractional nodes (:func:`fractional_nodes`, :func:`node_lookup`).  Used by
:func:`~.propagate.propagate`, :func:`~.batch.propagate_batch` and the kernel factories.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from ..integrate.lie import LIE_SCHEMES
from ..integrate.tableaus import ADAMS_BASHFORTH, TABLEAUS
from .rates import TABLE_ID, RateProfile, sample_callable

__all__ = ["METHOD_IDS", "STATE_SIZES", "fractional_nodes", "node_lookup", "rate_inputs", "scheme_arrays",
           "scheme_nodes"]

#: kernel id of each method (``mid`` of :func:`._kernels.make_additive_kernels`)
METHOD_IDS = {"quaternion": 0, "dcm": 1, "dual_euler": 2, "euler321": 3}
#: size of each method's integrated state
STATE_SIZES = {"quaternion": 4, "dcm": 9, "dual_euler": 3, "euler321": 3}


@lru_cache(maxsize=None)
def scheme_arrays(integrator: str, startup: str):
    """(A, b, c, beta) as writable float64 arrays for the kernel (one signature for all)."""
    if integrator in ADAMS_BASHFORTH:
        tab = TABLEAUS[startup]
        beta = np.array(ADAMS_BASHFORTH[integrator].beta)
    else:
        tab = TABLEAUS[integrator]
        beta = np.zeros(0)
    return np.array(tab.A), np.array(tab.b), np.array(tab.c), beta



@lru_cache(maxsize=None)
def scheme_nodes(integrator: str, startup: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(c, cols, srow, scol) of a scheme: its nodes and their rate-table lookup (cached)."""
    c = np.array(LIE_SCHEMES[integrator].c) if integrator in LIE_SCHEMES else scheme_arrays(integrator, startup)[2]
    cols = fractional_nodes([c])
    srow, scol = node_lookup(c, cols)
    return c, cols, srow, scol


def node_lookup(c: np.ndarray, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Row offset and column of each node c in a table with fractional columns ``cols``."""
    srow = np.zeros(c.size, dtype=np.int64)
    scol = np.zeros(c.size, dtype=np.int64)
    for i, ci in enumerate(c):
        if ci >= 1.0 - 1e-15:
            srow[i], frac = 1, 0.0
        else:
            frac = ci
        scol[i] = int(np.argmin(np.abs(cols - frac)))
    return srow, scol


def fractional_nodes(cs: list[np.ndarray]) -> np.ndarray:
    allc = np.concatenate([np.asarray(x, float) for x in cs] + [np.zeros(1)])
    frac = np.where(allc >= 1.0 - 1e-15, 0.0, allc)
    return np.unique(np.round(frac, 15))


_DUMMY_TAB = np.zeros((1, 1, 3))


def rate_inputs(rates_obj: Any, node_sets: list[np.ndarray], n_steps: int, h: float, t0: float,
                 cols: np.ndarray | None = None):
    """(prof_id, par (3,), tab, cols) for the kernel."""
    if cols is None:
        cols = fractional_nodes(node_sets)
    if isinstance(rates_obj, RateProfile):
        par = np.zeros(3)
        par[: len(rates_obj.params)] = rates_obj.params
        return rates_obj.kernel_id, par, _DUMMY_TAB, cols
    # Rows 0..n-1 hold the nodes t_i + c h of step i; row n is read only at c = 0 (a node at
    # c = 1 of the last step), so only t0 + n h is sampled there: the other columns would lie
    # past the horizon, where a user's rates may be undefined.  They are never read.
    times = t0 + (np.arange(n_steps)[:, None] + cols[None, :]) * h
    vals = sample_callable(rates_obj, np.append(times.ravel(), t0 + n_steps * h))
    tab = np.empty((n_steps + 1, cols.size, 3))
    tab[:n_steps] = vals[:-1].reshape(n_steps, cols.size, 3)
    tab[n_steps] = vals[-1]
    return TABLE_ID, np.zeros(3), tab, cols

