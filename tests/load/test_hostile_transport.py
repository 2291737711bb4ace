"""Issue 24's transport findings against a real `xrl serve`: slow-header clients on several
addresses cannot keep a worker from new clients (L7), a body trickling in has a total deadline
(L7), and a cross-site multipart upload is refused over HTTP as in-process (M6). Bounded by
socket timeouts, no timed assertions. (L6, a large body parsed off the event loop, is
tests/service/test_hostile_requests.py's: from outside, a worker still reading the body and
one parsing it look the same.)"""

from __future__ import annotations

import select
import socket
import threading
import time

import httpx
from loadkit import start_server, stop_server, transport_database
from serverkit import ServerProcess

ATTACKERS = [f"127.0.0.{i}" for i in range(2, 7)]


def _address(server: ServerProcess) -> tuple[str, int]:
    host, port = server.url.removeprefix("http://").split(":")
    return host, int(port)


class SlowHeaders:
    """`per_address` connections from each of `sources`, each sending its headers a byte a
    second and never finishing them; one closed by the server is opened again at once."""

    def __init__(self, server: ServerProcess, sources: list[str], per_address: int):
        self.target, self.sources, self.per_address = _address(server), sources, per_address
        self.closed_by_server = 0
        self.most_open = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _open(self, source: str) -> socket.socket | None:
        try:
            s = socket.create_connection(self.target, timeout=5, source_address=(source, 0))
            s.sendall(b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ")
            return s
        except OSError:
            return None

    def _run(self) -> None:
        held = {src: [s for _ in range(self.per_address) if (s := self._open(src))]
                for src in self.sources}
        while not self._stop.wait(0.2):
            for src, socks in held.items():
                readable, _, _ = select.select(socks, [], [], 0)
                for s in readable:  # a 503, or the close: the server let it go
                    self.closed_by_server += 1
                    socks.remove(s)
                    s.close()
                for s in list(socks):
                    try:
                        s.send(b"y")
                    except OSError:
                        socks.remove(s)
                        s.close()
                while len(socks) < self.per_address and (s := self._open(src)) is not None:
                    socks.append(s)
            self.most_open = max(self.most_open, sum(len(v) for v in held.values()))
        for socks in held.values():
            for s in socks:
                s.close()

    def __enter__(self) -> SlowHeaders:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(timeout=30)


def test_slow_headers_from_several_addresses_leave_room_for_others(tmp_path):
    # 5 addresses x 40 connections, each address within its cap, together twice the worker's.
    server = start_server(transport_database(tmp_path), tmp_path / "server.log", workers=1,
                          extra_env={"XRL_MAX_CONNECTIONS": "100",
                                     "XRL_MAX_CONNECTIONS_PER_ADDRESS": "40",
                                     "XRL_HEADER_TIMEOUT_S": "60"})
    try:
        with SlowHeaders(server, ATTACKERS, 40) as attack:
            deadline = time.monotonic() + 60
            while attack.closed_by_server == 0 and time.monotonic() < deadline:
                time.sleep(0.1)  # until the worker is full and lets the first one go
            assert attack.closed_by_server > 0
            statuses = []
            for _ in range(30):  # a new connection each, from 127.0.0.1
                statuses.append(httpx.get(f"{server.url}/healthz", timeout=30).status_code)
            with httpx.Client(base_url=server.url, timeout=30) as kept:  # and one kept open
                statuses += [kept.get("/healthz").status_code for _ in range(30)]
            assert statuses == [200] * 60, statuses
            assert attack.most_open >= 100  # they did hold the worker's connections
    finally:
        stop_server(server)


def test_a_body_that_trickles_in_has_a_total_deadline(tmp_path):
    server = start_server(transport_database(tmp_path), tmp_path / "server.log", workers=1,
                          extra_env={"XRL_BODY_TIMEOUT_S": "3",
                                     "XRL_BODY_IDLE_TIMEOUT_S": "10"})
    slow = socket.create_connection(_address(server))
    stop = threading.Event()

    def dribble() -> None:  # a byte every 0.5 s: never idle for XRL_BODY_IDLE_TIMEOUT_S
        while not stop.wait(0.5) and not select.select([slow], [], [], 0)[0]:
            try:
                slow.send(b" ")
            except OSError:
                return

    try:
        slow.sendall(b"POST /explain HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                     b"Content-Type: application/json\r\nContent-Length: 100000\r\n\r\n{")
        threading.Thread(target=dribble, daemon=True).start()
        slow.settimeout(30)
        answer = b""
        try:
            while chunk := slow.recv(4096):  # the server closes it after its answer
                answer += chunk
        except ConnectionResetError:  # closed with a byte of ours unread
            pass
        assert answer.startswith(b"HTTP/1.1 408"), answer[:300]
        assert b"XRL_BODY_TIMEOUT_S" in answer and b"connection: close" in answer.lower()
        assert httpx.get(f"{server.url}/healthz", timeout=10).status_code == 200
    finally:
        stop.set()
        slow.close()
        stop_server(server)


def test_a_cross_site_upload_is_refused_over_http(tmp_path):
    log = tmp_path / "server.log"
    server = ServerProcess(transport_database(tmp_path), log, workers=1,
                           env={"XRL_AUTO_MIGRATE": "true"})
    try:
        url = server.ready()
        r = httpx.post(f"{url}/v1/agents/nav/versions/network",
                       headers={"Origin": "http://attacker.example",
                                "Sec-Fetch-Site": "cross-site"},
                       data={"architecture": "onnx", "aliases": "production"},
                       files={"model": ("m.onnx", b"\0" * 100_000, "application/octet-stream")},
                       timeout=30)
        assert r.status_code == 403, r.text
        r = httpx.get(f"{url}/healthz", headers={"Host": "attacker.example:8000"}, timeout=10)
        assert r.status_code == 400
        assert httpx.get(f"{url}/v1/agents", timeout=10).json()["count"] == 0
    finally:
        server.stop()


def _answer(s: socket.socket) -> bytes:
    """What the server sends until it closes the connection (or 30 s pass)."""
    s.settimeout(30)
    got = b""
    try:
        while chunk := s.recv(4096):
            got += chunk
    except (ConnectionResetError, TimeoutError):
        pass
    return got


def test_heads_have_a_size_limit_and_an_upgrade_does_not_lift_the_deadline(tmp_path):
    server = start_server(transport_database(tmp_path), tmp_path / "server.log", workers=1,
                          extra_env={"XRL_HEADER_TIMEOUT_S": "2"})
    try:
        head = b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nX-Pad: "
        with socket.create_connection(_address(server)) as s:  # 20 KB of headers: refused
            s.sendall(head + b"a" * 20_000 + b"\r\n\r\n")
            assert _answer(s).startswith(b"HTTP/1.1 431"), "a 20 KB head was not refused"
        with socket.create_connection(_address(server)) as s:  # 10 KB: within the limit
            s.sendall(head + b"a" * 10_000 + b"\r\n\r\n")
            assert _answer(s).startswith(b"HTTP/1.1 200")
        # An Upgrade request is answered as plain HTTP (no WebSockets), and the next request
        # on the connection still has its headers' deadline: trickled, it is closed.
        with socket.create_connection(_address(server)) as s:
            s.sendall(b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: Upgrade\r\n"
                      b"Upgrade: websocket\r\nSec-WebSocket-Version: 13\r\n"
                      b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n")
            s.settimeout(30)
            first = b""
            while b'{"status":"alive"}' not in first:
                chunk = s.recv(4096)
                assert chunk, first
                first += chunk
            assert first.startswith(b"HTTP/1.1 200"), first[:100]
            s.sendall(b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ")
            closed = False
            for _ in range(60):  # a byte every 0.5 s, for up to 30 s
                try:
                    s.sendall(b"y")
                    s.settimeout(0.5)
                    if s.recv(100) == b"":
                        closed = True
                        break
                except TimeoutError:
                    continue
                except OSError:
                    closed = True
                    break
            assert closed, "a trickled head after an Upgrade request was never closed"
        assert httpx.get(f"{server.url}/healthz", timeout=10).status_code == 200
    finally:
        stop_server(server)
