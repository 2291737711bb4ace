"""Fixtures of the service tests: a freshly migrated database per test, the app, demo agents.

`XRL_TEST_DATABASE_URL` points the suite at another database server (e.g. PostgreSQL); each
test then gets a database of its own there, a copy of one migrated to head (tests/dbkit.py).
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from dbkit import drop_database, empty_database
from fastapi.testclient import TestClient
from serverkit import demo_server

from service.app import create_app
from service.demo import DEMO_AGENTS, register_navigation
from service.settings import Settings
from xrl_core.experiments.navigation import train_navigation


@pytest.fixture
def database_url(tmp_path: Path) -> Iterator[str]:
    url = empty_database(tmp_path)
    yield url
    drop_database(url)


@pytest.fixture
def settings(database_url: str, tmp_path: Path) -> Settings:
    return Settings(database_url=database_url, max_body_bytes=2_000_000,
                    live_dir=str(tmp_path / "live"))


@pytest.fixture
def app(settings: Settings) -> Any:
    return create_app(settings)


@pytest.fixture
def client(app: Any) -> Iterator[TestClient]:
    with TestClient(app) as c:
        yield c


@pytest.fixture(scope="session")
def nav_tables() -> dict[str, dict[str, np.ndarray]]:
    return {name: train_navigation(sigma) for name, sigma in DEMO_AGENTS.items()}


@pytest.fixture
def demo(app: Any, client: TestClient, nav_tables: dict[str, Any]) -> dict[str, Any]:
    """Both navigation agents registered (version 1, alias production); their tables."""
    with app.state.sessions() as session:
        for name, sigma in DEMO_AGENTS.items():
            register_navigation(session, name, sigma, tables=nav_tables[name])
    return nav_tables


@pytest.fixture(scope="session")
def live_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """`xrl serve --demo` in a subprocess on a free port: the real thing, over HTTP, on an
    empty database that it migrates. One for the session (of each xdist worker): a test that
    adds to it (an agent, episodes) takes away what it added, or
    asserts only on what it added, so the others see the demo as it started."""
    folder = tmp_path_factory.mktemp("live")
    url = empty_database(folder, migrate=False)
    with demo_server(url, folder / "server.log") as base:
        yield base
