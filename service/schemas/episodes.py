"""Episodes robots report (one or a batch) and what is read back of them."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
)
from typing_extensions import TypedDict

from service.schemas.common import (
    Input,
    Int,
    StoredText,
    Timestamp,
    VersionNumber,
)


class StepIn(TypedDict):
    # A dict, not a model: an episode has many steps, and pydantic makes a dict in well under
    # half a model's time (0.2 against 0.5 us).
    __pydantic_config__ = ConfigDict(strict=True, extra="forbid")  # type: ignore[misc]
    state: Annotated[Int | Annotated[str, Field(max_length=200)],
                     Field(description="State id or label.")]
    action: Annotated[str, Field(max_length=64, description="Action id.")]


class EpisodeIn(Input):
    episode_id: StoredText = Field(
        min_length=1, max_length=128,
        description="Chosen by the client; re-sending it changes nothing.")
    steps: list[StepIn] = Field(max_length=1_000_000,
                                description="The state-action pairs, in order.")
    success: bool = Field(description="Whether the episode reached the goal.")
    version: VersionNumber | None = Field(
        default=None, description="Version whose memory counts the episode updates; default "
                                  "the `production` alias, else the latest version.")


class EpisodesIn(Input):
    episodes: list[EpisodeIn] = Field(min_length=1, max_length=10_000)


def _episodes_shape(v: Any) -> str:
    batch = isinstance(v, EpisodesIn) or (isinstance(v, dict) and "episodes" in v)
    return "EpisodesIn" if batch else "EpisodeIn"


EpisodesBody = Annotated[Annotated[EpisodesIn, Tag("EpisodesIn")]
                         | Annotated[EpisodeIn, Tag("EpisodeIn")],
                         Discriminator(_episodes_shape)]
"""One episode, or {"episodes": [...]}: told apart by the `episodes` key, so that a bad body
is reported against the shape it was sent in, not against both."""


class EpisodeResult(TypedDict):
    # A dict, as StepIn: a batch answers one per episode.
    episode_id: str
    status: Literal["recorded", "already recorded"]
    version: int


class EpisodesResult(BaseModel):
    data: list[EpisodeResult]
    recorded: int
    already_recorded: int


class EpisodePublic(BaseModel):
    episode_id: str
    version: int
    success: bool
    n_steps: int
    created_at: Timestamp


class EpisodesPublic(BaseModel):
    data: list[EpisodePublic]
    count: int


EpisodeId = Annotated[StoredText, Field(min_length=1, max_length=128)]


class StepPublic(BaseModel):
    state: int
    state_label: str | None = None
    action: str


class EpisodeDetail(EpisodePublic):
    steps: list[StepPublic]
