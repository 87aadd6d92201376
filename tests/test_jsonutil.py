import json
import math

import numpy as np

from allattitude._jsonutil import to_jsonable


def test_numpy_values_and_non_finite_become_plain_json():
    data = {1: np.float64(1.5), "a": np.array([1.0, np.nan, np.inf]), "b": (np.int32(3), np.bool_(True)), "c": -math.inf}
    out = to_jsonable(data)
    assert out == {"1": 1.5, "a": [1.0, None, None], "b": [3, True], "c": None}
    json.dumps(out, allow_nan=False)  # strict JSON accepts it
    assert type(out["b"][0]) is int and type(out["b"][1]) is bool
