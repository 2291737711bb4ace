# The README's commands. `make serve` and `make test` work on a fresh machine with Python 3.11.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= egl

.PHONY: install serve test lint docs reproduce reproduce-sorting bench openapi clean

$(BIN)/activate:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip

$(VENV)/.installed: pyproject.toml | $(BIN)/activate
	$(BIN)/pip install --quiet -e '.[dev,sb3]'
	touch $@

install: $(VENV)/.installed

serve: install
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
