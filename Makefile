# Two commands on a fresh machine: `make campaign` and `make test` (README).
# Both create .venv on first use and reuse it afterwards.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
CORES ?= 2

.PHONY: campaign readme-figure test test-all test-cluster bench lint clean-venv docs docs-figures

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

## the default campaign (config/config.yaml) into results/default/ and its report, report.html;
## resumable: after any interruption the same command finishes without redoing completed runs
campaign: $(STAMP)
	$(BIN)/campaign sweep --configfile config/config.yaml --cores $(CORES) --report report.html

## regenerate the README's WEFD figure (docs/wefd-default.png) from the default campaign
readme-figure: $(STAMP)
	$(BIN)/campaign sweep --configfile config/config.yaml --cores $(CORES) -- \
	    results/default/figures/readme-wefd-A0.01.png
	mkdir -p docs && cp results/default/figures/readme-wefd-A0.01.png docs/wefd-default.png

## fast suite (the CI gate): everything not marked slow, plus the import contract
test: $(STAMP)
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -m "not slow" -q

## everything, slow physics checks included
test-all: $(STAMP)
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -q

## the SLURM profile on a real one-node SLURM that the test starts and stops (tests/cluster/):
## needs root and apt-get (installs munge, MariaDB and SLURM from Debian, and the '.[cluster]' extra)
test-cluster: $(STAMP)
	@test "$$(id -u)" = 0 || { echo "test-cluster: needs root (it installs Debian packages and runs the SLURM daemons as root)"; exit 1; }
	@command -v apt-get > /dev/null || { echo "test-cluster: needs apt-get (Debian) to install munge, MariaDB and SLURM"; exit 1; }
	@{ DEBIAN_FRONTEND=noninteractive apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q \
	    --no-install-recommends munge mariadb-server slurmdbd slurmctld slurmd slurm-client; } > $(VENV)/apt-cluster.log 2>&1 \
	    || { echo "test-cluster: apt-get could not install munge, MariaDB and SLURM (see $(VENV)/apt-cluster.log)"; exit 1; }
	$(BIN)/python -m pip install --quiet -e '.[cluster]'
	$(BIN)/python -m pytest -m cluster -q -p no:cacheprovider tests/cluster

## benchmark scripts: they print figures, they assert nothing
bench: $(STAMP)
	for script in benchmarks/*.py; do echo "== $$script"; $(BIN)/python $$script || exit 1; done

## the generated parts of the docs: the campaign file reference (docs/workflow.md, from
## config/schema.yaml) and the study pages' figures and tables (from docs/studies/*.csv)
docs: docs-figures $(STAMP)
	$(BIN)/python -m campaign.config.schema_doc config/schema.yaml docs/workflow.md

## the docs pages' figures (docs/figures/*.png) and tables from the study tables docs/studies/*.csv
docs-figures: $(STAMP)
	$(BIN)/python studies/docs_figures.py

clean-venv:
	rm -rf $(VENV)
