"""Public single-trajectory attitude propagation: :func:`propagate` and :class:`Trajectory`.

Step and duration
-----------------
The number of steps is N = round(duration / step).  If |N·step − duration| exceeds
1e-9·duration the call is refused with :class:`StepSizeError` (no silently shortened last
step, so every sample lies on the uniform grid t_n = t0 + n·step).

Outputs
-------
``.t`` (N+1,), ``.quat`` (N+1, 4) unit quaternions of the attitude each method computed
(quaternion method: q/|q|; dcm: the closest rotation to C; Euler sets: converted exactly),
``.euler`` (N+1, 3) yaw, pitch, roll [rad] (dcm: θ = asin(−a13) of the integrated matrix,
with |a13| > 1 recorded in ``.failures``), ``.position`` (N+1, 3) [m] in the reference
frame from ṗ = C(q)ᵀ v_body, ``.failures`` (list of :class:`FailureEvent`), ``.native_state``
(the integrated state), ``.norm_error`` (quaternion: |q| − 1), ``.orthogonality_error``
(dcm: max|CᵀC − I|).  Everything derived is computed on first access (not in the loop).
If a run stops early (euler321 singularity, non-finite state) the arrays end at the last
good sample and ``.failures`` says why.

Cost
----
A call whose arguments are plain values (named profile or RateProfile, floats, ints, strings,
bools, short tuples) keeps the checked outcome of its arguments — options, kernel, kernel inputs —
and a later call with the same arguments (same types and values) reuses it: ~2.6 us of fixed cost a
call instead of ~15 us (issue 13 item 10).  q0 is checked on every call; calls that warned, took
callable rates or are large enough for the work limits' environment variables to matter are never
memoised, so they check (and warn) every time.  ``benchmarks/attitude_kernel.py`` measures it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from typing import Any

import numpy as np

from .._validate import _ALWAYS_BYTES, _ALWAYS_STEPS, as_float_array, check_work, choose, finite_float, positive_float
from ..errors import (ConfigError, NotUnitQuaternionError, SingularityError, StepSizeError, UnknownNameError,
                      UnsupportedCombinationError)
from ..integrate.lie import LIE_SCHEMES
from ..integrate.tableaus import ADAMS_BASHFORTH, ADDITIVE_INTEGRATORS, STARTUP_RULES, TABLEAUS
from .. import rotation as rot  # the shared rotation library at the boundary (Euler sets → quaternion)
from . import _convert as cv
from .dcm import A13_FAILURE, ORTHOGONALIZE, orthogonality_error
from .dual_euler import DEFAULT_SWITCH_RAD, ordinary_to_reversed, reversed_to_ordinary
from .euler321 import DEFAULT_MARGIN_RAD
from .quaternion import RENORMALIZE, check_constraint_gain
from .rates import _DEFAULTS, TABLE_ID, RateProfile, resolve_rates, sample_callable

__all__ = [
    "propagate",
    "Trajectory",
    "FailureEvent",
    "METHODS",
    "INTEGRATORS",
    "GEOMETRIC_INTEGRATORS",
    "available_pairs",
    "UnsupportedCombinationError",
]

METHODS: tuple[str, ...] = ("quaternion", "dcm", "dual_euler", "euler321")
GEOMETRIC_INTEGRATORS: tuple[str, ...] = tuple(LIE_SCHEMES)
INTEGRATORS: tuple[str, ...] = ADDITIVE_INTEGRATORS + GEOMETRIC_INTEGRATORS
_MID = {"quaternion": 0, "dcm": 1, "dual_euler": 2, "euler321": 3}
_NSTATE = {"quaternion": 4, "dcm": 9, "dual_euler": 3, "euler321": 3}

_COMMON_OPTS = {"startup", "velocity_body_mps", "position0_m", "t0_s"}
_METHOD_OPTS = {
    "quaternion": {"k", "renormalize", "check_kh"},
    "dcm": {"orthogonalize"},
    "dual_euler": {"switch_to_reversed_rad", "switch_to_ordinary_rad"},
    "euler321": {"singularity_margin_rad"},
}
#: Parameters of each named rate profile.
_PROFILE_PARAMS = {name: tuple(k for k, _ in keys) for name, keys in _DEFAULTS.items()}
_RATE_OPTS = {"amplitude_rad_s", "omega_rad_s", "pitch_rate_rad_s", "cone_rate_rad_s", "spin_rate_rad_s",
              "constant_rates_rad_s"}


def available_pairs() -> list[tuple[str, str]]:
    """Every valid (method, integrator) pair, in a stable order."""
    pairs = [(m, i) for m in METHODS for i in ADDITIVE_INTEGRATORS]
    pairs += [("quaternion", g) for g in GEOMETRIC_INTEGRATORS]
    return pairs


@dataclass(frozen=True)
class FailureEvent:
    """A run-time failure: ``time_s`` [s] and a human-readable ``reason``."""

    time_s: float
    reason: str


# ----------------------------------------------------------------------------------------
# kernel inputs


@lru_cache(maxsize=None)
def _scheme_arrays(integrator: str, startup: str):
    """(A, b, c, beta) as writable float64 arrays for the kernel (one signature for all)."""
    if integrator in ADAMS_BASHFORTH:
        tab = TABLEAUS[startup]
        beta = np.array(ADAMS_BASHFORTH[integrator].beta)
    else:
        tab = TABLEAUS[integrator]
        beta = np.zeros(0)
    return np.array(tab.A), np.array(tab.b), np.array(tab.c), beta


@lru_cache(maxsize=None)
def _additive_single(mid: int, integrator: str, startup: str):
    """The single-trajectory kernel of (method id, scheme), memoised by name: the factory's
    own cache keys on the scheme arrays' bytes, ~1 us of every short call."""
    from . import _kernels as K

    A, b, c, beta = _scheme_arrays(integrator, startup)
    return K.make_additive_kernels(mid, A, b, c, beta)[0]


@lru_cache(maxsize=None)
def _scheme_nodes(integrator: str, startup: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(c, cols, srow, scol) of a scheme: its nodes and their rate-table lookup (cached)."""
    c = np.array(LIE_SCHEMES[integrator].c) if integrator in LIE_SCHEMES else _scheme_arrays(integrator, startup)[2]
    cols = _fractional_nodes([c])
    srow, scol = _node_lookup(c, cols)
    return c, cols, srow, scol


def _node_lookup(c: np.ndarray, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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


def _fractional_nodes(cs: list[np.ndarray]) -> np.ndarray:
    allc = np.concatenate([np.asarray(x, float) for x in cs] + [np.zeros(1)])
    frac = np.where(allc >= 1.0 - 1e-15, 0.0, allc)
    return np.unique(np.round(frac, 15))


_DUMMY_TAB = np.zeros((1, 1, 3))


def _rate_inputs(rates_obj: Any, node_sets: list[np.ndarray], n_steps: int, h: float, t0: float,
                 cols: np.ndarray | None = None):
    """(prof_id, par (3,), tab, cols) for the kernel."""
    if cols is None:
        cols = _fractional_nodes(node_sets)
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


# ----------------------------------------------------------------------------------------
# options


@dataclass
class _Opts:
    method: str
    integrator: str
    startup: str = "rk4"
    k: float = 10.0
    renormalize: str = "none"
    check_kh: bool = True
    orthogonalize: str = "cofactor"
    switch_to_reversed_rad: float = DEFAULT_SWITCH_RAD
    switch_to_ordinary_rad: float = DEFAULT_SWITCH_RAD
    singularity_margin_rad: float = DEFAULT_MARGIN_RAD
    velocity_body_mps: tuple = (100.0, 0.0, 0.0)
    position0_m: tuple = (0.0, 0.0, 0.0)
    t0_s: float = 0.0
    ignored: dict = field(default_factory=dict)
    warned: bool = False  # a check warned (ConstraintStabilityWarning): the call is not memoised

    def used(self) -> dict:
        d: dict[str, Any] = {}
        if self.integrator in ADAMS_BASHFORTH:
            d["startup"] = self.startup
        if self.method == "quaternion" and self.integrator not in LIE_SCHEMES:
            d.update(k=self.k, renormalize=self.renormalize)
        elif self.method == "dcm":
            d["orthogonalize"] = self.orthogonalize
        elif self.method == "dual_euler":
            d.update(switch_to_reversed_rad=self.switch_to_reversed_rad,
                     switch_to_ordinary_rad=self.switch_to_ordinary_rad)
        elif self.method == "euler321":
            d["singularity_margin_rad"] = self.singularity_margin_rad
        d["velocity_body_mps"] = tuple(float(v) for v in self.velocity_body_mps)
        if self.ignored:
            d["ignored"] = dict(self.ignored)  # given, but without effect (IgnoredOptionWarning said why)
        return d


def _ignored_options(method: str, integrator: str, options: dict) -> dict:
    """Options given that the chosen integrator does not use: warned about, and recorded in ``.options``."""
    why: dict[str, str] = {}
    if "startup" in options and integrator not in ADAMS_BASHFORTH:
        why["startup"] = f"{integrator!r} is not an Adams-Bashforth integrator: it needs no start-up rule"
    if method == "quaternion" and integrator in LIE_SCHEMES:
        for k in ("k", "renormalize", "check_kh"):
            if k in options:
                why[k] = (f"the geometric integrator {integrator!r} steps q <- q (x) Exp(sigma), which keeps |q| = 1 "
                          "without a constraint term or renormalization")
    if not why:
        return {}
    import warnings

    from ..errors import IgnoredOptionWarning

    for k, reason in why.items():
        warnings.warn(f"propagate: option {k}={options[k]!r} is ignored: {reason}", IgnoredOptionWarning,
                      stacklevel=4)
    return {k: options[k] for k in why}


def _vec3(v: Any, name: str) -> tuple:
    a = as_float_array(v, name)
    if a.shape != (3,):
        from ..errors import ShapeError

        raise ShapeError(f"{name}: expected shape (3,), got {a.shape}")
    return tuple(float(x) for x in a)


def _profile_of(rates: Any) -> str | None:
    """The named profile ``rates`` stands for (None for constant triples and callables)."""
    if isinstance(rates, RateProfile):
        return rates.name
    return rates if isinstance(rates, str) and rates in _PROFILE_PARAMS else None


def _refuse_unknown(method: str, integrator: str, options: dict, rates: Any) -> None:
    """UnknownNameError for options that are not ours; an option that belongs to another method or
    rate profile is said not to apply (it was listed as valid beside 'unknown option')."""
    allowed = _COMMON_OPTS | _METHOD_OPTS[method]
    extra = [k for k in options if k not in allowed]
    if not extra:
        return
    prof = _profile_of(rates)
    prof_opts = set(_PROFILE_PARAMS.get(prof, ()))
    what = f"the {prof!r} rate profile" if prof else (
        "a callable rates(t)" if callable(rates) else "constant rates (p, q, r)")
    valid = ", ".join(sorted(allowed | prof_opts))
    for k in sorted(extra):
        owners = [m for m, opts in _METHOD_OPTS.items() if k in opts]
        profiles = [n for n, keys in _PROFILE_PARAMS.items() if k in keys]
        if owners:
            raise UnknownNameError(f"propagate: option {k!r} does not apply to method {method!r} (it is an option of "
                                   f"method {', '.join(map(repr, owners))}); valid for {method!r}: {valid}")
        if profiles:
            raise UnknownNameError(f"propagate: option {k!r} does not apply to {what} (it is a parameter of the "
                                   f"{', '.join(map(repr, profiles))} profile); valid here: {valid}")
    raise UnknownNameError(f"propagate: unknown option(s) {', '.join(map(repr, sorted(extra)))} for method "
                           f"{method!r}; valid: {valid}")


def _parse_options(method: str, integrator: str, options: dict, step: float, rates: Any = None) -> _Opts:
    _refuse_unknown(method, integrator, options, rates)
    o = _Opts(method, integrator)
    for key, val in options.items():
        setattr(o, key, val)
    choose("startup", o.startup, STARTUP_RULES, "start-up rule")
    if method == "quaternion":
        choose("renormalize", o.renormalize, RENORMALIZE, "renormalization")
        if not (type(o.k) is float and math.isfinite(o.k)):  # the default needs no conversion
            o.k = finite_float(o.k, "k", ConfigError)
        if not isinstance(o.check_kh, (bool, np.bool_)):  # bool("no") would be True
            raise ConfigError(f"check_kh: expected True or False, got {o.check_kh!r}")
        if integrator not in LIE_SCHEMES:
            o.warned = check_constraint_gain(o.k, step, integrator, check=bool(o.check_kh))
        elif not (math.isfinite(o.k) and o.k >= 0.0):  # unused by q ⊗ Exp(σ), but still bad input
            raise ConfigError(f"k: constraint gain must be finite and >= 0, got {o.k!r}")
    elif method == "dcm":
        choose("orthogonalize", o.orthogonalize, ORTHOGONALIZE, "orthogonalization")
    elif method == "dual_euler":
        a = finite_float(o.switch_to_reversed_rad, "switch_to_reversed_rad", ConfigError)
        b = finite_float(o.switch_to_ordinary_rad, "switch_to_ordinary_rad", ConfigError)
        if not (0.0 < b <= a < math.pi / 2):
            raise ConfigError(
                f"switch_to_reversed_rad={a!r}, switch_to_ordinary_rad={b!r}: need "
                "0 < switch_to_ordinary_rad <= switch_to_reversed_rad < pi/2"
            )
        o.switch_to_reversed_rad, o.switch_to_ordinary_rad = a, b
    elif method == "euler321":
        mg = finite_float(o.singularity_margin_rad, "singularity_margin_rad", ConfigError)
        if not (0.0 < mg < math.pi / 2):
            raise ConfigError(f"singularity_margin_rad: need 0 < margin < pi/2, got {mg!r}")
        o.singularity_margin_rad = mg
    if "velocity_body_mps" in options:
        o.velocity_body_mps = _vec3(o.velocity_body_mps, "velocity_body_mps")
    if "position0_m" in options:
        o.position0_m = _vec3(o.position0_m, "position0_m")
    if "t0_s" in options:
        o.t0_s = finite_float(o.t0_s, "t0_s", ConfigError)
    o.ignored = _ignored_options(method, integrator, options)  # after the checks: bad values are errors first
    return o


def _check_names(method: str, integrator: str) -> None:
    choose("method", method, METHODS, "attitude method")
    if not isinstance(integrator, str) or integrator not in INTEGRATORS:
        raise UnknownNameError(
            f"integrator: unknown integrator {integrator!r}; valid: {', '.join(INTEGRATORS)} "
            f"(geometric, quaternion only: {', '.join(GEOMETRIC_INTEGRATORS)})"
        )
    if integrator in LIE_SCHEMES and method != "quaternion":
        raise UnsupportedCombinationError(
            f"integrator: {integrator!r} is a geometric (Lie-group) integrator for the quaternion method only; "
            f"valid for method {method!r}: {', '.join(ADDITIVE_INTEGRATORS)}"
        )


def _step_count(duration: Any, step: Any, what: str = "propagate", max_steps: Any = None,
                bytes_per_step: float = 0.0) -> tuple[float, float, int]:
    """(T, h, N) of a fixed-step run, refused before it starts when N exceeds the step limit or
    the output (``bytes_per_step`` per sample) the memory limit (:func:`~allattitude._validate.check_work`)."""
    T = positive_float(duration, "duration", StepSizeError)
    h = positive_float(step, "step", StepSizeError)
    if max_steps is not None:
        m = finite_float(max_steps, "max_steps", StepSizeError)
        if m < 1 or m != int(m):
            raise StepSizeError(f"max_steps: must be a positive integer, got {max_steps!r}")
        max_steps = int(m)
    ratio = T / h  # inf when it overflows: refused here, never int(inf)
    check_work(what, ratio, (ratio + 1.0) * bytes_per_step, max_steps=max_steps,
               count=("duration / step", T, h))
    n = int(round(ratio))
    if n < 1 or abs(n * h - T) > 1e-9 * T:
        raise StepSizeError(
            f"duration={T!r} s is not an integer multiple of step={h!r} s (T/h = {T / h:.12g}); "
            "the fixed-step driver does not shorten the last step — choose a step that divides the duration"
        )
    return T, h, n


def _sample_bytes(method: str, integrator: str, rates: Any) -> float:
    """Bytes of output per sample of one trajectory: state, time, set flag and (for callable rates)
    the rate table of up to 4 node columns."""
    nst = 4 if integrator in LIE_SCHEMES else _NSTATE[method]
    table = 4 * 3 * 8 if (callable(rates) and not isinstance(rates, RateProfile)) else 0
    return float(nst * 8 + 8 + 1 + table)


def _check_q0(q0: Any, name: str = "q0") -> np.ndarray:
    if q0 is None:
        return np.array([1.0, 0.0, 0.0, 0.0])
    q = as_float_array(q0, name, trailing=(4,))
    if q.shape != (4,):
        from ..errors import ShapeError

        raise ShapeError(f"{name}: expected shape (4,), got {q.shape}")
    nrm = float(np.sqrt(np.sum(q * q)))
    if abs(nrm - 1.0) > 1e-6:
        raise NotUnitQuaternionError(f"{name}: |q| = {nrm!r}, expected a unit quaternion (tolerance 1e-6)")
    return q / nrm  # same arithmetic as propagate_batch, so batch == single bit for bit


def _initial_state(method: str, q0: np.ndarray, o: _Opts) -> tuple[np.ndarray, int]:
    if method == "quaternion":
        return q0.copy(), 0
    if method == "dcm":
        return cv.dcm_from_quat(q0).reshape(9), 0
    yaw, pitch, roll = cv.euler_from_quat(q0)
    if method == "euler321":
        if abs(pitch) > math.pi / 2 - o.singularity_margin_rad:
            raise SingularityError(
                f"q0: pitch {math.degrees(pitch):.6g} deg is within singularity_margin_rad="
                f"{o.singularity_margin_rad:g} of ±90°, where the 3-2-1 equations are singular"
            )
        return np.array([yaw, pitch, roll]), 0
    if abs(pitch) > o.switch_to_reversed_rad:
        return np.array(ordinary_to_reversed(yaw, pitch, roll)), 1
    return np.array([yaw, pitch, roll]), 0


# ----------------------------------------------------------------------------------------
# trajectory


def _wrap(a: np.ndarray) -> np.ndarray:
    from ..rotation.angles import wrap_angle

    return np.asarray(wrap_angle(a))


@dataclass
class Trajectory:
    """Result of :func:`propagate` (derived arrays computed lazily on first access).

    Attributes
    ----------
    t : ndarray (N+1,)            sample times [s]
    native_state : ndarray (N+1, n)   integrated state (quaternion 4, dcm 9 row major,
                                  Euler sets 3 = (yaw, pitch, roll) or reversed (ψr, θr, φr))
    euler_set : ndarray (N+1,) int8   dual_euler: 0 ordinary / 1 reversed set per sample
    method, integrator : str
    step_s : float
    options : dict                the options that took effect
    failures : list of FailureEvent
    n_switches : int              dual_euler set switches
    """

    t: np.ndarray
    native_state: np.ndarray
    euler_set: np.ndarray
    method: str
    integrator: str
    step_s: float
    options: dict
    failures: list = field(default_factory=list)
    n_switches: int = 0
    _velocity_body_mps: tuple = (100.0, 0.0, 0.0)
    _position0_m: tuple = (0.0, 0.0, 0.0)

    @classmethod
    def _make(cls, t, native_state, euler_set, method, integrator, step_s, options, failures, n_switches,
              velocity_body_mps, position0_m) -> Trajectory:
        """What ``Trajectory(...)`` does, in a third of its time (the dataclass __init__ with 11 fields was
        ~1.6 us of every propagate call); tests/attitude check the two build the same object."""
        tr = cls.__new__(cls)
        tr.__dict__ = {"t": t, "native_state": native_state, "euler_set": euler_set, "method": method,
                       "integrator": integrator, "step_s": step_s, "options": options, "failures": failures,
                       "n_switches": n_switches, "_velocity_body_mps": velocity_body_mps,
                       "_position0_m": position0_m}
        if method == "dcm":
            tr.__post_init__()
        return tr

    def __post_init__(self) -> None:
        if self.method == "dcm":
            a13 = self.native_state[:, 2]
            bad = np.abs(a13) > A13_FAILURE
            if bad.any():
                # one event per contiguous run of samples with |a13| > 1
                idx = np.flatnonzero(bad)
                starts = idx[np.r_[True, np.diff(idx) > 1]]
                ends = idx[np.r_[np.diff(idx) > 1, True]]
                for s, e in zip(starts, ends):
                    worst = float(np.max(np.abs(a13[s : e + 1])))
                    self.failures.append(FailureEvent(
                        float(self.t[s]),
                        f"dcm: |a13| = {worst:.9g} > 1, pitch = asin(-a13) undefined for "
                        f"t = {self.t[s]:.6g} .. {self.t[e]:.6g} s ({e - s + 1} samples; pitch clipped to ±90°)",
                    ))
            # a matrix far from orthogonal (e.g. the literal cofactor reading collapsing C
            # towards 0) no longer represents an attitude: say so (cheap: first row only)
            with np.errstate(over="ignore", invalid="ignore"):
                r1 = np.sum(self.native_state[:, :3] ** 2, axis=1)
                degenerate = ~(np.abs(r1 - 1.0) <= 0.1)
            if degenerate.any():
                k = int(np.flatnonzero(degenerate)[0])
                self.failures.append(FailureEvent(
                    float(self.t[k]),
                    f"dcm: matrix degenerate (|row 1|^2 = {r1[k]:.6g}, expected 1) from t = {self.t[k]:.6g} s; "
                    "the attitude derived from it is meaningless"))
            self.failures.sort(key=lambda ev: ev.time_s)

    @cached_property
    def quat(self) -> np.ndarray:
        """(N+1, 4) unit quaternions (reference→body) of the computed attitude."""
        x = self.native_state
        if self.method == "quaternion":
            return x / np.linalg.norm(x, axis=1, keepdims=True)
        if self.method == "dcm":
            C = x.reshape(-1, 3, 3)
            with np.errstate(over="ignore", invalid="ignore"):
                return cv.quat_from_dcm(cv.project_to_rotation(C))
        if self.method == "euler321":
            return rot.quat_from_euler(x[:, 0], x[:, 1], x[:, 2])
        q = rot.quat_from_euler(x[:, 0], x[:, 1], x[:, 2])
        rev = self.euler_set == 1
        if rev.any():
            q[rev] = rot.quat_from_reversed_euler(x[rev, 0], x[rev, 1], x[rev, 2])
        return q

    @cached_property
    def euler(self) -> np.ndarray:
        """(N+1, 3) yaw, pitch, roll [rad]; yaw and roll wrapped to [−π, π)."""
        x = self.native_state
        if self.method == "dcm":
            return cv.euler_from_dcm(x.reshape(-1, 3, 3))
        if self.method == "quaternion":
            return cv.euler_from_quat(self.quat)
        e = x.copy()
        if self.method == "dual_euler":
            rev = self.euler_set == 1
            if rev.any():
                e[rev] = np.stack(reversed_to_ordinary(x[rev, 0], x[rev, 1], x[rev, 2]), axis=-1)
        e[:, 0] = _wrap(e[:, 0])
        e[:, 2] = _wrap(e[:, 2])
        return e

    @cached_property
    def dcm(self) -> np.ndarray:
        """(N+1, 3, 3) C_body←ref (dcm method: the integrated matrix itself)."""
        if self.method == "dcm":
            return self.native_state.reshape(-1, 3, 3)
        return cv.dcm_from_quat(self.quat)

    @cached_property
    def position(self) -> np.ndarray:
        """(N+1, 3) position [m] in the reference frame, ṗ = C(q)ᵀ v_body.

        Integrated on access over the output grid with the antiderivative of a cubic
        spline through ṗ(t_n) (error O(h⁴), far below the attitude errors it reflects).
        """
        v = np.asarray(self._velocity_body_mps)
        pdot = np.einsum("nji,j->ni", cv.dcm_from_quat(self.quat), v)
        p0 = np.asarray(self._position0_m)
        if self.t.size < 2:
            return p0[None, :].copy()
        if self.t.size < 4:
            dt = np.diff(self.t)[:, None]
            incr = np.cumsum(0.5 * dt * (pdot[1:] + pdot[:-1]), axis=0)
            return np.vstack([p0, p0 + incr])
        from scipy.interpolate import CubicSpline

        return p0 + CubicSpline(self.t, pdot, axis=0).antiderivative()(self.t)

    @cached_property
    def norm_error(self) -> np.ndarray:
        """(N+1,) |q| − 1 of the integrated quaternion (quaternion method only)."""
        if self.method != "quaternion":
            raise AttributeError("norm_error: only the quaternion method integrates a norm")
        return np.linalg.norm(self.native_state, axis=1) - 1.0

    @cached_property
    def orthogonality_error(self) -> np.ndarray:
        """(N+1,) max|CᵀC − I| of the integrated matrix (dcm method only)."""
        if self.method != "dcm":
            raise AttributeError("orthogonality_error: only the dcm method integrates a matrix")
        return orthogonality_error(self.native_state)


# ----------------------------------------------------------------------------------------


def propagate(
    rates: Any,
    duration: float,
    step: float,
    method: str = "quaternion",
    integrator: str = "rk4",
    q0: Any = None,
    *,
    max_steps: int | None = None,
    **options: Any,
) -> Trajectory:
    """Propagate an attitude under body rates with a fixed-step compiled integrator.

    Parameters
    ----------
    rates : str, RateProfile, array_like (3,), or callable
        Body rates (P, Q, R) [rad/s]: ``"shin2006"``, ``"coning"``, ``"constant"``, a
        constant triple, a numba-compiled or plain Python ``rates(t) -> (p, q, r)``
        (see :mod:`allattitude.attitude.rates`).
    duration : float
        Simulated time [s]; must be an integer multiple of ``step`` (within 1e-9 relative).
    step : float
        Fixed step h [s].
    method : {"quaternion", "dcm", "dual_euler", "euler321"}
    integrator : str
        ``euler``, ``rk2`` (midpoint), ``heun``, ``rk4``, ``ab2``…``ab5`` for every method;
        ``buss1``, ``buss2``, ``rkmk4``, ``magnus4``, ``local_linearization`` for the
        quaternion method only.
    q0 : array_like (4,), optional
        Initial attitude (reference→body, scalar first); identity if omitted.
    max_steps : int, optional
        Largest step count accepted (default 10^7, or the environment variable
        ``ALLATTITUDE_MAX_STEPS``).  Runs of more steps, or whose output would need more than
        4 GB (``ALLATTITUDE_MAX_OUTPUT_BYTES``), are refused before they start with
        :class:`~allattitude.errors.WorkLimitError` saying how many steps / how much memory.
    **options
        ``startup`` (AB start-up rule, "rk4" default or "euler", "rk2", "heun"); quaternion:
        ``k`` (10), ``renormalize`` ("none"/"every_step"), ``check_kh`` (True); dcm:
        ``orthogonalize`` ("cofactor", "cofactor_literal", "first_order", "polar",
        "gram_schmidt", "none"); dual_euler: ``switch_to_reversed_rad``,
        ``switch_to_ordinary_rad`` (π/4); euler321: ``singularity_margin_rad`` (1°);
        position: ``velocity_body_mps`` ((100, 0, 0)), ``position0_m``; ``t0_s`` (0);
        rate-profile parameters (``amplitude_rad_s``, ``omega_rad_s``, ``pitch_rate_rad_s``,
        ``cone_rate_rad_s``, ``spin_rate_rad_s``, ``constant_rates_rad_s``).

    Returns
    -------
    Trajectory

    Raises
    ------
    UnknownNameError, UnsupportedCombinationError, StepSizeError, WorkLimitError, ShapeError,
    NonFiniteError, NotUnitQuaternionError, ConfigError, SingularityError
    """
    if (type(rates) is str and type(duration) is float and type(step) is float and type(method) is str
            and type(integrator) is str and max_steps is None and not options):
        key = (rates, duration, step, method, integrator)  # the common call: the cheapest key (_plan_key)
    else:
        key = _plan_key(rates, duration, step, method, integrator, max_steps, options)
    plan = _PLANS.get(key) if key is not None else None
    if plan is None:
        # every check of the arguments (a call with the same arguments reuses their outcome, below)
        _check_names(method, integrator)
        bps = _sample_bytes(method, integrator, rates)
        _, h, n = _step_count(duration, step, "propagate", max_steps, bps)
        options = dict(options)
        rates_obj = resolve_rates(rates, options)
        o = _parse_options(method, integrator, options, h, rates)
        q0v = None if q0 is None else _check_q0(q0)
        plan = _make_plan(method, integrator, n, h, rates_obj, o)
        # memoised only when the same arguments must give the same checks, the same warnings (none) and
        # the same work limits (small runs: check_work reads no environment variable for them)
        if (key is not None and not o.warned and not o.ignored and isinstance(rates_obj, RateProfile)
                and n <= _ALWAYS_STEPS and (n + 1) * bps <= _ALWAYS_BYTES):
            if len(_PLANS) >= _PLANS_MAX:
                _PLANS.clear()
            _PLANS[key] = plan
    else:
        q0v = None if q0 is None else _check_q0(q0)
    return _run(plan, q0v)


# ----------------------------------------------------------------------------------------
# the per-call fast path: the checked arguments of a call, reused by calls with the same ones


#: plans of recent calls by argument key (:func:`_plan_key`); cleared when full
_PLANS: dict = {}
_PLANS_MAX = 256
_KEY_SCALARS = (float, int, bool, str, type(None))


def _value_key(v: Any):
    """A hashable key that tells apart every two values the checks could treat differently, or
    None when there is none (arrays, lists, callables, other types: such calls are not memoised).
    Keys carry the exact type (True == 1 == 1.0 as dict keys; bool is refused where int is not)
    and the sign of zero."""
    t = type(v)
    if t in _KEY_SCALARS:
        return (t, v, str(v)) if t is float and v == 0.0 else (t, v)
    if t is tuple and len(v) <= 4:
        parts = tuple(_value_key(x) for x in v)
        return None if None in parts or any(type(x) is tuple for x in v) else (t, parts)
    if t is RateProfile:
        return (t, v.name, _value_key(v.params))
    return None


def _plan_key(rates, duration, step, method, integrator, max_steps, options):
    """Key of a call's arguments (q0 excepted: checked on every call), or None."""
    if (type(duration) is float and type(step) is float and type(rates) is str and max_steps is None and not options
            and type(method) is str and type(integrator) is str):  # the common call: cheapest key
        return (rates, duration, step, method, integrator)
    parts = [_value_key(rates), _value_key(duration), _value_key(step), _value_key(method), _value_key(integrator),
             _value_key(max_steps)]
    for k in options:
        parts.append((k, _value_key(options[k])))
    if None in parts or any(p[1] is None for p in parts[6:]):
        return None
    return ("k", tuple(parts))


class _Plan:
    """Everything of a call that does not depend on q0: checked options, kernel and its inputs."""

    __slots__ = ("c", "fpar", "h", "hist_rows", "integrator", "ipar", "kernel", "lie", "method", "n", "nst", "o", "par",
                 "prof", "scol", "srow", "t0", "tab", "used", "x0_default")


_Q_IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])  # only read by the kernels
_EMPTY_I8 = np.zeros(1, dtype=np.int8)  # mode_out of the methods without sets: only row 0 written, always 0
_NO_HIST = np.zeros((1, 9))  # the RK schemes never touch the AB history


def _make_plan(method: str, integrator: str, n: int, h: float, rates_obj: Any, o: _Opts) -> _Plan:
    from . import _kernels as K

    pl = _Plan()
    pl.method, pl.integrator, pl.n, pl.h, pl.t0, pl.o = method, integrator, n, h, o.t0_s, o
    pl.used = o.used()
    c, cols, srow, scol = _scheme_nodes(integrator, o.startup)
    pl.c, pl.srow, pl.scol = c, srow, scol
    pl.lie = integrator in LIE_SCHEMES
    if pl.lie:
        pl.kernel = K.make_lie_kernels(LIE_SCHEMES[integrator].kernel_id)[0]
        pl.nst = 4
    else:
        pl.kernel = _additive_single(_MID[method], integrator, o.startup)
        pl.nst = _NSTATE[method]
        beta = _scheme_arrays(integrator, o.startup)[3]
        pl.hist_rows = beta.size
        iopt = (RENORMALIZE[o.renormalize] if method == "quaternion" else
                ORTHOGONALIZE[o.orthogonalize] if method == "dcm" else 0)
        x0, mode0 = _initial_state(method, np.array([1.0, 0.0, 0.0, 0.0]), o)
        pl.ipar = np.array([mode0, n, 1, 0, iopt, 0], dtype=np.int64)  # only read by the kernel
        pl.x0_default = x0
    # a named profile is evaluated by the kernel (the same inputs every call); a callable is sampled
    # into the table here (such plans are never memoised: its values may change between calls)
    pl.prof, pl.par, pl.tab, _ = _rate_inputs(rates_obj, [c], n, h, o.t0_s, cols)
    if not pl.lie:
        pl.ipar[3] = pl.prof
        pl.fpar = _fpar(h, o, pl.par)
    return pl


def _fpar(h: float, o: _Opts, par: np.ndarray) -> np.ndarray:
    f = np.array([h, o.t0_s, o.k if o.method == "quaternion" else 0.0, par[0], par[1], par[2],
                  o.singularity_margin_rad, o.switch_to_reversed_rad, math.sin(o.switch_to_ordinary_rad)])
    # shared by the calls of a plan (the kernel only reads it); kept writable: a read-only array is
    # another numba type, i.e. a second compiled kernel
    return f


def _run(pl: _Plan, q0v: np.ndarray | None) -> Trajectory:
    """Run a plan from the checked q0 (None: identity) and wrap the result."""
    n, h, t0, method = pl.n, pl.h, pl.t0, pl.method
    prof, par, tab = pl.prof, pl.par, pl.tab
    out = np.empty((n + 1, pl.nst))
    t = np.empty(n + 1)
    if pl.lie:
        status, done = pl.kernel(_Q_IDENTITY if q0v is None else q0v, n, h, t0, 1, pl.c, pl.srow, pl.scol, prof, par,
                                 tab, out)
        nsw = 0
        mode_out = None
        t_rows = done + 1
        t[:t_rows] = np.arange(t_rows, dtype=np.float64)
        t[:t_rows] *= h
        t[:t_rows] += t0
    else:
        ipar = pl.ipar
        if q0v is None:
            x0 = pl.x0_default
        else:
            x0, mode0 = _initial_state(method, q0v, pl.o)
            if mode0 != ipar[0]:
                ipar = ipar.copy()
                ipar[0] = mode0
        fpar = pl.fpar
        mode_out = np.zeros(n + 1, dtype=np.int8) if method == "dual_euler" else _EMPTY_I8
        hist = np.empty((pl.hist_rows, pl.nst)) if pl.hist_rows else _NO_HIST
        status, done, nsw = pl.kernel(x0, fpar, ipar, tab, out, mode_out, hist, t)
    rows = done + 1
    failures: list[FailureEvent] = []
    if status:
        if status == 1:
            failures.append(FailureEvent(float(t[done]), (
                f"euler321 singularity: |pitch| = {math.degrees(abs(out[done, 1])):.6g} deg > 90 deg - "
                f"singularity_margin_rad ({pl.o.singularity_margin_rad:g} rad); run stopped")))
        else:
            failures.append(FailureEvent(float(t0 + h * (done + 1)),
                                         "state became non-finite; run stopped at the last finite sample"))
    if rows < n + 1:
        out = out[:rows]
        t = t[:rows]
        if mode_out is not None and mode_out.size > 1:
            mode_out = mode_out[:rows]
    if mode_out is None or mode_out.size != rows:
        mode_out = np.zeros(rows, dtype=np.int8)
    return Trajectory._make(t, out, mode_out, method, pl.integrator, h, dict(pl.used), failures, int(nsw),
                            pl.o.velocity_body_mps, pl.o.position0_m)
