"""The study's runs: the configurations, one accuracy run each, the round-robin timing, the
switch-over-angle sweep and Table 1 read from the runs."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...errors import AllAttitudeError, InputError
from .._timing import time_call
from ._util import _attitude_error, _f, _wrap
from .config import (
    _ANGLES,
    _EULER_COL,
    ALL_METHODS,
    CLASSICAL_INTEGRATORS,
    GEOMETRIC_INTEGRATORS,
    STUDY_INTEGRATORS,
    STUDY_METHODS,
    STUDY_OPTIONS,
    STUDY_STEPS_S,
    STUDY_TABLE1,
    VARIANTS,
    ProgressFn,
)
from .reference import _Reference


def _run_id(method: str, integrator: str, step_s: float, options: dict[str, Any], group: str) -> str:
    extra = ""
    if group == "variant":
        extra = "[" + ",".join(f"{k}={v}" for k, v in sorted(options.items())) + "]"
    return f"{method}{extra}/{integrator}/h={step_s:g}"


def _propagate(duration_s: float, step_s: float, method: str, integrator: str, options: dict[str, Any]):
    from ... import propagate

    return propagate("shin2006", duration_s, step_s, method=method, integrator=integrator, **options)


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
    fns: dict[str, Callable[[], Any]] = {}
    nsteps: dict[str, int] = {}
    for s in specs:
        def make(s: _Spec = s) -> Callable[[], Any]:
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
