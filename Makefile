# vivsim: two commands on a fresh machine with only python3 -- `make run` and `make test`.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
export NUMBA_CACHE_DIR ?= $(CURDIR)/.numba_cache

.PHONY: run demo scenarios test test-fast lint docs bench bench-quick compare robustness \
	control-map robustness-wide validation-quick report report-quick clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e ".[dev,cluster]"
	@# compile the kernels into numba's cache once, at install (~1 min on 2 cores); later
	@# runs and the tests load them
	$(BIN)/python tools/warm_up.py
	touch $(STAMP)

# the Navier-Stokes FSI solver with NN control on a coarse grid: a few minutes on 2 cores
run: $(STAMP)
	$(BIN)/vivsim run scenarios/ns-demo.yaml --out results/ns-demo.h5
	$(BIN)/vivsim plot results/ns-demo.h5 --out results/ns-demo --pdf

# the same cylinder and controller on the wake-oscillator model: seconds
demo: $(STAMP)
	$(BIN)/vivsim run scenarios/demo.yaml --out results/demo.h5
	$(BIN)/vivsim plot results/demo.h5 --out results/demo --pdf

# refresh the packaged copy of scenarios/ (a test requires the two to be identical)
scenarios:
	rm -rf vivsim/data/scenarios && mkdir -p vivsim/data/scenarios/wake
	cp scenarios/*.yaml vivsim/data/scenarios/ && cp scenarios/wake/*.yaml vivsim/data/scenarios/wake/

lint: $(STAMP)
	$(BIN)/ruff check vivsim tests benchmarks validation examples docs tools
	$(BIN)/lint-imports

# the documentation site (docs/, mkdocs.yml) into site/; the report and the benchmarks'
# pages are read from results/ (docs/hooks.py)
docs: $(STAMP)
	$(BIN)/mkdocs build --strict --site-dir site

# one pytest worker per core (pytest-xdist; a module with a module fixture stays on one
# worker); the slowest tests are listed at the end
test: $(STAMP) lint
	$(BIN)/python -m pytest -q -n auto --dist loadgroup --durations=15

# the inner loop: the unit tests, without the slow, validation and reliability ones
test-fast: $(STAMP)
	$(BIN)/python -m pytest -q -n auto --dist loadgroup -x -m "not slow and not validation and not reliability"

# every benchmark (hours): results/benchmarks/RESULTS.md, THREADS.md, FAIR.md, and the
# headline figures appended to results/benchmarks/history.csv
bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py

# every benchmark in --quick (seconds each, numbers meaningless), into results/quick/bench
bench-quick: $(STAMP)
	$(BIN)/python benchmarks/run_all.py --quick --out-dir results/quick/bench

compare: $(STAMP)
	$(BIN)/python validation/compare_controllers.py --policy examples/ppo_policy.npz --rotation-policy examples/rotation_policy.npz --draws 0,1 --jobs 2

robustness: $(STAMP)
	$(BIN)/python validation/robustness.py --out results/robustness/ROBUSTNESS.md

# the wide randomised benchmark (m* 1-10, Ur 3-9, disturbance 0.5-8 rad/s, actuator -70..+50 %)
robustness-wide: $(STAMP)
	$(BIN)/python validation/robustness.py --distribution wide --model wake-oscillator --draws 200 --out results/robustness/wide/wake-oscillator/ROBUSTNESS.md
	$(BIN)/python validation/robustness.py --distribution wide --model navier-stokes --draws 12 --out results/robustness/wide/navier-stokes/ROBUSTNESS.md

# where each controller works: suppression maps on the wake model, spot checks on the solver
control-map: $(STAMP)
	$(BIN)/python validation/control_map.py --out results/control_map/CONTROL_MAP.md
	$(BIN)/python validation/rejection_check.py --out results/control_map/REJECTION.md

# every script of benchmarks/ and validation/ in --quick (tests/benchmarks/test_scripts.py)
validation-quick: $(STAMP)
	$(BIN)/python -m pytest -q tests/benchmarks

report: $(STAMP)
	$(BIN)/vivsim report

report-quick: $(STAMP)
	$(BIN)/vivsim report --quick --out results/quick

clean:
	rm -rf $(VENV) .numba_cache .pytest_cache site results/*.h5 results/demo results/ns-demo
