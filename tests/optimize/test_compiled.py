"""The C-compiled NLP: the same answer as CasADi's virtual machine, cached by content, clear errors."""

from __future__ import annotations

import pytest

from allattitude.optimize import solve
from allattitude.optimize.compiled import CompileError


def test_compiled_nlp_gives_the_same_answer_and_is_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("ALLATTITUDE_CACHE_DIR", str(tmp_path))
    vm = solve("min-time-climb", nodes=10, refine=0)
    first = solve("min-time-climb", nodes=10, refine=0, compile=True)
    again = solve("min-time-climb", nodes=10, refine=0, compile=True)
    assert first.details["compiled"]["was_cached"] is False
    assert again.details["compiled"]["was_cached"] is True
    assert again.details["compiled"]["shared_object"] == first.details["compiled"]["shared_object"]
    assert first.iterations == vm.iterations
    assert first.final_time_s == pytest.approx(vm.final_time_s, rel=1e-9)
    assert again.final_time_s == first.final_time_s
    # another NLP (another mesh) is another object
    other = solve("min-time-climb", nodes=11, refine=0, compile=True)
    assert other.details["compiled"]["shared_object"] != first.details["compiled"]["shared_object"]


def test_missing_compiler_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setenv("ALLATTITUDE_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", "no-such-compiler-here")
    with pytest.raises(CompileError, match="no C compiler 'no-such-compiler-here'"):
        solve("min-time-climb", nodes=6, refine=0, compile=True)
