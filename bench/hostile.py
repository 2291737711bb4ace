"""Hostile traffic against a two-worker `xrl serve`, while 32 legitimate clients ask /explain.

Two runs of the same legitimate load (wrk: 32 clients, each on its own connection and thread,
asking the tabular demo agent about every state in turn): one quiet, one while a mixed attack
runs from other loopback addresses:

- oversized batches: 7,000 camera images in one /explain/batch (172 MB decoded), 100,000
  discrete states in 0.3 MB;
- long names: /explain naming a 900 KB agent, and a 2 MB one;
- slow headers: 300 connections sending their headers a byte a second, 200 saying nothing;
- NUL names: `{"agent": "x\\u0000", ...}` from 4 clients (the query that used to fail every
  request waiting on it, on PostgreSQL);
- unauthenticated writes: 2 MB version uploads with made-up keys;
- hostile ONNX models (issue 24; `onnx_jobs`): uploads of the ConstantOfShape model sized by
  the observation, the Loop whose trip count is the input, six big intermediates, external
  data in sparse indices (each must be a 422), and /explain asking the agent with the
  attack's values (`[5e8, 0, 0, 0]`, `[1e12, 0, 0, 0]`); after the run, long batches on a
  slow (legitimate) model in both workers, then SIGTERM, timed to the server's exit
  (`onnx_sigterm`).

`--case statements` runs the statement flood instead (issue 24, H4), the same two runs: two
clients each send /explain/batch with 9,999 states and a fresh `episode_id` as fast as they
are answered, one without a key (each is a write: 401), one with a key (held to
XRL_MAX_STATEMENTS_PER_KEY_PER_MINUTE: 429 past it). Printed besides: the statements the
flood added to the database.

`--case slow-headers` runs, instead of that mix, issue 24's L7: slow headers from five
loopback addresses (127.0.0.2-127.0.0.6), 500 connections each (within the per-address cap
of 256 per worker), every one trickling its headers a byte a second and opened again as soon
as the server closes it: 2,500 together, more than the two workers may hold (2 x
XRL_MAX_CONNECTIONS), so the legitimate clients' connections arrive at full workers
(`slow_headers_from_many_addresses`).

Printed, for each run: the legitimate clients' success rate (200s over all they sent, socket
errors counted as failures), their p50 and p99 (each request timed by the wrk script) and the
workers' peak RSS; with the attack, what each attack got. Targets: at least 99% of
legitimate requests answered 200, p99 within 3x of the quiet run, no worker above 1 GB, and
the server stopping on SIGTERM within 10 s after the ONNX cases.

    .venv/bin/python bench/hostile.py                              # SQLite
    .venv/bin/python bench/hostile.py --case statements            # the statement flood
    scripts/with-postgres.sh .venv/bin/python bench/hostile.py     # PostgreSQL

Needs `wrk` (Debian: apt-get install wrk). On a loaded machine the p99 is noisy: run it twice.
"""

from __future__ import annotations

import argparse
import base64
import io
import json
import multiprocessing
import os
import re
import secrets
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from pathlib import Path
from typing import Any

import httpx
import psutil
from report import Report, add_docs_flag

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

KEY = "hostile-bench-key"
AUTH = {"Authorization": f"Bearer {KEY}"}
NAV_STATES = 7
LEGIT = [{"agent": "nav", "state": s, "chosen_action": a}
         for s in range(NAV_STATES) for a in ("left", "right", "stay")]
SHAPE = (32, 32, 3)

# One connection per wrk thread (so `sent` is that connection's): every request timed, and
# the answers counted by status.
LUA = """
local ffi = require("ffi")
ffi.cdef[[
typedef struct { long tv_sec; long tv_nsec; } xrl_ts;
int clock_gettime(int clk_id, xrl_ts *tp);
]]
local ts = ffi.new("xrl_ts")
local function now_ms()
  ffi.C.clock_gettime(1, ts)
  return tonumber(ts.tv_sec) * 1e3 + tonumber(ts.tv_nsec) / 1e6
end
local threads = {}
function setup(thread) table.insert(threads, thread) end
latencies = {}
codes = {}
local sent = 0
i = 0
function request()
  i = i % #bodies + 1
  sent = now_ms()
  return wrk.format("POST", nil, {["Content-Type"] = "application/json"}, bodies[i])
end
function response(status, headers, body)
  latencies[#latencies + 1] = now_ms() - sent
  codes[status] = (codes[status] or 0) + 1
end
function done(summary, latency, requests)
  local all, statuses = {}, {}
  for _, t in ipairs(threads) do
    for _, v in ipairs(t:get("latencies")) do all[#all + 1] = v end
    for k, v in pairs(t:get("codes")) do statuses[k] = (statuses[k] or 0) + v end
  end
  table.sort(all)
  local function pct(p) return all[math.max(1, math.ceil(#all * p))] or 0 end
  io.write(string.format("timed n=%d p50=%.3f p99=%.3f\\n", #all, pct(0.5), pct(0.99)))
  for k, v in pairs(statuses) do io.write(string.format("status %d %d\\n", k, v)) end
  local e = summary.errors
  io.write(string.format("socket %d %d %d %d\\n", e.connect, e.read, e.write, e.timeout))
end
"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def png() -> str:
    from PIL import Image

    buf = io.BytesIO()
    Image.new("RGB", (SHAPE[1], SHAPE[0]), (10, 20, 30)).save(buf, "PNG")
    return base64.b64encode(buf.getvalue()).decode()


def start(url: str, log: Path) -> tuple[subprocess.Popen[bytes], str]:
    port = free_port()
    env = {**os.environ, "XRL_DATABASE_URL": url, "XRL_API_KEYS": KEY}
    out = open(log, "wb")  # noqa: SIM115  (the process holds it)
    proc = subprocess.Popen([sys.executable, "-m", "service.cli", "serve", "--port", str(port),
                             "--workers", "2"], cwd=ROOT, env=env, stdout=out,
                            stderr=subprocess.STDOUT)
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        try:
            if httpx.get(f"{base}/readyz", timeout=1).status_code == 200:
                return proc, base
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    proc.kill()
    raise RuntimeError(f"server did not start: {log.read_text()[-2000:]}")


def stop(proc: subprocess.Popen[bytes]) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=40)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def register(base: str) -> None:
    from xrl_core.agents.networks import MLP, weights_to_bytes

    nav = {"name": "nav", "goal": "reaching the table", "r_t": 1.0, "gamma": 0.9,
           "temperature": 0.25, "observation": {"type": "discrete", "n": NAV_STATES},
           "actions": [{"id": a, "phrase": f"move {a}"} for a in ("left", "right", "stay")]}
    with httpx.Client(timeout=120, headers=AUTH) as c:
        assert c.post(f"{base}/v1/agents", json=nav).status_code == 201
        q = [[0.1 * s, 0.2, 0.05 * s] for s in range(NAV_STATES)]
        r = c.post(f"{base}/v1/agents/nav/versions", json={"q_table": q, "aliases": ["production"]})
        assert r.status_code == 201, r.text
        n = SHAPE[0] * SHAPE[1] * SHAPE[2]
        cam = {"name": "cam", "goal": "sorting", "r_t": 1.0, "gamma": 0.9,
               "observation": {"type": "box", "shape": list(SHAPE), "dtype": "uint8"},
               "actions": [{"id": "a", "phrase": "grab a"}, {"id": "b", "phrase": "grab b"}]}
        assert c.post(f"{base}/v1/agents", json=cam).status_code == 201
        r = c.post(f"{base}/v1/agents/cam/versions/network",
                   data={"architecture": "mlp",
                         "spec": json.dumps({"n_inputs": n, "n_actions": 2, "hidden": [8]})},
                   files={"weights": ("w", weights_to_bytes(MLP(n, 2, hidden=[8])))})
        assert r.status_code == 201, r.text


class PeakRss:
    """The largest RSS a worker reached while the block ran (every 100 ms)."""

    def __init__(self, proc: subprocess.Popen[bytes]):
        parent = psutil.Process(proc.pid)
        self.procs = [p for p in parent.children(recursive=True)
                      if "python" in p.name().lower()] or [parent]
        self.peak = 0
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)

    def _sample(self) -> None:
        while not self._done.is_set():
            for p in self.procs:
                try:
                    self.peak = max(self.peak, p.memory_info().rss)
                except psutil.Error:
                    pass
            time.sleep(0.1)

    def __enter__(self) -> PeakRss:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._done.set()
        self._thread.join()


def wrk(base: str, seconds: int, tmp: Path) -> dict[str, Any]:
    script = tmp / "legit.lua"
    bodies = ", ".join(json.dumps(json.dumps(b)) for b in LEGIT)
    script.write_text(f"bodies = {{{bodies}}}\n{LUA}")
    out = subprocess.run(["wrk", "-t32", "-c32", f"-d{seconds}s", "--timeout", "10s", "-s",
                          str(script), f"{base}/explain"], capture_output=True, text=True,
                         check=True).stdout
    timed = dict(re.findall(r"(p\d+)=([\d.]+)", re.search(r"^timed .*$", out, re.M).group()))
    statuses = {int(k): int(v) for k, v in re.findall(r"^status (\d+) (\d+)$", out, re.M)}
    sock = [int(x) for x in re.search(r"^socket (\d+) (\d+) (\d+) (\d+)$", out, re.M).groups()]
    answered = sum(statuses.values())
    sent = answered + sock[0] + sock[1] + sock[3]  # connect, read, timeout errors: not answered
    return {"sent": sent, "ok": statuses.get(200, 0), "statuses": statuses,
            "socket_errors": sock, "p50": float(timed["p50"]), "p99": float(timed["p99"]),
            "success": statuses.get(200, 0) / sent if sent else 0.0}


# --- the attack: each kind in its threads, from its own loopback address ------------------

def _post_loop(base: str, source: str, stop_at: float, counts: Counter, kind: str,
               make: Any) -> None:
    transport = httpx.HTTPTransport(local_address=source)
    with httpx.Client(transport=transport, timeout=30) as c:
        while time.monotonic() < stop_at:
            try:
                path, kwargs = make()
                counts[f"{kind} {c.post(f'{base}{path}', **kwargs).status_code}"] += 1
            except httpx.HTTPError:
                counts[f"{kind} error"] += 1


def _slow_loop(base: str, source: str, stop_at: float, counts: Counter, n: int,
               trickle: bool) -> None:
    host, port = base.removeprefix("http://").split(":")
    kind = "slow headers" if trickle else "idle connections"
    conns: list[socket.socket] = []
    line = b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: " + b"y" * 10_000
    sent: dict[int, int] = {}
    while time.monotonic() < stop_at:
        while len(conns) < n:
            try:
                s = socket.create_connection((host, int(port)), timeout=5,
                                             source_address=(source, 0))
                s.setblocking(False)
                conns.append(s)
                sent[s.fileno()] = 0
                counts[f"{kind} opened"] += 1
            except OSError:
                counts[f"{kind} refused at connect"] += 1
                break
        alive = []
        for s in conns:
            try:
                if s.recv(4096) == b"":
                    raise ConnectionResetError
                counts[f"{kind} answered and closed"] += 1  # the 503 past the cap
                s.close()
                continue
            except BlockingIOError:
                pass
            except OSError:
                counts[f"{kind} closed by the server"] += 1
                s.close()
                continue
            if trickle:
                i = sent.get(s.fileno(), 0)
                try:
                    s.send(line[i % len(line):i % len(line) + 1])
                    sent[s.fileno()] = i + 1
                except OSError:
                    s.close()
                    continue
            alive.append(s)
        conns = alive
        time.sleep(1.0)
    for s in conns:
        s.close()


def attack(base: str, seconds: float, out: Any) -> None:
    """Every attack at once for `seconds`; puts the counts of what each got on `out`."""
    stop_at = time.monotonic() + seconds
    counts: Counter = Counter()
    image = png()

    def encoded(obj: Any) -> dict[str, Any]:  # once: the attacker's own CPU is the server's
        return {"content": json.dumps(obj).encode(),
                "headers": {"content-type": "application/json"}}

    big_images = encoded({"agent": "cam", "states": [image] * 7000})
    many_states = encoded({"agent": "nav", "states": [0] * 100_000})
    name_900k = encoded({"agent": "a" * 900_000, "state": 0})
    name_2m = encoded({"agent": "a" * 2_000_000, "state": 0})
    upload = json.dumps({"q_table": [[0.5, 0.5, 0.5]] * 130_000}).encode()
    jobs: list[tuple[Any, tuple[Any, ...]]] = [
        (_post_loop, ("127.0.0.2", "oversized batch", lambda: (
            "/explain/batch", big_images))),
        (_post_loop, ("127.0.0.2", "oversized batch", lambda: (
            "/explain/batch", many_states))),
        (_post_loop, ("127.0.0.3", "long name", lambda: (
            "/explain", name_900k))),
        (_post_loop, ("127.0.0.3", "long name", lambda: (
            "/explain", name_2m))),
        (_slow_loop, ("127.0.0.4", 300, True)),
        (_slow_loop, ("127.0.0.5", 200, False)),
        *onnx_jobs(),
        *[(_post_loop, ("127.0.0.6", "NUL name", lambda: (
            "/explain", {"content": b'{"agent": "x\\u0000", "state": 0}',
                         "headers": {"content-type": "application/json"}})))
          for _ in range(4)],
        (_post_loop, ("127.0.0.7", "unauthenticated upload", lambda: (
            "/v1/agents/nav/versions", {"content": upload, "headers": {
                "content-type": "application/json",
                "authorization": f"Bearer {secrets.token_hex(16)}"}}))),
    ]
    threads = [threading.Thread(target=fn, args=(base, args[0], stop_at, counts, *args[1:]),
                                daemon=True) for fn, args in jobs]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=seconds + 60)
    out.put(dict(counts))


# --- issue 24: hostile ONNX models ------------------------------------------------------------

VEC = {"name": "vec", "goal": "balancing the pole", "r_t": 1.0, "gamma": 0.9,
       "actions": [{"id": "left", "phrase": "push left"},
                   {"id": "right", "phrase": "push right"}],
       "observation": {"type": "box", "shape": [4], "dtype": "float32"}}
SLOW_ROWS = 2000
"""Observations of each long batch before SIGTERM: the slow model's pass on them outlasts the
run deadline (XRL_NETWORK_RUN_TIMEOUT_S, 10 s by default)."""


def _onnx_models() -> Any:
    """The hostile models' builders (tests/service/hostile_onnx_models.py, the tests' own)."""
    sys.path.insert(0, str(ROOT / "tests" / "service"))
    import hostile_onnx_models

    return hostile_onnx_models


def hostile_onnx_uploads() -> dict[str, bytes]:
    hm = _onnx_models()
    return {"ConstantOfShape": hm.constant_of_shape_from_input(),
            "Loop": hm.loop_trip_count_from_input(),
            "six big intermediates": hm.many_big_intermediates(6, 49_000_000),
            "external sparse indices": hm.sparse_indices_reader(".env", 2)}


def register_onnx(base: str) -> dict[str, int]:
    """The agent `vec` with two legitimate versions (the linear model, and the slow one under
    the alias `slow`); each hostile model uploaded once: their statuses."""
    hm = _onnx_models()
    import onnx_models

    got = {}
    with httpx.Client(timeout=120, headers=AUTH) as c:
        assert c.post(f"{base}/v1/agents", json=VEC).status_code == 201
        for name, data, aliases in (("linear", onnx_models.linear(), "production"),
                                    ("slow", hm.slow(layers=300), "slow")):
            r = c.post(f"{base}/v1/agents/vec/versions/network",
                       data={"architecture": "onnx", "aliases": aliases},
                       files={"model": (f"{name}.onnx", data, "application/octet-stream")})
            assert r.status_code == 201, r.text
        for name, data in hostile_onnx_uploads().items():
            r = c.post(f"{base}/v1/agents/vec/versions/network", data={"architecture": "onnx"},
                       files={"model": ("m.onnx", data, "application/octet-stream")})
            got[name] = r.status_code
    return got


def onnx_jobs() -> list[tuple[Any, tuple[Any, ...]]]:
    """The attack's ONNX part, from 127.0.0.8: the hostile uploads (with a valid key) and the
    asks with the attack's values."""
    models = list(hostile_onnx_uploads().items())
    turn = iter(range(10**9))

    def hostile_upload() -> tuple[str, dict[str, Any]]:
        name, data = models[next(turn) % len(models)]
        return "/v1/agents/vec/versions/network", {
            "data": {"architecture": "onnx"}, "headers": AUTH,
            "files": {"model": (f"{name}.onnx", data, "application/octet-stream")}}

    return [
        (_post_loop, ("127.0.0.8", "onnx hostile upload", hostile_upload)),
        *[(_post_loop, ("127.0.0.8", f"onnx ask {x:g}", lambda x=x: (
            "/explain", {"json": {"agent": "vec", "state": [x, 0.0, 0.0, 0.0]}})))
          for x in (5e8, 1e12)],
    ]


def onnx_sigterm(proc: subprocess.Popen[bytes], base: str) -> dict[str, Any]:
    """The Loop model's attack asked again, long batches on the slow model sent to both
    workers (each a pass of many seconds), then SIGTERM: the seconds until the server
    exited, and what the batches got."""
    statuses: Counter = Counter()
    r = httpx.post(f"{base}/explain", json={"agent": "vec", "state": [1e12, 0, 0, 0]},
                   timeout=30)
    statuses[f"loop ask {r.status_code}"] += 1

    def batch(source: str) -> None:
        transport = httpx.HTTPTransport(local_address=source)
        try:
            with httpx.Client(transport=transport, timeout=120) as c:
                r = c.post(f"{base}/explain/batch", json={
                    "agent": "vec", "alias": "slow", "states": [[0.5, -0.5, 0.25, 1.0]] *
                    SLOW_ROWS})
                statuses[f"long batch {r.status_code}"] += 1
        except httpx.HTTPError:
            statuses["long batch connection closed"] += 1

    # The slow model loaded in both workers first (a new connection each: the kernel spreads
    # them), so that SIGTERM finds passes running rather than a session being built.
    for i in range(8):
        transport = httpx.HTTPTransport(local_address=f"127.0.0.{9 + i % 6}")
        with httpx.Client(transport=transport, timeout=120) as c:
            r = c.post(f"{base}/explain", json={"agent": "vec", "alias": "slow",
                                                "state": [0.5, -0.5, 0.25, 1.0]})
            statuses[f"slow ask {r.status_code}"] += 1
    threads = [threading.Thread(target=batch, args=(f"127.0.0.{9 + i}",), daemon=True)
               for i in range(6)]  # several addresses: both workers get some
    for t in threads:
        t.start()
    time.sleep(3)  # the passes under way
    start = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(timeout=60)
        stopped = time.monotonic() - start
    except subprocess.TimeoutExpired:
        stopped = float("inf")
    for t in threads:
        t.join(timeout=30)
    return {"sigterm_s": stopped, "statuses": dict(statuses)}


# --- the statement flood (issue 24, H4): writes of statements, with a key and without -------

FLOOD_STATES = 9_999


def statement_flood(base: str, seconds: float, out: Any) -> None:
    """Two clients, one without a key and one with KEY, each sending /explain/batch with
    FLOOD_STATES states and a fresh episode_id, back to back, for `seconds`; puts the counts
    of what each got on `out`."""
    stop_at = time.monotonic() + seconds
    counts: Counter = Counter()
    # Encoded once, the fresh episode id put in each time: the attacker's own CPU is the
    # server's on one machine.
    head = json.dumps({"agent": "nav", "states": [s % NAV_STATES for s in range(FLOOD_STATES)],
                       "episode_id": ""}).encode()[:-2]

    def flood(headers: dict[str, str]) -> Any:
        def make() -> tuple[str, dict[str, Any]]:
            body = head + secrets.token_hex(8).encode() + b'"}'
            return "/explain/batch", {"content": body, "headers": {
                "content-type": "application/json", **headers}}
        return make

    jobs = [("127.0.0.8", "statements without a key", flood({})),
            ("127.0.0.9", "statements with a key", flood(AUTH))]
    threads = [threading.Thread(target=_post_loop, args=(base, source, stop_at, counts, kind,
                                                         make), daemon=True)
               for source, kind, make in jobs]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=seconds + 60)
    out.put(dict(counts))


# --- issue 24, L7: slow headers from several addresses at once -----------------------------

SLOW_SOURCES = [f"127.0.0.{i}" for i in range(2, 7)]


def slow_headers_from_many_addresses(base: str, seconds: float, out: Any,
                                     per_address: int = 500) -> None:
    """`per_address` slow-header connections from each of SLOW_SOURCES for `seconds`, each
    opened again when the server lets it go; puts the counts of what they got on `out`."""
    stop_at = time.monotonic() + seconds
    counts: Counter = Counter()
    threads = [threading.Thread(target=_slow_loop, args=(base, source, stop_at, counts,
                                                          per_address, True), daemon=True)
               for source in SLOW_SOURCES]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=seconds + 60)
    out.put(dict(counts))


def statement_rows(url: str) -> int:
    import sqlalchemy as sa

    engine = sa.create_engine(url)
    try:
        with engine.connect() as conn:
            return int(conn.execute(sa.text("SELECT count(*) FROM statements")).scalar_one())
    finally:
        engine.dispose()


CASES = {"mixed": attack, "statements": statement_flood,
         "slow-headers": slow_headers_from_many_addresses}
"""What --case runs in the attacked run."""


def run(url: str, seconds: int, tmp: Path, label: str,
        hostile: Any = None) -> list[dict[str, Any]]:
    """The quiet run and the run under `hostile(base, seconds, queue)` (default: `attack`)."""
    hostile = hostile or attack
    rows = []
    for attacked in (False, True):
        from service import db

        db.upgrade(url)
        db.downgrade(url, "base")
        db.upgrade(url)
        proc, base = start(url, tmp / f"server-{int(attacked)}.log")
        try:
            register(base)
            mixed = hostile is attack
            onnx_uploads = register_onnx(base) if mixed else {}
            httpx.post(f"{base}/explain", json=LEGIT[0], timeout=30)
            result: dict[str, Any] = {}
            with PeakRss(proc) as rss:
                if attacked:
                    queue: Any = multiprocessing.get_context("spawn").Queue()
                    attacker = multiprocessing.get_context("spawn").Process(
                        target=hostile, args=(base, seconds + 4, queue))
                    attacker.start()
                    time.sleep(3)  # the attack under way before the clients start
                result = wrk(base, seconds, tmp)
                if attacked:
                    result["attack"] = queue.get(timeout=seconds + 120)
                    attacker.join(timeout=60)
                    if mixed:
                        result["onnx"] = {"uploads": onnx_uploads,
                                          **onnx_sigterm(proc, base)}
            result["peak_rss_mb"] = rss.peak / 2**20
            log = (tmp / f"server-{int(attacked)}.log").read_text(errors="replace")
            result["log_kb"] = len(log) / 1024
            result["tracebacks"] = log.count("Traceback")
            result["statements"] = statement_rows(url)
        finally:
            stop(proc)
        result["run"] = f"{label}, {'attack' if attacked else 'quiet'}"
        rows.append(result)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=int, default=20)
    parser.add_argument("--database-url", default=os.environ.get("XRL_TEST_DATABASE_URL"))
    add_docs_flag(parser)
    parser.add_argument("--case", choices=sorted(CASES), default="mixed",
                        help="the mixed attack (with the ONNX cases), the statement flood, or "
                             "slow headers from 5 addresses")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="xrl-hostile-"))
    url = args.database_url or f"sqlite:///{tmp / 'xrl.db'}"
    label = "PostgreSQL" if url.startswith("postgresql") else "SQLite"
    # One section per database and case: each is run separately (see the module's docstring).
    flood = args.case == "statements"
    report = Report(f"hostile-{label.lower()}{'' if args.case == 'mixed' else '-' + args.case}",
                    f"Hostile traffic, {label} (`bench/hostile.py --case {args.case}`)",
                    docs=args.docs)
    report.note(f"load average {' '.join(f'{x:.1f}' for x in os.getloadavg())} on "
                f"{os.cpu_count()} CPUs; {label}, 2 workers, 32 legitimate clients, "
                f"{args.seconds} s a run")
    quiet, hostile = run(url, args.seconds, tmp, label, CASES[args.case])
    report.table("run", "legitimate requests", "answered 200", "p50 ms", "p99 ms",
                 "workers' peak RSS")
    for r in (quiet, hostile):
        report.row(r["run"], r["sent"], f"{100 * r['success']:.2f}%", f"{r['p50']:.1f}",
                   f"{r['p99']:.1f}", f"{r['peak_rss_mb']:.0f} MB")
    others = {k: v for k, v in hostile["statuses"].items() if k != 200}
    report.note(f"legitimate answers other than 200 under attack: {others or 'none'}; socket "
                f"errors (connect, read, write, timeout): {hostile['socket_errors']}")
    report.note("the attack got: " + ", ".join(f"{k}: {v}" for k, v in sorted(
        hostile["attack"].items())))
    report.note(f"server log under attack: {hostile['log_kb']:.0f} KB, {hostile['tracebacks']} "
                "tracebacks")
    ratio = hostile["p99"] / quiet["p99"] if quiet["p99"] else float("inf")
    met = (hostile["success"] >= 0.99 and ratio <= 3.0
           and max(quiet["peak_rss_mb"], hostile["peak_rss_mb"]) < 1024)
    if flood:
        report.note(f"statements in the database after the flood: {hostile['statements']} (cap: "
                    "XRL_MAX_STATEMENTS_PER_KEY_PER_MINUTE a minute for the key, none without "
                    "one)")
    if args.case != "mixed":  # the ONNX cases and SIGTERM run with the mixed attack only
        report.note(f"targets (>= 99% answered 200, p99 within 3x of quiet, no worker above "
                    f"1 GB): {hostile['success']:.2%}, p99 x{ratio:.2f}, "
                    f"{hostile['peak_rss_mb']:.0f} MB: {'met' if met else 'NOT met'}")
        report.save()
        return
    onnx = hostile["onnx"]
    report.note("hostile ONNX uploads (each must be 422): " + ", ".join(
        f"{k} {v}" for k, v in onnx["uploads"].items()))
    report.note(f"SIGTERM after the ONNX cases, with long passes in both workers: stopped in "
                f"{onnx['sigterm_s']:.1f} s; " + ", ".join(
                    f"{k}: {v}" for k, v in sorted(onnx["statuses"].items())))
    met = met and onnx["sigterm_s"] <= 10 and set(onnx["uploads"].values()) == {422}
    report.note(f"targets (>= 99% answered 200, p99 within 3x of quiet, no worker above 1 GB, "
                f"SIGTERM within 10 s, hostile models refused): {hostile['success']:.2%}, p99 "
                f"x{ratio:.2f}, {hostile['peak_rss_mb']:.0f} MB, {onnx['sigterm_s']:.1f} s: "
                f"{'met' if met else 'NOT met'}")
    report.save()


if __name__ == "__main__":
    main()
