"""The checked arguments of an attitude run: names, step count, options, initial attitude.

One set of rules for :func:`~.propagate.propagate` and :func:`~.batch.propagate_batch`:
:func:`check_names` (method and integrator), :func:`step_count` (duration an integer multiple
of the step, work limits), :func:`parse_options` (the ``**options`` of a call, into a
:class:`PropagateOptions`; unknown or misplaced options refused, options without effect
warned about), :func:`check_q0` and :func:`initial_state` (the native state of q0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validate import as_float_array, check_work, choose, finite_float, positive_float
from ..errors import (ConfigError, NotUnitQuaternionError, SingularityError, StepSizeError, UnknownNameError,
                      UnsupportedCombinationError)
from ..integrate.lie import LIE_SCHEMES
from ..integrate.tableaus import ADAMS_BASHFORTH, ADDITIVE_INTEGRATORS, STARTUP_RULES
from . import _convert as cv
from .dcm import ORTHOGONALIZE
from .dual_euler import DEFAULT_SWITCH_RAD, ordinary_to_reversed
from .euler321 import DEFAULT_MARGIN_RAD
from .nodes import STATE_SIZES
from .quaternion import RENORMALIZE, check_constraint_gain
from .rates import PROFILE_DEFAULTS, RateProfile

__all__ = ["GEOMETRIC_INTEGRATORS", "INTEGRATORS", "METHODS", "PropagateOptions", "UnsupportedCombinationError",
           "available_pairs", "check_names", "check_q0", "initial_state", "parse_options", "sample_bytes", "step_count"]

METHODS: tuple[str, ...] = ("quaternion", "dcm", "dual_euler", "euler321")
GEOMETRIC_INTEGRATORS: tuple[str, ...] = tuple(LIE_SCHEMES)
INTEGRATORS: tuple[str, ...] = ADDITIVE_INTEGRATORS + GEOMETRIC_INTEGRATORS

_COMMON_OPTS = {"startup", "velocity_body_mps", "position0_m", "t0_s"}
_METHOD_OPTS = {
    "quaternion": {"k", "renormalize", "check_kh"},
    "dcm": {"orthogonalize"},
    "dual_euler": {"switch_to_reversed_rad", "switch_to_ordinary_rad"},
    "euler321": {"singularity_margin_rad"},
}
#: Parameters of each named rate profile.
_PROFILE_PARAMS = {name: tuple(k for k, _ in keys) for name, keys in PROFILE_DEFAULTS.items()}


def available_pairs() -> list[tuple[str, str]]:
    """Every valid (method, integrator) pair, in a stable order."""
    pairs = [(m, i) for m in METHODS for i in ADDITIVE_INTEGRATORS]
    pairs += [("quaternion", g) for g in GEOMETRIC_INTEGRATORS]
    return pairs



@dataclass
class PropagateOptions:
    """The options of a run, checked (defaults as documented in :func:`~.propagate.propagate`)."""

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
    prof_opts = set(_PROFILE_PARAMS.get(prof, ())) if prof is not None else set()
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


def parse_options(method: str, integrator: str, options: dict, step: float, rates: Any = None) -> PropagateOptions:
    _refuse_unknown(method, integrator, options, rates)
    o = PropagateOptions(method, integrator)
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


def check_names(method: str, integrator: str) -> None:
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


def step_count(duration: Any, step: Any, what: str = "propagate", max_steps: Any = None,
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


def sample_bytes(method: str, integrator: str, rates: Any) -> float:
    """Bytes of output per sample of one trajectory: state, time, set flag and (for callable rates)
    the rate table of up to 4 node columns."""
    nst = 4 if integrator in LIE_SCHEMES else STATE_SIZES[method]
    table = 4 * 3 * 8 if (callable(rates) and not isinstance(rates, RateProfile)) else 0
    return float(nst * 8 + 8 + 1 + table)


def check_q0(q0: Any, name: str = "q0") -> np.ndarray:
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


def initial_state(method: str, q0: np.ndarray, o: PropagateOptions) -> tuple[np.ndarray, int]:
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

