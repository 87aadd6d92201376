"""``state_derivatives(x, u, p)``: one pure model per formulation, the same on NumPy, numba and CasADi."""

import zlib

import numpy as np
import pytest

from allattitude.errors import UnknownNameError

from allattitude.flight.aircraft import F4, ConstantCoefficientAircraft
from allattitude.flight.eom import formulation_class, get_model, list_formulations

FORMS = list_formulations()
CASES = [(f, s) for f in FORMS for s in sorted(get_model(f).sets)]


def random_states(model, set_index, rng, n=200):
    st, ct, _ = model.sets[set_index]
    x = np.empty((n, len(st)))
    x[:, 0] = rng.uniform(-2e4, 2e4, n)
    x[:, 1] = rng.uniform(-2e4, 2e4, n)
    # altitudes across the tropopause (11 019 m), the table top (21 336 m) and just below 0
    x[:, 2] = np.concatenate([rng.uniform(-300, 23000, n - 40), rng.uniform(10900, 11150, 20),
                              rng.uniform(21200, 21500, 20)])
    x[:, 3] = rng.uniform(60, 640, n)  # Mach up to ~2: beyond the 1.8 table edge too
    names = st.names
    for i, name in enumerate(names):
        if name.endswith("_rad") and i > 3:
            x[:, i] = rng.uniform(-1.45, 1.45, n) if "pitch" in name or "flight_path" in name else \
                rng.uniform(-np.pi, np.pi, n)
    if "q0" in names:
        q = rng.normal(size=(n, 4))
        x[:, 4:8] = q / np.linalg.norm(q, axis=1, keepdims=True)
    if "vn_mps" in names:
        v = rng.normal(size=(n, 3))
        x[:, 3:6] = v / np.linalg.norm(v, axis=1, keepdims=True) * rng.uniform(60, 600, (n, 1))
    if "unused" in names:
        x[:, names.index("unused")] = 0.0
    if "t_s" in names:
        x[:, names.index("t_s")] = rng.uniform(0, 100, n)
    x[:, names.index("mass_kg")] = rng.uniform(1.2e4, 2.2e4, n)
    u = np.column_stack([rng.uniform(-0.4, 1.2, n), rng.uniform(0, 1, n), rng.uniform(-np.pi, np.pi, n)])
    return x, u


@pytest.fixture(scope="module")
def f4():
    return F4()


@pytest.mark.parametrize("name,set_index", CASES)
def test_numpy_compiled_and_casadi_agree_at_200_random_states(name, set_index, f4):
    pytest.importorskip("casadi")
    model = get_model(name)
    p = f4.params(plane_heading_rad=0.4, thrust_sideslip_rad=0.01)
    x, u = random_states(model, set_index, np.random.default_rng(zlib.crc32(f"{name}/{set_index}".encode())))
    ref = model.evaluate(x, u, p, set_index)
    assert ref.shape == x.shape and np.all(np.isfinite(ref))
    comp = model.compiled(set_index)
    got_nb = np.array([comp(xi, ui, p) for xi, ui in zip(x, u)])
    fn_sx = model.casadi_function(p, set_index)
    fn_mx = model.casadi_function(p, set_index, kind="MX")
    got_sx = np.array(fn_sx.map(len(x))(x.T, u.T)).T
    got_mx = np.array([np.array(fn_mx(a, b)).ravel() for a, b in zip(x[:20], u[:20])])
    scale = np.abs(ref) + 1e-9 * (1.0 + np.abs(ref).max(axis=0))
    for got in (got_nb, got_sx):
        assert np.max(np.abs(got - ref) / scale) < 1e-12
    assert np.max(np.abs(got_mx - ref[:20]) / scale[:20]) < 1e-12
    # one state at a time (floats) equals the batch row
    one = model.evaluate(x[7], u[7], p, set_index)
    np.testing.assert_allclose(one, ref[7], rtol=1e-15)


@pytest.mark.parametrize("name,set_index", CASES)
def test_equals_the_formulations_own_rhs_on_the_aircraft_forces(name, set_index, f4):
    """Independent of the model glue: Aircraft.forces + the module's raw rhs, slot by slot."""
    import importlib

    model = get_model(name)
    mod = importlib.import_module(formulation_class(name).__module__)
    rhs = getattr(mod, "rhs" if set_index == 1 and hasattr(mod, "rhs") else f"rhs_set{set_index}")
    p = f4.params(plane_heading_rad=-0.7)
    x, u = random_states(model, set_index, np.random.default_rng(5), n=50)
    ref = model.evaluate(x, u, p, set_index)
    for xi, ui, ri in zip(x, u, ref):
        speed = float(np.linalg.norm(xi[3:6])) if name == "inertial" else float(xi[3])
        fr = f4.forces(float(xi[2]), speed, float(ui[0]), float(ui[1]))
        forces = (fr.thrust_n, fr.drag_n, fr.lift_n, fr.side_n, fr.thrust_aoa_rad, 0.0, fr.fuel_flow_kgps, 9.80665)
        extra = (-0.7,) if name == "vertical_plane" else ()
        want = np.array(rhs(*xi, ui[2], *extra, *forces))
        np.testing.assert_allclose(ri, want, rtol=1e-13, atol=1e-12)


def test_layouts_are_data_matching_the_driver_and_the_outputs():
    for name in FORMS:
        model = get_model(name)
        cls = formulation_class(name)
        assert len(model.state) == len(cls.state_names)
        assert model.control.names[:2] == ("lift_coefficient", "throttle")
        for st, ct, _ in model.sets.values():
            assert all(e.unit and e.description for e in (*st, *ct))
            assert len(set(st.names)) == len(st)
        assert model.state.index("h_m") == 2
        with pytest.raises(UnknownNameError, match="entries"):
            model.state.index("nope")


def test_symbolic_jacobian_matches_finite_differences(f4):
    ca = pytest.importorskip("casadi")
    model = get_model("quaternion")
    p = f4.params()
    fn = model.casadi_function(p)
    x = ca.SX.sym("x", 9)
    u = ca.SX.sym("u", 3)
    jac = ca.Function("j", [x, u], [ca.jacobian(fn(x, u), x)])
    x0 = np.array([0.0, 0.0, 6000.0, 240.0, 0.9, 0.1, 0.3, 0.2, 17000.0])
    x0[4:8] /= np.linalg.norm(x0[4:8])
    u0 = np.array([0.4, 0.9, 0.3])
    j = np.array(jac(x0, u0))
    for k in range(9):
        d = np.zeros(9)
        d[k] = 1e-6 * max(1.0, abs(x0[k]))
        fd = (model.evaluate(x0 + d, u0, p) - model.evaluate(x0 - d, u0, p)) / (2 * d[k])
        np.testing.assert_allclose(j[:, k], fd, rtol=2e-5, atol=1e-9)


def test_constant_coefficient_aircraft_has_the_same_model():
    ac = ConstantCoefficientAircraft(mass_kg=9000.0, wing_area_m2=25.0, cl_alpha_per_rad=4.5, cd0=0.02,
                                     k_induced=0.09, thrust_max_n=40000.0, isp_s=2000.0)
    model = get_model("euler")
    x = np.array([0.0, 0.0, 3000.0, 150.0, 0.2, 0.1, 9000.0])
    u = np.array([0.5, 0.7, 0.3])
    d = model.evaluate(x, u, ac.params())
    fr = ac.forces(3000.0, 150.0, 0.5, 0.7)
    assert d[6] == pytest.approx(-fr.fuel_flow_kgps, rel=1e-14)
    assert d[3] == pytest.approx((fr.thrust_n * np.cos(fr.thrust_aoa_rad) - fr.drag_n) / 9000.0
                                 - 9.80665 * np.sin(0.1), rel=1e-13)


def test_bad_input_is_a_clear_error(f4):
    from allattitude.errors import NonFiniteError, ShapeError, UnknownNameError

    model = get_model("quaternion")
    x = np.array([0, 0, 3000, 250, 1, 0, 0, 0, 19000.0])
    with pytest.raises(NonFiniteError, match="'h_m'"):
        model.evaluate(np.where(np.arange(9) == 2, np.nan, x), [0.3, 1.0, 0.0], f4.params())
    with pytest.raises(NonFiniteError, match="'roll_rate_rps'"):
        model.evaluate(x, [0.3, 1.0, np.inf], f4.params())
    with pytest.raises(ShapeError, match="9 entries"):
        model.evaluate(x[:8], [0.3, 1.0, 0.0], f4.params())
    with pytest.raises(UnknownNameError, match="kind"):
        model.casadi_function(f4.params(), kind="DM")
    with pytest.raises(UnknownNameError, match="formulation"):
        get_model("quaternions")


@pytest.mark.parametrize("name", ["quaternion", "euler", "vertical_plane"])
def test_both_mx_table_forms_agree(name, f4):
    """Tables as B-spline nodes (optimizers) and as search-and-gather (generated C): one function,
    across the tropopause and beyond the table edges."""
    model = get_model(name)
    p = f4.params()
    fb = model.casadi_function(p, kind="MX", tables="bspline")
    fg = model.casadi_function(p, kind="MX", tables="gather")
    x, u = random_states(model, 1, np.random.default_rng(11))
    a = np.asarray(fb.map(x.shape[0])(x.T, u.T)).T
    b = np.asarray(fg.map(x.shape[0])(x.T, u.T)).T
    assert np.all(np.abs(a - b) <= 1e-12 * np.maximum(np.abs(b), np.max(np.abs(b), axis=0)))
