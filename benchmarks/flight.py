"""Flight benchmarks (issue 8): the compiled flight core against JSBSim, timed in the same run.

Run alone with ``python -m benchmarks --only flight`` (part of ``make bench``).  Sections:

* ``jsbsim``: JSBSim's F-16 (C++, ``pip install jsbsim``, the ``bench`` extra), trimmed level
  flight at 10 000 ft / 400 kt, stepped at 120 Hz from Python one ``run()`` at a time:
  us per step (minimum over repeats of 2400 steps, each repeat from a fresh trim);
* ``single``: one RK4 step through the public ``simulate`` in a long run (the F-4 loop, 35 s
  at 0.5 ms = 70 000 steps, everything recorded), for every formulation (backend as chosen by
  ``simulate``: compiled for quaternion, euler, vertical_plane; the others in Python), ratio
  to the JSBSim step;
* ``batch``: ``simulate_batch`` of 10^4 loop maneuvers (35 s at 0.02 s) with dispersed mass and
  speed on all cores, per trajectory-step, ratio to the single-run per-step cost;
* ``codegen``: the generated C step (``allattitude codegen quaternion``) in a C loop (gcc -O2)
  beside the numba kernel's step (``simulate_batch`` of one trajectory, nothing recorded).

Every figure is a minimum over repeats; ratios are taken within this run (the machine is
noisy).  Targets are reported, never asserted.
"""

from __future__ import annotations

import dataclasses
import shutil
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

TARGETS = {"quaternion_step_vs_jsbsim": 0.25, "every_formulation_vs_jsbsim": 0.5, "batch_vs_single": 0.6}


def _best(fn, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def bench_jsbsim(repeats: int = 7, steps: int = 2400) -> dict[str, Any]:
    try:
        import jsbsim
    except ImportError:
        return {"available": False, "reason": "jsbsim not installed (pip install '.[bench]')"}
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.load_model("f16")
    fdm.set_dt(1.0 / 120.0)

    def reset() -> None:
        fdm["ic/h-sl-ft"] = 10000.0
        fdm["ic/vc-kts"] = 400.0
        fdm["ic/gamma-deg"] = 0.0
        fdm.run_ic()
        fdm["propulsion/engine/set-running"] = 1
        fdm["fcs/throttle-cmd-norm"] = 0.8
        fdm["simulation/do_simple_trim"] = 1

    best = float("inf")
    for _ in range(repeats):
        reset()
        t = time.perf_counter()
        for _ in range(steps):
            fdm.run()
        best = min(best, (time.perf_counter() - t) / steps)
    return {"available": True, "version": jsbsim.__version__, "model": "f16", "rate_hz": 120,
            "us_per_step": best * 1e6, "altitude_ft_after": float(fdm["position/h-sl-ft"])}


def _maneuver(formulation: str):
    from allattitude.maneuvers.library import get_maneuver
    from allattitude.maneuvers.matrix import controls_for

    name = "loop" if formulation in ("quaternion", "vertical_plane", "inertial", "regularized", "two_system",
                                     "two_system_phi", "two_system_rpy") else "lazy_eight"
    m = get_maneuver(name)
    return m, controls_for(m, formulation)


def bench_single(quick: bool) -> dict[str, Any]:
    from allattitude.flight.eom import list_formulations
    from allattitude.flight.simulate import simulate

    rows = []
    for f in list_formulations():
        m, ctl = _maneuver(f)
        ac = m.aircraft()
        dur = m.duration_s
        compiled_form = simulate(f, ac, m.initial, ctl, min(dur, 2.0), 0.02).settings["backend"] == "compiled"
        step = (0.002 if quick else 0.0005) if compiled_form else 0.02  # long runs where the kernel flies
        tr = simulate(f, ac, m.initial, ctl, dur, step)
        n = max(1, len(tr) - 1)
        t = _best(lambda: simulate(f, ac, m.initial, ctl, dur, step), 2 if quick else 3)
        rows.append({"formulation": f, "maneuver": m.name, "step_s": step, "steps": n, "status": tr.status,
                     "backend": tr.settings["backend"], "us_per_step": t / n * 1e6})
    return {"rows": rows}


def bench_batch(quick: bool, single_us: float) -> dict[str, Any]:
    from allattitude.flight.simulate import simulate_batch
    from allattitude.maneuvers.library import get_maneuver

    import numba

    m = get_maneuver("loop")
    ac = m.aircraft()
    n = 1000 if quick else 10_000
    rng = np.random.default_rng(8)
    inits = [dataclasses.replace(m.initial, speed_mps=float(v)) for v in rng.uniform(230.0, 260.0, n)]
    mass = rng.uniform(15000.0, 19000.0, n)
    simulate_batch("quaternion", ac, inits[:4], m.controls, 1.0, 0.02, mass_kg=mass[:4])  # warm-up
    res = {}
    for label, threads in (("1_core", 1), ("all_cores", numba.config.NUMBA_NUM_THREADS)):
        numba.set_num_threads(threads)
        out = {}

        def run() -> None:
            out["b"] = simulate_batch("quaternion", ac, inits, m.controls, 35.0, 0.02, mass_kg=mass)
        t = _best(run, 2)
        steps = int(out["b"].steps.sum())
        res[label] = {"threads": threads, "seconds": t, "trajectory_steps": steps,
                      "ns_per_trajectory_step": t / steps * 1e9,
                      "ratio_to_single_run_step": (t / steps * 1e6) / single_us}
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    status, counts = np.unique(out["b"].status, return_counts=True)
    res["N"] = n
    res["status_counts"] = dict(zip(status.tolist(), counts.tolist()))
    return res


_C_MAIN = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "qb_layout.h"
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(int argc, char** argv) {
  long n = argc > 1 ? atol(argv[1]) : 100000; int reps = argc > 2 ? atoi(argv[2]) : 5;
  const double* arg[32]; double* res[32]; long long iw[64]; double w[8192];
  long long sa, sr, si, sw; qb_step_work(&sa, &sr, &si, &sw);
  double best = 1e30, x[QB_NX], xn[QB_NX], u[QB_NU] = {0.3, 1.0, 0.0}, h = 0.0005;
  for (int r = 0; r < reps; ++r) {
    double x0[QB_NX] = {0, 0, 3000, 250, 1, 0, 0, 0, 19000};
    for (int i = 0; i < QB_NX; ++i) x[i] = x0[i];
    double t = now();
    for (long k = 0; k < n; ++k) {
      arg[0] = x; arg[1] = u; arg[2] = &h; res[0] = xn;
      qb_step(arg, res, iw, w, 0);
      double q2 = xn[4]*xn[4] + xn[5]*xn[5] + xn[6]*xn[6] + xn[7]*xn[7], s = 1.0 / __builtin_sqrt(q2);
      for (int i = 0; i < QB_NX; ++i) x[i] = xn[i];
      for (int i = 4; i < 8; ++i) x[i] *= s;
    }
    double dt = (now() - t) / n; if (dt < best) best = dt;
  }
  printf("%.6g %.17g\n", best * 1e9, x[2]);
  return 0;
}
"""


def bench_codegen(quick: bool) -> dict[str, Any]:
    from allattitude.flight.aircraft import F4
    from allattitude.flight.codegen import generate_c
    from allattitude.flight.simulate import simulate_batch
    from allattitude.flight.state import InitialState
    from allattitude.flight.controls import ControlSchedule

    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        return {"available": False, "reason": "no C compiler"}
    n = 20000 if quick else 200000
    with tempfile.TemporaryDirectory() as d:
        paths = generate_c("quaternion", F4(), d, name="qb")
        main = Path(d) / "main.c"
        main.write_text(_C_MAIN)
        exe = Path(d) / "qb"
        subprocess.run([cc, "-O2", "-o", str(exe), str(main), str(paths["c"]), "-lm", f"-I{d}"], check=True)
        out = subprocess.run([str(exe), str(n), "5"], check=True, capture_output=True, text=True).stdout.split()
        c_ns = float(out[0])
        c_size = paths["c"].stat().st_size
    init = InitialState(h_m=3000.0, speed_mps=250.0)
    sched = ControlSchedule([0.0], [0.3], [1.0], roll_rate_rps=[0.0])
    dur = n * 0.0005
    simulate_batch("quaternion", F4(), init, sched, 1.0, 0.0005, events=())  # warm-up
    import numba

    numba.set_num_threads(1)
    t = _best(lambda: simulate_batch("quaternion", F4(), init, sched, dur, 0.0005, events=()), 3)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    return {"available": True, "c_ns_per_step": c_ns, "c_source_bytes": c_size,
            "numba_kernel_ns_per_step_no_events": t / n * 1e9, "steps": n,
            "note": "C: generated step + renormalization in a C loop (gcc -O2); numba: simulate_batch of one "
                    "trajectory, keep='final', events off, 1 thread (includes the call's set-up)"}


def run(quick: bool = False, log=print) -> dict[str, Any]:
    out: dict[str, Any] = {}
    log("flight: JSBSim F-16 at 120 Hz")
    out["jsbsim"] = bench_jsbsim(repeats=3 if quick else 7)
    log("flight: single runs through simulate")
    out["single"] = bench_single(quick)
    q_us = next(r["us_per_step"] for r in out["single"]["rows"] if r["formulation"] == "quaternion")
    log("flight: simulate_batch")
    out["batch"] = bench_batch(quick, q_us)
    log("flight: generated C step")
    out["codegen"] = bench_codegen(quick)
    if out["jsbsim"].get("available"):
        # JSBSim again at the end: the ratio uses the faster of the two (the machine drifts)
        out["jsbsim_end"] = bench_jsbsim(repeats=3 if quick else 7)
        j = min(out["jsbsim"]["us_per_step"], out["jsbsim_end"]["us_per_step"])
        out["jsbsim_us_per_step_used"] = j
        for r in out["single"]["rows"]:
            r["ratio_to_jsbsim"] = r["us_per_step"] / j
    out["targets"] = _targets(out)
    return out


def _targets(out: dict[str, Any]) -> list[dict[str, Any]]:
    rows = out["single"]["rows"]
    t = []
    if out["jsbsim"].get("available"):
        q = next(r for r in rows if r["formulation"] == "quaternion")
        t.append({"target": "quaternion step <= 0.25x JSBSim", "measured": q["ratio_to_jsbsim"],
                  "met": q["ratio_to_jsbsim"] <= TARGETS["quaternion_step_vs_jsbsim"]})
        worst = max(rows, key=lambda r: r["ratio_to_jsbsim"])
        t.append({"target": "every formulation <= 0.5x JSBSim", "measured": worst["ratio_to_jsbsim"],
                  "worst": worst["formulation"], "met": worst["ratio_to_jsbsim"] <= TARGETS["every_formulation_vs_jsbsim"]})
    b = out["batch"]["all_cores"]["ratio_to_single_run_step"]
    t.append({"target": "batch per trajectory-step <= 0.6x single", "measured": b, "met": b <= TARGETS["batch_vs_single"]})
    return t


def print_tables(out: dict[str, Any]) -> None:
    j = out["jsbsim"]
    print("\n## Flight (issue 8)")
    print(f"JSBSim {j.get('version', '-')} F-16 at 120 Hz: " + (
        f"{j['us_per_step']:.2f} us/step at the start, {out['jsbsim_end']['us_per_step']:.2f} at the end "
        f"(ratios use {out['jsbsim_us_per_step_used']:.2f})" if j.get("available") else j.get("reason", "")))
    print("| formulation | maneuver | backend | step s | us/step | x JSBSim |\n|---|---|---|---|---|---|")
    for r in out["single"]["rows"]:
        print(f"| {r['formulation']} | {r['maneuver']} | {r['backend']} | {r['step_s']:g} | {r['us_per_step']:.2f} | "
              f"{r.get('ratio_to_jsbsim', float('nan')):.3f} |")
    b = out["batch"]
    print(f"batch N={b['N']}: 1 core {b['1_core']['ns_per_trajectory_step']:.0f} ns, all cores "
          f"{b['all_cores']['ns_per_trajectory_step']:.0f} ns per trajectory-step "
          f"({b['all_cores']['ratio_to_single_run_step']:.2f}x the single-run step)")
    c = out["codegen"]
    if c.get("available"):
        print(f"generated C step {c['c_ns_per_step']:.0f} ns ({c['c_source_bytes'] / 1e3:.0f} kB of C); numba kernel "
              f"{c['numba_kernel_ns_per_step_no_events']:.0f} ns")
    for t in out["targets"]:
        print(f"- {t['target']}: {t['measured']:.3f} ({'met' if t['met'] else 'NOT met'})")
