"""Still air is bit-identical to the equations without wind (issue 21): every path, every formulation.

The reference (``tests/flight/data/still_air_reference.npz``) was recorded from main at 5bcee44,
before the wind terms existed (``still_air_cases.py``).  Each case is flown again with no wind
and with ``NoWind()`` and every recorded column and state must be equal bit for bit; the new
wind columns are zero and the ground speed is the airspeed.
"""

import numpy as np
import pytest

import still_air_cases as S
from allattitude.air import NoWind

REF = np.load(S.DATA)
CASES = {c[0]: c for c in S.cases()}


@pytest.mark.parametrize("wind", [None, NoWind()], ids=["none", "NoWind"])
@pytest.mark.parametrize("name", list(CASES))
def test_still_air_matches_the_recording_bit_for_bit(name, wind):
    _, f, ini, ctl, kw = CASES[name]
    tr = S.fly(name, f, ini, ctl, kw, wind=wind)
    assert tr.status == str(REF[f"{name}/status"]) and len(tr) == int(REF[f"{name}/n"])
    cols = tr.columns()
    recorded = [k[len(name) + 1:] for k in REF.files if k.startswith(name + "/")]
    for col in recorded:
        if col in ("status", "n"):
            continue
        got = S.thin(tr.states if col == "states" else cols[col])
        np.testing.assert_array_equal(got, REF[f"{name}/{col}"], err_msg=f"{name}: {col}")
    for col in ("wind_n_mps", "wind_e_mps", "wind_up_mps"):
        assert np.all(cols[col] == 0.0)
    np.testing.assert_array_equal(cols["ground_speed_mps"], cols["speed_mps"])
    assert "wind" not in tr.settings
