"""The attitude kernel's last 10 ns (issue 13 item 10): quaternion RK4 on the 2006 profile through the
public ``propagate`` against a plain C RK4 loop compiled here with ``gcc -O3 -march=native``, and
``propagate``'s fixed per-call overhead.

Everything is timed in this one process run, interleaved round by round (C, ours, overhead, next
round), and every figure is the minimum over the rounds: the machine is shared (2 cores, other jobs),
and the load average of each round is recorded beside it.

* C plain: ``quat_rk4_baseline.c`` (renormalized every step, whole trajectory stored, the rates
  evaluated at every node: 3 calls of sin a step), the issue's reference; the target is <= 1.2x.
* C reusing the node at c = 1 (``-DREUSE_END_NODE``, 2 calls of sin a step): what the numba
  kernel does since this item, shown so the reader can tell the algorithm from the compiler.
* ours: ``propagate("shin2006", 1000, 0.01, k=0, renormalize="every_step")`` (the C loop's
  algorithm) and the default ``propagate("shin2006", 1000, 0.01)`` (k = 10, the study's, which the
  C loop does not compute: 17 more flops a stage).
* per-call: ``propagate("shin2006", 0.1, 0.01)`` (10 steps) and ``(0.01, 0.01)`` (1 step), batches
  of calls with the garbage collector on; the fixed part is the 10-step call less 10 steps at the
  measured ns/step.

Usage: ``python -m benchmarks --only attitude_kernel`` (part of ``make bench``); writes
``benchmarks/results/attitude_kernel.json``.
"""

from __future__ import annotations

import json
import os
import subprocess
import time
import timeit
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from . import _cbaseline

HERE = Path(__file__).resolve().parent
TARGET_RATIO = 1.2
TARGET_CALL_US = 3.0
#: measured at 5fb9366 (before this item) with the same interleaving, C plain at -O3 -march=native
BEFORE = {"commit": "5fb9366", "ratio_k0_renormalized": [1.34, 1.38], "ratio_k10": [1.31, 1.36],
          "call_us_0p1s": [14.4, 14.6], "c_ns_per_step": [45.2, 47.9],
          "ours_ns_per_step_k0_renormalized": [61.6, 64.4], "ours_ns_per_step_k10": [60.4, 63.7]}


def _build(variant: str) -> Path:
    out = _cbaseline.BUILD_DIR
    out.mkdir(parents=True, exist_ok=True)
    exe = out / f"quat_rk4_baseline_native_{variant}"
    flags = ["-O3", "-march=native"] + (["-DREUSE_END_NODE"] if variant == "reuse" else [])
    cmd = ["gcc", *flags, "-o", str(exe), str(_cbaseline.SOURCE), "-lm"]
    p = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if p.returncode != 0:
        raise RuntimeError(f"C baseline: {' '.join(cmd)} failed:\n{p.stderr}")
    return exe


def _c_run(exe: Path, n: int, repeats: int) -> dict[str, Any]:
    p = subprocess.run([str(exe), str(n), "0.01", str(repeats)], capture_output=True, text=True, check=True)
    return json.loads(p.stdout)


def _best(fn: Callable[[], object], repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _per_call_us(fn: Callable[[], object], number: int, repeat: int = 3) -> float:
    """Best of ``repeat`` batches of ``number`` calls [us a call], the garbage collector left on (as
    callers have it; timeit turns it off)."""
    timer = timeit.Timer(fn, setup="gc.enable()")
    return 1e6 * min(timer.repeat(number=number, repeat=repeat)) / number


def _load() -> list[float] | None:
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except OSError:  # pragma: no cover
        return None


def run(quick: bool = False, log: Callable[[str], None] = print) -> dict[str, Any]:
    from allattitude import propagate
    from allattitude.rotation import attitude_error

    n = 10_000 if quick else 100_000
    rounds = 3 if quick else 9
    T = n * 0.01
    exes = {"c_plain": _build("plain"), "c_reuse_end_node": _build("reuse")}

    def ours_k0() -> object:
        return propagate("shin2006", T, 0.01, k=0.0, renormalize="every_step")

    def ours_k10() -> object:
        return propagate("shin2006", T, 0.01)

    call_10 = lambda: propagate("shin2006", 0.1, 0.01)
    call_1 = lambda: propagate("shin2006", 0.01, 0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        q_ours = np.asarray(ours_k0().quat[-1])
        ours_k10(), call_10(), call_1()  # compile / load from the cache, fill the plans
        samples: dict[str, list[float]] = {k: [] for k in ("c_plain", "c_reuse_end_node", "ours_k0_renormalized",
                                                           "ours_k10", "call_us_0p1s", "call_us_0p01s")}
        loads = []
        q_c = None
        for r in range(rounds):
            loads.append(_load())
            for k, exe in exes.items():
                res = _c_run(exe, n, 3)
                samples[k].append(res["ns_per_step_min"])
                if k == "c_plain":
                    q_c = np.asarray(res["final_quat"])
            samples["ours_k0_renormalized"].append(1e9 * _best(ours_k0, 3) / n)
            samples["ours_k10"].append(1e9 * _best(ours_k10, 3) / n)
            num = 2000 if quick else 5000
            samples["call_us_0p1s"].append(_per_call_us(call_10, num))
            samples["call_us_0p01s"].append(_per_call_us(call_1, num))
            log(f"  attitude_kernel round {r + 1}/{rounds}: C {samples['c_plain'][-1]:.1f} ns, ours "
                f"{samples['ours_k0_renormalized'][-1]:.1f} / {samples['ours_k10'][-1]:.1f} ns, call "
                f"{samples['call_us_0p1s'][-1]:.2f} us, load {loads[-1]}")
    best = {k: min(v) for k, v in samples.items()}
    c = best["c_plain"]
    fixed_us = best["call_us_0p1s"] - 10 * best["ours_k10"] * 1e-3
    res = {
        "what": "quaternion RK4, shin2006 profile, h = 0.01 s, whole trajectory stored; public propagate vs a C loop "
                "(gcc -O3 -march=native, renormalized every step) timed in the same run, interleaved; min over rounds",
        "nsteps": n, "rounds": rounds, "compiler": _cbaseline.compiler_version(),
        "c_compile": "gcc -O3 -march=native quat_rk4_baseline.c -lm (c_reuse_end_node: -DREUSE_END_NODE)",
        "load_average_per_round": loads, "load_average_end": _load(), "cpu_count": os.cpu_count(),
        "ns_per_step": best, "samples": samples,
        "ratio_to_c_plain": {"k0_renormalized": best["ours_k0_renormalized"] / c, "k10": best["ours_k10"] / c},
        "ratio_to_c_reuse_end_node": {"k0_renormalized": best["ours_k0_renormalized"] / best["c_reuse_end_node"],
                                      "k10": best["ours_k10"] / best["c_reuse_end_node"]},
        "call_us": {"propagate('shin2006', 0.1, 0.01)": best["call_us_0p1s"],
                    "propagate('shin2006', 0.01, 0.01)": best["call_us_0p01s"],
                    "fixed_part_0p1s_call_less_10_steps": fixed_us},
        "final_quat_c_vs_ours_rad": float(attitude_error(q_ours, q_c)),
        "targets": [
            {"target": f"k=0 renormalized (the C loop's algorithm) <= {TARGET_RATIO}x C plain",
             "measured": best["ours_k0_renormalized"] / c, "met": best["ours_k0_renormalized"] / c <= TARGET_RATIO},
            {"target": f"default k=10 <= {TARGET_RATIO}x C plain", "measured": best["ours_k10"] / c,
             "met": best["ours_k10"] / c <= TARGET_RATIO},
            {"target": f"fixed per-call overhead <= {TARGET_CALL_US} us", "measured": fixed_us,
             "met": fixed_us <= TARGET_CALL_US},
            {"target": f"propagate('shin2006', 0.1, 0.01) call <= {TARGET_CALL_US} us (10 steps included)",
             "measured": best["call_us_0p1s"], "met": best["call_us_0p1s"] <= TARGET_CALL_US},
        ],
        "before": BEFORE,
    }
    return res


def print_tables(res: dict[str, Any]) -> None:
    b = res["ns_per_step"]
    r = res["ratio_to_c_plain"]
    rr = res["ratio_to_c_reuse_end_node"]
    calls = res["call_us"]
    loads = [x[0] for x in res["load_average_per_round"] if x]
    print(f"Attitude kernel (issue 13 item 10): {res['nsteps']} steps, min over {res['rounds']} interleaved rounds, "
          f"1-min load average {min(loads):.2f}-{max(loads):.2f} on {res['cpu_count']} cores")
    print(f"  C plain (gcc -O3 -march=native, 3 sin/step)  {b['c_plain']:7.1f} ns/step")
    print(f"  C reusing the c=1 node (2 sin/step)          {b['c_reuse_end_node']:7.1f} ns/step")
    print(f"  propagate k=0 renormalized (C's algorithm)   {b['ours_k0_renormalized']:7.1f} ns/step  "
          f"{r['k0_renormalized']:.3f}x C plain, {rr['k0_renormalized']:.3f}x C reuse")
    print(f"  propagate default k=10                       {b['ours_k10']:7.1f} ns/step  "
          f"{r['k10']:.3f}x C plain, {rr['k10']:.3f}x C reuse")
    print(f"  per call: propagate('shin2006', 0.1, 0.01) {calls[next(iter(calls))]:.2f} us, 1 step "
          f"{b['call_us_0p01s']:.2f} us, fixed part {calls['fixed_part_0p1s_call_less_10_steps']:.2f} us "
          f"(before: {res['before']['call_us_0p1s'][0]}-{res['before']['call_us_0p1s'][1]} us)")
    print(f"  before ({res['before']['commit']}): {res['before']['ratio_k0_renormalized'][0]}-"
          f"{res['before']['ratio_k0_renormalized'][1]}x (k=0 renormalized), {res['before']['ratio_k10'][0]}-"
          f"{res['before']['ratio_k10'][1]}x (k=10)")
    for t in res["targets"]:
        print(f"  target {t['target']}: {t['measured']:.3g} {'met' if t['met'] else 'NOT met'}")
