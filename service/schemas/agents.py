"""Agents, their versions, aliases and sample observations: registration and what is read back."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    field_validator,
    model_validator,
)

from service.schemas.common import (
    MAX_BOX_ELEMENTS,
    MAX_INT,
    DefaultMethod,
    Finite,
    Input,
    Int,
    Method,
    Name,
    StateLabel,
    StoredText,
    Timestamp,
    VersionNumber,
    _integral,
    _no_nul,
)


class ActionSpec(Input):
    id: Name = Field(description="How clients name the action, e.g. `right`.")
    phrase: StoredText = Field(min_length=1, max_length=200, description="Infinitive "
                               "phrase for sentences, e.g. `move to the right`.")
    gerund: StoredText | None = Field(default=None, max_length=200,
                               description="Gerund phrase (`moving to the right`); derived "
                                           "from the phrase when omitted.")


def _type_required(schema: dict[str, Any]) -> None:
    # The tag picks the observation kind, so the wire format needs it; Python callers may
    # leave it to its default.
    schema["required"] = ["type", *[r for r in schema.get("required", []) if r != "type"]]


class DiscreteObservation(Input):
    model_config = ConfigDict(strict=True, json_schema_extra=_type_required)

    type: Literal["discrete"] = "discrete"
    n: Annotated[int, Field(ge=1, le=10_000_000), BeforeValidator(_integral)] = Field(
        description="Number of states.")
    labels: list[StateLabel] | None = Field(default=None,
                                     description="Optional state labels such as `room 0`.")
    goal_states: list[Int | str] | None = Field(
        default=None, max_length=10_000, description="Terminal states where the goal is "
        "reached (ids or labels): explanations there say the task is over.")
    failure_states: list[Int | str] | None = Field(
        default=None, max_length=10_000, description="Terminal states where the task ends "
        "without the goal (ids or labels).")

    @model_validator(mode="after")
    def _labels_fit(self) -> DiscreteObservation:
        if self.labels is not None:
            if len(self.labels) != self.n:
                raise ValueError(f"labels must have n = {self.n} entries, got {len(self.labels)}")
            if len(set(self.labels)) != len(self.labels):
                raise ValueError("labels must be unique")
        for name in ("goal_states", "failure_states"):
            for s in getattr(self, name) or []:
                if isinstance(s, str) and s not in (self.labels or []):
                    raise ValueError(f"{name}: {s!r} is not one of the state labels")
                if isinstance(s, int) and not 0 <= s < self.n:
                    raise ValueError(f"{name}: state {s} is out of range (n = {self.n})")
        return self


class BoxObservation(Input):
    model_config = ConfigDict(strict=True, json_schema_extra=_type_required)

    type: Literal["box"] = "box"
    shape: list[Annotated[int, Field(ge=1), BeforeValidator(_integral)]] = Field(
        min_length=1, max_length=4)
    dtype: Literal["uint8", "float32"] = "float32"

    @model_validator(mode="after")
    def _not_too_large(self) -> BoxObservation:
        size = 1
        for d in self.shape:
            size *= d
        if size > MAX_BOX_ELEMENTS:
            raise ValueError(f"an observation of shape {self.shape} has {size} numbers; at "
                             f"most {MAX_BOX_ELEMENTS}")
        return self


Observation = Annotated[DiscreteObservation | BoxObservation, Field(discriminator="type")]


class AgentBase(Input):
    description: str = Field(default="", max_length=10_000)
    goal: str = Field(min_length=1, max_length=200,
                      description="What success means, e.g. `reaching the table`.")
    actions: list[ActionSpec] = Field(min_length=1, max_length=1000)  # MAX_ACTIONS
    observation: Observation
    r_t: Finite = Field(gt=0, description="R_T, the reward on reaching the goal.")
    sigma: Finite = Field(default=0.0, ge=0, le=1, description="Transition stochasticity.")
    gamma: Finite = Field(gt=0, lt=1, description="Discount factor.")
    temperature: Finite | None = Field(default=None, gt=0,
                                       description="Softmax temperature, where the agent uses one.")
    r_min: Finite | None = Field(default=None, description="Worst return, for normalised "
                                 "introspection on tasks with negative Q-values.")
    default_method: DefaultMethod = Field(
        default="introspection",
        description="Method the sentences use unless asked otherwise; `best_calibrated`: the "
                    "one with the lowest Brier score on enough resolved statements (else "
                    "introspection).")
    min_evidence: Annotated[int, Field(ge=0, le=MAX_INT), BeforeValidator(_integral)] = Field(
                              default=10,
                              description="Below this many tries of an action in a state, "
                                          "sentences say the evidence is thin.")
    hedge_ece: Finite | None = Field(
        default=0.15, ge=0, le=1, description="Above this expected calibration error of the "
        "method leading an explanation, its sentence warns that the estimates have been off "
        "(null: never).")
    calibration_min_n: Annotated[int, Field(ge=1, le=MAX_INT), BeforeValidator(_integral)] = Field(
        default=30, description="Resolved statements a method needs before its calibration "
                                "is reported in answers, hedges them or ranks it.")


MAX_SAMPLES = 64
"""Most sample observations any registration may carry; XRL_MAX_SAMPLES may set fewer."""


def _sample_name(v: str) -> str:
    """A sample's name, shown on the agent's page and written in URLs (its PNG's path, the
    page's `?sample=`): text, but no slash, control character or surrounding space."""
    _no_nul(v)
    if "/" in v or any(ord(c) < 32 or ord(c) == 127 for c in v):
        raise ValueError("must not contain '/' or control characters: it names the sample "
                         "in URLs")
    if v != v.strip() or not v.strip("."):
        raise ValueError("must not begin or end with spaces, nor be only dots")
    return v


SampleName = Annotated[str, Field(min_length=1, max_length=64,
                                  description="Shown on the agent's page, e.g. `start 1`."),
                       AfterValidator(_sample_name)]


class SampleCreate(Input):
    """A sample observation of an image agent, which its page offers people to try."""

    name: SampleName
    image: str = Field(description="The observation as a base64-encoded PNG (or a data: URL) "
                                   "of the agent's observation shape, as /explain takes it.")


class SamplePublic(BaseModel):
    name: str
    size: int = Field(description="Bytes of the PNG.")
    sha256: str
    href: str = Field(description="Where the PNG is: GET it, or send it to /explain.")


class AgentCreate(AgentBase):
    name: Name
    samples: list[SampleCreate] = Field(
        default_factory=list, max_length=MAX_SAMPLES,
        description="Image agents only: a few named observations (PNGs) for people to try on "
                    "the agent's page; at most XRL_MAX_SAMPLES, each at most "
                    "XRL_MAX_SAMPLE_BYTES.")

    @field_validator("description", "goal")
    @classmethod
    def _storable(cls, v: str) -> str:
        return _no_nul(v)

    @model_validator(mode="after")
    def _unique_actions(self) -> AgentCreate:
        ids = [a.id for a in self.actions]
        if len(set(ids)) != len(ids):
            raise ValueError("action ids must be unique")
        if self.r_min is not None and not self.r_min < self.r_t:
            raise ValueError("r_min must be below r_t")
        return self


class AgentPublic(AgentBase):
    # An answer, not a request: fields added to it later must not break older clients.
    model_config = ConfigDict(from_attributes=True, extra="ignore")

    name: str
    created_at: Timestamp
    updated_at: Timestamp
    versions: int = Field(description="Number of versions.")
    aliases: dict[str, int] = Field(description="Alias -> version number (`latest` included).")
    samples: list[SamplePublic] = Field(default_factory=list,
                                        description="The sample observations, in order.")


class AgentsPublic(BaseModel):
    data: list[AgentPublic]
    count: int


class VersionCreate(Input):
    """A tabular version: tables as JSON arrays of shape (n_states, n_actions)."""

    description: StoredText = Field(default="", max_length=10_000)
    q_table: list[list[float]]
    p_table: list[list[float]] | None = None
    t_total: list[list[Int]] | None = Field(default=None, description="Memory counts T_t.")
    t_success: list[list[Int]] | None = Field(default=None, description="Memory counts T_s.")
    aliases: list[Name] = Field(default_factory=list, description="Aliases to point here.")


class ArtifactPublic(BaseModel):
    kind: str
    format: str
    sha256: str
    size: int
    meta: dict[str, Any]


class VersionPublic(BaseModel):
    agent: str
    number: int
    kind: Literal["tabular", "network"]
    description: str
    created_at: Timestamp
    aliases: list[str]
    artifacts: list[ArtifactPublic]
    methods: list[Method] = Field(description="Estimators this version can answer with.")
    warnings: list[str] = Field(default_factory=list, description=(
        "At registration: what in the Q-values (the table's, or the probes') would make the "
        "explanations misleading with the agent's r_t and r_min."))


class VersionsPublic(BaseModel):
    data: list[VersionPublic]
    count: int


class AliasSet(Input):
    version: VersionNumber


class AliasPublic(BaseModel):
    agent: str
    alias: str
    version: int


class AliasesPublic(BaseModel):
    data: list[AliasPublic]
    count: int


class ActionWords(Input):
    """New words for an existing action: its id stays."""

    id: Name
    phrase: str = Field(min_length=1, max_length=200)
    gerund: str | None = Field(default=None, max_length=200)


class AgentUpdate(Input):
    """The fields of PATCH /v1/agents/{name}: only those sent change (null clears
    `temperature` and `r_min`). The name, observation, actions' ids and gamma stay."""

    description: StoredText | None = Field(default=None, max_length=10_000)
    goal: StoredText | None = Field(default=None, min_length=1, max_length=200)
    actions: list[ActionWords] | None = Field(
        default=None, min_length=1, max_length=1000,
        description="Every action, in the registered order, with its new phrase (and gerund).")
    r_t: Finite | None = Field(default=None, gt=0)
    sigma: Finite | None = Field(default=None, ge=0, le=1)
    temperature: Finite | None = Field(default=None, gt=0)
    r_min: Finite | None = None
    default_method: Method | None = None
    min_evidence: Annotated[int, Field(ge=0, le=MAX_INT), BeforeValidator(_integral)] | None = None


class ArtifactTable(BaseModel):
    """A stored table read back: a version's Q-table, P-table or memory counts."""

    agent: str
    version: int
    kind: str
    shape: list[int]
    data: list[list[float | int]]
