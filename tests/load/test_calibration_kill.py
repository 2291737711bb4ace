"""Faults: a server SIGKILLed while robots ask /explain with episode ids. Every statement whose
answer was a 200 is in the database after the restart (the answer waits for the commit)."""

from __future__ import annotations

import threading
import time

import httpx
from loadkit import AUTH, create_tabular_agent, fresh_database, start_server, stop_server
from sqlalchemy import select

from service import db
from service.models import Statement

ACTIONS = ["a", "b", "c"]


def test_every_answered_statement_survives_a_sigkill(tmp_path):
    url = fresh_database(tmp_path)
    server = start_server(url, tmp_path / "server-0.log", workers=1)
    create_tabular_agent(server.url, "robot", 5, ACTIONS, [[0.5, 0.6, 0.7]] * 5)
    answered: list[tuple[str, int]] = []
    lock = threading.Lock()
    stop = threading.Event()

    def robot(k: int) -> None:
        # A robot's key: an episode_id records statements, a write.
        with httpx.Client(base_url=server.url, timeout=10, headers=AUTH) as c:
            for step in range(100_000):
                if stop.is_set():
                    return
                try:
                    r = c.post("/explain", json={"agent": "robot", "state": step % 5,
                                                 "episode_id": f"ep-{k}", "step": step})
                except httpx.HTTPError:
                    return  # the server died under it
                if r.status_code == 200:
                    with lock:
                        answered.append((f"ep-{k}", step))

    threads = [threading.Thread(target=robot, args=(k,)) for k in range(8)]
    for t in threads:
        t.start()
    deadline = time.monotonic() + 120
    while len(answered) < 300 and time.monotonic() < deadline:  # in the thick of it
        time.sleep(0.05)
    server.proc.kill()
    server.proc.wait()
    stop.set()
    for t in threads:
        t.join()
    assert len(answered) >= 300
    server = start_server(url, tmp_path / "server-1.log", workers=1)
    try:
        engine = db.make_engine(url)
        with engine.connect() as conn:
            stored = set(conn.execute(select(Statement.episode_id, Statement.step)).all())
        engine.dispose()
        missing = [a for a in answered if a not in stored]
        assert not missing, f"{len(missing)} answered statements lost, e.g. {missing[:5]}"
        r = httpx.get(f"{server.url}/v1/agents/robot/calibration", timeout=10)
        assert r.json()["statements"]["recorded"] == len(stored)
    finally:
        stop_server(server)
