"""``simulate_batch``: many variations of one flight, in parallel on all cores (compiled kernel).

Every row runs the body of the compiled single-run driver (:mod:`allattitude.flight._kernel`),
so a row equals ``simulate(..., backend="compiled")`` of the same inputs bit for bit whenever
that run needed no Python step (tested): fixed-step explicit RK on the same grid, the same
event functions, the same Illinois location of the terminal event.  What a single run would
hand to Python (a non-finite state, a stage outside the atmosphere or a ``"raise"`` table, the
step budget) ends the row as ``failed`` with that reason.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from ..errors import InputError, ShapeError
from . import _kernel as K

__all__ = ["simulate_batch", "FlightBatch", "BATCH_FORMULATIONS"]

#: Formulations a batch can fly: every event of theirs ends a run (the kernel's other formulations
#: continue through vertical crossings, which need the Python driver).
BATCH_FORMULATIONS = ("quaternion", "euler", "vertical_plane")
#: Largest output a batch allocates by default (bytes of kept samples; the environment variable
#: ``ALLATTITUDE_MAX_OUTPUT_BYTES`` overrides it, see :func:`allattitude._validate.check_work`).
from .._validate import DEFAULT_MAX_OUTPUT_BYTES as MAX_OUTPUT_BYTES  # noqa: E402

_WHY = {K.WHY_NONFINITE: "integration_failure: state became non-finite",
        K.WHY_OUTSIDE: "integration_failure: left the atmosphere or a 'raise' table's range",
        K.WHY_BUDGET: "integration_failure: step budget used up",
        K.WHY_NOT_GENUINE: "integration_failure: event bounded only by failed evaluations"}


@dataclass
class FlightBatch:
    """Result of :func:`simulate_batch` (N trajectories, M kept samples each).

    Attributes
    ----------
    t_s : ndarray (N, M)
        Sample times; NaN after a row's end (``valid`` False there).
    states : ndarray (N, M, n)
        Formulation states (``state_names``) at the kept samples; NaN after a row's end.
    epsilon : ndarray (N, M) or None
        |q|^2 - 1 before normalization (quaternion formulation).
    valid : ndarray (N, M) of bool
    final_t_s : ndarray (N,), final_states : ndarray (N, n)
        Each row's last state (at its end time, event or duration).
    status : ndarray (N,) of str
        ``completed`` / ``stopped`` / ``failed`` (as :func:`simulate`).
    reason : ndarray (N,) of str
        The event kind or failure that ended the row (``duration`` when completed).
    steps : ndarray (N,) of int
        Accepted steps per row.
    """

    formulation: str
    state_names: tuple[str, ...]
    t_s: np.ndarray
    states: np.ndarray
    epsilon: np.ndarray | None
    valid: np.ndarray
    final_t_s: np.ndarray
    final_states: np.ndarray
    status: np.ndarray
    reason: np.ndarray
    steps: np.ndarray
    settings: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.final_t_s.shape[0])

    def final(self, name: str) -> np.ndarray:
        """Final value of state entry ``name`` for every row (UnknownNameError listing the names if absent)."""
        from .._validate import choose

        return self.final_states[:, self.state_names.index(choose("name", name, self.state_names, "state entry"))]


def _as_list(x: Any, n: int | None, what: str) -> list:
    if isinstance(x, (list, tuple)):
        if n is not None and len(x) not in (1, n):
            raise ShapeError(f"{what}: expected 1 or {n} entries, got {len(x)}")
        return list(x)
    return [x]


def _per_row(x: Any, n: int, name: str) -> np.ndarray:
    from .._validate import as_float_array

    a = as_float_array(x, name)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ShapeError(f"{name}: expected a number or {n} values, got shape {a.shape}")
    return a


def simulate_batch(formulation: str, aircraft: Any, initials: Any, controls: Any, duration_s: float,
                   step_s: float, *, keep: Any = "final", mass_kg: Any = None, thrust_factor: Any = 1.0,
                   integrator: str = "rk4", events: Sequence[str] | None = None, t0_s: float = 0.0,
                   max_steps: int | None = None, gravity_mps2: float | None = None,
                   thrust_sideslip_rad: float = 0.0, wind: Any = None, turbulence: Any = None,
                   turbulence_passes: int = 3, turbulence_rows: Any = None, **options: Any) -> FlightBatch:
    """Fly N variations of a flight in parallel (numba ``prange`` over all cores).

    Parameters
    ----------
    formulation : {"quaternion", "euler", "vertical_plane"}
        The formulations of the compiled kernel.
    aircraft : Aircraft
        A library aircraft (shared by all rows).
    initials : InitialState or sequence of N InitialState
    controls : ControlSchedule or sequence of N ControlSchedule
        Per-row schedules must have the same nodes count and interpolation (e.g. scaled copies).
    duration_s, step_s : float
        As :func:`~allattitude.flight.simulate.simulate` (fixed step).
    keep : {"final", "all"} or int k
        Samples kept per row: none but the start and the final state, every step, or every
        k-th step.
    mass_kg : None, float or (N,)
        Initial masses (default: each initial state's, else the aircraft's).
    thrust_factor : float or (N,)
        Thrust (and fuel flow) multiplier per row.
    integrator, events, t0_s, max_steps, gravity_mps2, thrust_sideslip_rad, wind, **options
        As :func:`~allattitude.flight.simulate.simulate` (one wind for every row).
    turbulence, turbulence_passes
        As :func:`~allattitude.flight.simulate.simulate`; row r flies the field's stream r
        (``SeedSequence(seed).spawn`` children: independent rows, row r the same series as
        ``simulate(..., turbulence_row=r)``).  The reference pass flies every row in parallel; the
        turbulent passes fly one row at a time (each row has its own wind record).
    turbulence_rows : sequence of N int >= 0, optional
        The stream of each row (default 0 .. N-1); e.g. the sample numbers of a dispersion, so a
        sample flies the same field however the samples are chunked.

    Returns
    -------
    FlightBatch
    """
    from .._validate import choose, finite_float, positive_float
    from ..errors import StepSizeError
    from .eom import Env, Mode, get_formulation
    from .eom.vertical_plane import VerticalPlaneFormulation
    from ..constants import G0_MPS2
    from .sim.driver import FIXED_INTEGRATORS
    from .sim.events import COMMON_EVENTS
    from ._fast import control_records, kernel_inputs, supported
    from .eom.wind import check_wind_for, checked_wind
    from .state import InitialState

    choose("formulation", formulation, BATCH_FORMULATIONS, "batch formulation (compiled kernel)")
    choose("integrator", integrator, FIXED_INTEGRATORS, "fixed-step integrator")
    duration_s = positive_float(duration_s, "duration_s", StepSizeError)
    step_s = positive_float(step_s, "step_s", StepSizeError)
    step_s = min(step_s, duration_s)
    t0_s = finite_float(t0_s, "t0_s")
    g = G0_MPS2 if gravity_mps2 is None else finite_float(gravity_mps2, "gravity_mps2")
    events = COMMON_EVENTS if events is None else ((events,) if isinstance(events, str) else tuple(events))
    for e in events:
        choose("events", e, COMMON_EVENTS, "event")
    ini = _as_list(initials, None, "initials")
    ctl = _as_list(controls, None, "controls")
    n = max(len(ini), len(ctl), np.size(mass_kg) if mass_kg is not None else 1, np.size(thrust_factor))
    ini = ini * n if len(ini) == 1 else ini
    ctl = ctl * n if len(ctl) == 1 else ctl
    if len(ini) != n or len(ctl) != n:
        raise ShapeError(f"initials/controls: expected 1 or {n} entries, got {len(ini)} and {len(ctl)}")
    if not all(isinstance(i, InitialState) for i in ini):
        raise InputError("initials: expected InitialState objects")
    tf = _per_row(thrust_factor, n, "thrust_factor")
    if np.any(~np.isfinite(tf)) or np.any(tf <= 0.0):
        raise InputError("thrust_factor: every value must be finite and > 0")
    masses = (np.array([positive_float(i.resolved_mass_kg(aircraft), "initial.mass_kg") for i in ini])
              if mass_kg is None else _per_row(mass_kg, n, "mass_kg"))
    if np.any(~np.isfinite(masses)) or np.any(masses <= 0.0):
        raise InputError("mass_kg: every value must be finite and > 0")
    if formulation == "quaternion":
        options.setdefault("normalize", True)
    form = get_formulation(formulation, **options)
    if not supported(form, integrator, aircraft, ctl[0]):
        raise InputError("simulate_batch: needs a library Aircraft and ControlSchedule controls "
                         "(use simulate for duck-typed models)")
    env = Env(aircraft=aircraft, controls=ctl[0], g=float(g), thrust_sideslip_rad=float(thrust_sideslip_rad))
    y0 = []
    chi0 = None
    for i, (st, m) in enumerate(zip(ini, masses)):
        y, _ = form.initial(st, float(m), env, float(t0_s))
        if isinstance(form, VerticalPlaneFormulation):
            if chi0 is not None and form.chi0 != chi0:
                raise InputError("initials: vertical_plane rows must share the initial heading (the plane)")
            chi0 = form.chi0
        y0.append(y)
    Y0 = np.ascontiguousarray(np.array(y0, dtype=np.float64))
    wind = checked_wind(wind)
    check_wind_for(form.name, wind, float(getattr(form, "chi0", 0.0)))
    if turbulence is not None or turbulence_passes != 3:
        from .turbulence import checked_turbulence

        turbulence, turbulence_passes = checked_turbulence(turbulence, turbulence_passes)
    if turbulence is not None:
        from .turbulence_batch import batch_in_turbulence

        return batch_in_turbulence(
            simulate_batch, FlightBatch, form, env, formulation, aircraft, ini, ctl, masses, tf, duration_s, step_s, keep, wind,
            turbulence, turbulence_passes, turbulence_rows,
            dict(integrator=integrator, events=events, t0_s=t0_s, max_steps=max_steps, gravity_mps2=g,
                 thrust_sideslip_rad=thrust_sideslip_rad, **options))
    inp = kernel_inputs(form, integrator, aircraft, events, float(g), float(thrust_sideslip_rad), wind)
    recs = [control_records(c, inp.attitude) for c in ctl]
    if any(r[0].shape != recs[0][0].shape for r in recs):
        raise InputError("controls: every row's schedule must have the same nodes count and interpolation")
    cdata = np.ascontiguousarray(np.stack([r[0] for r in recs]))
    co = recs[0][1]
    from .._validate import check_work

    if max_steps is not None:
        m_steps = finite_float(max_steps, "max_steps")
        if m_steps < 1 or m_steps != int(m_steps):
            raise InputError(f"max_steps: must be a positive integer, got {max_steps!r}")
        max_steps = int(m_steps)
    if not (keep in ("final", "all") or (isinstance(keep, (int, np.integer)) and not isinstance(keep, bool)
                                         and keep >= 1)):
        raise InputError(f"keep: expected 'final', 'all' or a positive integer, got {keep!r}")
    n_nominal = duration_s / step_s  # inf when it overflows: refused by check_work, never int(inf)
    n_run = n_nominal if max_steps is None else min(n_nominal, max_steps)
    nst = Y0.shape[1]
    kept = 1 if keep == "final" else n_run + 2 if keep == "all" else n_run / int(keep) + 2
    check_work("simulate_batch", n_run, n * kept * (nst + 2) * 8, max_steps=max_steps,
               count=("duration_s / step_s (per row)", duration_s, step_s))
    n_steps = int(math.ceil(min(n_nominal * (1.0 + 1e-12), n_run + 1))) + 1  # a budget bounds the rows too
    limit = int(max_steps) if max_steps is not None else int(20 * n_nominal + 20000)
    if keep == "final":
        stride = 0
        m_rows = 1
    elif keep == "all":
        stride = 1
        m_rows = n_steps + 2
    else:
        stride = int(keep)
        m_rows = n_steps // stride + 2
    out_s = np.full((n, m_rows), np.nan)
    out_y = np.full((n, m_rows, nst), np.nan)
    out_e = np.full((n, m_rows), np.nan)
    out_s[:, 0] = t0_s
    out_y[:, 0] = Y0
    if formulation == "quaternion":
        out_e[:, 0] = np.einsum("ij,ij->i", Y0[:, 4:8], Y0[:, 4:8]) - 1.0
    final_y = np.empty_like(Y0)
    final = np.empty((n, 6))
    batch = K.kernels()[1]
    batch(inp.form_id, 1, inp.A, inp.B, inp.C, Y0, float(t0_s), float(t0_s + duration_s), float(step_s), limit, inp.p,
          cdata, co, tf, inp.ev, inp.flags, stride, out_s, out_y, out_e, final_y, final, inp.windy)
    status = np.empty(n, dtype=object)
    reason = np.empty(n, dtype=object)
    own = form.events(Mode())
    form_kind = own[0].kind if own else ""
    for r in range(n):
        code, why, ev_i = int(final[r, 2]), int(final[r, 3]), int(final[r, 4])
        if code == K.DONE:
            status[r], reason[r] = "completed", "duration"
        elif code in (K.EVENT, K.START):
            # a common event stops the row; the formulation's own (singularity, out of plane) fails it
            common = ev_i < len(K_EVENT_KINDS)
            kind = K_EVENT_KINDS[ev_i] if common else form_kind
            status[r] = "stopped" if common else "failed"
            reason[r] = kind if code == K.EVENT else f"{kind} (at start)"
        else:
            status[r], reason[r] = "failed", _WHY.get(why, "integration_failure")
    rows = final[:, 5].astype(int) if stride > 0 else np.ones(n, dtype=int)
    valid = np.arange(m_rows)[None, :] < rows[:, None]
    settings = {"formulation": formulation, "integrator": integrator, "step_s": step_s, "duration_s": duration_s,
                "keep": keep, "n": n, **{k: v for k, v in form.options.items() if not callable(v)}}
    if wind is not None:
        settings["wind"] = wind.name
    return FlightBatch(formulation, tuple(form.state_names), out_s, out_y,
                       out_e if formulation == "quaternion" else None, valid, final[:, 0].copy(), final_y,
                       status, reason, final[:, 1].astype(np.int64), settings)


from ._fast import EVENT_KINDS as K_EVENT_KINDS  # noqa: E402
