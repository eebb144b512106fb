# Two commands on a fresh machine with Python 3.11: `make run` and `make test`.
# Each creates .venv (torch 2.13.0 CPU first, then the pinned rest) when it is missing or stale.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: run test test-slow bench venv clean-outputs

$(STAMP): pyproject.toml requirements/constraints.txt
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet torch==2.13.0
	$(BIN)/python -m pip install --quiet -c requirements/constraints.txt -e ".[dev]"
	touch $(STAMP)

venv: $(STAMP)

## The main job: Example 1 (reversed van der Pol) end to end, figures in paper_figures/.
run: $(STAMP)
	$(BIN)/python -m zubov_exp +experiment=vdp

## Default tests (fast; slow ones are marked and run by test-slow). Exit 5 (no test) fails.
test: $(STAMP)
	$(BIN)/python -m pytest -m "not slow" -q

test-slow: $(STAMP)
	$(BIN)/python -m pytest -m slow -q

## Speed benchmarks: ratios against baselines measured in the same process.
bench: $(STAMP)
	$(BIN)/python benchmarks/bench_vdp.py

clean-outputs:
	rm -rf outputs
