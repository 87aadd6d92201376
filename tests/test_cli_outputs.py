"""Issue 13 item 7: an ``--out`` folder always holds one run, whole (``allattitude._output.output_dir``).

Before the fix a failed rerun into an existing folder left the new ``trajectory.csv`` beside the old
``summary.json``, two runs 0.4 s apart left the CSV of one and the summary of the other, input
errors left an empty ``--out`` folder behind, and ``--out ""`` wrote into the current folder.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import subprocess
import sys
import threading
from importlib import resources
from pathlib import Path

import pytest

from allattitude._output import MARKER, output_dir
from allattitude.cli import main
from allattitude.errors import InputError

BASE = resources.files("allattitude.flight").joinpath("data/scenario_user_level_turn.toml").read_text("utf-8")


def _scenario(tmp_path: Path, name: str, duration: float) -> Path:
    p = tmp_path / f"{name}.toml"
    p.write_text(BASE.replace("duration_s = 30.0", f"duration_s = {duration}").replace("step_s = 0.01", "step_s = 0.05"))
    return p


def _snapshot(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir()) if p.is_file()}


def _siblings(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.parent.iterdir() if p.name.startswith(f".{folder.name}."))


def _last_t(csv_path: Path) -> float:
    with open(csv_path, newline="") as fh:
        rows = list(csv.reader(fh))
    return float(rows[-1][0])


def test_a_failed_rerun_leaves_the_old_run_whole(tmp_path, monkeypatch, capsys):
    out = tmp_path / "o"
    assert main(["fly", "--scenario", str(_scenario(tmp_path, "a", 2.0)), "--out", str(out)]) == 0
    before = _snapshot(out)
    assert {"trajectory.csv", "summary.json", MARKER} <= set(before)

    import allattitude.report.flight_figures as ff

    def boom(*a, **k):  # fails after trajectory.csv and the first figure of the new run are written
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(ff, "plot_path_3d", boom)
    assert main(["fly", "--scenario", str(_scenario(tmp_path, "b", 3.0)), "--out", str(out)]) == 2
    assert "No space left" in capsys.readouterr().err
    assert _snapshot(out) == before  # the old run, whole: no new trajectory.csv beside the old summary
    assert _siblings(out) == []  # no temporary folder left behind


def test_input_errors_leave_no_out_folder(tmp_path, capsys):
    for args in (["fly", "nope"], ["fly", "--scenario", str(tmp_path / "missing.toml")],
                 ["fly", "--scenario", str(_scenario(tmp_path, "a", 1e308))]):
        out = tmp_path / "new" / "deeper" / "o"
        assert main([*args, "--out", str(out)]) == 2
        assert not (tmp_path / "new").exists(), args  # not even the parents
    capsys.readouterr()


@pytest.mark.parametrize("out", ["", "."])
def test_out_must_name_a_folder(tmp_path, monkeypatch, capsys, out):
    monkeypatch.chdir(tmp_path)
    assert main(["fly", "aileron_roll", "--out", out]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "current folder" in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_a_folder_allattitude_did_not_write_is_never_replaced(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    assert main(["fly", "aileron_roll", "--out", str(out)]) == 2
    assert "notes.txt" in capsys.readouterr().err
    assert [p.name for p in out.iterdir()] == ["notes.txt"]


def test_output_dir_two_interleaved_runs_leave_one_run_whole(tmp_path):
    """Run A starts first and finishes last: the folder holds A's files only (B's are gone whole)."""
    target = tmp_path / "o"
    a_started, b_done = threading.Event(), threading.Event()

    def run_a():
        with output_dir(target, command="A") as d:
            (d / "part1.txt").write_text("A")
            a_started.set()
            b_done.wait(10)
            (d / "part2.txt").write_text("A")

    t = threading.Thread(target=run_a)
    t.start()
    a_started.wait(10)
    with output_dir(target, command="B") as d:
        for name in ("part1.txt", "part2.txt", "only_b.txt"):
            (d / name).write_text("B")
    assert {p.name: p.read_text() for p in target.iterdir() if p.name != MARKER} == \
        {"part1.txt": "B", "part2.txt": "B", "only_b.txt": "B"}
    b_done.set()
    t.join()
    assert {p.name: p.read_text() for p in target.iterdir() if p.name != MARKER} == {"part1.txt": "A", "part2.txt": "A"}
    assert json.loads((target / MARKER).read_text())["command"] == "A"
    assert _siblings(target) == []


def test_two_fly_runs_into_the_same_folder_leave_one_runs_files(tmp_path):
    """Two concurrent processes (2 s and 3 s flights): CSV, summary and marker all come from one run."""
    out = tmp_path / "o"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    procs = [subprocess.Popen([sys.executable, "-m", "allattitude", "fly", "--scenario",
                               str(_scenario(tmp_path, name, d)), "--out", str(out)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
             for name, d in (("two", 2.0), ("three", 3.0))]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
    summary = json.loads((out / "summary.json").read_text())
    marker = json.loads((out / MARKER).read_text())
    t_csv = _last_t(out / "trajectory.csv")
    assert summary["t_end_s"] == pytest.approx(t_csv)
    assert summary["scenario"] in marker["command"]  # the marker names the same run's scenario
    assert _siblings(out) == []


def test_resumable_caches_survive_a_failed_run(tmp_path):
    target = tmp_path / "atlas"
    with output_dir(target, reuse=("cases",)) as d:
        (d / "cases" / "k1").mkdir(parents=True)
        (d / "cases" / "k1" / "row.json").write_text("1")
        (d / "atlas.parquet").write_text("run 1")
    with pytest.raises(RuntimeError):
        with output_dir(target, reuse=("cases",)) as d:
            assert (d / "cases" / "k1" / "row.json").read_text() == "1"  # carried over
            (d / "cases" / "k2").mkdir()
            (d / "cases" / "k2" / "row.json").write_text("2")
            (d / "atlas.parquet").write_text("run 2, half written")
            raise RuntimeError("interrupted")
    assert (target / "atlas.parquet").read_text() == "run 1"  # the old run's table, whole
    assert sorted(os.listdir(target / "cases")) == ["k1", "k2"]  # and this run's finished case, for the next
    # a first run that fails keeps only its cache (no table), marked incomplete
    fresh = tmp_path / "fresh"
    with pytest.raises(KeyboardInterrupt):
        with output_dir(fresh, reuse=("cases",)) as d:
            (d / "cases" / "k1").mkdir(parents=True)
            (d / "atlas.parquet").write_text("half")
            raise KeyboardInterrupt
    assert sorted(os.listdir(fresh)) == [MARKER, "cases"]
    assert json.loads((fresh / MARKER).read_text())["complete"] is False
    assert _siblings(fresh) == [] and _siblings(target) == []


def test_a_report_whose_parts_failed_is_still_written_whole(tmp_path, monkeypatch, capsys):
    import allattitude.report.build as rb

    def fake_build(out_dir, quick=False, parts=None, **kw):
        (Path(out_dir) / "index.html").write_text("<p>part x failed</p>")
        raise rb.ReportError(f"report parts failed: x; see {Path(out_dir) / 'index.html'}")

    monkeypatch.setattr(rb, "build_report", fake_build)
    out = tmp_path / "r"
    assert main(["report", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert str(out / "index.html") in err and ".tmp-" not in err
    assert (out / "index.html").read_text() == "<p>part x failed</p>"


def test_output_dir_refuses_a_file(tmp_path):
    f = tmp_path / "f"
    f.write_text("x")
    with pytest.raises(InputError, match="not a directory"):
        with output_dir(f):
            pass
