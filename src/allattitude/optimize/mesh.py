"""Mesh refinement of the collocation: an error estimate per interval, and the refined mesh.

After a solve each interval is flown again from its collocated start state by RK4 (8 steps, the
interval's quadratic control, clipped to the control bounds as the re-simulation flies it) and
the largest scaled difference at its end is the interval's error estimate; intervals above
``refine_tol`` are split (into 2-4 parts, by how far above).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..integrate.explicit import rk_step
from ..integrate.tableaus import get_tableau

__all__ = ["interval_errors", "refine_mesh", "switch_intervals"]


def interval_errors(tr: Any, states: np.ndarray, controls: np.ndarray, tf: float, sigma: float | None = None,
                    substeps: int = 8) -> np.ndarray:
    """Scaled end-of-interval difference between collocation and an RK4 flight of each interval
    of the :class:`~allattitude.optimize.transcription.Transcription` ``tr``."""
    N = tr.n_int
    h = tr.interval_lengths(tf, sigma)         # (N,)
    ua, ub, uc = controls[0:-1:2], controls[1::2], controls[2::2]   # (N, m)

    def u_at(theta: Any) -> np.ndarray:          # quadratic through (0, 1/2, 1)
        th = np.asarray(theta)[..., None]
        return (ua * (2 * th - 1) * (th - 1) + ub * 4 * th * (1 - th) + uc * th * (2 * th - 1))

    if tr.f_wind is None:
        fmap = tr.f.map(N)  # the NLP's own derivative function, all intervals in one call

        def rhs(theta: Any, y: np.ndarray) -> np.ndarray:
            return np.asarray(fmap(y.T, u_at(theta).T)).T * h[:, None]
    else:  # in wind: also the time, the interval's start plus theta of its length
        fmap = tr.f_wind.map(N)
        t_start = tr.point_times(tf, sigma)[0:-1:2]

        def rhs(theta: Any, y: np.ndarray) -> np.ndarray:
            return np.asarray(fmap(y.T, u_at(theta).T, (t_start + float(theta) * h)[None, :])).T * h[:, None]

    rk4 = get_tableau("rk4")
    y = states[0:-1:2].copy()
    d = 1.0 / substeps
    theta = 0.0  # the same fraction of every interval
    for _ in range(substeps):
        y = rk_step(rhs, theta, y, d, rk4)
        theta = theta + d
    return np.max(np.abs(y - states[2::2]) / tr.scales, axis=1)


def switch_intervals(tr: Any, controls: np.ndarray) -> np.ndarray:
    """(N,) bool: intervals in which a bounded free control moves across more than half the width of
    its bounds (a bang-bang switch, or chattering between the bounds)."""
    flags = np.zeros(tr.n_int, dtype=bool)
    for name, (lo, hi) in tr.control_bounds_si().items():
        u = controls[:, tr.ct.index(name)]
        three = np.vstack([u[0:-1:2], u[1::2], u[2::2]])
        flags |= (np.max(three, axis=0) - np.min(three, axis=0)) > 0.5 * (hi - lo)
    return flags


def refine_mesh(mesh: np.ndarray, errors: np.ndarray, tol: float, max_split: int = 4,
                switches: np.ndarray | None = None, min_width: float = 0.0) -> np.ndarray:
    """Split every interval whose error exceeds ``tol`` into 2..max_split equal parts.

    A fourth-order method's interval error falls like (1/k)^4 when the interval is cut in k
    parts; k = ceil((error / tol)^(1/4)), clipped to [2, max_split].  Across a switch of a
    bang-bang control (``switches``) the error falls only like 1/k whatever k is, so such an
    interval is only halved, and not at all once it is narrower than ``min_width`` (a fraction of
    t_f): the mesh then stops growing there instead of without bound.
    """
    out = [mesh[0]]
    for k, e in enumerate(errors):
        a, b = mesh[k], mesh[k + 1]
        parts = 1
        if e > tol:
            parts = int(min(max_split, max(2, math.ceil((e / tol) ** 0.25))))
            if switches is not None and switches[k]:
                parts = 2 if 0.5 * (b - a) >= min_width else 1
        for j in range(1, parts + 1):
            out.append(a + (b - a) * j / parts)
    return np.asarray(out)
