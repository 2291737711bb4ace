"""Benchmark of /explain and /explain/batch for a tabular agent, next to same-run baselines.

    .venv/bin/python bench/explain.py [--repeats 300] [--batch 10000]

Targets: under 1 ms of server time per explanation, and a batch of 10,000 states
under 50 ms. Server time is the service's own `Server-Timing` header: from the request's
arrival to the response's start (routing, parsing, the stamp query, the work, serialising).
Baselines, measured in the same run on the same server:
- the bare estimator calls in-process (memory, learning, introspection and the distance n);
- an endpoint over the same server that reads the request body and returns a fixed JSON
  body of the same size as the real answer (the cost of HTTP and the framework alone).
The navigation agents have 7 states, so their batches repeat states (and the service words
each distinct question once); the wide agent shows the worst case, every state distinct.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx
import numpy as np
import uvicorn

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from load_server import ceiling_router  # noqa: E402
from report import Report, add_docs_flag  # noqa: E402

from service import db  # noqa: E402
from service.app import create_app  # noqa: E402
from service.demo import navigation_agent, register_navigation  # noqa: E402
from service.explain import answers  # noqa: E402
from service.explain.cache import AnswerCache  # noqa: E402
from service.registry import crud  # noqa: E402
from service.runtime.serving import tune_collector  # noqa: E402
from service.schemas import (  # noqa: E402
    DiscreteObservation,
    ExplainBatchRequest,
    ExplainRequest,
    VersionCreate,
)
from service.settings import Settings  # noqa: E402
from xrl_core.success import (  # noqa: E402
    IntrospectionEstimator,
    LearningEstimator,
    MemoryEstimator,
    estimated_distance,
)

AGENT = "navigation-stochastic"
WIDE = "wide-tabular"
"""A tabular agent with as many states as the batch: every state distinct, the worst case."""


def timed(fn, repeats: int) -> list[float]:
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        out.append((time.perf_counter() - t) * 1000.0)
    return out


def http_times(client: httpx.Client, path: str, body: dict, repeats: int) -> tuple[list, list]:
    server, wall = [], []
    for _ in range(repeats):
        t = time.perf_counter()
        r = client.post(path, json=body)
        wall.append((time.perf_counter() - t) * 1000.0)
        assert r.status_code == 200, r.text[:300]
        server.append(float(r.headers["server-timing"].split("dur=")[1]))
    return server, wall


def med(xs: list[float]) -> float:
    return statistics.median(xs)


def p95(xs: list[float]) -> float:
    return float(np.percentile(xs, 95))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=300, help="Single requests per figure.")
    ap.add_argument("--batch", type=int, default=10_000, help="States per batch.")
    ap.add_argument("--batch-repeats", type=int, default=20)
    add_docs_flag(ap)
    args = ap.parse_args()

    tmp = tempfile.TemporaryDirectory()
    url = f"sqlite:///{Path(tmp.name) / 'bench.db'}"
    db.upgrade(url)
    app = create_app(Settings(database_url=url, max_body_bytes=64 * 1024 * 1024))
    with app.state.sessions() as s:
        register_navigation(s, AGENT, 0.1)
        wide = navigation_agent(WIDE, 0.1).model_copy(
            update={"observation": DiscreteObservation(n=args.batch)})
        crud.create_agent(s, wide)
        rng0 = np.random.default_rng(1)
        tries = rng0.integers(0, 60, (args.batch, 3))
        crud.add_tabular_version(s, WIDE, VersionCreate(
            q_table=(rng0.random((args.batch, 3)) * 1.5 - 0.5).tolist(),
            p_table=rng0.random((args.batch, 3)).tolist(),
            t_total=tries.tolist(), t_success=(tries // 2).tolist()))

    tune_collector()  # as each worker of `xrl serve` does once the app is made
    rng = np.random.default_rng(0)
    batch_states = rng.integers(0, 7, size=args.batch).tolist()
    single = {"agent": AGENT, "state": "room 0", "chosen_action": "right"}
    batch = {"agent": AGENT, "states": batch_states}
    distinct = {"agent": WIDE, "states": list(range(args.batch))}

    d, lv = app.state.cache.get(AGENT, None, None)
    single_body = answers.explain(d, lv, ["room 0"], None, ["right"], None, "probability",
                                    False)
    batch_body = answers.explain(d, lv, batch_states, None, None, None, "probability", True)

    # Built as the API's routes are: the same body models, the same auth dependency.
    app.include_router(ceiling_router({"/bench/fixed-single": (single_body, ExplainRequest),
                                       "/bench/fixed-batch": (batch_body, ExplainBatchRequest)}))

    # The bare estimator calls, in-process: what /explain adds everything else to.
    q, p = lv.q_table, lv.p_table  # type: ignore[attr-defined]
    mem = MemoryEstimator(lv.memory.t_total, lv.memory.t_success)  # type: ignore[union-attr]
    learn, intro = LearningEstimator(p), IntrospectionEstimator(q, 1.0, 0.1)

    def bare(states):
        mem.estimate(states)
        learn.estimate(states)
        intro.estimate(states)
        estimated_distance(q[states], 1.0, 0.9)

    one, many = np.array([0]), np.asarray(batch_states)
    bare_single = timed(lambda: bare(one), args.repeats)
    bare_batch = timed(lambda: bare(many), args.batch_repeats)
    inproc_single = timed(lambda: answers.explain(d, lv, ["room 0"], None, ["right"], None,
                                                    "probability", False), args.repeats)
    inproc_batch = timed(lambda: answers.explain(d, lv, batch_states, None, None, None,
                                                   "probability", True), args.batch_repeats)

    port = _free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning",
                                           lifespan="on"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    while not server.started:
        time.sleep(0.02)
    base = f"http://127.0.0.1:{port}"
    try:
        with httpx.Client(base_url=base, timeout=60) as c:
            for path, body in (("/explain", single), ("/bench/fixed-single", single),
                               ("/explain/batch", batch), ("/bench/fixed-batch", batch)):
                for _ in range(5):  # warm-up
                    c.post(path, json=body)
            ex_s, ex_w = http_times(c, "/explain", single, args.repeats)
            # The same question answered again comes from the answer cache; measure the
            # computed answer too, with the cache off.
            cached_s, cached_w = ex_s, ex_w
            app.state.answers = AnswerCache(0)
            ex_s, ex_w = http_times(c, "/explain", single, args.repeats)
            fx_s, fx_w = http_times(c, "/bench/fixed-single", single, args.repeats)
            bx_s, bx_w = http_times(c, "/explain/batch", batch, args.batch_repeats)
            bf_s, bf_w = http_times(c, "/bench/fixed-batch", batch, args.batch_repeats)
            for _ in range(3):
                c.post("/explain/batch", json=distinct)
            dx_s, dx_w = http_times(c, "/explain/batch", distinct, args.batch_repeats)
    finally:
        server.should_exit = True
        thread.join(timeout=10)
        app.state.engine.dispose()
        tmp.cleanup()

    report = Report("explain", "`/explain` and `/explain/batch` (`bench/explain.py`)",
                    docs=args.docs)
    report.note(f"tabular agent {AGENT!r}, single state 'room 0'; batch of {args.batch} states "
                f"(7 distinct); and a tabular agent with {args.batch} states asked about each "
                f"once; response sizes: single {len(single_body)} B, batch "
                f"{len(batch_body) / 1e6:.1f} MB")
    report.table("figure", "median ms", "p95 ms")
    rows = [
        ("bare estimator calls, 1 state (in-process)", bare_single),
        ("answers.explain, 1 state (in-process, no HTTP)", inproc_single),
        ("/explain server time (computed, no answer cache)", ex_s),
        ("/explain server time (the same question again: cached)", cached_s),
        ("fixed-body endpoint server time (same size)", fx_s),
        ("/explain round trip (computed)", ex_w),
        ("/explain round trip (cached)", cached_w),
        ("fixed-body endpoint round trip", fx_w),
        (f"bare estimator calls, {args.batch} states", bare_batch),
        (f"answers.explain, {args.batch} states (no HTTP)", inproc_batch),
        (f"/explain/batch server time, {args.batch} states", bx_s),
        ("fixed-body batch endpoint server time (same size)", bf_s),
        ("/explain/batch round trip", bx_w),
        ("fixed-body batch endpoint round trip", bf_w),
        (f"/explain/batch server time, {args.batch} distinct states", dx_s),
        (f"/explain/batch round trip, {args.batch} distinct states", dx_w),
    ]
    for name, xs in rows:
        report.row(name, f"{med(xs):.3f}", f"{p95(xs):.3f}")
    report.note(f"/explain server time / fixed-body server time: {med(ex_s) / med(fx_s):.2f}x; "
                f"/ bare estimators: {med(ex_s) / med(bare_single):.1f}x")
    report.note(f"/explain/batch server time / fixed-body server time: "
                f"{med(bx_s) / med(bf_s):.2f}x; / bare estimators: "
                f"{med(bx_s) / med(bare_batch):.1f}x")
    ok_single, ok_batch, ok_wide = med(ex_s) < 1.0, med(bx_s) < 50.0, med(dx_s) < 50.0
    report.note(f"target: /explain server time < 1 ms: {'met' if ok_single else 'NOT met'} "
                f"({med(ex_s):.3f} ms median)")
    report.note(f"target: batch of {args.batch} states < 50 ms server time: "
                f"{'met' if ok_batch else 'NOT met'} ({med(bx_s):.1f} ms median)")
    report.note(f"target: batch of {args.batch} distinct states (agent with {args.batch} "
                f"states) < 50 ms server time: {'met' if ok_wide else 'NOT met'} "
                f"({med(dx_s):.1f} ms median)")
    report.save()
    return 0


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


if __name__ == "__main__":
    raise SystemExit(main())
