# The two commands of the README: `make all` (set up + full pipeline) and `make test`.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
CORES ?= 2
STAMP := $(VENV)/.installed

.PHONY: all setup test report clean-results lint format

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

# the workflow's rule files (snakemake --lint) and the Python code (ruff: lint and format,
# configured in pyproject.toml)
lint: setup
	$(BIN)/snakemake --lint
	$(BIN)/ruff check skyline scripts bench tests
	$(BIN)/ruff format --check skyline scripts bench tests

# rewrite the Python code in the project's format (ruff format) and apply ruff's safe fixes
format: setup
	$(BIN)/ruff check --fix skyline scripts bench tests
	$(BIN)/ruff format skyline scripts bench tests

clean-results:
	rm -rf results/* .snakemake
	touch results/.gitkeep
