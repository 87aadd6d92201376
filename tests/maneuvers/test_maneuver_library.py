"""Maneuver library: registry, physical controls, and every maneuver ends where expected (quaternion)."""

from __future__ import annotations

import math
import tomllib
from functools import lru_cache

import numpy as np
import pytest

from allattitude.errors import UnknownNameError
from allattitude.flight.controls import ControlSchedule
from allattitude.flight.simulate import simulate
from allattitude.maneuvers import (
    TRAJECTORY_CLASSES,
    check_end_conditions,
    end_quantities,
    get_maneuver,
    list_maneuvers,
)
from allattitude.maneuvers.bank import bank_schedule, dummy_bank_from_quaternion
from allattitude.maneuvers.library import maneuver_file, wind_angles_from_quaternion, wrap_angle
from allattitude.maneuvers.matrix import compare_to_reference

DEG = math.pi / 180.0
REQUIRED = {"aileron_roll", "roll_180", "split_s", "loop", "immelmann", "lazy_eight", "vertical_climb_roll",
            "vertical_dive"}


@lru_cache(maxsize=None)
def fly(name: str):
    m = get_maneuver(name)
    return simulate("quaternion", m.aircraft(), m.initial, m.controls, m.duration_s, m.step_s)


def test_registry_has_the_issue_maneuvers_and_classes():
    names = list_maneuvers()
    assert REQUIRED <= set(names)
    for n in names:
        m = get_maneuver(n)
        assert m.name == n
        assert m.trajectory_class in TRAJECTORY_CLASSES
        assert m.description and m.title and m.class_definition == TRAJECTORY_CLASSES[m.trajectory_class]
        assert m.duration_s > 0 and 0 < m.step_s < m.duration_s
        assert m.expected, n
    classes = {get_maneuver(n).trajectory_class for n in names}
    assert classes == {1, 2, 3, 4}


def test_unknown_maneuver_lists_valid_names():
    with pytest.raises(UnknownNameError) as ei:
        get_maneuver("barrel_roll")
    msg = str(ei.value)
    assert "barrel_roll" in msg
    for n in list_maneuvers():
        assert n in msg


@pytest.mark.parametrize("name", list_maneuvers())
def test_controls_within_aircraft_limits(name):
    m = get_maneuver(name)
    lim = m.aircraft().limits
    cl = np.asarray(m.nodes["lift_coefficient"])
    assert np.all(np.abs(cl) <= lim.cl_max)
    thr = np.asarray(m.nodes["throttle"])
    assert np.all((thr >= 0) & (thr <= 1))
    tr = fly(name)
    n = np.asarray(tr.extras["load_factor"])
    assert np.nanmax(np.abs(n)) <= lim.load_factor_max
    assert np.min(tr.speed_mps) > lim.speed_min_mps


@pytest.mark.parametrize("name", list_maneuvers())
def test_every_maneuver_flies_in_quaternion_and_ends_as_expected(name):
    """The end conditions are the ``[[maneuver.expected]]`` entries of the maneuver's data file."""
    m = get_maneuver(name)
    doc = tomllib.loads(maneuver_file(name).read_text(encoding="utf-8"))
    want = doc["maneuver"]["expected"]
    assert [c.quantity for c in m.expected] == [w["quantity"] for w in want]
    for c, w in zip(m.expected, want):
        deg = c.quantity.endswith("_rad")
        assert c.target == (math.radians(w["target_deg"]) if deg else w["target"])
        assert c.tolerance == (math.radians(w["tolerance_deg"]) if deg else w["tolerance"])
        assert c.description == w["description"]
    tr = fly(name)
    assert tr.status == "completed", tr.reason
    assert tr.t_s[-1] == pytest.approx(m.duration_s)
    failed = [c.as_dict() for c in check_end_conditions(m, tr) if not c.passed]
    assert not failed, failed


def test_trajectory_classes_match_the_flown_paths():
    # class 1 stays away from the vertical, classes 2-4 reach it; classes 3-4 stay near it for seconds
    for n in list_maneuvers():
        m = get_maneuver(n)
        q = end_quantities(fly(n), m.initial)
        top = max(abs(q["max_flight_path_rad"]), abs(q["min_flight_path_rad"]))
        if m.trajectory_class == 1:
            assert top < 80 * DEG, n
        else:
            assert top > 89.5 * DEG, n
        if m.trajectory_class in (3, 4):
            assert q["vertical_time_s"] > 1.5, n
        else:
            assert q["vertical_time_s"] < 1.0, n


def test_loop_and_split_s_pass_the_vertical():
    # beyond their end conditions (data files): the loop passes both verticals, the Split-S loses height
    q = end_quantities(fly("loop"), get_maneuver("loop").initial)
    assert q["max_flight_path_rad"] > 89.5 * DEG and q["min_flight_path_rad"] < -89.5 * DEG
    q = end_quantities(fly("split_s"), get_maneuver("split_s").initial)
    assert q["altitude_change_m"] < -1000.0


def test_aileron_roll_rolls_all_the_way_round():
    m = get_maneuver("aileron_roll")
    tr = fly("aileron_roll")
    _, _, mu = wind_angles_from_quaternion(tr.quat)
    assert np.max(np.abs(np.unwrap(mu))) > 350 * DEG  # it really rolled all the way round (end: its data file)
    assert m.nodes["roll_rate_dps"][2] == 180.0


@pytest.mark.parametrize("roll_deg", [45.0, 90.0, 135.0])
def test_vertical_roll_changes_heading_by_the_roll_angle(roll_deg):
    # Same exactly-vertical start, the peak roll rate scaled so that ∫p_w dt = roll_deg.
    m = get_maneuver("vertical_roll")
    t = np.asarray(m.nodes["t_s"])
    p = np.radians(np.asarray(m.nodes["roll_rate_dps"])) * roll_deg / 90.0
    sched = ControlSchedule(t, m.nodes["lift_coefficient"], m.nodes["throttle"], roll_rate_rps=p)
    tr = simulate("quaternion", m.aircraft(), m.initial, sched, m.duration_s, m.step_s)
    q = end_quantities(tr, m.initial)
    # with no roll the pull-over exits on χ0 + 180°; a roll φ about the vertical velocity turns it to χ0 + 180° − φ
    assert abs(wrap_angle(q["heading_change_rad"] - (math.pi - math.radians(roll_deg)))) < 2 * DEG


def test_lazy_eight_bank_steepens_with_zero_roll_rate():
    m = get_maneuver("lazy_eight")
    tr = fly("lazy_eight")
    assert np.all(np.asarray(m.nodes["roll_rate_dps"]) == 0.0)
    _, gam, mu = wind_angles_from_quaternion(tr.quat)
    i = int(np.argmax(gam))
    assert gam[i] > 20 * DEG
    assert mu[i] > m.initial.bank_rad + 20 * DEG  # p_w = 0 but μ grew (μ̇ = χ̇ sin γ)
    assert gam[-1] < 0.0


def test_dummy_bank_is_continuous_through_the_loop_crossings():
    tr = fly("loop")
    _, _, mu = wind_angles_from_quaternion(tr.quat)
    assert np.max(np.abs(np.diff(mu))) > 3.0  # the raw bank jumps by 180° at each vertical
    mu_star, k = dummy_bank_from_quaternion(tr.quat)
    assert k[-1] == 2
    assert np.max(np.abs(mu_star)) < 1e-6  # μ* = 0 all the way, as the thesis's dummy control


def test_derived_bank_schedule_reproduces_a_roll_with_a_bank_formulation():
    m = get_maneuver("aileron_roll")
    sched = bank_schedule("aileron_roll")
    assert sched.has_bank and sched.has_roll_rate
    ref = fly("aileron_roll")
    run = simulate("euler", m.aircraft(), m.initial, sched, m.duration_s, m.step_s)
    d = compare_to_reference(run, ref)
    assert d["max_position_m"] < 0.1
    assert d["max_attitude_deg"] < 0.1


@pytest.mark.parametrize("name", ["lazy_eight", "aileron_roll", "loop"])
def test_dummy_bank_matches_the_integrated_rate_relation(name):
    # Independent route: μ* = μ0 + ∫(p_w + χ̇ sin γ) dt (eq. 2.15, allattitude.flight.conversions) along
    # the same quaternion run must equal the μ* read directly off the quaternions.
    from allattitude.flight.conversions import roll_rate_to_bank

    m = get_maneuver(name)
    tr = fly(name)
    t = np.asarray(tr.t_s)
    p = np.array([float(m.controls.roll_rate_rps(x)) for x in t])
    mu_int = roll_rate_to_bank(t, p, tr.heading_rad, tr.flight_path_rad, m.initial.bank_rad)
    mu_star, _ = dummy_bank_from_quaternion(tr.quat)
    keep = np.abs(np.asarray(tr.flight_path_rad)) < 85 * DEG  # χ̇ sin γ is ill-conditioned at the vertical itself
    assert np.max(np.abs(np.unwrap(mu_int - mu_star)[keep])) < 0.5 * DEG


def test_derived_bank_schedule_follows_the_fast_bank_change_near_the_vertical():
    # vertical_climb_roll pulls over the top at gamma = 89.8 deg, where mu* turns by ~80 deg in 0.3 s.
    # With mu* sampled on the 0.02 s grid and interpolated linearly, euler at a fine step missed the
    # reference by 0.37 deg / 1.2 m however small the step (schedule error, not integration error).
    from allattitude.maneuvers.bank import reference_trajectory

    m = get_maneuver("vertical_climb_roll")
    ref = reference_trajectory(m.name)
    run = simulate("euler", m.aircraft(), m.initial, bank_schedule(m.name), m.duration_s, 0.005)
    assert run.status == "completed", run.reason
    d = compare_to_reference(run, ref)
    assert d["max_attitude_deg"] < 0.02 and d["max_position_m"] < 0.1, d


@pytest.mark.parametrize("formulation", ["inertial", "two_system"])
def test_step_reduction_catches_an_accelerating_approach_to_the_vertical(formulation):
    # vertical_dive starts its pull-out just before the vertical: the approach accelerates within a
    # step, a linear one-step look-ahead missed it, RK4 stepped across the bank discontinuity and the
    # path crossed 9 ms late (0.9 m off the reference at 0.02 s)
    from allattitude.maneuvers.bank import reference_trajectory

    m = get_maneuver("vertical_dive")
    ref = reference_trajectory(m.name)
    run = simulate(formulation, m.aircraft(), m.initial, bank_schedule(m.name), m.duration_s, m.step_s)
    assert run.status == "completed", run.reason
    vx = ref.speed_mps * np.cos(ref.flight_path_rad) * np.cos(ref.heading_rad)  # north velocity of the reference
    i = int(np.flatnonzero(np.diff(np.sign(vx)) != 0)[0])
    t_ref = ref.t_s[i] + vx[i] / (vx[i] - vx[i + 1]) * (ref.t_s[i + 1] - ref.t_s[i])
    cross = [e.time_s for e in run.events if e.kind == "vertical_crossing"]
    assert len(cross) == 1 and abs(cross[0] - t_ref) < 1e-3, (cross, t_ref)
    assert compare_to_reference(run, ref)["max_position_m"] < 0.05
