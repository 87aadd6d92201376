"""``--format`` on ``allattitude fly`` and ``allattitude optimize``: the files are written and read back;
a bad format or origin is one stderr line, exit 2, before anything is flown or solved."""

from __future__ import annotations

import csv
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from allattitude.cli import main
from allattitude.export import GeoReference, lonlat_to_ned

from .acmi_reader import read_acmi, transform

#: the small problem file of the optimize CLI tests
PROBLEM = (Path(__file__).parents[1] / "data" / "climb_5km.toml").read_text(encoding="utf-8")


def _csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array([[float(v) for v in r] for r in rows[1:]])


def test_fly_format_writes_parquet_acmi_kml_beside_the_csv(tmp_path, capsys):
    out = tmp_path / "roll"
    assert main(["fly", "aileron_roll", "--out", str(out), "--format", "parquet,acmi,kml",
                 "--origin", "46.5,6.6"]) == 0
    stdout = capsys.readouterr().out
    for name in ("trajectory.csv", "trajectory.parquet", "trajectory.txt.acmi", "trajectory.kml"):
        assert (out / name).stat().st_size > 0, name
    assert f"wrote {out / 'trajectory.parquet'}, {out / 'trajectory.txt.acmi'}, {out / 'trajectory.kml'}" in stdout
    head, data = _csv(out / "trajectory.csv")
    table = pq.read_table(out / "trajectory.parquet")
    assert table.column_names == head
    assert np.array_equal(np.column_stack([table.column(c).to_numpy() for c in head]), data, equal_nan=True)
    ref = GeoReference(46.5, 6.6)
    doc = read_acmi((out / "trajectory.txt.acmi").read_text(encoding="utf-8"))
    assert len(doc.frames) == len(data) and doc.frames[0]["Name"] == "Horizontal (aileron) roll — quaternion"
    tr = np.array([transform(f) for f in doc.frames])
    north, east = lonlat_to_ned(6.6 + tr[:, 0], 46.5 + tr[:, 1], ref)
    assert np.max(np.abs(north - data[:, head.index("x_m")])) < 1e-3
    assert np.max(np.abs(east - data[:, head.index("y_m")])) < 1e-3
    # an aileron roll: the roll angle goes all the way round, right wing down first
    roll = tr[:, 3]
    assert roll.max() > 170 and roll.min() < -170 and roll[np.argmax(np.abs(roll) > 10)] > 0
    coords = [c.text.split() for c in ET.parse(out / "trajectory.kml").getroot()
              .iter("{http://www.google.com/kml/ext/2.2}coord")]
    assert len(coords) == len(data)


@pytest.mark.parametrize("args, needle", [
    (["--format", "bogus"], "--format: unknown export format 'bogus'; valid: acmi, csv, kml, parquet"),
    (["--format", "csv,acmi,kmz"], "'kmz'"),
    (["--format", ","], "--format: no export format given"),
    (["--format", "acmi", "--origin", "95,0"], "--origin: reference latitude_deg"),
    (["--origin", "46.5"], "--origin: expected LAT,LON"),
])
def test_fly_bad_format_is_one_line_exit_2(args, needle, tmp_path, capsys):
    out = tmp_path / "never"
    assert main(["fly", "aileron_roll", "--out", str(out), *args]) == 2
    cap = capsys.readouterr()
    lines = cap.err.splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in cap.err, cap.err
    assert not out.exists() and cap.out == ""  # refused before the flight


def test_fly_matrix_refuses_format(tmp_path, capsys):
    assert main(["fly", "matrix", "--out", str(tmp_path / "m"), "--format", "acmi"]) == 2
    assert "apply to one flight" in capsys.readouterr().err


def test_optimize_bad_format_exits_2_before_solving(tmp_path, capsys):
    f = tmp_path / "climb.toml"
    f.write_text(PROBLEM)
    assert main(["optimize", str(f), "--out", str(tmp_path / "o"), "--format", "bogus"]) == 2
    cap = capsys.readouterr()
    assert cap.err.splitlines() == ["allattitude: error: --format: unknown export format 'bogus'; "
                                    "valid: acmi, csv, kml, parquet"]
    assert not (tmp_path / "o").exists()


def test_optimize_format_exports_the_re_flight(tmp_path, capsys):
    f = tmp_path / "climb.toml"
    f.write_text(PROBLEM)
    out = tmp_path / "o"
    rc = main(["optimize", str(f), "--out", str(out), "--no-figures", "--format", "csv,parquet,acmi,kml"])
    stdout = capsys.readouterr().out
    assert rc == 0, stdout
    for name in ("trajectory.parquet", "trajectory.txt.acmi", "trajectory.kml"):
        assert str(out / name) in stdout.splitlines()
    head, data = _csv(out / "trajectory.csv")
    assert "alpha_rad" in head
    doc = read_acmi((out / "trajectory.txt.acmi").read_text(encoding="utf-8"))
    assert len(doc.frames) == len(data) and doc.frames[0]["Name"] == "climb-5km - vertical_plane"
    tr = np.array([transform(f) for f in doc.frames])
    # the re-flight records alpha: the drawn attitude is the body's, pitch = flight path + alpha (no bank)
    gamma, alpha = data[:, head.index("flight_path_rad")], data[:, head.index("alpha_rad")]
    assert "attitude body axes" in doc.globals["Comments"]
    assert np.allclose(tr[:, 4], np.degrees(gamma + alpha), atol=1e-5)
    assert np.allclose([float(fr["AOA"]) for fr in doc.frames], np.degrees(alpha), atol=1e-5)
    assert pq.read_table(out / "trajectory.parquet").column_names == head
