"""Episodes: drop the index on agent_id alone.

The unique (agent_id, episode_id) index already serves every lookup by agent (its leading
column), so the extra index was only a cost on every insert: on SQLite, writing the same
episode rows went from about 180,000 to 250,000 a second without it (bench/ingest.py).

Revision ID: 7c2e5a9d4f18
Revises: 3a1f0c2d9b7e
Create Date: 2026-12-12 09:45:00.000000
"""

from collections.abc import Sequence

from alembic import op

revision: str = "7c2e5a9d4f18"
down_revision: str | None = "3a1f0c2d9b7e"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("episodes", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_episodes_agent_id"))


def downgrade() -> None:
    with op.batch_alter_table("episodes", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_episodes_agent_id"), ["agent_id"], unique=False)
