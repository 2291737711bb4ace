"""Usefulness ratings and studies (Cruz et al., 2021, 5.4: a person rates each explanation)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    model_validator,
)

from service.schemas.common import (
    STYLES,
    Input,
    Method,
    Name,
    StateRef,
    StoredText,
    Timestamp,
    VersionNumber,
    _integral,
)
from xrl_core.explain import Style

# Usefulness ratings and studies (Cruz et al., 2021, 5.4: a person rates each explanation).

RatingValue = Annotated[int, Field(ge=1, le=5, description="How useful the explanation was to "
                                   "understand the robot's behaviour: 1 (not at all) to 5 "
                                   "(very)."), BeforeValidator(_integral)]


Participant = Annotated[StoredText, Field(max_length=128, description="Chosen by the study; "
                                          "stored as text, shown only as text.")]


class RatingCreate(Input):
    """A rating of an explanation read on an agent's page or its live view."""

    model_config = ConfigDict(strict=True, json_schema_extra={"examples": [{
        "agent": "navigation-deterministic", "version": 1, "state": "room 0",
        "chosen_action": "right", "style": "probability", "method": "introspection",
        "explanation": "I chose to move to the right because it has a 93.2% probability of "
                       "reaching the table.", "rating": 4, "source": "panel"}]})

    agent: Name
    version: VersionNumber
    state: StateRef = Field(description="The state as asked: id or label.")
    chosen_action: Name
    style: Style
    method: Method
    explanation: StoredText = Field(min_length=1, max_length=10_000,
                                    description="The sentence the person read.")
    rating: RatingValue
    participant: Participant = ""
    source: Literal["panel", "live"] = "panel"


class RatingPublic(BaseModel):
    id: int
    study: str | None
    participant: str
    source: str
    agent: str
    version: int
    state: str
    chosen_action: str
    style: Style
    method: Method
    explanation: str
    rating: int | None
    shown_at: Timestamp
    rated_at: Timestamp | None


class RatingsPublic(BaseModel):
    data: list[RatingPublic]
    count: int


class StudyCreate(Input):
    model_config = ConfigDict(strict=True, json_schema_extra={"examples": [{
        "agent": "navigation-deterministic", "states": ["room 0", "room 1", "room 2", "room 3",
                                                        "room 4"],
        "design": "random", "description": "Probability of success against Q-values"}]})

    agent: Name
    states: list[StateRef] = Field(min_length=1, max_length=10_000,
                                   description="States shown, in order (ids or labels).")
    design: Literal["random", "fixed"] = Field(
        default="random", description="`random`: each explanation's style drawn from "
        "`styles`; `fixed`: `styles` in order, one per explanation, cycled.")
    styles: list[Style] = Field(default_factory=lambda: list(STYLES),
                                min_length=1, max_length=10_000)
    description: StoredText = Field(default="", max_length=10_000)


class StudyPublic(BaseModel):
    name: str
    agent: str
    states: list[int | str]
    design: Literal["random", "fixed"]
    styles: list[Style]
    description: str
    created_at: Timestamp


Token = Annotated[str, Field(min_length=1, max_length=128, description=(
    "The participant token the study's owner was given for this participant "
    "(POST /v1/studies/{study}/participants): it names the participant."))]


class _ParticipantRef(Input):
    """A participant named by their token, or by name with the owner's key (local mode: by
    name, the local user is the owner)."""

    participant: Participant | None = Field(default=None, min_length=1, description=(
        "The participant's name: only with a key with the manage role on the study's agent "
        "(or in local mode); otherwise send `token`."))
    token: Token | None = None

    @model_validator(mode="after")
    def _one_of(self) -> _ParticipantRef:
        if (self.participant is None) == (self.token is None):
            raise ValueError("give exactly one of `participant` and `token`")
        return self


class TrialCreate(_ParticipantRef):
    pass


class ParticipantCreate(Input):
    participant: Participant = Field(min_length=1)


class ParticipantPublic(BaseModel):
    """An invited participant; the token is shown this once (only its SHA-256 is kept)."""

    study: str
    participant: str
    token: str = Field(description="Give it to the participant: it is their access to the "
                                   "study's trials, as `?token=` in the study page's URL.")
    url: str = Field(description="The study page for this participant, token included.")


class TrialPublic(BaseModel):
    """One explanation shown to a participant: never says which style it is in."""

    trial: int = Field(description="Rate it with POST .../trials/{trial}/rating.")
    study: str
    number: int = Field(description="How many explanations this participant has been shown.")
    total: int = Field(description="How many states the study has.")
    agent: str
    state_label: str | None
    chosen_action: str
    explanation: str
    counterfactuals: list[str]


class TrialRating(_ParticipantRef):
    rating: RatingValue


class StyleSummary(BaseModel):
    style: Style
    count: int
    mean: float | None
    low: float | None = Field(description="95% interval of the mean (Student's t).")
    high: float | None


class StudySummary(BaseModel):
    study: str
    participants: int
    count: int
    styles: list[StyleSummary]
