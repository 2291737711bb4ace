"""The field types every request and response shares (names, stored text, integers,
states), the strict base of request bodies, and the error and health answers."""

from __future__ import annotations

from datetime import UTC, datetime
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
)

from xrl_core.explain import Style
from xrl_core.success.estimators import Method

STYLES: tuple[Style, ...] = ("probability", "q_value")


NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$"


Name = Annotated[str, Field(pattern=NAME_PATTERN, description="URL-safe: letters, digits, . _ -")]


Finite = Annotated[float, Field(allow_inf_nan=False)]


DefaultMethod = Literal[Method, "best_calibrated"]
"""`best_calibrated`: the method with the lowest Brier score leads."""


MAX_INT = 2**31 - 1
"""Integers a client sends fit a 32-bit column on every database."""


def _integral(v: Any) -> Any:
    """JSON Schema's integers: 3 and 3.0, but not true or "3"."""
    if isinstance(v, float) and v.is_integer():
        return int(v)
    return v


Int = Annotated[int, BeforeValidator(_integral)]
"""An integer field; constrained ones put Field(...) before the validator, so the JSON
Schema shows minimum/maximum: Annotated[int, Field(ge=1), BeforeValidator(_integral)]."""


VersionNumber = Annotated[int, Field(ge=1, le=MAX_INT), BeforeValidator(_integral)]


MAX_BOX_ELEMENTS = 10_000_000


Timestamp = Annotated[datetime, AfterValidator(
    lambda d: d if d.tzinfo is not None else d.replace(tzinfo=UTC))]
"""A UTC timestamp with its offset (SQLite hands datetimes back without one)."""


def _no_nul(v: str) -> str:
    """Text a database can store and a response can carry: no NUL (PostgreSQL's text cannot
    hold it, so neither database takes it) and no lone surrogate (not encodable as UTF-8)."""
    if "\x00" in v:
        raise ValueError("must not contain NUL characters (\\u0000): text columns cannot hold "
                         "them on PostgreSQL, so neither database takes them")
    if not v.isascii():
        try:
            v.encode("utf-8")
        except UnicodeEncodeError:
            raise ValueError("must not contain lone surrogates (\\ud800 to \\udfff): "
                             "they are not text that UTF-8 can encode") from None
    return v


StoredText = Annotated[str, AfterValidator(_no_nul)]
"""Text stored in a text column or sent back: descriptions, goals, phrases, labels, episode
ids. Agent and alias names are held to NAME_PATTERN instead."""


MAX_ID = 128
"""Longest identifier a request may name (agents, aliases and actions are shorter still)."""


AgentName = Annotated[str, Field(pattern=NAME_PATTERN, max_length=64,
                                 description="An agent's name: letters, digits, . _ -")]
"""A name a request refers to: held to the names' own pattern before any query or cache."""


ActionId = Annotated[str, Field(pattern=NAME_PATTERN, max_length=64)]


StateLabel = Annotated[StoredText, Field(max_length=200)]


StateId = Annotated[int, Field(ge=0, le=MAX_INT), BeforeValidator(_integral)]
"""A discrete state's number, as a request names it."""


def _state_kind(v: Any) -> str:
    return "StateId" if isinstance(v, int | float) and not isinstance(v, bool) else "StateLabel"


StateRef = Annotated[Annotated[StateId, Tag("StateId")] | Annotated[StateLabel, Tag("StateLabel")],
                     Discriminator(_state_kind)]
"""A discrete state as a study or a rating names it, its number or its label: told apart by
type, so that a bad one is reported once, against what it was sent as."""


State = Int | str | list[Any]
"""A state id or label (discrete agents), or an array / base64 PNG (box agents)."""


class Input(BaseModel):
    """Request bodies are read strictly, as their JSON Schema says: no "3" for 3, no true for 1,
    and no field the schema does not name: a misspelt one (`method` for `methods`) is a 422
    naming it, not a different answer. Subclasses that set their own `model_config` keep
    both (pydantic merges a subclass's config into its parent's)."""

    model_config = ConfigDict(strict=True, extra="forbid")


UNION_TAGS = frozenset({"EpisodesIn", "EpisodeIn", "StateId", "StateLabel"})
"""Tags of the unions above, which a field's place in a 422 message leaves out."""


class Health(BaseModel):
    status: str


class Ready(BaseModel):
    status: str
    revision: str | None


class ErrorPublic(BaseModel):
    """Every error other than invalid input (422): what went wrong, in words."""

    detail: str


def error_responses(*codes: int) -> dict[int | str, dict[str, Any]]:
    """OpenAPI entries for the error statuses a route can answer."""
    words = {
        401: "Missing or invalid API key.",
        403: "The API key lacks the role this needs on the agent.",
        404: "Unknown agent, version or alias.",
        408: "The request body stopped arriving.",
        409: "Conflict: the name exists, or the episode_id was sent with other content.",
        413: "Request body over the size limit.",
        429: "Too many requests (or wrong keys, or statements); retry after Retry-After s.",
        500: "A stored artifact failed its sha256 check.",
        503: "The database is unavailable; retry after Retry-After seconds.",
    }
    return {c: {"model": ErrorPublic, "description": words[c]} for c in codes}
