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
    MAX_INT,
    NAME_PATTERN,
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
    style: str = Field(description="probability or q_value (in a study also none).")
    method: Method
    explanation: str
    rating: int | None
    shown_at: Timestamp
    rated_at: Timestamp | None


class RatingsPublic(BaseModel):
    data: list[RatingPublic]
    count: int


ConditionStyle = Literal["none", "q_value", "probability"]
"""What a trial shows: no explanation (only the action), the paper's Q-value sentence or its
probability-of-success sentence."""

ItemId = Annotated[str, Field(pattern=NAME_PATTERN, max_length=64,
                              description="The item's id: the export's `item` column.")]


class Condition(Input):
    """One level of the study's independent variable: how the explanation is shown."""

    name: Name = Field(max_length=64, description="Its name in the export and the summary.")
    style: ConditionStyle
    counterfactuals: bool = Field(default=False, description="Also why not each other "
                                  "action (`probability` with it: the paper's probability "
                                  "with counterfactuals).")
    method: Method | None = Field(default=None, description="The probability-of-success "
                                  "method (default: the agent's).")


class Option(Input):
    value: ItemId = Field(description="What the export's `response` holds.")
    label: StoredText = Field(min_length=1, max_length=200)
    score: float = Field(allow_inf_nan=False, description="The number the summary averages "
                         "(e.g. 1 for yes, 0 for no: the mean is the share of yes).")


class Item(Input):
    """A question: a Likert item (integers `min` to `max`, `low` and `high` its anchors) or a
    choice among `options`."""

    id: ItemId
    text: StoredText = Field(min_length=1, max_length=1000)
    kind: Literal["likert", "choice"] = "likert"
    min: int = Field(default=1, ge=0, le=10)
    max: int = Field(default=5, ge=1, le=11)
    low: StoredText = Field(default="", max_length=200, description="The anchor of `min`.")
    high: StoredText = Field(default="", max_length=200, description="The anchor of `max`.")
    reverse: bool = Field(default=False, description="Reverse-scored: score = min + max - "
                          "response.")
    options: list[Option] = Field(default_factory=list, max_length=20)
    expected: int | ItemId | None = Field(default=None, description="An attention check: the "
                                          "response an attentive participant gives.")

    @model_validator(mode="after")
    def _shape(self) -> Item:
        if self.kind == "likert" and self.min >= self.max:
            raise ValueError("a Likert item needs min < max")
        if self.kind == "choice" and len(self.options) < 2:
            raise ValueError("a choice item needs two options or more")
        if self.kind == "choice" and len({o.value for o in self.options}) < len(self.options):
            raise ValueError("a choice item's option values must differ")
        return self

    def scored(self, response: int | str) -> float:
        """The response as the summary averages it (ValueError naming what is allowed)."""
        if self.kind == "choice":
            for o in self.options:
                if response == o.value:
                    return o.score
            raise ValueError(f"item {self.id!r} takes one of "
                             f"{[o.value for o in self.options]}, not {response!r}")
        if isinstance(response, bool) or not isinstance(response, int) or not (
                self.min <= response <= self.max):
            raise ValueError(f"item {self.id!r} takes an integer {self.min} to {self.max}, "
                             f"not {response!r}")
        return float(self.min + self.max - response if self.reverse else response)


USEFULNESS = Item(id="usefulness", text="How useful was this explanation to understand the "
                  "robot's behaviour?", low="not useful at all", high="very useful")
"""The paper's per-trial rating (Cruz et al., 2021, 5.4), the default item."""

Design = Literal["between", "within", "random", "fixed"]


class StudyCreate(Input):
    """A study definition (the API's body, and the YAML of `xrl study create FILE`)."""

    model_config = ConfigDict(strict=True, json_schema_extra={"examples": [{
        "agent": "navigation-deterministic", "states": ["room 0", "room 1", "room 2", "room 3",
                                                        "room 4"],
        "design": "random", "description": "Probability of success against Q-values"}]})

    agent: Name
    states: list[StateRef] = Field(min_length=1, max_length=10_000,
                                   description="States shown, in order (ids or labels): each "
                                   "condition's block shows them all.")
    design: Design = Field(
        default="random", description="`between`: each participant sees one condition, "
        "balanced by block randomisation; `within`: every condition, in an order from a "
        "balanced Latin square; `random`: each trial's condition drawn at random; `fixed`: "
        "the conditions in order, one per trial, cycled.")
    conditions: list[Condition] = Field(default_factory=list, max_length=12, description=(
        "The conditions (default: one per entry of `styles`)."))
    styles: list[Style] = Field(default_factory=lambda: list(STYLES), min_length=1,
                                max_length=10_000, description="Shorthand for conditions "
                                "named after their style (used when `conditions` is empty).")
    items: list[Item] = Field(default_factory=lambda: [USEFULNESS], min_length=1,
                              max_length=20, description="Asked after every trial.")
    questionnaire: list[Item] = Field(default_factory=list, max_length=100,
                                      description="Asked once, after the last trial.")
    consent: StoredText = Field(default="", max_length=20_000, description="The consent "
                                "page's text (empty: no consent page).")
    debrief: StoredText = Field(default="", max_length=20_000)
    seed: int | None = Field(default=None, ge=0, le=MAX_INT, description="Of the assignment's "
                             "randomisation (default: drawn when the study is made).")
    description: StoredText = Field(default="", max_length=10_000)

    @model_validator(mode="after")
    def _conditions(self) -> StudyCreate:
        if not self.conditions:
            # As studies showed them before conditions existed: the sentence and why not.
            self.conditions = [Condition(name=s, style=s, counterfactuals=True)
                               for s in dict.fromkeys(self.styles)]
        names = [c.name for c in self.conditions]
        if len(set(names)) < len(names):
            raise ValueError("condition names must differ")
        if self.design in ("between", "within") and len(names) < 2:
            raise ValueError(f"a {self.design}-subjects design needs two conditions or more")
        ids = [i.id for i in [*self.items, *self.questionnaire]]
        if len(set(ids)) < len(ids):
            raise ValueError("item ids must differ (per-trial items and questionnaire)")
        return self

    def item(self, item_id: str) -> Item:
        return next(i for i in [*self.items, *self.questionnaire] if i.id == item_id)


class StudyPublic(BaseModel):
    name: str
    agent: str
    states: list[int | str]
    design: Design
    styles: list[str] = Field(description="The conditions' styles, in order.")
    conditions: list[Condition]
    items: list[Item]
    questionnaire: list[Item]
    consent: str
    debrief: str
    description: str
    version: int = Field(description="1, and one more for each change before it was locked.")
    locked: bool = Field(description="Since its first participant started: no change then.")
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
    participant: Participant | None = Field(default=None, min_length=1, description=(
        "A pseudonymous code (default: one is made); never a name or an e-mail address."))


class ParticipantPublic(BaseModel):
    """An invited participant; the token is shown this once (only its SHA-256 is kept)."""

    study: str
    participant: str
    token: str = Field(description="Give it to the participant: it is their access to the "
                                   "study's trials, as `?token=` in the study page's URL.")
    url: str = Field(description="The study page for this participant, token included.")


class TrialPublic(BaseModel):
    """One explanation shown to a participant: never says which style or condition it is."""

    trial: int = Field(description="Answer it with POST .../trials/{trial}/responses.")
    study: str
    number: int = Field(description="How many trials this participant has been shown.")
    total: int = Field(description="How many trials this participant will be shown.")
    agent: str
    state_label: str | None
    chosen_action: str
    explanation: str = Field(description="The sentence shown (empty: no explanation).")
    counterfactuals: list[str] = Field(description="Why not each other action, when shown.")
    items: list[Item] = Field(description="The questions to answer about it.")


class TrialRating(_ParticipantRef):
    rating: RatingValue


ResponseValue = Annotated[int | Annotated[str, Field(pattern=NAME_PATTERN, max_length=64)],
                          Field(description="A Likert item's integer, or a choice's value.")]


class Responses(_ParticipantRef):
    """Answers to every item asked (per-trial items, or the questionnaire), sent once."""

    responses: dict[ItemId, ResponseValue] = Field(max_length=100)


class Consent(_ParticipantRef):
    agree: Literal[True] = Field(description="The participant read the consent text and "
                                 "agrees to take part.")


class SessionAsk(_ParticipantRef):
    pass


class SessionPublic(BaseModel):
    """Where a participant stands; a reload asks for it and goes on from there."""

    study: str
    stage: Literal["consent", "trial", "questionnaire", "debrief"]
    consent: str
    debrief: str = Field(description="Sent once every trial and the questionnaire are done.")
    trial: TrialPublic | None = Field(description="At the `trial` stage: the one to answer.")
    questionnaire: list[Item] = Field(description="At the `questionnaire` stage: its items.")
    done: int = Field(description="Trials answered.")
    total: int


class ParticipantWithdrawn(BaseModel):
    study: str
    participant: str
    responses: int = Field(description="The responses deleted.")
    trials: int = Field(description="The trials deleted.")


class ConditionStats(BaseModel):
    condition: str
    n: int = Field(description="Participants: each one's mean over their trials is a value.")
    mean: float | None
    median: float | None
    low: float | None = Field(description="95% interval of the mean (Student's t).")
    high: float | None


class TestResult(BaseModel):
    name: Literal["mann-whitney-u", "kruskal-wallis", "wilcoxon", "friedman"]
    statistic: float
    p: float | None = Field(description="Two-sided; null where SciPy cannot give one.")
    effect: Literal["rank-biserial", "epsilon-squared", "kendall-w"]
    effect_size: float | None
    n: int = Field(description="Participants in the test (within: those with every "
                   "condition).")


class ItemSummary(BaseModel):
    item: str
    scope: Literal["trial", "questionnaire"]
    conditions: list[ConditionStats]
    test: TestResult | None = Field(description="The test the design calls for (null: the "
                                    "design has none, or too few participants).")
    note: str = ""


class StyleSummary(BaseModel):
    style: str
    count: int
    mean: float | None
    low: float | None = Field(description="95% interval of the mean (Student's t).")
    high: float | None


class StudySummary(BaseModel):
    study: str
    version: int
    design: str
    participants: int = Field(description="Participants with a response.")
    count: int = Field(description="Responses.")
    styles: list[StyleSummary] = Field(description="The first per-trial item's responses per "
                                       "condition, each response a value.")
    items: list[ItemSummary]
    attention_failed: list[str] = Field(description="Participants who missed an attention "
                                        "check (kept in the numbers: exclude them yourself).")


class ResponseRow(BaseModel):
    """One row of the tidy export: one response of one participant to one item."""

    study: str
    version: int
    participant: str
    condition: str
    order: str = Field(description="The participant's conditions in the order met, `>`-joined.")
    trial: int | None = Field(description="The trial's number for this participant (null: "
                              "the questionnaire).")
    state: str | None
    chosen_action: str | None
    style: str | None
    method: str | None
    explanation: str | None
    counterfactuals: list[str] | None
    item: str
    response: str
    score: float
    shown_at: Timestamp | None
    responded_at: Timestamp


class ExportPublic(BaseModel):
    data: list[ResponseRow]
    count: int


class Codebook(BaseModel):
    study: str
    version: int
    design: str
    columns: dict[str, str]
    conditions: list[Condition]
    items: list[Item]
    questionnaire: list[Item]
