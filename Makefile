# Two commands on a fresh machine with Python 3.11: `make run` and `make test`.
# Each creates .venv (torch 2.13.0 CPU first, then the pinned rest) when it is missing or stale.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: run small repro lint test test-slow bench venv clean-outputs

$(STAMP): pyproject.toml requirements/constraints.txt
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet torch==2.13.0
	$(BIN)/python -m pip install --quiet -c requirements/constraints.txt -e ".[dev]"
	touch $(STAMP)

venv: $(STAMP)

## The main job: the whole pipeline (every dvc.yaml stage) in its `small` profile (22 min
## measured on 2 cores); results in outputs/small/ (paper_figures/ and models/ are left as committed).
run: small

small: $(STAMP)
	$(BIN)/python experiments/small/run.py

## The full reproduction: every paper figure, number and ablation into paper_figures/
## (dvc repro; see the README for its measured time). A second run does nothing.
repro: $(STAMP)
	$(BIN)/dvc repro

## Lint: ruff with the rules in pyproject.toml ([tool.ruff]), on the whole tree.
lint: $(STAMP)
	$(BIN)/ruff check .

## Default tests (fast; slow ones are marked and run by test-slow), after the lint.
## Exit 5 (no test) fails.
test: lint
	$(BIN)/python -m pytest -m "not slow" -q

test-slow: $(STAMP)
	$(BIN)/python -m pytest -m slow -q

## Speed benchmarks (pytest-benchmark, benchmarks/): each against its baseline timed in the
## same process; the ratio table is printed at the end, the numbers saved in
## benchmarks/results/bench.json. Smoke run: make bench BENCH_ARGS=--bench-small
BENCH_ARGS ?=
bench: $(STAMP)
	$(BIN)/python -m pytest benchmarks -q --benchmark-json=benchmarks/results/bench.json $(BENCH_ARGS)

clean-outputs:
	rm -rf outputs
