"""Study participants: the ones a study's owner invited, each with the SHA-256 of the token
that lets them (and only them) ask for and rate their trials.

Revision ID: 4b7d2e9f1c60
Revises: 9e4a6c1b2d35
Create Date: 2026-12-18 15:00:00.000000
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "4b7d2e9f1c60"
down_revision: str | None = "9e4a6c1b2d35"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "study_participants",
        sa.Column("study_id", sa.Integer(), nullable=False),
        sa.Column("participant", sa.String(length=128), nullable=False),
        sa.Column("token_sha256", sa.String(length=64), nullable=False),
        sa.Column("id", sa.Integer(), autoincrement=True, nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("updated_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(["study_id"], ["studies.id"],
                                name=op.f("fk_study_participants_study_id_studies"),
                                ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_study_participants")),
        sa.UniqueConstraint("study_id", "participant",
                            name=op.f("uq_study_participants_study_id_participant")),
        sa.UniqueConstraint("token_sha256", name=op.f("uq_study_participants_token_sha256")),
    )


def downgrade() -> None:
    op.drop_table("study_participants")
