"""Is a loaded agent still current? Each request reads its agent's stamp row after it arrived.

Every request must see a version committed before it was sent, on any worker, so the loaded
agents of a worker are checked against the agent's `stamp` (versions, aliases) and
`memory_stamp` (episodes) for every request. Reading them is cheap in the way each database
allows: on SQLite only when the database changed (`SqliteStamps`), on PostgreSQL one query for
all the requests waiting together (`CoalescedStamps`). Sync code reads them on a pooled
connection (`pooled_stamps`).
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import threading
from typing import Any

from sqlalchemy import Engine, bindparam, select
from sqlalchemy.exc import DataError, OperationalError

from service.models import Agent

# created_at tells a deleted agent from a new one of the same name: SQLite reuses row ids.
STAMP = (select(Agent.id, Agent.stamp, Agent.memory_stamp, Agent.created_at)
         .where(Agent.name == bindparam("name")))


def pooled_stamps(engine: Engine, name: str) -> Any:
    """The stamp row (id, stamp, memory_stamp, created_at) of an agent, read now on a pooled
    connection: for sync code, which runs in a thread pool."""
    with engine.connect() as pooled:
        return pooled.execute(STAMP, {"name": name}).first()


class SqliteStamps:
    """SQLite: the stamp rows for requests on the event loop, read again only when the
    database changed.

    The event loop keeps a connection open in autocommit: no pool checkout, no ROLLBACK
    on return, no old snapshot. SQLite tells a connection whether any other one committed
    since it last asked (PRAGMA data_version, a look at the WAL index in shared memory,
    other processes included), and this one only reads; the version is asked before the
    rows are read, so a commit in between makes the next request read them again. A
    failed read drops the connection; the error goes on to the 503 handler and the next
    request connects afresh.
    """

    MAX_NAMES = 1024
    """Names remembered between commits: bounded, and only names of agents that exist (a
    name that matches no agent is looked up again each time, never kept)."""

    def __init__(self, engine: Engine):
        self.engine = engine
        self._local = threading.local()

    def get(self, name: str) -> Any:
        conn = getattr(self._local, "conn", None)
        if conn is not None and not self._still_there(conn):
            conn = None
        if conn is None:
            conn = self.engine.connect().execution_options(isolation_level="AUTOCOMMIT")
            self._local.conn = conn
            self._local.seen = (None, {})
        try:
            sqlite: Any = conn.connection.driver_connection
            version = sqlite.execute("PRAGMA data_version").fetchone()[0]
            seen_version, rows = self._local.seen
            if version != seen_version:
                rows = {}
                self._local.seen = (version, rows)
            row = rows.get(name)
            if row is None:
                row = conn.execute(STAMP, {"name": name}).first()
                if row is not None:
                    if len(rows) >= self.MAX_NAMES:
                        rows.clear()
                    rows[name] = row
            return row
        except Exception:
            self._local.conn = None
            conn.invalidate()
            raise

    def _still_there(self, conn: Any) -> bool:
        # The pool's checkout check (service.db) sees a vanished SQLite file only on
        # checkout; a kept connection would go on reading the unlinked file.
        path = self.engine.url.database
        if not path or path == ":memory:" or os.path.exists(path):
            return True
        self._local.conn = None
        conn.invalidate()
        return False


class _Refused:
    """The error of the one name, among those queried together, that the database refused."""

    def __init__(self, error: Exception):
        self.error = error


class CoalescedStamps:
    """PostgreSQL: the stamp rows of every agent that requests waiting at the same time ask
    about, in one query on an asynchronous connection of the event loop.

    A query is a network round trip, which on the same machine costs more than the rest of a
    cached answer. Requests that arrive while one query is out wait for the next, sent when it
    returns, so each request still gets rows read after it arrived (a version committed
    before the request was sent is seen, on every worker), and a loaded worker sends one
    query per round trip instead of one per request.
    """

    SQL = ("SELECT name, id, stamp, memory_stamp, created_at FROM agents "
           "WHERE name = ANY(%s)")

    def __init__(self, url: Any):
        self.conninfo = url.set(drivername="postgresql").render_as_string(hide_password=False)
        self._loop: asyncio.AbstractEventLoop | None = None
        self._conn: Any = None
        self._waiting: tuple[asyncio.Future[dict[str, Any]], set[str]] | None = None
        self._task: asyncio.Task[None] | None = None
        self.queries = 0
        """Queries sent (tests watch it)."""

    async def get(self, name: str) -> Any:
        loop = asyncio.get_running_loop()
        if loop is not self._loop:  # a new event loop (tests start several): start afresh
            self._loop, self._conn, self._waiting, self._task = loop, None, None, None
        if self._waiting is None:
            self._waiting = (loop.create_future(), set())
        rows, names = self._waiting
        names.add(name)
        if self._task is None:
            self._task = loop.create_task(self._run())
        row = (await rows).get(name)
        if isinstance(row, _Refused):
            raise row.error
        return row

    async def _run(self) -> None:
        try:
            while self._waiting is not None:
                rows, names = self._waiting
                self._waiting = None  # who comes now waits for the next query
                try:
                    rows.set_result(await self._query(sorted(names)))
                except Exception as e:  # every waiting request gets the error (a 503)
                    rows.set_exception(e)
        finally:
            self._task = None

    async def _query(self, names: list[str]) -> dict[str, Any]:
        import psycopg

        try:
            return await self._query_once(names)
        except DataError:
            if len(names) == 1:
                raise
        # One name the database refuses (the schema should have): each name alone, so only
        # the request that sent it fails, with its own error.
        rows: dict[str, Any] = {}
        for name in names:
            try:
                rows.update(await self._query_once([name]))
            except DataError as e:
                rows[name] = _Refused(e)
            except psycopg.Error as e:  # pragma: no cover - as _query_once raises them
                raise OperationalError(self.SQL, None, e) from e
        return rows

    async def _query_once(self, names: list[str]) -> dict[str, Any]:
        import psycopg

        try:
            if self._conn is None or self._conn.closed:
                self._conn = await psycopg.AsyncConnection.connect(
                    self.conninfo, autocommit=True, connect_timeout=10)
            cur = await self._conn.execute(self.SQL, (names,))
            self.queries += 1
            return {row[0]: row[1:] for row in await cur.fetchall()}
        except psycopg.DataError as e:  # this query's data, not the database: keep the link
            raise DataError(self.SQL, None, e) from e
        except psycopg.Error as e:
            conn, self._conn = self._conn, None
            if conn is not None:
                with contextlib.suppress(Exception):
                    await conn.close()
            # As the pool's errors are: the 503 handler answers it, the next query reconnects.
            raise OperationalError(self.SQL, None, e) from e
