"""Issue 20 item 1: a sweep checks its solver options before any cluster starts, and a rerun that
fails never replaces a good table with error rows."""

from __future__ import annotations

import importlib
import logging

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from allattitude.cli import main
from allattitude.errors import ConfigError

atlas_mod = importlib.import_module("allattitude.sweep.atlas")  # the package's `atlas` is the function
disp_mod = importlib.import_module("allattitude.sweep.dispersions")


@pytest.fixture()
def no_cluster(monkeypatch):
    def refuse(*a, **k):
        raise AssertionError("a cluster was started")

    monkeypatch.setattr(atlas_mod, "open_client", refuse)
    monkeypatch.setattr(disp_mod, "open_client", refuse)


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err.strip()


@pytest.mark.parametrize("args, facts", [
    (["--nodes", "0"], ["nodes", "0", "10000"]),
    (["--nodes", "100000"], ["nodes", "100000"]),
    (["--refine", "-1"], ["refine", "-1"]),
    (["--method", "newton"], ["method", "'newton'", "collocation"]),
])
def test_bad_solver_options_are_refused_before_a_cluster(args, facts, no_cluster, tmp_path, capsys):
    rc = main(["sweep", "atlas", "min-time-reversal", "--grid", "h_m=4000,5000", *args, "--out", str(tmp_path / "o")])
    line = _one_line(capsys)
    assert rc == 2, line
    for fact in facts:
        assert fact in line, (fact, line)
    assert not (tmp_path / "o").exists()


def test_bad_solver_options_in_a_config_file(no_cluster, tmp_path, capsys):
    cfg = tmp_path / "atlas.toml"
    cfg.write_text('grid = ["h_m=4000,5000"]\nnodes = 1\n')
    rc = main(["sweep", "atlas", "min-time-reversal", "--config", str(cfg), "--out", str(tmp_path / "o")])
    line = _one_line(capsys)
    assert rc == 2 and "nodes" in line and "1" in line, line


@pytest.mark.parametrize("solver, facts", [
    ({"tol": -1.0}, ["tol", "-1"]),
    ({"refine_tol": float("nan")}, ["refine_tol", "nan"]),
    ({"resim_step_s": 0.5}, ["resim_step_s", "0.5", "0.01"]),
    ({"max_iter": 2**40}, ["max_iter", str(2**40)]),
    ({"formulation": "regularized"}, ["regularized"]),
])
def test_bad_solver_options_of_the_api_before_a_cluster(solver, facts, no_cluster):
    with pytest.raises(ConfigError) as exc:
        atlas_mod.atlas("min-time-reversal", ["h_m=4000,5000"], solver=solver)
    for fact in facts:
        assert fact in str(exc.value), (fact, str(exc.value))


# --- item 1: a failing rerun leaves the good table ------------------------------------------------

@pytest.fixture(scope="module")
def inproc_scheduler():
    """A one-thread cluster inside this process: monkeypatched functions reach its tasks."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None,
                      silence_logs=logging.CRITICAL) as lc:
        yield lc.scheduler_address


def _good_target(out, table_name):
    out.mkdir()
    (out / ".allattitude-output.json").write_text('{"complete": true}\n')
    pq.write_table(pa.table({"status": ["solved"]}), out / table_name)
    return (out / table_name).read_bytes()


def test_a_rerun_whose_every_case_fails_leaves_the_atlas_table(inproc_scheduler, monkeypatch, tmp_path, capsys):
    import allattitude.optimize

    def broken(*a, check_only=False, **k):
        if check_only:  # the checks before the cluster pass: the fault is met by every solve
            return None
        raise RuntimeError("licence server down")

    monkeypatch.setattr(allattitude.optimize, "solve", broken)
    out = tmp_path / "atlas"
    good = _good_target(out, "atlas.parquet")
    rc = main(["sweep", "atlas", "min-time-reversal", "--grid", "h_m=4000,5000", "--nodes", "12", "--refine", "0",
               "--scheduler", inproc_scheduler, "--no-figures", "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert rc == 2 and "every case failed" in err and "RuntimeError: licence server down" in err, err
    assert (out / "atlas.parquet").read_bytes() == good
    assert sorted(p.name for p in tmp_path.iterdir()) == ["atlas"]  # no temporary folder left


def test_a_rerun_whose_every_chunk_fails_leaves_the_dispersions_table(inproc_scheduler, monkeypatch, tmp_path,
                                                                      scenario_file, capsys):
    import allattitude.flight.batch

    def broken(*a, **k):
        raise RuntimeError("numba cache unwritable")

    monkeypatch.setattr(allattitude.flight.batch, "simulate_batch", broken)
    out = tmp_path / "disp"
    good = _good_target(out, "dispersions.parquet")
    rc = main(["sweep", "dispersions", str(scenario_file), "--samples", "6", "--chunk-size", "3",
               "--scheduler", inproc_scheduler, "--no-figures", "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert rc == 2 and "every" in err and "RuntimeError: numba cache unwritable" in err, err
    assert (out / "dispersions.parquet").read_bytes() == good
