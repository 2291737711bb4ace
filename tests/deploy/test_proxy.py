"""docker-compose.yml's reverse proxy, run for real: Debian's nginx (`apt-get install
nginx-light`; .ci/run installs it) with the committed deploy/nginx.conf, only its two
addresses changed, started with the compose file's own command, in front of a real
`xrl serve` started with the compose file's command and environment.

Clients come from different loopback addresses (127.0.0.2, 127.0.0.3, ...: all of 127/8 is
the loopback device), so the proxy tells them apart, and the service sees each one's address
only through the proxy's X-Forwarded-For. Without nginx the tests are skipped, saying why
(under CI=true they fail: tests/syskit.py).
"""

from __future__ import annotations

import json
import os
import re
import select
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import httpx
import pytest
import yaml
from dbkit import empty_database
from serverkit import free_port
from syskit import need_binary

from service.settings import Settings

ROOT = Path(__file__).resolve().parents[2]
CONF = ROOT / "deploy" / "nginx.conf"
SERVICES = yaml.safe_load((ROOT / "docker-compose.yml").read_text())["services"]
NGINX = os.environ.get("XRL_NGINX", "/usr/sbin/nginx")
KEYS = ("proxy-key-a", "proxy-key-b")
PROXY_WORDS = "the limit of the proxy"  # the proxy's own 413 (deploy/nginx.conf)
TOO_MANY = "too many requests or connections from this address"  # its own 429



@pytest.fixture(scope="module", autouse=True)
def nginx() -> str:
    return need_binary(NGINX, apt="nginx-light")



def directive(name: str, text: str | None = None) -> str:
    """The value of the first `name ...;` in the config (the http block's, for the limits)."""
    m = re.search(rf"^\s*{re.escape(name)}\s+([^;]+);", text or CONF.read_text(), re.M)
    assert m, f"deploy/nginx.conf has no {name}"
    return m.group(1).strip()


def seconds(value: str) -> float:
    assert value.endswith("s"), value
    return float(value[:-1])


def size(value: str) -> int:
    units = {"k": 1024, "m": 1024**2, "g": 1024**3}
    return int(value[:-1]) * units[value[-1].lower()] if value[-1].isalpha() else int(value)


def upstream_address() -> str:
    return str(SERVICES["api"]["networks"]["default"]["ipv4_address"])


def render(listen: int, upstream: int) -> str:
    """The committed config with its two addresses changed, and nothing else."""
    text = CONF.read_text()
    out = text.replace("listen 8000;", f"listen 127.0.0.1:{listen};")
    out = out.replace(f"server {upstream_address()}:8000;", f"server 127.0.0.1:{upstream};")
    assert out.count("127.0.0.1:") == 2, "deploy/nginx.conf's addresses moved"
    return out


@pytest.fixture(scope="module")
def prefix() -> Iterator[Path]:
    """The proxy's prefix: its pid file and buffered bodies. Not under pytest's tmp_path,
    whose parents only their owner may enter: run as root, nginx's workers run as nobody."""
    folder = Path(tempfile.mkdtemp(prefix="xrl-proxy-test-"))
    folder.chmod(0o755)
    yield folder
    shutil.rmtree(folder, ignore_errors=True)


def nginx_command(prefix: Path, conf: Path) -> list[str]:
    """docker-compose.yml's proxy command, with this prefix, config and binary."""
    command = SERVICES["proxy"]["command"]
    swap = {"nginx": NGINX, "/var/cache/nginx/": f"{prefix}/", "/etc/nginx/xrl.conf": str(conf)}
    return [swap.get(part, part) for part in command]


@dataclass
class Running:
    url: str
    port: int
    proc: subprocess.Popen[bytes]
    log: Path

    def output(self) -> str:
        return self.log.read_text(errors="replace")


def stop(running: Running) -> None:
    running.proc.terminate()
    try:
        running.proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        running.proc.kill()
        running.proc.wait()


def start_nginx(prefix: Path, name: str, upstream: int) -> Running:
    folder = prefix / name
    folder.mkdir(mode=0o755)
    port = free_port()
    conf = folder / "nginx.conf"
    conf.write_text(render(port, upstream))
    log = folder / "nginx.log"
    with log.open("wb") as out:
        proc = subprocess.Popen(nginx_command(folder, conf), stdout=out,
                                stderr=subprocess.STDOUT)
    running = Running(f"http://127.0.0.1:{port}", port, proc, log)
    deadline = time.monotonic() + 20
    while True:
        assert proc.poll() is None, running.output()
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return running
        except OSError:
            assert time.monotonic() < deadline, running.output()
            time.sleep(0.05)


@pytest.fixture(scope="module")
def api(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Running]:
    """compose's `api`: its command (on 127.0.0.1, a free port, 2 workers rather than 4) and
    its environment, believing X-Forwarded-For from the proxy's address here, 127.0.0.1; a
    rate limit of one request per caller every 10 s, so each test's callers are its own."""
    folder = tmp_path_factory.mktemp("api")
    url = empty_database(folder)
    port = free_port()
    command = SERVICES["api"]["command"]
    swap = {"0.0.0.0": "127.0.0.1", "8000": str(port), "4": "2"}
    command = [swap.get(part, part) for part in command]
    env = {**os.environ, **{k: str(v) for k, v in SERVICES["api"]["environment"].items()
                            if "${" not in str(v)},
           "XRL_DATABASE_URL": url, "XRL_API_KEYS": ",".join(KEYS),
           "XRL_FORWARDED_ALLOW_IPS": "127.0.0.1", "XRL_RATE_LIMIT_PER_MINUTE": "0.006",
           "XRL_RATE_LIMIT_DIR": str(folder),
           "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    log = folder / "api.log"
    with log.open("wb") as out:
        proc = subprocess.Popen(command, cwd=folder, env=env, stdout=out,
                                stderr=subprocess.STDOUT)
    running = Running(f"http://127.0.0.1:{port}", port, proc, log)
    try:
        deadline = time.monotonic() + 90
        while True:
            assert proc.poll() is None, running.output()
            try:
                if httpx.get(f"{running.url}/readyz", timeout=2).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            assert time.monotonic() < deadline, running.output()
            time.sleep(0.2)
        yield running
    finally:
        stop(running)


@pytest.fixture(scope="module")
def proxy(api: Running, prefix: Path) -> Iterator[Running]:
    running = start_nginx(prefix, "proxy", api.port)
    yield running
    stop(running)


def client_from(address: str) -> httpx.Client:
    return httpx.Client(transport=httpx.HTTPTransport(local_address=address), timeout=10)


def connect_from(address: str, proxy: Running, timeout: float = 15) -> socket.socket:
    return socket.create_connection(("127.0.0.1", proxy.port), timeout=timeout,
                                    source_address=(address, 0))


def access_clients(api: Running, path: str) -> list[str]:
    """The client address of each line of the service's JSON access log for `path`."""
    clients = []
    for line in api.output().splitlines():
        if line.startswith("{"):
            entry = json.loads(line)
            if entry.get("logger") == "xrl.access" and entry.get("path") == path:
                clients.append(entry["client"])
    return clients


def wait_for(condition, timeout: float = 10.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline
        time.sleep(0.1)


def test_the_committed_config_is_valid_as_it_stands(prefix):
    folder = prefix / "as-committed"
    folder.mkdir(mode=0o755)
    command = nginx_command(folder, CONF)
    checked = subprocess.run([*command[:-2], "-t"], capture_output=True, text=True, timeout=30)
    assert checked.returncode == 0, checked.stderr
    assert "test is successful" in checked.stderr
    assert "[warn]" not in checked.stderr, checked.stderr


def test_the_limits_match_the_services_settings():
    defaults = Settings()
    assert size(directive("client_max_body_size")) == defaults.max_body_bytes
    explain = CONF.read_text().split("location /explain {", 1)[1].split("}", 1)[0]
    assert size(directive("client_max_body_size", explain)) == defaults.max_explain_body_bytes
    assert seconds(directive("client_body_timeout")) == defaults.body_idle_timeout_s
    assert seconds(directive("send_timeout")) == defaults.send_timeout_s
    assert seconds(directive("keepalive_timeout")) == defaults.keep_alive_timeout_s
    assert seconds(directive("client_header_timeout")) <= defaults.header_timeout_s
    upstream = CONF.read_text().split("upstream xrl_api {", 1)[1].split("}", 1)[0]
    # A kept upstream connection is let go before the service closes it.
    assert seconds(directive("keepalive_timeout", upstream)) < defaults.keep_alive_timeout_s
    assert directive("proxy_set_header X-Forwarded-For") == "$remote_addr"


def test_requests_pass_and_the_service_sees_the_forwarded_address(api, proxy):
    body = {"name": "behind-proxy", "actions": [{"id": "a", "phrase": "do a"}],
            "goal": "finishing", "observation": {"type": "discrete", "n": 2},
            "r_t": 1.0, "gamma": 0.9}
    with client_from("127.0.0.10") as c:
        assert c.post(f"{proxy.url}/v1/agents", json=body).status_code == 401
        r = c.post(f"{proxy.url}/v1/agents", json=body,
                   headers={"Authorization": f"Bearer {KEYS[0]}"})
        assert r.status_code == 201, r.text
    with client_from("127.0.0.11") as c:
        r = c.get(f"{proxy.url}/v1/agents/behind-proxy")
        assert r.status_code == 200 and r.json()["name"] == "behind-proxy"
    wait_for(lambda: "127.0.0.11" in access_clients(api, "/v1/agents/behind-proxy"))
    assert "127.0.0.1" not in access_clients(api, "/v1/agents")


def test_the_rate_limit_buckets_on_the_forwarded_address(proxy):
    # One request per caller every 10,000 s (longer than any run): a second from 127.0.0.2 is
    # refused by the service, while 127.0.0.3, through the same proxy connection pool, is not.
    url = f"{proxy.url}/v1/agents"
    with client_from("127.0.0.2") as c:
        assert c.get(url).status_code == 200
        limited = c.get(url)
        assert limited.status_code == 429 and "XRL_RATE_LIMIT_PER_MINUTE" in limited.text
        # What a client says of itself is replaced by the proxy: still 127.0.0.2.
        assert c.get(url, headers={"X-Forwarded-For": "127.0.0.99"}).status_code == 429
    with client_from("127.0.0.3") as c:
        assert c.get(url).status_code == 200
    with client_from("127.0.0.4") as c:  # claiming to be the limited one does not make it so
        assert c.get(url, headers={"X-Forwarded-For": "127.0.0.2"}).status_code == 200


def _closed_after(sock: socket.socket, trickle: bytes = b"") -> float:
    """Seconds until the proxy closes `sock`, sending one byte of `trickle` every 0.5 s."""
    start = time.monotonic()
    for i in range(60):
        readable, _, _ = select.select([sock], [], [], 0.5)
        if readable:
            try:
                if sock.recv(65536) == b"":
                    return time.monotonic() - start
            except ConnectionResetError:
                return time.monotonic() - start
            continue
        if i < len(trickle):
            try:
                sock.send(trickle[i:i + 1])
            except OSError:
                return time.monotonic() - start
    return time.monotonic() - start


def test_slow_and_idle_clients_are_cut_off_by_the_proxy(proxy):
    header_timeout = seconds(directive("client_header_timeout"))
    keep_alive = seconds(directive("keepalive_timeout"))
    never_done = connect_from("127.0.0.20", proxy)
    never_done.sendall(b"GET /healthz HTTP/1.1\r\nHost: proxy\r\n")  # no blank line, ever
    trickling = connect_from("127.0.0.21", proxy)
    idle = connect_from("127.0.0.22", proxy)
    idle.sendall(b"GET /healthz HTTP/1.1\r\nHost: proxy\r\n\r\n")
    with ThreadPoolExecutor(3) as pool:
        waits = [pool.submit(_closed_after, never_done),
                 pool.submit(_closed_after, trickling, b"GET /healthz HTTP/1.1\r\nX-Slow: "
                             + b"a" * 100),
                 pool.submit(_closed_after, idle)]
        never, trickled, idled = (w.result(timeout=60) for w in waits)
    for s in (never_done, trickling, idle):
        s.close()
    assert header_timeout - 0.5 <= never <= header_timeout + 3, never
    assert header_timeout - 0.5 <= trickled <= header_timeout + 3, trickled  # bytes don't help
    assert keep_alive - 0.5 <= idled <= keep_alive + 3, idled


def _raw(address: str, proxy: Running, request: bytes) -> bytes:
    """One response, whole, to `request` sent as it is on a new connection."""
    with connect_from(address, proxy, timeout=10) as s:
        s.sendall(request)
        data = b""
        while True:
            head, blank, body = data.partition(b"\r\n\r\n")
            length = re.search(rb"(?im)^content-length:\s*(\d+)", head)
            if blank and length and len(body) >= int(length.group(1)):
                return data
            chunk = s.recv(65536)
            if not chunk:
                return data
            data += chunk


def test_a_body_over_the_limit_is_refused_by_the_proxy(api, proxy):
    limit = size(directive("client_max_body_size"))
    for path, most in (("/v1/agents", limit), ("/explain", Settings().max_explain_body_bytes)):
        # Over the limit: refused on the Content-Length alone, without a byte of the body.
        head = (f"POST {path} HTTP/1.1\r\nHost: proxy\r\nContent-Type: application/json\r\n"
                f"Authorization: Bearer {KEYS[1]}\r\nContent-Length: {most + 1}\r\n\r\n")
        answer = _raw("127.0.0.30", proxy, head.encode())
        assert answer.startswith(b"HTTP/1.1 413"), answer[:200]
        assert PROXY_WORDS in json.loads(answer.split(b"\r\n\r\n", 1)[1])["detail"]
    assert "127.0.0.30" not in access_clients(api, "/v1/agents") + access_clients(api, "/explain")
    # At the limit: the proxy passes it on, and the service takes it (the same limit).
    with client_from("127.0.0.31") as c:
        question = b'{"agent": "no-such-agent", "state": 0}'
        r = c.post(f"{proxy.url}/explain", content=question.ljust(
            Settings().max_explain_body_bytes), headers={"content-type": "application/json"})
        assert r.status_code == 404 and "unknown agent" in r.text, r.text[:300]
        agent = json.dumps({"name": "padded", "actions": [{"id": "a", "phrase": "do a"}],
                            "goal": "finishing", "observation": {"type": "discrete", "n": 2},
                            "r_t": 1.0, "gamma": 0.9}).encode()
        r = c.post(f"{proxy.url}/v1/agents", content=agent.ljust(limit),
                   headers={"content-type": "application/json",
                            "Authorization": f"Bearer {KEYS[1]}"}, timeout=60)
        assert r.status_code == 201, r.text[:300]


def test_connections_beyond_the_per_client_limit_are_refused(proxy):
    limit = int(directive("limit_conn per_client"))
    # Requests whose bodies are still arriving: each one in progress at the proxy.
    slow = (b"POST /v1/agents HTTP/1.1\r\nHost: proxy\r\nContent-Type: application/json\r\n"
            b"Content-Length: 100\r\n\r\n{")
    held = []
    try:
        for _ in range(limit):
            s = connect_from("127.0.0.40", proxy)
            s.sendall(slow)
            held.append(s)
        time.sleep(0.5)  # the proxy has read every one's headers
        answer = _raw("127.0.0.40", proxy, slow)
        assert answer.startswith(b"HTTP/1.1 429"), answer[:200]
        assert TOO_MANY in answer.decode() and b"Retry-After: 1" in answer
        with client_from("127.0.0.41") as other:  # another client is answered meanwhile
            assert other.get(f"{proxy.url}/healthz").status_code == 200
    finally:
        for s in held:
            s.close()
    with client_from("127.0.0.40") as c:  # and the first again, once its requests ended
        wait_for(lambda: c.get(f"{proxy.url}/healthz").status_code == 200)


def test_a_client_past_the_request_rate_gets_429_from_the_proxy(proxy):
    rate = directive("limit_req_zone $binary_remote_addr zone=per_client_rate:10m")
    per_second = float(rate.removeprefix("rate=").removesuffix("r/s"))
    burst = int(re.search(r"burst=(\d+)", directive("limit_req")).group(1))
    n = 3 * burst
    start = time.monotonic()
    # Pipelined on one connection: the proxy answers them one after another, as fast as the
    # service's /healthz allows (never limited by the service itself).
    answer = _read_statuses("127.0.0.50", proxy, b"GET /healthz HTTP/1.1\r\nHost: p\r\n\r\n", n)
    elapsed = time.monotonic() - start
    ok, refused = answer.count(b"HTTP/1.1 200"), answer.count(b"HTTP/1.1 429")
    assert ok + refused == n
    assert burst <= ok <= burst + 1 + per_second * elapsed, (ok, elapsed)
    assert refused and TOO_MANY.encode() in answer
    with client_from("127.0.0.51") as other:
        assert other.get(f"{proxy.url}/healthz").status_code == 200


def _read_statuses(address: str, proxy: Running, request: bytes, n: int) -> bytes:
    with connect_from(address, proxy, timeout=30) as s:
        s.sendall(request * n)
        data = b""
        deadline = time.monotonic() + 30
        while data.count(b"HTTP/1.1 ") < n and time.monotonic() < deadline:
            chunk = s.recv(1 << 16)
            if not chunk:
                break
            data += chunk
        return data


def test_the_service_down_is_a_503_in_the_services_shape(prefix):
    with socket.socket() as s:  # a port that nothing listens on
        s.bind(("127.0.0.1", 0))
        dead = start_nginx(prefix, "dead-upstream", s.getsockname()[1])
        try:
            r = httpx.get(f"{dead.url}/healthz", timeout=10)
        finally:
            stop(dead)
    assert r.status_code == 503 and r.headers["retry-after"] == "5"
    assert r.json() == {"detail": "the service is unavailable; retry shortly"}
