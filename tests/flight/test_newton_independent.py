"""Every formulation's RHS against Newton's law built independently of the package's physics helpers.

The derivation checks in ``test_eom_<name>.py`` compare each RHS with
``_physics.newton_acceleration_ned``, which shares ``wind_force_components`` (and each module's
own ``dcm``) with the formulations: a sign slip there would cancel out. Here Newton's vector is
written from the thesis's force decomposition (2.7)-(2.9),

    m a = T (cos eps cos nu i_w + cos eps sin nu j_w - sin eps k_w) - D i_w - Q j_w - L k_w + m g k_h,

with the wind axes i_w, j_w, k_w taken from SciPy rotations of each formulation's own angles
(frames as the thesis defines them), and the implied acceleration is a central finite
difference of the velocity along the RHS direction. No package function enters the
reference side.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from allattitude.flight.eom import euler, inertial, quaternion, regularized, two_system, two_system_rpy
from allattitude.flight.eom import vertical_plane

RNG = np.random.default_rng(5_2026)
G = 9.80665
DOWN = np.array([0.0, 0.0, 1.0])
# thesis set-2 vertical frame (eq. 3.9): i_v = k_h, j_v = j_h, k_v = -i_h; columns = v axes in NED
REF_FROM_VERTICAL = np.column_stack([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


def axes_321(chi, gamma, mu):
    """Columns i_w, j_w, k_w in NED of the 3-2-1 (heading, flight path, bank) wind axes."""
    return Rotation.from_euler("ZYX", [chi, gamma, mu]).as_matrix()


def newton(axes, m, T, D, L, Q, eps, nu):
    i, j, k = axes[:, 0], axes[:, 1], axes[:, 2]
    f = T * (np.cos(eps) * np.cos(nu) * i + np.cos(eps) * np.sin(nu) * j - np.sin(eps) * k) - D * i - Q * j - L * k
    return f / m + G * DOWN


def random_forces(zero_side=False):
    T, D, L = RNG.uniform(0, 8e4), RNG.uniform(0, 3e4), RNG.uniform(-5e4, 2e5)
    Q, eps, nu = RNG.uniform(-1e4, 1e4), RNG.uniform(-0.3, 0.5), RNG.uniform(-0.2, 0.2)
    if zero_side:
        Q, nu = 0.0, 0.0
    return T, D, L, Q, eps, nu, RNG.uniform(0, 5)


def implied(velocity, state, rate, time_rate=1.0):
    """d(velocity)/dt along ``rate`` (d state / d s), by a 4th-order central difference."""
    state, rate = np.asarray(state, float), np.asarray(rate, float)
    h = 1e-4 / max(1.0, np.max(np.abs(rate[3:])))
    v = lambda a: np.asarray(velocity(state + a * rate), float)  # noqa: E731
    d = (8 * (v(h) - v(-h)) - (v(2 * h) - v(-2 * h))) / (12 * h)
    return d / time_rate


def check(name, velocity, axes_of, make_state, rhs, control, n=60, zero_side=False, time_index=None,
          position_rate=True):
    worst = 0.0
    for _ in range(n):
        st, u = make_state()
        T, D, L, Q, eps, nu, beta = random_forces(zero_side)
        f = np.asarray(rhs(*st, u, T, D, L, Q, eps, nu, beta, G), float)
        dt_ds = f[time_index] if time_index is not None else 1.0
        a_imp = implied(velocity, st, f, dt_ds)
        a_new = newton(axes_of(st, u), st[control], T, D, L, Q, eps, nu)
        worst = max(worst, np.max(np.abs(a_imp - a_new)) / (1.0 + np.max(np.abs(a_new))))
        if position_rate:  # x', y', h' are the velocity itself (h = -z)
            v = velocity(np.asarray(st, float))
            np.testing.assert_allclose(np.asarray(f[:3]) / dt_ds, [v[0], v[1], -v[2]], rtol=1e-12, atol=1e-9)
    assert worst < 1e-7, (name, worst)


def uni(lo, hi):
    return float(RNG.uniform(lo, hi))


def pos():
    return [uni(-1e4, 1e4), uni(-1e4, 1e4), uni(0, 2e4)]


def test_euler_2_16():
    def make():
        return [*pos(), uni(50, 600), uni(-np.pi, np.pi), uni(-1.4, 1.4), uni(5e3, 3e4)], uni(-np.pi, np.pi)
    vel = lambda s: s[3] * axes_321(s[4], s[5], 0.0)[:, 0]  # noqa: E731
    check("euler", vel, lambda s, mu: axes_321(s[4], s[5], mu), make, euler.rhs, 6)


def test_regularized_2_17_to_2_19():
    def make():
        return [*pos(), uni(50, 600), uni(-np.pi, np.pi), uni(-1.4, 1.4), uni(5e3, 3e4), uni(0, 50)], \
            uni(-np.pi, np.pi)
    vel = lambda s: s[3] * axes_321(s[4], s[5], 0.0)[:, 0]  # noqa: E731
    check("regularized", vel, lambda s, mu: axes_321(s[4], s[5], mu), make, regularized.rhs, 6, time_index=7)
    # dt/dtau = cos(gamma) and dm/dtau = -beta cos(gamma) (2.18, 2.19)
    st = [0, 0, 1000, 200, 0.3, 1.1, 1e4, 0.0]
    f = regularized.rhs(*st, 0.2, 1e4, 1e3, 1e4, 0.0, 0.1, 0.0, 2.0, G)
    assert f[7] == pytest.approx(np.cos(1.1)) and f[6] == pytest.approx(-2.0 * np.cos(1.1))


def test_inertial_3_6():
    def make():
        V, chi, gam = uni(50, 600), uni(-np.pi, np.pi), uni(-1.4, 1.4)
        return [*pos(), V * np.cos(gam) * np.cos(chi), V * np.cos(gam) * np.sin(chi), V * np.sin(gam),
                uni(5e3, 3e4)], uni(-np.pi, np.pi)

    def axes(s, mu):
        return axes_321(np.arctan2(s[4], s[3]), np.arctan2(s[5], np.hypot(s[3], s[4])), mu)
    check("inertial", lambda s: np.array([s[3], s[4], -s[5]]), axes, make, inertial.rhs, 6)


def test_two_system_set2_3_15():
    def make():
        return [*pos(), uni(50, 600), uni(-np.pi, np.pi), uni(-1.4, 1.4), uni(5e3, 3e4)], uni(-np.pi, np.pi)

    def axes(s, phi):  # yaw-pitch-roll from the vertical frame
        return REF_FROM_VERTICAL @ Rotation.from_euler("ZYX", [s[4], s[5], phi]).as_matrix()
    check("two_system set 2", lambda s: s[3] * axes(s, 0.0)[:, 0], axes, make, two_system.rhs_set2, 6)


def test_two_system_rpy_set2_a5_to_a13():
    def make():
        return [*pos(), uni(50, 600), uni(-np.pi, np.pi), uni(-1.4, 1.4), uni(-np.pi, np.pi), uni(5e3, 3e4)], \
            uni(-3, 3)

    def axes(s, p_w):  # roll phi about i_v, pitch theta, yaw psi (A.1-A.3): intrinsic X, Y, Z
        return REF_FROM_VERTICAL @ Rotation.from_euler("XYZ", [s[6], s[5], s[4]]).as_matrix()
    check("two_system_rpy set 2", lambda s: s[3] * axes(s, 0.0)[:, 0], axes, make, two_system_rpy.rhs_set2, 7)


def test_two_system_rpy_set2_rolls_at_the_commanded_rate():
    # omega from the finite-difference attitude change; its i_w component is the control p_w
    for _ in range(30):
        st = np.array([*pos(), uni(50, 600), uni(-np.pi, np.pi), uni(-1.2, 1.2), uni(-np.pi, np.pi),
                       uni(5e3, 3e4)])
        p_w = uni(-3, 3)
        f = np.asarray(two_system_rpy.rhs_set2(*st, p_w, *random_forces(), G), float)
        h = 1e-6
        r = lambda s: Rotation.from_euler("XYZ", [s[6], s[5], s[4]])  # noqa: E731
        w = (r(st - h * f).inv() * r(st + h * f)).as_rotvec() / (2 * h)
        assert w[0] == pytest.approx(p_w, abs=1e-6)


def test_vertical_plane_3_35_any_gamma():
    chi0 = 0.7

    def make():
        return [*pos(), uni(50, 600), uni(-2 * np.pi, 2 * np.pi), uni(5e3, 3e4)], float(RNG.choice([0.0, np.pi]))

    def rhs(*a):
        return vertical_plane.rhs(*a[:7], chi0, *a[7:])
    vel = lambda s: s[3] * axes_321(chi0, s[4], 0.0)[:, 0]  # noqa: E731
    check("vertical_plane", vel, lambda s, mu: axes_321(chi0, s[4], mu), make, rhs, 5, zero_side=True)


def _quat_state():
    q = RNG.normal(size=4)
    q /= np.linalg.norm(q)
    return [*pos(), uni(50, 600), *q, uni(5e3, 3e4)]


def _quat_axes(s, *_):
    # q = C_wind<-ref (scalar first, Hamilton): SciPy's matrix of q is C^T, columns = wind axes in NED
    return Rotation.from_quat(np.asarray(s[4:8]), scalar_first=True).as_matrix()


def test_quaternion_4_53():
    def vel(s):
        q = np.asarray(s[4:8], float)
        return s[3] * _quat_axes([*s[:4], *(q / np.linalg.norm(q))])[:, 0]
    check("quaternion", vel, _quat_axes, lambda: (_quat_state(), uni(-3, 3)), quaternion.rhs, 8)


def test_quaternion_rolls_at_p_w_and_keeps_the_norm():
    for _ in range(30):
        st = np.array(_quat_state())
        p_w = uni(-3, 3)
        f = np.asarray(quaternion.rhs(*st, p_w, *random_forces(), G), float)
        h = 1e-6
        r = lambda s: Rotation.from_quat(s[4:8], scalar_first=True)  # noqa: E731
        w = (r(st - h * f).inv() * r(st + h * f)).as_rotvec() / (2 * h)  # body (wind-axis) rates
        assert w[0] == pytest.approx(p_w, abs=1e-6)
        assert float(st[4:8] @ f[4:8]) == pytest.approx(0.0, abs=1e-9)  # d|q|^2/dt = 0 exactly
