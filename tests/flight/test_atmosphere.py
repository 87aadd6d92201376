"""Standard atmosphere: the ambiance wrapper, and the test truths (a coded ICAO, a smooth CasADi expression)."""

import numpy as np
import pytest

from allattitude.errors import InputError, NonFiniteError
from allattitude.flight import atmosphere as atm

import reference_atmospheres as ref


def test_ambiance_sea_level_values():
    rho, a, p, t = atm.atmosphere(0.0)
    assert isinstance(rho, float)
    assert rho == pytest.approx(1.225, rel=1e-6)
    assert a == pytest.approx(340.294, rel=1e-5)
    assert p == pytest.approx(101325.0, rel=1e-12)
    assert t == pytest.approx(288.15, rel=1e-12)


def test_ambiance_shapes_and_shortcuts():
    h = np.array([[0.0, 1000.0], [5000.0, 11000.0]])
    out = atm.atmosphere(h)
    assert all(o.shape == (2, 2) for o in out)
    np.testing.assert_array_equal(atm.density(h), out[0])
    np.testing.assert_array_equal(atm.speed_of_sound(h), out[1])


@pytest.mark.parametrize("fn", [atm.atmosphere, ref.atmosphere_icao, ref.atmosphere_smooth])
@pytest.mark.parametrize("h", [-6000.0, 90000.0, [0.0, 1e6]])
def test_out_of_range_names_h(fn, h):
    with pytest.raises(InputError, match="h_m"):
        fn(h)


@pytest.mark.parametrize("fn", [atm.atmosphere, ref.atmosphere_icao, ref.atmosphere_smooth])
def test_nan_raises(fn):
    with pytest.raises(NonFiniteError, match="h_m"):
        fn(float("nan"))
    with pytest.raises(NonFiniteError, match="h_m"):
        fn(np.array([0.0, np.inf]))


def test_icao_fast_path_matches_ambiance_everywhere():
    h = np.concatenate([np.linspace(atm.H_MIN_M, atm.H_MAX_M, 20011), [11000.0, 20000.0, 32000.0]])
    for fast, truth in zip(ref.atmosphere_icao(h), atm.atmosphere(h)):
        np.testing.assert_allclose(fast, truth, rtol=1e-12)
    # scalar path (pure math) agrees with the array path
    for x in (-4000.0, 0.0, 10999.0, 11500.0, 25000.0, 60000.0):
        s = ref.atmosphere_icao(x)
        v = ref.atmosphere_icao(np.array([x]))
        assert all(isinstance(si, float) for si in s)
        np.testing.assert_allclose(s, [vi[0] for vi in v], rtol=1e-14)


def test_smooth_matches_ambiance_0_to_25_km():
    # Measured (every 1 m, 0-25 km): density 4.2e-4 at ~10.96 km, speed of sound 2.1e-4 at
    # ~11.08 km (the rounded tropopause kink); away from the blends ~1.8e-6 (density: the
    # ambiance table rounds the 11 km base pressure to 22632.0 Pa).
    h = np.arange(0.0, 25000.0 + 1.0, 1.0)
    rho, a, p, t = atm.atmosphere(h)
    rho_s, a_s, p_s, t_s = ref.atmosphere_smooth(h)
    err_rho = np.max(np.abs(rho_s / rho - 1.0))
    err_a = np.max(np.abs(a_s / a - 1.0))
    assert err_rho < 5e-4
    assert err_a < 2.5e-4
    assert np.max(np.abs(p_s / p - 1.0)) < 1e-5
    far = (np.abs(h - 11000.0) > 1500.0) & (np.abs(h - 20000.0) > 1500.0)
    assert np.max(np.abs(rho_s[far] / rho[far] - 1.0)) < 5e-6
    assert np.max(np.abs(a_s[far] / a[far] - 1.0)) < 1e-9


def test_smooth_is_smooth_through_tropopause():
    # Second differences of T stay bounded (no kink): |T''| <= L / blend width.
    h = np.linspace(10000.0, 12000.0, 4001)
    t = ref.atmosphere_smooth(h)[3]
    d2 = np.diff(t, 2) / (h[1] - h[0]) ** 2
    assert np.max(np.abs(d2)) < 1.1 * ref.LAPSE_TROPO_KPM / ref.BLEND_WIDTH_M
    # the exact model does have a kink there: its second difference spikes
    t_exact = ref.atmosphere_icao(h)[3]
    assert np.max(np.abs(np.diff(t_exact, 2))) / (h[1] - h[0]) ** 2 > 10 * np.max(np.abs(d2))


def test_smooth_on_casadi_symbols_matches_numeric():
    ca = pytest.importorskip("casadi")
    ca.GlobalOptions.setNumpyMode(1)
    for sym in (ca.SX.sym("h"), ca.MX.sym("h")):
        f = ca.Function("atm", [sym], list(ref.atmosphere_smooth(sym)))
        for h in (0.0, 3000.0, 10950.0, 11000.0, 15000.0, 20000.0, 25000.0):
            got = [float(v) for v in f(h)]
            np.testing.assert_allclose(got, ref.atmosphere_smooth(h), rtol=1e-13)
    # derivative of density is finite and negative through the blends
    h = ca.SX.sym("h")
    drho = ca.Function("d", [h], [ca.jacobian(ref.atmosphere_smooth(h)[0], h)])
    assert all(float(drho(x)) < 0 for x in (0.0, 11000.0, 20000.0, 25000.0))


def test_the_moved_reference_atmospheres_are_deprecated_aliases():
    """atmosphere_icao / atmosphere_smooth left the package (test truths); the old names still work, warning."""
    with pytest.warns(DeprecationWarning, match="atmosphere_icao"):
        icao = atm.atmosphere_icao
    assert icao is atm.atmosphere
    with pytest.warns(DeprecationWarning, match="atmosphere_smooth"):
        smooth = atm.atmosphere_smooth
    assert smooth is atm.atmosphere_model
    with pytest.raises(AttributeError):
        atm.no_such_atmosphere


def test_sea_level_density_constant_is_the_coded_icao_value():
    assert atm.RHO0_KGPM3 == ref.atmosphere_icao(0.0)[0]  # bit for bit: the aircraft limits use it
