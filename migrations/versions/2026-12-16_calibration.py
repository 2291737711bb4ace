"""Calibration: statements /explain made for named episodes, the sums they are scored by,
and each agent's hedge threshold.

Revision ID: 5d8b1e3f0a27
Revises: 5d8b1e3f6a20
Create Date: 2026-12-16 07:00:00.000000
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "5d8b1e3f0a27"
down_revision: str | None = "5d8b1e3f6a20"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("agents", schema=None) as batch_op:
        batch_op.add_column(sa.Column("hedge_ece", sa.Float(), nullable=True))
        batch_op.add_column(sa.Column("calibration_min_n", sa.Integer(), nullable=False,
                                      server_default="30"))
    op.execute("UPDATE agents SET hedge_ece = 0.15")
    op.create_table(
        "statements",
        sa.Column("id", sa.Integer(), autoincrement=True, nullable=False),
        sa.Column("agent_id", sa.Integer(), nullable=False),
        sa.Column("version_id", sa.Integer(), nullable=False),
        sa.Column("episode_id", sa.String(length=128), nullable=False),
        sa.Column("step", sa.Integer(), nullable=True),
        sa.Column("method", sa.String(length=16), nullable=False),
        sa.Column("chosen", sa.String(length=64), nullable=False),
        sa.Column("probabilities", sa.JSON(), nullable=False),
        sa.Column("p_memory", sa.Float(), nullable=True),
        sa.Column("p_learning", sa.Float(), nullable=True),
        sa.Column("p_introspection", sa.Float(), nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("expires_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("resolved_at", sa.DateTime(timezone=True), nullable=True),
        sa.Column("success", sa.Boolean(), nullable=True),
        sa.ForeignKeyConstraint(["agent_id"], ["agents.id"],
                                name=op.f("fk_statements_agent_id_agents"), ondelete="CASCADE"),
        sa.ForeignKeyConstraint(["version_id"], ["versions.id"],
                                name=op.f("fk_statements_version_id_versions"),
                                ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_statements")),
        sa.UniqueConstraint("agent_id", "episode_id", "step",
                            name=op.f("uq_statements_agent_id_episode_id_step")),
    )
    with op.batch_alter_table("statements", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_statements_version_id"), ["version_id"],
                              unique=False)
    op.create_table(
        "calibration_bins",
        sa.Column("id", sa.Integer(), autoincrement=True, nullable=False),
        sa.Column("version_id", sa.Integer(), nullable=False),
        sa.Column("source", sa.String(length=16), nullable=False),
        sa.Column("method", sa.String(length=16), nullable=False),
        sa.Column("bin", sa.Integer(), nullable=False),
        sa.Column("count", sa.Integer(), nullable=False),
        sa.Column("sum_p", sa.Float(), nullable=False),
        sa.Column("sum_y", sa.Float(), nullable=False),
        sa.Column("sum_sq", sa.Float(), nullable=False),
        sa.ForeignKeyConstraint(["version_id"], ["versions.id"],
                                name=op.f("fk_calibration_bins_version_id_versions"),
                                ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_calibration_bins")),
        sa.UniqueConstraint("version_id", "source", "method", "bin",
                            name=op.f("uq_calibration_bins_version_id_source_method_bin")),
    )


def downgrade() -> None:
    op.drop_table("calibration_bins")
    with op.batch_alter_table("statements", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_statements_version_id"))
    op.drop_table("statements")
    with op.batch_alter_table("agents", schema=None) as batch_op:
        batch_op.drop_column("calibration_min_n")
        batch_op.drop_column("hedge_ece")
