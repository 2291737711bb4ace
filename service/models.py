"""The registry's ORM models (SQLAlchemy 2.0, portable to SQLite and PostgreSQL).

Relationships are `lazy="raise"`: every query says what it loads, nothing loads by surprise.
"""

from __future__ import annotations

import functools
from datetime import UTC, datetime
from typing import Any

from sqlalchemy import (
    JSON,
    Boolean,
    DateTime,
    Float,
    ForeignKey,
    Index,
    Integer,
    LargeBinary,
    MetaData,
    String,
    Text,
    UniqueConstraint,
    text,
)
from sqlalchemy.engine import Dialect
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship

NAMING_CONVENTION = {
    "ix": "ix_%(column_0_label)s",
    "uq": "uq_%(table_name)s_%(column_0_N_name)s",
    "ck": "ck_%(table_name)s_%(constraint_name)s",
    "fk": "fk_%(table_name)s_%(column_0_name)s_%(referred_table_name)s",
    "pk": "pk_%(table_name)s",
}


def utcnow() -> datetime:
    return datetime.now(UTC)


@functools.cache
def driver_insert(table: str, columns: tuple[str, ...], json_column: str, dialect: str,
                  paramstyle: str, tail: str = "") -> str:
    """INSERT INTO `table` (`columns`) VALUES (...) `tail`, as the driver's own SQL: rows go to
    its executemany as they are, without SQLAlchemy's per-row parameter processing (several
    times the insert's own cost for a batch). `json_column` comes as JSON text, serialised
    once; PostgreSQL casts it."""
    mark = "?" if paramstyle == "qmark" else "%s"
    marks = [f"CAST({mark} AS JSON)" if c == json_column and dialect == "postgresql" else mark
             for c in columns]
    return f"INSERT INTO {table} ({', '.join(columns)}) VALUES ({', '.join(marks)}){tail}"


def driver_timestamp(dialect: Dialect, value: datetime) -> Any:
    """`value` as a timestamp column (DateTime(timezone=True)) hands it to `dialect`'s driver:
    text on SQLite, where sqlite3 would otherwise convert a datetime in Python for every value.
    For inserts written as the driver's own SQL, with one timestamp for many rows."""
    to_db = DateTime(timezone=True).dialect_impl(dialect).bind_processor(dialect)
    return value if to_db is None else to_db(value)


class Base(DeclarativeBase):
    metadata = MetaData(naming_convention=NAMING_CONVENTION)


class RecordModel(Base):
    """Base of every table: an integer id and created/updated timestamps."""

    __abstract__ = True

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    updated_at: Mapped[datetime] = mapped_column(
        DateTime(timezone=True), default=utcnow, onupdate=utcnow
    )


class Agent(RecordModel):
    """A trained agent and the words its explanations are made of."""

    __tablename__ = "agents"

    name: Mapped[str] = mapped_column(String(64), unique=True)
    description: Mapped[str] = mapped_column(Text, default="")
    goal: Mapped[str] = mapped_column(String(200))
    actions: Mapped[list[dict[str, Any]]] = mapped_column(JSON)
    """[{"id": "right", "phrase": "move to the right", "gerund": null}, ...], in index order."""
    observation: Mapped[dict[str, Any]] = mapped_column(JSON)
    """{"type": "discrete", "n": 7, "labels": [...]} or {"type": "box", "shape": [...], ...}."""
    r_t: Mapped[float] = mapped_column(Float)
    sigma: Mapped[float] = mapped_column(Float, default=0.0)
    gamma: Mapped[float] = mapped_column(Float)
    temperature: Mapped[float | None] = mapped_column(Float, nullable=True)
    r_min: Mapped[float | None] = mapped_column(Float, nullable=True)
    default_method: Mapped[str] = mapped_column(String(16), default="introspection")
    min_evidence: Mapped[int] = mapped_column(Integer, default=10)
    hedge_ece: Mapped[float | None] = mapped_column(Float, nullable=True, default=0.15)
    """Above this ECE of the leading method, sentences warn of it (null: never)."""
    calibration_min_n: Mapped[int] = mapped_column(Integer, default=30)
    """Resolved statements a method needs before its calibration is reported or used."""
    stamp: Mapped[int] = mapped_column(Integer, default=1)
    """Bumped on every version or alias change: caches compare it to know they are stale."""
    memory_stamp: Mapped[int] = mapped_column(Integer, default=1)
    """Bumped on every episode upload that changes memory counts."""

    versions: Mapped[list[Version]] = relationship(
        back_populates="agent", lazy="raise", cascade="all, delete-orphan", passive_deletes=True
    )


class Sample(RecordModel):
    """A named observation an image agent's registration carries (a PNG), for people to try."""

    __tablename__ = "samples"
    __table_args__ = (UniqueConstraint("agent_id", "name"),)

    # No index of its own: the unique (agent_id, name) index serves lookups by agent.
    agent_id: Mapped[int] = mapped_column(ForeignKey("agents.id", ondelete="CASCADE"))
    name: Mapped[str] = mapped_column(String(64))
    png: Mapped[bytes] = mapped_column(LargeBinary)
    sha256: Mapped[str] = mapped_column(String(64))


class Version(RecordModel):
    """A numbered version of an agent: its artifacts (tables or a Q-network)."""

    __tablename__ = "versions"
    __table_args__ = (UniqueConstraint("agent_id", "number"),)

    agent_id: Mapped[int] = mapped_column(ForeignKey("agents.id", ondelete="CASCADE"), index=True)
    number: Mapped[int] = mapped_column(Integer)
    kind: Mapped[str] = mapped_column(String(16))
    """"tabular" or "network"."""
    description: Mapped[str] = mapped_column(Text, default="")

    agent: Mapped[Agent] = relationship(back_populates="versions", lazy="raise")
    artifacts: Mapped[list[Artifact]] = relationship(
        back_populates="version", lazy="raise", cascade="all, delete-orphan", passive_deletes=True
    )


class Artifact(RecordModel):
    """One stored array or weights file of a version, with the sha256 checked on load."""

    __tablename__ = "artifacts"
    __table_args__ = (UniqueConstraint("version_id", "kind"),)

    version_id: Mapped[int] = mapped_column(
        ForeignKey("versions.id", ondelete="CASCADE"), index=True
    )
    kind: Mapped[str] = mapped_column(String(32))
    """q_table, p_table, t_total, t_success (.npy bytes) or q_network (safetensors bytes)."""
    format: Mapped[str] = mapped_column(String(16))
    data: Mapped[bytes] = mapped_column(LargeBinary)
    sha256: Mapped[str] = mapped_column(String(64))
    meta: Mapped[dict[str, Any]] = mapped_column(JSON, default=dict)

    version: Mapped[Version] = relationship(back_populates="artifacts", lazy="raise")


class Alias(RecordModel):
    """A named pointer to a version (`production`, `staging`, ...); `latest` is implicit."""

    __tablename__ = "aliases"
    __table_args__ = (UniqueConstraint("agent_id", "name"),)

    agent_id: Mapped[int] = mapped_column(ForeignKey("agents.id", ondelete="CASCADE"), index=True)
    name: Mapped[str] = mapped_column(String(64))
    version_id: Mapped[int] = mapped_column(ForeignKey("versions.id", ondelete="CASCADE"))


class Episode(RecordModel):
    """A transition log a robot reported; counted once into one version's memory."""

    __tablename__ = "episodes"
    __table_args__ = (UniqueConstraint("agent_id", "episode_id"),)

    # No index of its own: the unique (agent_id, episode_id) index serves lookups by agent.
    agent_id: Mapped[int] = mapped_column(ForeignKey("agents.id", ondelete="CASCADE"))
    version_id: Mapped[int] = mapped_column(
        ForeignKey("versions.id", ondelete="CASCADE"), index=True
    )
    episode_id: Mapped[str] = mapped_column(String(128))
    success: Mapped[bool] = mapped_column(Boolean)
    n_steps: Mapped[int] = mapped_column(Integer)
    pairs: Mapped[list[list[int]]] = mapped_column(JSON)
    """[[state, action], ...] as indices."""
    content_sha256: Mapped[str] = mapped_column(String(64))


class Study(RecordModel):
    """A user study (Cruz et al., 2021, 5.4): its definition (schemas.StudyCreate), locked
    once its first participant starts."""

    __tablename__ = "studies"

    name: Mapped[str] = mapped_column(String(64), unique=True)
    agent: Mapped[str] = mapped_column(String(64))
    """The agent's name (also in the definition): keys' roles are checked on it."""
    definition: Mapped[dict[str, Any]] = mapped_column(JSON)
    """The StudyCreate it was made from, all defaults filled in."""
    version: Mapped[int] = mapped_column(Integer, default=1)
    """1, and one more for each change of the definition before it was locked."""
    seed: Mapped[int] = mapped_column(Integer)
    """Of the assignment's randomisation: the same seed, the same assignment."""
    locked_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)


class StudyParticipant(RecordModel):
    """A study's participant: a pseudonymous code, the SHA-256 of the token that lets them
    (and only them) take part, and where they are in the study."""

    __tablename__ = "study_participants"
    __table_args__ = (UniqueConstraint("study_id", "participant"),
                      UniqueConstraint("study_id", "slot"))

    # No index of its own: the unique (study_id, participant) index serves lookups by study.
    study_id: Mapped[int] = mapped_column(ForeignKey("studies.id", ondelete="CASCADE"))
    participant: Mapped[str] = mapped_column(String(128))
    token_sha256: Mapped[str] = mapped_column(String(64), unique=True)
    slot: Mapped[int | None] = mapped_column(Integer, nullable=True)
    """The place in the assignment (0, 1, ...), taken when they start: the lowest free one,
    so that a withdrawn participant's place goes to the next one and the balance holds."""
    sequence: Mapped[list[str] | None] = mapped_column(JSON, nullable=True)
    """The conditions they meet, in order (between: one)."""
    started_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    """When they consented (or, without a consent page, asked for their first trial)."""
    finished_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True),
                                                         nullable=True)


class StudyResponse(RecordModel):
    """One answer of one participant to one item: a trial's (number >= 1) or the
    questionnaire's (number 0). Its created_at is when it was given."""

    __tablename__ = "study_responses"
    __table_args__ = (UniqueConstraint("study_id", "participant", "number", "item"),)

    study_id: Mapped[int] = mapped_column(ForeignKey("studies.id", ondelete="CASCADE"))
    participant: Mapped[str] = mapped_column(String(128))
    number: Mapped[int] = mapped_column(Integer)
    trial_id: Mapped[int | None] = mapped_column(
        ForeignKey("ratings.id", ondelete="CASCADE"), nullable=True, index=True)
    item: Mapped[str] = mapped_column(String(64))
    response: Mapped[str] = mapped_column(String(64))
    score: Mapped[float] = mapped_column(Float)


class Rating(RecordModel):
    """An explanation someone read: outside studies, with how useful it was (1-5); in a
    study, a trial shown (its answers are StudyResponse rows)."""

    __tablename__ = "ratings"
    __table_args__ = (UniqueConstraint("study_id", "participant", "number"),)

    study_id: Mapped[int | None] = mapped_column(
        ForeignKey("studies.id", ondelete="CASCADE"), nullable=True, index=True)
    participant: Mapped[str] = mapped_column(String(128), default="")
    source: Mapped[str] = mapped_column(String(16))
    """Where it was read: "panel", "live" or "study"."""
    agent: Mapped[str] = mapped_column(String(64))
    version: Mapped[int] = mapped_column(Integer)
    state: Mapped[str] = mapped_column(String(200))
    """The state as asked (an id or a label), as text."""
    chosen_action: Mapped[str] = mapped_column(String(64))
    style: Mapped[str] = mapped_column(String(16))
    method: Mapped[str] = mapped_column(String(16))
    explanation: Mapped[str] = mapped_column(Text)
    """The sentence shown (empty: a condition that shows none)."""
    counterfactuals: Mapped[list[str] | None] = mapped_column(JSON, nullable=True)
    """In a study: the counterfactuals shown (an empty list: none)."""
    condition: Mapped[str | None] = mapped_column(String(64), nullable=True)
    """In a study: the condition the trial was shown in."""
    rating: Mapped[int | None] = mapped_column(Integer, nullable=True)
    """Outside studies only."""
    rated_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    number: Mapped[int | None] = mapped_column(Integer, nullable=True)
    """In a study, the trial's place in its participant's sequence (1, 2, ...): unique, so
    that two requests for the next trial at once make one (null outside studies)."""


# --- Calibration: what /explain stated, and the sums its outcomes are scored by ---


class Statement(Base):
    """What /explain told a robot that named its episode: resolved when the episode arrives."""

    __tablename__ = "statements"
    __table_args__ = (
        UniqueConstraint("agent_id", "episode_id", "step"),
        # Expiry finds the unresolved statements past their time without reading the rest.
        Index("ix_statements_unresolved_expires_at", "expires_at",
              postgresql_where=text("resolved_at IS NULL"),
              sqlite_where=text("resolved_at IS NULL")),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    # The unique (agent_id, episode_id, step) index serves resolution's lookups by episode.
    agent_id: Mapped[int] = mapped_column(ForeignKey("agents.id", ondelete="CASCADE"))
    version_id: Mapped[int] = mapped_column(
        ForeignKey("versions.id", ondelete="CASCADE"), index=True)
    episode_id: Mapped[str] = mapped_column(String(128))
    step: Mapped[int | None] = mapped_column(Integer, nullable=True)
    """The robot's step; null when not given (then every request is its own statement)."""
    method: Mapped[str] = mapped_column(String(16))
    """The method the sentences quoted."""
    chosen: Mapped[str] = mapped_column(String(64))
    probabilities: Mapped[dict[str, dict[str, float]]] = mapped_column(JSON)
    """method -> action -> stated probability of success, every compared action."""
    # The chosen action's probability by each method (null: not reported), apart from the JSON
    # above, so that resolving a statement reads three numbers rather than parsing a document.
    p_memory: Mapped[float | None] = mapped_column(Float, nullable=True)
    p_learning: Mapped[float | None] = mapped_column(Float, nullable=True)
    p_introspection: Mapped[float | None] = mapped_column(Float, nullable=True)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), default=utcnow)
    expires_at: Mapped[datetime] = mapped_column(DateTime(timezone=True))
    resolved_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    success: Mapped[bool | None] = mapped_column(Boolean, nullable=True)


class ExpiredStatements(Base):
    """Per version: the statements that expired before their episode came, counted as
    unresolved; their rows are deleted (service.calibration.expiry)."""

    __tablename__ = "expired_statements"

    version_id: Mapped[int] = mapped_column(
        ForeignKey("versions.id", ondelete="CASCADE"), primary_key=True)
    count: Mapped[int] = mapped_column(Integer)


class CalibrationBin(Base):
    """Per version, source (statements, episodes), method and probability bin: the sums."""

    __tablename__ = "calibration_bins"
    __table_args__ = (UniqueConstraint("version_id", "source", "method", "bin"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True, autoincrement=True)
    version_id: Mapped[int] = mapped_column(ForeignKey("versions.id", ondelete="CASCADE"))
    source: Mapped[str] = mapped_column(String(16))
    method: Mapped[str] = mapped_column(String(16))
    bin: Mapped[int] = mapped_column(Integer)
    count: Mapped[int] = mapped_column(Integer)
    sum_p: Mapped[float] = mapped_column(Float)
    sum_y: Mapped[float] = mapped_column(Float)
    sum_sq: Mapped[float] = mapped_column(Float)
