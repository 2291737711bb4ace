"""Faults: a server killed in the middle of uploads."""

from __future__ import annotations

import hashlib
import io
import random
import threading
import time

import httpx
import numpy as np
from loadkit import AUTH, create_tabular_agent, fresh_database, start_server, stop_server
from sqlalchemy import select

from service import db
from service.models import Agent, Artifact, Episode, Version

N_STATES, ACTIONS = 50_000, ["a", "b", "c"]


def big_version(rng: np.random.Generator) -> dict:
    shape = (N_STATES, len(ACTIONS))
    return {"q_table": rng.random(shape).round(4).tolist(),
            "p_table": rng.random(shape).round(4).tolist(),
            "t_total": np.full(shape, 10).tolist(), "t_success": np.full(shape, 5).tolist(),
            "aliases": ["production"]}


def big_batch(rng: random.Random, prefix: str, n: int = 1500) -> dict:
    return {"episodes": [{"episode_id": f"{prefix}-{k}", "success": rng.random() < 0.5,
                          "steps": [{"state": rng.randrange(N_STATES),
                                     "action": rng.choice(ACTIONS)} for _ in range(10)]}
                         for k in range(n)]}


def post_in_background(url: str, path: str, body: dict) -> threading.Thread:
    def send() -> None:
        try:
            httpx.post(f"{url}{path}", json=body, headers=AUTH, timeout=60)
        except httpx.HTTPError:
            pass  # the server dies under it: that is the point

    t = threading.Thread(target=send)
    t.start()
    return t


def check_registry_is_whole(database_url: str) -> tuple[int, int]:
    """Every version has all its tables, intact; memory counts equal the episodes' replay."""
    engine = db.make_engine(database_url)
    versions = episodes = 0
    with db.session_factory(engine)() as session:
        agent = session.scalars(select(Agent).where(Agent.name == "crash")).one()
        for version in session.scalars(select(Version).where(Version.agent_id == agent.id)):
            versions += 1
            arts = {a.kind: a for a in session.scalars(
                select(Artifact).where(Artifact.version_id == version.id))}
            # Version 1 was made with a Q-table only; every big upload carries all four tables.
            required = {"q_table"} if version.number == 1 else {
                "q_table", "p_table", "t_total", "t_success"}
            assert required <= set(arts), (version.number, sorted(arts))
            tables = {}
            for kind, art in arts.items():
                assert hashlib.sha256(art.data).hexdigest() == art.sha256, (version.number, kind)
                tables[kind] = np.load(io.BytesIO(art.data), allow_pickle=False)
                assert tables[kind].shape == (N_STATES, len(ACTIONS))
            # The upload's own counts (10 and 5 everywhere) plus exactly the recorded episodes.
            replay_total = np.full((N_STATES, len(ACTIONS)), 10 if version.number > 1 else 0)
            replay_success = replay_total // 2
            for ep in session.scalars(select(Episode).where(Episode.version_id == version.id)):
                episodes += 1
                assert len(ep.pairs) == ep.n_steps == 10
                for s, a in ep.pairs:
                    replay_total[s, a] += 1
                    replay_success[s, a] += ep.success
            shape = (N_STATES, len(ACTIONS))
            zeros = np.zeros(shape, np.int64)
            np.testing.assert_array_equal(tables.get("t_total", zeros), replay_total)
            np.testing.assert_array_equal(tables.get("t_success", zeros), replay_success)
    engine.dispose()
    return versions, episodes


def test_sigkill_in_the_middle_of_uploads_leaves_nothing_half_written(tmp_path):
    url = fresh_database(tmp_path)
    rng, prng = np.random.default_rng(0), random.Random(0)
    server = start_server(url, tmp_path / "server-0.log", workers=1)
    create_tabular_agent(server.url, "crash", N_STATES, ACTIONS,
                         np.zeros((N_STATES, len(ACTIONS))).tolist())
    stop_server(server)
    # Kill at different moments: while the body is still arriving, while it is parsed, while
    # the transaction writes and commits.
    for trial, delay in enumerate([0.05, 0.3, 0.8, 1.5, 2.5]):
        server = start_server(url, tmp_path / f"server-{trial + 1}.log", workers=1)
        threads = [post_in_background(server.url, "/v1/agents/crash/versions", big_version(rng)),
                   post_in_background(server.url, "/v1/agents/crash/episodes",
                                      big_batch(prng, f"t{trial}"))]
        time.sleep(delay)
        server.proc.kill()
        server.proc.wait()
        for t in threads:
            t.join()
        check_registry_is_whole(url)
    # The service comes back on the same database and serves whatever was committed.
    server = start_server(url, tmp_path / "server-last.log", workers=1)
    try:
        versions, _ = check_registry_is_whole(url)
        r = httpx.post(f"{server.url}/explain", json={"agent": "crash", "state": 7}, timeout=30)
        assert r.status_code == 200, r.text
        # A later upload still works and is counted once.
        batch = big_batch(prng, "after", n=20)
        first = httpx.post(f"{server.url}/v1/agents/crash/episodes", json=batch,
                           headers=AUTH, timeout=60)
        again = httpx.post(f"{server.url}/v1/agents/crash/episodes", json=batch,
                           headers=AUTH, timeout=60)
        assert first.json()["recorded"] == 20 and again.json()["already_recorded"] == 20
    finally:
        stop_server(server)
    assert versions >= 1
    check_registry_is_whole(url)
