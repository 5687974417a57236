# The front door: `make demo` sets everything up and runs the main job; `make test` runs the tests.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export MUJOCO_GL ?= egl

.PHONY: setup demo test test-fast bench benchmark lint format clean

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
	$(BIN)/python bench/bench_planners.py

# The analyzers on 200 random piles nobody tuned for (seed 0): about 15 minutes on 2 cores.
BENCHMARK := runs/benchmark
benchmark: setup  ## qs, qs+, lp and lp-nominal against simulation on 200 random piles
	$(BIN)/disasm generate --n 200 --seed 0 --blocks 8..20 --out $(BENCHMARK)/piles
	$(BIN)/disasm evaluate '$(BENCHMARK)/piles/*.yaml' --analyzer qs,qs+,lp,lp-nominal \
		--mode vanish --geometry --pd-budget 2000 --out $(BENCHMARK)/evaluation

lint: setup
	$(BIN)/ruff check disasm tests bench
	$(BIN)/ruff format --check disasm tests bench

format: setup
	$(BIN)/ruff format disasm tests bench
	$(BIN)/ruff check --fix disasm tests bench

clean:
	rm -rf $(VENV) build dist *.egg-info .pytest_cache .ruff_cache .hypothesis
