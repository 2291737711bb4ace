# The README's commands. `make serve` and `make test` work on a fresh machine with Python 3.11.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= egl

.PHONY: install install-serve serve check test lint mypy-cache docs reproduce reproduce-sorting bench openapi clean

$(BIN)/activate:
	$(PYTHON) -m venv $(VENV)

# Everything: the tests, training, the experiments and the converters (torch, MuJoCo, SB3).
$(VENV)/.installed: pyproject.toml | $(BIN)/activate
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	$(MAKE) --no-print-directory mypy-cache
	touch $@

# What the installed packages' types are, worked out once for `make lint` (below): a type
# error found here is left for lint to report.
mypy-cache:
	-$(BIN)/mypy --cache-dir $(MYPY_CACHE) > /dev/null
	-cd openapi/client && $(abspath $(BIN))/mypy --strict --follow-imports=silent \
		--cache-dir $(MYPY_CACHE)/sdk $(SDK_TYPED) > /dev/null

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

# Tests run on both cores (pytest-xdist; tests/conftest.py says how they are spread).
PYTEST_WORKERS ?= 2
PYTEST = $(BIN)/pytest -n $(PYTEST_WORKERS)

# The edit loop, about a minute: lint, and the tests that start no process of their own
# (no server, browser, proxy or build) and are not marked slow.
check: lint
	$(PYTEST) -m "not server and not slow"

# The whole suite on SQLite, then every test that uses the test database again on a real
# PostgreSQL server (a throwaway cluster; under CI=true it fails without the binaries).
test: lint docs
	$(PYTEST)
	scripts/with-postgres.sh $(PYTEST) -m database

# The documentation site (mkdocs.yml): --strict fails on a link to a missing page or anchor.
docs: install
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir site

# ruff and mypy on the packages; the SDK's facade, its robot wrapper and the robot example
# as a user's `mypy --strict` sees them.
SDK_TYPED = xrl_explain_client/facade.py xrl_explain_client/robot.py ../../examples/robot_client.py
# mypy's cache lives in the venv: it is mostly the analysis of the installed packages (torch,
# NumPy, FastAPI...), two minutes of CPU to build and changed only by an install, so a fresh
# clone that uses the same venv starts from it (mypy checks each entry against its file).
MYPY_CACHE = $(abspath $(VENV))/.mypy_cache
lint: install
	$(BIN)/ruff check .
	$(BIN)/mypy --cache-dir $(MYPY_CACHE)
	cd openapi/client && $(abspath $(BIN))/mypy --strict --follow-imports=silent \
		--cache-dir $(MYPY_CACHE)/sdk $(SDK_TYPED)

reproduce: install
	$(BIN)/xrl reproduce navigation --agents 20 --episodes 300 --seed 0 --repeats 10 --out out/navigation

bench: install
	$(BIN)/python bench/reproduce_navigation.py

clean:
	rm -rf $(VENV) out data site
