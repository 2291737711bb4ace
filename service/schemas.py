"""Request and response schemas (pydantic), separate from the ORM models.

One module, longer than the others (about 730 lines), because the families of every resource
share the field types defined at the top (names, stored text, integers, states) and the
OpenAPI document and the SDK are generated from them together; splitting it by resource is
open work.
"""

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
    field_validator,
    model_validator,
)
from typing_extensions import TypedDict

from xrl_core.explain import Style

STYLES: tuple[Style, ...] = ("probability", "q_value")
NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$"
Name = Annotated[str, Field(pattern=NAME_PATTERN, description="URL-safe: letters, digits, . _ -")]
Finite = Annotated[float, Field(allow_inf_nan=False)]
Method = Literal["memory", "learning", "introspection"]
DefaultMethod = Literal["memory", "learning", "introspection", "best_calibrated"]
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
    """Request bodies are read strictly, as their JSON Schema says: no "3" for 3, no true for 1."""

    model_config = ConfigDict(strict=True)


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
    model_config = ConfigDict(from_attributes=True)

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


class StepIn(TypedDict):
    # A dict, not a model: an episode has many steps, and pydantic makes a dict in well under
    # half a model's time (0.2 against 0.5 us).
    __pydantic_config__ = ConfigDict(strict=True)  # type: ignore[misc]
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
UNION_TAGS = frozenset({"EpisodesIn", "EpisodeIn", "StateId", "StateLabel"})
"""Tags of the unions above, which a field's place in a 422 message leaves out."""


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


class CalibrationBrief(BaseModel):
    ece: float = Field(description="Expected calibration error against reported outcomes.")
    brier: float
    n: int = Field(description="Resolved statements (or scored steps) behind it.")
    source: Literal["statements", "episodes"]


MAX_BATCH_STATES = 10_000
"""Most states any /explain/batch may hold, checked while the body is validated (so a list of
100,000 is refused after 10,001 items); XRL_MAX_BATCH_STATES may set a lower limit."""
MAX_ACTIONS = 1000
"""Most actions an agent has, and so most a request can name."""


class ExplainBase(Input):
    agent: AgentName
    version: VersionNumber | None = None
    alias: AgentName | None = Field(default=None, description="Default `production`, else "
                                    "`latest`. With `version` too, the alias must point at "
                                    "that version.")
    actions: list[ActionId] | None = Field(default=None, min_length=1, max_length=MAX_ACTIONS,
                                           description="Actions to compare (default all).")
    methods: list[Method] | None = Field(default=None, min_length=1, max_length=3,
                                         description="Estimators to report; the first one "
                                                     "words the sentences.")
    style: Style = Field(default="probability",
                         description="`q_value` gives the paper's baseline wording.")



EXPLAIN_EXAMPLE: dict[str, Any] = {"agent": "navigation-deterministic", "state": "room 0",
                                   "chosen_action": "right"}
"""The paper's first real-world situation, asked of a demo agent (`xrl serve --demo`)."""
EXPLAIN_EXAMPLES: dict[str, Any] = {
    "room 0": {"summary": "Why right from room 0 (the paper's first situation)",
               "value": EXPLAIN_EXAMPLE},
    "room 4": {"summary": "Room 4, the policy's own choice, in the Q-value style",
               "value": {"agent": "navigation-deterministic", "state": "room 4",
                         "style": "q_value"}},
    "stochastic": {"summary": "The stochastic agent, all three methods",
                   "value": {"agent": "navigation-stochastic", "alias": "production",
                             "state": "room 2",
                             "methods": ["memory", "learning", "introspection"]}},
}
EXPLAIN_BATCH_EXAMPLE: dict[str, Any] = {"agent": "navigation-stochastic",
                                         "states": ["room 0", "room 3", 4]}


class ExplainRequest(ExplainBase):
    model_config = ConfigDict(strict=True, json_schema_extra={"examples": [EXPLAIN_EXAMPLE]})

    state: State
    chosen_action: ActionId | None = Field(default=None,
                                      description="Default: the action the policy prefers.")
    episode_id: EpisodeId | None = Field(
        default=None, description="The robot's episode: the answer is recorded as a statement "
        "(committed before it is sent) and scored when that episode is reported.")
    step: Annotated[int, Field(ge=0, le=MAX_INT), BeforeValidator(_integral)] | None = Field(
        default=None, description="The step of the episode; a question asked again for the "
        "same episode and step is recorded once.")


class ExplainBatchRequest(ExplainBase):
    model_config = ConfigDict(strict=True,
                              json_schema_extra={"examples": [EXPLAIN_BATCH_EXAMPLE]})

    states: list[State] = Field(min_length=1, max_length=MAX_BATCH_STATES)
    chosen_actions: list[ActionId] | None = Field(default=None,
                                             description="One per state; default the policy's.")
    episode_id: EpisodeId | None = Field(
        default=None, description="The robot's episode: each result is recorded as a "
        "statement (committed before the answer is sent), scored when the episode is reported.")
    steps: list[Annotated[int, Field(ge=0, le=MAX_INT), BeforeValidator(_integral)]] | None = (
        Field(default=None, description="One step per state, with `episode_id` (default 0, 1, "
                                        "2, ...)."))


class MemoryProbability(BaseModel):
    p: float
    low: float
    high: float
    evidence: int = Field(description="T_t: how many times the pair was tried.")


class Probability(BaseModel):
    p: float


class Probabilities(BaseModel):
    memory: MemoryProbability | None = None
    learning: Probability | None = None
    introspection: Probability | None = None


class ActionExplanation(BaseModel):
    action: str
    phrase: str
    q_value: float
    distance: float | None = Field(description="Estimated actions to the goal, "
                                   "log_gamma(Q / R_T); null where Q <= 0.")
    policy_probability: float | None = Field(default=None,
                                             description="Softmax policy, with a temperature.")
    probabilities: Probabilities


class ExplainResult(BaseModel):
    state: int | None = Field(description="State id (discrete agents).")
    state_label: str | None
    chosen_action: str
    actions: list[ActionExplanation]
    explanation: str
    counterfactuals: list[str]


class ExplainResponse(ExplainResult):
    agent: str
    version: int
    method: Method = Field(description="The method the sentences used.")
    style: Style
    calibration: dict[Method, CalibrationBrief] | None = Field(
        default=None, description="Per method, its calibration so far for this version, where "
        "it has enough resolved statements (the agent's `calibration_min_n`).")


class ExplainBatchResponse(BaseModel):
    agent: str
    version: int
    method: Method
    style: Style
    count: int
    calibration: dict[Method, CalibrationBrief] | None = Field(
        default=None, description="As in /explain's answers (the same for every result); "
        "the results' explanations carry the same hedge.")
    results: list[ExplainResult]


class Health(BaseModel):
    status: str


class Ready(BaseModel):
    status: str
    revision: str | None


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

    model_config = ConfigDict(strict=True, extra="forbid")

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


class StepPublic(BaseModel):
    state: int
    state_label: str | None = None
    action: str


class EpisodeDetail(EpisodePublic):
    steps: list[StepPublic]


class ErrorPublic(BaseModel):
    """Every error other than invalid input (422): what went wrong, in words."""

    detail: str


def error_responses(*codes: int) -> dict[int | str, dict[str, Any]]:
    """OpenAPI entries for the error statuses a route can answer."""
    words = {
        401: "Missing or invalid API key.",
        404: "Unknown agent, version or alias.",
        408: "The request body stopped arriving.",
        409: "Conflict: the name exists, or the episode_id was sent with other content.",
        413: "Request body over the size limit.",
        500: "A stored artifact failed its sha256 check.",
        503: "The database is unavailable; retry after Retry-After seconds.",
    }
    return {c: {"model": ErrorPublic, "description": words[c]} for c in codes}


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


class TrialCreate(Input):
    participant: Participant = Field(min_length=1)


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


class TrialRating(Input):
    participant: Participant = Field(min_length=1)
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


class LivePublic(BaseModel):
    agent: str
    asked_at: Timestamp
    answer: ExplainResponse


# --- Calibration ---

CalibrationSource = Literal["statements", "episodes"]


class ReliabilityBinPublic(BaseModel):
    low: float
    high: float
    count: int
    mean_p: float = Field(description="Mean stated probability in the bin.")
    observed: float = Field(description="Observed frequency of success.")
    low_ci: float = Field(description="Wilson 95% interval of the observed frequency.")
    high_ci: float


class MethodCalibration(BaseModel):
    method: Method
    source: CalibrationSource
    n: int
    brier: float | None
    ece: float | None
    bias: float | None = Field(description="Mean stated minus observed: above 0, too "
                                           "optimistic.")
    bins: list[ReliabilityBinPublic]


class StatementCounts(BaseModel):
    recorded: int
    resolved: int
    pending: int = Field(description="Waiting for their episode.")
    unresolved: int = Field(description="Expired before their episode was reported.")


class CalibrationPublic(BaseModel):
    agent: str
    version: int
    data: list[MethodCalibration]
    statements: StatementCounts
