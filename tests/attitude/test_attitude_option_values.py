"""Issue 13 item 6 (the attitude part): bad method options raise typed errors naming the option.

Before the fix dual_euler / euler321 options and ``t0_s=[1, 2]`` raised raw ValueError / TypeError.
(The aircraft-data part is tests/flight/test_aircraft_data_checks.py.)
"""

from __future__ import annotations

import numpy as np
import pytest

from allattitude import propagate, propagate_batch
from allattitude.errors import ConfigError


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
