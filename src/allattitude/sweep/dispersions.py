"""Monte-Carlo dispersions: one scenario flown with dispersed inputs, in chunks of ``simulate_batch``.

A dispersion scenario is a scenario file (:mod:`allattitude.flight.scenario`) with one more
table, ``[dispersions]``: each key is a dispersed input, each value its distribution, an offset
added to the scenario's nominal value::

    [dispersions]
    mass_kg = { dist = "normal", sigma = 400.0 }          # kg about the initial mass
    thrust_factor = { dist = "uniform", low = -0.05, high = 0.05 }   # about 1
    speed_mps = { dist = "normal", sigma = 5.0, mean = 0.0 }
    h_m = { dist = "normal", sigma = 50.0 }
    heading_deg = { dist = "normal", sigma = 1.0 }
    flight_path_deg = { dist = "normal", sigma = 0.5 }
    bank_deg = { dist = "normal", sigma = 2.0 }
    control_delay_s = { dist = "uniform", low = 0.0, high = 0.3 }    # every control node later

Keys are those of :data:`DISPERSION_KEYS`; ``dist`` is ``"normal"`` (``sigma`` >= 0, optional
``mean``, default 0) or ``"uniform"`` (``low`` <= ``high``).  The flight must be one that
:func:`~allattitude.flight.simulate.simulate_batch` flies (fixed step; quaternion, euler or
vertical_plane).

Reproducibility: input ``k`` of sample ``i`` is the ``i``-th draw of its own stream,
``numpy.random.default_rng(SeedSequence(seed, spawn_key=(k,)))``, drawn on the client before any
task runs; chunks only fly the rows they are given, and every row of ``simulate_batch`` is
computed independently of the others.  So one seed gives the same table whatever the chunk
size or worker count, and the first N samples of a larger run are the N samples of a smaller one.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import tomllib
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ..errors import ConfigError, InputError, IntegrationError
from .engine import Progress, ProgressCallback, check_sweep_size, content_key, open_client, worker_name

__all__ = ["dispersions", "load_dispersion_scenario", "load_dispersion_scenario_text", "DispersionScenario",
           "Distribution", "draw_inputs", "fly_chunk", "quantiles", "DISPERSION_KEYS", "QUANTITY_COLUMNS",
           "DEFAULT_QUANTILES"]

#: Dispersed inputs, in the order of their random streams.
DISPERSION_KEYS = ("mass_kg", "thrust_factor", "speed_mps", "h_m", "heading_deg", "flight_path_deg", "bank_deg",
                   "control_delay_s")
#: Final quantities of each sample (columns ``final_<name>``) and the derived ones.
QUANTITY_COLUMNS = ("final_t_s", "final_x_m", "final_y_m", "final_h_m", "final_speed_mps", "final_heading_deg",
                    "final_flight_path_deg", "final_bank_deg", "final_mass_kg", "min_h_m", "altitude_loss_m")
DEFAULT_QUANTILES = (0.01, 0.5, 0.99)
#: Samples kept per row for the minimum altitude (every k-th step, at most this many).
_MIN_ALTITUDE_SAMPLES = 1000


@dataclass(frozen=True)
class Distribution:
    """A dispersed input's offset distribution."""

    dist: str
    a: float  # normal: mean; uniform: low
    b: float  # normal: sigma; uniform: high

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        if self.dist == "normal":
            return self.a + self.b * rng.standard_normal(n)
        return rng.uniform(self.a, self.b, n)

    def describe(self) -> dict[str, Any]:
        return ({"dist": "normal", "mean": self.a, "sigma": self.b} if self.dist == "normal"
                else {"dist": "uniform", "low": self.a, "high": self.b})


@dataclass(frozen=True)
class DispersionScenario:
    """A scenario and the distributions of its dispersed inputs."""

    scenario: Any
    dispersions: dict[str, Distribution]
    source: str

    def fingerprint(self) -> dict[str, Any]:
        """The parsed scenario document and the distributions (what every result depends on)."""
        return {"scenario": self.scenario.raw, "dispersions": {k: d.describe() for k, d in self.dispersions.items()}}


def _dispersions_table(d: Any, source: str) -> dict[str, Distribution]:
    from ..tomlio import TomlTable

    top = TomlTable(d, "dispersions", source)
    out: dict[str, Distribution] = {}
    for k in list(top.data):
        if k not in DISPERSION_KEYS:
            raise top.error(k, f"unknown dispersed input (valid: {', '.join(DISPERSION_KEYS)})")
        t = TomlTable(top.value(k, True), f"dispersions.{k}", source)
        kind = t.string("dist", choices=("normal", "uniform"))
        if kind == "normal":
            mean = t.number("mean", required=False, default=0.0)
            sigma = t.number("sigma", ge=0.0)
            out[k] = Distribution("normal", float(mean), float(sigma))
        else:
            low = t.number("low")
            high = t.number("high")
            if high < low:
                raise t.error("high", f"must be >= low ({low:g}), got {high:g}")
            out[k] = Distribution("uniform", float(low), float(high))
        t.finish()
    top.finish()
    if not out:
        raise top.error(None, "no dispersed input (give at least one of " + ", ".join(DISPERSION_KEYS) + ")")
    return out


def load_dispersion_scenario_text(text: str, source: str = "<string>") -> DispersionScenario:
    """Parse a dispersion scenario from TOML ``text`` (errors name ``source`` and the key)."""
    from ..flight.batch import BATCH_FORMULATIONS
    from ..flight.scenario import scenario_from_mapping

    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: invalid TOML: {exc}") from None
    if "dispersions" not in doc:
        raise ConfigError(f"{source}: dispersions: missing required table [dispersions]")
    disp = _dispersions_table(doc.pop("dispersions"), source)
    scn = scenario_from_mapping(doc, source)
    if scn.run.formulation not in BATCH_FORMULATIONS:
        raise ConfigError(f"{source}: run.formulation: dispersions fly batches, which need one of "
                          f"{', '.join(BATCH_FORMULATIONS)}; got {scn.run.formulation!r}")
    if scn.run.adaptive:
        raise ConfigError(f"{source}: run.adaptive: dispersions fly fixed-step batches; set adaptive = false")
    return DispersionScenario(scenario=scn, dispersions=disp, source=source)


def load_dispersion_scenario(path: str | os.PathLike[str]) -> DispersionScenario:
    """Read a dispersion scenario file (module docstring); ConfigError naming file and key."""
    from ..tomlio import read_text_file

    p = os.fspath(path)
    return load_dispersion_scenario_text(read_text_file(p, "scenario file"), p)


def draw_inputs(ds: DispersionScenario, samples: int, seed: int) -> dict[str, np.ndarray]:
    """Every sample's inputs (actual values, not offsets): ``in_<key>`` for every key of
    :data:`DISPERSION_KEYS` (undispersed ones at their nominal value)."""
    scn = ds.scenario
    ini = scn.initial
    nominal = {"mass_kg": ini.resolved_mass_kg(scn.aircraft), "thrust_factor": 1.0, "speed_mps": ini.speed_mps,
               "h_m": ini.h_m, "heading_deg": math.degrees(ini.heading_rad),
               "flight_path_deg": math.degrees(ini.flight_path_rad), "bank_deg": math.degrees(ini.bank_rad),
               "control_delay_s": 0.0}
    out: dict[str, np.ndarray] = {}
    for k_index, k in enumerate(DISPERSION_KEYS):
        values = np.full(samples, float(nominal[k]))
        d = ds.dispersions.get(k)
        if d is not None:
            rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(k_index,)))
            values = values + d.draw(rng, samples)
        out[f"in_{k}"] = values
    return out


def fly_chunk(ds: DispersionScenario, start: int, inputs: Mapping[str, np.ndarray],
              numba_threads: int | None = 1) -> dict[str, Any]:
    """Fly one chunk of samples (the task function): ``simulate_batch`` over its rows.

    Parameters
    ----------
    ds : DispersionScenario
    start : int
        Number of the chunk's first sample.
    inputs : mapping
        ``in_<key>`` arrays of the chunk (:func:`draw_inputs`).
    numba_threads : int, optional
        Threads of the batch in this task (default 1: the cluster's workers are the parallelism).

    Returns
    -------
    dict
        Columns ``sample``, the inputs, ``status``, ``reason``, ``steps``, :data:`QUANTITY_COLUMNS`,
        ``worker``; rows with a physical input the batch refuses (a mass <= 0, ...) have status
        ``error`` and the reason.
    """
    from ..flight.batch import simulate_batch
    from ..flight.controls import ControlSchedule
    from ..flight.eom import get_formulation
    from ..flight.eom import Env, Mode

    if numba_threads is not None:
        import numba

        # numba.config defines NUMBA_NUM_THREADS at import time, from the environment: no hint knows it
        cores = numba.config.NUMBA_NUM_THREADS  # type: ignore[attr-defined]
        numba.set_num_threads(max(1, min(int(numba_threads), cores)))
    scn = ds.scenario
    n = len(inputs["in_mass_kg"])
    cols: dict[str, Any] = {"sample": np.arange(start, start + n, dtype=np.int64)}
    cols.update({k: np.asarray(v, float) for k, v in inputs.items()})
    cols.update({k: np.full(n, np.nan) for k in QUANTITY_COLUMNS})
    cols["status"] = np.array(["error"] * n, dtype=object)
    cols["reason"] = np.array([""] * n, dtype=object)
    cols["steps"] = np.zeros(n, dtype=np.int64)
    cols["worker"] = np.array([worker_name()] * n, dtype=object)
    ini = scn.initial
    sched = scn.controls
    form_name = scn.run.formulation
    options = {"normalize": scn.run.normalize} if form_name == "quaternion" else {}
    # physically impossible draws are that row's error, the others fly
    ok = ((cols["in_mass_kg"] > 0) & (cols["in_thrust_factor"] > 0) & (cols["in_speed_mps"] > 0)
          & (np.abs(cols["in_flight_path_deg"]) <= 90.0))
    cols["reason"][~ok] = "input out of range (mass, thrust factor or speed <= 0, or |flight path| > 90 deg)"
    rows = np.flatnonzero(ok)
    if rows.size == 0:
        return cols
    initials = [dataclasses.replace(ini, speed_mps=float(cols["in_speed_mps"][i]), h_m=float(cols["in_h_m"][i]),
                                    heading_rad=math.radians(cols["in_heading_deg"][i]),
                                    flight_path_rad=math.radians(cols["in_flight_path_deg"][i]),
                                    bank_rad=math.radians(cols["in_bank_deg"][i]), mass_kg=None) for i in rows]
    delays = cols["in_control_delay_s"][rows]
    if np.any(delays != 0.0):
        controls: Any = [ControlSchedule(sched.t_s + d, interpolation=sched.interpolation, **sched.nodes)
                         for d in delays]
    else:
        controls = sched
    n_steps = int(math.ceil(scn.run.duration_s / scn.run.step_s))
    stride = max(1, n_steps // _MIN_ALTITUDE_SAMPLES)
    try:
        batch = simulate_batch(form_name, scn.aircraft, initials, controls, scn.run.duration_s, scn.run.step_s,
                               keep=stride, mass_kg=cols["in_mass_kg"][rows],
                               thrust_factor=cols["in_thrust_factor"][rows], integrator=scn.run.integrator,
                               wind=scn.wind, turbulence=scn.turbulence,
                               turbulence_rows=None if scn.turbulence is None else cols["sample"][rows], **options)
    except (InputError, ValueError) as exc:
        cols["reason"][rows] = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
        return cols
    form = get_formulation(form_name, **options)
    env = Env(aircraft=scn.aircraft, controls=controls if isinstance(controls, ControlSchedule) else controls[0])
    # initial() binds the run's settings the states are read with (vertical_plane: the plane, from the
    # initial heading, which every row shares: simulate_batch refuses others), as in simulate_batch
    form.initial(initials[0], float(cols["in_mass_kg"][rows[0]]), env, 0.0)
    std = form.standard_arrays(batch.final_t_s, batch.final_states, Mode(), env)
    assert std is not None, f"{form_name}: every batch formulation provides standard_arrays"
    h_index = batch.state_names.index("h_m")
    h_rec = np.where(batch.valid, batch.states[:, :, h_index], np.nan)
    min_h = np.fmin(np.nanmin(h_rec, axis=1), std["h_m"])
    cols["final_t_s"][rows] = batch.final_t_s
    for name in ("x_m", "y_m", "h_m", "speed_mps", "mass_kg"):
        cols[f"final_{name}"][rows] = std[name]
    for name in ("heading", "flight_path", "bank"):
        cols[f"final_{name}_deg"][rows] = np.degrees(std[f"{name}_rad"])
    cols["min_h_m"][rows] = min_h
    cols["altitude_loss_m"][rows] = cols["in_h_m"][rows] - min_h
    cols["status"][rows] = batch.status
    cols["reason"][rows] = batch.reason
    cols["steps"][rows] = batch.steps
    return cols


def quantiles(table: Any, q: tuple[float, ...] = DEFAULT_QUANTILES) -> dict[str, Any]:
    """Quantiles of :data:`QUANTITY_COLUMNS` over the samples that flew (status not failed/error).

    Returns
    -------
    dict
        ``{"quantiles": [...], "flown": n, "failed": n, "columns": {name: [values]}}``.
    """
    status = np.asarray(table.column("status").to_pylist(), dtype=object)
    flown = ~np.isin(status, ["failed", "error"])
    out: dict[str, Any] = {"quantiles": list(q), "samples": int(status.size), "flown": int(flown.sum()),
                           "failed": int((~flown).sum()), "columns": {}}
    for name in QUANTITY_COLUMNS:
        v = np.asarray(table.column(name).to_numpy(zero_copy_only=False), float)[flown]
        out["columns"][name] = [float(x) for x in np.quantile(v, q)] if v.size else [math.nan] * len(q)
    return out


def dispersions(scenario: Any, samples: int, *, seed: int = 0, chunk_size: int = 250,
                out: str | os.PathLike[str] | None = None, client: Any = None, scheduler: str | None = None,
                workers: int | None = None, progress: ProgressCallback | None = None) -> Any:
    """Fly ``samples`` dispersed copies of a scenario on a Dask cluster; one row per sample.

    Parameters
    ----------
    scenario : path or DispersionScenario
        A dispersion scenario file (module docstring).
    samples : int
        Number of samples (>= 1).
    seed : int
        Seed of the input streams; the table depends on it alone (not on chunks or workers).
    chunk_size : int
        Samples per task (one ``simulate_batch`` each).
    out : path, optional
        Writes ``dispersions.parquet``, ``quantiles.json`` and ``chunks/<key>.parquet`` (finished
        chunks, reused by a rerun with the same inputs).
    client, scheduler, workers
        Where to run (:func:`~allattitude.sweep.engine.open_client`).
    progress : callable, optional
        Called with a :class:`~allattitude.sweep.engine.Progress` (counting chunks).

    Returns
    -------
    pyarrow.Table
        Sorted by sample; the run's quantiles are in the schema metadata
        (``allattitude.sweep`` key, JSON) and in ``out/quantiles.json``.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    for name, v, lo in (("samples", samples, 1), ("chunk_size", chunk_size, 1), ("seed", seed, 0)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
            raise InputError(f"{name}: expected an integer >= {lo}, got {v!r}")
    check_dispersion_size(int(samples), int(chunk_size))
    ds = scenario if isinstance(scenario, DispersionScenario) else load_dispersion_scenario(scenario)
    from .._validate import check_work

    check_work("sweep dispersions: every sample", math.ceil(ds.scenario.run.duration_s / ds.scenario.run.step_s), 0.0,
               count=("duration / step", ds.scenario.run.duration_s, ds.scenario.run.step_s))
    inputs = draw_inputs(ds, int(samples), int(seed))
    fp = ds.fingerprint()
    chunks = []
    for start in range(0, int(samples), int(chunk_size)):
        part = {k: v[start:start + int(chunk_size)] for k, v in inputs.items()}
        key = content_key("dispersion-chunk", {"scenario": fp, "start": start, "inputs": part})
        chunks.append((start, part, key))
    out_dir = None if out is None else os.fspath(out)
    done: dict[int, Any] = {}
    reused = 0
    if out_dir is not None:
        for start, _, key in chunks:
            path = os.path.join(out_dir, "chunks", f"{key}.parquet")
            if os.path.isfile(path):
                try:
                    done[start] = pq.read_table(path)
                    reused += 1
                except (OSError, pa.ArrowInvalid):
                    pass
    prog = Progress(total=len(chunks), done=len(done), reused=reused)
    todo = [c for c in chunks if c[0] not in done]
    if todo:
        with open_client(client, scheduler, workers) as cl:
            from distributed import as_completed

            futs = {cl.submit(fly_chunk, ds, start, part, key=f"dispersion-chunk-{key}", pure=False): (start, part, key)
                    for start, part, key in todo}
            prog.running = len(futs)
            if progress is not None:
                progress(prog)
            for fut in as_completed(list(futs)):
                start, part, key = futs[fut]
                try:
                    cols = fut.result()
                except Exception as exc:  # noqa: BLE001 - a lost chunk is rows with the reason, never missing
                    cols = _error_chunk(start, part, f"{type(exc).__name__}: {' '.join(str(exc).split())}")
                t = _table(cols)
                done[start] = t
                if out_dir is not None and not bool(np.all(np.asarray(cols["status"]) == "error")):
                    os.makedirs(os.path.join(out_dir, "chunks"), exist_ok=True)
                    path = os.path.join(out_dir, "chunks", f"{key}.parquet")
                    pq.write_table(t, path + ".tmp")
                    os.replace(path + ".tmp", path)
                prog.done += 1
                n_bad = int(np.sum(np.isin(np.asarray(cols["status"], dtype=object), ["failed", "error"])))
                prog.failed += n_bad > 0
                prog.running = len(futs) - (prog.done - prog.reused)
                prog.last = {"start": start, "rows": len(cols["sample"]), "failed_rows": n_bad}
                if progress is not None:
                    progress(prog)
        if all(bool(np.all(np.asarray(done[s].column("status").to_pylist()) == "error")) for s, _, _ in chunks):
            # a set-up fault that every chunk met: no table of error rows in place of an earlier good one
            reason = done[chunks[0][0]].column("reason")[0].as_py()
            raise IntegrationError(f"dispersions {ds.source}: every sample failed before flying ({int(samples)} "
                                   f"samples; sample 0: {reason}); no table was written")
    elif progress is not None:
        progress(prog)
    table = pa.concat_tables([done[s] for s, _, _ in chunks])
    qs = quantiles(table)
    meta = {"kind": "dispersions", "source": ds.source, "samples": int(samples), "seed": int(seed),
            "dispersions": fp["dispersions"], "quantiles": qs}
    table = table.replace_schema_metadata({"allattitude.sweep": json.dumps(meta)})
    if out_dir is not None:
        os.makedirs(out_dir, exist_ok=True)
        path = os.path.join(out_dir, "dispersions.parquet")
        pq.write_table(table, path + ".tmp")
        os.replace(path + ".tmp", path)
        from .._jsonutil import to_jsonable

        with open(os.path.join(out_dir, "quantiles.json"), "w", encoding="utf-8") as fh:
            json.dump(to_jsonable(meta), fh, indent=1)
            fh.write("\n")
    return table


def check_dispersion_size(samples: int, chunk_size: int) -> None:
    """WorkLimitError at once for more samples, or chunks (tasks), than the sweep limits allow
    (:func:`~allattitude.sweep.engine.check_sweep_size`)."""
    check_sweep_size("dispersions", samples, "samples", "", samples=True)
    check_sweep_size("dispersions", -(-samples // chunk_size), "tasks", f"{samples:.3g} samples in chunks of "
                     f"{chunk_size} =")


def _error_chunk(start: int, part: Mapping[str, np.ndarray], reason: str) -> dict[str, Any]:
    n = len(part["in_mass_kg"])
    cols: dict[str, Any] = {"sample": np.arange(start, start + n, dtype=np.int64)}
    cols.update({k: np.asarray(v, float) for k, v in part.items()})
    cols.update({k: np.full(n, np.nan) for k in QUANTITY_COLUMNS})
    cols.update(status=np.array(["error"] * n, dtype=object), reason=np.array([reason] * n, dtype=object),
                steps=np.zeros(n, dtype=np.int64), worker=np.array([""] * n, dtype=object))
    return cols


def _table(cols: Mapping[str, Any]) -> Any:
    import pyarrow as pa

    order = ["sample", *(f"in_{k}" for k in DISPERSION_KEYS), "status", "reason", "steps", *QUANTITY_COLUMNS,
             "worker"]
    arrays = []
    for k in order:
        v = cols[k]
        if k in ("status", "reason", "worker"):
            arrays.append(pa.array([str(s) for s in v], type=pa.string()))
        elif k in ("sample", "steps"):
            arrays.append(pa.array(np.asarray(v, dtype=np.int64)))
        else:
            arrays.append(pa.array(np.asarray(v, dtype=np.float64)))
    return pa.table(arrays, names=order)
