# Two commands on a fresh machine: `make campaign` and `make test` (README).
# Both create .venv on first use and reuse it afterwards.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
CORES ?= 2

.PHONY: campaign test test-all bench lint clean-venv

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

## the default campaign: theory curves for the default grid (results/default/)
campaign: $(STAMP)
	$(BIN)/campaign theory --model linear --amplitude 0.01 --amplitude 0.03 \
	    --period-ratio 0.5:1.6:0.01 --out results/default/theory-linear.nc
	$(BIN)/campaign theory --model duffing --amplitude 0.01 --amplitude 0.03 \
	    --period-ratio 0.5:1.6:0.01 --out results/default/theory-duffing.nc
	$(BIN)/campaign theory --model modal --amplitude 0.01 --amplitude 0.03 \
	    --period-ratio 0.5:1.6:0.01 --out results/default/theory-modal.nc

## fast suite (the CI gate): everything not marked slow, plus the import contract
test: $(STAMP)
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -m "not slow" -q

## everything, slow physics checks included
test-all: $(STAMP)
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -q

## benchmark scripts: they print figures, they assert nothing
bench: $(STAMP)
	for script in benchmarks/*.py; do echo "== $$script"; $(BIN)/python $$script || exit 1; done

clean-venv:
	rm -rf $(VENV)
