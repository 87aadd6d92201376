"""The benchmark suite (issue 4): single-trajectory cost, C baseline, SciPy peer, batch
throughput, work–precision, compile/cache start-up.

Every timing is the minimum over repeats (the median is kept too, to show the noise of a
shared machine), measured in the same run as the C baseline; ratios are "ours / C" (lower
is faster) unless said otherwise.  Targets (issue 4) are measured and reported, never
asserted.

Usage (from the repository root)::

    python -m benchmarks            # full run, writes benchmarks/results/*.json + PNG
    python -m benchmarks --quick    # smoke run, writes benchmarks/_build/results-quick/
    python -m benchmarks --only single --only scipy
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import textwrap
import time
import warnings
from pathlib import Path
from typing import Any, Callable

import numpy as np

from allattitude._jsonutil import to_jsonable

from . import _cbaseline
from . import attitude_kernel as _attitude_kernel
from . import flight as _flight
from . import optimize as _optimize
from . import shooting as _shooting
from . import sweep as _sweep

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SECTIONS = ("baseline", "single", "scipy", "batch", "work_precision", "startup", "flight", "optimize", "sweep", "shooting", "attitude_kernel")

#: the 2006 study's options, used for every method (k = 10, cofactor, switch at pi/4)
STUDY_OPTIONS: dict[str, dict[str, Any]] = {
    "quaternion": {"k": 10.0},
    "dcm": {"orthogonalize": "cofactor"},
    "dual_euler": {"switch_to_reversed_rad": math.pi / 4, "switch_to_ordinary_rad": math.pi / 4},
    "euler321": {},
}

TARGETS = {
    "quaternion_rk4_vs_c": 1.3,
    "others_vs_c": 3.0,
    "batch_all_cores_vs_c": 0.65,
    "dop853_speedup_min": 100.0,
    "cache_hit_startup_s": 5.0,
}


# --------------------------------------------------------------------------- utilities


def _json_default(o: Any) -> Any:
    if isinstance(o, (np.floating,)):
        v = float(o)
        return v if math.isfinite(v) else None
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, tuple):
        return list(o)
    raise TypeError(type(o))


def _write(out: Path, name: str, data: Any) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    p = out / f"{name}.json"
    p.write_text(json.dumps(to_jsonable(data), indent=1, allow_nan=False, default=_json_default) + "\n", encoding="utf-8")
    return p


def _machine() -> dict[str, Any]:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba
    import scipy

    try:
        load = os.getloadavg()
    except OSError:  # pragma: no cover
        load = None
    return {
        "cpu": cpu, "logical_cores": os.cpu_count(), "platform": platform.platform(),
        "python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
        "numba": numba.__version__, "numba_threads_default": numba.config.NUMBA_NUM_THREADS,
        "compiler": _cbaseline.compiler_version(), "load_average_at_start": load,
        "date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


def _min_time(fn: Callable[[], object], repeats: int, min_seconds: float = 0.0) -> tuple[float, float]:
    """(min, median) seconds per call of ``fn`` over ``repeats`` (after one warm-up call)."""
    from allattitude.studies._timing import time_call

    tm = time_call(fn, repeats=repeats, min_seconds=min_seconds, warmup=True)
    return tm.min_s, tm.median_s


def _pairs() -> list[tuple[str, str]]:
    from allattitude.attitude import available_pairs

    return available_pairs()


def _propagate(duration: float, step: float, method: str, integrator: str, **extra: Any):
    from allattitude import propagate

    opts = dict(STUDY_OPTIONS[method])
    opts.update(extra)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return propagate("shin2006", duration, step, method=method, integrator=integrator, **opts)


def _ref_quat(t: np.ndarray) -> np.ndarray:
    from allattitude.attitude.reference import reference_quat

    return reference_quat(t, rates="shin2006", duration=float(t[-1]))


def _att_err(q: np.ndarray, qref: np.ndarray) -> np.ndarray:
    from allattitude.rotation import attitude_error

    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.asarray(attitude_error(q, qref))


# --------------------------------------------------------------------------- sections


def bench_baseline(cfg: dict[str, Any]) -> dict[str, Any]:
    """Build and time the C baseline; cross-check its final quaternion against ours."""
    exe = _cbaseline.build()
    res = _cbaseline.run(exe, cfg["nsteps"], 0.01, cfg["c_repeats"])
    tr = _propagate(cfg["nsteps"] * 0.01, 0.01, "quaternion", "rk4", k=0.0, renormalize="every_step")
    q_ours = np.asarray(tr.quat[-1])
    q_c = np.asarray(res["final_quat"])
    res["final_quat_vs_propagate_rk4_renormalized_rad"] = float(_att_err(q_ours[None], q_c[None])[0])
    return res


def bench_single(cfg: dict[str, Any], c_ns: float) -> dict[str, Any]:
    """ns/step of every method x integrator through the public propagate (h = 0.01 s)."""
    n = cfg["nsteps"]
    h = 0.01
    configs: list[tuple[str, str, str, dict[str, Any]]] = [(m, i, f"{m}/{i}", {}) for m, i in _pairs()]
    configs.insert(0, ("quaternion", "rk4", "quaternion/rk4 [k=0, renormalize=every_step] (= C baseline's algorithm)",
                       {"k": 0.0, "renormalize": "every_step"}))
    fns = {}
    steps = {}
    for m, i, label, extra in configs:
        def fn(m: str = m, i: str = i, extra: dict = extra) -> object:
            return _propagate(n * h, h, m, i, **extra)

        tr = fn()  # compile / load from cache
        fns[label] = fn
        steps[label] = int(np.asarray(tr.t).size - 1)
    # round-robin so slow drifts of the shared machine hit every configuration alike
    samples: dict[str, list[float]] = {k: [] for k in fns}
    from allattitude.studies._timing import time_call

    # the C baseline runs inside the same round-robin, so it sees the same machine load
    exe = _cbaseline.build()
    c_rounds = []
    for _ in range(cfg["rounds"]):
        c_rounds.append(_cbaseline.run(exe, n, h, 3)["ns_per_step_min"])
        for k, fn in fns.items():
            samples[k].append(time_call(fn, repeats=1, min_seconds=cfg["min_seconds"], warmup=False).min_s)
    c_ns = min(c_ns, min(c_rounds))  # the C figure least disturbed by the shared machine
    rows = []
    for (m, i, label, extra) in configs:
        v = samples[label]
        ns = 1e9 * min(v) / steps[label]
        rows.append({"label": label, "method": m, "integrator": i, "options": {**STUDY_OPTIONS[m], **extra},
                     "steps_timed": steps[label], "completed": steps[label] == n,
                     "ns_per_step": ns, "ns_per_step_median": 1e9 * float(np.median(v)) / steps[label],
                     "ratio_to_c": ns / c_ns})
    return {"step_s": h, "nsteps": n, "rounds": cfg["rounds"], "c_ns_per_step": c_ns,
            "c_ns_per_step_per_round": c_rounds, "rows": rows}


def _solve_ivp_error(method: str, rtol: float, t: np.ndarray, qref: np.ndarray) -> tuple[float, int]:
    from scipy.integrate import solve_ivp

    from allattitude.attitude.rates import shin2006

    f = _quat_rhs(shin2006())
    sol = solve_ivp(f, (0.0, float(t[-1])), np.array([1.0, 0.0, 0.0, 0.0]), method=method, t_eval=t,
                    rtol=rtol, atol=rtol)
    return float(_att_err(sol.y.T, qref).max()), int(sol.nfev)


def _quat_rhs(prof: Any) -> Callable[[float, np.ndarray], np.ndarray]:
    """q' = ½ q ⊗ (0, ω(t)) as a plain NumPy right-hand side (the peer's fair input)."""
    a, om, q0r = prof.params

    def f(t: float, q: np.ndarray) -> np.ndarray:
        p = a * math.sin(om * t)
        qq = q0r
        r = -p
        return np.array([
            -0.5 * (q[1] * p + q[2] * qq + q[3] * r),
            0.5 * (q[0] * p + q[2] * r - q[3] * qq),
            0.5 * (q[0] * qq + q[3] * p - q[1] * r),
            0.5 * (q[0] * r + q[1] * qq - q[2] * p),
        ])

    return f


def bench_scipy(cfg: dict[str, Any], c_ns: float) -> dict[str, Any]:
    """solve_ivp RK45 / DOP853 at the tolerance that matches our RK-4 (h = 0.01 s) accuracy."""
    from scipy.integrate import solve_ivp

    from allattitude.attitude.rates import shin2006

    T, h = cfg["scipy_horizon_s"], 0.01
    n = int(round(T / h))
    t = np.arange(n + 1) * h
    qref = _ref_quat(t)
    ours = {}
    for label, extra in (("quaternion/rk4 (k=10)", {}), ("quaternion/rk4 [k=0, renormalize=every_step]",
                                                         {"k": 0.0, "renormalize": "every_step"})):
        tr = _propagate(T, h, "quaternion", "rk4", **extra)
        err = float(_att_err(np.asarray(tr.quat), qref).max())
        tmin, tmed = _min_time(lambda extra=extra: _propagate(T, h, "quaternion", "rk4", **extra), cfg["rounds"], 0.05)
        ours[label] = {"max_attitude_error_rad": err, "seconds": tmin, "seconds_median": tmed}
    target = ours["quaternion/rk4 (k=10)"]["max_attitude_error_rad"]
    f = _quat_rhs(shin2006())
    out = {"horizon_s": T, "ours": ours, "target_error_rad": target, "peers": {}}
    for method in ("RK45", "DOP853"):
        # scan rtol (= atol) down in half decades, then bisect (log scale) between the last
        # tolerance that missed the target and the first that met it: the loosest that matches
        scan = []
        lo, hi = None, None  # hi: too loose (error > target); lo: good enough
        for e in np.arange(-3.0, -13.01, -0.5):
            rtol = 10.0 ** e
            err, nfev = _solve_ivp_error(method, rtol, t, qref)
            scan.append({"rtol": rtol, "max_attitude_error_rad": err, "nfev": nfev})
            if err <= target:
                lo = e
                break
            hi = e
        if lo is None:
            out["peers"][method] = {"scan": scan, "matched": False}
            continue
        if hi is not None:
            for _ in range(cfg["bisect_iters"]):
                mid = 0.5 * (lo + hi)
                err, nfev = _solve_ivp_error(method, 10.0 ** mid, t, qref)
                scan.append({"rtol": 10.0 ** mid, "max_attitude_error_rad": err, "nfev": nfev})
                if err <= target:
                    lo = mid
                else:
                    hi = mid
        rtol = 10.0 ** lo
        err, nfev = _solve_ivp_error(method, rtol, t, qref)

        def run(rtol: float = rtol, method: str = method) -> object:
            return solve_ivp(f, (0.0, T), np.array([1.0, 0.0, 0.0, 0.0]), method=method, t_eval=t, rtol=rtol, atol=rtol)

        tmin, tmed = _min_time(run, max(2, cfg["rounds"] // 2))
        base = ours["quaternion/rk4 (k=10)"]["seconds"]
        out["peers"][method] = {"matched": True, "rtol": rtol, "atol": rtol, "max_attitude_error_rad": err, "nfev": nfev,
                                "seconds": tmin, "seconds_median": tmed, "slowdown_vs_ours": tmin / base,
                                "ns_per_output_step": 1e9 * tmin / n, "ratio_to_c_per_step": 1e9 * tmin / n / c_ns,
                                "scan": scan}
    return out


def bench_batch(cfg: dict[str, Any], c_ns: float) -> dict[str, Any]:
    """Trajectory-steps per second of propagate_batch (quaternion RK-4) on 1 and on all cores."""
    import numba

    from allattitude import propagate_batch

    h = 0.01
    all_threads = int(numba.config.NUMBA_NUM_THREADS)
    rng = np.random.default_rng(2006)
    rows = []
    for N in cfg["batch_sizes"]:
        # at most batch_horizon_s, and at most ~batch_budget trajectory-steps per call
        n = max(10, min(int(round(cfg["batch_horizon_s"] / h)), cfg["batch_budget"] // N))
        T = n * h
        q0 = rng.normal(size=(N, 4))
        q0 /= np.linalg.norm(q0, axis=1, keepdims=True)
        res = {"N": N, "steps": n, "horizon_s": T, "trajectory_steps": N * n}
        def fn(T: float = T, q0: np.ndarray = q0) -> object:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                return propagate_batch("shin2006", T, h, q0, method="quaternion", integrator="rk4", keep="final",
                                       **STUDY_OPTIONS["quaternion"])

        configs = (("1_core", 1), ("all_cores", all_threads))
        times: dict[str, list[float]] = {lab: [] for lab, _ in configs}
        try:
            for _, threads in configs:  # warm-up (thread pool start, first touch)
                numba.set_num_threads(threads)
                fn()
            # interleaved: 1 thread, all threads, 1 thread, ... so both see the same machine load
            for _ in range(cfg["batch_repeats"]):
                for lab, threads in configs:
                    numba.set_num_threads(threads)
                    t0 = time.perf_counter()
                    fn()
                    times[lab].append(time.perf_counter() - t0)
        finally:
            numba.set_num_threads(all_threads)
        for lab, threads in configs:
            tmin, tmed = min(times[lab]), float(np.median(times[lab]))
            ns = 1e9 * tmin / (N * n)
            res[lab] = {"threads": threads, "seconds": tmin, "seconds_median": tmed,
                        "trajectory_steps_per_s": N * n / tmin, "ns_per_trajectory_step": ns, "ratio_to_c": ns / c_ns}
        res["speedup"] = res["1_core"]["seconds"] / res["all_cores"]["seconds"]
        res["scaling_efficiency"] = res["speedup"] / all_threads
        rows.append(res)
    return {"method": "quaternion", "integrator": "rk4", "options": STUDY_OPTIONS["quaternion"], "step_s": h,
            "horizon_s": cfg["batch_horizon_s"], "budget_trajectory_steps": cfg["batch_budget"], "keep": "final", "threads_all": all_threads, "c_ns_per_step": c_ns, "rows": rows}


def bench_work_precision(cfg: dict[str, Any], out: Path) -> dict[str, Any]:
    """Max attitude error vs CPU time per simulated second, every method x integrator, h = 0.1 … 0.001 s."""
    T = cfg["wp_horizon_s"]
    steps = cfg["wp_steps"]
    h_min = min(steps)
    n_fine = int(round(T / h_min))
    t_fine = np.arange(n_fine + 1) * h_min
    qref_fine = _ref_quat(t_fine)
    pairs = [p for p in _pairs() if cfg["wp_integrators"] is None or p[1] in cfg["wp_integrators"]]
    rows = []
    for m, i in pairs:
        for h in steps:
            row: dict[str, Any] = {"method": m, "integrator": i, "step_s": h}
            try:
                tr = _propagate(T, h, m, i)
            except Exception as exc:  # refused (e.g. k*h > 1) or failed: recorded, not hidden
                row.update(status="refused", message=f"{type(exc).__name__}: {exc}")
                rows.append(row)
                continue
            tt = np.asarray(tr.t)
            with np.errstate(all="ignore"):
                q = np.asarray(tr.quat)
                qn = np.linalg.norm(q, axis=1)
            # a diverged (huge but finite) state can give an unusable attitude: cut it off there
            ok = np.isfinite(q).all(axis=1) & np.isfinite(qn) & (qn > 0)
            ok &= np.cumprod(ok).astype(bool)
            idx = np.rint(tt / h_min).astype(int)
            if not ok.all() or tt.size - 1 < int(round(T / h)):
                row["status"] = "stopped"
                row["t_end_s"] = float(tt[ok][-1]) if ok.any() else 0.0
                row["failures"] = [f.reason for f in tr.failures][:3]
            else:
                row["status"] = "ok"
            if ok.any():
                row["max_attitude_error_rad"] = float(_att_err(q[ok], qref_fine[idx[ok]]).max())
            # timed over a longer horizon than the error (same step, same code) so that the
            # fixed per-call cost of propagate (~tens of us) does not hide the per-step cost
            Tt = cfg["wp_timing_horizon_s"]
            tr_t = _propagate(Tt, h, m, i)
            sim_s = (np.asarray(tr_t.t).size - 1) * h  # stopped runs: only the simulated part
            tmin, tmed = _min_time(lambda m=m, i=i, h=h: _propagate(Tt, h, m, i), cfg["wp_repeats"], cfg["min_seconds"])
            row["cpu_s_per_simulated_s"] = tmin / sim_s
            row["cpu_s_per_simulated_s_median"] = tmed / sim_s
            row["timing_horizon_s"] = sim_s
            rows.append(row)
    data = {"horizon_s": T, "steps_s": steps, "options": STUDY_OPTIONS, "rows": rows,
            "timing_horizon_s": cfg["wp_timing_horizon_s"],
            "note": "CPU time = wall time of one public propagate() call over the timing horizon (min over repeats) "
                    "/ simulated seconds (single thread); "
                    "error = max attitude error angle vs the DOP853 reference. 'stopped' runs (euler321 at its "
                    "singularity margin, diverged states) show the error up to where they stopped."}
    _plot_work_precision(data, out / "work_precision.png")
    return data


def _plot_work_precision(data: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    methods = ["quaternion", "dcm", "dual_euler", "euler321"]
    fig, axes = plt.subplots(2, 2, figsize=(12, 9), dpi=100, sharex=True, sharey=True)
    cmap = plt.get_cmap("tab20")
    order = ["euler", "rk2", "heun", "rk4", "ab2", "ab3", "ab4", "ab5", "buss1", "buss2", "rkmk4", "magnus4",
             "local_linearization"]
    integs = [i for i in order if any(r["integrator"] == i for r in data["rows"])]
    integs += sorted({r["integrator"] for r in data["rows"]} - set(integs))
    slots = list(range(0, 20, 2)) + list(range(1, 20, 2))
    color = {i: cmap(slots[k % 20]) for k, i in enumerate(integs)}
    for ax, m in zip(axes.ravel(), methods):
        for i in integs:
            rows = sorted((r for r in data["rows"] if r["method"] == m and r["integrator"] == i
                           and r.get("max_attitude_error_rad") is not None), key=lambda r: r["step_s"])
            if not rows:
                continue
            x = [r["cpu_s_per_simulated_s"] for r in rows]
            y = [max(r["max_attitude_error_rad"], 1e-16) for r in rows]
            ax.loglog(x, y, marker="o", ms=3, lw=1.2, color=color[i], label=i,
                      ls="--" if i in ("buss1", "buss2", "rkmk4", "magnus4", "local_linearization") else "-")
            for r, xx, yy in zip(rows, x, y):
                if r["status"] != "ok":
                    ax.plot([xx], [yy], marker="x", color="k", ms=6)
        ax.set_title(m + ("  (x = stopped early)" if m == "euler321" else ""), fontsize=10)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7, ncol=2)
    for ax in axes[-1]:
        ax.set_xlabel("CPU time per simulated second [s/s]")
    for ax in axes[:, 0]:
        ax.set_ylabel("max attitude error over the horizon [rad]")
    fig.suptitle(f"Work-precision, 2006 study profile, {data['horizon_s']:g} s, steps "
                 f"{max(data['steps_s']):g}…{min(data['steps_s']):g} s", fontsize=11)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


_STARTUP_CHILD = textwrap.dedent(
    """
    import json, sys, time, warnings
    t0 = time.perf_counter()
    import allattitude
    from allattitude import propagate
    from allattitude.attitude import available_pairs
    t_import = time.perf_counter() - t0
    warnings.simplefilter("ignore")
    t1 = time.perf_counter()
    tr = propagate("shin2006", 10.0, 0.01, method="quaternion", integrator="rk4", k=10.0)
    q = tr.quat[-1]
    t_first = time.perf_counter() - t1
    t_all = None
    if sys.argv[1] == "all":
        t2 = time.perf_counter()
        for m, i in available_pairs():
            propagate("shin2006", 1.0, 0.01, method=m, integrator=i).quat
        t_all = time.perf_counter() - t2
    print(json.dumps({"import_s": t_import, "first_result_s": t_first, "all_pairs_s": t_all}))
    """
)


def bench_startup(cfg: dict[str, Any]) -> dict[str, Any]:
    """First call (compile, empty cache) and second process (cache hit), each a fresh interpreter.

    The numba cache goes to a fresh directory under benchmarks/_build (NUMBA_CACHE_DIR), so
    the measurement neither uses nor disturbs the cache of the working tree.
    """
    build = _cbaseline.BUILD_DIR
    build.mkdir(parents=True, exist_ok=True)
    cache = Path(tempfile.mkdtemp(prefix="numba_cache_", dir=build))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    what = "all" if cfg["startup_all_pairs"] else "one"
    res: dict[str, Any] = {"numba_cache_dir": str(cache.relative_to(ROOT)), "what": what,
                           "first_result": "propagate('shin2006', 10 s, h = 0.01 s, quaternion, rk4) and its .quat"}
    for label in ("cold_cache_first_process", "warm_cache_second_process"):
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-c", _STARTUP_CHILD, what], capture_output=True, text=True, env=env,
                           cwd=str(ROOT), check=False)
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            res[label] = {"error": p.stderr[-2000:]}
            continue
        child = json.loads(p.stdout.strip().splitlines()[-1])
        # start-up to first result: process spawn + interpreter + import + (compile or cache load) + run
        child["process_wall_s"] = wall
        child["startup_to_first_result_s"] = wall - (child["all_pairs_s"] or 0.0)
        res[label] = child
    import shutil

    shutil.rmtree(cache, ignore_errors=True)
    return res


# --------------------------------------------------------------------------- driver


def _config(quick: bool) -> dict[str, Any]:
    if quick:
        return {"nsteps": 10_000, "c_repeats": 5, "rounds": 3, "min_seconds": 0.002, "scipy_horizon_s": 10.0,
                "bisect_iters": 3, "batch_sizes": [100, 1000], "batch_horizon_s": 1.0, "batch_repeats": 2, "batch_budget": 100_000,
                "wp_horizon_s": 10.0, "wp_steps": [0.1, 0.01], "wp_integrators": ["euler", "rk4", "ab2", "magnus4"],
                "wp_timing_horizon_s": 20.0,
                "wp_repeats": 2, "startup_all_pairs": False}
    return {"nsteps": 100_000, "c_repeats": 11, "rounds": 7, "min_seconds": 0.02, "scipy_horizon_s": 10.0,
            "bisect_iters": 6, "batch_sizes": [1_000, 10_000, 100_000], "batch_horizon_s": 10.0, "batch_repeats": 5,
            "batch_budget": 10_000_000,
            "wp_horizon_s": 10.0, "wp_steps": [0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001], "wp_integrators": None,
            "wp_timing_horizon_s": 100.0,
            "wp_repeats": 3, "startup_all_pairs": True}


def _targets(results: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    single = results.get("single")
    if single:
        q = next(r for r in single["rows"] if r["label"] == "quaternion/rk4")
        qn = single["rows"][0]
        for r, lab in ((q, "quaternion RK4 (study k=10) via propagate"), (qn, "quaternion RK4 renormalized (C's algorithm)")):
            rows.append({"target": f"{lab} <= {TARGETS['quaternion_rk4_vs_c']}x C", "measured": r["ratio_to_c"],
                         "met": r["ratio_to_c"] <= TARGETS["quaternion_rk4_vs_c"]})
        others = [r for r in single["rows"][1:] if r["label"] != "quaternion/rk4"]
        miss = [f"{r['label']} ({r['ratio_to_c']:.2f}x)" for r in others if r["ratio_to_c"] > TARGETS["others_vs_c"]]
        rows.append({"target": f"every other method x integrator <= {TARGETS['others_vs_c']}x C",
                     "measured": max(r["ratio_to_c"] for r in others), "met": not miss, "misses": miss})
    batch = results.get("batch")
    if batch and batch.get("rows"):
        big = batch["rows"][-1]
        v = big["all_cores"]["ratio_to_c"]
        rows.append({"target": f"batch on all ({batch['threads_all']}) cores, per trajectory-step <= "
                               f"{TARGETS['batch_all_cores_vs_c']}x C (N={big['N']})",
                     "measured": v, "met": v <= TARGETS["batch_all_cores_vs_c"]})
    sp = results.get("scipy")
    if sp and sp["peers"].get("DOP853", {}).get("matched"):
        v = sp["peers"]["DOP853"]["slowdown_vs_ours"]
        rows.append({"target": f">= {TARGETS['dop853_speedup_min']:g}x faster than solve_ivp DOP853 at matched accuracy",
                     "measured": v, "met": v >= TARGETS["dop853_speedup_min"]})
    st = results.get("startup")
    if st and "startup_to_first_result_s" in st.get("warm_cache_second_process", {}):
        v = st["warm_cache_second_process"]["startup_to_first_result_s"]
        rows.append({"target": f"second process (cache hit) start-up to first result < {TARGETS['cache_hit_startup_s']:g} s",
                     "measured": v, "met": v < TARGETS["cache_hit_startup_s"]})
    return rows


def _print_tables(results: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    con = Console(width=max(150, Console().width))
    base = results.get("baseline")
    single = results.get("single")
    if base:
        con.print(f"[bold]C baseline[/] (quaternion RK4, renormalized, {base['compile_command']}): "
                  f"{base['ns_per_step_min']:.1f} ns/step min, {base['ns_per_step_median']:.1f} median "
                  f"over {base['repeats']} x {base['nsteps']} steps; final attitude vs ours "
                  f"{base['final_quat_vs_propagate_rk4_renormalized_rad']:.2e} rad")
    if single:
        con.print(f"C baseline used for every ratio (min over the baseline section and the {single['rounds']} "
                  f"interleaved rounds): {single['c_ns_per_step']:.1f} ns/step; at the end of the run: "
                  f"{results['baseline_end']['ns_per_step_min']:.1f} ns/step")
    single = results.get("single")
    if single:
        t = Table(title=f"Single trajectory, study profile, h = {single['step_s']} s, {single['nsteps']} steps "
                        "(public propagate, min over round-robin)")
        for c in ("method / integrator", "ns/step", "median", "x C"):
            t.add_column(c, justify="right" if c != "method / integrator" else "left")
        for r in single["rows"]:
            mark = "" if r["completed"] else f" (stopped after {r['steps_timed']} steps)"
            t.add_row(escape(r["label"] + mark), f"{r['ns_per_step']:.1f}", f"{r['ns_per_step_median']:.1f}", f"{r['ratio_to_c']:.2f}")
        con.print(t)
    sp = results.get("scipy")
    if sp:
        t = Table(title=f"SciPy solve_ivp peer at matched accuracy ({sp['horizon_s']:g} s horizon, target error "
                        f"{sp['target_error_rad']:.2e} rad = our RK4 h=0.01)")
        for c in ("solver", "rtol=atol", "max error [rad]", "time [ms]", "slower than ours", "x C per step"):
            t.add_column(c)
        o = sp["ours"]["quaternion/rk4 (k=10)"]
        t.add_row("ours: propagate rk4 h=0.01", "-", f"{o['max_attitude_error_rad']:.2e}", f"{1e3 * o['seconds']:.3f}", "1", "-")
        for name, p in sp["peers"].items():
            if p.get("matched"):
                t.add_row(f"solve_ivp {name}", f"{p['rtol']:.2e}", f"{p['max_attitude_error_rad']:.2e}",
                          f"{1e3 * p['seconds']:.1f}", f"{p['slowdown_vs_ours']:.0f}x", f"{p['ratio_to_c_per_step']:.0f}")
            else:
                t.add_row(f"solve_ivp {name}", "no match", "-", "-", "-", "-")
        con.print(t)
    b = results.get("batch")
    if b:
        t = Table(title=f"Batch propagate_batch (quaternion RK4 k=10, keep=final, h = {b['step_s']} s, "
                        f"<= {b['horizon_s']:g} s and <= {b['budget_trajectory_steps']:.0e} trajectory-steps per call)")
        for c in ("N", "steps", "1 core: traj-steps/s", "ns/traj-step", "x C", f"{b['threads_all']} cores: traj-steps/s",
                  "ns/traj-step", "x C", "speed-up", "efficiency"):
            t.add_column(c, justify="right")
        for r in b["rows"]:
            a, z = r["1_core"], r["all_cores"]
            t.add_row(f"{r['N']:,}", f"{r['steps']}", f"{a['trajectory_steps_per_s']:.3g}", f"{a['ns_per_trajectory_step']:.1f}",
                      f"{a['ratio_to_c']:.2f}", f"{z['trajectory_steps_per_s']:.3g}", f"{z['ns_per_trajectory_step']:.1f}",
                      f"{z['ratio_to_c']:.2f}", f"{r['speedup']:.2f}", f"{r['scaling_efficiency']:.0%}")
        con.print(t)
    st = results.get("startup")
    if st:
        t = Table(title="Start-up: fresh interpreter to first result (numba cache in a fresh directory)")
        for c in ("process", "import [s]", "first result [s]", "spawn→first result [s]", "all pairs [s]"):
            t.add_column(c)
        for k in ("cold_cache_first_process", "warm_cache_second_process"):
            r = st.get(k, {})
            if "error" in r or not r:
                t.add_row(k, "error", "", "", "")
                continue
            t.add_row(k, f"{r['import_s']:.2f}", f"{r['first_result_s']:.2f}", f"{r['startup_to_first_result_s']:.2f}",
                      "-" if r["all_pairs_s"] is None else f"{r['all_pairs_s']:.1f}")
        con.print(t)
    wp = results.get("work_precision")
    if wp:
        con.print(f"[bold]Work-precision[/]: {len(wp['rows'])} runs -> work_precision.json / work_precision.png")
    tg = results.get("targets")
    if tg:
        t = Table(title="Issue 4 targets (measured, not asserted)")
        for c in ("target", "measured", "met"):
            t.add_column(c)
        for r in tg:
            t.add_row(escape(r["target"]), f"{r['measured']:.3g}", "yes" if r["met"] else "[red]no[/]")
        con.print(t)
        for r in tg:
            if r.get("misses"):
                con.print("misses: " + ", ".join(r["misses"]))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fast smoke run (small sizes; results not committed)")
    ap.add_argument("--out", type=Path, default=None,
                    help="results directory (default benchmarks/results, or benchmarks/_build/results-quick with --quick)")
    ap.add_argument("--only", action="append", choices=SECTIONS, help="run only these sections (repeatable)")
    args = ap.parse_args(argv)
    out = args.out or (HERE / "_build" / "results-quick" if args.quick else HERE / "results")
    out.mkdir(parents=True, exist_ok=True)
    cfg = _config(args.quick)
    todo = args.only or list(SECTIONS)
    results: dict[str, Any] = {"machine": _machine(), "config": cfg, "quick": args.quick}
    t_start = time.perf_counter()

    def log(msg: str) -> None:
        print(f"[{time.perf_counter() - t_start:7.1f} s] {msg}", file=sys.stderr, flush=True)

    log("C baseline (gcc -O3)")
    results["baseline"] = bench_baseline(cfg)  # always: every ratio needs it
    c_ns = results["baseline"]["ns_per_step_min"]
    if not args.only:  # a partial run keeps the full run's baseline and summary files
        _write(out, "baseline", {"machine": results["machine"], **results["baseline"]})
    for sec, fn in (("single", lambda: bench_single(cfg, c_ns)), ("scipy", lambda: bench_scipy(cfg, c_ns)),
                    ("batch", lambda: bench_batch(cfg, c_ns)), ("work_precision", lambda: bench_work_precision(cfg, out)),
                    ("startup", lambda: bench_startup(cfg)),
                    ("flight", lambda: _flight.run(quick=args.quick, log=log)),
                    ("optimize", lambda: _optimize.run(quick=args.quick, log=log)),
                    ("sweep", lambda: _sweep.run(quick=args.quick, log=log)),
                    ("shooting", lambda: _shooting.run(quick=args.quick, log=log)),
                    ("attitude_kernel", lambda: _attitude_kernel.run(quick=args.quick, log=log))):
        if sec not in todo:
            continue
        log(sec)
        results[sec] = fn()
        if sec == "single":
            c_ns = results[sec]["c_ns_per_step"]  # min over the baseline section and the interleaved rounds
        _write(out, sec, {"machine": results["machine"], "c_baseline_ns_per_step": c_ns, **results[sec]})
    # the baseline again at the end: shows how much the machine drifted during the run
    results["baseline_end"] = _cbaseline.run(_cbaseline.build(), cfg["nsteps"], 0.01, cfg["c_repeats"])
    results["targets"] = _targets(results)
    results["seconds"] = time.perf_counter() - t_start
    summary = {k: results[k] for k in ("machine", "config", "quick", "targets", "seconds")}
    summary["c_baseline_ns_per_step"] = {"used_for_ratios": c_ns,
                                         "baseline_section": results["baseline"]["ns_per_step_min"],
                                         "end_of_run": results["baseline_end"]["ns_per_step_min"]}
    if "single" in results:
        summary["single_ns_per_step"] = {r["label"]: {"ns_per_step": r["ns_per_step"], "ratio_to_c": r["ratio_to_c"]}
                                         for r in results["single"]["rows"]}
    if "batch" in results:
        summary["batch"] = {str(r["N"]): {"1_core_ratio_to_c": r["1_core"]["ratio_to_c"],
                                          "all_cores_ratio_to_c": r["all_cores"]["ratio_to_c"],
                                          "scaling_efficiency": r["scaling_efficiency"]} for r in results["batch"]["rows"]}
    if "scipy" in results:
        summary["scipy_slowdown_vs_ours"] = {k: v.get("slowdown_vs_ours") for k, v in results["scipy"]["peers"].items()}
    if "flight" in results:
        summary["flight_targets"] = results["flight"]["targets"]
    if "optimize" in results:
        summary["optimize_targets"] = results["optimize"]["targets"]
    if "attitude_kernel" in results:
        summary["attitude_kernel_targets"] = results["attitude_kernel"]["targets"]
    if not args.only:
        _write(out, "summary", summary)
    _print_tables(results)
    if "flight" in results:
        _flight.print_tables(results["flight"])
    if "optimize" in results:
        _optimize.print_tables(results["optimize"])
    if "sweep" in results:
        _sweep.print_tables(results["sweep"])
    if "shooting" in results:
        _shooting.print_tables(results["shooting"])
    if "attitude_kernel" in results:
        _attitude_kernel.print_tables(results["attitude_kernel"])
    log(f"done; results in {out}")
    return 0
