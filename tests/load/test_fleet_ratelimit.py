"""A fleet of servers shares one rate limit through a real Redis (XRL_RATE_LIMIT_STORAGE): two
`xrl serve` instances, each on its own database, allow one key what one server would; and a
Redis that goes away lets requests through rather than failing them.

Debian's redis-server (`apt-get install redis-server`; .ci/run installs it) runs on a free
port with no persistence. Without it the test that needs it is skipped, saying why (under
CI=true it fails: tests/syskit.py)."""

from __future__ import annotations

import os
import socket
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from loadkit import AUTH, start_server, stop_server, transport_database
from serverkit import free_port
from syskit import need_binary

REDIS = os.environ.get("XRL_REDIS_SERVER", "redis-server")


@pytest.fixture
def redis_url(tmp_path: Path) -> Iterator[str]:
    redis = need_binary(REDIS, apt="redis-server")  # or set XRL_REDIS_SERVER
    port = free_port()
    proc = subprocess.Popen([redis, "--port", str(port), "--bind", "127.0.0.1", "--save", "",
                             "--appendonly", "no", "--dir", str(tmp_path)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 20
    while True:
        assert proc.poll() is None, "redis-server exited"
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
            break
        except OSError:
            assert time.monotonic() < deadline, "redis-server did not listen"
            time.sleep(0.1)
    try:
        yield f"redis://127.0.0.1:{port}/0"
    finally:
        proc.terminate()
        proc.wait(timeout=20)


def two_servers(tmp_path: Path, env: dict[str, str]) -> list:
    servers = []
    for name in ("a", "b"):
        folder = tmp_path / name
        folder.mkdir()
        servers.append(start_server(transport_database(folder), folder / "server.log", workers=1,
                                    extra_env={"XRL_RATE_LIMIT_PER_MINUTE": "60",
                                               "XRL_RATE_LIMIT_DIR": str(folder / "run"),
                                               **env}))
    return servers


def allowed(servers: list, n: int) -> tuple[int, float]:
    """200s of `n` requests of one key, alternating between the servers, and the seconds."""
    start = time.monotonic()
    codes = [httpx.get(f"{servers[i % 2].url}/v1/agents", headers=AUTH, timeout=10).status_code
             for i in range(n)]
    assert set(codes) <= {200, 429}, codes
    return codes.count(200), time.monotonic() - start


def test_a_fleet_sharing_a_redis_enforces_one_limit(tmp_path, redis_url):
    servers = two_servers(tmp_path, {"XRL_RATE_LIMIT_STORAGE": redis_url})
    try:
        # A burst of 10 (a sixth of a minute's allowance) and about one a second after it,
        # for the fleet as a whole, where each server on its own would allow 10 more.
        ok, elapsed = allowed(servers, 40)
        assert 10 <= ok <= 10 + int(elapsed) + 1, (ok, elapsed)
    finally:
        for s in servers:
            stop_server(s)


def test_servers_without_a_shared_store_each_allow_their_own(tmp_path):
    # The same fleet on the default storage: each server counts alone, so the key gets twice
    # the burst. This is what the setting is for.
    servers = two_servers(tmp_path, {})
    try:
        ok, elapsed = allowed(servers, 40)
        assert 20 <= ok <= 20 + 2 * (int(elapsed) + 1), (ok, elapsed)
    finally:
        for s in servers:
            stop_server(s)


def test_a_redis_that_goes_away_lets_requests_through_and_says_so(tmp_path):
    port = free_port()  # nothing listens there
    servers = two_servers(tmp_path, {"XRL_RATE_LIMIT_STORAGE": f"redis://127.0.0.1:{port}/0"})
    try:
        ok, _ = allowed(servers, 20)
        assert ok == 20  # not limited, and not failed
        log = servers[0].output()
        assert "rate limit storage failed" in log and "requests are not limited" in log, log
        assert log.count("rate limit storage failed") == 1  # once a minute, not per request
    finally:
        for s in servers:
            stop_server(s)
