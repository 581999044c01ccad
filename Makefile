# One venv, made on first use. Every target installs what it needs itself.
PY      ?= python3.11
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
export MPLBACKEND := Agg

.PHONY: install test lint typecheck pytest demo bench soak clean

$(BIN)/python:
	$(PY) -m venv $(VENV) || python3 -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/pip install -q -e '.[test,dev,bench]'
	touch $(STAMP)

install: $(STAMP)

lint: install
	$(BIN)/ruff check src tests benchmarks

typecheck: install
	$(BIN)/mypy

pytest: install
	$(BIN)/pytest -m "not slow"

test: lint typecheck pytest

demo: install
	$(BIN)/episodic-air demo --out runs/demo

bench: install
	$(BIN)/python -m benchmarks.run

soak: install
	$(BIN)/pytest -m slow
	$(BIN)/python -m benchmarks.soak

clean: clean-numba
	rm -rf $(VENV) build *.egg-info src/*.egg-info .pytest_cache .mypy_cache .ruff_cache

# numba's on-disk cache is keyed on each function's own file only: after editing a module that
# jitted code in another file calls (e.g. episodic/vmath.py, called by episodic/kernels.py), drop it.
.PHONY: clean-numba
clean-numba:
	find src -name '*.nbi' -delete -o -name '*.nbc' -delete

# The Ray runner on a private local 2-CPU Ray (installs the optional extra .[ray]).
.PHONY: test-ray
test-ray: install
	$(BIN)/pip install -q -e '.[ray]'
	EPISODIC_AIR_TEST_RAY=1 $(BIN)/pytest tests/experiments/test_ray.py
