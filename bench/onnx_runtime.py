"""POST /explain of the sorting DQN computed on ONNX Runtime against the same server
computing with torch (XRL_NETWORK_RUNTIME=torch), same run, rounds alternating.

Load: `wrk` with 32 clients, each a connection that sends its next camera image (a base64
PNG) when it has the last answer. Also: the worker's RSS after it answered (the whole
process tree of the server, largest process), and the bare forward pass in-process at batch
1 and 16. Targets: ONNX Runtime at least 1.5x torch's throughput; a worker under
200 MB of RSS.

    .venv/bin/python bench/onnx_runtime.py [--rounds 3] [--duration 5]

Needs `wrk` (Debian: apt-get install wrk).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from http_load import camera_bodies, free_port, wrk  # noqa: E402
from report import Report, add_docs_flag  # noqa: E402

from service import db  # noqa: E402
from service.app import create_app  # noqa: E402
from service.demo import SORTING_DEMO, SORTING_FILES, sorting_agent  # noqa: E402
from service.registry import crud  # noqa: E402
from service.settings import Settings  # noqa: E402


def rss_mb(pid: int) -> float:
    """The largest resident set (MB) of `pid` and its descendants: the worker's."""
    out = subprocess.run(["ps", "-e", "-o", "pid=,ppid=,rss="], capture_output=True,
                         text=True, check=True).stdout
    rows = [tuple(int(x) for x in line.split()) for line in out.splitlines() if line.strip()]
    tree, changed = {pid}, True
    while changed:
        changed = False
        for p, pp, _ in rows:
            if pp in tree and p not in tree:
                tree.add(p)
                changed = True
    return max(r for p, _, r in rows if p in tree) / 1024


def serve(url: str, runtime: str, tmp: Path) -> tuple[subprocess.Popen[bytes], str]:
    """`xrl serve` as users run it (its access log on), with the runtime chosen."""
    port = free_port()
    env = {**os.environ, "XRL_DATABASE_URL": url, "XRL_NETWORK_RUNTIME": runtime,
           "PYTHONPATH": str(ROOT)}
    log = (tmp / f"server-{port}.log").open("w")
    server = subprocess.Popen([sys.executable, "-m", "service.cli", "serve", "--port",
                               str(port)], cwd=ROOT, env=env, stdout=log, stderr=log)
    base = f"http://127.0.0.1:{port}"
    for _ in range(600):
        try:
            if httpx.get(f"{base}/readyz", timeout=1).status_code == 200:
                break
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    return server, base


def forward_ms(url: str, runtime: str, batch: int, repeats: int = 200) -> float:
    """Median ms an image of the loaded version's `values` at `batch` images a call."""
    from service.explain.cache import AgentCache

    engine = db.make_engine(url)
    cache = AgentCache(engine, runtime=runtime)
    _, lv = cache.get("sorting", None, None)
    x = np.random.default_rng(0).integers(0, 256, (batch, 64, 64, 3)).astype(np.uint8)
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        lv.values(x)
        times.append(time.perf_counter() - t)
    engine.dispose()
    return statistics.median(times) * 1000 / batch


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--duration", type=int, default=5)
    parser.add_argument("--connections", type=int, default=32)
    add_docs_flag(parser)
    args = parser.parse_args()
    import torch

    torch.set_num_threads(1)
    with tempfile.TemporaryDirectory() as tmp:
        url = f"sqlite:///{Path(tmp) / 'bench.db'}"
        db.upgrade(url)
        app = create_app(Settings(database_url=url))
        # From the demo's weights (not its model.onnx): torch serves the version from them.
        meta = json.loads((SORTING_FILES / "agent.json").read_text())
        with app.state.sessions() as s:
            crud.create_agent(s, sorting_agent())
            crud.add_network_version(s, SORTING_DEMO, meta["architecture"], meta["spec"],
                                     (SORTING_FILES / "weights.safetensors").read_bytes(),
                                     "the demo's weights", ["production"])
        app.state.engine.dispose()
        bodies = camera_bodies(16)
        forward = {(rt, b): forward_ms(url, rt, b) for rt in ("torch", "onnx") for b in (1, 16)}
        runs: dict[str, list[dict[str, float]]] = {"torch": [], "onnx": []}
        for _ in range(args.rounds):
            for runtime in ("torch", "onnx"):
                server, base = serve(url, runtime, Path(tmp))
                try:
                    for body in bodies:  # loads the version (and torch) before the clock runs
                        assert httpx.post(f"{base}/explain", json=body,
                                          timeout=60).status_code == 200
                    wrk(f"{base}/explain", args.connections, 2, Path(tmp), bodies)
                    r = wrk(f"{base}/explain", args.connections, args.duration, Path(tmp),
                            bodies)
                    r["rss"] = rss_mb(server.pid)
                    runs[runtime].append(r)
                finally:
                    server.terminate()
                    server.wait(timeout=30)
    report = Report("onnx-runtime", "Q-networks on ONNX Runtime against torch "
                    "(`bench/onnx_runtime.py`)", docs=args.docs)
    report.note(f"/explain of the sorting DQN (64x64 PNG), {args.connections} clients (wrk), "
                f"one worker, {args.rounds} rounds of {args.duration} s, medians")
    report.table("runtime", "images/s", "p50 ms", "p99 ms", "RSS MB", "fwd b1 ms",
                 "fwd b16 ms/img", "rounds: images/s", "rounds: p99 ms", "rounds: non-2xx")
    med = {}
    for runtime, rs in runs.items():
        med[runtime] = {k: statistics.median(r[k] for r in rs) for k in ("rps", "p50", "p99",
                                                                         "rss")}
        m = med[runtime]
        report.row(runtime, f"{m['rps']:.0f}", f"{m['p50']:.2f}", f"{m['p99']:.2f}",
                   f"{m['rss']:.0f}", f"{forward[(runtime, 1)]:.3f}",
                   f"{forward[(runtime, 16)]:.3f}", [round(r["rps"]) for r in rs],
                   [round(r["p99"], 1) for r in rs], [r["non_2xx"] for r in rs])
    ratio = med["onnx"]["rps"] / med["torch"]["rps"]
    report.note(f"ONNX Runtime / torch throughput: {ratio:.2f}x "
                f"(target 1.5x: {'met' if ratio >= 1.5 else 'NOT met'})")
    # What a request costs besides the forward pass (the server runs ~14 images a pass, so
    # the batch-16 figure): with a forward pass that cost nothing, the most either could reach.
    rest_ms = 1000 / med["torch"]["rps"] - forward[("torch", 16)]
    if rest_ms > 0:
        bound = 1000 / rest_ms
        report.note(f"the rest of a request (PNG, question, answer, HTTP): {rest_ms:.2f} ms an "
                    f"image; with a free forward pass at most {bound:.0f} images/s, "
                    f"{bound / med['torch']['rps']:.2f}x torch's")
    report.note(f"worker RSS on ONNX Runtime: {med['onnx']['rss']:.0f} MB "
                f"(target < 200 MB: {'met' if med['onnx']['rss'] < 200 else 'NOT met'})")
    report.save()


if __name__ == "__main__":
    main()
