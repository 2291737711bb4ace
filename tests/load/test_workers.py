"""`xrl serve --workers N` (service.serving): connections spread over the workers, a dead
worker is replaced, and stopping the service stops every worker. The server's JSON log says
which process served each request."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time

import httpx
from loadkit import fresh_database, start_server, stop_server


def served_by(log: str) -> list[int]:
    """The worker pid of each access-log line."""
    pids = []
    for line in log.splitlines():
        if line.startswith("{"):
            entry = json.loads(line)
            if entry.get("logger") == "xrl.access" and entry.get("path") == "/healthz":
                pids.append(entry["pid"])
    return pids


def workers_of(pid: int) -> set[int]:
    """Child processes of the supervisor that serve (multiprocessing's own helpers aside)."""
    out = subprocess.run(["pgrep", "-P", str(pid), "-f", "multiprocessing.spawn"],
                         capture_output=True, text=True).stdout
    return {int(p) for p in out.split()}


def wait_for(condition, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline
        time.sleep(0.2)


def test_workers_share_the_port_and_are_replaced_when_they_die(tmp_path):
    server = start_server(fresh_database(tmp_path), tmp_path / "server.log", workers=2,
                          extra_env={"XRL_LOG_FORMAT": "json"})
    try:
        wait_for(lambda: len(workers_of(server.proc.pid)) == 2)
        first = workers_of(server.proc.pid)
        # Keep-alive clients that connect together, as a fleet of robots does: each
        # connection lands on one worker, and both workers get some.
        clients = [httpx.Client(base_url=server.url, timeout=10) for _ in range(16)]
        for c in clients:
            assert c.get("/healthz").status_code == 200
        for _ in range(5):
            for c in clients:
                assert c.get("/healthz").status_code == 200
        for c in clients:
            c.close()
        wait_for(lambda: len(served_by(server.output())) >= 96)
        pids = served_by(server.output())
        assert set(pids) == first, pids  # JSON access logs come from the workers themselves

        victim = min(first)
        os.kill(victim, signal.SIGKILL)
        wait_for(lambda: len(workers_of(server.proc.pid) - {victim}) == 2)
        replacement = workers_of(server.proc.pid) - first
        assert len(replacement) == 1
        wait_for(lambda: httpx.get(f"{server.url}/readyz", timeout=5).status_code == 200)
        for _ in range(20):  # new connections: every one is answered
            assert httpx.get(f"{server.url}/healthz", timeout=10).status_code == 200
        assert "exited with -9; starting another" in server.output()
        workers = workers_of(server.proc.pid)
    finally:
        stop_server(server)
    assert server.proc.returncode == 0
    for pid in workers:  # stopping the supervisor stopped its workers
        assert not os.path.exists(f"/proc/{pid}") or "zombie" in open(f"/proc/{pid}/status").read()
