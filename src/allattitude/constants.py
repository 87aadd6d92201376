"""Physical constants and exact unit factors (one definition for the whole package)."""

#: Standard gravity (m/s^2), ISO 80000-3 / ICAO.
G0_MPS2 = 9.80665
#: International foot (m), exact.
FT_TO_M = 0.3048
#: Avoirdupois pound (kg), exact.
LB_TO_KG = 0.45359237
#: Pound-force (N) = lb x g0, exact.
LBF_TO_N = LB_TO_KG * G0_MPS2
#: Mean Earth radius R1 = (2a + b)/3 of the WGS 84 ellipsoid (m), IUGG; the one sphere used to place
#: local north/east metres on longitude/latitude (:mod:`allattitude.export`).
EARTH_RADIUS_M = 6_371_008.8

__all__ = ["G0_MPS2", "FT_TO_M", "LB_TO_KG", "LBF_TO_N", "EARTH_RADIUS_M"]
