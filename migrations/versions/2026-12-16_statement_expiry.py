"""Statement expiry: per version, the count of statements that expired unresolved (their rows
are deleted), and a partial index that finds the unresolved statements past their time.

Revision ID: 9e4a6c1b2d35
Revises: ac6a6c9d8a32
Create Date: 2026-12-16 14:00:00.000000
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "9e4a6c1b2d35"
down_revision: str | None = "ac6a6c9d8a32"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

UNRESOLVED = sa.text("resolved_at IS NULL")


def upgrade() -> None:
    op.create_table(
        "expired_statements",
        sa.Column("version_id", sa.Integer(), nullable=False),
        sa.Column("count", sa.Integer(), nullable=False),
        sa.ForeignKeyConstraint(["version_id"], ["versions.id"],
                                name=op.f("fk_expired_statements_version_id_versions"),
                                ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("version_id", name=op.f("pk_expired_statements")),
    )
    op.create_index("ix_statements_unresolved_expires_at", "statements", ["expires_at"],
                    postgresql_where=UNRESOLVED, sqlite_where=UNRESOLVED)


def downgrade() -> None:
    # The expired statements' rows are gone already: their count goes with this table.
    op.drop_index("ix_statements_unresolved_expires_at", table_name="statements")
    op.drop_table("expired_statements")
