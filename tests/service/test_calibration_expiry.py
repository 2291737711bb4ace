"""Expiry of the statements whose episode never came: counted as unresolved once, their rows
deleted, by the service now and then, by `xrl db expire-statements`, and by two workers at
once without counting any twice (SQLite, and PostgreSQL in the suite's second pass)."""

from __future__ import annotations

import threading
import time
from datetime import timedelta
from typing import Any

from fastapi.testclient import TestClient
from sqlalchemy import func, select
from test_calibration import NAV, by_method, calibration, explain, report
from typer.testing import CliRunner

from service import db
from service.app import create_app
from service.calibration.expiry import expire, expire_batch
from service.calibration.statements import statement_rows
from service.cli import app as cli
from service.demo import register_navigation
from service.explain.answer import explain as made
from service.explain.questions import ask
from service.models import ExpiredStatements, Statement, utcnow
from service.settings import Settings, get_settings


def rows_left(engine: Any) -> int:
    with engine.connect() as conn:
        return int(conn.execute(select(func.count()).select_from(Statement)).scalar_one())


def expired_counted(engine: Any) -> int:
    with engine.connect() as conn:
        return int(conn.execute(select(func.coalesce(func.sum(ExpiredStatements.count), 0)))
                   .scalar_one())


def expired_metric(client: TestClient) -> float:
    for line in client.get("/metrics").text.splitlines():
        if line.startswith('xrl_calibration_statements_total{status="expired"}'):
            return float(line.split()[-1])
    return 0.0


def test_expired_statements_are_counted_once_and_their_rows_deleted(app, client, demo,
                                                                     database_url, monkeypatch):
    writer = app.state.calibration.writer
    explain(client, agent=NAV, state="room 0", episode_id="e1", step=0)  # resolved below
    explain(client, agent=NAV, state="room 0", episode_id="e2", step=0)  # still pending
    writer.ttl = timedelta(0)  # past their time as soon as they are recorded
    for k in range(3):
        explain(client, agent=NAV, state="room 2", episode_id=f"late-{k}", step=0)
    # An episode that comes after its statement expired resolves nothing.
    report(client, NAV, [{"episode_id": e, "success": True,
                          "steps": [{"state": 0, "action": "right"}]} for e in ("e1", "late-0")])
    counts = {"recorded": 5, "resolved": 1, "pending": 1, "unresolved": 3}
    before = calibration(client, NAV)
    assert before["statements"] == counts
    assert by_method(before, "statements")["introspection"]["n"] == 1
    engine = app.state.engine
    metric = expired_metric(client)
    assert expire(engine) == 3
    assert rows_left(engine) == 2 and expired_counted(engine) == 3
    after = calibration(client, NAV)
    assert after == before  # the same numbers, from the count instead of the rows
    assert expire(engine) == 0  # nothing more to do
    assert calibration(client, NAV) == before
    assert expired_metric(client) == metric + 3
    # The CLI does the same on demand: e2, once its time has passed too.
    writer.ttl = timedelta(days=7)
    with engine.begin() as conn:
        conn.execute(Statement.__table__.update().where(Statement.episode_id == "e2")
                     .values(expires_at=utcnow() - timedelta(seconds=1)))
    monkeypatch.setenv("XRL_DATABASE_URL", database_url)
    get_settings.cache_clear()
    try:
        r = CliRunner().invoke(cli, ["db", "expire-statements"])
    finally:
        get_settings.cache_clear()
    assert r.exit_code == 0, r.output
    assert "expired 1 statement whose episodes never came" in r.output
    assert calibration(client, NAV)["statements"] == {"recorded": 5, "resolved": 1,
                                                      "pending": 0, "unresolved": 4}
    assert rows_left(engine) == 1


def test_the_service_expires_statements_now_and_then(database_url, nav_tables, tmp_path):
    app = create_app(Settings(database_url=database_url, statement_ttl_s=1e-6,
                              statement_expiry_interval_s=0.05,
                              live_dir=str(tmp_path / "live")))
    with TestClient(app) as client:
        with app.state.sessions() as session:
            register_navigation(session, NAV, 0.1, tables=nav_tables[NAV])
        for k in range(4):
            explain(client, agent=NAV, state="room 0", episode_id=f"gone-{k}", step=0)
        deadline = time.monotonic() + 10
        while rows_left(app.state.engine) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert rows_left(app.state.engine) == 0
        assert calibration(client, NAV)["statements"] == {"recorded": 4, "resolved": 0,
                                                          "pending": 0, "unresolved": 4}


def _expired_statements(app: Any, n: int, episode: str) -> None:
    """`n` statements (steps 0..n-1 of `episode`) recorded already past their time."""
    d, lv = app.state.cache.get(NAV, None, None)
    content = made(d, lv, ask(d, lv, [0], None, None, None, False))
    row = statement_rows(content, d.id, lv.id, episode, [0])[0]
    writer = app.state.calibration.writer
    writer.ttl = timedelta(0)
    writer.commit([{**row, "step": k} for k in range(n)])


def test_two_expiries_at_once_count_each_statement_once(app, client, demo, database_url):
    """Two workers (two engines): one holds its batch uncommitted while the other expires
    the rest; then four race each other in small batches. Every statement is counted once."""
    _expired_statements(app, 300, "a")
    first, second = db.make_engine(database_url), db.make_engine(database_url)
    now = utcnow()
    got: dict[str, int] = {}
    other = threading.Thread(target=lambda: got.update(n=expire(second, now, limit=50)))
    with first.begin() as conn:
        assert expire_batch(conn, now, limit=100) == 100
        other.start()
        time.sleep(0.3)  # the other is inside its own expiry meanwhile
        # (PostgreSQL: it skipped the rows held here and waits on the version's count;
        # SQLite: it waits for this transaction, one writer at a time.)
    other.join(timeout=30)
    assert not other.is_alive()
    assert got["n"] == 200
    assert rows_left(first) == 0 and expired_counted(first) == 300

    _expired_statements(app, 400, "b")
    engines = [db.make_engine(database_url) for _ in range(4)]
    start = threading.Barrier(len(engines))
    counts: list[int] = []

    def worker(engine: Any) -> None:
        start.wait()
        counts.append(expire(engine, utcnow(), limit=7))

    threads = [threading.Thread(target=worker, args=(e,)) for e in engines]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=60)
    assert sum(counts) == 400 and len(counts) == 4
    assert rows_left(first) == 0 and expired_counted(first) == 700
    assert calibration(client, NAV)["statements"] == {"recorded": 700, "resolved": 0,
                                                      "pending": 0, "unresolved": 700}
    for e in (first, second, *engines):
        e.dispose()
