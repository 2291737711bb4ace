"""What a trial shows, in its condition: built from ONE call into the explain layer (the
/explain answer for the state), so a participant reads what a robot's user would.

The conditions' renderings are made here from the answer's public fields: `none` shows only
the action the robot chose, `q_value` and `probability` the paper's sentence in that style,
and, where the condition says so, the answer's counterfactuals (why not each other action).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from service.explain.answer import Answer, Said, explain, sentences
from service.explain.cache import AgentCache
from service.explain.questions import ask
from xrl_core.explain import Style


@dataclass(frozen=True)
class Shown:
    version: int
    method: str
    state_label: str | None
    chosen_action: str
    explanation: str
    counterfactuals: list[str]


def answer_of(cache: AgentCache, agent: str, state: Any, style: Style,
              method: str | None = None, chosen_action: str | None = None
              ) -> tuple[Answer, Said]:
    """The /explain answer for one state and its words: the same code, the same numbers and
    sentences."""
    d, lv = cache.get(agent, None, None)
    a = explain(d, lv, ask(d, lv, [state], None,
                           [chosen_action] if chosen_action is not None else None,
                           [method] if method is not None else None, False, style))
    return a, sentences(a)


def shown(cache: AgentCache, agent: str, state: Any, style: str, counterfactuals: bool,
          method: str | None, chosen_action: str | None = None) -> Shown:
    """What a trial of `state` shows in a condition of `style` (and `method`)."""
    a, said = answer_of(cache, agent, state, "q_value" if style == "q_value" else "probability",
                        method, chosen_action)
    why_not = said.counterfactuals[0] if counterfactuals and style != "none" else []
    return Shown(version=a.version, method=a.method, state_label=a.state_label[0],
                 chosen_action=a.chosen_actions[0],
                 explanation="" if style == "none" else said.explanations[0],
                 counterfactuals=list(why_not))
