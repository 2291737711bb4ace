"""HTTP load on POST /explain from a separate process (wrk), next to a same-run ceiling.

The server runs with several workers as `xrl serve` runs them (service.runtime.serving: a socket per
worker); the ceiling is an endpoint of the same server that returns a fixed body of the same
size as the real answer (bench/load_server.py). Both are driven by `wrk` with the same
connections and duration, one after the other. Targets: /explain reaches at least 70%
of the ceiling's throughput, and its p99 stays under 20 ms at 32 concurrent clients; with an
`episode_id` (a statement committed before each answer), at least 60% of /explain's own
throughput without one (its row's ratio is taken against /explain's), p99 under 20 ms.

Each client is a connection on its own wrk thread that sends its next request when it has the
answer to the last, as a robot does. Two tails are printed: the p99 (and p99.9) of what the
clients waited, request by request, timed by the wrk script; and wrk's own p99, which corrects
for coordinated omission (it adds the requests that a client sending at a fixed rate would
have sent during a slow one) and so charges every pause of the machine to the tail. The pause
probe run first says how often this machine pauses (see pauses()).

    .venv/bin/python bench/http_load.py                              # SQLite
    scripts/with-postgres.sh .venv/bin/python bench/http_load.py     # and PostgreSQL

Needs `wrk` (Debian: apt-get install wrk).
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import io
import json
import os
import re
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
from report import Report, add_docs_flag

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from service import db  # noqa: E402
from service.app import create_app  # noqa: E402
from service.demo import register_navigation, register_sorting  # noqa: E402
from service.settings import Settings  # noqa: E402

AGENT = "navigation-stochastic"
# wrk cycles through every room and chosen action, as a fleet of robots would ask.
BODIES = [{"agent": AGENT, "state": f"room {s}", "chosen_action": a}
          for s in range(5) for a in ("left", "right", "stay")]
# The same questions with an episode id (no step: each is a new statement), so that every
# answer waits for its statement's commit (issue 15's target: at least 60% of /explain's
# throughput without one, p99 under 20 ms).
EPISODE_BODIES = [{**b, "episode_id": f"robot-{i}"} for i, b in enumerate(BODIES)]
SORTING = "sorting"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def camera_bodies(n: int) -> list[dict]:
    """/explain questions about the sorting DQN, each a 64x64 camera image of the sorting task
    (a reset with its own seed) as a base64 PNG, as a robot's camera sends it."""
    import gymnasium as gym
    from PIL import Image

    import xrl_core.envs  # noqa: F401  (registers the environments)

    env = gym.make("xrl/ObjectSorting-v0")
    bodies = []
    for seed in range(n):
        obs, _ = env.reset(seed=seed)
        buf = io.BytesIO()
        Image.fromarray(obs).save(buf, format="PNG")
        bodies.append({"agent": SORTING, "state": base64.b64encode(buf.getvalue()).decode()})
    env.close()
    return bodies


def prepare(url: str, tmp: Path, camera: list[dict]) -> dict[str, Path]:
    """A fresh database with the tabular demo agent and the sorting DQN; for each, a real
    /explain answer saved for its ceiling."""
    db.upgrade(url)
    db.downgrade(url, "base")
    db.upgrade(url)
    from fastapi.testclient import TestClient

    app = create_app(Settings(database_url=url))
    fixed = {}
    with TestClient(app) as client:
        with app.state.sessions() as session:
            register_navigation(session, AGENT, 0.1)
            register_sorting(session)
        for name, body in (("tabular", BODIES[0]), ("sorting", camera[0])):
            answer = client.post("/explain", json=body)
            assert answer.status_code == 200, answer.text
            fixed[name] = tmp / f"fixed-{name}.json"
            fixed[name].write_bytes(answer.content)
    return fixed


# Times every request, for a wrk run with one connection per thread: wrk calls request() just
# before it writes a request on the thread's connection, and response() once its answer is in.
# done() gathers the threads' latencies (LuaJIT's ffi reads the monotonic clock) and prints
# their percentiles: what each of the clients waited, before wrk's correction (see pauses()).
TIMING_LUA = """
local ffi = require("ffi")
ffi.cdef[[
typedef struct { long tv_sec; long tv_nsec; } xrl_timespec;
int clock_gettime(int clk_id, xrl_timespec *tp);
]]
local ts = ffi.new("xrl_timespec")
local function now_ms()
  ffi.C.clock_gettime(1, ts)  -- CLOCK_MONOTONIC
  return tonumber(ts.tv_sec) * 1e3 + tonumber(ts.tv_nsec) / 1e6
end
local threads = {}
function setup(thread) table.insert(threads, thread) end
latencies = {}
local sent = 0
i = 0
function request()
  i = i % #bodies + 1
  sent = now_ms()
  return wrk.format("POST", nil, {["Content-Type"] = "application/json"}, bodies[i])
end
function response(status, headers, body) latencies[#latencies + 1] = now_ms() - sent end
function done(summary, latency, requests)
  local all = {}
  for _, t in ipairs(threads) do
    for _, v in ipairs(t:get("latencies")) do all[#all + 1] = v end
  end
  table.sort(all)
  if #all == 0 then  -- no answer came back in time (a warm-up while a worker loads torch)
    io.write("per-request n=0 p50=0 p99=0 p999=0\\n")
    return
  end
  local function pct(p) return all[math.max(1, math.ceil(#all * p))] end
  io.write(string.format("per-request n=%d p50=%.3f p99=%.3f p999=%.3f\\n",
                         #all, pct(0.5), pct(0.99), pct(0.999)))
end
"""


def wrk(url: str, connections: int, duration: int, tmp: Path,
        bodies: list[dict] | None) -> dict:
    """A wrk run of `connections` clients, each on its own wrk thread and cycling through
    `bodies` (None: GET requests): throughput, the per-request latency percentiles (ms) and
    wrk's own p99, corrected for coordinated omission."""
    script = tmp / "post.lua"
    if bodies is None:  # GET, no body
        script.write_text(TIMING_LUA.replace(
            'wrk.format("POST", nil, {["Content-Type"] = "application/json"}, bodies[i])',
            'wrk.format("GET", nil, {})').replace("i = i % #bodies + 1", ""))
    else:
        lua_bodies = ", ".join(json.dumps(json.dumps(b)) for b in bodies)
        script.write_text(f"bodies = {{{lua_bodies}}}\n{TIMING_LUA}")
    out = subprocess.run(["wrk", f"-t{connections}", f"-c{connections}", f"-d{duration}s",
                          "--latency", "-s", str(script), url],
                         capture_output=True, text=True, check=True).stdout
    rps = float(re.search(r"Requests/sec:\s+([\d.]+)", out).group(1))
    m = re.search(r"^\s+99%\s+([\d.]+)(us|ms|s)\s*$", out, re.M)
    value, unit = float(m.group(1)), m.group(2)
    corrected = value / 1000 if unit == "us" else value * 1000 if unit == "s" else value
    timed = dict(re.findall(r"(p\d+)=([\d.]+)", re.search(r"^per-request .*$", out, re.M).group()))
    errors = re.search(r"Non-2xx or 3xx responses: (\d+)", out)
    return {"rps": rps, **{k: float(v) for k, v in timed.items()}, "wrk_p99": corrected,
            "non_2xx": int(errors.group(1)) if errors else 0}


@contextlib.contextmanager
def serve(url: str, fixed: dict[str, Path], workers: int, cache_size: int,
          network_batch: int, access_log: bool = True, *, tree: Path = ROOT,
          factory: str = "load_server:create", env: dict[str, str] | None = None,
          one_socket: bool = False) -> Iterator[str]:
    """A server for the duration of the block; its base URL. Its log and its workers' shared
    files go to a temporary folder, removed once it stopped; when it does not start, the
    folder is kept and the log's path printed. `tree`: whose code it runs (this checkout, or
    the previous commit's, see `previous_commit`); `factory`: the app (load_server's `create`,
    the service with its ceilings, or `bare`); `env`: more settings; `one_socket`: uvicorn's
    own workers on one socket (service.runtime.serving)."""
    port = free_port()
    folder = Path(tempfile.mkdtemp(prefix="xrl-bench-server-"))
    env = {**os.environ, "XRL_DATABASE_URL": url, "XRL_EXPLAIN_CACHE_SIZE": str(cache_size),
           "XRL_NETWORK_BATCH_SIZE": str(network_batch), "XRL_RATE_LIMIT_DIR": str(folder),
           "XRL_BENCH_FIXED_BODY": str(fixed["tabular"]),
           "XRL_BENCH_FIXED_SORTING_BODY": str(fixed["sorting"]),
           "XRL_ACCESS_LOG": str(access_log).lower(), **(env or {})}
    if tree != ROOT:  # its own code first (and what its tree puts beside it, see below)
        env["PYTHONPATH"] = os.pathsep.join([str(tree), str(tree.parent / (tree.name + "-shim"))])
    # As `xrl serve --workers N` runs the service (service.runtime.serving, with the settings'
    # log format and access log: a line per request), with an app factory that adds the
    # ceilings. The logs go to a file, as a service's logs go to a file or a journal.
    launch = ("import sys; from service.runtime.serving import serve; "
              "from service.settings import get_settings; s = get_settings(); "
              f"sys.exit(serve({factory!r}, '127.0.0.1', {port}, {workers}, "
              f"s.log_format, access_log=s.access_log, app_dir={str(tree / 'bench')!r}, "
              f"shared_dir=s.rate_limit_dir{', one_socket=True' if one_socket else ''}))")
    log = folder / "server.log"
    with log.open("w") as out:
        server = subprocess.Popen([sys.executable, "-c", launch], cwd=tree, env=env,
                                  stderr=out)
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 60
    while not ready(base):
        if server.poll() is not None or time.monotonic() > deadline:
            server.kill()
            server.wait()
            sys.exit(f"the server did not start; its log: {log}")
        time.sleep(0.2)
    try:
        yield base
    finally:
        server.terminate()
        server.wait(timeout=30)
    shutil.rmtree(folder, ignore_errors=True)


def ready(base: str) -> bool:
    try:
        return httpx.get(f"{base}/readyz", timeout=1).status_code == 200
    except httpx.HTTPError:
        return False


def pauses(seconds: float) -> tuple[int, float, float]:
    """How this machine stops a process that is running: over `seconds` of a busy loop, the
    gaps over 20 ms between two readings of the clock, the share of the time spent in gaps over
    1 ms, and the longest gap (seconds). Run before the load, on an idle machine.

    wrk corrects its percentiles for coordinated omission: a request that took 50 ms while it
    expected one every 0.25 ms is also counted as the 200 requests that a client sending at
    that rate would have waited behind it. So when the host takes the CPUs away for more than
    1% of the time in pauses over 20 ms, no endpoint can show a p99 under 20 ms here."""
    clock = time.perf_counter
    over_20, paused, longest = 0, 0.0, 0.0
    last = start = clock()
    while last < start + seconds:
        now = clock()
        gap, last = now - last, now
        if gap > 0.001:
            paused += gap
            over_20 += gap > 0.02
            longest = max(longest, gap)
    return over_20, paused / (last - start), longest


def run(name: str, url: str, args: argparse.Namespace, camera: list[dict],
        report: Report) -> None:
    tmp = Path(tempfile.mkdtemp())
    fixed = prepare(url, tmp, camera)
    results = {}
    # Each endpoint with the questions it is asked, and the ceiling its ratio is taken against.
    # The tabular ceiling and /explain as served (answer cache on), the sorting DQN's (an image
    # is never cached, and the images waiting together share a forward pass), then a server
    # that computes every tabular answer afresh (XRL_EXPLAIN_CACHE_SIZE=0) and answers each
    # image alone (XRL_NETWORK_BATCH_SIZE=1).
    served = (("ceiling", "/bench/fixed", BODIES, "ceiling"),
              ("explain", "/explain", BODIES, "ceiling"),
              ("explain, with episode_id", "/explain", EPISODE_BODIES, "explain"),
              ("ceiling, camera images", "/bench/fixed-sorting", camera,
               "ceiling, camera images"),
              ("explain, sorting DQN", "/explain", camera, "ceiling, camera images"))
    uncached = (("explain, no answer cache", "/explain", BODIES, "ceiling"),
                ("sorting DQN, no batching", "/explain", camera, "ceiling, camera images"))
    ceilings = {}
    batched = None
    for cache_size, network_batch, runs in ((10_000, 32, served), (0, 1, uncached)):
        with serve(url, fixed, args.workers, cache_size, network_batch) as base:
            for bodies in (BODIES, camera):  # warm every worker
                wrk(f"{base}/explain", args.connections, 2, tmp, bodies)
            # Alternate the endpoints round by round and keep the median of each: this
            # machine's speed drifts from one run to the next.
            rounds: dict[str, list[dict]] = {label: [] for label, *_ in runs}
            for _ in range(args.rounds):
                for label, path, bodies, _ceiling in runs:
                    rounds[label].append(wrk(f"{base}{path}", args.connections,
                                             args.duration, tmp, bodies))
            for label, rs in rounds.items():
                results[label] = {k: statistics.median(r[k] for r in rs) for k in rs[0]}
            if runs is served:  # the warm-up's images count too: the same load
                batched = network_batches(base)
        ceilings.update({label: ceiling for label, _path, _bodies, ceiling in runs})
    # A table per database: on SQLite the peer's table follows.
    report.table("database", "endpoint", "req/s", "p50 ms", "p99 ms", "p99.9 ms", "wrk p99 ms",
                 "of its ceiling", "non-2xx", right_from=2)
    for label, r in results.items():
        ratio = r["rps"] / results[ceilings[label]]["rps"]
        report.row(name, label, f"{r['rps']:.0f}", f"{r['p50']:.2f}", f"{r['p99']:.2f}",
                   f"{r['p999']:.2f}", f"{r['wrk_p99']:.2f}", f"{ratio:.0%}", r["non_2xx"])
    if batched:
        report.note(f"{name}, sorting DQN: {batched:.1f} images a forward pass on average "
                    "(xrl_explain_network_batch_size)")
    if args.peer and name == "sqlite":
        peer(url, fixed, args, tmp, report)
    shutil.rmtree(tmp, ignore_errors=True)


# --- The peer (--peer): MLServer, bench/mlserver_peer.py ------------------------------------

def peer(url: str, fixed: dict[str, Path], args: argparse.Namespace, tmp: Path,
         report: Report) -> None:
    """MLServer computing the same Q-table's introspection probabilities, next to our /explain
    with every answer computed (answer cache off); one worker each, the same wrk clients,
    alternating rounds, medians kept. Prints both rows and ours / MLServer."""
    import mlserver_peer  # bench/, next to this script

    from service.demo import navigation_agent
    from xrl_core.experiments.navigation import train_navigation

    tables = train_navigation(0.1)  # the table prepare() registered (same defaults, same seed)
    agent = navigation_agent(AGENT, 0.1)
    states = sorted({int(b["state"].split()[-1]) for b in BODIES})
    with serve(url, fixed, 1, 0, 32) as base, serve(url, fixed, 1, 0, 32, access_log=False
                                                     ) as unlogged, contextlib.ExitStack() as stack:
        peers = {f"MLServer, parallel_workers={n}": stack.enter_context(mlserver_peer.running(
            tables["q_table"], agent.r_t, agent.sigma or 0.0, parallel_workers=n))
            for n in (1, 0)}
        answer = httpx.post(f"{base}/explain", json=BODIES[0], timeout=10).json()
        mine = [a["probabilities"]["introspection"]["p"] for a in answer["actions"]]
        for theirs in peers.values():
            assert [round(p, 6) for p in mlserver_peer.probabilities(theirs, 0)] == mine

        def measure(label: str, duration: int) -> dict:
            if label in peers:
                return mlserver_peer.load(peers[label], wrk, args.connections, duration,
                                          tmp, states)
            path = "/bench/fixed" if label == "ceiling" else "/explain"
            server = unlogged if label.endswith("access log off") else base
            return wrk(f"{server}{path}", args.connections, duration, tmp, BODIES)

        # The ceiling (a fixed body through the same route, middleware and access log) bounds
        # what any /explain of this server could reach next to MLServer.
        labels = ["explain, no answer cache", "explain, access log off", "ceiling", *peers]
        for label in labels:  # warm-up
            measure(label, 2)
        rounds: dict[str, list[dict]] = {label: [] for label in labels}
        for _ in range(args.rounds):
            for label in labels:
                rounds[label].append(measure(label, args.duration))
    report.note(f"peer: MLServer {mlserver_peer.MLSERVER_VERSION} ({mlserver_peer.SETTINGS}), "
                "and ours with every answer computed, one worker each:")
    results = {label: {k: statistics.median(r[k] for r in rs) for k in rs[0]}
               for label, rs in rounds.items()}
    report.table("one worker", "req/s", "p50 ms", "p99 ms", "p99.9 ms", "wrk p99 ms", "non-2xx")
    for label, r in results.items():
        report.row(label, f"{r['rps']:.0f}", f"{r['p50']:.2f}", f"{r['p99']:.2f}",
                   f"{r['p999']:.2f}", f"{r['wrk_p99']:.2f}", r["non_2xx"])
    mine_rps = results["explain, no answer cache"]["rps"]
    report.note(f"the access log's cost: /explain with it / without it: "
                f"{mine_rps / results['explain, access log off']['rps']:.2f}x")
    for label in peers:
        report.note(f"ours (every answer computed) / {label}: "
                    f"{mine_rps / results[label]['rps']:.2f}x (target: at least 2x); our "
                    f"ceiling / it: {results['ceiling']['rps'] / results[label]['rps']:.2f}x")

# --- The stack's own cost (--stack): issue 22's figures, against the previous commit -------

def previous_commit(ref: str, folder: Path) -> Path:
    """`ref`'s tree (git archive) in `folder`, made afresh, to run its server beside ours.
    The shared virtualenv now has uvloop (this checkout's dependency); `ref`'s did not, so a
    folder beside it (`<folder>-shim`, first on its PYTHONPATH after its tree) hides uvloop
    and its server runs on asyncio's loop as it did for its users."""
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    archive = subprocess.run(["git", "archive", ref], cwd=ROOT, capture_output=True,
                             check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(folder)], input=archive, check=True)
    shim = folder.parent / (folder.name + "-shim")
    shutil.rmtree(shim, ignore_errors=True)
    if "uvloop" not in (folder / "pyproject.toml").read_text():
        (shim / "uvloop").mkdir(parents=True)
        (shim / "uvloop" / "__init__.py").write_text(
            'raise ImportError("not a dependency of this tree")\n')
    return folder


# An open-loop client (requests sent at a fixed rate, whenever answers come back), in a
# process of its own: each request is due at start + i / rate, sent on an idle keep-alive
# connection (a new one when none is idle, up to MAX_OPEN), and its latency runs from when it
# was due, so that a client kept waiting by a slow answer counts the wait (wrk's closed loop
# sends the next request only when the last is answered, and so hides the queue).
OPEN_LOOP = r"""
import asyncio, json, sys, time
host, port, path, rate, duration, body = sys.argv[1], int(sys.argv[2]), sys.argv[3], \
    float(sys.argv[4]), float(sys.argv[5]), sys.argv[6].encode()
MAX_OPEN = 200
head = (f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
        f"Content-Length: {len(body)}\r\n\r\n").encode()

async def main():
    idle, opened, latencies, failed = [], [0], [], [0]
    ready = asyncio.Condition()

    async def connection():
        while True:
            if idle:
                return idle.pop()
            if opened[0] < MAX_OPEN:
                opened[0] += 1
                return await asyncio.open_connection(host, port)
            async with ready:
                await ready.wait()

    async def one(due):
        reader, writer = await connection()
        try:
            writer.write(head + body)
            response = await reader.readuntil(b"\r\n\r\n")
            length = int(response.lower().split(b"content-length:")[1].split(b"\r\n")[0])
            await reader.readexactly(length)
            ok = response.startswith(b"HTTP/1.1 200")
        except (OSError, asyncio.IncompleteReadError, IndexError, ValueError):
            opened[0] -= 1
            failed[0] += 1
        else:
            latencies.append(time.perf_counter() - due)
            failed[0] += not ok
            idle.append((reader, writer))
        async with ready:
            ready.notify()

    start = time.perf_counter() + 0.2
    tasks = []
    for i in range(int(rate * duration)):
        due = start + i / rate
        wait = due - time.perf_counter()
        if wait > 0:
            await asyncio.sleep(wait)
        tasks.append(asyncio.ensure_future(one(due)))
    await asyncio.gather(*tasks)
    latencies.sort()
    pct = lambda p: latencies[min(len(latencies) - 1, int(len(latencies) * p))] * 1000
    print(json.dumps({"n": len(latencies), "p50": pct(0.5), "p99": pct(0.99),
                      "failed": failed[0], "connections": opened[0],
                      "sent_rps": len(tasks) / (time.perf_counter() - start)}))

asyncio.run(main())
"""


def open_loop(base: str, path: str, rate: float, duration: int, body: dict) -> dict:
    """`rate` requests a second on `path` for `duration` seconds, sent on schedule (see
    OPEN_LOOP): p50, p99 (ms), failures."""
    host, port = base.removeprefix("http://").split(":")
    out = subprocess.run([sys.executable, "-c", OPEN_LOOP, host, port, path, str(rate),
                          str(duration), json.dumps(body)], capture_output=True, text=True,
                         check=True, timeout=duration + 120).stdout
    return json.loads(out)


def stack(url: str, args: argparse.Namespace, camera: list[dict], report: Report) -> None:
    """Issue 22's figures, all in this one run, against the previous commit (`--base`):

    - the bare app (bench/load_server.py's `bare`) and /healthz of the service as `xrl serve`
      runs it (defaults, access log on), on the same server and settings, one worker, on
      httptools (ours now) and on h11 (XRL_HTTP_PROTOCOL=h11), and the previous commit's
      /healthz: /healthz as a share of the bare app's;
    - /explain as served (answer cache on) with 1 and 2 workers, this commit and the
      previous one; with 2 workers, also on uvicorn's own supervisor (one shared socket)
      instead of a socket per worker (service.runtime.serving);
    - /explain with every answer computed (no answer cache), one worker, this commit, the
      previous one, and MLServer (parallel_workers 1, its default, and 0), same clients;
    - open loop: computed /explain at 50% and 80% of this commit's measured peak, both
      commits.
    Every closed-loop figure is the median of `--rounds` alternating wrk runs."""
    tmp = Path(tempfile.mkdtemp())
    fixed = prepare(url, tmp, camera)
    base_tree = previous_commit(args.base, Path(tempfile.gettempdir()) / "base-main")
    h11 = {"XRL_HTTP_PROTOCOL": "h11"}
    servers = {  # label: serve(...) arguments
        "bare app": dict(workers=1, factory="load_server:bare"),
        "bare app, h11": dict(workers=1, factory="load_server:bare", env=h11),
        "healthz": dict(workers=1),
        "healthz, h11": dict(workers=1, env=h11),
        "previous: healthz": dict(workers=1, tree=base_tree),
        "explain, 2 workers": dict(workers=2),
        "previous: explain, 2 workers": dict(workers=2, tree=base_tree),
        "explain, 2 workers, one socket": dict(workers=2, one_socket=True),
        "computed": dict(workers=1, cache_size=0),
        "previous: computed": dict(workers=1, cache_size=0, tree=base_tree),
    }
    # What each row asks of which server: (server, path, bodies; None: GET).
    rows = {
        "bare app, GET /healthz": ("bare app", "/healthz", None),
        "bare app on h11, GET /healthz": ("bare app, h11", "/healthz", None),
        "xrl serve, GET /healthz": ("healthz", "/healthz", None),
        "xrl serve on h11, GET /healthz": ("healthz, h11", "/healthz", None),
        "previous commit, GET /healthz": ("previous: healthz", "/healthz", None),
        "/explain, 1 worker": ("healthz", "/explain", BODIES),
        "previous commit: /explain, 1 worker": ("previous: healthz", "/explain", BODIES),
        "/explain, 2 workers": ("explain, 2 workers", "/explain", BODIES),
        "previous commit: /explain, 2 workers": ("previous: explain, 2 workers", "/explain",
                                                  BODIES),
        "/explain, 2 workers, one shared socket": ("explain, 2 workers, one socket",
                                                   "/explain", BODIES),
        "/explain computed, 1 worker": ("computed", "/explain", BODIES),
        "previous commit: /explain computed, 1 worker": ("previous: computed", "/explain",
                                                         BODIES),
    }
    with contextlib.ExitStack() as stack:
        bases = {}
        for label, kw in servers.items():
            kw = {"cache_size": 10_000, **kw}
            bases[label] = stack.enter_context(serve(url, fixed, kw.pop("workers"),
                                                     kw.pop("cache_size"), 32, **kw))
        peers = {}
        if args.peer:
            import mlserver_peer  # bench/, next to this script

            from service.demo import navigation_agent
            from xrl_core.experiments.navigation import train_navigation

            tables = train_navigation(0.1)  # the table prepare() registered
            agent = navigation_agent(AGENT, 0.1)
            for n in (1, 0):
                peers[f"MLServer, parallel_workers={n}"] = stack.enter_context(
                    mlserver_peer.running(tables["q_table"], agent.r_t, agent.sigma or 0.0,
                                          parallel_workers=n))
        states = sorted({int(b["state"].split()[-1]) for b in BODIES})

        def measure(label: str, duration: int) -> dict:
            if label in peers:
                import mlserver_peer

                return mlserver_peer.load(peers[label], wrk, args.connections, duration, tmp,
                                          states)
            server, path, bodies = rows[label]
            return wrk(f"{bases[server]}{path}", args.connections, duration, tmp, bodies)

        labels = [*rows, *peers]
        for label in labels:  # warm-up: every worker has loaded its agent
            measure(label, 2)
        rounds: dict[str, list[dict]] = {label: [] for label in labels}
        loads = []
        for _ in range(args.rounds):
            loads.append(os.getloadavg()[0])
            for label in labels:
                rounds[label].append(measure(label, args.duration))
        results = {label: {k: statistics.median(r[k] for r in rs) for k in rs[0]}
                   for label, rs in rounds.items()}
        spread = {label: (min(r["rps"] for r in rs), max(r["rps"] for r in rs))
                  for label, rs in rounds.items()}
        # Open loop: the computed /explain at 50% and 80% of this commit's peak, both commits.
        peak = results["/explain computed, 1 worker"]["rps"]
        opened = {}
        for share in (0.5, 0.8):
            for label in ("computed", "previous: computed"):
                opened[(label, share)] = open_loop(bases[label], "/explain", share * peak,
                                                   args.duration * 2, BODIES[0])
    report.note(f"one worker each unless said, {args.connections} wrk clients, medians of "
                f"{args.rounds} alternating runs of {args.duration} s (the range in brackets); "
                f"load average at each round's start: {', '.join(f'{x:.1f}' for x in loads)}; "
                f"previous commit: `{args.base}` "
                f"({_commit(args.base)}), its server as it installs (asyncio's loop, h11)")
    report.table("what", "req/s", "(min-max)", "p50 ms", "p99 ms", "non-2xx", right_from=1)
    for label, r in results.items():
        lo, hi = spread[label]
        report.row(label, f"{r['rps']:.0f}", f"{lo:.0f}-{hi:.0f}", f"{r['p50']:.2f}",
                   f"{r['p99']:.2f}", r["non_2xx"])
    rps = {label: r["rps"] for label, r in results.items()}
    bare = rps["bare app, GET /healthz"]
    report.note(f"/healthz of `xrl serve` as a share of the bare app on the same server: "
                f"{rps['xrl serve, GET /healthz'] / bare:.0%} (target: at least 50%); the "
                f"previous commit's: {rps['previous commit, GET /healthz'] / bare:.0%}")
    ours, on_h11 = rps["xrl serve, GET /healthz"], rps["xrl serve on h11, GET /healthz"]
    report.note(f"httptools / h11: bare app {bare / rps['bare app on h11, GET /healthz']:.2f}x, "
                f"/healthz {ours / on_h11:.2f}x")
    for mine, theirs in (("/explain, 1 worker", "previous commit: /explain, 1 worker"),
                         ("/explain, 2 workers", "previous commit: /explain, 2 workers"),
                         ("/explain computed, 1 worker",
                          "previous commit: /explain computed, 1 worker"),
                         ("xrl serve, GET /healthz", "previous commit, GET /healthz")):
        report.note(f"{mine}: {rps[mine] / rps[theirs]:.2f}x the previous commit's "
                    "(target: at least 0.90x)")
    shared = rps["/explain, 2 workers, one shared socket"]
    report.note(f"2 workers, a socket each / one shared socket (uvicorn's supervisor): "
                f"{rps['/explain, 2 workers'] / shared:.2f}x")
    for label in peers:
        target = "2x" if label.endswith("=1") else "1.5x"
        report.note(f"/explain computed / {label}: "
                    f"{rps['/explain computed, 1 worker'] / rps[label]:.2f}x (target: {target})")
    report.table("open loop, computed /explain", "rate req/s", "p50 ms", "p99 ms", "failed",
                 "connections", right_from=1)
    for (label, share), r in opened.items():
        who = "this commit" if label == "computed" else "previous commit"
        report.row(f"{who}, {share:.0%} of {peak:.0f}", f"{r['sent_rps']:.0f}",
                   f"{r['p50']:.2f}", f"{r['p99']:.2f}", r["failed"], r["connections"])
    shutil.rmtree(tmp, ignore_errors=True)


def _commit(ref: str) -> str:
    return subprocess.run(["git", "rev-parse", "--short", ref], cwd=ROOT, capture_output=True,
                          text=True).stdout.strip()


def network_batches(base: str) -> float | None:
    """The mean number of camera images the workers put through one forward pass so far (the
    server's /metrics, summed over its workers), or None when there were none."""
    text = httpx.get(f"{base}/metrics", timeout=10).text
    total = {"count": 0.0, "sum": 0.0}
    for line in text.splitlines():
        for kind in total:
            if line.startswith(f"xrl_explain_network_batch_size_{kind} "):
                total[kind] += float(line.split()[-1])
    return total["sum"] / total["count"] if total["count"] else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--connections", type=int, default=32)
    parser.add_argument("--duration", type=int, default=5, help="seconds of each wrk run")
    parser.add_argument("--rounds", type=int, default=3, help="alternations; medians kept")
    parser.add_argument("--probe", type=float, default=10,
                        help="seconds of the pause probe run first (0: none)")
    parser.add_argument("--peer", action=argparse.BooleanOptionalAction, default=True,
                        help="also MLServer next to /explain without its answer cache, one "
                             "worker each (bench/mlserver_peer.py; makes .venv-mlserver/)")
    parser.add_argument("--stack", action="store_true",
                        help="only the stack's own cost, against the previous commit (see "
                             "stack()); its own section of docs/benchmarks.md")
    parser.add_argument("--base", default="main",
                        help="with --stack: the previous commit to compare with")
    add_docs_flag(parser)
    args = parser.parse_args()
    if shutil.which("wrk") is None:
        sys.exit("bench/http_load.py needs wrk: apt-get install wrk")
    scratch = Path(tempfile.mkdtemp(prefix="xrl-bench-db-"))  # the SQLite database, removed
    urls = {"sqlite": f"sqlite:///{scratch / 'load.db'}"}
    if os.environ.get("XRL_TEST_DATABASE_URL", "").startswith("postgresql"):
        urls["postgresql"] = os.environ["XRL_TEST_DATABASE_URL"]
    if args.stack:
        report = Report("http-stack", "The server stack's own cost, against the previous "
                        "commit (`bench/http_load.py --stack`)", docs=args.docs)
    else:
        report = Report("http-load", "The service under load (`bench/http_load.py`)",
                        docs=args.docs)
    if args.probe > 0:
        over_20, paused, longest = pauses(args.probe)
        report.note(f"pause probe, idle machine, {args.probe:g} s of a busy loop: stopped "
                    f"{over_20} times for over 20 ms (longest {longest * 1000:.0f} ms), "
                    f"{paused:.1%} of the time in pauses over 1 ms")
    if not args.stack:  # the stack's section says its own
        report.note(f"{args.workers} workers, {args.connections} connections, medians of "
                    f"{args.rounds} alternating runs of {args.duration} s")
    camera = camera_bodies(16)  # 16 camera images, each explained afresh (no answer cache)
    try:
        if args.stack:
            stack(urls["sqlite"], args, camera, report)
        else:
            for name, url in urls.items():
                run(name, url, args, camera, report)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    report.save()


if __name__ == "__main__":
    main()
