"""Compiled fixed-step kernels of the geometric quaternion steppers q ← q ⊗ Exp(σ).

The twin of :mod:`._kernels` (which holds the additive driver, the rate lookup :func:`_rate`
and the cache tag) for the Lie-group schemes of :mod:`allattitude.integrate.lie`: one driver,
:func:`_lie_body`, specialised per scheme by :func:`make_lie_kernels` (numba, ``cache=True``).
"""

from __future__ import annotations

from numba import njit, prange

from ._kernels import _FACTORY_CACHE, _buss2, _dexpinv, _expq, _magnus, _qmul, _rate, _tag

__all__ = ["make_lie_kernels"]


@njit(inline="always", error_model="numpy")
def _lie_body(gid, x0, n_steps, h, t0, stride, c, srow, scol, prof, par, tab, out):
    """Fixed-step driver for the geometric quaternion steppers q ← q ⊗ Exp(σ).

    gid: 0 buss1, 1 buss2, 2 rkmk4, 3 magnus4, 4 local_linearization (midpoint rate).
    ``c, srow, scol``: the scheme's rate nodes and their table lookup.
    Returns (status, steps_done).
    """
    q0 = x0[0]
    q1 = x0[1]
    q2 = x0[2]
    q3 = x0[3]
    out[0, 0] = q0
    out[0, 1] = q1
    out[0, 2] = q2
    out[0, 3] = q3
    status = 0
    done = n_steps
    left = stride
    row = 0
    for i in range(n_steps):
        t = t0 + i * h
        if gid == 0:
            wx, wy, wz = _rate(prof, par, tab, i + srow[0], scol[0], t)
            sx, sy, sz = h * wx, h * wy, h * wz
        elif gid == 4:
            wx, wy, wz = _rate(prof, par, tab, i + srow[0], scol[0], t + c[0] * h)
            sx, sy, sz = h * wx, h * wy, h * wz
        elif gid == 3:
            ax, ay, az = _rate(prof, par, tab, i + srow[0], scol[0], t + c[0] * h)
            bx, by, bz = _rate(prof, par, tab, i + srow[1], scol[1], t + c[1] * h)
            sx, sy, sz = _magnus(h, ax, ay, az, bx, by, bz)
        elif gid == 1:
            ax, ay, az = _rate(prof, par, tab, i + srow[0], scol[0], t)
            bx, by, bz = _rate(prof, par, tab, i + srow[1], scol[1], t + h)
            sx, sy, sz = _buss2(h, ax, ay, az, bx, by, bz)
        else:
            # RKMK4: RK4 on σ' = dexp⁻¹(σ, ω(t)), σ(0) = 0
            ax, ay, az = _rate(prof, par, tab, i + srow[0], scol[0], t)
            k1x, k1y, k1z = ax, ay, az  # dexp⁻¹(0, ω) = ω
            bx, by, bz = _rate(prof, par, tab, i + srow[1], scol[1], t + 0.5 * h)
            k2x, k2y, k2z = _dexpinv(0.5 * h * k1x, 0.5 * h * k1y, 0.5 * h * k1z, bx, by, bz)
            k3x, k3y, k3z = _dexpinv(0.5 * h * k2x, 0.5 * h * k2y, 0.5 * h * k2z, bx, by, bz)
            ex, ey, ez = _rate(prof, par, tab, i + srow[3], scol[3], t + h)
            k4x, k4y, k4z = _dexpinv(h * k3x, h * k3y, h * k3z, ex, ey, ez)
            h6 = h / 6.0
            sx = h6 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
            sy = h6 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y)
            sz = h6 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z)
        e0, e1, e2, e3 = _expq(sx, sy, sz)
        q0, q1, q2, q3 = _qmul(q0, q1, q2, q3, e0, e1, e2, e3)
        # round-off guard: |q ⊗ e| = 1 in exact arithmetic, but the product's rounding
        # drifts |q| by ~1e-17 per step (measured 1.2e-12 after 1e5 buss2 steps); one Newton
        # step of 1/sqrt (q ← q (3 − |q|²)/2) removes it and moves q by O(1e-16) only.
        nn = 1.5 - 0.5 * (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
        q0 *= nn
        q1 *= nn
        q2 *= nn
        q3 *= nn
        chk = q0 + q1 + q2 + q3
        if not (chk - chk == 0.0):
            status = 2
            done = i
            break
        left -= 1
        if left == 0:
            left = stride
            row += 1
            out[row, 0] = q0
            out[row, 1] = q1
            out[row, 2] = q2
            out[row, 3] = q3
    return status, done


def make_lie_kernels(gid):
    """(single, batch) kernels for geometric scheme ``gid`` (a closure constant).

    single(x0, n_steps, h, t0, stride, c, srow, scol, prof, par, tab, out) -> (status, done)
    batch(x0 (N,4), n_steps, h, t0, stride, c, srow, scol, prof, par (N,3), tab,
          out (N,rows,4), status (N,3))
    """
    key = ("lie", int(gid))
    if key in _FACTORY_CACHE:
        return _FACTORY_CACHE[key]
    GID = int(gid)
    TAG = _tag()

    @njit(cache=True, error_model="numpy")
    def single(x0, n_steps, h, t0, stride, c, srow, scol, prof, par, tab, out):
        _ = TAG
        return _lie_body(GID, x0, n_steps, h, t0, stride, c, srow, scol, prof, par, tab, out)

    @njit(cache=True, error_model="numpy", parallel=True)
    def batch(x0, n_steps, h, t0, stride, c, srow, scol, prof, par, tab, out, status):
        N = x0.shape[0]
        _ = TAG
        for j in prange(N):
            st, done = _lie_body(GID, x0[j], n_steps, h, t0, stride, c, srow, scol, prof, par[j], tab, out[j])
            status[j, 0] = st
            status[j, 1] = done
            status[j, 2] = 0

    _FACTORY_CACHE[key] = (single, batch)
    return single, batch
