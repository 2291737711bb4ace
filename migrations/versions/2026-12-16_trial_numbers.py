"""Study trials: each one's place in its participant's sequence, unique, so that two
requests for a participant's next trial at once (a double click, a retry) make one.

Trials already shown are numbered in the order they were made.

Revision ID: ac6a6c9d8a32
Revises: 9d4d7a578547
Create Date: 2026-12-16 13:30:00.000000
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "ac6a6c9d8a32"
down_revision: str | None = "9d4d7a578547"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("ratings", schema=None) as batch_op:
        batch_op.add_column(sa.Column("number", sa.Integer(), nullable=True))
    ratings = sa.table("ratings", sa.column("id", sa.Integer()),
                       sa.column("study_id", sa.Integer()),
                       sa.column("participant", sa.String()), sa.column("number", sa.Integer()))
    conn = op.get_bind()
    rows = conn.execute(sa.select(ratings.c.id, ratings.c.study_id, ratings.c.participant)
                        .where(ratings.c.study_id.is_not(None)).order_by(ratings.c.id)).all()
    seen: dict[tuple[int, str], int] = {}
    for id_, study_id, participant in rows:
        n = seen[(study_id, participant)] = seen.get((study_id, participant), 0) + 1
        conn.execute(sa.update(ratings).where(ratings.c.id == id_).values(number=n))
    with op.batch_alter_table("ratings", schema=None) as batch_op:
        batch_op.create_unique_constraint(batch_op.f("uq_ratings_study_id_participant_number"),
                                          ["study_id", "participant", "number"])


def downgrade() -> None:
    with op.batch_alter_table("ratings", schema=None) as batch_op:
        batch_op.drop_constraint(batch_op.f("uq_ratings_study_id_participant_number"),
                                 type_="unique")
        batch_op.drop_column("number")
