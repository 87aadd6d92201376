"""Every public error and warning class lives in :mod:`allattitude.errors` (issue 18 item 5).

The test walks the source: a class defined outside ``errors.py`` whose bases name an exception or
warning fails it (private control-flow exceptions such as the driver's ``_Stop`` excepted).
The old import places keep working: they re-export the class from ``errors``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import allattitude
from allattitude import errors

SRC = Path(allattitude.__file__).parent


def _exception_classes_outside_errors() -> list[str]:
    found = []
    for path in sorted(SRC.rglob("*.py")):
        if path.name == "errors.py" and path.parent == SRC:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.ClassDef) or node.name.startswith("_"):
                continue
            bases = [ast.unparse(b) for b in node.bases]
            if any(b.endswith(("Error", "Exception", "Warning")) for b in bases):
                found.append(f"{path.relative_to(SRC)}:{node.lineno} {node.name}({', '.join(bases)})")
    return found


def test_no_error_class_is_defined_outside_errors_py():
    assert _exception_classes_outside_errors() == []


def test_every_class_in_errors_derives_from_the_roots():
    for name in errors.__all__:
        cls = getattr(errors, name)
        assert issubclass(cls, (errors.AllAttitudeError, errors.AllAttitudeWarning)), name


@pytest.mark.parametrize("module, name", [
    ("allattitude.attitude", "UnsupportedCombinationError"),
    ("allattitude.attitude.propagate", "UnsupportedCombinationError"),
    ("allattitude.attitude.quaternion", "ConstraintStabilityWarning"),
    ("allattitude.flight.aircraft", "EnvelopeError"),
    ("allattitude.optimize.compiled", "CompileError"),
    ("allattitude.report.build", "ReportError"),
])
def test_old_import_places_re_export_the_class(module, name):
    import importlib

    assert getattr(importlib.import_module(module), name) is getattr(errors, name)


def test_input_errors_are_value_errors_and_run_time_errors_are_not():
    assert issubclass(errors.EnvelopeError, ValueError) and issubclass(errors.UnsupportedCombinationError, ValueError)
    assert not issubclass(errors.CompileError, ValueError) and not issubclass(errors.ReportError, ValueError)
    assert issubclass(errors.ConstraintStabilityWarning, RuntimeWarning)
