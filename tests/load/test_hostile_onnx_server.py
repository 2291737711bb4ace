"""Issue 24's ONNX findings against a real `xrl serve`: a worker in the middle of a long
forward pass still answers /healthz (M2: passes run off the event loop), and SIGTERM stops
the server, every worker exiting by itself, though a pass has minutes left (H3). No timed
assertions: each test waits on conditions (a worker computing, a process gone), with
generous timeouts."""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import psutil
import pytest
from loadkit import AUTH, start_server, stop_server, transport_database
from serverkit import ServerProcess

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "service"))  # the models' builders
import hostile_onnx_models as hm  # noqa: E402

STUCK = {"XRL_NETWORK_RUN_TIMEOUT_S": "600"}
"""A deadline longer than any test: only the server's shutdown can stop the pass."""
ROWS = 10_000
"""Observations of the long batch: with `hm.slow(300)`, minutes of arithmetic on one core."""


def vec_with_slow_model(url: str) -> None:
    agent = {"name": "vec", "goal": "balancing the pole", "r_t": 1.0, "gamma": 0.9,
             "actions": [{"id": "left", "phrase": "push left"},
                         {"id": "right", "phrase": "push right"}],
             "observation": {"type": "box", "shape": [4], "dtype": "float32"}}
    assert httpx.post(f"{url}/v1/agents", json=agent, headers=AUTH,
                      timeout=30).status_code == 201
    r = httpx.post(f"{url}/v1/agents/vec/versions/network", data={"architecture": "onnx"},
                   files={"model": ("slow.onnx", hm.slow(layers=300), "application/x")},
                   headers=AUTH, timeout=120)
    assert r.status_code == 201, r.text
    # The Loop whose trip count is the input, as found, is refused at upload (H3).
    r = httpx.post(f"{url}/v1/agents/vec/versions/network", data={"architecture": "onnx"},
                   files={"model": ("loop.onnx", hm.loop_trip_count_from_input(), "x")},
                   headers=AUTH, timeout=60)
    assert r.status_code == 422 and "operator 'Loop'" in r.text


def workers(server: ServerProcess) -> list[psutil.Process]:
    parent = psutil.Process(server.proc.pid)
    children = [p for p in parent.children(recursive=True) if "python" in p.name().lower()]
    return children or [parent]


def cpu_seconds(procs: list[psutil.Process]) -> float:
    total = 0.0
    for p in procs:
        try:
            t = p.cpu_times()
            total += t.user + t.system
        except psutil.Error:
            pass
    return total


class LongBatch:
    """/explain/batch of ROWS observations on the slow model, sent from a thread."""

    def __init__(self, url: str):
        self.response: Any = None
        self.error: BaseException | None = None
        self.thread = threading.Thread(target=self._send, args=(url,), daemon=True)
        self.thread.start()

    def _send(self, url: str) -> None:
        try:
            self.response = httpx.post(f"{url}/explain/batch", timeout=300, json={
                "agent": "vec", "states": [[0.5, -0.5, 0.25, 1.0]] * ROWS})
        except httpx.HTTPError as e:
            self.error = e


def wait_until_computing(procs: list[psutil.Process], batch: LongBatch,
                         cpu_s: float = 3.0) -> None:
    """Until the workers have computed `cpu_s` seconds more than when this was called (the
    batch's pass is running), the batch still unanswered."""
    start = cpu_seconds(procs)
    deadline = time.monotonic() + 120
    while cpu_seconds(procs) - start < cpu_s:
        assert batch.thread.is_alive(), (batch.response, batch.error)
        assert time.monotonic() < deadline, "the batch never started computing"
        time.sleep(0.1)


@pytest.fixture
def one_worker(tmp_path: Path) -> Iterator[ServerProcess]:
    s = start_server(transport_database(tmp_path), tmp_path / "server.log", workers=1,
                     extra_env=STUCK)
    yield s
    stop_server(s)


def test_m2_healthz_answers_while_a_long_pass_runs_in_the_same_worker(
        one_worker: ServerProcess) -> None:
    vec_with_slow_model(one_worker.url)
    batch = LongBatch(one_worker.url)
    wait_until_computing(workers(one_worker), batch)
    for _ in range(5):
        assert httpx.get(f"{one_worker.url}/healthz", timeout=10).status_code == 200
    assert batch.thread.is_alive()  # the pass is still running: /healthz did not wait for it


@pytest.mark.parametrize("n_workers", [1, 2])
def test_h3_sigterm_stops_the_server_though_a_pass_has_minutes_left(tmp_path: Path,
                                                                     n_workers: int) -> None:
    server = start_server(transport_database(tmp_path), tmp_path / "server.log",
                          workers=n_workers, extra_env=STUCK)
    try:
        vec_with_slow_model(server.url)
        procs = workers(server)
        batches = [LongBatch(server.url) for _ in range(n_workers * 2)]
        wait_until_computing(procs, batches[0])
        server.proc.send_signal(signal.SIGTERM)
        try:
            code = server.proc.wait(timeout=120)
        except subprocess.TimeoutExpired:
            pytest.fail(f"the server did not stop on SIGTERM: {server.output()[-3000:]}")
        # One process re-raises the SIGTERM once it has shut down (uvicorn), the supervisor
        # of several returns 0.
        assert code in (0, -signal.SIGTERM), server.output()[-3000:]
        for b in batches:
            b.thread.join(30)
            # Stopped, not finished: no batch got its answer (each got a 422 or 503, or its
            # connection closed), so the server did not wait for the pass to end.
            assert b.response is None or b.response.status_code in (422, 503), \
                b.response.text
        # Every worker exited by itself: none had to be killed after GRACE_S.
        assert "did not stop" not in server.output(), server.output()[-3000:]
    finally:
        if server.proc.poll() is None:
            stop_server(server)
