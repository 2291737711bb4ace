"""What each test touches, marked from what it uses, and how pytest-xdist spreads the suite.

Markers, given here from a test's fixtures and its module's helpers (nobody writes them by
hand, so a new test is marked as it is written):
- `database`: the test uses the test database (tests/dbkit.py: XRL_TEST_DATABASE_URL, else
  SQLite). The PostgreSQL pass of `make test` runs only these; the others ran on SQLite.
- `server`: the test starts processes of its own (an `xrl serve`, a browser, a proxy, a
  build). `make check` leaves these out, and the `slow` ones (marked by hand).

With `-n 2 --dist loadfile` (pyproject.toml) a module's tests stay on one worker, so its
module fixtures are made once; a session fixture (`live_server`) is made once per worker that
needs it. Modules with a `slow` test go first, so that no long one is left to run alone at the
end.
"""

from __future__ import annotations

import inspect
import os
from collections.abc import Iterator

import pytest

DATABASE_FIXTURES = {"database_url", "live_server", "server"}
"""Fixtures (of tests/service and tests/load) that make a test database."""
DATABASE_HELPERS = ("empty_database", "fresh_database")
"""A module that calls these (tests/dbkit.py, tests/load/loadkit.py) makes test databases
itself, in its own fixtures or tests."""
SERVER_FIXTURES = {"live_server", "server", "served", "browser", "page"}
SERVER_HELPERS = ("ServerProcess", "start_server", "demo_server", "subprocess",
                  "sync_playwright")


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "database: uses the test database (tests/dbkit.py)")
    config.addinivalue_line("markers", "server: starts processes of its own (servers, "
                                       "browsers, proxies, builds)")
    config.addinivalue_line("markers", "slow: takes tens of seconds; `make check` skips it")


def _source(module: object, cache: dict[str, str]) -> str:
    name = getattr(module, "__file__", None) or ""
    if name not in cache:
        try:
            cache[name] = inspect.getsource(module)  # type: ignore[arg-type]
        except (OSError, TypeError):
            cache[name] = ""
    return cache[name]


_sources: dict[str, str] = {}


def pytest_itemcollected(item: pytest.Item) -> None:
    """Mark each test as it is collected, before any hook reads the marks."""
    fixtures = set(getattr(item, "fixturenames", ()))
    source = _source(getattr(item, "module", None), _sources)
    if fixtures & DATABASE_FIXTURES or any(h in source for h in DATABASE_HELPERS):
        item.add_marker(pytest.mark.database)
    if fixtures & SERVER_FIXTURES or any(h in source for h in SERVER_HELPERS):
        item.add_marker(pytest.mark.server)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    slow = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in slow)  # stable: the order within is kept


@pytest.fixture(autouse=True)
def _give_back_databases() -> Iterator[None]:
    """After each test (its other fixtures torn down: servers stopped), give back the
    PostgreSQL databases made during it, to be emptied for the next (tests/dbkit.py); those
    of module and session fixtures were made before this one and stay."""
    if not os.environ.get("XRL_TEST_DATABASE_URL"):
        yield  # SQLite: each test's database is a file in its own folder
        return
    from dbkit import created, release

    before = created()
    yield
    release(before)


def pytest_sessionfinish(session: pytest.Session) -> None:
    from dbkit import drop_all

    drop_all()
