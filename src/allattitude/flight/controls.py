"""Control time histories from nodal points (the thesis's parameterization, section V).

A :class:`ControlSchedule` holds nodal values at times ``t_s`` of

* the lift coefficient CL,
* the power setting (throttle, 0..1; thrust = throttle x maximum thrust),
* the bank angle mu (rad) for mu-controlled formulations, and/or
* the wind-axis roll rate p_w (rad/s) for the quaternion formulation,

and interpolates them:

* ``interpolation="linear"``: piecewise linear between nodes (``numpy.interp``);
* ``interpolation="cubic"``: :class:`scipy.interpolate.CubicSpline` with the *not-a-knot*
  end condition (2 nodes give the straight line, 3 nodes the parabola through them).  It
  can overshoot between nodes; the throttle is therefore clipped to [0, 1] after
  interpolation (documented, the only clipping done).

Outside ``[t_s[0], t_s[-1]]`` every history holds its end value (no extrapolation), and the
derivatives returned by :meth:`ControlSchedule.rate` are zero there.  A single node gives
constant controls.

The conversions between a mu history and the equivalent p_w history along a trajectory live
in :mod:`allattitude.flight.simulate` (they need the trajectory).
"""

from __future__ import annotations

import bisect
from typing import Any

import numpy as np

from .._validate import as_float_array
from ..errors import InputError, ShapeError, UnknownNameError

__all__ = ["ControlSchedule", "INTERPOLATIONS"]

INTERPOLATIONS = ("linear", "cubic")
_NAMES = ("lift_coefficient", "throttle", "bank_rad", "roll_rate_rps")


class _History:
    """One interpolated nodal history with end hold."""

    def __init__(self, t: np.ndarray, y: np.ndarray, kind: str) -> None:
        self.t = t
        self.y = y
        self.kind = kind
        self._spline = None
        self._dspline = None
        self._t_list = [float(v) for v in t]
        self._y_list = [float(v) for v in y]
        self._slopes_list = ([float(v) for v in np.diff(y) / np.diff(t)] if len(t) > 1 else [])
        if kind == "cubic" and len(t) >= 2:
            from scipy.interpolate import CubicSpline

            self._spline = CubicSpline(t, y, bc_type="not-a-knot", extrapolate=False)
            self._dspline = self._spline.derivative()

    def _scalar_linear(self, x: float) -> float:
        # np.interp's formula on one float, without the array round trip (the simulation hot path)
        t = self._t_list
        if x <= t[0]:
            return self._y_list[0]
        j = bisect.bisect_right(t, x) - 1
        if j >= len(t) - 1:
            return self._y_list[-1]
        return self._slopes_list[j] * (x - t[j]) + self._y_list[j]

    def value(self, tq: Any) -> Any:
        if self._spline is None and type(tq) is float and len(self.t) > 1:
            return self._scalar_linear(tq)
        if len(self.t) == 1:
            return np.full(np.shape(tq), self.y[0]) if np.ndim(tq) else float(self.y[0])
        tc = np.clip(tq, self.t[0], self.t[-1])
        if self._spline is None:
            out = np.interp(tc, self.t, self.y)
        else:
            out = self._spline(tc)
        return float(out) if np.ndim(tq) == 0 else np.asarray(out, dtype=float)

    def rate(self, tq: Any) -> Any:
        if self._dspline is None and type(tq) is float and len(self.t) > 1:
            t = self._t_list
            if not t[0] <= tq <= t[-1]:
                return 0.0
            j = min(bisect.bisect_right(t, tq) - 1, len(t) - 2)
            return self._slopes_list[j]
        if len(self.t) == 1:
            return np.zeros(np.shape(tq)) if np.ndim(tq) else 0.0
        tq_arr = np.asarray(tq, dtype=float)
        inside = (tq_arr >= self.t[0]) & (tq_arr <= self.t[-1])
        tc = np.clip(tq_arr, self.t[0], self.t[-1])
        if self._dspline is None:
            slopes = np.diff(self.y) / np.diff(self.t)
            # Right-continuous piecewise-constant slope; the last node uses the last segment.
            idx = np.clip(np.searchsorted(self.t, tc, side="right") - 1, 0, len(slopes) - 1)
            out = slopes[idx]
        else:
            out = self._dspline(tc)
        out = np.where(inside, out, 0.0)
        return float(out) if np.ndim(tq) == 0 else np.asarray(out, dtype=float)


class ControlSchedule:
    """Nodal-point control histories with linear or cubic interpolation and end hold.

    Parameters
    ----------
    t_s : array_like, shape (n,)
        Strictly increasing node times (s), n >= 1.
    lift_coefficient : array_like, shape (n,)
        CL at the nodes.
    throttle : array_like, shape (n,)
        Power setting at the nodes, each in [0, 1].
    bank_rad : array_like, shape (n,), optional
        Bank angle mu at the nodes (rad) -- for mu-controlled formulations.
    roll_rate_rps : array_like, shape (n,), optional
        Wind-axis roll rate p_w at the nodes (rad/s) -- for the quaternion formulation.
    interpolation : {"linear", "cubic"}
        See the module docstring.

    Attributes
    ----------
    t_s : ndarray, shape (n,)
    nodes : dict of str -> ndarray
        The nodal values given (keys among lift_coefficient, throttle, bank_rad, roll_rate_rps).
    interpolation : str
    has_bank, has_roll_rate : bool
    t_start_s, t_end_s : float

    Raises
    ------
    ShapeError
        Arrays not 1-D or of different lengths.
    NonFiniteError
        NaN/inf in any array.
    InputError
        Non-increasing ``t_s``, throttle outside [0, 1].
    UnknownNameError
        Unknown ``interpolation``.
    """

    def __init__(self, t_s: Any, lift_coefficient: Any, throttle: Any, bank_rad: Any = None,
                 roll_rate_rps: Any = None, interpolation: str = "linear") -> None:
        if interpolation not in INTERPOLATIONS:
            raise UnknownNameError(
                f"interpolation: unknown interpolation {interpolation!r}; valid: {', '.join(INTERPOLATIONS)}")
        t = as_float_array(t_s, "t_s")
        if t.ndim != 1 or t.size < 1:
            raise ShapeError(f"t_s: expected a 1-D array with at least one node, got shape {t.shape}")
        if t.size > 1 and not np.all(np.diff(t) > 0.0):
            i = int(np.argmax(~(np.diff(t) > 0.0)))
            raise InputError(f"t_s: node times must be strictly increasing (t_s[{i}]={t[i]}, t_s[{i + 1}]={t[i + 1]})")
        self.t_s = t
        self.interpolation = interpolation
        self.nodes: dict[str, np.ndarray] = {}
        given = {"lift_coefficient": lift_coefficient, "throttle": throttle, "bank_rad": bank_rad,
                 "roll_rate_rps": roll_rate_rps}
        for name, values in given.items():
            if values is None:
                continue
            arr = as_float_array(values, name)
            if arr.shape != t.shape:
                raise ShapeError(f"{name}: expected {t.size} nodal values (one per t_s), got shape {arr.shape}")
            self.nodes[name] = arr
        thr = self.nodes["throttle"]
        if np.any((thr < 0.0) | (thr > 1.0)):
            i = int(np.argmax((thr < 0.0) | (thr > 1.0)))
            raise InputError(f"throttle: nodal values must be in [0, 1], got throttle[{i}]={thr[i]}")
        self._hist = {name: _History(t, arr, interpolation) for name, arr in self.nodes.items()}

    @classmethod
    def from_degrees(cls, t_s: Any, lift_coefficient: Any, throttle: Any, bank_deg: Any = None,
                     roll_rate_dps: Any = None, interpolation: str = "linear") -> "ControlSchedule":
        """Same as the constructor with bank in degrees and roll rate in deg/s (user-boundary units)."""
        bank = None if bank_deg is None else np.radians(as_float_array(bank_deg, "bank_deg"))
        rate = None if roll_rate_dps is None else np.radians(as_float_array(roll_rate_dps, "roll_rate_dps"))
        return cls(t_s, lift_coefficient, throttle, bank_rad=bank, roll_rate_rps=rate, interpolation=interpolation)

    # -- properties ------------------------------------------------------------------------
    @property
    def has_bank(self) -> bool:
        return "bank_rad" in self.nodes

    @property
    def has_roll_rate(self) -> bool:
        return "roll_rate_rps" in self.nodes

    @property
    def t_start_s(self) -> float:
        return float(self.t_s[0])

    @property
    def t_end_s(self) -> float:
        return float(self.t_s[-1])

    # -- evaluation ------------------------------------------------------------------------
    def _get(self, name: str) -> _History:
        try:
            return self._hist[name]
        except KeyError:
            raise InputError(f"{name}: this control schedule has no {name} history") from None

    def lift_coefficient(self, t: Any) -> Any:
        """CL at time(s) ``t`` (s); float for float ``t``, array of the same shape otherwise."""
        return self._get("lift_coefficient").value(t)

    def throttle(self, t: Any) -> Any:
        """Throttle at time(s) ``t``, clipped to [0, 1] (matters only for cubic overshoot)."""
        v = self._get("throttle").value(t)
        return float(min(max(v, 0.0), 1.0)) if np.ndim(v) == 0 else np.clip(v, 0.0, 1.0)

    def bank_rad(self, t: Any) -> Any:
        """Bank angle mu (rad) at time(s) ``t``; InputError if the schedule has no bank history."""
        return self._get("bank_rad").value(t)

    def roll_rate_rps(self, t: Any) -> Any:
        """Wind-axis roll rate p_w (rad/s) at ``t``; InputError if there is no roll-rate history."""
        return self._get("roll_rate_rps").value(t)

    def rate(self, name: str, t: Any) -> Any:
        """Time derivative of history ``name`` at ``t`` (1/s; 0 outside the node range).

        For linear interpolation the derivative is the right-continuous segment slope (at
        the last node, the last segment's slope).  E.g. ``rate("bank_rad", t)`` is dmu/dt.
        Throttle clipping is not reflected here.
        """
        if name not in _NAMES:
            raise UnknownNameError(f"name: unknown control {name!r}; valid: {', '.join(_NAMES)}")
        return self._get(name).rate(t)

    def table(self, name: str) -> Any:
        """History ``name`` as a piecewise-cubic table over time (the flight model's one representation).

        Linear histories give linear pieces (the same arithmetic as :func:`numpy.interp`),
        cubic ones the spline's own coefficients, a single node a constant; the table holds
        its end values outside the node range, like the schedule.  The throttle clipping to
        [0, 1] is not part of the table (compiled code applies it as :meth:`throttle` does).
        """
        from .model import tables as _tables

        hist = self._get(name)
        if hist.t.size == 1:
            return _tables.constant(float(hist.y[0]))
        if hist._spline is None:
            return _tables.linear(hist.t, hist.y, name)
        c = np.asarray(hist._spline.c, dtype=float)  # (4, n-1), highest power first
        return _tables.Table1D(np.asarray(hist.t, dtype=float), np.ascontiguousarray(c[::-1].T))

    def __call__(self, t: float) -> dict[str, float]:
        """All available controls at scalar time ``t`` as a dict."""
        return {name: (self.throttle(t) if name == "throttle" else self._hist[name].value(t)) for name in self.nodes}

    def __repr__(self) -> str:
        return (f"ControlSchedule(n_nodes={self.t_s.size}, t=[{self.t_start_s:g}, {self.t_end_s:g}] s, "
                f"controls={list(self.nodes)}, interpolation={self.interpolation!r})")
