"""Body-rate inputs (P, Q, R) [rad/s] for the attitude propagators.

Accepted forms of the ``rates`` argument:

* ``"shin2006"`` — the 2006 study's eq. (9): P = A sin(Ω t), Q = Q0, R = −P with
  A = π/4 rad/s, Ω = π rad/s, Q0 = π rad/s (options ``amplitude_rad_s``, ``omega_rad_s``,
  ``pitch_rate_rad_s``);
* ``"coning"`` — P = a cos(ν t), Q = −a sin(ν t), R = ν (options ``cone_rate_rad_s`` a,
  default 1, ``spin_rate_rad_s`` ν, default 2): the torque-free axisymmetric body seen in
  body axes; closed form q(t) = q0 ⊗ Exp((a, 0, 0) t) ⊗ Exp((0, 0, ν) t) (derivation:
  differentiate, q' = ½ q ⊗ (Exp(−νt ẑ)·(a,0,0)·Exp(νt ẑ) + ν ẑ) = ½ q ⊗ ω(t));
* ``"constant"`` with option ``constant_rates_rad_s=(p, q, r)``, or directly a
  sequence/array of three numbers — constant rates; closed form q0 ⊗ Exp(ω t);
* a :class:`RateProfile` (from :func:`shin2006`, :func:`coning`, :func:`constant`);
* a numba-compiled callable ``rates(t) -> (p, q, r)`` — evaluated by compiled code
  (a compiled loop, :func:`_numba_sampler`) at every node the integrator needs,
  then read by the kernel from a table.  (A kernel taking the callable as an argument
  would be specialised per callable and numba cannot reuse such a specialisation from the
  on-disk cache in a new process — measured: cache misses on every run; the table keeps
  the kernels cached, costs 8·3·(distinct nodes) bytes per step and reads at full speed.);
* any Python callable ``rates(t) -> (p, q, r)`` — the documented slower path: it is called
  once per distinct node time (t_n + c h for the integrator's nodes c), results checked
  for shape (3,) and finiteness (the error names the time), then fed to the kernel as a
  table.  Rates depend on time only, so pre-sampling is exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..errors import NonFiniteError, ShapeError, UnknownNameError
from .._validate import as_float_array

__all__ = [
    "RateProfile",
    "PROFILES",
    "PROFILE_IDS",
    "PROFILE_DEFAULTS",
    "shin2006",
    "coning",
    "constant",
    "resolve_rates",
    "sample_callable",
]

#: kernel ids of the named profiles (the table path has id 3)
PROFILE_IDS = {"constant": 0, "shin2006": 1, "coning": 2}
TABLE_ID = 3

#: parameters of each named profile and their defaults, in the kernel's order
PROFILE_DEFAULTS = {
    "shin2006": (("amplitude_rad_s", np.pi / 4), ("omega_rad_s", np.pi), ("pitch_rate_rad_s", np.pi)),
    "coning": (("cone_rate_rad_s", 1.0), ("spin_rate_rad_s", 2.0)),
    "constant": (("constant_rates_rad_s", None),),
}
PROFILES = tuple(PROFILE_IDS)
_DEFAULTS = PROFILE_DEFAULTS  # its name before issue 18, for old imports


@dataclass(frozen=True)
class RateProfile:
    """A named body-rate profile with its parameters.

    Attributes
    ----------
    name : str
        ``"shin2006"``, ``"coning"`` or ``"constant"``.
    params : tuple of float
        shin2006: (A, Ω, Q0); coning: (a, ν); constant: (p, q, r) — all rad/s.
    """

    name: str
    params: tuple[float, ...]

    @property
    def kernel_id(self) -> int:
        return PROFILE_IDS[self.name]

    def __call__(self, t: Any) -> np.ndarray:
        """Rates [rad/s] at times ``t`` [s]: shape ``np.shape(t) + (3,)``."""
        t = np.asarray(t, dtype=np.float64)
        P = self.params
        if self.name == "shin2006":
            p = P[0] * np.sin(P[1] * t)
            return np.stack([p, np.full_like(t, P[2]), -p], axis=-1)
        if self.name == "coning":
            return np.stack([P[0] * np.cos(P[1] * t), -P[0] * np.sin(P[1] * t), np.full_like(t, P[1])], axis=-1)
        return np.broadcast_to(np.array(P, dtype=np.float64), t.shape + (3,)).copy()

    def closed_form(self, t: Any, q0: Any = (1.0, 0.0, 0.0, 0.0)) -> np.ndarray:
        """Exact attitude quaternions (..., 4) at times ``t`` from ``q0`` (constant, coning).

        Raises
        ------
        UnknownNameError
            For ``shin2006``, which has no closed form (use :mod:`.reference`).
        """
        from ._convert import _qmul

        t = np.asarray(t, dtype=np.float64)
        q0 = np.asarray(q0, dtype=np.float64)

        def expq(vec: np.ndarray) -> np.ndarray:
            ang = np.linalg.norm(vec, axis=-1)
            safe = np.where(ang > 0, ang, 1.0)
            out = np.empty(vec.shape[:-1] + (4,))
            out[..., 0] = np.cos(0.5 * ang)
            out[..., 1:] = (np.sin(0.5 * ang) / safe)[..., None] * vec
            return out

        if self.name == "constant":
            return _qmul(np.broadcast_to(q0, t.shape + (4,)), expq(t[..., None] * np.array(self.params)))
        if self.name == "coning":
            a, nu = self.params
            e1 = expq(t[..., None] * np.array([a, 0.0, 0.0]))
            e2 = expq(t[..., None] * np.array([0.0, 0.0, nu]))
            return _qmul(_qmul(np.broadcast_to(q0, t.shape + (4,)), e1), e2)
        raise UnknownNameError(f"rates: profile {self.name!r} has no closed form; valid: coning, constant")


def shin2006(amplitude_rad_s: float = np.pi / 4, omega_rad_s: float = np.pi, pitch_rate_rad_s: float = np.pi) -> RateProfile:
    """The 2006 study's profile, eq. (9): P = A sin(Ω t), Q = Q0, R = −P."""
    return RateProfile("shin2006", (float(amplitude_rad_s), float(omega_rad_s), float(pitch_rate_rad_s)))


def coning(cone_rate_rad_s: float = 1.0, spin_rate_rad_s: float = 2.0) -> RateProfile:
    """Coning / torque-free axisymmetric motion: P = a cos νt, Q = −a sin νt, R = ν."""
    return RateProfile("coning", (float(cone_rate_rad_s), float(spin_rate_rad_s)))


def constant(p: float, q: float, r: float) -> RateProfile:
    """Constant body rates (p, q, r) [rad/s]."""
    return RateProfile("constant", (float(p), float(q), float(r)))


def _is_numba_dispatcher(obj: Any) -> bool:
    try:
        from numba.core.dispatcher import Dispatcher
    except ImportError:  # pragma: no cover
        return False
    return isinstance(obj, Dispatcher)


def resolve_rates(rates: Any, options: dict) -> "RateProfile | Callable":
    """Turn the user's ``rates`` argument into a :class:`RateProfile` or a callable.

    Profile parameters are taken (and removed) from ``options``.
    """
    if isinstance(rates, RateProfile):
        return rates
    if isinstance(rates, str):
        if rates not in PROFILE_IDS:
            raise UnknownNameError(
                f"rates: unknown profile {rates!r}; valid: {', '.join(sorted(PROFILE_IDS))}, "
                "a sequence (p, q, r) or a callable rates(t) -> (p, q, r)"
            )
        vals = []
        for key, default in PROFILE_DEFAULTS[rates]:
            v = options.pop(key, default)
            if v is None:
                raise ShapeError("rates: profile 'constant' needs option constant_rates_rad_s=(p, q, r)")
            vals.append(v)
        if rates == "constant":
            v = as_float_array(vals[0], "constant_rates_rad_s")
            if v.shape != (3,):
                raise ShapeError(f"constant_rates_rad_s: expected shape (3,), got {v.shape}")
            return constant(*v)
        out = []
        for v, (key, _) in zip(vals, PROFILE_DEFAULTS[rates]):
            if type(v) is float and math.isfinite(v):  # fast path for the defaults
                out.append(v)
                continue
            a = as_float_array(v, key)
            if a.ndim != 0:
                raise ShapeError(f"{key}: expected a scalar for a single trajectory, got shape {a.shape}")
            out.append(float(a))
        return RateProfile(rates, tuple(out))
    if callable(rates):
        return rates
    v = as_float_array(rates, "rates")
    if v.shape != (3,):
        raise ShapeError(f"rates: constant rates must have shape (3,), got {v.shape}")
    return constant(*v)


_SAMPLER: list = []


def _numba_sampler() -> Callable:
    """The compiled loop ``sample(func, times, out)``: out[i] = func(times[i]) for a numba-compiled
    rates callable (compiled on first use, not cached on disk: it is specialised per function)."""
    if not _SAMPLER:
        from numba import njit

        @njit
        def sample_numba(func, times, out):
            for i in range(times.shape[0]):
                v = func(times[i])
                out[i, 0] = v[0]
                out[i, 1] = v[1]
                out[i, 2] = v[2]

        _SAMPLER.append(sample_numba)
    return _SAMPLER[0]


def sample_callable(func: Callable, times: np.ndarray) -> np.ndarray:
    """Evaluate ``func(t) -> (p, q, r)`` at every time of ``times`` (M,) → (M, 3).

    numba-compiled callables are sampled by a compiled loop; Python callables one call at a
    time.  Raises :class:`ShapeError` / :class:`NonFiniteError` naming the first bad time.
    """
    times = np.ascontiguousarray(times, dtype=np.float64)
    if _is_numba_dispatcher(func):
        out = np.empty((times.size, 3))
        try:
            _numba_sampler()(func, times, out)
        except Exception as exc:  # typing errors, wrong return shapes
            raise ShapeError(f"rates: numba callable could not be sampled as rates(t) -> (p, q, r): {exc}") from None
    else:
        vals = []
        for t in times.tolist():
            v = func(t)
            try:
                a = np.asarray(v, dtype=np.float64)
            except (TypeError, ValueError):
                raise ShapeError(f"rates({t!r}): returned {v!r}, expected 3 numbers (p, q, r)") from None
            if a.shape != (3,):
                raise ShapeError(f"rates({t!r}): returned shape {a.shape}, expected (3,)")
            vals.append(a)
        out = np.array(vals).reshape(times.size, 3)
    bad = ~np.isfinite(out)
    if bad.any():
        i = int(np.argwhere(bad.any(axis=1))[0, 0])
        raise NonFiniteError(f"rates({float(times[i])!r}): returned non-finite value {tuple(out[i].tolist())}")
    return out
