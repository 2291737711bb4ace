# The README's commands. `make serve` and `make test` work on a fresh machine with Python 3.11.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= egl

.PHONY: install serve check test lint reproduce reproduce-sorting bench openapi clean

$(BIN)/activate:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip

$(VENV)/.installed: pyproject.toml | $(BIN)/activate
	$(BIN)/pip install --quiet -e '.[dev,sb3]'
	touch $@

install: $(VENV)/.installed

serve: install
	$(BIN)/xrl serve --demo

# Tests run on both cores (pytest-xdist; tests/conftest.py says how they are spread).
PYTEST_WORKERS ?= 2
PYTEST = $(BIN)/pytest -n $(PYTEST_WORKERS)

# The edit loop, about a minute: lint, and the tests that start no process of their own
# (no server, browser, proxy or build) and are not marked slow.
check: lint
	$(PYTEST) -m "not server and not slow"

# The whole suite on SQLite, then every test that uses the test database again on a real
# PostgreSQL server (a throwaway cluster; under CI=true it fails without the binaries).
test: lint
	$(PYTEST)
	scripts/with-postgres.sh $(PYTEST) -m database

# ruff and mypy on the packages; the SDK's facade, its robot wrapper and the robot example
# as a user's `mypy --strict` sees them (cached in .mypy_cache/sdk).
SDK_TYPED = xrl_explain_client/facade.py xrl_explain_client/robot.py ../../examples/robot_client.py
lint: install
	$(BIN)/ruff check .
	$(BIN)/mypy
	cd openapi/client && $(abspath $(BIN))/mypy --strict --follow-imports=silent \
		--cache-dir $(CURDIR)/.mypy_cache/sdk $(SDK_TYPED)

reproduce: install
	$(BIN)/xrl reproduce navigation --agents 20 --episodes 300 --seed 0 --repeats 10 --out out/navigation

bench: install
	$(BIN)/python bench/reproduce_navigation.py

clean:
	rm -rf $(VENV) out data
