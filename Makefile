# Two commands do all set-up on a fresh clone that has only python3 and pip:
#   make test    - create .venv if missing, install the project, type-check src/ (mypy), run the whole test suite
#   make report  - same set-up, then run the main job (writes ./report-out/)
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
OUT    ?= report-out
# pytest workers: one per core (the machines have 2)
JOBS   ?= auto

.PHONY: install test test-fast report bench clean browser-deps

$(STAMP): pyproject.toml constraints.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -c constraints.txt -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)

test: $(STAMP)
	$(PY) -m mypy  # type-checks src/ ([tool.mypy] in pyproject.toml)
	$(PY) -m pytest -n $(JOBS) --durations=15

test-fast: $(STAMP)
	$(PY) -m pytest -n $(JOBS) -m 'not slow'

report: $(STAMP)
	$(VENV)/bin/allattitude report --out $(OUT)

bench: $(STAMP)
	$(PY) -m pip install --quiet -c constraints.txt -e '.[dev,bench]'
	$(PY) -m benchmarks

# Debian's chromium and chromium-driver for tests/report/test_browser.py (skipped without them);
# needs root or sudo, does nothing when both are installed
browser-deps:
	@if command -v chromium >/dev/null 2>&1 && command -v chromedriver >/dev/null 2>&1; then \
	  echo "chromium and chromedriver already installed"; \
	else \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y chromium chromium-driver; \
	fi

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache build dist src/*.egg-info
