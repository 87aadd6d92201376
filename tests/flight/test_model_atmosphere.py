"""The flight model's atmosphere (ICAO tables) against ambiance, on every runtime."""

import numpy as np
import pytest
from ambiance import Atmosphere
from numba import njit

from allattitude.errors import InputError, NonFiniteError
from allattitude.flight.model.atmosphere import atmosphere_from_tables, atmosphere_model, atmosphere_records


def test_against_ambiance_on_its_whole_range():
    h = np.linspace(-5004.0, 81020.0, 430121)  # every 0.2 m
    ref = Atmosphere(h)
    rho, a, p, t = atmosphere_model(h)
    low = h < 32000.0
    # below 32 km: only the rounding of ICAO's tabulated layer-base pressures (22 632.0 Pa at 11 km)
    assert np.max(np.abs(p[low] / ref.pressure[low] - 1)) < 1.9e-6
    assert np.max(np.abs(rho[low] / ref.density[low] - 1)) < 1.9e-6
    assert np.max(np.abs(t[low] / ref.temperature[low] - 1)) < 1e-13
    assert np.max(np.abs(a[low] / ref.speed_of_sound[low] - 1)) < 1e-13
    assert np.max(np.abs(p / ref.pressure - 1)) < 7e-5
    assert np.max(np.abs(a / ref.speed_of_sound - 1)) < 2e-6


def test_pressure_continuous_and_temperature_kinked_at_the_tropopause():
    hgp = 11000.0
    h = 6356766.0 * hgp / (6356766.0 - hgp)  # geometric altitude of the 11 km geopotential base
    d = 1e-6
    p_lo, p_hi = atmosphere_model(h - d)[2], atmosphere_model(h + d)[2]
    assert abs(p_hi / p_lo - 1) < 1e-9
    t_lo, t_mid, t_hi = (atmosphere_model(v)[3] for v in (h - 100.0, h, h + 100.0))
    assert t_hi == pytest.approx(t_mid, rel=1e-14) and t_lo > t_mid + 0.6


@njit(cache=False)
def _nb(h, data, o_t, o_lnp):
    return atmosphere_from_tables(h, data, o_t, o_lnp)


def test_numba_and_casadi_equal_numpy():
    ca = pytest.importorskip("casadi")
    ca.GlobalOptions.setNumpyMode(1)
    rec = atmosphere_records()
    hs = np.concatenate([np.linspace(-5000, 81000, 301), [10999.0, 11019.0, 11020.0, 20063.0, 20064.0]])
    ref = np.array(atmosphere_model(hs)).T
    s = ca.SX.sym("h")
    f = ca.Function("a", [s], [ca.vertcat(*[ca.SX(v) for v in atmosphere_model(s)])])
    for h, r in zip(hs, ref):
        np.testing.assert_allclose(np.array(_nb(float(h), *rec)), r, rtol=1e-13)
        np.testing.assert_allclose(np.array(f(h)).ravel(), r, rtol=1e-12)


def test_bad_altitudes():
    with pytest.raises(InputError, match="outside"):
        atmosphere_model(90000.0)
    with pytest.raises(NonFiniteError):
        atmosphere_model(np.array([0.0, np.nan]))
