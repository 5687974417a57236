# The front door: `make demo` sets everything up and runs the main job; `make test` runs the tests.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export MUJOCO_GL ?= egl

.PHONY: setup demo test test-fast bench lint format clean

setup: $(STAMP)

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[dev]'
	touch $(STAMP)

demo: setup  ## plan the paper's running example, C2, and draw it
	$(BIN)/disasm plan c2
	$(BIN)/disasm plan c2 --target b2 --png runs/c2_b2.png

test: setup  ## every test, the slow ones included
	$(BIN)/pytest

test-fast: setup  ## the quick tier only
	$(BIN)/pytest -m "not slow"

bench: setup  ## speed targets, printed as times and ratios
	$(BIN)/python bench/bench_core.py
	$(BIN)/python bench/bench_sim.py
	$(BIN)/python bench/bench_vision.py
	$(BIN)/python bench/bench_evaluate.py

lint: setup
	$(BIN)/ruff check disasm tests bench
	$(BIN)/ruff format --check disasm tests bench

format: setup
	$(BIN)/ruff format disasm tests bench
	$(BIN)/ruff check --fix disasm tests bench

clean:
	rm -rf $(VENV) build dist *.egg-info .pytest_cache .ruff_cache .hypothesis
