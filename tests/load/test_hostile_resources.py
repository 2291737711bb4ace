"""Issue 12's resource findings against a real `xrl serve`: one unauthenticated client can
exhaust neither a worker's memory nor its connections. The worker's RSS is measured (psutil);
every test is bounded in time, with generous timeouts and no timed assertions."""

from __future__ import annotations

import base64
import io
import re
import socket
import threading
import time
from collections.abc import Iterator

import httpx
import psutil
import pytest
from loadkit import AUTH, fresh_database, start_server, stop_server
from serverkit import ServerProcess

MB = 1024 * 1024


def worker_processes(server: ServerProcess) -> list[psutil.Process]:
    """The processes answering requests: the workers, or the one process with one worker."""
    parent = psutil.Process(server.proc.pid)
    children = [p for p in parent.children(recursive=True) if "python" in p.name().lower()]
    return children or [parent]


class PeakRss:
    """The largest RSS any worker reached while the block ran (sampled every 50 ms)."""

    def __init__(self, server: ServerProcess):
        self.procs = worker_processes(server)
        self.peak = 0
        self._stop = threading.Event()

    def _sample(self) -> None:
        while not self._stop.is_set():
            for p in self.procs:
                try:
                    self.peak = max(self.peak, p.memory_info().rss)
                except psutil.Error:
                    pass
            time.sleep(0.05)

    def __enter__(self) -> PeakRss:
        self.start = max(p.memory_info().rss for p in self.procs)
        self._thread = threading.Thread(target=self._sample, daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()


@pytest.fixture(scope="module")
def one_worker(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ServerProcess]:
    """One server for the module's tests that need no settings of their own (a start is
    seconds of imports): each adds agents of its own names, and asserts on its own requests
    and on memory grown while it ran."""
    tmp_path = tmp_path_factory.mktemp("one-worker")
    s = start_server(fresh_database(tmp_path), tmp_path / "server.log", workers=1,
                     extra_env={"XRL_HEADER_TIMEOUT_S": "2", "XRL_KEEP_ALIVE_TIMEOUT_S": "2",
                                "XRL_MAX_CONNECTIONS_PER_ADDRESS": "50",
                                "XRL_MAX_CONNECTIONS": "200"})
    yield s
    stop_server(s)


def png(shape: tuple[int, int, int]) -> str:
    from PIL import Image

    buf = io.BytesIO()
    Image.new("RGB", (shape[1], shape[0]), (10, 20, 30)).save(buf, "PNG")
    return base64.b64encode(buf.getvalue()).decode()


def image_agent(url: str, shape: tuple[int, int, int]) -> None:
    from xrl_core.agents.networks import MLP, weights_to_bytes

    n = shape[0] * shape[1] * shape[2]
    r = httpx.post(f"{url}/v1/agents", headers=AUTH, timeout=30, json={
        "name": "cam", "goal": "sorting", "actions": [{"id": "a", "phrase": "grab a"},
                                                      {"id": "b", "phrase": "grab b"}],
        "observation": {"type": "box", "shape": list(shape), "dtype": "uint8"},
        "r_t": 1.0, "gamma": 0.9})
    assert r.status_code == 201, r.text
    r = httpx.post(f"{url}/v1/agents/cam/versions/network", headers=AUTH, timeout=60,
                   data={"architecture": "mlp",
                         "spec": f'{{"n_inputs": {n}, "n_actions": 2, "hidden": [8]}}'},
                   files={"weights": ("w", weights_to_bytes(MLP(n, 2, hidden=[8])))})
    assert r.status_code == 201, r.text


def test_big_image_batches_cannot_take_a_workers_memory(one_worker):
    url = one_worker.url
    shape = (32, 32, 3)
    image_agent(url, shape)
    image = png(shape)
    with httpx.Client(timeout=120) as c, PeakRss(one_worker) as rss:
        # 7,000 small PNGs (under 1 MB of body) would take 172 MB decoded: refused unread.
        for _ in range(10):
            r = c.post(f"{url}/explain/batch", json={"agent": "cam", "states": [image] * 7000})
            assert r.status_code == 422 and "XRL_MAX_BATCH_OBSERVATION_BYTES" in r.text
        # Within the bound it is answered, the network in chunks.
        r = c.post(f"{url}/explain/batch", json={"agent": "cam", "states": [image] * 2000})
        assert r.status_code == 200, r.text[:300]
        assert r.json()["count"] == 2000
        # 8 MB of body, more than /explain's limit: 413 before it is parsed.
        r = c.post(f"{url}/explain/batch", json={"agent": "cam", "states": [image] * 60000})
        assert r.status_code == 413
    assert rss.peak < 1024 * MB, rss.peak
    assert rss.peak - rss.start < 400 * MB, (rss.start, rss.peak)


def test_long_names_and_long_action_lists_leave_nothing_behind(one_worker, make_agent):
    url = one_worker.url
    make_agent(url, "nav", 7, ["left", "right", "stay"], [[0.1, 0.2, 0.3]] * 7)
    with httpx.Client(timeout=60) as c:
        c.post(f"{url}/explain", json={"agent": "nav", "state": 0})
        with PeakRss(one_worker) as rss:
            for i in range(100):
                r = c.post(f"{url}/explain", json={"agent": f"{i}" + "a" * 900_000, "state": 0})
                assert r.status_code == 422 and "agent" in r.text
            for _ in range(40):
                r = c.post(f"{url}/explain", json={"agent": "nav", "state": 0,
                                                   "actions": ["left"] * 150_000})
                assert r.status_code == 413
                r = c.post(f"{url}/explain", json={"agent": "nav", "state": 0,
                                                   "actions": ["left"] * 5000})
                assert r.status_code == 422 and "actions" in r.text
            for i in range(200):  # distinct questions: the cache holds each once
                r = c.post(f"{url}/explain", json={"agent": "nav", "state": i % 7,
                                                   "actions": ["left", "right"] * 500,
                                                   "chosen_action": "left"})
                assert r.status_code == 200
        after = worker_processes(one_worker)[0].memory_info().rss
    assert rss.peak < 1024 * MB
    assert after - rss.start < 150 * MB, (rss.start, after)


def _connect(server: ServerProcess, source: str) -> socket.socket:
    host, port = server.url.removeprefix("http://").split(":")
    s = socket.create_connection((host, int(port)), timeout=30, source_address=(source, 0))
    return s


def _closed_within(s: socket.socket, seconds: float) -> bytes | None:
    """What the server sent before closing `s`, or None if it was still open after `seconds`."""
    s.settimeout(seconds)
    got = b""
    try:
        while chunk := s.recv(4096):
            got += chunk
    except TimeoutError:
        return None
    except ConnectionResetError:
        pass
    return got


def _sent_so_far(s: socket.socket) -> bytes:
    """The first bytes (at most 4 KiB) the server has sent on `s` so far, left unread there."""
    try:
        return s.recv(4096, socket.MSG_PEEK | socket.MSG_DONTWAIT)
    except BlockingIOError:
        return b""


def test_slow_and_idle_connections_are_closed_and_others_are_served(one_worker):
    url = one_worker.url
    slow = []
    try:
        for i in range(120):  # more than the 50 an address may hold
            s = _connect(one_worker, "127.0.0.2")
            s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: " + str(i).encode())
            slow.append(s)
        idle = _connect(one_worker, "127.0.0.3")  # says nothing at all
        trickle = _connect(one_worker, "127.0.0.4")
        for _ in range(5):  # everyone else is served meanwhile
            assert httpx.get(f"{url}/healthz", timeout=30).status_code == 200
        refused = [s for s in slow[:120] if (_closed_within(s, 0.5) or b"").startswith(
            b"HTTP/1.1 503")]
        assert len(refused) >= 60, len(refused)  # past the address's cap: 503 and closed

        def dribble() -> None:
            for byte in b"GET /healthz HTTP/1.1\r\nHost: x\r\n":
                try:
                    trickle.send(bytes([byte]))
                except OSError:
                    return
                time.sleep(0.5)

        threading.Thread(target=dribble, daemon=True).start()
        for s in (idle, trickle, *slow[:50]):
            assert _closed_within(s, 20) is not None  # the header timeout (2 s) closed it
        assert httpx.get(f"{url}/healthz", timeout=30).status_code == 200
    finally:
        for s in slow:
            s.close()
    log = one_worker.output()
    assert "Too many open files" not in log
    assert len(log) < 1 * MB


def test_a_flood_of_connections_cannot_use_up_the_descriptors(tmp_path):
    server = start_server(fresh_database(tmp_path), tmp_path / "server.log", workers=1,
                          extra_env={"XRL_MAX_CONNECTIONS": "40",
                                     "XRL_MAX_CONNECTIONS_PER_ADDRESS": "0",
                                     "XRL_HEADER_TIMEOUT_S": "3"})
    held = []
    try:
        for i in range(100):
            held.append(_connect(server, f"127.0.1.{i % 50 + 1}"))
        # Each past the cap closes the one that has waited longest for its headers (503).
        answers = [_closed_within(s, 1.0) for s in held[:60]]
        assert sum(1 for a in answers if a is not None and a.startswith(b"HTTP/1.1 503")) >= 50
        worker = worker_processes(server)[0]
        assert worker.num_fds() < 200
        for s in held[60:]:  # the header timeout frees the slots ...
            assert _closed_within(s, 20) is not None
        assert httpx.get(f"{server.url}/healthz", timeout=30).status_code == 200  # ... for all
    finally:
        for s in held:
            s.close()
        stop_server(server)
    assert "Too many open files" not in server.output()


def test_unauthenticated_uploads_cost_no_parse_and_the_probe_stays_up(one_worker):
    url = one_worker.url
    body = b'{"q_table": [' + b"[0.5, 0.5, 0.5], " * 800_000 + b"[0, 0, 0]]}"  # ~14 MB
    stop = threading.Event()
    codes: list[int] = []

    def attacker() -> None:
        with httpx.Client(timeout=60) as c:
            while not stop.is_set():
                try:
                    codes.append(c.post(f"{url}/v1/agents/nav/versions", content=body,
                                        headers={"content-type": "application/json"}
                                        ).status_code)
                except httpx.HTTPError:
                    codes.append(0)

    t = threading.Thread(target=attacker, daemon=True)
    t.start()
    try:
        probes = [httpx.get(f"{url}/healthz", timeout=30).status_code for _ in range(20)]
    finally:
        stop.set()
        t.join(timeout=120)
    assert probes == [200] * 20
    assert codes and set(codes) <= {401, 429, 0}, set(codes)  # 429: failed keys throttled


def test_clients_that_never_read_their_answers_cannot_fill_a_worker(tmp_path, make_agent):
    server = start_server(fresh_database(tmp_path), tmp_path / "server.log", workers=1,
                          extra_env={"XRL_MAX_ANSWER_BYTES_IN_FLIGHT": str(40 * MB),
                                     "XRL_SEND_TIMEOUT_S": "5"})
    readers: list[socket.socket] = []
    try:
        make_agent(server.url, "nav", 7, ["left", "right", "stay"], [[0.1, 0.2, 0.3]] * 7)
        body = ('{"agent": "nav", "states": [' + ", ".join(str(i % 7) for i in range(10_000))
                + "]}").encode()
        request = (b"POST /explain/batch HTTP/1.1\r\nHost: x\r\nContent-Type: application/json"
                   b"\r\nContent-Length: " + str(len(body)).encode() + b"\r\n\r\n" + body)

        with PeakRss(server) as rss:
            for i in range(30):  # each asks for a ~15 MB answer and never reads it
                s = _connect(server, f"127.0.2.{i + 1}")
                s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
                s.sendall(request)
                readers.append(s)
            # The first two answers (30 MB) take the budget (40 MB): the others are turned
            # away at once, before anything is computed, with a 503 cheap to read (which
            # these readers, reading nothing, still hold unread).
            deadline = time.monotonic() + 60
            while not (away := [a for a in map(_sent_so_far, readers)
                                if a.startswith(b"HTTP/1.1 503")
                                and b"XRL_MAX_ANSWER_BYTES_IN_FLIGHT" in a]):
                assert time.monotonic() < deadline, "no reader was turned away"
                time.sleep(0.05)
            assert b"\r\nretry-after: 1\r\n" in away[0].lower(), away[0]
            # The send timeout (5 s) aborts the connections that take nothing, which gives
            # their answers' memory (and the budget) back.
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                text = httpx.get(f"{server.url}/metrics", timeout=30).text
                aborted = re.search(r'^xrl_connections_refused_total\{reason="send timeout"\} '
                                    r"([\d.]+)", text, re.M)
                if aborted and float(aborted.group(1)) >= 1:
                    break
                time.sleep(1)
            else:
                raise AssertionError("no connection was aborted for not reading")
        assert rss.peak - rss.start < 400 * MB, (rss.start, rss.peak)
        r = httpx.post(f"{server.url}/explain/batch", content=body, timeout=60,
                       headers={"content-type": "application/json"})
        assert r.status_code == 200 and len(r.content) > 5 * MB
    finally:
        for s in readers:
            s.close()
        stop_server(server)
