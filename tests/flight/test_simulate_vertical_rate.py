"""chi' sin(gamma) at the exact vertical: 0 in plane, NaN (undefined) out of plane, never a fake number."""

import math
from types import SimpleNamespace

from allattitude.flight.simulate import heading_rate_times_sin_gamma


def _case(bank_rad):
    st = SimpleNamespace(mass_kg=10000.0, speed_mps=150.0, bank_rad=bank_rad, flight_path_rad=math.pi / 2)
    env = SimpleNamespace(g=9.80665, thrust_sideslip_rad=0.0)
    forces = (50000.0, 20000.0, 80000.0, 0.0, 0.0)  # T, D, L, side force, thrust angle
    return heading_rate_times_sin_gamma(st, forces, env)


def test_in_plane_at_vertical_is_zero():
    assert _case(0.0) == 0.0


def test_out_of_plane_at_vertical_is_nan_not_a_placeholder():
    v = _case(0.3)  # lift has a horizontal component: the heading rate is unbounded
    assert math.isnan(v)


def test_off_vertical_matches_the_formula():
    st = SimpleNamespace(mass_kg=10000.0, speed_mps=150.0, bank_rad=0.3, flight_path_rad=0.4)
    env = SimpleNamespace(g=9.80665, thrust_sideslip_rad=0.0)
    T, D, L, Q, eps = 50000.0, 20000.0, 80000.0, 0.0, 0.0
    m, V, g, mu, gam = 10000.0, 150.0, 9.80665, 0.3, 0.4
    q_w = (T * math.sin(eps) + L - m * g * math.cos(mu) * math.cos(gam)) / (m * V)
    r_w = (-Q + m * g * math.sin(mu) * math.cos(gam)) / (m * V)
    expected = (q_w * math.sin(mu) + r_w * math.cos(mu)) * math.tan(gam)
    assert math.isclose(heading_rate_times_sin_gamma(st, (T, D, L, Q, eps), env), expected, rel_tol=1e-13)
