"""Measure the thesis's claim on Euler -> quaternion -> Euler accuracy (§IV.3.1).

Claim (thesis, after eq. 4.45, CDC Cyber 170 single precision = 48-bit mantissa): the
Euler angles come back "with an accuracy of over 10 digits for |γ| < 89.99999 deg";
at γ = ±90° the returned χ and μ are right to at least one decimal place.

Measured here in IEEE double precision (2000 random χ, μ in (-π, π] per row, seed 1982, both signs
of γ; worst absolute errors in rad; "thesis" = eqs. 4.39 -> positive quaternion ->
4.41 (asin), 4.44, 4.45 (ATAN2) as printed; "library" = quat_from_euler ->
euler_from_quat; run ``pytest tests/rotation/test_rotation_thesis_accuracy.py -s`` to
print the table):

    90°-|γ|   thesis χ,μ   thesis γ   thesis att | library χ,μ  library γ  library att
    10°       3.1e-15      3.1e-15    5.4e-15    | 1.8e-15      2.2e-16    1.6e-15
    1°        3.4e-14      3.4e-14    6.7e-14    | 1.8e-14      4.4e-16    1.5e-15
    0.1°      3.2e-13      3.1e-13    5.7e-13    | 2.0e-13      4.4e-16    1.3e-15
    1e-2°     3.5e-12      2.9e-12    5.7e-12    | 1.9e-12      4.4e-16    1.4e-15
    1e-3°     3.3e-11      2.6e-11    5.3e-11    | 1.9e-11      4.4e-16    1.3e-15
    1e-4°     3.2e-10      3.0e-10    5.1e-10    | 1.6e-10      2.2e-16    1.6e-15
    1e-5°     3.2e-9       2.7e-9     4.5e-9     | 1.5e-9       4.4e-16    1.5e-15
    1e-6°     3.1e-8       1.8e-8     4.5e-8     | 1.6e-8       4.4e-16    1.4e-15
    1e-7°     3.4e-7       3.2e-8     4.3e-7     | 1.7e-7       4.4e-16    1.3e-15
    1e-8°     3.2e-6       3.0e-8     4.3e-6     | 1.6e-6       2.2e-16    1.4e-15
    0         3.1 (noise)  3.0e-8     3.1        | 3.1 (roll:=0) 0         9.5e-16

(``att`` = attitude error of the returned angles, rad.)  Findings:

* The individual χ and μ errors grow like ``K·eps/cos γ`` with K = 2.4-2.7 (thesis
  formulas) and K = 1.2-1.5 (library).  This is the conditioning of the inverse map, not a flaw of
  either formula: rounding the quaternion to double precision already moves χ and μ
  that much.  So "over 10 digits" (absolute error < 1e-10 rad for angles of order 1)
  holds for |γ| <= 89.999° (worst 3.3e-11 rad) but NOT at 89.99999°, where the worst
  error is 1.5e-9 (library) to 3.2e-9 rad (thesis formulas), about 9 digits, in double precision; with the CDC's 48-bit
  mantissa (eps 32x larger) it would scale to ~1e-7 rad.  Typical errors at 89.99999°
  (20000 samples): median 6.8e-10 rad (thesis formulas) and 2.7e-10 rad (library);
  only 4 % (thesis) and 22 % (library) of the samples are within 1e-10 rad.  At
  89.9999° the medians are 6.7e-11 and 2.6e-11 rad.
* The printed asin (4.41) loses pitch accuracy near ±90° (3.0e-8 rad at ±90°, the
  sqrt(eps) behaviour of asin), and the attitude rebuilt from the printed formulas
  degrades to 4.5e-9 rad at 89.99999° and to π at exactly ±90°.  The library's atan2 form
  keeps pitch within 4.4e-16 rad and the attitude within 2e-15 rad everywhere.
* At exactly ±90° χ and μ separately are not defined; "one decimal place" cannot hold
  for arbitrary χ, μ (the printed formulas return noise there).  The library returns
  roll = 0 and the well-defined combination (χ-μ at +90°, χ+μ at -90°) in yaw, exact to
  1e-15 rad.
"""

from __future__ import annotations

import numpy as np
import pytest

from allattitude.rotation import attitude_error, euler_from_quat, quat_canonical, quat_from_euler

EPS = np.finfo(float).eps
DIST_DEG = [10.0, 1.0, 0.1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 0.0]
N = 2000


def _wrap(a):
    return np.remainder(a + np.pi, 2 * np.pi) - np.pi


def _thesis_quat_to_euler(q):
    """Eqs. (4.41), (4.44), (4.45) exactly as printed."""
    q0, q1, q2, q3 = np.moveaxis(q, -1, 0)
    gamma = np.arcsin(np.clip(2.0 * (q0 * q2 - q1 * q3), -1.0, 1.0))
    chi = np.arctan2(q0 * q3 + q1 * q2, 0.5 - q2**2 - q3**2)
    mu = np.arctan2(q0 * q1 + q2 * q3, 0.5 - q2**2 - q1**2)
    return chi, gamma, mu


def measure(seed: int = 1982) -> list[dict]:
    """Worst errors of Euler -> quaternion -> Euler vs distance of γ from ±90°."""
    rng = np.random.default_rng(seed)
    rows = []
    for d in DIST_DEG:
        chi = rng.uniform(-np.pi, np.pi, N)
        mu = rng.uniform(-np.pi, np.pi, N)
        gamma = rng.choice([-1.0, 1.0], N) * np.deg2rad(90.0 - d)
        q = quat_canonical(quat_from_euler(chi, gamma, mu))  # the thesis's "positive quaternion"
        row = {"d_deg": d, "cos_gamma": float(np.cos(np.deg2rad(90.0 - d)))}
        for name, back in (("thesis", _thesis_quat_to_euler), ("library", euler_from_quat)):
            c2, g2, m2 = back(q)
            row[name + "_chi_mu"] = float(max(np.max(np.abs(_wrap(c2 - chi))), np.max(np.abs(_wrap(m2 - mu)))))
            row[name + "_gamma"] = float(np.max(np.abs(g2 - gamma)))
            row[name + "_att"] = float(np.max(attitude_error(q, quat_from_euler(c2, g2, m2))))
            # well-defined combination at the singularity: χ - μ (γ > 0), χ + μ (γ < 0)
            comb = np.where(gamma > 0, chi - mu, chi + mu)
            comb2 = np.where(gamma > 0, c2 - m2, c2 + m2)
            row[name + "_comb"] = float(np.max(np.abs(_wrap(comb2 - comb))))
        rows.append(row)
    return rows


@pytest.fixture(scope="module")
def table():
    rows = measure()
    print("\n90-|gamma| deg  thesis chi/mu  gamma     att       | library chi/mu  gamma     att")
    for r in rows:
        print(
            f"{r['d_deg']:<14g} {r['thesis_chi_mu']:.2e}      {r['thesis_gamma']:.2e}  {r['thesis_att']:.2e}  |"
            f" {r['library_chi_mu']:.2e}        {r['library_gamma']:.2e}  {r['library_att']:.2e}"
        )
    return rows


def test_library_attitude_and_pitch_exact_at_every_distance(table):
    for r in table:
        assert r["library_att"] <= 1e-14, r
        assert r["library_gamma"] <= 4 * EPS, r
        assert r["library_comb"] <= 1e-13, r  # the well-defined combination, even at ±90°


def test_yaw_roll_error_is_conditioning_bound(table):
    # both implementations: error <= K eps / cos γ with K = 8 (measured 2.4-2.7 and 1.2-1.5)
    for r in table:
        if r["d_deg"] == 0.0:
            continue
        for name in ("thesis", "library"):
            assert r[name + "_chi_mu"] * r["cos_gamma"] / EPS <= 8.0, (name, r)


def test_thesis_claim_ten_digits(table):
    rows = {r["d_deg"]: r for r in table}
    # holds (absolute error < 1e-10 rad) down to |γ| = 89.999°, both implementations ...
    for d in (10.0, 1.0, 0.1, 1e-2, 1e-3):
        for name in ("thesis", "library"):
            assert rows[d][name + "_chi_mu"] < 1e-10 and rows[d][name + "_gamma"] < 1e-10
    # ... but not at |γ| = 89.99999° in double precision: ~9 digits (worst case over χ, μ)
    for name in ("thesis", "library"):
        assert 1e-10 < rows[1e-5][name + "_chi_mu"] < 1e-8


def test_thesis_asin_loses_pitch_and_attitude_near_vertical(table):
    rows = {r["d_deg"]: r for r in table}
    # sqrt(eps) behaviour of asin at ±90° (measured 3.0e-8 rad)
    assert 1e-9 < rows[0.0]["thesis_gamma"] < 1e-7
    # attitude rebuilt from the printed formulas is wrong at exactly ±90° (χ, μ noise)
    assert rows[0.0]["thesis_att"] > 1e-3
    assert rows[0.0]["library_att"] <= 1e-14
