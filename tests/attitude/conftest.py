import numpy as np
import pytest

from allattitude.rotation import quat_from_euler


@pytest.fixture(scope="session")
def q0_tilted():
    """A generic start (yaw 0.3, pitch 0.7, roll −0.4 rad): under coning(1, 2) the dual-Euler
    method switches sets twice in 2 s and |pitch| stays below 60°."""
    return np.asarray(quat_from_euler(0.3, 0.7, -0.4), dtype=float)
