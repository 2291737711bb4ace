"""A slow client cannot hold a connection, or a worker, for ever."""

from __future__ import annotations

import socket
import time

import httpx
from loadkit import start_server, stop_server, transport_database


def test_a_slow_client_cannot_hold_a_connection_for_ever(tmp_path):
    server = start_server(transport_database(tmp_path), tmp_path / "server.log", workers=1,
                          extra_env={"XRL_BODY_IDLE_TIMEOUT_S": "2"})
    host, port = server.url.removeprefix("http://").split(":")
    # A client that announces a body and then sends almost nothing of it.
    slow = socket.create_connection((host, int(port)))
    try:
        slow.sendall(b"POST /explain HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                     b"Content-Length: 100000\r\n\r\n{")
        # Other clients are served meanwhile: the single worker is not held.
        for _ in range(5):
            assert httpx.get(f"{server.url}/healthz", timeout=5).status_code == 200
        # The server gives up on the slow one: 408, then the connection is closed.
        slow.settimeout(30)
        start = time.monotonic()
        answer = b""
        while chunk := slow.recv(4096):
            answer += chunk
        assert time.monotonic() - start < 15
        assert answer.startswith(b"HTTP/1.1 408"), answer[:200]
    finally:
        slow.close()
        stop_server(server)
