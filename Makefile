# The README's commands. `make serve` and `make test` work on a fresh machine with Python 3.11.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= egl

.PHONY: install install-serve serve test lint docs reproduce reproduce-sorting bench openapi clean

$(BIN)/activate:
	$(PYTHON) -m venv $(VENV)

# Everything: the tests, training, the experiments and the converters (torch, MuJoCo, SB3).
$(VENV)/.installed: pyproject.toml | $(BIN)/activate
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $@

# What serving needs, and no more: no torch, no MuJoCo, no Playwright. uv installs it: it
# fetches in parallel and compiles no bytecode up front, several times faster than pip.
UV := uv==0.13.8
$(VENV)/.installed-serve: pyproject.toml | $(BIN)/activate
	$(BIN)/pip install --quiet $(UV)
	$(BIN)/uv pip install --quiet --python $(BIN)/python -e .
	touch $@

install: $(VENV)/.installed

install-serve: $(VENV)/.installed-serve

serve: install-serve
	$(BIN)/xrl serve --demo

# The whole suite on SQLite, then the service and deployment tests again on a real
# PostgreSQL server (a throwaway cluster, where the server binaries are installed).
test: install
	$(BIN)/ruff check .
	$(MAKE) --no-print-directory docs
	$(BIN)/mypy
	$(BIN)/pytest
	scripts/with-postgres.sh $(BIN)/pytest tests/service tests/deploy tests/load tests/fuzz

# The documentation site (mkdocs.yml): --strict fails on a link to a missing page or anchor.
docs: install
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir site

lint: install
	$(BIN)/ruff check .
	$(BIN)/mypy

reproduce: install
	$(BIN)/xrl reproduce navigation --agents 20 --episodes 300 --seed 0 --repeats 10 --out out/navigation

bench: install
	$(BIN)/python bench/reproduce_navigation.py

clean:
	rm -rf $(VENV) out data site
