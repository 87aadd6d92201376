"""Issue 13 item 6: bad options and aircraft data raise typed errors naming the option.

Before the fix dual_euler / euler321 options and ``t0_s=[1, 2]`` raised raw ValueError /
TypeError; ``ConstantCoefficientAircraft(mass_kg=-1)`` raised "math domain error" and NaN area,
cd0, thrust or Isp were accepted.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from allattitude import propagate, propagate_batch
from allattitude.errors import AllAttitudeError, ConfigError, InputError
from allattitude.flight.aircraft import ConstantCoefficientAircraft, TableAircraft


# ---------------------------------------------------------------------------------------------- item 6

@pytest.mark.parametrize("method, key, value", [
    ("dual_euler", "switch_to_reversed_rad", "x"),
    ("dual_euler", "switch_to_reversed_rad", None),
    ("dual_euler", "switch_to_ordinary_rad", "x"),
    ("dual_euler", "switch_to_ordinary_rad", None),
    ("dual_euler", "switch_to_ordinary_rad", [0.1, 0.2]),
    ("euler321", "singularity_margin_rad", "abc"),
    ("euler321", "singularity_margin_rad", None),
    ("euler321", "singularity_margin_rad", np.array([0.1, 0.2])),
    ("euler321", "singularity_margin_rad", True),
    ("quaternion", "t0_s", [1, 2]),
    ("quaternion", "t0_s", "0"),
    ("dcm", "t0_s", None),
])
def test_bad_method_options_are_typed_errors_naming_the_option(method, key, value):
    with pytest.raises(ConfigError, match=key):
        propagate("shin2006", 1.0, 0.01, method=method, **{key: value})
    with pytest.raises(ConfigError, match=key):
        propagate_batch("shin2006", 1.0, 0.01, np.array([[1.0, 0, 0, 0]]), method=method, **{key: value})


def test_numeric_option_values_still_work():
    tr = propagate("shin2006", 1.0, 0.01, method="euler321", singularity_margin_rad=np.float32(0.05), t0_s=np.array(2))
    assert tr.options["singularity_margin_rad"] == pytest.approx(0.05) and tr.t[0] == 2.0
    tr = propagate("shin2006", 1.0, 0.01, method="dual_euler", switch_to_reversed_rad=1, switch_to_ordinary_rad=0.5)
    assert tr.options["switch_to_reversed_rad"] == 1.0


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
