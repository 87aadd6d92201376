"""optimize.blas: every loaded OpenBLAS at one thread inside the block, restored after."""

import scipy.optimize  # noqa: F401 - loads SciPy's OpenBLAS, the one SLSQP uses

from allattitude.optimize.blas import _controls, single_threaded_blas


def test_single_threaded_blas_sets_one_thread_and_restores_the_counts():
    controls = _controls()
    before = [get() for _, get in controls]
    with single_threaded_blas():
        assert all(get() == 1 for _, get in controls)
    assert [get() for _, get in controls] == before


def test_the_counts_are_restored_when_the_block_raises():
    controls = _controls()
    before = [get() for _, get in controls]
    try:
        with single_threaded_blas():
            raise RuntimeError("inside")
    except RuntimeError:
        pass
    assert [get() for _, get in controls] == before
