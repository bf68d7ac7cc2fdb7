# The two commands of the README: `make demo` (set up + main job) and `make test` (set up + suite).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint dataset bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# Install the package with the dev and robot extras, and the ros extra where it installs.
$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[dev,robot]"
	-$(BIN)/python -m pip install --quiet -e ".[ros]" || echo "note: the optional 'ros' extra did not install; ROS bag export is disabled"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/dmpbank demo --out report

test: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/mypy
	$(BIN)/python -m pytest -q

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/mypy

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[bench]"
	$(BIN)/python benchmarks/rollout.py

clean:
	rm -rf $(VENV) report build *.egg-info src/*.egg-info .pytest_cache .mypy_cache .ruff_cache
