"""Helpers of the load and fault tests: a real server with worker processes, a fresh database."""

from __future__ import annotations

from pathlib import Path

import httpx
from dbkit import empty_database, sqlite_database
from serverkit import ServerProcess

KEY = "load-test-key"
AUTH = {"Authorization": f"Bearer {KEY}"}



def fresh_database(tmp_path: Path) -> str:
    return empty_database(tmp_path)


def transport_database(tmp_path: Path) -> str:
    """A SQLite file for a test of the HTTP transport or the processes (slow clients,
    connection caps, workers, signals, a shared rate limit): it runs once, not again on
    PostgreSQL, since nothing it checks goes through SQL."""
    return sqlite_database(tmp_path)


def start_server(database_url: str, log: Path, workers: int = 2,
                 extra_env: dict[str, str] | None = None) -> ServerProcess:
    """A ready server with worker processes and the load tests' API key, run from `log`'s
    folder (where its shared files go unless the settings say otherwise)."""
    log.write_text("")
    server = ServerProcess(database_url, log, workers=workers, keys=KEY,
                           env=dict(extra_env or {}), cwd=log.parent)
    server.ready()  # serverkit's generous wait: a busy machine starts a server slowly
    return server


def stop_server(server: ServerProcess) -> None:
    server.stop()


def create_tabular_agent(url: str, name: str, n_states: int, actions: list[str],
                         q_table: list[list[float]]) -> None:
    body = {"name": name, "goal": "finishing the task", "r_t": 1.0, "gamma": 0.9,
            "temperature": 0.25, "observation": {"type": "discrete", "n": n_states},
            "actions": [{"id": a, "phrase": f"do {a}"} for a in actions]}
    r = httpx.post(f"{url}/v1/agents", json=body, headers=AUTH, timeout=10)
    assert r.status_code == 201, r.text
    r = httpx.post(f"{url}/v1/agents/{name}/versions", json={"q_table": q_table,
                   "aliases": ["production"]}, headers=AUTH, timeout=10)
    assert r.status_code == 201, r.text
