# The two commands of the README: `make demo` (set up + main job) and `make test` (set up + suite).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
DATASET := src/dmpbank/data/default.h5
DEMOS := build/demos

.PHONY: demo test lint dataset bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# Install the package with the dev and robot extras, and the ros extra where it installs.
$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[dev,robot]"
	-$(BIN)/python -m pip install --quiet -e ".[ros]" || echo "note: the optional 'ros' extra did not install; ROS bag export is disabled"
	touch $(STAMP)

# The main job: the paper's evaluation (Table I, leave-one-subject-out, figures) on the bundled dataset.
demo: $(STAMP)
	$(BIN)/dmpbank evaluate --out report --loo

test: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/mypy
	$(BIN)/python -m pytest -q

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/mypy

# Regenerate the bundled dataset from the default protocol (seed 0); same content hash every time.
dataset: $(STAMP)
	rm -rf $(DEMOS)
	$(BIN)/dmpbank synthesize $(DEMOS) --seed 0 --quiet
	$(BIN)/dmpbank build $(DEMOS) -o $(DATASET) --jobs 2 --quiet
	$(BIN)/dmpbank verify $(DATASET)

bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[bench]"
	$(BIN)/python benchmarks/rollout.py
	$(BIN)/python benchmarks/pipeline.py
	$(BIN)/python benchmarks/segmentation.py
	$(BIN)/python benchmarks/build.py
	$(BIN)/python benchmarks/plan.py
	$(BIN)/python benchmarks/table1.py

clean:
	rm -rf $(VENV) report build *.egg-info src/*.egg-info .pytest_cache .mypy_cache .ruff_cache
