"""`allattitude sweep`: runs on a given scheduler address; bad grids and scenarios are one line, exit 2."""

from __future__ import annotations

import subprocess
import sys

import pyarrow.parquet as pq
import pytest

from allattitude.cli import main

from .conftest import SCENARIO


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "allattitude", *args], capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("args, needle", [
    (["atlas", "min-time-reversal", "--grid", "speed_mps=150:350"], "three fields"),
    (["atlas", "min-time-reversal", "--grid", "speed_mps=1:2:0"], "COUNT must be >= 1"),
    (["atlas", "min-time-reversal", "--grid", "mach=0.5,0.6"], "unknown parameter 'mach'"),
    (["atlas", "no-such-problem", "--grid", "h_m=1000"], "unknown problem 'no-such-problem'"),
    (["atlas", "min-time-reversal", "--grid", "h_m=1000", "--scheduler", "localhost:1"], "scheduler"),
    (["dispersions", "missing.toml", "--samples", "4"], "missing.toml: cannot read"),
    (["dispersions", "{bad}", "--samples", "4"], "dispersions.wind_mps: unknown dispersed input"),
    (["dispersions", "{ok}", "--samples", "0"], "--samples: must be >= 1"),
])
def test_user_errors_are_one_line_exit_2(args, needle, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SCENARIO + "wind_mps = { dist = \"normal\", sigma = 1.0 }\n")
    ok = tmp_path / "ok.toml"
    ok.write_text(SCENARIO)
    args = [a.replace("{bad}", str(bad)).replace("{ok}", str(ok)) for a in args]
    p = _run("sweep", *args, "--out", str(tmp_path / "out"))
    assert "Traceback" not in p.stderr, p.stderr
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = p.stderr.splitlines()
    assert len(lines) == 1 and needle in lines[0], p.stderr


def test_both_sweeps_on_a_given_scheduler(cluster, tmp_path, capsys):
    scn = tmp_path / "scn.toml"
    scn.write_text(SCENARIO)
    out = tmp_path / "disp"
    assert main(["sweep", "dispersions", str(scn), "--samples", "12", "--chunk-size", "5", "--seed", "2",
                 "--scheduler", cluster.scheduler_address, "--out", str(out)]) == 0
    assert pq.read_table(out / "dispersions.parquet").num_rows == 12
    assert (out / "dispersions.png").stat().st_size > 0 and (out / "quantiles.json").exists()
    text = capsys.readouterr().out
    assert "12/12 flown" in text and "altitude_loss_m" in text
    out = tmp_path / "atlas"
    assert main(["sweep", "atlas", "min-time-reversal", "--grid", "speed_mps=250", "--grid", "h_m=5000",
                 "--nodes", "12", "--refine", "0", "--scheduler", cluster.scheduler_address, "--out", str(out)]) == 0
    row = pq.read_table(out / "atlas.parquet").to_pylist()[0]
    assert row["status"] == "solved" and row["worker"].startswith("tcp://127.0.0.1:")
    assert (out / "atlas_tf_shape.png").stat().st_size > 0
    assert "1/1 solved" in capsys.readouterr().out
