"""Fixtures of the load and fault tests."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from loadkit import create_tabular_agent, fresh_database, start_server, stop_server
from serverkit import ServerProcess


@pytest.fixture
def server(tmp_path: Path) -> Iterator[ServerProcess]:
    s = start_server(fresh_database(tmp_path), tmp_path / "server.log")
    yield s
    stop_server(s)


@pytest.fixture
def make_agent():
    """Create a tabular agent with one version (alias production) on a running server."""
    return create_tabular_agent
