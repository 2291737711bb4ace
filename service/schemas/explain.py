"""Questions to /explain and /explain/batch and their answers; the live view's latest answer."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    model_serializer,
)

from service.schemas.common import (
    MAX_INT,
    ActionId,
    AgentName,
    Input,
    Method,
    State,
    Timestamp,
    VersionNumber,
    _integral,
)
from service.schemas.episodes import (
    EpisodeId,
)
from xrl_core.explain import Style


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


def _without(fields: tuple[str, ...]):
    """A serializer that leaves out `fields` where they are None (an answer states only what
    it has). Unannotated: pydantic would take a return annotation for the JSON schema."""

    @model_serializer(mode="wrap")
    def serialize(self, handler):
        out = handler(self)
        for f in fields:
            if out.get(f, 0) is None:
                del out[f]
        return out

    return serialize


class Probabilities(BaseModel):
    """The methods reported, and only those."""

    memory: MemoryProbability | None = None
    learning: Probability | None = None
    introspection: Probability | None = None

    _reported = _without(("memory", "learning", "introspection"))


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
        "it has enough resolved statements (the agent's `calibration_min_n`); absent where "
        "none has.")

    _calibrated = _without(("calibration",))


class ExplainBatchResponse(BaseModel):
    agent: str
    version: int
    method: Method
    style: Style
    count: int
    calibration: dict[Method, CalibrationBrief] | None = Field(
        default=None, description="As in /explain's answers (the same for every result); "
        "the results' explanations carry the same hedge.")

    _calibrated = _without(("calibration",))
    results: list[ExplainResult]


class LivePublic(BaseModel):
    agent: str
    asked_at: Timestamp
    answer: ExplainResponse
