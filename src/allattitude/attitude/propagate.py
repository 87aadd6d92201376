"""Public single-trajectory attitude propagation: :func:`propagate` and :class:`Trajectory`.

The call is assembled from four modules: :mod:`.options` (the checked arguments),
:mod:`.nodes` (the scheme's arrays and rate inputs), :mod:`.plan` (the kernel and its packed
inputs, the memo cache of them) and :mod:`.trajectory` (the result); this module holds the API.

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

from typing import Any

from .._validate import _ALWAYS_BYTES, _ALWAYS_STEPS
from .options import (GEOMETRIC_INTEGRATORS, INTEGRATORS, METHODS, UnsupportedCombinationError, available_pairs,
                      check_names, check_q0, parse_options, sample_bytes, step_count)
from .plan import PLANS, PLANS_MAX, make_plan, plan_key, run_plan
from .rates import RateProfile, resolve_rates
from .trajectory import FailureEvent, Trajectory

# Names this module held before the split (issue 18), kept for old imports; new code imports them
# from .nodes, .options, .plan and .trajectory.
from .nodes import METHOD_IDS as _MID, STATE_SIZES as _NSTATE  # noqa: F401
from .nodes import fractional_nodes as _fractional_nodes, node_lookup as _node_lookup  # noqa: F401
from .nodes import rate_inputs as _rate_inputs, scheme_arrays as _scheme_arrays  # noqa: F401
from .options import PropagateOptions as _Opts, check_names as _check_names, check_q0 as _check_q0  # noqa: F401
from .options import initial_state as _initial_state, parse_options as _parse_options  # noqa: F401
from .options import sample_bytes as _sample_bytes, step_count as _step_count  # noqa: F401
from .plan import plan_key as _plan_key, run_plan as _run, value_key as _value_key  # noqa: F401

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
        key = (rates, duration, step, method, integrator)  # the common call: the cheapest key (plan_key)
    else:
        key = plan_key(rates, duration, step, method, integrator, max_steps, options)
    plan = PLANS.get(key) if key is not None else None
    if plan is None:
        # every check of the arguments (a call with the same arguments reuses their outcome, below)
        check_names(method, integrator)
        bps = sample_bytes(method, integrator, rates)
        _, h, n = step_count(duration, step, "propagate", max_steps, bps)
        options = dict(options)
        rates_obj = resolve_rates(rates, options)
        o = parse_options(method, integrator, options, h, rates)
        q0v = None if q0 is None else check_q0(q0)
        plan = make_plan(method, integrator, n, h, rates_obj, o)
        # memoised only when the same arguments must give the same checks, the same warnings (none) and
        # the same work limits (small runs: check_work reads no environment variable for them)
        if (key is not None and not o.warned and not o.ignored and isinstance(rates_obj, RateProfile)
                and n <= _ALWAYS_STEPS and (n + 1) * bps <= _ALWAYS_BYTES):
            if len(PLANS) >= PLANS_MAX:
                PLANS.clear()
            PLANS[key] = plan
    else:
        q0v = None if q0 is None else check_q0(q0)
    return run_plan(plan, q0v)

