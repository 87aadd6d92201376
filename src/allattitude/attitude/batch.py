"""Batch propagation: many trajectories at once, in parallel across cores (numba prange).

:func:`propagate_batch` runs the same compiled kernels as :func:`~.propagate.propagate`
(one driver, specialised per method and scheme) over N initial attitudes, each with its
own rate-profile parameters where the named profile has parameters.  Memory: only the kept
samples are stored — ``keep="final"`` holds 2 rows per trajectory (initial and final), so
10⁶ quaternion trajectories need 64 MB of output and no (N, steps) intermediates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from .._validate import as_float_array, check_work
from ..errors import ConfigError, NotUnitQuaternionError, ShapeError, SingularityError
from ..integrate.lie import LIE_SCHEMES
from .. import rotation as rot  # the shared rotation library at the boundary (Euler sets → quaternion)
from . import _convert as cv
from .dcm import ORTHOGONALIZE
from .dual_euler import ordinary_to_reversed, reversed_to_ordinary
from .nodes import METHOD_IDS, STATE_SIZES, node_lookup, rate_inputs, scheme_arrays
from .options import check_names, parse_options, sample_bytes, step_count
from .quaternion import RENORMALIZE
from .rates import PROFILE_DEFAULTS, PROFILE_IDS, RateProfile, constant
from .trajectory import FailureEvent

__all__ = ["propagate_batch", "BatchResult"]


@dataclass
class BatchResult:
    """Result of :func:`propagate_batch`.

    Attributes
    ----------
    t : ndarray (M,)                    times of the kept samples [s] (M = 1 for keep="final")
    native_state : ndarray (N, M, n)    integrated states at the kept samples
    euler_set : ndarray (N, M) int8     dual_euler set per kept sample (0 ordinary, 1 reversed)
    valid : ndarray (N, M) bool         False after a trajectory stopped (values there are NaN)
    failures : dict[int, list[FailureEvent]]   per trajectory index, only those with failures
    n_switches : ndarray (N,)           dual_euler set switches per trajectory
    final_only : bool                   ``keep="final"``: ``.quat`` is (N, 4)
    """

    t: np.ndarray
    native_state: np.ndarray
    euler_set: np.ndarray
    valid: np.ndarray
    method: str
    integrator: str
    step_s: float
    options: dict
    final_only: bool
    failures: dict = field(default_factory=dict)
    n_switches: np.ndarray | None = None

    def _squeeze(self, a: np.ndarray) -> np.ndarray:
        return a[:, -1] if self.final_only else a

    @cached_property
    def _quat_all(self) -> np.ndarray:
        x = self.native_state
        if self.method == "quaternion":
            return x / np.linalg.norm(x, axis=-1, keepdims=True)
        if self.method == "dcm":
            C = x.reshape(x.shape[:-1] + (3, 3))
            ok = np.all(np.isfinite(C), axis=(-1, -2))
            q = np.full(x.shape[:-1] + (4,), np.nan)
            q[ok] = cv.quat_from_dcm(cv.project_to_rotation(C[ok]))
            return q
        # rows after a stop are NaN (see .valid); the rotation library rightly refuses NaN
        # angles, so convert the finite rows only and leave the others NaN
        ok = np.all(np.isfinite(x), axis=-1)
        q = np.full(x.shape[:-1] + (4,), np.nan)
        ordn = ok & (self.euler_set != 1)
        rev = ok & (self.euler_set == 1)
        if ordn.any():
            xo = x[ordn]
            q[ordn] = rot.quat_from_euler(xo[:, 0], xo[:, 1], xo[:, 2])
        if rev.any():
            xr = x[rev]
            q[rev] = rot.quat_from_reversed_euler(xr[:, 0], xr[:, 1], xr[:, 2])
        return q

    @property
    def quat(self) -> np.ndarray:
        """(N, 4) final quaternions for keep="final", else (N, M, 4).

        NaN exactly where ``.valid`` is False (samples after a trajectory stopped; the reason
        is in ``.failures``)."""
        return self._squeeze(self._quat_all)

    @property
    def euler(self) -> np.ndarray:
        """(N, 3) or (N, M, 3) yaw, pitch, roll [rad]."""
        x = self.native_state
        if self.method == "dcm":
            e = cv.euler_from_dcm(x.reshape(x.shape[:-1] + (3, 3)))
        elif self.method == "quaternion":
            e = cv.euler_from_quat(self._quat_all)
        else:
            e = x.copy()
            rev = self.euler_set == 1
            if rev.any():
                xr = x[rev]
                e[rev] = np.stack(reversed_to_ordinary(xr[:, 0], xr[:, 1], xr[:, 2]), axis=-1)
            e[..., 0] = (e[..., 0] + np.pi) % (2 * np.pi) - np.pi
            e[..., 2] = (e[..., 2] + np.pi) % (2 * np.pi) - np.pi
        return self._squeeze(e)


def _per_trajectory_params(rates: Any, options: dict, N: int) -> tuple[int, np.ndarray, Any]:
    """(profile id, par (N, 3), callable-or-None) with per-trajectory parameters."""
    par = np.zeros((N, 3))
    if isinstance(rates, RateProfile):
        par[:, : len(rates.params)] = rates.params
        return rates.kernel_id, par, None
    if isinstance(rates, str) and rates in PROFILE_IDS:
        if rates == "constant":
            v = options.pop("constant_rates_rad_s", None)
            if v is None:
                raise ShapeError("rates: profile 'constant' needs option constant_rates_rad_s=(p, q, r) or (N, 3)")
            rates = v
        else:
            for j, (key, default) in enumerate(PROFILE_DEFAULTS[rates]):
                a = as_float_array(options.pop(key, default), key)
                if a.ndim > 1 or (a.ndim == 1 and a.shape[0] not in (1, N)):
                    raise ShapeError(f"{key}: expected a scalar or shape ({N},), got {a.shape}")
                par[:, j] = a
            return PROFILE_IDS[rates], par, None
    if isinstance(rates, str):
        from .rates import resolve_rates

        resolve_rates(rates, {})  # raises UnknownNameError listing the valid names
    if callable(rates):
        return -1, par, rates
    v = as_float_array(rates, "rates")
    if v.shape == (3,):
        v = np.broadcast_to(v, (N, 3))
    if v.shape != (N, 3):
        raise ShapeError(f"rates: constant rates must have shape (3,) or ({N}, 3), got {v.shape}")
    par[:] = v
    return PROFILE_IDS["constant"], par, None


def _initial_states(method: str, q0: np.ndarray, o: Any) -> tuple[np.ndarray, np.ndarray]:
    N = q0.shape[0]
    mode = np.zeros(N, dtype=np.int64)
    if method == "quaternion":
        return q0.copy(), mode
    if method == "dcm":
        return cv.dcm_from_quat(q0).reshape(N, 9), mode
    e = cv.euler_from_quat(q0)
    if method == "euler321":
        bad = np.abs(e[:, 1]) > math.pi / 2 - o.singularity_margin_rad
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise SingularityError(f"q0[{i}]: pitch {math.degrees(e[i, 1]):.6g} deg is within "
                                   f"singularity_margin_rad of ±90° (euler321 is singular there)")
        return np.ascontiguousarray(e), mode
    rev = np.abs(e[:, 1]) > o.switch_to_reversed_rad
    x = e.copy()
    if rev.any():
        x[rev] = np.stack(ordinary_to_reversed(e[rev, 0], e[rev, 1], e[rev, 2]), axis=-1)
        mode[rev] = 1
    return np.ascontiguousarray(x), mode


def propagate_batch(
    rates: Any,
    duration: float,
    step: float,
    q0: Any,
    method: str = "quaternion",
    integrator: str = "rk4",
    keep: "str | int" = "final",
    *,
    max_steps: int | None = None,
    **options: Any,
) -> BatchResult:
    """Propagate N attitudes in parallel with the compiled fixed-step kernels.

    Parameters
    ----------
    rates : str, RateProfile, array_like (3,) or (N, 3), or callable
        As for :func:`~.propagate.propagate`.  Named profiles take per-trajectory parameter
        arrays of shape (N,) (``amplitude_rad_s``, ``omega_rad_s``, ``pitch_rate_rad_s`` for
        shin2006; ``cone_rate_rad_s``, ``spin_rate_rad_s`` for coning); constant rates may
        be (N, 3).  A callable gives the same rates to every trajectory (sampled once).
    duration, step : float
        As for ``propagate`` (duration an integer multiple of step).
    q0 : array_like (N, 4)
        Initial unit quaternions (reference→body, scalar first).
    method, integrator : str
        As for ``propagate``.
    keep : "final", "all" or int k
        Store only the final state (``.quat`` (N, 4)), every state (N, steps+1, 4) or every
        k-th state (N, steps//k + 1, 4), the initial state always included.
    max_steps : int, optional
        Largest step count per trajectory (default 10^7, or ``ALLATTITUDE_MAX_STEPS``); runs
        of more steps, or whose kept samples would need more than 4 GB
        (``ALLATTITUDE_MAX_OUTPUT_BYTES``), raise :class:`~allattitude.errors.WorkLimitError`
        before they start.
    **options
        As for ``propagate``.

    Returns
    -------
    BatchResult
    """
    check_names(method, integrator)
    T, h, n = step_count(duration, step, "propagate_batch", max_steps)
    q = as_float_array(q0, "q0", trailing=(4,))
    if q.ndim != 2:
        raise ShapeError(f"q0: expected shape (N, 4), got {q.shape}")
    N = q.shape[0]
    if N < 1:
        raise ShapeError("q0: need at least one trajectory")
    nrm = np.sqrt(np.sum(q * q, axis=1))
    bad = np.abs(nrm - 1.0) > 1e-6
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise NotUnitQuaternionError(f"q0[{i}]: |q| = {nrm[i]!r}, expected unit quaternions (tolerance 1e-6)")
    q = np.ascontiguousarray(q / nrm[:, None])
    if isinstance(keep, str):
        if keep == "final":
            stride, final_only = n, True
        elif keep == "all":
            stride, final_only = 1, False
        else:
            raise ConfigError(f"keep: expected 'final', 'all' or a positive int, got {keep!r}")
    elif isinstance(keep, (int, np.integer)) and not isinstance(keep, bool) and 1 <= int(keep) <= n:
        stride, final_only = int(keep), False
    else:
        raise ConfigError(f"keep: expected 'final', 'all' or an int in 1..{n}, got {keep!r}")
    rows = n // stride + 1
    per = sample_bytes(method, integrator, None) - 8.0  # state + set flag per kept sample (t is shared)
    check_work("propagate_batch", n, N * rows * per + (n + 1) * (4 * 3 * 8 if callable(rates) else 0),
               max_steps=max_steps, count=("duration / step (per trajectory)", T, h))
    options = dict(options)
    prof, par, func = _per_trajectory_params(rates, options, N)
    o = parse_options(method, integrator, options, h, rates)
    t0 = o.t0_s
    status = np.zeros((N, 5), dtype=np.int64)  # status, steps done, switches, dcm a13 (first, count)
    if integrator in LIE_SCHEMES:
        sch = LIE_SCHEMES[integrator]
        c = np.array(sch.c)
        rp = func if func is not None else constant(0.0, 0.0, 0.0)
        p_id, _, tab, cols = rate_inputs(rp, [c], n, h, t0)
        if func is None:
            p_id, tab = prof, np.zeros((1, 1, 3))
        srow, scol = node_lookup(c, cols)
        out = np.full((N, rows, 4), np.nan)
        from ._lie_kernels import make_lie_kernels

        _, batch = make_lie_kernels(sch.kernel_id)
        batch(q, n, h, t0, stride, c, srow, scol, p_id, par, tab, out, status)
        mode_out = np.zeros((N, rows), dtype=np.int8)
    else:
        A, b, c, beta = scheme_arrays(integrator, o.startup)
        rp = func if func is not None else constant(0.0, 0.0, 0.0)
        p_id, _, tab, cols = rate_inputs(rp, [c], n, h, t0)
        if func is None:
            p_id, tab = prof, np.zeros((1, 1, 3))
        srow, scol = node_lookup(c, cols)
        x0, mode0 = _initial_states(method, q, o)
        nst = STATE_SIZES[method]
        out = np.full((N, rows, nst), np.nan)
        mode_out = np.zeros((N, rows), dtype=np.int8)
        iopt = np.zeros(2, dtype=np.int64)
        if method == "quaternion":
            iopt[0] = RENORMALIZE[o.renormalize]
        elif method == "dcm":
            iopt[0] = ORTHOGONALIZE[o.orthogonalize]
        fopt = np.array([o.singularity_margin_rad, o.switch_to_reversed_rad, math.sin(o.switch_to_ordinary_rad)])
        from ._kernels import make_additive_kernels

        _, batch = make_additive_kernels(METHOD_IDS[method], A, b, c, beta)
        batch(x0, mode0, n, h, t0, stride, p_id, par, tab,
              o.k if method == "quaternion" else 0.0, iopt, fopt, out, mode_out, status)
    t_all = t0 + h * stride * np.arange(rows)
    done = status[:, 1]
    valid = (np.arange(rows)[None, :] * stride) <= done[:, None]
    failures: dict[int, list[FailureEvent]] = {}
    for j in np.flatnonzero(status[:, 0] != 0):
        tf = float(t0 + h * (done[j] if status[j, 0] == 1 else done[j] + 1))
        reason = ("euler321 singularity: |pitch| > 90 deg - singularity_margin_rad; run stopped"
                  if status[j, 0] == 1 else "state became non-finite; run stopped")
        failures[int(j)] = [FailureEvent(tf, reason)]
        # samples after the stop were never written (NaN); the stopping state itself is kept
        # only if it falls on a kept row
    if method == "dcm":
        # checked by the kernel after every step, not only at the kept samples (keep="final"
        # would otherwise hide the study's mid-run failure)
        for j in np.flatnonzero(status[:, 3] > 0):
            k1, cnt = int(status[j, 3]), int(status[j, 4])
            failures.setdefault(int(j), []).append(FailureEvent(
                float(t0 + h * k1), f"dcm: |a13| > 1, pitch = asin(-a13) undefined, first at t = {t0 + h * k1:.6g} s "
                f"({cnt} steps in all; pitch clipped to ±90° at kept samples where it holds)"))
            failures[int(j)].sort(key=lambda ev: ev.time_s)
        # a matrix far from orthogonal no longer represents an attitude (same rule as the single
        # run, checked at the kept samples: such a collapse does not recover)
        with np.errstate(over="ignore", invalid="ignore"):
            r1 = np.sum(out[:, :, :3] ** 2, axis=-1)
            degenerate = (np.abs(r1 - 1.0) > 0.1) & valid
        for j in np.flatnonzero(degenerate.any(axis=1)):
            k = int(np.flatnonzero(degenerate[j])[0])
            failures.setdefault(int(j), []).append(FailureEvent(
                float(t_all[k]), f"dcm: matrix degenerate (|row 1|^2 = {r1[j, k]:.6g}, expected 1) at the kept sample "
                f"t = {t_all[k]:.6g} s; the attitude derived from it is meaningless"))
            failures[int(j)].sort(key=lambda ev: ev.time_s)
    if final_only:
        t_keep = t_all[[0, -1]] if rows > 1 else t_all
    else:
        t_keep = t_all
    return BatchResult(
        t=t_keep, native_state=out, euler_set=mode_out, valid=valid, method=method, integrator=integrator,
        step_s=h, options=o.used(), final_only=final_only, failures=failures, n_switches=status[:, 2].copy(),
    )
