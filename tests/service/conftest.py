"""Fixtures of the service tests: a freshly migrated database per test, the app, demo agents.

`XRL_TEST_DATABASE_URL` points the suite at another database (e.g. PostgreSQL); each test
then migrates it down to nothing and up to head again, so every test starts empty.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from dbkit import empty_database
from fastapi.testclient import TestClient
from serverkit import demo_server

from service import db
from service.app import create_app
from service.demo import DEMO_AGENTS, register_navigation
from service.settings import Settings
from xrl_core.experiments.navigation import train_navigation


@pytest.fixture
def database_url(tmp_path: Path) -> str:
    return empty_database(tmp_path)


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


@pytest.fixture(scope="module")
def live_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """`xrl serve --demo` in a subprocess on a free port: the real thing, over HTTP."""
    folder = tmp_path_factory.mktemp("live")
    url = os.environ.get("XRL_TEST_DATABASE_URL")
    if url:
        db.downgrade(url, "base")
    else:
        url = f"sqlite:///{folder / 'xrl.db'}"
    with demo_server(url, folder / "server.log") as base:
        yield base
