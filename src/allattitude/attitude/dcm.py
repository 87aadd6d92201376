"""Direction-cosine method of the 2006 study: eq. (4) plus re-orthogonalisation.

State x = the nine elements of C = C_body←ref, row major (a11, a12, …, a33), v_body = C v_ref.

Eq. (4) of the study, [ȧ] = [[0, R, −Q], [−R, 0, P], [Q, −P, 0]] [a], is Ċ = −[ω×] C,
which is exactly the kinematics of C_body←ref for body rates ω (differentiate
C = R(q)ᵀ with Ṙ = R[ω×]); so the printed equation agrees with our convention.

Orthogonalisation (option ``orthogonalize``, applied after every completed step):

``"cofactor"`` (default)
    The study's eq. (5) relations a_ij = cofactor_ij(C) in the determinant-normalised,
    averaged form C ← ½ (C + cof(C)/det C) = ½ (C + C⁻ᵀ): one Newton step of the polar
    iteration; removes a uniform scale error (the un-normalised average does not).
``"cofactor_literal"``
    Eq. (5) read literally: every element replaced at once by its cofactor, C ← cof(C).
    Measured unstable as an iteration (a norm error doubles each step: cof(sR) = s²R) — kept
    only to document that reading.
``"first_order"``  C ← C − ½ C (CᵀC − I).
``"polar"``        the closest orthogonal matrix (the polar factor of the SVD C = UΣVᵀ, UVᵀ),
                   computed by the Newton iteration X ← ½(X + X⁻ᵀ) to convergence.
``"gram_schmidt"`` rows (body axes in reference coordinates): r1 ← r1/|r1|,
                   r2 ← (r2 − (r1·r2) r1)/|…|, r3 ← r1 × r2.
``"none"``         leave C as integrated.

Euler extraction (eq. 10) θ = asin(−a13): |a13| > 1 cannot come from a rotation; it is
recorded as a failure event (time, value) and the pitch reported at the clipped value, as
the study describes MATLAB's failure at t ≈ 6 s — never silently.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba.extending import register_jitable

__all__ = ["dcm_rate", "ORTHOGONALIZE", "orthogonalize_inplace", "orthogonality_error"]

#: |a13| above this is the 2006 study's failure (pitch = asin(-a13) undefined).  Not 1.0: a DCM
#: built from a unit quaternion at an exact vertical carries |a13| = 1 + 1 ulp of rounding, which
#: is no failure (the study's is |a13| = 1.0068).
A13_FAILURE = 1.0 + 8.0 * float(np.finfo(float).eps)

ORTHOGONALIZE = {
    "none": 0,
    "cofactor": 1,
    "first_order": 2,
    "polar": 3,
    "gram_schmidt": 4,
    "cofactor_literal": 5,
}


def dcm_rate(a11: Any, a12: Any, a13: Any, a21: Any, a22: Any, a23: Any, a31: Any, a32: Any, a33: Any,
             p: Any, q: Any, r: Any) -> tuple:
    """Eq. (4): Ċ = W C with W = [[0, r, −q], [−r, 0, p], [q, −p, 0]]; 9 rates, row major."""
    return (
        r * a21 - q * a31,
        r * a22 - q * a32,
        r * a23 - q * a33,
        -r * a11 + p * a31,
        -r * a12 + p * a32,
        -r * a13 + p * a33,
        q * a11 - p * a21,
        q * a12 - p * a22,
        q * a13 - p * a23,
    )


@register_jitable
def _cof_inplace(x, out):
    """out ← cofactor matrix of x (both (9,) row major); out may not alias x."""
    out[0] = x[4] * x[8] - x[5] * x[7]
    out[1] = x[5] * x[6] - x[3] * x[8]
    out[2] = x[3] * x[7] - x[4] * x[6]
    out[3] = x[2] * x[7] - x[1] * x[8]
    out[4] = x[0] * x[8] - x[2] * x[6]
    out[5] = x[1] * x[6] - x[0] * x[7]
    out[6] = x[1] * x[5] - x[2] * x[4]
    out[7] = x[2] * x[3] - x[0] * x[5]
    out[8] = x[0] * x[4] - x[1] * x[3]


def orthogonalize_inplace(x: np.ndarray, mode: int, work: np.ndarray) -> None:
    """Apply orthogonalisation ``mode`` (see ``ORTHOGONALIZE``) to x (9,) in place.

    ``work`` is a scratch array of at least 9 floats.  Stepper code (branches on values),
    compiled by numba in the kernels and usable from Python.
    """
    if mode == 0:
        return
    if mode == 5:
        _cof_inplace(x, work)
        for i in range(9):
            x[i] = work[i]
        return
    if mode == 1:
        # one Newton step of the polar iteration, X ← ½(X + cof(X)/det X)
        _cof_inplace(x, work)
        half_inv_det = 0.5 / (x[0] * work[0] + x[1] * work[1] + x[2] * work[2])
        for i in range(9):
            x[i] = 0.5 * x[i] + half_inv_det * work[i]
        return
    if mode == 3:
        for _ in range(8):  # quadratic convergence: 2–3 iterations from a step's error
            _cof_inplace(x, work)
            half_inv_det = 0.5 / (x[0] * work[0] + x[1] * work[1] + x[2] * work[2])
            change = 0.0
            for i in range(9):
                new = 0.5 * x[i] + half_inv_det * work[i]
                change = max(change, abs(new - x[i]))
                x[i] = new
            if change < 1e-15:
                break
        return
    if mode == 2:
        # M = C^T C - I ; C <- C - 0.5 C M
        for i in range(3):
            for j in range(3):
                s = 0.0
                for k in range(3):
                    s += x[3 * k + i] * x[3 * k + j]
                work[3 * i + j] = s - (1.0 if i == j else 0.0)
        for i in range(3):
            r0 = x[3 * i]
            r1 = x[3 * i + 1]
            r2 = x[3 * i + 2]
            for j in range(3):
                x[3 * i + j] = x[3 * i + j] - 0.5 * (r0 * work[j] + r1 * work[3 + j] + r2 * work[6 + j])
        return
    if mode == 4:
        n1 = np.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
        x[0] /= n1
        x[1] /= n1
        x[2] /= n1
        d = x[0] * x[3] + x[1] * x[4] + x[2] * x[5]
        x[3] -= d * x[0]
        x[4] -= d * x[1]
        x[5] -= d * x[2]
        n2 = np.sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5])
        x[3] /= n2
        x[4] /= n2
        x[5] /= n2
        x[6] = x[1] * x[5] - x[2] * x[4]
        x[7] = x[2] * x[3] - x[0] * x[5]
        x[8] = x[0] * x[4] - x[1] * x[3]
        return


def orthogonality_error(C: np.ndarray) -> np.ndarray:
    """max_ij |CᵀC − I| for each matrix of C (..., 3, 3) (or (..., 9))."""
    C = np.asarray(C, dtype=np.float64)
    if C.shape[-1] == 9:
        C = C.reshape(C.shape[:-1] + (3, 3))
    with np.errstate(over="ignore", invalid="ignore"):
        M = np.swapaxes(C, -1, -2) @ C - np.eye(3)
        return np.abs(M).max(axis=(-1, -2))
