"""The test database: `XRL_TEST_DATABASE_URL` (PostgreSQL in CI's second pass) or a SQLite file.

Migrating a database with Alembic takes 0.5-1 s, so each test process (an xdist worker, or
the one pytest) migrates a template once and every test gets a copy of it: a copied file on
SQLite, `CREATE DATABASE ... TEMPLATE` on PostgreSQL, where each call makes a database of its
own (named after the worker, so workers never share one). The migrations themselves still run
up and down for real in tests/service/test_service_migrations.py and
tests/deploy/test_migrations.py, which ask for a database that is not migrated.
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
from sqlalchemy.engine import URL, make_url
from sqlalchemy.pool import NullPool

from service import db

_sqlite_template: Path | None = None
_postgres_template: str | None = None
_counter = itertools.count()
_created: list[str] = []
"""URLs of the PostgreSQL databases this process made, dropped by `drop_all`."""


def empty_database(folder: Path, migrate: bool = True) -> str:
    """The URL of an empty database of its own, migrated to head unless `migrate` is False.

    With `XRL_TEST_DATABASE_URL` set, a new database on that server; otherwise the SQLite file
    `folder/data/xrl.db`.
    """
    url = os.environ.get("XRL_TEST_DATABASE_URL")
    if url:
        return _new_postgres_database(make_url(url), migrate)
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
    """Drop a PostgreSQL database `empty_database` made (its connections ended first); a
    SQLite file goes with its test's folder."""
    if url in _created:
        _created.remove(url)
        _admin(make_url(url), f'DROP DATABASE IF EXISTS "{make_url(url).database}" WITH (FORCE)')


def drop_all() -> None:
    """Drop every PostgreSQL database this process made (at the end of the session)."""
    for url in [*_created, *([_postgres_template] if _postgres_template else [])]:
        _admin(make_url(url), f'DROP DATABASE IF EXISTS "{make_url(url).database}" WITH (FORCE)')
    _created.clear()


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
    global _postgres_template
    prefix = f"{server.database}_{_worker()}"
    if migrate and _postgres_template is None:
        template = server.set(database=f"{prefix}_template")
        _admin(server, f'DROP DATABASE IF EXISTS "{template.database}" WITH (FORCE)')
        _admin(server, f'CREATE DATABASE "{template.database}"')
        url = template.render_as_string(hide_password=False)
        db.upgrade(url)  # its engine is disposed: nobody is connected to the template
        _postgres_template = url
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
    return url
