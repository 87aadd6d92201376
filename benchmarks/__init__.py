"""Speed and accuracy benchmarks for allattitude (issue 4); not tests.

Run from the repository root with ``python -m benchmarks`` (``make bench``); ``--quick`` gives a
fast smoke run. Results go to ``benchmarks/results/*.json`` (+ PNG). Every timing is measured in
the same run as an in-run C baseline (quaternion RK4, renormalized every step, ``gcc -O3``) and
also given as a ratio to it.
"""
