"""Sweep benchmarks (issue 12): throughput against worker count, Dask's per-task overhead, and the
per-case cost of a sweep against a plain loop in one process.

Run: ``python -m benchmarks --only sweep``.  Each Dask figure is measured on a fresh
``LocalCluster`` (single-threaded worker processes on 127.0.0.1) whose start-up is timed on its
own and not counted in the throughput; the workers are warmed (imports, numba cache) by one
untimed task first.  Times are wall clock, the minimum over repeats where there are repeats.
"""

from __future__ import annotations

import logging
import os
import tempfile
import time
from typing import Any

SOLVER = {"nodes": 20, "refine": 0}


def _noop(i: int) -> int:
    return i


def _warm_worker(_: int) -> bool:
    import allattitude.flight.batch  # noqa: F401 - imports and the numba cache
    import allattitude.optimize  # noqa: F401

    return True


def _cluster(n: int) -> tuple[Any, Any, float]:
    from distributed import Client, LocalCluster

    t0 = time.perf_counter()
    lc = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None,
                      worker_dashboard_address=None, silence_logs=logging.CRITICAL)
    c = Client(lc)
    c.wait_for_workers(n)
    start = time.perf_counter() - t0
    c.gather(c.map(_warm_worker, range(n), pure=False))
    return lc, c, start


def _overhead(c: Any, tasks: int) -> dict[str, Any]:
    t0 = time.perf_counter()
    c.gather(c.map(_noop, range(tasks), pure=False))
    batch = time.perf_counter() - t0
    rt = []
    for i in range(20):
        t0 = time.perf_counter()
        c.submit(_noop, i, pure=False).result()
        rt.append(time.perf_counter() - t0)
    return {"tasks": tasks, "per_task_ms": 1e3 * batch / tasks, "round_trip_ms_min": 1e3 * min(rt)}


def run(quick: bool = False, log=print) -> dict[str, Any]:
    from allattitude.optimize import solve
    from allattitude.sweep import atlas, dispersions
    from allattitude.sweep.atlas import case_problem
    from allattitude.sweep.dispersions import draw_inputs, fly_chunk, load_dispersion_scenario_text
    from allattitude.examples import example_text

    speeds = [200.0, 250.0] if quick else [175.0, 200.0, 225.0, 250.0, 275.0, 300.0]
    grid = {"speed_mps": speeds, "h_m": [5000.0]}
    samples = 500 if quick else 4000
    chunk = 250
    # the dispersion scenario of `allattitude config example sweep` (a 90 deg roll, 4 s; also the sweep tests')
    ds = load_dispersion_scenario_text(example_text("sweep"), "sweep.toml")
    out: dict[str, Any] = {"atlas_cases": len(speeds), "atlas_solver": SOLVER, "samples": samples, "chunk_size": chunk,
                           "cores": os.cpu_count()}
    log("sweep: plain loop in one process (atlas cases, dispersion chunks)")
    solve(case_problem("min-time-reversal", {"speed_mps": speeds[0], "h_m": 5000.0}), **SOLVER)  # warm-up
    t0 = time.perf_counter()
    for v in speeds:
        solve(case_problem("min-time-reversal", {"speed_mps": v, "h_m": 5000.0}), **SOLVER)
    loop_atlas = time.perf_counter() - t0
    inputs = draw_inputs(ds, samples, 1)
    fly_chunk(ds, 0, {k: v[:10] for k, v in inputs.items()})  # warm-up
    t0 = time.perf_counter()
    for s in range(0, samples, chunk):
        fly_chunk(ds, s, {k: v[s:s + chunk] for k, v in inputs.items()}, numba_threads=1)
    loop_disp = time.perf_counter() - t0
    out["plain_loop"] = {"atlas_s": loop_atlas, "atlas_per_case_s": loop_atlas / len(speeds),
                         "dispersions_s": loop_disp, "dispersions_samples_per_s": samples / loop_disp}
    out["dask"] = []
    for n in (1, 2):
        log(f"sweep: LocalCluster with {n} worker(s)")
        lc, c, start = _cluster(n)
        try:
            row: dict[str, Any] = {"workers": n, "cluster_start_s": start, **_overhead(c, 200 if quick else 1000)}
            t0 = time.perf_counter()
            table = atlas("min-time-reversal", grid, solver=SOLVER, warm_start=False, client=c)
            t = time.perf_counter() - t0
            row.update(atlas_s=t, atlas_cases_per_s=len(speeds) / t, atlas_per_case_s=t / len(speeds),
                       atlas_solved=sum(s == "solved" for s in table.column("status").to_pylist()))
            with tempfile.TemporaryDirectory() as tmp:  # no reuse: a fresh --out each time
                t0 = time.perf_counter()
                dispersions(ds, samples, seed=1, chunk_size=chunk, client=c, out=tmp)
                t = time.perf_counter() - t0
            row.update(dispersions_s=t, dispersions_samples_per_s=samples / t)
            out["dask"].append(row)
        finally:
            c.close()
            lc.close()
    one = out["dask"][0]
    for row in out["dask"]:
        row["atlas_speedup_vs_1_worker"] = one["atlas_s"] / row["atlas_s"]
        row["atlas_cost_vs_plain_loop"] = row["atlas_per_case_s"] * row["workers"] / out["plain_loop"]["atlas_per_case_s"]
        row["dispersions_speedup_vs_1_worker"] = one["dispersions_s"] / row["dispersions_s"]
    return out


def print_tables(out: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    con = Console()
    pl = out["plain_loop"]
    t = Table(title=f"sweeps on Dask: {out['atlas_cases']} reversal cases ({out['atlas_solver']}), "
                    f"{out['samples']} dispersion samples in chunks of {out['chunk_size']}")
    for c in ("run", "start (s)", "per task (ms)", "round trip (ms)", "atlas (s)", "per case (s)",
              "x 1 worker", "core-s/case vs loop", "dispersions (samples/s)", "x 1 worker"):
        t.add_column(c)
    t.add_row("plain loop, 1 process", "-", "-", "-", f"{pl['atlas_s']:.2f}", f"{pl['atlas_per_case_s']:.2f}", "-",
              "1.00", f"{pl['dispersions_samples_per_s']:.0f}", "-")
    for r in out["dask"]:
        t.add_row(f"LocalCluster {r['workers']} worker(s)", f"{r['cluster_start_s']:.2f}", f"{r['per_task_ms']:.2f}",
                  f"{r['round_trip_ms_min']:.2f}", f"{r['atlas_s']:.2f}", f"{r['atlas_per_case_s']:.2f}",
                  f"{r['atlas_speedup_vs_1_worker']:.2f}", f"{r['atlas_cost_vs_plain_loop']:.2f}",
                  f"{r['dispersions_samples_per_s']:.0f}", f"{r['dispersions_speedup_vs_1_worker']:.2f}")
    con.print(t)
