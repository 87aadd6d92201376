"""The flight model: tables, atmosphere and force law, one source for NumPy, numba and CasADi."""
