# make demo: set up .venv and run the paper's scenario (Section 4) with the viewer.
# make test: set up .venv and run the test suite, ruff and mypy.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# One pytest worker more than cores: the suite's subprocess, browser and playback tests wait part of
# their time, and a third worker fills it (2 cores, idle: 4 min 38 s against 4 min 46 s with two).
WORKERS ?= $(shell echo $$(( $$(nproc 2>/dev/null || echo 1) + 1 )))

.PHONY: demo test lint venv clean

venv: $(STAMP)

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# Reinstall only when the packaging changed: a second run installs nothing.
$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

# Arguments pass through: make demo ARGS="--env paper-model"
demo: $(STAMP)
	$(BIN)/python examples/circle_track.py $(ARGS)

test: $(STAMP)
	$(BIN)/ruff check src tests examples benchmarks
	$(BIN)/ruff format --check src tests examples benchmarks
	$(BIN)/mypy
	$(BIN)/python -m pytest -n $(WORKERS) --durations=15

clean:
	rm -rf $(VENV) runs
