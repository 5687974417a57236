# The front door: `make demo` sets everything up and runs the main job; `make test` runs the tests.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export MUJOCO_GL ?= egl

.PHONY: setup lock demo test test-fast test-core test-matrix bench benchmark benchmark-3d \
	benchmark-masses \
	unload-benchmark lint format clean perception-benchmark

setup: $(STAMP)

# Exactly the versions of requirements.lock, every one hash-checked, then disasm itself without
# dependencies (and without build isolation, so that its build tools are the locked ones too).
$(STAMP): requirements.lock pyproject.toml
	rm -rf $(VENV)
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --require-hashes --no-deps -r requirements.lock
	$(BIN)/python -m pip install -q --no-deps --no-build-isolation -e .
	$(BIN)/python -m pip check
	touch $(STAMP)

# Refresh the lock: the newest versions pyproject's ranges allow (dev tools and build tools too),
# for every platform, with hashes. Re-measure the README's numbers after this.
lock: setup
	tools/build-requires | $(BIN)/uv pip compile pyproject.toml - --extra dev \
		--universal --python-version 3.11 --generate-hashes --upgrade \
		--custom-compile-command "make lock (uv pip compile --universal, for Python 3.11+)" \
		-o requirements.lock

demo: setup  ## plan the paper's running example, C2, draw it, and prove one verdict wrong in MuJoCo
	$(BIN)/disasm plan c2
	$(BIN)/disasm plan c2 --target b2 --png runs/c2_b2.png
	@echo "# QS calls b10 safe; in MuJoCo pulling it drops b6 and b7 (so simulate exits 1: blocks moved)"
	$(BIN)/disasm simulate c2 --block b10 --mode vanish; test $$? -eq 1

test: setup  ## every test, the slow ones included (on 2 cores: pytest-xdist)
	DISASM_REQUIRE_LOCK=1 $(BIN)/pytest -n 2

test-fast: setup  ## everything but the slow tier
	$(BIN)/pytest -m "not slow"

test-core: setup  ## the reasoning, the scene model, the CLI's parsing: no MuJoCo, no GL (< 30 s)
	DISASM_CORE_ONLY=1 $(BIN)/pytest -n 2 -m "core and not slow" --ignore=tests/sim --ignore=tests/experiment \
		--ignore=tests/perception --ignore=tests/unload

# The quick tier at both ends of pyproject's ranges, each in a venv of its own (not the lock).
test-matrix: setup  ## the fast tests with the lowest and the newest versions pyproject allows
	tools/test-matrix lowest-direct highest

bench: setup  ## speed targets, printed as times and ratios
	$(BIN)/python bench/bench_core.py
	$(BIN)/python bench/bench_sim.py
	$(BIN)/python bench/bench_vision.py
	$(BIN)/python bench/bench_evaluate.py
	$(BIN)/python bench/bench_planners.py
	$(BIN)/python bench/bench_statics.py
	$(BIN)/python bench/bench_unload.py
	$(BIN)/python bench/bench_trials.py
	$(BIN)/python bench/bench_depth.py
	$(BIN)/python bench/bench_masses.py

# The analyzers on 200 random piles nobody tuned for (seed 0), each pile drawn, planned and
# simulated in one task; an interrupted run continues with `disasm benchmark ... --resume`.
BENCHMARK := runs/benchmark
benchmark: setup  ## all six analyzers against simulation on 200 random piles
	$(BIN)/disasm benchmark --piles 200 --seed 0 --blocks 8..20 \
		--analyzer qs,qs+,lp,lp-nominal,lp-maxset,lp-maxset-nominal \
		--mode vanish --pd-budget 2000 --out $(BENCHMARK)

# The 200 piles of `make benchmark` (run first if absent) judged again by analyzers that do not
# know the masses (issue 26): told the scene's, told density x volume (the generator's 110
# kg/m^3), and told that with the range 0.5-2x; the same simulated trials, no new ones.
MASSES_BY := qs,qs+,lp,lp-robust,lp-robust-nominal,lp-sampled,sim
benchmark-masses: setup  ## the 200 benchmark piles judged again by analyzers told density masses and ranges
	test -f $(BENCHMARK)/piles.jsonl || $(MAKE) benchmark
	$(BIN)/disasm benchmark --from $(BENCHMARK) --analyzer $(MASSES_BY) --masses scene \
		--out runs/benchmark-masses/scene
	$(BIN)/disasm benchmark --from $(BENCHMARK) --analyzer $(MASSES_BY) --masses density:110 \
		--out runs/benchmark-masses/density
	$(BIN)/disasm benchmark --from $(BENCHMARK) --analyzer $(MASSES_BY) --masses density:110 \
		--mass-range 0.5,2 --out runs/benchmark-masses/density-range
	$(BIN)/python bench/masses_table.py runs/benchmark-masses/scene \
		runs/benchmark-masses/density runs/benchmark-masses/density-range

# The same on 200 walls several rows deep (issue 25): what the front view costs (qs-front) beside
# the readings in depth.
BENCHMARK_3D := runs/benchmark-3d
benchmark-3d: setup  ## qs, qs-front, qs+, lp and none against simulation on 200 walls in depth
	$(BIN)/disasm benchmark --style wall3d --piles 200 --seed 0 --blocks 6..40 \
		--analyzer qs,qs-front,qs+,lp,none --mode vanish --pd-budget 2000 --out $(BENCHMARK_3D)

# The closed loop: 50 random piles unloaded whole from the camera (vanish mode) by qs, qs+, lp and
# the baseline that pulls the highest block without reasoning; then C1-C3 with the arm.
UNLOAD_BENCHMARK := runs/unload-benchmark
unload-benchmark: setup  ## unload 50 random piles (vanish) and C1-C3 (arm) with each analyzer
	$(BIN)/disasm generate --n 50 --seed 0 --blocks 8..20 --out $(UNLOAD_BENCHMARK)/piles
	$(BIN)/disasm unload '$(UNLOAD_BENCHMARK)/piles/*.yaml' --analyzer qs,qs+,lp,none \
		--mode vanish --max-calls 20000 --out $(UNLOAD_BENCHMARK)/vanish
	$(BIN)/disasm unload all-configs --analyzer qs,qs+,lp,none --mode arm --max-calls 20000 \
		--out $(UNLOAD_BENCHMARK)/arm
	$(BIN)/disasm unload '$(UNLOAD_BENCHMARK)/piles/*.yaml' --analyzer lp,lp-robust \
		--masses density:110 --mass-range 0.5,2 --mode vanish --max-calls 20000 \
		--out $(UNLOAD_BENCHMARK)/vanish-density

# The eye on 318 pictures drawn outside the renderer (six styles of disasm/perception/foreign.py).
perception-benchmark: setup  ## perceive on foreign pictures: fully right, refused, confident wrong
	$(BIN)/python bench/perception_benchmark.py --figure docs/img/foreign_styles.png \
		--angled-figure docs/img/angled_c3.png

lint: setup  ## ruff (style) and mypy (types; a `# type: ignore` that hides nothing fails too)
	$(BIN)/ruff check disasm tests bench examples
	$(BIN)/ruff format --check disasm tests bench examples
	$(BIN)/mypy

format: setup
	$(BIN)/ruff format disasm tests bench examples
	$(BIN)/ruff check --fix disasm tests bench examples

clean:
	rm -rf $(VENV) .venv-matrix-* build dist *.egg-info .pytest_cache .ruff_cache .hypothesis
