"""The test database: `XRL_TEST_DATABASE_URL` (PostgreSQL in CI's second pass) or a SQLite file."""

from __future__ import annotations

import os
from pathlib import Path

from service import db


def empty_database(folder: Path, migrate: bool = True) -> str:
    """The URL of an empty database, migrated to head unless `migrate` is False.

    With `XRL_TEST_DATABASE_URL` set, that database is migrated down to nothing first, so
    every test starts empty; otherwise a new SQLite file under `folder` is used.
    """
    url = os.environ.get("XRL_TEST_DATABASE_URL")
    if url:
        db.downgrade(url, "base")
    else:
        url = f"sqlite:///{folder / 'data' / 'xrl.db'}"
    if migrate:
        db.upgrade(url)
    return url
