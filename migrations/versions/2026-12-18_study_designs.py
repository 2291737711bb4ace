"""Study designs: a study keeps its whole definition (conditions, items, questionnaire, consent
and debrief texts), a version and a lock; participants get their place in the assignment and
their conditions' order; every answer is a row of study_responses.

A study of the old kind becomes the definition it meant: its styles as conditions, its design
(random or fixed), the one usefulness item. Its ratings become responses to that item (the
trial rows stay, as the trials shown); nothing is lost, and the downgrade puts them back.

Revision ID: 6f3c8a1d2e94
Revises: 4b7d2e9f1c60
Create Date: 2026-12-18 18:30:00.000000
"""

import secrets
from collections.abc import Sequence
from typing import Any

import sqlalchemy as sa
from alembic import op

revision: str = "6f3c8a1d2e94"
down_revision: str | None = "4b7d2e9f1c60"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

# The definitions written here are literal: a migration must not change when the app does.
USEFULNESS = {"id": "usefulness", "text": "How useful was this explanation to understand the "
              "robot's behaviour?", "kind": "likert", "min": 1, "max": 5,
              "low": "not useful at all", "high": "very useful", "reverse": False,
              "options": [], "expected": None}

studies = sa.table("studies", sa.column("id", sa.Integer()), sa.column("agent", sa.String()),
                   sa.column("states", sa.JSON()), sa.column("design", sa.String()),
                   sa.column("styles", sa.JSON()), sa.column("description", sa.Text()),
                   sa.column("definition", sa.JSON()), sa.column("version", sa.Integer()),
                   sa.column("seed", sa.Integer()),
                   sa.column("locked_at", sa.DateTime(timezone=True)))
ratings = sa.table("ratings", sa.column("id", sa.Integer()), sa.column("study_id", sa.Integer()),
                   sa.column("participant", sa.String()), sa.column("number", sa.Integer()),
                   sa.column("style", sa.String()), sa.column("condition", sa.String()),
                   sa.column("rating", sa.Integer()),
                   sa.column("rated_at", sa.DateTime(timezone=True)),
                   sa.column("created_at", sa.DateTime(timezone=True)))
responses = sa.table("study_responses", sa.column("study_id", sa.Integer()),
                     sa.column("participant", sa.String()), sa.column("number", sa.Integer()),
                     sa.column("trial_id", sa.Integer()), sa.column("item", sa.String()),
                     sa.column("response", sa.String()), sa.column("score", sa.Float()),
                     sa.column("created_at", sa.DateTime(timezone=True)),
                     sa.column("updated_at", sa.DateTime(timezone=True)))


def upgrade() -> None:
    # The new columns are added nullable, filled from the old ones, then made NOT NULL.
    op.add_column("studies", sa.Column("definition", sa.JSON(), nullable=True))
    op.add_column("studies", sa.Column("version", sa.Integer(), nullable=True))
    op.add_column("studies", sa.Column("seed", sa.Integer(), nullable=True))
    op.add_column("studies", sa.Column("locked_at", sa.DateTime(timezone=True), nullable=True))
    op.add_column("ratings", sa.Column("counterfactuals", sa.JSON(), nullable=True))
    op.add_column("ratings", sa.Column("condition", sa.String(length=64), nullable=True))
    with op.batch_alter_table("study_participants", schema=None) as batch_op:
        batch_op.add_column(sa.Column("slot", sa.Integer(), nullable=True))
        batch_op.add_column(sa.Column("sequence", sa.JSON(), nullable=True))
        batch_op.add_column(sa.Column("started_at", sa.DateTime(timezone=True), nullable=True))
        batch_op.add_column(sa.Column("finished_at", sa.DateTime(timezone=True),
                                      nullable=True))
        batch_op.create_unique_constraint(batch_op.f("uq_study_participants_study_id_slot"),
                                          ["study_id", "slot"])
    op.create_table(
        "study_responses",
        sa.Column("study_id", sa.Integer(), nullable=False),
        sa.Column("participant", sa.String(length=128), nullable=False),
        sa.Column("number", sa.Integer(), nullable=False),
        sa.Column("trial_id", sa.Integer(), nullable=True),
        sa.Column("item", sa.String(length=64), nullable=False),
        sa.Column("response", sa.String(length=64), nullable=False),
        sa.Column("score", sa.Float(), nullable=False),
        sa.Column("id", sa.Integer(), autoincrement=True, nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("updated_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(["study_id"], ["studies.id"],
                                name=op.f("fk_study_responses_study_id_studies"),
                                ondelete="CASCADE"),
        sa.ForeignKeyConstraint(["trial_id"], ["ratings.id"],
                                name=op.f("fk_study_responses_trial_id_ratings"),
                                ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_study_responses")),
        sa.UniqueConstraint("study_id", "participant", "number", "item",
                            name=op.f("uq_study_responses_study_id_participant_number_item")),
    )
    with op.batch_alter_table("study_responses", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_study_responses_trial_id"), ["trial_id"],
                              unique=False)

    conn = op.get_bind()
    for id_, agent, states, design, styles, description in conn.execute(sa.select(
            studies.c.id, studies.c.agent, studies.c.states, studies.c.design,
            studies.c.styles, studies.c.description)).all():
        first = conn.execute(sa.select(sa.func.min(ratings.c.created_at))
                             .where(ratings.c.study_id == id_)).scalar()
        definition = {"agent": agent, "states": states, "design": design,
                      "conditions": [{"name": s, "style": s, "counterfactuals": True,
                                      "method": None}
                                     for s in dict.fromkeys(styles)],
                      "styles": styles, "items": [USEFULNESS], "questionnaire": [],
                      "consent": "", "debrief": "", "seed": None, "description": description}
        seed = secrets.randbelow(2**31)
        definition["seed"] = seed
        conn.execute(sa.update(studies).where(studies.c.id == id_).values(
            definition=definition, version=1, seed=seed, locked_at=first))
    conn.execute(sa.update(ratings).where(ratings.c.study_id.is_not(None))
                 .values(condition=ratings.c.style))
    rated = conn.execute(sa.select(ratings.c.id, ratings.c.study_id, ratings.c.participant,
                                   ratings.c.number, ratings.c.rating, ratings.c.rated_at,
                                   ratings.c.created_at)
                         .where(ratings.c.study_id.is_not(None), ratings.c.rating.is_not(None))
                         .order_by(ratings.c.id)).all()
    rows: list[dict[str, Any]] = [
        {"study_id": study_id, "participant": participant, "number": number, "trial_id": id_,
         "item": "usefulness", "response": str(rating), "score": float(rating),
         "created_at": rated_at or created_at, "updated_at": rated_at or created_at}
        for id_, study_id, participant, number, rating, rated_at, created_at in rated]
    if rows:
        conn.execute(sa.insert(responses), rows)
    conn.execute(sa.update(ratings).where(ratings.c.study_id.is_not(None))
                 .values(rating=None, rated_at=None))

    for column in ("states", "design", "styles", "description"):
        op.drop_column("studies", column)  # SQLite 3.35+ drops a column in place
    not_null("studies", [("definition", sa.JSON()), ("version", sa.Integer()),
                         ("seed", sa.Integer())])


def not_null(table: str, columns: list[tuple[str, Any]]) -> None:
    """NOT NULL, once every row has a value (SQLite copies the table to say it: migrations
    run there with foreign keys off, see migrations/env.py, so the copy deletes nothing)."""
    with op.batch_alter_table(table, schema=None) as batch_op:
        for name, type_ in columns:
            batch_op.alter_column(name, existing_type=type_, nullable=False)


def downgrade() -> None:
    """Back to the old kind: a design of this revision (between, within) becomes `fixed` over
    its conditions' styles that the old kind knew; usefulness responses become ratings again,
    other items' responses and questionnaires are dropped."""
    op.add_column("studies", sa.Column("states", sa.JSON(), nullable=True))
    op.add_column("studies", sa.Column("design", sa.String(length=16), nullable=True))
    op.add_column("studies", sa.Column("styles", sa.JSON(), nullable=True))
    op.add_column("studies", sa.Column("description", sa.Text(), nullable=True))
    conn = op.get_bind()
    for id_, definition in conn.execute(sa.select(studies.c.id, studies.c.definition)).all():
        styles = [c["style"] for c in definition["conditions"]
                  if c["style"] in ("probability", "q_value")] or ["probability"]
        design = definition["design"] if definition["design"] in ("random", "fixed") else "fixed"
        conn.execute(sa.update(studies).where(studies.c.id == id_).values(
            states=definition["states"], design=design, styles=styles,
            description=definition.get("description", "")))
    for trial_id, response, at in conn.execute(sa.select(
            responses.c.trial_id, responses.c.response, responses.c.created_at).where(
            responses.c.item == "usefulness", responses.c.trial_id.is_not(None))).all():
        if response.isdigit():
            conn.execute(sa.update(ratings).where(ratings.c.id == trial_id).values(
                rating=int(response), rated_at=at))
    # The old kind knew two styles: a trial shown without an explanation counts as probability.
    conn.execute(sa.update(ratings).where(ratings.c.style.not_in(["probability", "q_value"]))
                 .values(style="probability"))
    not_null("studies", [("states", sa.JSON()), ("design", sa.String(length=16)),
                         ("styles", sa.JSON()), ("description", sa.Text())])
    for column in ("locked_at", "seed", "version", "definition"):
        op.drop_column("studies", column)
    with op.batch_alter_table("study_responses", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_study_responses_trial_id"))
    op.drop_table("study_responses")
    with op.batch_alter_table("study_participants", schema=None) as batch_op:
        batch_op.drop_constraint(batch_op.f("uq_study_participants_study_id_slot"),
                                 type_="unique")
        batch_op.drop_column("finished_at")
        batch_op.drop_column("started_at")
        batch_op.drop_column("sequence")
        batch_op.drop_column("slot")
    op.drop_column("ratings", "condition")
    op.drop_column("ratings", "counterfactuals")
