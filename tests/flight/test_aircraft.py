"""Aircraft models: F-4 tables (nodes, smoothness, units, CasADi path), user aircraft."""

import math

import numpy as np
import pytest

from allattitude.errors import NonFiniteError, UnknownNameError
from allattitude.flight import atmosphere as atm
from allattitude.flight.aircraft import (
    F4,
    LBF_TO_N,
    ConstantCoefficientAircraft,
    EnvelopeError,
    TableAircraft,
    get_aircraft,
    list_aircraft,
)

# The F-4 tables of Bryson, Desai & Hoffman (1969), typed again here independently of the
# data file so a transcription slip in either shows up.
MACH_AERO = [0, 0.4, 0.8, 0.9, 1.0, 1.2, 1.4, 1.6, 1.8]
CLA = [3.44, 3.44, 3.44, 3.58, 4.44, 3.44, 3.01, 2.86, 2.44]
CD0 = [0.013, 0.013, 0.013, 0.014, 0.031, 0.041, 0.039, 0.036, 0.035]
ETA = [0.54, 0.54, 0.54, 0.75, 0.79, 0.78, 0.89, 0.93, 0.93]
PRINTED_THRUST_KLBF = {  # (Mach, kft) -> value printed in the paper
    (0.0, 0): 24.2, (0.2, 0): 28.0, (0.2, 30): 10.7, (0.4, 50): 4.4, (0.6, 15): 20.5,
    (0.8, 70): 1.1, (1.0, 0): 37.9, (1.0, 40): 11.2, (1.2, 5): 38.0, (1.4, 10): 38.5,
    (1.6, 15): 38.7, (1.8, 25): 34.6, (1.8, 70): 3.1,
}
FILL_INS_LBF = {(0.0, 70): 100, (0.2, 40): 6500, (1.4, 0): 34300, (1.6, 10): 42100, (1.8, 20): 39800}


@pytest.fixture(scope="module")
def f4():
    return F4()


def test_units_converted_exactly(f4):
    assert LBF_TO_N == pytest.approx(4.4482216152605, rel=1e-15)
    assert f4.wing_area_m2 == pytest.approx(530 * 0.3048**2, rel=1e-15)
    assert f4.wing_area_m2 == pytest.approx(49.24, abs=5e-3)
    assert f4.mass_kg == pytest.approx(42000 * 0.45359237, rel=1e-15)
    assert f4.isp_s == 1600.0
    assert f4.altitude_range_m == pytest.approx((0.0, 70000 * 0.3048))
    assert f4.mach_range == (0.0, 1.8)


def test_aero_nodes_reproduced_exactly(f4):
    m = np.array(MACH_AERO)
    np.testing.assert_allclose(f4.cl_alpha(m), CLA, rtol=1e-14)
    np.testing.assert_allclose(f4.cd0(m), CD0, rtol=1e-14)
    np.testing.assert_allclose(f4.eta(m), ETA, rtol=1e-14)


def test_thrust_nodes_reproduced_exactly(f4):
    grid = f4.thrust_max_n(f4.thrust_mach[:, None], f4.thrust_altitude_m[None, :])
    np.testing.assert_allclose(grid, f4.table_thrust_n, rtol=1e-13)
    for (mach, kft), klbf in PRINTED_THRUST_KLBF.items():
        got = f4.thrust_max_n(mach, kft * 304.8)
        assert got == pytest.approx(klbf * 1000 * LBF_TO_N, rel=1e-12), (mach, kft)
    for (mach, kft), lbf in FILL_INS_LBF.items():
        assert f4.thrust_max_n(mach, kft * 304.8) == pytest.approx(lbf * LBF_TO_N, rel=1e-12)
    # the mask marks exactly the fill-ins: 10 + 3 + 1 + 1 + 1 + 3 + 5 - 1 (M0 sea level printed)
    assert int(f4.thrust_gap_mask.sum()) == 9 + 3 + 1 + 1 + 1 + 3 + 5


def test_no_overshoot_in_flat_subsonic_range(f4):
    # PCHIP keeps the flat data flat: the subsonic coefficients are exactly the table values.
    m = np.linspace(0.0, 0.8, 81)
    np.testing.assert_allclose(f4.cl_alpha(m), 3.44, rtol=1e-14)
    np.testing.assert_allclose(f4.cd0(m), 0.013, rtol=1e-14)
    # and nothing goes outside the range of the neighbouring nodes anywhere
    m = np.linspace(0.0, 1.8, 3601)
    for fn, tab in ((f4.cl_alpha, CLA), (f4.cd0, CD0), (f4.eta, ETA)):
        v = fn(m)
        assert v.min() >= min(tab) - 1e-15 and v.max() <= max(tab) + 1e-15


def _slope_jump(fn, x, delta):
    right = (fn(x + delta) - fn(x)) / delta
    left = (fn(x) - fn(x - delta)) / delta
    return abs(right - left)


def test_aero_first_derivative_continuous(f4):
    # One-sided difference quotients at each interior node differ by O(delta) for a C1
    # interpolant; a piecewise-linear one would jump by the change of secant slope.
    for fn, tab in ((f4.cl_alpha, CLA), (f4.cd0, CD0), (f4.eta, ETA)):
        secants = np.diff(tab) / np.diff(MACH_AERO)
        for i, m in enumerate(MACH_AERO[1:-1], start=1):
            j1 = _slope_jump(fn, m, 1e-5)
            j2 = _slope_jump(fn, m, 1e-6)
            assert j2 < 0.2 * j1 + 1e-9  # shrinks with delta (C1), not a fixed jump
            scale = max(abs(secants[i] - secants[i - 1]), 1e-3)
            assert j2 < 1e-3 * scale + 1e-9


def test_thrust_first_derivative_continuous_across_grid_lines(f4):
    hs = f4.thrust_altitude_m
    ms = f4.thrust_mach
    for m in ms[1:-1]:
        for h in (1234.0, 6000.0, 14000.0):
            fn = lambda x, h=h: float(f4.thrust_max_n(x, h))  # noqa: E731
            assert _slope_jump(fn, m, 1e-6) < 0.2 * _slope_jump(fn, m, 1e-5) + 1e-3
    for h in hs[1:-1]:
        for m in (0.3, 0.95, 1.5):
            fn = lambda y, m=m: float(f4.thrust_max_n(m, y))  # noqa: E731
            assert _slope_jump(fn, h, 1e-3) < 0.2 * _slope_jump(fn, h, 1e-2) + 1e-6


def test_thrust_positive_and_within_data_range(f4):
    m = np.linspace(0, 1.8, 181)
    h = np.linspace(0, f4.altitude_range_m[1], 301)
    t = f4.thrust_max_n(m[:, None], h[None, :])
    assert t.min() > 0.0
    assert t.max() <= f4.table_thrust_n.max() * (1 + 1e-12)


def test_f4_forces_by_hand_at_a_table_node(f4):
    # Sea level, M 0.4 is a node of both tables: CLa 3.44, CD0 0.013, eta 0.54, T 28 300 lbf.
    rho, a, _, _ = atm.atmosphere(0.0)
    v = 0.4 * a
    cl = 0.25
    fr = f4.forces(0.0, v, cl, 0.8)
    qs = 0.5 * rho * v * v * 530 * 0.3048**2
    assert fr.mach == pytest.approx(0.4, rel=1e-12)
    assert fr.lift_n == pytest.approx(qs * cl, rel=1e-12)
    assert fr.alpha_rad == pytest.approx(cl / 3.44, rel=1e-12)
    alpha = cl / 3.44
    assert fr.drag_n == pytest.approx(qs * (0.013 + 0.54 * 3.44 * alpha**2), rel=1e-12)
    assert fr.thrust_n == pytest.approx(0.8 * 28300 * LBF_TO_N, rel=1e-12)
    # fuel flow = T / (Isp g0): 0.8 * 28300 lbf / 1600 s = 14.15 lb/s
    assert fr.fuel_flow_kgps == pytest.approx(0.8 * 28300 / 1600 * 0.45359237, rel=1e-12)
    assert fr.side_n == 0.0
    assert fr.thrust_aoa_rad == fr.alpha_rad
    assert fr.out_of_table is False


def test_f4_standard_climb_start_has_excess_thrust(f4):
    # Bryson's minimum-time-to-climb starts at h = 0, M 0.38, level: at 1 g the F-4 must have
    # thrust > drag there, or the published problem would be infeasible.
    rho, a, _, _ = atm.atmosphere(0.0)
    v = 0.38 * a
    cl = f4.mass_kg * 9.80665 / (0.5 * rho * v * v * f4.wing_area_m2)
    fr = f4.forces(0.0, v, cl, 1.0)
    assert 28000 * LBF_TO_N < fr.thrust_n < 28300 * LBF_TO_N  # monotone between M 0.2 and 0.4 rows
    assert fr.thrust_n > fr.drag_n


def test_f4_limits(f4):
    lim = f4.limits
    assert lim.alpha_max_rad == pytest.approx(math.radians(20.0))
    assert lim.cl_max == 1.2
    assert lim.load_factor_max == 7.33
    rho0 = atm.atmosphere(0.0)[0]
    w = f4.mass_kg * 9.80665
    assert 0.5 * rho0 * lim.speed_min_mps**2 * f4.wing_area_m2 * lim.cl_max == pytest.approx(w, rel=1e-12)


def test_beyond_table_clamp_flags_and_raise_names_variable(f4):
    a20 = atm.atmosphere(20000.0)[1]
    inside = f4.forces(3000.0, 200.0, 0.3, 1.0)
    assert inside.out_of_table is False
    high = f4.forces(25000.0, 0.8 * atm.atmosphere(25000.0)[1], 0.3, 1.0)
    assert high.out_of_table is True
    assert high.thrust_n == pytest.approx(float(f4.thrust_max_n(0.8, f4.altitude_range_m[1])), rel=1e-12)
    fast = f4.forces(np.array([20000.0, 3000.0]), np.array([2.0 * a20, 200.0]), 0.1, 1.0)
    np.testing.assert_array_equal(fast.out_of_table, [True, False])
    strict = F4(beyond_table="raise")
    with pytest.raises(EnvelopeError, match="mach"):
        strict.forces(20000.0, 2.0 * a20, 0.1, 1.0)
    with pytest.raises(EnvelopeError, match="h_m"):
        strict.forces(-10.0, 200.0, 0.1, 1.0)
    with pytest.raises(UnknownNameError, match="beyond_table"):
        F4(beyond_table="extrapolate")


def test_forces_broadcast_and_bad_input(f4):
    h = np.array([0.0, 5000.0, 10000.0])
    fr = f4.forces(h, 250.0, np.array([0.1, 0.2, 0.3]), 1.0)
    for name in ("lift_n", "drag_n", "thrust_n", "side_n", "fuel_flow_kgps", "alpha_rad", "mach"):
        assert getattr(fr, name).shape == (3,)
    for i in range(3):
        one = f4.forces(float(h[i]), 250.0, [0.1, 0.2, 0.3][i], 1.0)
        assert one.drag_n == pytest.approx(fr.drag_n[i], rel=1e-14)
    with pytest.raises(NonFiniteError, match="speed_mps"):
        f4.forces(0.0, float("nan"), 0.1, 1.0)
    with pytest.raises(NonFiniteError, match="throttle"):
        f4.forces(0.0, 100.0, 0.1, np.array([1.0, np.inf]))


def test_casadi_path_agrees_with_numeric_path():
    ca = pytest.importorskip("casadi")
    ca.GlobalOptions.setNumpyMode(1)
    f4s = F4()
    syms = [ca.SX.sym(n) for n in ("h", "v", "cl", "thr")]
    fr = f4s.forces_casadi(*syms)
    names = ("lift_n", "drag_n", "thrust_n", "fuel_flow_kgps", "thrust_aoa_rad", "alpha_rad", "mach")
    fn = ca.Function("f4", syms, [getattr(fr, n) for n in names])
    rng = np.random.default_rng(7)
    pts = [(0.0, 0.4 * atm.atmosphere(0.0)[1], 0.3, 1.0)]  # a node of every table
    # every thrust-grid node (speed chosen so that the Mach number hits the node)
    for m in f4s.thrust_mach[1:]:
        for h in f4s.thrust_altitude_m:
            pts.append((float(h), float(m) * atm.atmosphere(float(h))[1], 0.2, 0.9))
    pts += [(rng.uniform(0, 21336), rng.uniform(20, 560), rng.uniform(-0.5, 1.2), rng.uniform(0, 1))
            for _ in range(300)]
    for p in pts:
        got = [float(v) for v in fn(*p)]
        ref = f4s.forces(*p)
        np.testing.assert_allclose(got, [getattr(ref, n) for n in names], rtol=1e-12, atol=1e-12)
    # MX works too, and clamps beyond the table like the numeric path
    hm = ca.MX.sym("h")
    g = ca.Function("g", [hm], [f4s.forces_casadi(hm, 150.0, 0.3, 1.0).thrust_n])
    assert float(g(30000.0)) == pytest.approx(f4s.forces(30000.0, 150.0, 0.3, 1.0).thrust_n, rel=1e-12)
    # one model on every path: the removed 'smooth' option says why
    with pytest.raises(UnknownNameError, match="one ICAO table atmosphere"):
        F4(atmosphere_model="smooth")


def test_constant_coefficient_aircraft_by_hand():
    ac = ConstantCoefficientAircraft(mass_kg=15000.0, wing_area_m2=50.0, cl_alpha_per_rad=3.5, cd0=0.02,
                                     k_induced=0.1, thrust_max_n=60000.0,
                                     thrust_incidence_rad=math.radians(2.0), isp_s=1600.0)
    rho = atm.atmosphere(3000.0)[0]
    fr = ac.forces(3000.0, 200.0, 0.35, 0.5)
    q = 0.5 * rho * 200.0**2
    assert fr.lift_n == pytest.approx(q * 50 * 0.35, rel=1e-12)
    assert fr.drag_n == pytest.approx(q * 50 * (0.02 + 0.1 * 0.35**2), rel=1e-12)
    assert fr.thrust_n == 30000.0
    assert fr.alpha_rad == pytest.approx(0.1, rel=1e-12)
    assert fr.thrust_aoa_rad == pytest.approx(0.1 + math.radians(2.0), rel=1e-12)
    assert fr.fuel_flow_kgps == pytest.approx(30000.0 / (1600.0 * 9.80665), rel=1e-12)
    no_isp = ConstantCoefficientAircraft(mass_kg=15000.0, wing_area_m2=50.0, cl_alpha_per_rad=3.5, cd0=0.02,
                                         k_induced=0.1, thrust_max_n=60000.0)
    assert no_isp.forces(3000.0, 200.0, 0.35, 1.0).fuel_flow_kgps == 0.0
    assert no_isp.limits.cl_max == pytest.approx(3.5 * math.radians(20.0))


def test_table_aircraft_nodes_and_casadi():
    ca = pytest.importorskip("casadi")
    ca.GlobalOptions.setNumpyMode(1)
    mach = [0.0, 0.5, 0.9, 1.2]
    ac = TableAircraft(mass_kg=9000.0, wing_area_m2=30.0, mach=mach, cl_alpha_per_rad=[4.0, 4.1, 4.6, 3.9],
                       cd0=[0.02, 0.02, 0.03, 0.045], k_induced=[0.1, 0.1, 0.12, 0.2],
                       thrust_max_n=[40000.0, 42000.0, 48000.0, 50000.0])
    a = atm.atmosphere(2000.0)[1]
    for i, m in enumerate(mach):
        fr = ac.forces(2000.0, m * a + 1e-300, 0.4, 1.0)
        assert fr.alpha_rad == pytest.approx(0.4 / [4.0, 4.1, 4.6, 3.9][i], rel=1e-12)
        assert fr.thrust_n == pytest.approx([40000.0, 42000.0, 48000.0, 50000.0][i], rel=1e-12)
    syms = [ca.SX.sym(n) for n in ("h", "v", "cl", "thr")]
    fr = ac.forces_casadi(*syms)
    fn = ca.Function("t", syms, [fr.drag_n, fr.thrust_n])
    for p in ((1000.0, 100.0, 0.3, 0.5), (8000.0, 250.0, 0.6, 1.0), (0.0, 500.0, 0.1, 1.0)):
        ref = ac.forces(*p)
        np.testing.assert_allclose([float(v) for v in fn(*p)], [ref.drag_n, ref.thrust_n], rtol=1e-12)
    assert ac.forces(0.0, 500.0, 0.1, 1.0).out_of_table is True  # M 1.47 > 1.2: clamped


def test_get_aircraft():
    assert list_aircraft() == ["f4"]
    assert isinstance(get_aircraft("f4"), F4)
    with pytest.raises(UnknownNameError, match="f4"):
        get_aircraft("f16")


def test_scalar_fast_path_matches_scipy_array_path(f4):
    # Floats take the compiled force law, arrays the NumPy one: the same source and tables.
    rng = np.random.default_rng(3)
    m = rng.uniform(-0.2, 2.0, 2000)  # includes clamped points beyond both ends
    h = rng.uniform(-200.0, 23000.0, 2000)
    np.testing.assert_allclose([f4.thrust_max_n(float(a), float(b)) for a, b in zip(m, h)],
                               f4.thrust_max_n(m, h), rtol=1e-13)
    for fn in (f4.cl_alpha, f4.cd0, f4.eta):
        np.testing.assert_allclose([fn(float(a)) for a in m], fn(m), rtol=1e-13)
    hh = rng.uniform(0.0, 20000.0, 200)
    v = rng.uniform(50.0, 550.0, 200)
    cl = rng.uniform(-0.3, 1.0, 200)
    arr = f4.forces(hh, v, cl, 0.7)
    for i in range(0, 200, 7):
        one = f4.forces(float(hh[i]), float(v[i]), float(cl[i]), 0.7)
        for name in ("lift_n", "drag_n", "thrust_n", "fuel_flow_kgps", "alpha_rad", "mach"):
            assert getattr(one, name) == pytest.approx(getattr(arr, name)[i], rel=1e-13)
        assert one.out_of_table == bool(arr.out_of_table[i])


def test_array_path_raise_mode():
    strict = F4(beyond_table="raise")
    with pytest.raises(EnvelopeError, match="h_m"):
        strict.forces(np.array([1000.0, 25000.0]), 200.0, 0.2, 1.0)


def test_casadi_function_sx_mx_and_alpha_helper(f4):
    ca = pytest.importorskip("casadi")
    fn = f4.casadi_function()
    assert fn is f4.casadi_function()  # cached
    assert fn.name_out() == ["lift_n", "drag_n", "thrust_n", "side_n", "fuel_flow_kgps", "thrust_aoa_rad",
                             "alpha_rad", "mach"]
    f4s = F4()
    ref = f4s.forces(4000.0, 230.0, 0.4, 0.6)
    got = fn(4000.0, 230.0, 0.4, 0.6)
    assert float(got[2]) == pytest.approx(ref.thrust_n, rel=1e-13)
    assert float(got[1]) == pytest.approx(ref.drag_n, rel=1e-13)
    x = ca.MX.sym("x", 4)
    jac = ca.Function("j", [x], [ca.jacobian(fn(x[0], x[1], x[2], x[3])[1], x)])
    j = np.array(jac([4000.0, 230.0, 0.4, 0.6])).ravel()
    # finite-difference check of dD/dV on the numeric path
    dv = 1e-4
    fd = (f4s.forces(4000.0, 230.0 + dv, 0.4, 0.6).drag_n - f4s.forces(4000.0, 230.0 - dv, 0.4, 0.6).drag_n) / (2 * dv)
    assert j[1] == pytest.approx(fd, rel=1e-6)
    # constant-coefficient aircraft builds a Function too
    cc = ConstantCoefficientAircraft(mass_kg=1000.0, wing_area_m2=10.0, cl_alpha_per_rad=5.0, cd0=0.03,
                                     k_induced=0.05, thrust_max_n=5000.0)
    assert float(cc.casadi_function()(0.0, 50.0, 0.5, 1.0)[2]) == 5000.0
    # alpha -> CL
    a = atm.atmosphere(0.0)[1]
    assert f4.lift_coefficient_from_alpha(0.1, 0.0, 0.4 * a) == pytest.approx(0.344, rel=1e-12)
    np.testing.assert_allclose(f4.lift_coefficient_from_alpha(np.array([0.1, 0.2]), 0.0, 0.4 * a), [0.344, 0.688],
                               rtol=1e-12)


def test_negative_speed_uses_magnitude(f4):
    pos = f4.forces(3000.0, 200.0, 0.3, 1.0)
    neg = f4.forces(3000.0, -200.0, 0.3, 1.0)
    assert neg.mach == pytest.approx(pos.mach) and neg.out_of_table is False
    assert (neg.lift_n, neg.drag_n, neg.thrust_n) == pytest.approx((pos.lift_n, pos.drag_n, pos.thrust_n))


# Bryson, Desai & Hoffman (1969), every entry: printed values, None = "–" (no data in the paper)
_PRINTED_ROWS = {
    0.0: [24.2, None, None, None, None, None, None, None, None, None],
    0.2: [28.0, 24.6, 21.1, 18.1, 15.2, 12.8, 10.7, None, None, None],
    0.4: [28.3, 25.2, 21.9, 18.7, 15.9, 13.4, 11.2, 7.3, 4.4, None],
    0.6: [30.8, 27.2, 23.8, 20.5, 17.3, 14.7, 12.3, 8.1, 4.9, None],
    0.8: [34.5, 30.3, 26.6, 23.2, 19.8, 16.8, 14.1, 9.4, 5.6, 1.1],
    1.0: [37.9, 34.3, 30.4, 26.8, 23.3, 19.8, 16.8, 11.2, 6.8, 1.4],
    1.2: [36.1, 38.0, 34.9, 31.3, 27.3, 23.6, 20.1, 13.4, 8.3, 1.7],
    1.4: [None, 36.6, 38.5, 36.1, 31.6, 28.1, 24.2, 16.2, 10.0, 2.2],
    1.6: [None, None, None, 38.7, 35.7, 32.0, 28.1, 19.3, 11.9, 2.9],
    1.8: [None, None, None, None, None, 34.6, 31.1, 21.7, 13.3, 3.1],
}
_FILL_LBF = {0.0: [None, 24000, 20300, 17300, 14500, 12200, 10200, 5700, 3400, 100],
             0.2: {7: 6500, 8: 3900, 9: 200}, 0.4: {9: 400}, 0.6: {9: 800}, 1.4: {0: 34300},
             1.6: {0: 32500, 1: 35200, 2: 42100}, 1.8: {0: 30700, 1: 33800, 2: 45700, 3: 41300, 4: 39800}}
_KFT = [0, 5, 10, 15, 20, 25, 30, 40, 50, 70]


def test_every_thrust_entry_and_gap_flag_against_design_md(f4):
    # the tests above sample 13 printed entries; a slip in any other of the 100 went unnoticed
    for i, mach in enumerate(_PRINTED_ROWS):
        fill = _FILL_LBF.get(mach, {})
        fill = dict(enumerate(fill)) if isinstance(fill, list) else fill
        assert f4.thrust_mach[i] == pytest.approx(mach)
        for j, kft in enumerate(_KFT):
            printed = _PRINTED_ROWS[mach][j]
            lbf = printed * 1000 if printed is not None else fill[j]
            assert f4.table_thrust_n[i, j] == pytest.approx(lbf * LBF_TO_N, rel=1e-12), (mach, kft)
            assert f4.thrust_max_n(mach, kft * 304.8) == pytest.approx(lbf * LBF_TO_N, rel=1e-12), (mach, kft)
            assert bool(f4.thrust_gap_mask[i, j]) == (printed is None), (mach, kft)
