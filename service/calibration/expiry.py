"""Expiry: the statements whose episode did not come within `XRL_STATEMENT_TTL_S` are added to
their version's count of unresolved statements (`expired_statements`) and their rows deleted,
in one transaction per batch, so the table holds only what may still be resolved or was.

Every worker runs it now and then (`expire_periodically`), and `xrl db expire-statements` runs
it once. Two expiries at once never count a statement twice: on PostgreSQL a batch takes its
rows with FOR UPDATE SKIP LOCKED (the other takes other rows) and counts only the rows its
DELETE ... RETURNING gave back; SQLite runs one writer at a time. A statement resolved at the
same moment is either resolved (its row no longer matches) or deleted first (the episode's
UPDATE no longer finds it), never both. Running it again finds nothing more to do.
"""

from __future__ import annotations

import asyncio
import logging
import random
from collections import Counter
from datetime import datetime
from typing import Any

from sqlalchemy import Engine, delete, select, text
from sqlalchemy.engine import Connection
from starlette.concurrency import run_in_threadpool

from service.calibration.scoring import core_table
from service.models import Statement, utcnow
from service.runtime.observability import STATEMENTS, child

log = logging.getLogger("xrl.calibration")

BATCH = 1000
"""Statements expired per transaction: a long backlog goes in short transactions."""

_TABLE = core_table(Statement)
_TALLY = text(
    "INSERT INTO expired_statements (version_id, count) VALUES (:version_id, :count) "
    "ON CONFLICT (version_id) DO UPDATE SET count = expired_statements.count + excluded.count")


def _take(now: datetime, limit: int) -> Any:
    """DELETE up to `limit` unresolved statements expired by `now`, returning their versions.
    The partial index on expires_at (unresolved rows only) finds them."""
    s = _TABLE.c
    due = (select(s.id).where(s.resolved_at.is_(None), s.expires_at < now)
           .order_by(s.expires_at).limit(limit).with_for_update(skip_locked=True))
    return delete(_TABLE).where(s.id.in_(due)).returning(s.version_id)


def expire_batch(conn: Connection, now: datetime, limit: int = BATCH) -> int:
    """In `conn`'s transaction: up to `limit` expired statements counted and deleted; how many."""
    versions = conn.execute(_take(now, limit)).scalars().all()
    if versions:  # versions in one order: two transactions lock their counts alike
        conn.execute(_TALLY, [{"version_id": v, "count": n}
                              for v, n in sorted(Counter(versions).items())])
    return len(versions)


def expire(engine: Engine, now: datetime | None = None, limit: int = BATCH) -> int:
    """Every statement expired by `now` (default: the present), a batch a transaction; returns
    how many this call expired."""
    now = now or utcnow()
    total = 0
    while True:
        with engine.begin() as conn:
            n = expire_batch(conn, now, limit)
        total += n
        if n < limit:
            break
    if total:
        child(STATEMENTS, "expired").inc(total)
    return total


async def expire_periodically(engine: Engine, interval_s: float) -> None:
    """`expire` about every `interval_s` (between half and one and a half of it, at random, so
    workers started together spread out), in the thread pool, until cancelled."""
    while True:
        await asyncio.sleep(interval_s * random.uniform(0.5, 1.5))
        try:
            n = await run_in_threadpool(expire, engine)
        except Exception:  # the database away for a while: the next run tries again
            log.exception("expiring statements failed; trying again in %.0f s", interval_s)
            continue
        if n:
            log.info("expired %d statements whose episodes never came", n)
