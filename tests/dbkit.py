"""The test database: `XRL_TEST_DATABASE_URL` (PostgreSQL in CI's second pass) or a SQLite file.

Migrating a database with Alembic takes 0.5-1 s, so each test process (an xdist worker, or
the one pytest) migrates a template once and every test gets a copy of it: a copied file on
SQLite, `CREATE DATABASE ... TEMPLATE` on PostgreSQL, where each call makes a database of its
own (named after the worker, so workers never share one). The migrations themselves still run
up and down for real in tests/service/test_service_migrations.py and
tests/deploy/test_migrations.py, which ask for a database that is not migrated.

On PostgreSQL, making a copy and dropping it costs about 0.25 s a test; emptying one, over
a connection kept to it, a tenth of that. So a migrated database a test is done with
(`release`: tests/conftest.py calls it after each test for the databases made during it) is
emptied and handed to the next test that asks, when its schema is still the template's (a
test may migrate it down and up again); otherwise it is dropped. Emptied means as a fresh
copy would be: every table empty, every sequence back at its start, nobody else connected.
"""

from __future__ import annotations

import atexit
import itertools
import os
import shutil
import sqlite3
import tempfile
from pathlib import Path

from sqlalchemy import create_engine
from sqlalchemy.engine import URL, Connection, make_url
from sqlalchemy.exc import DBAPIError
from sqlalchemy.pool import NullPool

from service import db

_sqlite_template: Path | None = None
_postgres_template: str | None = None
_postgres_schema: str | None = None
"""The template's `_SCHEMA` digest: a released database with another one is not reused."""
_counter = itertools.count()
_created: list[str] = []
"""URLs of the PostgreSQL databases this process made and has not released."""
_migrated: set[str] = set()
"""Those of them that were handed out migrated (copies of the template)."""
_free: list[str] = []
"""Released migrated databases, emptied, for the next test that asks."""


def empty_database(folder: Path, migrate: bool = True) -> str:
    """The URL of an empty database of its own, migrated to head unless `migrate` is False.

    With `XRL_TEST_DATABASE_URL` set, a new database on that server; otherwise the SQLite file
    `folder/data/xrl.db`.
    """
    url = os.environ.get("XRL_TEST_DATABASE_URL")
    if url:
        return _new_postgres_database(make_url(url), migrate)
    return sqlite_database(folder, migrate)


def sqlite_database(folder: Path, migrate: bool = True) -> str:
    """The SQLite file `folder/data/xrl.db`, migrated to head unless `migrate` is False, on
    every pass: for the tests whose subject is not the database (connections, workers,
    signals), which the PostgreSQL pass would only run again the same way."""
    path = folder / "data" / "xrl.db"
    url = f"sqlite:///{path}"
    if migrate:
        if path.exists():  # asked again for the same folder: the database there, migrated
            db.upgrade(url)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(_sqlite_migrated(), path)
    return url


def drop_database(url: str) -> None:
    """Give back a PostgreSQL database `empty_database` made: emptied for the next test when
    it was migrated and still has the template's schema, else dropped (its connections are
    ended first, either way). A SQLite file goes with its test's folder."""
    if url not in _created:
        return
    _created.remove(url)
    if url in _migrated:
        _migrated.discard(url)
        if _emptied(url):
            _free.append(url)
            return
    _drop(url)


def created() -> frozenset[str]:
    """The PostgreSQL databases out now: `release(created())` after a test gives back those
    made during it."""
    return frozenset(_created)


def release(before: frozenset[str]) -> None:
    """Give back (`drop_database`) the PostgreSQL databases made since `created()` was
    `before`."""
    for url in [u for u in _created if u not in before]:
        drop_database(url)


def drop_all() -> None:
    """Drop every PostgreSQL database this process made (at the end of the session)."""
    for url in [*_created, *_free, *([_postgres_template] if _postgres_template else [])]:
        _drop(url)
    _created.clear()
    _free.clear()
    _migrated.clear()


def _drop(url: str) -> None:
    _disconnect(url)
    _admin(make_url(url), f'DROP DATABASE IF EXISTS "{make_url(url).database}" WITH (FORCE)')


_EMPTY = """
DO $reset$
DECLARE
  t record;
  filled text[] := '{}';
  found boolean;
BEGIN
  PERFORM pg_terminate_backend(pid) FROM pg_stat_activity
    WHERE datname = current_database() AND pid <> pg_backend_pid()
      AND backend_type = 'client backend';  -- not autovacuum, which gives way by itself
  FOR t IN SELECT quote_ident(tablename) AS name FROM pg_tables
           WHERE schemaname = 'public' AND tablename <> 'alembic_version' LOOP
    EXECUTE 'SELECT EXISTS (SELECT FROM ' || t.name || ')' INTO found;
    IF found THEN
      filled := filled || t.name;
    END IF;
  END LOOP;
  -- TRUNCATE only what holds rows: it makes new files for each table, slower than a look.
  IF cardinality(filled) > 0 THEN
    EXECUTE 'TRUNCATE ' || array_to_string(filled, ', ') || ' CASCADE';
  END IF;
  -- Every sequence as CREATE DATABASE copied it, used or not (a rolled-back insert uses one).
  PERFORM setval(s.seqrelid, s.seqstart, false) FROM pg_sequence s
    JOIN pg_class c ON c.oid = s.seqrelid JOIN pg_namespace n ON n.oid = c.relnamespace
    WHERE n.nspname = 'public';
END
$reset$
"""
"""Empty a database as a fresh copy of the template is: nobody else connected, no rows,
sequences at their start. (No `%` in it: the driver would read one as a parameter.)"""

_SCHEMA = """
SELECT md5(string_agg(item, chr(10) ORDER BY item)) FROM (
  SELECT 'col ' || c.relname || ' ' || row_number() OVER (PARTITION BY c.oid ORDER BY a.attnum)
         || ' ' || a.attname || ' ' || format_type(a.atttypid, a.atttypmod) || ' '
         || a.attnotnull || ' ' || coalesce(pg_get_expr(d.adbin, d.adrelid), '')
    FROM pg_attribute a JOIN pg_class c ON c.oid = a.attrelid
    JOIN pg_namespace n ON n.oid = c.relnamespace
    LEFT JOIN pg_attrdef d ON d.adrelid = a.attrelid AND d.adnum = a.attnum
    WHERE n.nspname = 'public' AND a.attnum > 0 AND NOT a.attisdropped
  UNION ALL SELECT 'rel ' || c.relname || ' ' || c.relkind::text FROM pg_class c
    JOIN pg_namespace n ON n.oid = c.relnamespace WHERE n.nspname = 'public'
  UNION ALL SELECT 'con ' || c.relname || ' ' || k.conname || ' ' || pg_get_constraintdef(k.oid)
    FROM pg_constraint k JOIN pg_class c ON c.oid = k.conrelid
    JOIN pg_namespace n ON n.oid = c.relnamespace WHERE n.nspname = 'public'
  UNION ALL SELECT 'idx ' || pg_get_indexdef(i.indexrelid) FROM pg_index i
    JOIN pg_class c ON c.oid = i.indrelid JOIN pg_namespace n ON n.oid = c.relnamespace
    WHERE n.nspname = 'public'
  UNION ALL SELECT 'trg ' || pg_get_triggerdef(t.oid) FROM pg_trigger t WHERE NOT t.tgisinternal
  UNION ALL SELECT 'fn ' || p.oid::regprocedure::text FROM pg_proc p
    JOIN pg_namespace n ON n.oid = p.pronamespace WHERE n.nspname = 'public'
  UNION ALL SELECT 'enum ' || t.typname || ' ' || e.enumsortorder || ' ' || e.enumlabel
    FROM pg_enum e JOIN pg_type t ON t.oid = e.enumtypid
  UNION ALL SELECT 'version ' || version_num FROM alembic_version
) AS parts(item)
"""
"""A digest of a database's schema (tables, columns in order, constraints, indexes, triggers,
functions, enums) and its migration: equal to the template's, the database is one again."""


_CATALOG = """
SELECT concat_ws(' ',
  (SELECT count(*) || ':' || max(a.xmin::text::bigint) FROM pg_attribute a
     JOIN pg_class c ON c.oid = a.attrelid WHERE c.relnamespace = 'public'::regnamespace),
  (SELECT count(*) || ':' || coalesce(max(xmin::text::bigint), 0) FROM pg_constraint
     WHERE connamespace = 'public'::regnamespace),
  (SELECT count(*) || ':' || coalesce(max(i.xmin::text::bigint), 0) FROM pg_index i
     JOIN pg_class c ON c.oid = i.indexrelid WHERE c.relnamespace = 'public'::regnamespace),
  (SELECT count(*) || ':' || coalesce(max(xmin::text::bigint), 0) FROM pg_type
     WHERE typnamespace = 'public'::regnamespace),
  (SELECT count(*) || ':' || coalesce(max(xmin::text::bigint), 0) FROM pg_enum),
  (SELECT count(*) || ':' || coalesce(max(xmin::text::bigint), 0) FROM pg_trigger),
  (SELECT count(*) || ':' || coalesce(max(xmin::text::bigint), 0) FROM pg_proc
     WHERE pronamespace = 'public'::regnamespace),
  (SELECT string_agg(version_num, ',') FROM alembic_version))
"""
"""A quick stamp of the catalog rows that make up the schema: any DDL adds rows with a newer
transaction id (xmin) or removes some, so an unchanged stamp is an unchanged schema; TRUNCATE
and setval touch none of them. A changed stamp is checked against `_SCHEMA` in full."""

_stamps: dict[str, str] = {}
"""The `_CATALOG` stamp of each database at the template's schema (a copy has the template's:
CREATE DATABASE copies the catalogs as they are)."""
_connections: dict[str, Connection] = {}
"""A connection kept to each migrated database (idle between tests, holding no lock), so that
emptying one needs no new backend."""


def _schema(conn: Connection) -> str:
    return str(conn.exec_driver_sql(_SCHEMA).scalar_one())


def _emptied(url: str) -> bool:
    """Empty `url` for another test; False (nothing changed) if its schema is not the
    template's, or if emptying it fails."""
    try:
        if url not in _connections:
            engine = create_engine(url, isolation_level="AUTOCOMMIT", poolclass=NullPool)
            _connections[url] = engine.connect()
        conn = _connections[url]
        stamp = str(conn.exec_driver_sql(_CATALOG).scalar_one())
        if stamp != _stamps.get(url, _stamps.get(_postgres_template or "")):
            if _schema(conn) != _postgres_schema:  # migrated down, or up another way
                return False
            _stamps[url] = stamp  # the same schema again (down and up), in new rows
        conn.exec_driver_sql(_EMPTY)
        return True
    except DBAPIError:  # e.g. no alembic_version left after a test's downgrade
        return False


def _disconnect(url: str) -> None:
    conn = _connections.pop(url, None)
    _stamps.pop(url, None)
    if conn is not None:
        try:
            conn.close()
        except DBAPIError:
            pass
        conn.engine.dispose()


def _sqlite_migrated() -> Path:
    global _sqlite_template
    if _sqlite_template is None:
        folder = Path(tempfile.mkdtemp(prefix="xrl-test-template-"))
        atexit.register(shutil.rmtree, folder, ignore_errors=True)
        path = folder / "xrl.db"
        db.upgrade(f"sqlite:///{path}")
        # Everything into the main file (WAL mode), so a copy of that file alone is whole.
        with sqlite3.connect(path) as conn:
            conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        conn.close()
        _sqlite_template = path
    return _sqlite_template


def _worker() -> str:
    return os.environ.get("PYTEST_XDIST_WORKER", "main")


def _admin(server: URL, sql: str) -> None:
    """Run `sql` outside a transaction, connected to the server's `postgres` database."""
    engine = create_engine(server.set(database="postgres"), isolation_level="AUTOCOMMIT",
                           poolclass=NullPool)
    try:
        with engine.connect() as conn:
            conn.exec_driver_sql(sql)
    finally:
        engine.dispose()


def _new_postgres_database(server: URL, migrate: bool) -> str:
    global _postgres_template, _postgres_schema
    prefix = f"{server.database}_{_worker()}"
    if migrate and _postgres_template is None:
        template = server.set(database=f"{prefix}_template")
        _admin(server, f'DROP DATABASE IF EXISTS "{template.database}" WITH (FORCE)')
        _admin(server, f'CREATE DATABASE "{template.database}"')
        url = template.render_as_string(hide_password=False)
        db.upgrade(url)  # its engine is disposed: nobody is connected to the template
        engine = create_engine(url, poolclass=NullPool)
        try:
            with engine.connect() as conn:
                _postgres_schema = _schema(conn)
                _stamps[url] = str(conn.exec_driver_sql(_CATALOG).scalar_one())
        finally:
            engine.dispose()
        _postgres_template = url
    if migrate and _free:
        url = _free.pop()
        _created.append(url)
        _migrated.add(url)
        return url
    new = server.set(database=f"{prefix}_{next(_counter)}")
    _admin(server, f'DROP DATABASE IF EXISTS "{new.database}" WITH (FORCE)')
    if migrate:
        assert _postgres_template is not None
        # FILE_COPY: for a database this small, copying its files is quicker than writing
        # each block through the WAL (PostgreSQL 15's default), about 0.2 s against 0.35.
        _admin(server, f'CREATE DATABASE "{new.database}" '
                       f'TEMPLATE "{make_url(_postgres_template).database}" STRATEGY FILE_COPY')
    else:
        _admin(server, f'CREATE DATABASE "{new.database}"')
    url = new.render_as_string(hide_password=False)
    _created.append(url)
    if migrate:
        _migrated.add(url)
    return url
