"""docs/conventions.md: its Python examples (the SciPy interop snippet among them) run as written."""

import re
from pathlib import Path

import numpy as np
import pytest

DOC = Path(__file__).resolve().parents[1] / "docs" / "conventions.md"
TEXT = DOC.read_text(encoding="utf-8")
BLOCKS = re.findall(r"```python\n(.*?)```", TEXT, re.DOTALL)


def test_doc_has_the_scipy_interop_snippet():
    scipy_blocks = [b for b in BLOCKS if "from scipy.spatial.transform import Rotation" in b]
    assert len(scipy_blocks) == 1
    block = scipy_blocks[0]
    # the conversions the text states are the ones the snippet exercises
    assert "q[[1, 2, 3, 0]]" in block and "as_quat()[[3, 0, 1, 2]]" in block
    assert "scalar_first=True" in block and 'as_euler("ZYX")' in block


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_doc_python_block_runs(index):
    exec(compile(BLOCKS[index], f"docs/conventions.md python block {index}", "exec"), {})


def test_vertical_frame_matrix_as_documented():
    from allattitude.rotation import DCM_V_FROM_H, Q_H_TO_V, dcm_from_quat

    assert "C_v<-h = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]" in TEXT
    np.testing.assert_array_equal(DCM_V_FROM_H, [[0, 0, 1], [0, 1, 0], [-1, 0, 0]])
    np.testing.assert_allclose(Q_H_TO_V, [np.sqrt(0.5), 0.0, -np.sqrt(0.5), 0.0])
    np.testing.assert_allclose(dcm_from_quat(Q_H_TO_V), DCM_V_FROM_H, atol=1e-15)
