"""The 2006 comparison study of real-time all-attitude solutions, reproduced.

Seed: ``shared/seeds/000_9b9501d3b51498d6.txt`` (Shin, Lee & Yoon 2006).  The study drives a
"non-aerodynamic 6-DOF rigid body" with the body rates of its eq. (9),
P = (π/4) sin πt, Q = π, R = −P [rad/s], from level attitude, for 10 s, and compares the
quaternion method (eq. 2 with constraint gain k = 10), the direction-cosine method (eq. 4 with
the cofactor orthogonalization of eq. 5) and the dual Euler method (eqs. 7–8, switch-over at
θ = ±π/4, ±3π/4) under AB-2 and RK-4 at h = 0.01 s and 0.05 s.

:func:`run_study` runs that matrix plus every other method/integrator pair of the library at
both steps (and a few option variants), measures errors against a high-accuracy reference,
times every run with the compiled kernels through the public :func:`allattitude.propagate`,
and writes

* ``shin2006.json`` — every run, Table 1 (ours beside the study's), the switch-over-angle
  study, and the ``claims`` list (each conclusion of the study, ``reproduced`` true/false,
  with the numbers behind it);
* ``fig1_pitch_h0.01.png`` … ``fig6_roll_h0.05.png`` — the study's Figs. 1–6 (Euler-angle
  errors vs time, three methods, AB-2), plus the attitude-error-angle and switch-over figures;
* ``table1.md`` / ``table1.html``, ``switchover.md`` and ``runs.csv``.

Differences from the study (recorded in the JSON ``notes``):

* Reference: the study used an RK-4 solution "assumed to be exact" (step not stated); ours
  is the library's DOP853 reference at tight tolerance on the quaternion equations.  We also
  report how far an RK-4 h = 0.001 s solution is from it.
* The study's DCM "errors" near t ≈ 6 s come from MATLAB assigning 0 when asin(−a13) fails
  (|a13| > 1).  The library records a failure event (time, reason) instead; we report the
  events and, as evidence only, the pitch error MATLAB's zero would have produced.
* Errors are judged primarily by the attitude error angle (rotation angle between computed and
  reference attitude); Euler-angle errors (wrapped to (−π, π]) are reported as in the study,
  but they blow up near θ = ±π/2 even when the attitude is right.

Claim criteria are fixed in :func:`_claims` before looking at any result; nothing is tuned.
"""

from __future__ import annotations

import csv
import json
import math
import platform
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._jsonutil import to_jsonable as _jsonable
from ..errors import AllAttitudeError, InputError
from ._timing import time_call

__all__ = [
    "run_study",
    "STUDY_METHODS",
    "STUDY_INTEGRATORS",
    "STUDY_STEPS_S",
    "STUDY_OPTIONS",
    "STUDY_TABLE1",
    "SWITCHOVER_DEG",
    "validate_result",
]

#: the three methods compared by the study, its two integrators and its two steps [s]
STUDY_METHODS = ("quaternion", "dcm", "dual_euler")
STUDY_INTEGRATORS = ("ab2", "rk4")
STUDY_STEPS_S = (0.01, 0.05)

#: options that reproduce the study's set-up (k = 10; eq. 5 cofactor orthogonalization;
#: switch-over at |θ| = π/4, which with the continued pitch is the study's ±π/4, ±3π/4)
STUDY_OPTIONS: dict[str, dict[str, Any]] = {
    "quaternion": {"k": 10.0},
    "dcm": {"orthogonalize": "cofactor"},
    "dual_euler": {"switch_to_reversed_rad": math.pi / 4, "switch_to_ordinary_rad": math.pi / 4},
    "euler321": {},
}

#: the study's Table 1: relative time consumption at h = 0.01 s (quaternion AB-2 = 1)
STUDY_TABLE1 = {
    "ab2": {"quaternion": 1.0, "dual_euler": 1.22, "dcm": 1.11},
    "rk4": {"quaternion": 1.82, "dual_euler": 2.55, "dcm": 2.03},
}

#: classical (additive) integrators and the quaternion-only geometric ones
CLASSICAL_INTEGRATORS = ("euler", "rk2", "heun", "rk4", "ab2", "ab3", "ab4", "ab5")
GEOMETRIC_INTEGRATORS = ("buss1", "buss2", "rkmk4", "magnus4", "local_linearization")
ALL_METHODS = ("quaternion", "dcm", "dual_euler", "euler321")

#: switch-over thresholds [deg] of the switch-over-angle study (both directions equal);
#: 45° is the study's recommendation, the ends approach the two sets' singular points
#: (reversed set at θ = 0, ordinary set at |θ| = 90°)
SWITCHOVER_DEG = (5.0, 10.0, 15.0, 20.0, 30.0, 37.5, 45.0, 52.5, 60.0, 70.0, 75.0, 80.0, 85.0, 88.0, 89.0)

#: variants beyond the method/integrator pairs: the constraint-suppression question of the
#: study's conclusion (quaternion without kλ, or renormalized) and the other DCM corrections
VARIANTS: tuple[tuple[str, dict[str, Any], tuple[str, ...]], ...] = (
    ("quaternion", {"k": 0.0}, STUDY_INTEGRATORS),
    ("quaternion", {"k": 10.0, "renormalize": "every_step"}, STUDY_INTEGRATORS),
    ("dcm", {"orthogonalize": "none"}, STUDY_INTEGRATORS),
    ("dcm", {"orthogonalize": "cofactor_literal"}, STUDY_INTEGRATORS),
    ("dcm", {"orthogonalize": "first_order"}, STUDY_INTEGRATORS),
    ("dcm", {"orthogonalize": "polar"}, STUDY_INTEGRATORS),
    ("dcm", {"orthogonalize": "gram_schmidt"}, STUDY_INTEGRATORS),
    # the study does not say how AB-2 was started; the library's default is an RK-4 start
    # (also after every dual-Euler set switch); an Euler start shows how much that matters
    ("quaternion", {"k": 10.0, "startup": "euler"}, ("ab2",)),
    ("dcm", {"orthogonalize": "cofactor", "startup": "euler"}, ("ab2",)),
    ("dual_euler", {"switch_to_reversed_rad": math.pi / 4, "switch_to_ordinary_rad": math.pi / 4, "startup": "euler"},
     ("ab2",)),
)

_ANGLES = ("pitch", "yaw", "roll")  # keys; euler columns are (yaw, pitch, roll)
_EULER_COL = {"yaw": 0, "pitch": 1, "roll": 2}

ProgressFn = Callable[[int, int, str], None]


# --------------------------------------------------------------------------- helpers


def _wrap(x: np.ndarray) -> np.ndarray:
    """Wrap angles [rad] to (−π, π] (the package's one wrap)."""
    from ..rotation.angles import wrap_angle

    return np.asarray(wrap_angle(x))


def _f(x: Any) -> float | None:
    """Finite float, or None (for JSON; NaN/inf are never written)."""
    if x is None:
        return None
    v = float(x)
    return v if math.isfinite(v) else None


def _unit(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=np.float64)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _attitude_error(qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
    """Attitude error angle [rad] between quaternion arrays (normalized first: the norm error
    of the quaternion method is reported separately, not mixed into the attitude error)."""
    from ..rotation import attitude_error

    return np.asarray(attitude_error(_unit(qa), _unit(qb)), dtype=np.float64)


def _run_id(method: str, integrator: str, step_s: float, options: dict[str, Any], group: str) -> str:
    extra = ""
    if group == "variant":
        extra = "[" + ",".join(f"{k}={v}" for k, v in sorted(options.items())) + "]"
    return f"{method}{extra}/{integrator}/h={step_s:g}"


# --------------------------------------------------------------------------- library access


def _propagate(duration_s: float, step_s: float, method: str, integrator: str, options: dict[str, Any]):
    from .. import propagate

    return propagate("shin2006", duration_s, step_s, method=method, integrator=integrator, **options)


@dataclass
class _Reference:
    """The library's high-accuracy reference on the study profile, sampled on a grid."""

    t: np.ndarray
    quat: np.ndarray
    euler: np.ndarray
    position: np.ndarray | None
    info: dict[str, Any] = field(default_factory=dict)

    def on(self, t: np.ndarray, step_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Reference samples at the grid times ``t`` (a prefix of k·step_s) [s]."""
        stride = int(round(step_s / self._h))
        idx = np.rint(np.asarray(t) / self._h).astype(np.int64)
        if stride < 1 or idx[-1] >= self.t.size or not np.allclose(self.t[idx], t, rtol=0, atol=1e-9):
            raise AllAttitudeError(f"shin2006 study: reference grid h={self._h} does not contain step {step_s}")
        pos = None if self.position is None else self.position[idx]
        return self.quat[idx], self.euler[idx], pos

    @property
    def _h(self) -> float:
        return float(self.t[1] - self.t[0])


def _reference(duration_s: float, grid_step_s: float) -> _Reference:
    """Reference solution on the grid k·grid_step_s, k = 0…duration/grid_step.

    Uses the library's reference (:mod:`allattitude.attitude.reference`) when it provides
    one; otherwise (and for the position, which that reference may not carry) integrates
    the quaternion equations of :mod:`allattitude.attitude.quaternion` (k = 0) together with
    ṗ = C(q)ᵀ v_body by DOP853 at rtol = 1e-13 here.
    """
    from scipy.integrate import solve_ivp

    from ..attitude.quaternion import quat_rate
    from ..attitude.rates import shin2006 as shin_profile
    from ..rotation import dcm_from_quat, euler_from_quat

    n = int(round(duration_s / grid_step_s))
    t = np.arange(n + 1) * grid_step_s
    prof = shin_profile()
    v_body = np.array([100.0, 0.0, 0.0])  # the propagator's default body velocity [m/s]

    def rhs(tt: float, x: np.ndarray) -> np.ndarray:
        p, q, r = prof(tt)
        dq = quat_rate(x[0], x[1], x[2], x[3], p, q, r, 0.0)
        C = dcm_from_quat(x[:4] / np.linalg.norm(x[:4]))
        return np.concatenate([dq, C.T @ v_body])

    rtol, atol = 1e-13, 1e-14
    sol = solve_ivp(rhs, (0.0, float(t[-1])), np.array([1.0, 0, 0, 0, 0, 0, 0]), method="DOP853",
                    t_eval=t, rtol=rtol, atol=atol)
    if not sol.success:  # pragma: no cover
        raise AllAttitudeError(f"shin2006 study: reference integration failed: {sol.message}")
    quat = sol.y[:4].T
    quat = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    pos = sol.y[4:].T
    info: dict[str, Any] = {"integrator": "scipy DOP853 on eq. (2) with k = 0 and p' = C(q)^T v_body",
                            "rtol": rtol, "atol": atol, "rhs_evaluations": int(sol.nfev)}
    try:  # the library's own reference, when present, is the one the errors are measured against
        from ..attitude import reference as refmod  # type: ignore[attr-defined]

        q_lib = np.asarray(refmod.reference_quat(t, rates="shin2006", duration=float(t[-1])))
        from ..rotation import attitude_error

        info["library_reference_vs_local_max_rad"] = float(np.max(attitude_error(q_lib, quat)))
        info["source"] = ("allattitude.attitude.reference.reference_quat (DOP853 rtol 1e-13, dense output); "
                          "position: local DOP853 on [q, p]")
        quat = q_lib
    except (ImportError, AttributeError) as exc:
        info["source"] = "local DOP853 (allattitude.attitude.reference unavailable: " + type(exc).__name__ + ")"
    euler = np.stack(euler_from_quat(quat), axis=-1)  # (N+1, 3): yaw, pitch, roll
    return _Reference(t, quat, euler, pos, info)


def _position_floor(ref: _Reference) -> dict[str, float | None]:
    """Position error [m] that output-grid quadrature alone would give at each study step.

    The propagator integrates ṗ = C(q)ᵀ v_body on its output grid after the run (a cubic-spline
    antiderivative); applying the same quadrature to the *exact* attitude sampled at step h and
    comparing with the DOP853 position shows the floor below which position errors mean nothing.
    """
    from scipy.interpolate import CubicSpline

    from ..rotation import dcm_from_quat

    out: dict[str, float | None] = {}
    v = np.array([100.0, 0.0, 0.0])
    for h in STUDY_STEPS_S:
        stride = int(round(h / ref._h))
        t = ref.t[::stride]
        pdot = np.einsum("nji,j->ni", np.asarray(dcm_from_quat(ref.quat[::stride])), v)
        pos = CubicSpline(t, pdot, axis=0).antiderivative()(t) if t.size >= 4 else None
        out[f"h={h:g}"] = None if pos is None or ref.position is None else _f(
            np.linalg.norm(pos - ref.position[::stride], axis=1).max())
    return out


# --------------------------------------------------------------------------- one run


@dataclass
class _Spec:
    method: str
    integrator: str
    step_s: float
    options: dict[str, Any]
    group: str  # "study_matrix" | "other_pairs" | "variant"

    @property
    def id(self) -> str:
        return _run_id(self.method, self.integrator, self.step_s, self.options, self.group)


def _norm_errors(traj: Any, method: str, n: int) -> dict[str, float | None]:
    """Max constraint error over the first ``n`` samples: | |q| - 1 | (quaternion), max|CᵀC - I| (dcm)."""
    out: dict[str, float | None] = {"quaternion_norm": None, "dcm_orthogonality": None}
    if method == "quaternion":
        out["quaternion_norm"] = _f(np.max(np.abs(np.asarray(traj.norm_error)[:n])))
    elif method == "dcm":
        out["dcm_orthogonality"] = _f(np.max(np.abs(np.asarray(traj.orthogonality_error)[:n])))
    return out


def _evaluate(spec: _Spec, duration_s: float, ref: _Reference) -> tuple[dict[str, Any], dict[str, np.ndarray] | None]:
    """Run one configuration over the study horizon; return its JSON record and its error series."""
    rec: dict[str, Any] = {
        "id": spec.id,
        "group": spec.group,
        "method": spec.method,
        "integrator": spec.integrator,
        "step_s": spec.step_s,
        "duration_s": duration_s,
        "options": dict(spec.options),
        "status": "ok",
        "message": None,
        "warnings": [],
        "completed": True,
        "t_end_s": None,
        "steps": None,
        "max_error_rad": None,
        "final_error_rad": None,
        "position_error_m": None,
        "norm_error_max": None,
        "failures": [],
        "n_failures": 0,
        "ns_per_step": None,
        "ns_per_step_median": None,
        "timing_steps": None,
        "relative_cost": None,
    }
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            traj = _propagate(duration_s, spec.step_s, spec.method, spec.integrator, spec.options)
        except InputError as exc:  # refused configuration (e.g. k*h beyond the bound)
            rec.update(status="refused", message=f"{type(exc).__name__}: {exc}", completed=False)
            rec["warnings"] = sorted({str(w.message) for w in caught})
            return rec, None
        except AllAttitudeError as exc:  # run-time failure (state became non-finite, ...)
            rec.update(status="error", message=f"{type(exc).__name__}: {exc}", completed=False)
            rec["warnings"] = sorted({str(w.message) for w in caught})
            return rec, None
    rec["warnings"] = sorted({f"{type(w.message).__name__}: {w.message}" for w in caught})
    rec["options"] = dict(getattr(traj, "options", None) or spec.options)  # the options that took effect
    if spec.method == "dual_euler":
        rec["n_switches"] = int(getattr(traj, "n_switches", 0))
    t = np.asarray(traj.t, dtype=np.float64)
    with np.errstate(all="ignore"):
        quat = np.asarray(traj.quat, dtype=np.float64)
        euler = np.asarray(traj.euler, dtype=np.float64)
        qn = np.linalg.norm(quat, axis=1)
    finite = np.isfinite(quat).all(axis=1) & np.isfinite(euler).all(axis=1) & np.isfinite(qn) & (qn > 0)
    if not finite.all():
        # a diverging (but still finite) integrated state whose attitude overflows: keep the
        # samples before the first unusable one and say so
        cut = int(np.argmin(finite))
        rec["message"] = (f"attitude derived from the integrated state is not finite from t = {t[cut]:.6g} s "
                          "(state diverged); errors are over the samples before it")
        t, quat, euler = t[:cut], quat[:cut], euler[:cut]
        if t.size < 2:
            rec.update(status="error", completed=False)
            return rec, None
    q_ref, e_ref, p_ref = ref.on(t, spec.step_s)
    err_att = _attitude_error(quat, q_ref)
    err_eul = _wrap(euler - e_ref)
    n_expected = int(round(duration_s / spec.step_s))
    rec["steps"] = int(t.size - 1)
    rec["t_end_s"] = float(t[-1])
    rec["completed"] = bool(t.size - 1 >= n_expected)
    if not rec["completed"]:
        rec["status"] = "stopped"
    rec["max_error_rad"] = {"attitude": _f(err_att.max()),
                            **{a: _f(np.abs(err_eul[:, _EULER_COL[a]]).max()) for a in _ANGLES}}
    rec["final_error_rad"] = {"attitude": _f(err_att[-1]),
                              **{a: _f(abs(err_eul[-1, _EULER_COL[a]])) for a in _ANGLES}}
    with np.errstate(all="ignore"):
        pos = getattr(traj, "position", None)
    if pos is not None and p_ref is not None:
        dpos = np.linalg.norm(np.asarray(pos)[: t.size] - p_ref, axis=-1)
        rec["position_error_m"] = {"max": _f(dpos.max()), "final": _f(dpos[-1])}
    with np.errstate(all="ignore"):
        rec["norm_error_max"] = _norm_errors(traj, spec.method, t.size)
    fails = list(getattr(traj, "failures", []) or [])
    rec["failures"] = [{"time_s": _f(getattr(ev, "time_s", None)), "reason": str(getattr(ev, "reason", ev))}
                       for ev in fails]
    rec["n_failures"] = len(fails)
    series = {"t": t, "attitude": err_att, "pitch": err_eul[:, 1], "yaw": err_eul[:, 0], "roll": err_eul[:, 2],
              "pitch_ref": e_ref[:, 1]}
    return rec, series


# --------------------------------------------------------------------------- timing


def _time_specs(specs: list[_Spec], steps: int, rounds: int, progress: ProgressFn | None,
                done0: int, total: int) -> tuple[dict[str, dict[str, float | int]], int]:
    """ns/step of every spec through the public propagate over ``steps`` steps.

    Round-robin: each round times every spec once, so slow drifts of the shared machine hit
    every configuration alike; per spec we keep the minimum (and the median) over rounds.
    """
    fns: dict[str, Callable[[], object]] = {}
    nsteps: dict[str, int] = {}
    for s in specs:
        def make(s: _Spec = s) -> Callable[[], object]:
            dur = steps * s.step_s
            return lambda: _propagate(dur, s.step_s, s.method, s.integrator, s.options)

        fn = make()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                tr = fn()  # compile / warm up; find how many steps are really taken
            except AllAttitudeError:
                continue
        fns[s.id] = fn
        nsteps[s.id] = max(1, int(np.asarray(tr.t).size - 1))
    samples: dict[str, list[float]] = {k: [] for k in fns}
    done = done0
    for _ in range(rounds):
        for k, fn in fns.items():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                tm = time_call(fn, repeats=1, min_seconds=0.005, warmup=False)
            samples[k].append(tm.min_s)
        done += 1
        if progress:
            progress(done, total, "timing (round-robin)")
    out = {}
    for k, v in samples.items():
        out[k] = {"ns_per_step": 1e9 * min(v) / nsteps[k], "ns_per_step_median": 1e9 * float(np.median(v)) / nsteps[k],
                  "timing_steps": nsteps[k], "rounds": len(v)}
    return out, done


# --------------------------------------------------------------------------- the study


def _specs(quick: bool) -> list[_Spec]:
    specs: list[_Spec] = []
    seen: set[str] = set()

    def add(s: _Spec) -> None:
        if s.id not in seen:
            seen.add(s.id)
            specs.append(s)

    for m in STUDY_METHODS:
        for integ in STUDY_INTEGRATORS:
            for h in STUDY_STEPS_S:
                add(_Spec(m, integ, h, dict(STUDY_OPTIONS[m]), "study_matrix"))
    for m in ALL_METHODS:
        integs = CLASSICAL_INTEGRATORS + (GEOMETRIC_INTEGRATORS if m == "quaternion" else ())
        for integ in integs:
            for h in STUDY_STEPS_S:
                add(_Spec(m, integ, h, dict(STUDY_OPTIONS[m]), "other_pairs"))
    for m, opts, integs in VARIANTS:
        for integ in integs:
            for h in STUDY_STEPS_S:
                add(_Spec(m, integ, h, dict(opts), "variant"))
    return specs


def _switchover(duration_s: float, ref: _Reference, progress: ProgressFn | None, done: int, total: int,
                thresholds_deg: tuple[float, ...]) -> tuple[list[dict[str, Any]], int]:
    rows = []
    for integ in STUDY_INTEGRATORS:
        for h in STUDY_STEPS_S:
            for deg in thresholds_deg:
                rad = math.radians(deg)
                spec = _Spec("dual_euler", integ, h, {"switch_to_reversed_rad": rad, "switch_to_ordinary_rad": rad},
                             "switchover")
                rec, _ = _evaluate(spec, duration_s, ref)
                rows.append({
                    "threshold_deg": deg, "integrator": integ, "step_s": h, "status": rec["status"],
                    "message": rec["message"],
                    "max_attitude_error_rad": rec["max_error_rad"]["attitude"] if rec["max_error_rad"] else None,
                    "max_error_rad": rec["max_error_rad"], "final_error_rad": rec["final_error_rad"],
                    "n_failures": rec["n_failures"], "n_switches": rec.get("n_switches"),
                })
                done += 1
                if progress:
                    progress(done, total, "switch-over study")
    return rows, done


def _find(runs: list[dict[str, Any]], method: str, integrator: str, step_s: float, group: str = "study_matrix") -> dict[str, Any]:
    for r in runs:
        if r["method"] == method and r["integrator"] == integrator and r["step_s"] == step_s and r["group"] == group:
            return r
    raise KeyError((method, integrator, step_s, group))


def _att(r: dict[str, Any]) -> float:
    """Max attitude error of a run (inf when the run produced none, so comparisons stay honest)."""
    m = r.get("max_error_rad")
    v = None if not m else m.get("attitude")
    return math.inf if v is None else float(v)


def _growth(series: dict[str, np.ndarray] | None) -> float | None:
    """Error growth: max attitude error over the second half / over the first half of the run."""
    if series is None:
        return None
    t, e = series["t"], series["attitude"]
    half = t[-1] / 2.0
    a = e[(t > 0) & (t <= half)]
    b = e[t > half]
    if a.size == 0 or b.size == 0 or a.max() == 0:
        return None
    return float(b.max() / a.max())


def _claims(runs: list[dict[str, Any]], series: dict[str, dict[str, np.ndarray]], table1: dict[str, Any],
            switch_rows: list[dict[str, Any]], duration_s: float, ref_max_pitch: float) -> list[dict[str, Any]]:
    """Evaluate each conclusion of the study with criteria fixed in advance (see each ``criterion``)."""
    claims: list[dict[str, Any]] = []
    M = STUDY_METHODS

    def errs(integ: str, h: float) -> dict[str, float]:
        return {m: _att(_find(runs, m, integ, h)) for m in M}

    def fmt(d: dict[str, float]) -> str:
        return ", ".join(f"{k} {v:.3g}" for k, v in d.items())

    # 1. dual Euler most accurate
    per = {}
    for integ in STUDY_INTEGRATORS:
        for h in STUDY_STEPS_S:
            e = errs(integ, h)
            pitch = {m: (_find(runs, m, integ, h)["max_error_rad"] or {}).get("pitch") for m in M}
            eul = {m: max((_find(runs, m, integ, h)["max_error_rad"] or {}).get(a) or math.inf for a in _ANGLES) for m in M}
            per[f"{integ}/h={h:g}"] = {"max_attitude_error_rad": e,
                                       "dual_euler_smallest": bool(e["dual_euler"] < min(e["quaternion"], e["dcm"])),
                                       "max_pitch_error_rad": pitch, "max_euler_error_rad": eul,
                                       "dual_euler_smallest_by_euler_errors":
                                           bool(eul["dual_euler"] < min(eul["quaternion"], eul["dcm"]))}
    ok = all(v["dual_euler_smallest"] for v in per.values())
    euler_start = {}
    for h in STUDY_STEPS_S:
        e = {}
        for m in M:
            r = next((r for r in runs if r["group"] == "variant" and r["method"] == m and r["integrator"] == "ab2"
                      and r["step_s"] == h and r["options"].get("startup") == "euler"), None)
            if r is not None:
                e[m] = _att(r)
        if len(e) == len(M):
            euler_start[f"ab2/h={h:g}"] = {"max_attitude_error_rad": e, "ranking": sorted(M, key=lambda m: e[m])}
    claims.append({
        "id": "dual_euler_most_accurate",
        "claim": "The dual Euler method is the most accurate of the three methods.",
        "criterion": "max attitude error of dual_euler < quaternion and < dcm in all four study configurations "
                     "(AB-2, RK-4 x h = 0.01, 0.05 s)",
        "reproduced": ok,
        "evidence": "max attitude error: " + "; ".join(f"{k}: {fmt(v['max_attitude_error_rad'])} rad" for k, v in per.items())
                    + ". By max Euler-angle error (the study's plotted metric) dual Euler is smallest in: "
                    + (", ".join(k for k, v in per.items() if v["dual_euler_smallest_by_euler_errors"]) or "none")
                    + (". With an Euler start-up for AB-2 (instead of RK-4) the ranking is: "
                       + "; ".join(f"{k}: {' < '.join(v['ranking'])}" for k, v in euler_start.items()) if euler_start else ""),
        "evidence_data": {**per, "ab2_euler_startup": euler_start},
    })

    # 2. DCM fails at h = 0.05 near theta = -pi/2 (t ~ 6 s) with AB-2, not with RK-4
    ab = _find(runs, "dcm", "ab2", 0.05)
    rk = _find(runs, "dcm", "rk4", 0.05)
    ser = series.get(ab["id"])
    ev = []
    for f in ab["failures"]:
        tf = f["time_s"]
        th = None
        if ser is not None and tf is not None:
            i = int(np.argmin(np.abs(ser["t"] - tf)))
            th = float(ser["pitch_ref"][i])
        ev.append({"time_s": tf, "reason": f["reason"], "reference_pitch_rad": th,
                   "matlab_zero_pitch_error_rad": None if th is None else abs(th)})
    near = [e for e in ev if e["time_s"] is not None and 5.0 <= e["time_s"] <= 7.0
            and e["reference_pitch_rad"] is not None and abs(e["reference_pitch_rad"] + math.pi / 2) < 0.2]
    testable = duration_s >= 7.0
    ok2 = bool(testable and near and rk["n_failures"] == 0)
    # evidence only (the verdict is on the study's configuration): the same test for the
    # other orthogonalization options, as the study's own implementation of eq. (5) is unknown
    variants = {}
    for r in runs:
        if r["method"] == "dcm" and r["group"] == "variant" and r["step_s"] == 0.05:
            key = f"orthogonalize={r['options'].get('orthogonalize')}/{r['integrator']}"
            vs = series.get(r["id"])
            fl = []
            for f in r["failures"][:3]:
                item = {"time_s": f["time_s"], "reason": f["reason"][:90]}
                if vs is not None and f["time_s"] is not None and "a13" in f["reason"]:
                    th = float(vs["pitch_ref"][int(np.argmin(np.abs(vs["t"] - f["time_s"])))])
                    # what MATLAB's "assign 0 when asin fails" would have shown as the pitch error
                    item.update(reference_pitch_rad=th, matlab_zero_pitch_error_rad=abs(th))
                fl.append(item)
            variants[key] = {"status": r["status"], "failures": fl}
    asin_variants = sorted(k for k, v in variants.items() if any("a13" in f["reason"] for f in v["failures"])
                           and v["status"] == "ok")
    claims.append({
        "id": "dcm_fails_large_step_ab2",
        "claim": "With h = 0.05 s and AB-2 the direction-cosine method fails to compute theta = asin(-a13) "
                 "(|a13| > 1) around t = 6 s, where theta = -pi/2; RK-4 does not violate the limit.",
        "criterion": "dcm/ab2/h=0.05 records >= 1 asin failure event with 5 <= t <= 7 s and reference pitch within "
                     "0.2 rad of -pi/2, and dcm/rk4/h=0.05 records none (needs a horizon >= 7 s)",
        "reproduced": ok2,
        "testable": testable,
        "evidence": (f"AB-2: {ab['n_failures']} failure event(s)"
                     + ((" at t = " + ", ".join(f"{e['time_s']:.2f}" for e in ev[:6]) + " s") if ev else "")
                     + (f" (reference pitch {ev[0]['reference_pitch_rad']:.3f} rad at the first)" if ev and ev[0]['reference_pitch_rad'] is not None else "")
                     + f"; RK-4: {rk['n_failures']} failure event(s); max attitude error AB-2 {_att(ab):.3g} rad, "
                       f"RK-4 {_att(rk):.3g} rad" + ("" if testable else f"; horizon {duration_s:g} s too short")
                     + ("; asin failures (|a13| > 1) with other orthogonalizations at h=0.05: "
                        + ", ".join(f"{k} at t = {variants[k]['failures'][0]['time_s']:.2f} s"
                                    + (f" (reference pitch {variants[k]['failures'][0]['reference_pitch_rad']:.3f} rad; "
                                       f"MATLAB's zero would show a {variants[k]['failures'][0]['matlab_zero_pitch_error_rad']:.2f} rad "
                                       "pitch error)" if "reference_pitch_rad" in variants[k]["failures"][0] else "")
                                    for k in asin_variants)
                        if asin_variants else "")),
        "evidence_data": {"ab2_failures": ev, "rk4_failures": rk["failures"], "orthogonalization_variants_h0.05": variants,
                          "ab2_norm_error_max": ab["norm_error_max"], "rk4_norm_error_max": rk["norm_error_max"],
                          "ab2_max_error_rad": ab["max_error_rad"], "rk4_max_error_rad": rk["max_error_rad"]},
    })

    # 3. dual Euler and DCM more accurate than quaternion at the small step
    e01 = errs("ab2", 0.01)
    ok3 = bool(e01["quaternion"] > max(e01["dual_euler"], e01["dcm"]))
    e01r = errs("rk4", 0.01)
    claims.append({
        "id": "quaternion_least_accurate_small_step",
        "claim": "With the small step (h = 0.01 s) the dual Euler and direction-cosine methods are more accurate "
                 "than the quaternion method.",
        "criterion": "AB-2, h = 0.01 s: max attitude error of quaternion > dual_euler and > dcm (RK-4 reported)",
        "reproduced": ok3,
        "evidence": f"AB-2 h=0.01: {fmt(e01)} rad; RK-4 h=0.01: {fmt(e01r)} rad",
        "evidence_data": {"ab2": e01, "rk4": e01r},
    })

    # 4. quaternion errors diverge with the small step
    g = {m: _growth(series.get(_find(runs, m, "ab2", 0.01)["id"])) for m in M}
    qn = _find(runs, "quaternion", "ab2", 0.01)["norm_error_max"]
    gq = g["quaternion"]
    ok4 = bool(gq is not None and gq > 2.0)
    claims.append({
        "id": "quaternion_errors_diverge",
        "claim": "The quaternion method's numerical errors diverge (grow) with the small step h = 0.01 s.",
        "criterion": "AB-2, h = 0.01 s: the quaternion's max attitude error over the second half of the horizon "
                     "exceeds twice that over the first half (growth factor > 2)",
        "reproduced": ok4,
        "evidence": "growth factor (2nd half / 1st half max attitude error): "
                    + ", ".join(f"{m} {v:.3g}" if v is not None else f"{m} n/a" for m, v in g.items())
                    + (f"; quaternion max | |q|-1 | = {qn['quaternion_norm']:.3g}"
                       if qn and qn.get("quaternion_norm") is not None else ""),
        "evidence_data": {"growth_factor": g, "quaternion_norm_error_max": qn},
    })

    # 5. dual Euler more robust in step size
    e05 = errs("ab2", 0.05)
    ratio = {m: (e05[m] / e01[m] if e01[m] > 0 and math.isfinite(e05[m]) else None) for m in M}
    de = _find(runs, "dual_euler", "ab2", 0.05)
    ok5 = bool(e05["dual_euler"] < min(e05["quaternion"], e05["dcm"]) and de["n_failures"] == 0)
    claims.append({
        "id": "dual_euler_robust_in_step",
        "claim": "The dual Euler method is more robust in step size than the quaternion and direction-cosine methods.",
        "criterion": "AB-2, h = 0.05 s: dual_euler has no failure event and the smallest max attitude error "
                     "(error ratio h=0.05 / h=0.01 reported)",
        "reproduced": ok5,
        "evidence": f"AB-2 h=0.05: {fmt(e05)} rad; ratio h=0.05/h=0.01: "
                    + ", ".join(f"{m} {v:.3g}" if v is not None else f"{m} n/a" for m, v in ratio.items()),
        "evidence_data": {"ab2_h0.05": e05, "ab2_h0.01": e01, "ratio": ratio, "dual_euler_failures": de["n_failures"]},
    })

    # 6. relative cost ordering quaternion < DCM < dual Euler
    ours = table1["ours"]
    okc = {}
    for integ in STUDY_INTEGRATORS:
        c = ours.get(integ, {})
        vals = [c.get(m) for m in ("quaternion", "dcm", "dual_euler")]
        okc[integ] = bool(all(v is not None for v in vals) and vals[0] < vals[1] < vals[2])
    claims.append({
        "id": "relative_cost_ordering",
        "claim": "Computational cost: quaternion < direction cosine < dual Euler (Table 1), for AB-2 and RK-4.",
        "criterion": "our relative cost at h = 0.01 s (compiled kernels via propagate, min over rounds) is ordered "
                     "quaternion < dcm < dual_euler for both AB-2 and RK-4",
        "reproduced": bool(all(okc.values())),
        "evidence": "; ".join(f"{integ.upper()}: " + ", ".join(f"{m} {ours.get(integ, {}).get(m, float('nan')):.2f}"
                                                           for m in ("quaternion", "dcm", "dual_euler"))
                              + " (study: " + ", ".join(f"{m} {STUDY_TABLE1[integ][m]:.2f}" for m in ("quaternion", "dcm", "dual_euler")) + ")"
                              for integ in STUDY_INTEGRATORS),
        "evidence_data": {"ours": ours, "study": STUDY_TABLE1, "ordered": okc},
    })

    # 7. other integrators show similar trends (RK-4 ranks the methods as AB-2 does)
    ranks = {}
    for h in STUDY_STEPS_S:
        for integ in STUDY_INTEGRATORS:
            e = errs(integ, h)
            ranks[f"{integ}/h={h:g}"] = sorted(M, key=lambda m: e[m])
    ok7 = all(ranks[f"rk4/h={h:g}"] == ranks[f"ab2/h={h:g}"] for h in STUDY_STEPS_S)
    claims.append({
        "id": "similar_trends_other_integrators",
        "claim": "Other integration methods (RK-4) show trends similar to AB-2.",
        "criterion": "at each step, RK-4 ranks the three methods by max attitude error in the same order as AB-2",
        "reproduced": bool(ok7),
        "evidence": "; ".join(f"{k}: {' < '.join(v)}" for k, v in ranks.items()),
        "evidence_data": ranks,
    })

    # 8. switch-over angle does not matter much unless close to the singular points
    sw_ev = {}
    ok8 = True
    degr = True
    for integ in STUDY_INTEGRATORS:
        for h in STUDY_STEPS_S:
            rows = [r for r in switch_rows if r["integrator"] == integ and r["step_s"] == h]
            base = next((r["max_attitude_error_rad"] for r in rows if r["threshold_deg"] == 45.0), None)
            far = [r["max_attitude_error_rad"] for r in rows if 30.0 <= r["threshold_deg"] <= 60.0]
            high = [r["max_attitude_error_rad"] for r in rows if r["threshold_deg"] >= 85.0]
            low = [r["max_attitude_error_rad"] for r in rows if r["threshold_deg"] <= 10.0]
            farv = [math.inf if v is None else v for v in far]
            highv = [math.inf if v is None else v for v in high]
            lowv = [math.inf if v is None else v for v in low]
            spread = (max(farv) / min(farv)) if base and farv and min(farv) > 0 else None
            worst_high = (max(highv) / base) if base and highv else None
            worst_low = (max(lowv) / base) if base and lowv else None
            worst_close = max(v for v in (worst_high, worst_low, 0.0) if v is not None)
            ok_here = spread is not None and spread <= 2.0
            ok8 = ok8 and ok_here
            degr = degr and bool(worst_close > 2.0)
            sw_ev[f"{integ}/h={h:g}"] = {"error_at_45deg_rad": base, "spread_30_60deg": spread,
                                         "worst_near_singular_over_45deg": worst_close,
                                         "thresholds_ge_85deg_over_45deg": worst_high,
                                         "thresholds_le_10deg_over_45deg": worst_low,
                                         "n_switches": {r["threshold_deg"]: r.get("n_switches") for r in rows}}
    claims.append({
        "id": "switchover_angle_insensitive",
        "claim": "The switch-over angles do not significantly affect the accuracy unless they are close to the "
                 "singular points.",
        "criterion": "dual_euler max attitude error varies by at most a factor 2 for thresholds 30-60 deg "
                     "(AB-2 and RK-4, both steps); separately reported: whether thresholds <= 10 deg or >= 85 deg "
                     "degrade it by more than 2x the 45-deg value",
        "reproduced": bool(ok8),
        "near_singular_degrades": bool(degr),
        "evidence": "; ".join(f"{k}: 45deg {v['error_at_45deg_rad']:.3g} rad, spread(30-60) "
                              + (f"{v['spread_30_60deg']:.3g}" if v['spread_30_60deg'] is not None else "n/a")
                              + ", >=85deg/45deg "
                              + (f"{v['thresholds_ge_85deg_over_45deg']:.3g}" if v['thresholds_ge_85deg_over_45deg'] is not None else "n/a")
                              + ", <=10deg/45deg "
                              + (f"{v['thresholds_le_10deg_over_45deg']:.3g}" if v['thresholds_le_10deg_over_45deg'] is not None else "n/a")
                              for k, v in sw_ev.items() if v["error_at_45deg_rad"] is not None)
                    + f"; reference max |pitch| = {math.degrees(ref_max_pitch):.1f} deg, so thresholds above it never switch",
        "evidence_data": sw_ev,
    })

    # 9. the suppression mechanism (constraint term) matters for the quaternion method
    try:
        k0 = _find(runs, "quaternion", "ab2", 0.01, "variant")
    except KeyError:
        k0 = None
    if k0 is not None and k0["options"].get("k") != 0.0:
        k0 = next((r for r in runs if r["group"] == "variant" and r["method"] == "quaternion" and r["integrator"] == "ab2"
                   and r["step_s"] == 0.01 and r["options"].get("k") == 0.0), None)
    k10 = _find(runs, "quaternion", "ab2", 0.01)
    if k0 is not None:
        n0 = (k0["norm_error_max"] or {}).get("quaternion_norm")
        n10 = (k10["norm_error_max"] or {}).get("quaternion_norm")
        ok9 = bool(n0 is not None and n10 is not None and n10 < n0)
        claims.append({
            "id": "constraint_suppression_reduces_norm_error",
            "claim": "The quaternion method needs a suppression mechanism for its algebraic constraint error "
                     "(the k*lambda term).",
            "criterion": "AB-2, h = 0.01 s: max | |q|-1 | with k = 10 is smaller than with k = 0 (attitude errors reported)",
            "reproduced": ok9,
            "evidence": f"max | |q|-1 |: k=0 {n0:.3g}, k=10 {n10:.3g}; max attitude error: k=0 {_att(k0):.3g} rad, "
                        f"k=10 {_att(k10):.3g} rad" if n0 is not None and n10 is not None else "norm errors unavailable",
            "evidence_data": {"k0": {"norm": n0, "attitude": _att(k0)}, "k10": {"norm": n10, "attitude": _att(k10)}},
        })
    return claims


def _table1(runs: list[dict[str, Any]]) -> dict[str, Any]:
    ours: dict[str, dict[str, float | None]] = {}
    ns: dict[str, dict[str, float | None]] = {}
    for integ in STUDY_INTEGRATORS:
        ours[integ] = {}
        ns[integ] = {}
        for m in STUDY_METHODS:
            r = _find(runs, m, integ, 0.01)
            ours[integ][m] = r["relative_cost"]
            ns[integ][m] = r["ns_per_step"]
    return {"normalized_to": "quaternion/ab2/h=0.01", "step_s": 0.01, "ours": ours, "ours_ns_per_step": ns,
            "study": STUDY_TABLE1}


def _write_tables(out: Path, table1: dict[str, Any], switch_rows: list[dict[str, Any]], runs: list[dict[str, Any]]) -> list[str]:
    cols = ("quaternion", "dual_euler", "dcm")
    names = {"quaternion": "Quaternion", "dual_euler": "Dual Euler", "dcm": "Direction cosine"}

    def cell(integ: str, m: str) -> str:
        v = table1["ours"][integ][m]
        n = table1["ours_ns_per_step"][integ][m]
        return (f"{v:.2f} ({n:.0f} ns/step)" if v is not None and n is not None else "n/a") + f" / {STUDY_TABLE1[integ][m]:.2f}"

    md = ["Table 1 analogue: relative time consumption at h = 0.01 s, ours / study's (quaternion AB-2 = 1).",
          "Ours: compiled kernels through allattitude.propagate, min over round-robin repeats.", "",
          "| | " + " | ".join(names[c] for c in cols) + " |", "|---|" + "---|" * len(cols)]
    for integ in STUDY_INTEGRATORS:
        md.append(f"| {integ.upper()[:2]}-{integ[2:]} | " + " | ".join(cell(integ, c) for c in cols) + " |")
    (out / "table1.md").write_text("\n".join(md) + "\n", encoding="utf-8")
    rows = "".join("<tr><th>" + integ.upper() + "</th>" + "".join(f"<td>{cell(integ, c)}</td>" for c in cols) + "</tr>"
                   for integ in STUDY_INTEGRATORS)
    html = ("<table><caption>Relative time consumption, h = 0.01 s: ours / study's</caption><tr><th></th>"
            + "".join(f"<th>{names[c]}</th>" for c in cols) + "</tr>" + rows + "</table>")
    (out / "table1.html").write_text(html + "\n", encoding="utf-8")

    sm = ["Switch-over-angle study: dual Euler max attitude error [rad] vs switch-over threshold |theta| (both directions).", "",
          "| threshold [deg] | " + " | ".join(f"{i.upper()} h={h:g}" for i in STUDY_INTEGRATORS for h in STUDY_STEPS_S) + " |",
          "|---|" + "---|" * (len(STUDY_INTEGRATORS) * len(STUDY_STEPS_S))]
    for deg in sorted({r["threshold_deg"] for r in switch_rows}):
        vals = []
        for i in STUDY_INTEGRATORS:
            for h in STUDY_STEPS_S:
                r = next((x for x in switch_rows if x["threshold_deg"] == deg and x["integrator"] == i and x["step_s"] == h), None)
                v = None if r is None else r["max_attitude_error_rad"]
                vals.append("—" if v is None else f"{v:.3g}")
        sm.append(f"| {deg:g} | " + " | ".join(vals) + " |")
    (out / "switchover.md").write_text("\n".join(sm) + "\n", encoding="utf-8")

    with open(out / "runs.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["id", "group", "method", "integrator", "step_s", "options", "status", "max_attitude_rad",
                    "max_pitch_rad", "max_yaw_rad", "max_roll_rad", "final_attitude_rad", "max_position_m",
                    "quat_norm_err", "dcm_orth_err", "n_failures", "ns_per_step", "relative_cost"])
        for r in runs:
            me = r["max_error_rad"] or {}
            fe = r["final_error_rad"] or {}
            ne = r["norm_error_max"] or {}
            pe = r["position_error_m"] or {}
            w.writerow([r["id"], r["group"], r["method"], r["integrator"], r["step_s"], json.dumps(r["options"]),
                        r["status"], me.get("attitude"), me.get("pitch"), me.get("yaw"), me.get("roll"),
                        fe.get("attitude"), pe.get("max"), ne.get("quaternion_norm"), ne.get("dcm_orthogonality"),
                        r["n_failures"], r["ns_per_step"], r["relative_cost"]])
    return ["table1.md", "table1.html", "switchover.md", "runs.csv"]


# Longest horizon run_study accepts [s]: the 0.01 s reference and the per-run series are kept
# in memory, so an absurd horizon would fail by memory exhaustion instead of a clear error.
MAX_DURATION_S = 3600.0


def run_study(out_dir: str | Path, duration_s: float = 10.0, quick: bool = False,
              progress: ProgressFn | None = None) -> dict[str, Any]:
    """Run the 2006 study and write its JSON and tables into ``out_dir`` (figures: the caller draws them).

    The returned result carries ``figure_data`` for
    :func:`allattitude.report.shin2006_figures.draw_study`, which draws the figures and records
    their names in ``shin2006.json`` (the CLI and the report do).

    Parameters
    ----------
    out_dir : str or Path
        Output directory (created if missing; must not be an existing file).
    duration_s : float
        Horizon [s]; the study's is 10 s.  Must be a multiple of 0.05 s.  Shorter horizons are
        for tests: claims that need events after the horizon are reported as not testable.
    quick : bool
        Fewer timing rounds and steps, fewer switch-over thresholds (for tests and quick
        reports); the accuracy runs are the same.
    progress : callable, optional
        ``progress(done, total, label)`` called as work completes (the CLI drives a rich bar).

    Returns
    -------
    dict
        The content written to ``out_dir/shin2006.json``.

    Raises
    ------
    StepSizeError
        ``duration_s`` not positive, not finite, not a multiple of 0.05 s or above
        ``MAX_DURATION_S``.
    InputError
        ``out_dir`` exists and is not a directory, or cannot be created.
    """
    from .._validate import positive_float
    from ..errors import StepSizeError

    t_start = time.perf_counter()
    duration_s = positive_float(duration_s, "duration_s", StepSizeError)
    nbig = duration_s / max(STUDY_STEPS_S)
    if abs(nbig - round(nbig)) > 1e-9 * max(1.0, nbig) or round(nbig) < 1:
        raise StepSizeError(f"duration_s: {duration_s:g} s is not a multiple of the study's step 0.05 s")
    if duration_s > MAX_DURATION_S:  # the reference grid and the stored series grow with it
        raise StepSizeError(f"duration_s: {duration_s:g} s is longer than the study's limit {MAX_DURATION_S:g} s")
    duration_s = round(nbig) * max(STUDY_STEPS_S)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"out_dir: {str(out)!r} exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"out_dir: cannot create {str(out)!r} ({exc.strerror or exc})") from None

    specs = _specs(quick)
    thresholds = SWITCHOVER_DEG if not quick else (10.0, 30.0, 45.0, 60.0, 85.0)
    rounds = 3 if quick else 7
    timing_steps = 10_000 if quick else 100_000
    total = len(specs) + rounds + len(thresholds) * len(STUDY_INTEGRATORS) * len(STUDY_STEPS_S) + 2
    done = 0

    # reference on the finest grid that contains every step used (0.01 divides 0.05)
    t0 = time.perf_counter()
    ref = _reference(duration_s, min(STUDY_STEPS_S))
    ref_seconds = time.perf_counter() - t0
    done += 1
    if progress:
        progress(done, total, "reference")

    ref.info["position_quadrature_floor_m"] = _position_floor(ref)

    runs: list[dict[str, Any]] = []
    series: dict[str, dict[str, np.ndarray]] = {}
    for s in specs:
        rec, ser = _evaluate(s, duration_s, ref)
        runs.append(rec)
        if ser is not None:
            series[s.id] = ser
        done += 1
        if progress:
            progress(done, total, f"accuracy: {s.id}")

    timed, done = _time_specs([s for s, r in zip(specs, runs) if r["status"] in ("ok", "stopped")],
                              timing_steps, rounds, progress, done, total)
    base = timed.get(_run_id("quaternion", "ab2", 0.01, STUDY_OPTIONS["quaternion"], "study_matrix"))
    for r in runs:
        tm = timed.get(r["id"])
        if tm:
            r["ns_per_step"] = tm["ns_per_step"]
            r["ns_per_step_median"] = tm["ns_per_step_median"]
            r["timing_steps"] = tm["timing_steps"]
            r["relative_cost"] = tm["ns_per_step"] / base["ns_per_step"] if base else None
            if tm["timing_steps"] < timing_steps:
                r["timing_note"] = (f"the timed run stopped after {tm['timing_steps']} of {timing_steps} steps "
                                    "(singularity or divergence); short runs are dominated by the per-call cost")

    switch_rows, done = _switchover(duration_s, ref, progress, done, total, thresholds)

    # RK-4 "assumed exact" reference of the study vs ours: how far is a fine RK-4 solution?
    rk_ref_check = None
    try:
        rk = _propagate(duration_s, 0.001, "quaternion", "rk4", {"k": 0.0})
        qr, _, _ = ref.on(np.asarray(rk.t)[::10], 0.01)
        rk_ref_check = {"method": "quaternion", "integrator": "rk4", "step_s": 0.001, "k": 0.0,
                        "max_attitude_error_vs_ours_rad": _f(_attitude_error(np.asarray(rk.quat)[::10], qr).max())}
    except AllAttitudeError as exc:  # pragma: no cover - reported, not fatal
        rk_ref_check = {"error": str(exc)}
    done += 1
    if progress:
        progress(done, total, "reference check")

    table1 = _table1(runs)
    claims = _claims(runs, series, table1, switch_rows, duration_s, float(np.max(np.abs(ref.euler[:, 1]))))

    tables = _write_tables(out, table1, switch_rows, runs)

    import numba
    import scipy

    result = {
        "study": "shin2006",
        "title": "A Comparison Study of Real-Time Solution to All-Attitude Angles of an Aircraft (Shin, Lee & Yoon, 2006)",
        "config": {
            "duration_s": duration_s, "quick": bool(quick), "profile": "shin2006: P = (pi/4) sin(pi t), Q = pi, R = -P [rad/s]",
            "initial_attitude": "level (q0 = identity)", "study_methods": list(STUDY_METHODS),
            "study_integrators": list(STUDY_INTEGRATORS), "study_steps_s": list(STUDY_STEPS_S),
            "study_options": STUDY_OPTIONS, "timing_steps": timing_steps, "timing_rounds": rounds,
            "switchover_thresholds_deg": list(thresholds),
        },
        "reference": {
            "ours": {**ref.info, "grid_step_s": min(STUDY_STEPS_S),
                     "seconds": ref_seconds},
            "study": "RK-4 solution 'assumed to be exact' (step size not stated in the paper)",
            "rk4_h0.001_vs_ours": rk_ref_check,
        },
        "runs": runs,
        "table1": table1,
        "switchover": switch_rows,
        "claims": claims,
        "files": {"figures": [], "tables": tables},  # figures: drawn by report.shin2006_figures.draw_study
        "notes": [
            "Errors are judged by the attitude error angle (rotation angle between computed and reference attitude); "
            "Euler-angle errors are wrapped to (-pi, pi] and blow up near theta = +-pi/2 even when the attitude is right.",
            "The study's DCM pitch 'errors' near t = 6 s come from MATLAB assigning 0 when asin(-a13) fails (|a13| > 1); "
            "we record failure events (time, reason) and report the would-be MATLAB error as evidence only.",
            "The study used an RK-4 solution 'assumed exact' as reference; ours is the library's DOP853 reference "
            "(see 'reference'); the RK-4 h = 0.001 s solution's distance from it is reported.",
            "Timings: every configuration is timed through allattitude.propagate (compiled kernels) over "
            f"{timing_steps} steps, round-robin over {rounds} rounds, minimum kept; ns_per_step_median shows the noise.",
            "Position errors: the propagator integrates position on its output grid after the run; "
            "reference.ours.position_quadrature_floor_m is the error that quadrature alone gives with the exact "
            "attitude at each step (position errors near it carry no information about the method).",
            "Claim criteria are fixed in the code (each claim's 'criterion'); no parameter was tuned to make a claim hold.",
        ],
        "machine": {"platform": platform.platform(), "processor": platform.processor() or platform.machine(),
                    "python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
                    "numba": numba.__version__},
        "seconds": None,
    }
    result["seconds"] = time.perf_counter() - t_start
    result = _jsonable(result)
    validate_result(result)
    write_result(out, result)
    # the data the figures need (not in the JSON): allattitude.report.shin2006_figures.draw_study draws them
    result["figure_data"] = {"series": series, "runs": runs, "switch_rows": switch_rows,
                             "methods": STUDY_METHODS, "steps_s": STUDY_STEPS_S}
    return result


def write_result(out: Path, result: dict[str, Any]) -> Path:
    """Write ``out/shin2006.json`` (every key of ``result`` but the figure data)."""
    path = Path(out) / "shin2006.json"
    data = {k: v for k, v in result.items() if k != "figure_data"}
    path.write_text(json.dumps(data, indent=1, allow_nan=False) + "\n", encoding="utf-8")
    return path


# --------------------------------------------------------------------------- schema check


def validate_result(res: dict[str, Any]) -> None:
    """Check the structure of a study result (required keys, types, finite numbers, claims).

    Raises
    ------
    AllAttitudeError
        Naming the first offending key.
    """

    def bad(msg: str) -> None:
        raise AllAttitudeError(f"shin2006.json: {msg}")

    def num(v: Any, where: str, *, allow_none: bool = False) -> None:
        if v is None and allow_none:
            return
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            bad(f"{where}: expected a finite number, got {v!r}")

    for key in ("study", "config", "reference", "runs", "table1", "switchover", "claims", "files", "notes"):
        if key not in res:
            bad(f"missing key {key!r}")
    if not isinstance(res["runs"], list) or not res["runs"]:
        bad("runs: expected a non-empty list")
    req = ("method", "integrator", "step_s", "options", "status", "max_error_rad", "final_error_rad", "norm_error_max",
           "failures", "ns_per_step", "relative_cost", "position_error_m")
    for i, r in enumerate(res["runs"]):
        w = f"runs[{i}] ({r.get('id')})"
        for k in req:
            if k not in r:
                bad(f"{w}: missing key {k!r}")
        if not isinstance(r["method"], str) or not isinstance(r["integrator"], str) or not isinstance(r["options"], dict):
            bad(f"{w}: method/integrator must be str and options a dict")
        num(r["step_s"], f"{w}.step_s")
        if r["status"] not in ("ok", "stopped", "refused", "error"):
            bad(f"{w}.status: unexpected {r['status']!r}")
        if not isinstance(r["failures"], list):
            bad(f"{w}.failures: expected a list")
        for j, f in enumerate(r["failures"]):
            if not isinstance(f, dict) or "time_s" not in f or "reason" not in f:
                bad(f"{w}.failures[{j}]: expected {{time_s, reason}}")
            num(f["time_s"], f"{w}.failures[{j}].time_s")
        if r["status"] in ("ok", "stopped"):
            for blk in ("max_error_rad", "final_error_rad"):
                d = r[blk]
                if not isinstance(d, dict):
                    bad(f"{w}.{blk}: expected a dict")
                for k in ("attitude", "pitch", "yaw", "roll"):
                    num(d.get(k), f"{w}.{blk}.{k}")
            num(r["ns_per_step"], f"{w}.ns_per_step")
            num(r["relative_cost"], f"{w}.relative_cost")
            if r["ns_per_step"] <= 0 or r["relative_cost"] <= 0:
                bad(f"{w}: ns_per_step and relative_cost must be > 0")
            pe = r["position_error_m"]
            if pe is not None:
                num(pe.get("max"), f"{w}.position_error_m.max")
            ne = r["norm_error_max"]
            if not isinstance(ne, dict):
                bad(f"{w}.norm_error_max: expected a dict")
            for k, v in ne.items():
                num(v, f"{w}.norm_error_max.{k}", allow_none=True)
            if r["method"] == "quaternion" and ne.get("quaternion_norm") is None:
                bad(f"{w}.norm_error_max.quaternion_norm missing for a quaternion run")
    t1 = res["table1"]
    for integ in STUDY_INTEGRATORS:
        for m in STUDY_METHODS:
            num(t1["ours"][integ][m], f"table1.ours.{integ}.{m}")
            num(t1["study"][integ][m], f"table1.study.{integ}.{m}")
    if not isinstance(res["claims"], list) or not res["claims"]:
        bad("claims: expected a non-empty list")
    for i, c in enumerate(res["claims"]):
        for k in ("id", "claim", "criterion", "reproduced", "evidence", "evidence_data"):
            if k not in c:
                bad(f"claims[{i}]: missing key {k!r}")
        if not isinstance(c["reproduced"], bool):
            bad(f"claims[{i}].reproduced: expected true/false, got {c['reproduced']!r}")
        if not isinstance(c["evidence"], str) or not c["evidence"]:
            bad(f"claims[{i}].evidence: expected a non-empty string")
    for i, s in enumerate(res["switchover"]):
        num(s.get("threshold_deg"), f"switchover[{i}].threshold_deg")
        num(s.get("max_attitude_error_rad"), f"switchover[{i}].max_attitude_error_rad", allow_none=s.get("status") not in ("ok",))
