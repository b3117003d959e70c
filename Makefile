# The two commands of the README: `make all` (set up + full pipeline) and `make test`.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
CORES ?= 2
STAMP := $(VENV)/.installed

.PHONY: all setup test report clean-results lint

all: setup
	$(BIN)/snakemake --cores $(CORES)

setup: $(STAMP)

$(STAMP): requirements.txt pyproject.toml
	@bash scripts/setup_system.sh
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -r requirements.txt
	$(BIN)/pip install --quiet --no-deps -e .
	touch $(STAMP)

test: setup
	$(BIN)/pytest -q

report: setup
	$(BIN)/snakemake --cores $(CORES) --report results/report/snakemake-report.html

lint: setup
	$(BIN)/snakemake --lint

clean-results:
	rm -rf results/* .snakemake
	touch results/.gitkeep
