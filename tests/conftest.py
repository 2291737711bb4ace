"""What each test touches, marked from what it uses, and how pytest-xdist spreads the suite.

Markers, given here from a test's fixtures and its module's helpers (nobody writes them by
hand, so a new test is marked as it is written):
- `database`: the test uses the test database (tests/dbkit.py: XRL_TEST_DATABASE_URL, else
  SQLite). The PostgreSQL pass of `make test` runs only these; the others ran on SQLite.
- `server`: the test starts processes of its own (an `xrl serve`, a browser, a proxy, a
  build). `make check` leaves these out, and the `slow` ones (marked by hand).

With `-n 2 --dist loadgroup` (the Makefile) a module's tests stay on one worker, so its module
fixtures are made once, and every test of a server the session shares (`live_server`,
`served`) runs on the same worker, so that server starts once. Groups with a `slow` test go
first, so that no long module is left to run alone at the end.
"""

from __future__ import annotations

import inspect

import pytest

DATABASE_FIXTURES = {"database_url", "live_server", "server"}
"""Fixtures (of tests/service and tests/load) that make a test database."""
DATABASE_HELPERS = ("empty_database", "fresh_database")
"""A module that calls these (tests/dbkit.py, tests/load/loadkit.py) makes test databases
itself, in its own fixtures or tests."""
SERVER_FIXTURES = {"live_server", "server", "served", "browser", "page"}
SERVER_HELPERS = ("ServerProcess", "start_server", "demo_server", "subprocess",
                  "sync_playwright")
SHARED_SERVERS = ("live_server", "served")
"""Session fixtures: the tests using one run on one worker, which starts it once."""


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


@pytest.hookimpl(tryfirst=True)  # before xdist reads the groups
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    sources: dict[str, str] = {}
    for item in items:
        fixtures = set(getattr(item, "fixturenames", ()))
        source = _source(getattr(item, "module", None), sources)
        if fixtures & DATABASE_FIXTURES or any(h in source for h in DATABASE_HELPERS):
            item.add_marker(pytest.mark.database)
        if fixtures & SERVER_FIXTURES or any(h in source for h in SERVER_HELPERS):
            item.add_marker(pytest.mark.server)
        if item.get_closest_marker("xdist_group") is None:
            shared = [f for f in SHARED_SERVERS if f in fixtures]
            group = shared[0] if shared else item.nodeid.split("::")[0]
            item.add_marker(pytest.mark.xdist_group(group))
    slow_groups = {_group(item) for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: _group(item) not in slow_groups)  # stable: order kept within


def _group(item: pytest.Item) -> str:
    mark = item.get_closest_marker("xdist_group")
    return str(mark.args[0]) if mark and mark.args else ""


def pytest_sessionfinish(session: pytest.Session) -> None:
    from dbkit import drop_all

    drop_all()
