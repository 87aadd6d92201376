"""Issue 13 item 6 (the aircraft part): bad aircraft data raise typed errors naming the field.

Before the fix ``ConstantCoefficientAircraft(mass_kg=-1)`` raised "math domain error" and NaN area,
cd0, thrust or Isp were accepted. (The propagate-option part is tests/attitude/test_attitude_option_values.py.)
"""

from __future__ import annotations

import math

import pytest

from allattitude.errors import AllAttitudeError, InputError
from allattitude.flight.aircraft import ConstantCoefficientAircraft, TableAircraft


AC = dict(mass_kg=15000.0, wing_area_m2=50.0, cl_alpha_per_rad=3.5, cd0=0.02, k_induced=0.1, thrust_max_n=6e4,
          isp_s=1600.0)


@pytest.mark.parametrize("key, value", [
    ("mass_kg", -1.0), ("mass_kg", 0.0), ("mass_kg", math.nan), ("wing_area_m2", math.nan), ("wing_area_m2", -2.0),
    ("cl_alpha_per_rad", 0.0), ("cl_alpha_per_rad", "x"), ("cd0", math.nan), ("cd0", -0.01), ("k_induced", -1.0),
    ("thrust_max_n", math.nan), ("thrust_max_n", -5.0), ("isp_s", math.nan), ("isp_s", 0.0), ("isp_s", math.inf),
    ("thrust_incidence_rad", math.nan), ("mass_kg", None),
])
def test_constant_coefficient_aircraft_checks_its_data_at_construction(key, value):
    with pytest.raises(InputError, match=key):
        ConstantCoefficientAircraft(**{**AC, key: value})


@pytest.mark.parametrize("key, value", [
    ("mass_kg", -1.0), ("wing_area_m2", math.nan), ("cd0", [0.02, math.nan]), ("cl_alpha_per_rad", [3.5, -1.0]),
    ("thrust_max_n", math.nan), ("isp_s", math.nan), ("mach", [0.5, 0.2]), ("k_induced", [0.1]),
])
def test_table_aircraft_checks_its_data_at_construction(key, value):
    kw = dict(mass_kg=15000.0, wing_area_m2=50.0, mach=[0.2, 0.9], cl_alpha_per_rad=[3.5, 3.6], cd0=[0.02, 0.03],
              k_induced=[0.1, 0.1], thrust_max_n=6e4, isp_s=1600.0)
    with pytest.raises(InputError, match=key):
        TableAircraft(**{**kw, key: value})


def test_valid_aircraft_still_build():
    assert ConstantCoefficientAircraft(**AC).mass_kg == 15000.0
    assert ConstantCoefficientAircraft(**{**AC, "isp_s": None, "cd0": 0.0, "k_induced": 0.0,
                                          "thrust_max_n": 0.0}).isp_s is None
    assert isinstance(TableAircraft(mass_kg=1e4, wing_area_m2=30.0, mach=[0.2, 0.9], cl_alpha_per_rad=[3.5, 3.6],
                                    cd0=[0.02, 0.03], k_induced=[0.1, 0.1], thrust_max_n=[5e4, 6e4]).mass_kg, float)


def test_errors_are_allattitude_errors():
    with pytest.raises(AllAttitudeError):
        ConstantCoefficientAircraft(**{**AC, "mass_kg": -1})
