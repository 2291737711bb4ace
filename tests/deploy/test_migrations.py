"""The migrations and the ORM models describe the same schema, on SQLite and PostgreSQL."""

from __future__ import annotations

from pathlib import Path

import pytest
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from dbkit import empty_database

from service import db
from service.models import Base


@pytest.fixture
def database_url(tmp_path: Path) -> str:
    return empty_database(tmp_path, migrate=False)


def test_upgrade_downgrade_upgrade_leaves_no_difference_with_the_models(database_url):
    db.upgrade(database_url)
    db.downgrade(database_url, "base")
    db.upgrade(database_url)
    engine = db.make_engine(database_url)
    with engine.connect() as conn:
        ctx = MigrationContext.configure(conn, opts={"compare_type": True})
        diff = compare_metadata(ctx, Base.metadata)
    engine.dispose()
    assert diff == [], f"models and migrations disagree; write a migration for: {diff}"


def test_the_check_notices_a_model_without_a_migration(database_url):
    from sqlalchemy import Column, Integer, MetaData, Table

    db.upgrade(database_url)
    models = MetaData()
    for table in Base.metadata.tables.values():
        table.to_metadata(models)
    Table("not_migrated", models, Column("id", Integer, primary_key=True))
    engine = db.make_engine(database_url)
    with engine.connect() as conn:
        diff = compare_metadata(MigrationContext.configure(conn), models)
    engine.dispose()
    assert [d[0] for d in diff] == ["add_table"]
