"""`xrl serve --workers N` (service.runtime.serving): connections spread over the workers, a dead
worker is replaced, stopping the service stops every worker, and the workers enforce one
rate limit between them. The server's JSON log says which process served each request."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import httpx
from loadkit import AUTH, start_server, stop_server, transport_database


def served_by(log: str, path: str = "/healthz") -> list[int]:
    """The worker pid of each access-log line of `path`."""
    pids = []
    for line in log.splitlines():
        if line.startswith("{"):
            entry = json.loads(line)
            if entry.get("logger") == "xrl.access" and entry.get("path") == path:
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
    server = start_server(transport_database(tmp_path), tmp_path / "server.log", workers=2,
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


def rate_limit_files(folder: Path) -> set[str]:
    return {f for f in os.listdir(folder) if f.startswith("xrl-ratelimit-")}


def test_the_workers_share_one_rate_limit(tmp_path):
    # The table in a folder of this test's own (XRL_RATE_LIMIT_DIR), made by the server:
    # other servers' tables, in the system's temporary folder, are not counted.
    shared = tmp_path / "run"
    server = start_server(transport_database(tmp_path), tmp_path / "server.log", workers=2,
                          extra_env={"XRL_LOG_FORMAT": "json", "XRL_RATE_LIMIT_PER_MINUTE": "60",
                                     "XRL_RATE_LIMIT_DIR": str(shared)})
    try:
        # One key, 40 requests on new connections, so both workers get some: a burst of 10
        # (a tenth of a minute's allowance) and about one a second after it, for the server as
        # a whole, where each worker on its own would allow 10 more.
        start = time.monotonic()
        codes = [httpx.get(f"{server.url}/v1/agents", headers=AUTH, timeout=10).status_code
                 for _ in range(40)]
        elapsed = time.monotonic() - start
        assert set(codes) == {200, 429}, codes
        assert 10 <= codes.count(200) <= 10 + int(elapsed) + 1, (codes, elapsed)
        wait_for(lambda: len(served_by(server.output(), "/v1/agents")) == 40)
        assert len(set(served_by(server.output(), "/v1/agents"))) == 2  # both workers answered
        assert len(rate_limit_files(shared)) == 1  # the supervisor's table of buckets ...
    finally:
        stop_server(server)
    assert server.proc.returncode == 0
    assert not rate_limit_files(shared)  # ... is removed when it stops


def test_a_worker_makes_the_app_then_freezes_the_collectors_view_of_it():
    # What each worker (and a one-process server) runs before serving: the start-up objects
    # are frozen, so full collections no longer walk them, and young objects are collected in
    # larger batches.
    code = ("import gc; from service.runtime.serving import made_and_frozen; "
            "app = made_and_frozen('service.app:create_app', None); "
            "print(type(app).__name__, gc.get_freeze_count(), len(gc.get_objects()), "
            "gc.get_threshold()[0])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, env={**os.environ, "XRL_DATABASE_URL": "sqlite://"})
    assert out.returncode == 0, out.stderr
    name, frozen, tracked, threshold = out.stdout.split()
    assert name == "FastAPI" and threshold == "10000"
    assert int(frozen) > 50_000 and int(tracked) < int(frozen) // 10, out.stdout


def test_a_server_computes_q_networks_on_one_thread_per_process():
    # Workers are the parallelism: torch's default (a thread per core in every worker) made
    # the workers fight over the cores. OMP_NUM_THREADS, when set, still decides.
    code = ("import os, torch; from service.runtime.serving import one_torch_thread; "
            "one_torch_thread(); print(torch.get_num_threads(), os.environ['OMP_NUM_THREADS'])")
    env = {k: v for k, v in os.environ.items() if k != "OMP_NUM_THREADS"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, env=env)
    assert out.returncode == 0 and out.stdout.split() == ["1", "1"], out.stderr
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, env={**env, "OMP_NUM_THREADS": "2"})
    assert out.returncode == 0 and out.stdout.split() == ["2", "2"], out.stderr
