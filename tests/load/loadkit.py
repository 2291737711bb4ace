"""Helpers of the load and fault tests: a real server with worker processes, a fresh database."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import httpx
from dbkit import empty_database
from serverkit import free_port

KEY = "load-test-key"
AUTH = {"Authorization": f"Bearer {KEY}"}



@dataclass
class Server:
    url: str
    database_url: str
    proc: subprocess.Popen[str]
    log: Path

    def output(self) -> str:
        return self.log.read_text()


def fresh_database(tmp_path: Path) -> str:
    return empty_database(tmp_path)


def start_server(database_url: str, log: Path, workers: int = 2,
                 extra_env: dict[str, str] | None = None) -> Server:
    port = free_port()
    env = {**os.environ, "XRL_DATABASE_URL": database_url, "XRL_API_KEYS": KEY,
           **(extra_env or {})}
    out = open(log, "w")  # noqa: SIM115  (closed when the process ends)
    proc = subprocess.Popen(
        [sys.executable, "-m", "service.cli", "serve", "--port", str(port),
         "--workers", str(workers)],
        cwd=log.parent, env=env, stdout=out, stderr=subprocess.STDOUT, text=True)
    out.close()
    server = Server(f"http://127.0.0.1:{port}", database_url, proc, log)
    deadline = time.monotonic() + 90
    while True:
        assert proc.poll() is None, server.output()
        try:
            if httpx.get(f"{server.url}/readyz", timeout=1).status_code == 200:
                return server
        except httpx.HTTPError:
            pass
        assert time.monotonic() < deadline, server.output()
        time.sleep(0.2)


def stop_server(server: Server) -> None:
    server.proc.terminate()
    try:
        server.proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        server.proc.kill()
        server.proc.wait()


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
