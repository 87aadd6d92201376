"""Exports read back: every written file is parsed and compared with the trajectory it came from.

Tolerances follow from what the files store: ACMI positions to 1e-9 deg (0.11 mm on the
mean-radius sphere, so 1 mm is asserted), altitude to 1 mm, angles to 1e-6 deg (1.7e-8 rad, so
the reconstructed attitude must be within 1e-7 rad); KML coordinates to 1e-9 deg and 1 mm;
CSV and Parquet bit for bit.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import xml.etree.ElementTree as ET
from datetime import datetime, timezone
from importlib import resources

import numpy as np
import pyarrow.parquet as pq
import pytest

from allattitude.errors import AllAttitudeError, InputError, NonFiniteError, UnknownNameError
from allattitude.export import (EXPORT_FILES, FORMATS, GeoReference, acmi_text, lonlat_to_ned, parse_formats,
                                parse_reference, write_exports)
from allattitude.export.kml import GX_NS, KML_NS
from allattitude.rotation import attitude_error, dcm_from_quat, quat_from_euler, quat_mul

from .acmi_reader import read_acmi, transform

REF = GeoReference(latitude_deg=46.5, longitude_deg=6.6)


@pytest.fixture(scope="module")
def loop():
    from allattitude.maneuvers.fly import fly_maneuver

    return fly_maneuver("loop", "quaternion").trajectory  # through both verticals, inverted at the top


@pytest.fixture(scope="module")
def turn():
    from allattitude.maneuvers.fly import fly_scenario

    path = resources.files("allattitude.flight") / "data" / "scenario_user_level_turn.toml"
    with resources.as_file(path) as p:
        return fly_scenario(p, None).trajectory  # euler formulation: 60 deg right bank, 2 g level turn


@pytest.fixture(scope="module")
def lazy_eight():
    from allattitude.maneuvers.fly import fly_maneuver

    return fly_maneuver("lazy_eight", "quaternion").trajectory


def _all(loop, turn, lazy_eight):
    return {"loop": loop, "turn": turn, "lazy_eight": lazy_eight}


# ---------------------------------------------------------------------------------------------
# ACMI
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("which", ["loop", "turn", "lazy_eight"])
def test_acmi_reads_back_positions_times_and_attitude(which, loop, turn, lazy_eight, tmp_path):
    traj = _all(loop, turn, lazy_eight)[which]
    paths = write_exports(traj, tmp_path, ["acmi"], reference=REF, name="test, flight")
    assert paths["acmi"].name == "trajectory.txt.acmi"
    doc = read_acmi(paths["acmi"].read_text(encoding="utf-8"))
    assert doc.header == ["FileType=text/acmi/tacview", "FileVersion=2.2"]
    assert doc.globals["ReferenceTime"] == "2000-01-01T12:00:00Z"
    assert float(doc.globals["ReferenceLongitude"]) == 6.6 and float(doc.globals["ReferenceLatitude"]) == 46.5
    assert doc.object_ids == {"100"}
    n = len(traj)
    assert len(doc.frames) == n and np.allclose(doc.times, traj.t_s, rtol=0, atol=1e-6)
    assert doc.frames[0]["Name"] == "test, flight" and doc.frames[0]["Type"] == "Air+FixedWing"
    assert all("Name" not in f for f in doc.frames[1:])
    tr = np.array([transform(f) for f in doc.frames])
    # position: offsets from the reference, back to north/east metres
    north, east = lonlat_to_ned(REF.longitude_deg + tr[:, 0], REF.latitude_deg + tr[:, 1], REF)
    assert np.max(np.abs(north - traj.x_m)) < 1e-3 and np.max(np.abs(east - traj.y_m)) < 1e-3
    assert np.max(np.abs(tr[:, 2] - traj.h_m)) <= 5e-4 + 1e-9
    # attitude: the angles rebuild the trajectory's (wind) attitude
    roll, pitch, yaw = np.radians(tr[:, 3]), np.radians(tr[:, 4]), np.radians(tr[:, 5])
    err = attitude_error(quat_from_euler(yaw, pitch, roll), traj.quat)
    assert np.max(err) < 1e-7, np.max(err)
    assert np.all((tr[:, 5] >= 0) & (tr[:, 5] < 360)) and np.all(np.abs(tr[:, 4]) <= 90)
    tas = np.array([float(f["TAS"]) for f in doc.frames])
    assert np.max(np.abs(tas - traj.speed_mps)) <= 5e-4 + 1e-9


def test_acmi_angles_are_tacviews_conventions(turn):
    """The euler formulation's own states are (heading, flight path, bank): Tacview's yaw (clockwise
    from north), pitch (nose up) and roll (right wing down) must be exactly those, and a right turn
    from north heads east (longitude grows)."""
    doc = read_acmi(acmi_text(turn, reference=REF))
    tr = np.array([transform(f) for f in doc.frames])
    assert turn.formulation == "euler" and np.max(np.abs(turn.flight_path_rad)) < math.radians(80)
    assert np.allclose(tr[:, 3], np.degrees(turn.bank_rad), atol=2e-6)
    assert np.allclose(tr[:, 4], np.degrees(turn.flight_path_rad), atol=2e-6)
    dyaw = (tr[:, 5] - np.degrees(turn.heading_rad) + 180.0) % 360.0 - 180.0
    assert np.max(np.abs(dyaw)) < 2e-6
    k = int(np.argmin(np.abs(tr[:, 5] - 90.0)))  # heading east, banked right
    assert tr[k, 3] > 50.0 and tr[k + 1, 0] > tr[k - 1, 0]
    assert tr[-1, 0] != 0.0 and np.any(turn.y_m > 100.0)


def test_acmi_body_axes_from_the_angle_of_attack(turn):
    """Banked (the turn), so the pitch-up by alpha does not commute with the wind attitude."""
    alpha = np.full(len(turn), 0.1)
    traj = dataclasses.replace(turn, extras={**turn.extras, "alpha_rad": alpha})
    doc = read_acmi(acmi_text(traj))
    tr = np.array([transform(f) for f in doc.frames])
    assert "attitude body axes" in doc.globals["Comments"]
    assert tr[0, 4] == pytest.approx(math.degrees(0.1), abs=1e-6)  # level start: pitch = alpha
    assert float(doc.frames[0]["AOA"]) == pytest.approx(math.degrees(0.1), abs=1e-6)
    q_body = quat_from_euler(*np.radians(tr[:, [5, 4, 3]]).T)
    # independent of the composition formula: the nose is alpha above the velocity, in the wind x-z plane
    nose = np.einsum("nij,i->nj", dcm_from_quat(q_body), np.array([1.0, 0.0, 0.0]))   # C^T e1, body x in ref
    wind = dcm_from_quat(turn.quat)
    vel, wind_z, wind_y = wind[:, 0, :], wind[:, 2, :], wind[:, 1, :]                 # rows: wind axes in ref
    assert np.allclose(np.einsum("nj,nj->n", nose, vel), math.cos(0.1), atol=1e-7)
    assert np.allclose(np.einsum("nj,nj->n", nose, wind_z), -math.sin(0.1), atol=1e-7)  # z down: nose up
    assert np.allclose(np.einsum("nj,nj->n", nose, wind_y), 0.0, atol=1e-7)
    # and "wind" still draws the velocity
    tr_w = np.array([transform(f) for f in read_acmi(acmi_text(traj, attitude="wind")).frames])
    assert tr_w[0, 4] == 0.0 and np.max(attitude_error(quat_from_euler(*np.radians(tr_w[:, [5, 4, 3]]).T),
                                                     turn.quat)) < 1e-7
    q_expected = quat_mul(turn.quat, quat_from_euler(0.0, 0.1, 0.0))
    assert np.max(attitude_error(q_body, q_expected)) < 1e-7


def test_acmi_options_and_their_errors(loop):
    text = acmi_text(loop, reference_time="2024-06-01T08:30:00Z", object_id=0xA1, aircraft_type="Air+FixedWing+Jet")
    doc = read_acmi(text)
    assert doc.globals["ReferenceTime"] == "2024-06-01T08:30:00Z" and doc.object_ids == {"a1"}
    assert doc.frames[0]["Type"] == "Air+FixedWing+Jet" and doc.frames[0]["Name"] == "allattitude quaternion"
    assert read_acmi(acmi_text(loop, reference_time=datetime(2024, 6, 1, 8, 30))).globals["ReferenceTime"] == \
        "2024-06-01T08:30:00Z"
    with pytest.raises(InputError, match="reference_time"):
        acmi_text(loop, reference_time="yesterday")
    with pytest.raises(InputError, match="object_id"):
        acmi_text(loop, object_id=0)
    with pytest.raises(UnknownNameError, match="attitude.*valid: auto, body, wind"):
        acmi_text(loop, attitude="nose")
    with pytest.raises(InputError, match="alpha_rad"):
        acmi_text(loop, attitude="body")
    bad = dataclasses.replace(loop, x_m=np.where(np.arange(len(loop)) == 7, np.nan, loop.x_m))
    with pytest.raises(NonFiniteError, match=r"trajectory\.x_m: NaN or infinity at sample 7"):
        acmi_text(bad)


# ---------------------------------------------------------------------------------------------
# KML
# ---------------------------------------------------------------------------------------------

def test_kml_track_and_path_read_back(turn, tmp_path):
    paths = write_exports(turn, tmp_path, "kml", reference=REF, reference_time="2024-06-01T08:30:00Z")
    tree = ET.parse(paths["kml"])
    ns = {"k": KML_NS, "gx": GX_NS}
    root = tree.getroot()
    assert root.tag == f"{{{KML_NS}}}kml"
    track = root.find("k:Document/k:Placemark/gx:Track", ns)
    assert track.find("k:altitudeMode", ns).text == "absolute"
    whens = [w.text for w in track.findall("k:when", ns)]
    coords = np.array([[float(v) for v in c.text.split()] for c in track.findall("gx:coord", ns)])
    assert len(whens) == len(coords) == len(turn)
    t0 = datetime(2024, 6, 1, 8, 30, tzinfo=timezone.utc)
    secs = [(datetime.fromisoformat(w.replace("Z", "+00:00")) - t0).total_seconds() for w in whens]
    assert np.allclose(secs, turn.t_s, rtol=0, atol=1e-6)
    north, east = lonlat_to_ned(coords[:, 0], coords[:, 1], REF)
    assert np.max(np.abs(north - turn.x_m)) < 1e-3 and np.max(np.abs(east - turn.y_m)) < 1e-3
    assert np.max(np.abs(coords[:, 2] - turn.h_m)) <= 5e-4 + 1e-9
    line = root.find("k:Document/k:Placemark/k:LineString", ns)
    assert line.find("k:altitudeMode", ns).text == "absolute"
    pts = np.array([[float(v) for v in c.split(",")] for c in line.find("k:coordinates", ns).text.split()])
    assert np.array_equal(pts, coords)


def test_kml_across_the_date_line(turn):
    from allattitude.export import kml_tree

    ref = GeoReference(latitude_deg=-10.0, longitude_deg=179.99)  # the turn goes ~3 km east: past 180
    root = kml_tree(turn, reference=ref).getroot()
    ns = {"k": KML_NS, "gx": GX_NS}
    coords = np.array([[float(v) for v in c.text.split()] for c in root.iter(f"{{{GX_NS}}}coord")])
    assert coords[:, 0].min() < -179.0 and coords[:, 0].max() <= 180.0  # wrapped to [-180, 180)
    _, east = lonlat_to_ned(coords[:, 0], coords[:, 1], ref)
    assert np.max(np.abs(east - turn.y_m)) < 1e-3 and root.find("k:Document/k:name", ns).text == "allattitude euler"


def test_acmi_longitudes_wrap_like_the_kml(turn):
    """Across the date line Tacview's longitude (reference + offset) stays in [-180, 180], as in the KML."""
    from allattitude.export import kml_tree

    ref = GeoReference(latitude_deg=-10.0, longitude_deg=179.99)  # the turn goes ~3 km east: past 180
    doc = read_acmi(acmi_text(turn, reference=ref))
    lon = float(doc.globals["ReferenceLongitude"]) + np.array([transform(f)[0] for f in doc.frames])
    assert lon.min() < -179.0 and lon.max() <= 180.0 and lon.min() >= -180.0
    coords = np.array([[float(v) for v in c.text.split()] for c in kml_tree(turn, reference=ref).getroot().iter(
        f"{{{GX_NS}}}coord")])
    np.testing.assert_allclose(lon, coords[:, 0], atol=2e-9)


# ---------------------------------------------------------------------------------------------
# CSV and Parquet
# ---------------------------------------------------------------------------------------------

def test_csv_and_parquet_hold_the_same_columns_bit_for_bit(loop, tmp_path):
    paths = write_exports(loop, tmp_path, "csv,parquet")
    assert [p.name for p in paths.values()] == ["trajectory.csv", "trajectory.parquet"]
    cols = loop.columns()
    with open(paths["csv"], newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == list(cols) and len(rows) == len(loop) + 1
    table = pq.read_table(paths["parquet"])
    assert table.column_names == list(cols)
    for i, (k, v) in enumerate(cols.items()):
        got = table.column(k).to_numpy()
        assert np.array_equal(got, v, equal_nan=True), k
        assert np.array_equal(np.array([float(r[i]) for r in rows[1:]]), v, equal_nan=True), k
    units = {f.name: f.metadata[b"unit"].decode() for f in table.schema}
    assert units["t_s"] == "s" and units["x_m"] == "m" and units["speed_mps"] == "m/s"
    assert units["heading_rad"] == "rad" and units["mass_kg"] == "kg" and units["q0"] == "1"
    assert units["roll_rate_rps"] == "rad/s" and units["load_factor"] == "1"
    meta = table.schema.metadata
    assert json.loads(meta[b"allattitude.units"]) == units
    summary = json.loads(meta[b"allattitude.summary"])
    assert summary["formulation"] == "quaternion" and summary["status"] == loop.status
    assert summary["n_samples"] == len(loop)


# ---------------------------------------------------------------------------------------------
# write_exports and its errors
# ---------------------------------------------------------------------------------------------

def test_write_exports_every_format_and_names(loop, tmp_path):
    paths = write_exports(loop, tmp_path / "new" / "dir", "csv, PARQUET,acmi,kml,csv")
    assert list(paths) == ["csv", "parquet", "acmi", "kml"]
    for k, p in paths.items():
        assert p.name == EXPORT_FILES[k] and p.stat().st_size > 0
    assert set(FORMATS) == {"csv", "parquet", "acmi", "kml"}


def test_unknown_format_is_a_typed_error_naming_the_valid_ones(loop, tmp_path):
    with pytest.raises(UnknownNameError) as exc:
        write_exports(loop, tmp_path, "csv,bogus")
    msg = str(exc.value)
    assert "'bogus'" in msg and "valid: acmi, csv, kml, parquet" in msg
    assert isinstance(exc.value, AllAttitudeError) and isinstance(exc.value, ValueError)
    assert list(tmp_path.iterdir()) == []  # checked before anything is written
    with pytest.raises(InputError, match="no export format"):
        parse_formats(" , ")
    with pytest.raises(InputError, match="unknown option 'colour'.*valid: .*reference"):
        write_exports(loop, tmp_path, "acmi", colour="red")
    assert parse_formats(["kml", "acmi"]) == ("kml", "acmi")


def test_reference_points(loop, tmp_path):
    assert parse_reference(" 46.5, 6.6 ") == REF
    for bad, needle in [("46.5", "expected LAT,LON"), ("a,b", "expected LAT,LON"), ("91,0", "latitude_deg"),
                        ("0,181", "longitude_deg"), ("nan,0", "latitude_deg")]:
        with pytest.raises(InputError, match=needle) as exc:
            parse_reference(bad)
        assert str(exc.value).startswith("--origin: ")
    with pytest.raises(InputError, match="latitude_deg"):
        GeoReference(latitude_deg=True)
    near_pole = GeoReference(latitude_deg=85.0)
    far = dataclasses.replace(loop, x_m=loop.x_m + 6.0e5)  # 600 km north of 85 deg N: past the pole
    with pytest.raises(InputError, match="beyond a pole"):
        acmi_text(far, reference=near_pole)
    empty = dataclasses.replace(loop, **{f: getattr(loop, f)[:0] for f in
                                         ("t_s", "x_m", "y_m", "h_m", "speed_mps", "heading_rad", "flight_path_rad",
                                          "bank_rad", "quat", "mass_kg")}, epsilon=None, extras={})
    for fmt in FORMATS:
        with pytest.raises(InputError, match="no samples"):
            write_exports(empty, tmp_path / "never", fmt)
        with pytest.raises(InputError, match="no samples"):
            FORMATS[fmt][1](empty, tmp_path / "x")
    assert not (tmp_path / "never").exists()


def test_projection_is_the_sphere_near_the_reference():
    """Independent of the formulas: near the reference, great-circle distances on the mean-radius
    sphere match the flat distances within the documented scale error."""
    from allattitude.constants import EARTH_RADIUS_M
    from allattitude.export import ned_to_lonlat

    def haversine(lon1, lat1, lon2, lat2):
        p1, p2, dl = math.radians(lat1), math.radians(lat2), math.radians(lon2 - lon1)
        h = math.sin((p2 - p1) / 2) ** 2 + math.cos(p1) * math.cos(p2) * math.sin(dl / 2) ** 2
        return 2 * EARTH_RADIUS_M * math.asin(math.sqrt(h))

    for ref in (GeoReference(0.0, 0.0), REF, GeoReference(-60.0, -120.0)):
        for n, e in [(1000.0, 0.0), (0.0, 1000.0), (700.0, -700.0), (-20000.0, 0.0)]:
            lon, lat = ned_to_lonlat(n, e, ref)
            d = haversine(ref.longitude_deg, ref.latitude_deg, float(lon), float(lat))
            # the documented scale error of east distances: tan(lat0) * north / R (first order)
            rel = abs(math.tan(math.radians(ref.latitude_deg))) * abs(n) / EARTH_RADIUS_M + 1e-8
            assert d == pytest.approx(math.hypot(n, e), rel=rel), (ref, n, e)
            back = lonlat_to_ned(lon, lat, ref)
            assert np.allclose(back, (n, e), rtol=0, atol=1e-8)
    # one degree of latitude is R pi / 180 metres
    assert float(ned_to_lonlat(EARTH_RADIUS_M * math.pi / 180, 0.0, REF)[1]) == pytest.approx(47.5, abs=1e-12)
