"""A question's way to its bytes, step by step; every read endpoint takes these steps.

    ask (questions) -> explain (answer: the Answer, a value) -> sentences (the renderer)
    -> encode (the JSON, once)

`explain` here is the whole way, for callers that want only the body (the benchmarks,
tests); the routes take the steps themselves, since they also record the answer (the
statements, the live view) and keep it (the answer cache).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from service.calibration.summary import Summary
from service.explain import answer, encode
from service.explain.loaded import AgentDef, LoadedVersion
from service.explain.questions import ask
from xrl_core.explain import Style


def explain(d: AgentDef, lv: LoadedVersion, states: list[Any], actions: list[str] | None,
            chosen_actions: list[str] | None, methods: Sequence[str] | None, style: Style,
            batch: bool, summary: Summary | None = None) -> bytes:
    """The JSON body of /explain (batch=False, one state) or /explain/batch."""
    a = answer.explain(d, lv, ask(d, lv, states, actions, chosen_actions, methods, batch,
                                  style, summary), summary)
    return body(a, batch)


def body(a: answer.Answer, batch: bool) -> bytes:
    """The answer's words and bytes: /explain's body, or /explain/batch's."""
    said = answer.sentences(a)
    return encode.batch(a, said) if batch else encode.explanation(a, said)
