"""Physical constants and exact unit factors (one definition for the whole package)."""

#: Standard gravity (m/s^2), ISO 80000-3 / ICAO.
G0_MPS2 = 9.80665
#: International foot (m), exact.
FT_TO_M = 0.3048
#: Avoirdupois pound (kg), exact.
LB_TO_KG = 0.45359237
#: Pound-force (N) = lb x g0, exact.
LBF_TO_N = LB_TO_KG * G0_MPS2

__all__ = ["G0_MPS2", "FT_TO_M", "LB_TO_KG", "LBF_TO_N"]
