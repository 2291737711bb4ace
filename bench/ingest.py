"""Episodes ingested per second by the registry, next to a raw executemany of the same rows.

The service path is `service.registry.episodes.record_episodes` (what `POST
/v1/agents/{name}/episodes` runs once the body is parsed: validation, the idempotency check,
the rows, the memory counts, one transaction per batch). The baseline writes the very same rows
(made beforehand) into the same
tables with the driver's `executemany`, the same batches, one commit per batch, and nothing
else: per batch, the episode rows (same ids, same content), the two memory-count rows of the
version (t_total and t_success, their new bytes) and the agent's row (its memory stamp). Both
run in one process on one database and one warm engine, SQLite always and PostgreSQL when
`XRL_TEST_DATABASE_URL` points at one. The table is emptied before every run, and each figure is
the best of `--repeat` runs, the two paths taking turns. Before the runs the rows are loaded
once (by the service) and the tables ANALYZEd, as autovacuum does on a live database: without
statistics PostgreSQL answers the idempotency lookup by scanning all of the agent's episodes
instead of probing the (agent_id, episode_id) index.

"calib. ratio" is the service path with calibration (issue 15: each episode resolving the
statement /explain made for it, and every step scored prequentially) against the same path
with its scoring turned off (`service.calibration.scoring.ENABLED`), same run: the target is
at least 70%.

"at best" is the ratio a service would reach if all it did in Python were the least any
implementation must: read each step out of the parsed episodes, write and hash its pairs
(`least_python`, added to the raw writes' time); every statement, row and result costs more.

    .venv/bin/python bench/ingest.py
    scripts/with-postgres.sh .venv/bin/python bench/ingest.py
"""

from __future__ import annotations

import argparse
import http.client
import json
import os
import random
import socket
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime, timedelta
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import httpx
import numpy as np
from report import Report, add_docs_flag
from sqlalchemy import Engine, delete, insert, select, text, update

from service import db
from service.calibration import scoring
from service.models import (
    Agent,
    Artifact,
    CalibrationBin,
    Episode,
    Statement,
    Version,
    driver_timestamp,
)
from service.registry import artifacts, crud
from service.registry import episodes as ingestion
from service.schemas import ActionSpec, AgentCreate, DiscreteObservation, EpisodeIn, VersionCreate

N_STATES, ACTIONS = 50, ["left", "right", "stay"]


def make_episodes(n: int, steps: int, seed: int) -> list[EpisodeIn]:
    rng = random.Random(seed)
    return [EpisodeIn(episode_id=f"ep-{k}", success=rng.random() < 0.5,
                      steps=[{"state": rng.randrange(N_STATES), "action": rng.choice(ACTIONS)}
                             for _ in range(steps)])
            for k in range(n)]


def setup(url: str) -> None:
    db.upgrade(url)
    db.downgrade(url, "base")
    db.upgrade(url)
    engine = db.make_engine(url)
    with db.session_factory(engine)() as session:
        crud.create_agent(session, AgentCreate(
            name="bench", goal="finishing", r_t=1.0, gamma=0.9,
            observation=DiscreteObservation(n=N_STATES),
            actions=[ActionSpec(id=a, phrase=f"go {a}") for a in ACTIONS]))
        session.commit()
        crud.add_tabular_version(session, "bench", VersionCreate(
            q_table=[[0.0] * len(ACTIONS)] * N_STATES, aliases=["production"]))
        session.commit()
    engine.dispose()


def service_path(engine: Engine, episodes: list[EpisodeIn], batch: int) -> float:
    factory = db.session_factory(engine)
    start = time.perf_counter()
    for i in range(0, len(episodes), batch):
        with factory() as session:
            ingestion.record_episodes(session, "bench", episodes[i:i + batch])
    return time.perf_counter() - start


Batch = tuple[list[tuple[Any, ...]], list[tuple[Any, ...]], int]
"""Rows of one transaction: episodes, memory-count artifacts (data, sha256, id), the agent id."""


def raw_batches(engine: Engine, episodes: list[EpisodeIn], batch: int) -> list[Batch]:
    """The rows record_episodes writes for `episodes`, made up front (outside the timing)."""
    with db.session_factory(engine)() as session:
        agent_id = session.scalars(select(Agent.id).where(Agent.name == "bench")).one()
        version_id = session.scalars(select(Version.id).where(Version.agent_id == agent_id)).one()
        artifact_ids = dict(session.execute(select(Artifact.kind, Artifact.id).where(
            Artifact.version_id == version_id, Artifact.kind.in_(["t_total", "t_success"]))).all())
    actions = {a: i for i, a in enumerate(ACTIONS)}
    # The timestamps converted once, as record_episodes does (on SQLite a datetime would go
    # through sqlite3's Python adapter, twice a row).
    now = driver_timestamp(engine.dialect, datetime.now(UTC))
    batches = []
    total = np.zeros((N_STATES, len(ACTIONS)), np.int64)
    success = np.zeros_like(total)
    for i in range(0, len(episodes), batch):
        rows = []
        for ep in episodes[i:i + batch]:
            pairs = [[s["state"], actions[s["action"]]] for s in ep.steps]
            for s, a in pairs:
                total[s, a] += 1
                success[s, a] += ep.success
            rows.append((agent_id, version_id, ep.episode_id, ep.success, len(pairs),
                         json.dumps(pairs),
                         artifacts.sha256(json.dumps([pairs, ep.success]).encode()), now, now))
        counts = [(data, artifacts.sha256(data), artifact_ids[kind]) for kind, data in (
            ("t_total", artifacts.array_to_npy(total)),
            ("t_success", artifacts.array_to_npy(success)))]
        batches.append((rows, counts, agent_id))
    return batches


def raw_path(engine: Engine, batches: list[Batch]) -> float:
    mark = "?" if engine.dialect.name == "sqlite" else "%s"
    episode_sql = ("INSERT INTO episodes (agent_id, version_id, episode_id, success, n_steps, "
                   f"pairs, content_sha256, created_at, updated_at) "
                   f"VALUES ({', '.join([mark] * 9)})")
    counts_sql = f"UPDATE artifacts SET data = {mark}, sha256 = {mark} WHERE id = {mark}"
    agent_sql = f"UPDATE agents SET memory_stamp = memory_stamp + 1 WHERE id = {mark}"
    conn = engine.raw_connection()
    start = time.perf_counter()
    for rows, counts, agent_id in batches:
        cur = conn.cursor()
        cur.execute(agent_sql, (agent_id,))
        cur.executemany(episode_sql, rows)
        cur.executemany(counts_sql, counts)
        conn.commit()
    elapsed = time.perf_counter() - start
    conn.close()
    return elapsed


def least_python(episodes: list[EpisodeIn], batch: int) -> float:
    """The least Python work any implementation of the service path does, timed alone: read
    every step's state and action out of the parsed episodes, then write and hash each
    episode's pairs, with the registry's own vectorised code for it. The raw writes plus this
    are the best the service could do in Python: "at best" in the table."""
    agent = SimpleNamespace(id=0, observation={"type": "discrete", "n": N_STATES},
                            actions=[{"id": a} for a in ACTIONS])
    shape = (N_STATES, len(ACTIONS))
    start = time.perf_counter()
    for i in range(0, len(episodes), batch):
        chunk = episodes[i:i + batch]
        flat, bounds = ingestion._steps(agent, chunk)
        texts = ingestion._pairs_json(flat, bounds, shape)
        for ep, pairs in zip(chunk, texts, strict=True):
            artifacts.sha256(f"[{pairs}, {'true' if ep.success else 'false'}]".encode())
    return time.perf_counter() - start


def http_path(url: str, episodes: list[EpisodeIn], batch: int) -> float:
    """The same episodes posted to `xrl serve` (one worker, on the same database) by one client
    on one keep-alive connection, a request after the other. The bodies are encoded beforehand
    and sent with the standard library's lean client (httpx's own cost for a 70 KB body is
    larger than the server's). The server is started outside the timing."""
    bodies = [json.dumps({"episodes": [ep.model_dump(mode="json", exclude_none=True)
                                       for ep in episodes[i:i + batch]]}).encode()
              for i in range(0, len(episodes), batch)]
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = subprocess.Popen(
        [sys.executable, "-m", "service.cli", "serve", "--port", str(port)],
        env={**os.environ, "XRL_DATABASE_URL": url, "XRL_API_KEYS": ""},
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for _ in range(300):
            try:
                if httpx.get(f"http://127.0.0.1:{port}/readyz").status_code == 200:
                    break
            except httpx.HTTPError:
                time.sleep(0.2)
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
        conn.connect()
        conn.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        headers = {"Content-Type": "application/json"}
        start = time.perf_counter()
        for body in bodies:
            conn.request("POST", "/v1/agents/bench/episodes", body, headers)
            response = conn.getresponse()
            answer = response.read()
            assert response.status == 200, answer
        elapsed = time.perf_counter() - start
        conn.close()
        return elapsed
    finally:
        server.terminate()
        server.wait(timeout=30)


def clear_episodes(engine: Engine) -> None:
    with engine.begin() as conn:
        conn.execute(delete(Episode))
        # Calibration: the statements wait for their episodes again, no sums yet.
        conn.execute(update(Statement).values(resolved_at=None, success=None))
        conn.execute(delete(CalibrationBin))


def add_statements(engine: Engine, episodes: list[EpisodeIn]) -> None:
    """One statement /explain made for each episode (its first step), for ingestion to resolve."""
    with db.session_factory(engine)() as session:
        agent_id = session.scalars(select(Agent.id).where(Agent.name == "bench")).one()
        version_id = session.scalars(select(Version.id).where(Version.agent_id == agent_id)).one()
        now = datetime.now(UTC)
        session.execute(insert(Statement), [
            {"agent_id": agent_id, "version_id": version_id, "episode_id": ep.episode_id,
             "step": 0, "method": "introspection", "chosen": ep.steps[0]["action"],
             "probabilities": {"introspection": {a: 0.5 for a in ACTIONS}},
             "p_introspection": 0.5,
             "created_at": now, "expires_at": now + timedelta(days=1)} for ep in episodes])
        session.commit()


def without_calibration(engine: Engine, episodes: list[EpisodeIn], batch: int) -> float:
    """The service path with calibration's scoring turned off: the same-run baseline of its
    cost (the target: the path with it keeps at least 70% of this throughput)."""
    scoring.ENABLED = False
    try:
        return service_path(engine, episodes, batch)
    finally:
        scoring.ENABLED = True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=3000)
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--batch", type=int, nargs="+", default=[1, 100])
    parser.add_argument("--repeat", type=int, default=3, help="runs of each path; best counts")
    parser.add_argument("--http", action=argparse.BooleanOptionalAction, default=True,
                        help="also post the episodes to a running server (xrl serve)")
    add_docs_flag(parser)
    args = parser.parse_args()
    urls = {"sqlite": f"sqlite:///{Path(tempfile.mkdtemp()) / 'ingest.db'}"}
    if os.environ.get("XRL_TEST_DATABASE_URL", "").startswith("postgresql"):
        urls["postgresql"] = os.environ["XRL_TEST_DATABASE_URL"]
    report = Report("ingest", "Episode ingestion (`bench/ingest.py`)", docs=args.docs)
    report.note(f"{args.episodes} episodes of {args.steps} steps (batch 1: at most 500); "
                f"best of {args.repeat} runs")
    report.table("database", "episodes per request", "service ep/s", "raw ep/s", "ratio",
                 "at best", "no calib. ep/s", "calib. ratio",
                 *(("HTTP ep/s", "HTTP / raw") if args.http else ()))
    for name, url in urls.items():
        for batch in args.batch:
            n = args.episodes if batch > 1 else min(args.episodes, 500)
            setup(url)
            engine = db.make_engine(url)
            episodes = make_episodes(n, args.steps, 1)
            service_path(engine, episodes, len(episodes))  # makes the memory-count rows too
            add_statements(engine, episodes)
            batches = raw_batches(engine, episodes, batch)
            with engine.begin() as conn:
                conn.execute(text("ANALYZE"))
            t_service = t_raw = t_http = t_least = t_nocal = float("inf")
            for _ in range(args.repeat):  # alternating, so that all see the same machine
                clear_episodes(engine)
                t_service = min(t_service, service_path(engine, episodes, batch))
                clear_episodes(engine)
                t_nocal = min(t_nocal, without_calibration(engine, episodes, batch))
                clear_episodes(engine)
                t_raw = min(t_raw, raw_path(engine, batches))
                t_least = min(t_least, least_python(episodes, batch))
                if args.http:
                    clear_episodes(engine)
                    t_http = min(t_http, http_path(url, episodes, batch))
            engine.dispose()
            http = (f"{n / t_http:.0f}", f"{t_raw / t_http:.0%}") if args.http else ()
            report.row(name, batch, f"{n / t_service:.0f}", f"{n / t_raw:.0f}",
                       f"{t_raw / t_service:.0%}", f"{t_raw / (t_raw + t_least):.0%}",
                       f"{n / t_nocal:.0f}", f"{t_nocal / t_service:.0%}", *http)
    report.save()


if __name__ == "__main__":
    main()
