"""The JSON of an answer, written once: /explain's `ExplainResponse`, /explain/batch's
`ExplainBatchResponse`, byte for byte what serialising those models gives.

One encoder for both (the same rows), built from the answer's arrays a column at a time: the
numbers of a whole column go through one `orjson.dumps` (the float text pydantic writes too:
the shortest that reads back the same), every row's pieces are joined once. Building the
models and serialising them would take several times as long for a large batch;
tests/service/test_answer_pipeline.py checks, for every demo question and both endpoints, that
the bytes are the models' own.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
import orjson
from numpy.typing import NDArray

from service.explain.answer import Answer, Said
from service.schemas.explain import (
    ActionExplanation,
    CalibrationBrief,
    ExplainBatchResponse,
    ExplainResponse,
    ExplainResult,
    MemoryProbability,
    Probabilities,
)

_PROBABILITIES = list(Probabilities.model_fields)
"""The methods in the order the model writes them (those reported only)."""


def _keys(model: Any) -> list[str]:
    return list(model.model_fields)


# The encoder writes the models' fields in their order; checked here, at import, so that a
# field added to a model without the encoder fails at once.
assert _keys(ExplainResult) == ["state", "state_label", "chosen_action", "actions",
                                "explanation", "counterfactuals"]
assert _keys(ActionExplanation) == ["action", "phrase", "q_value", "distance",
                                    "policy_probability", "probabilities"]
assert _keys(MemoryProbability) == ["p", "low", "high", "evidence"]
assert _keys(ExplainResponse) == [*_keys(ExplainResult), "agent", "version", "method", "style",
                                  "calibration"]
assert _keys(ExplainBatchResponse) == ["agent", "version", "method", "style", "count",
                                       "calibration", "results"]
assert _keys(CalibrationBrief) == ["ece", "brier", "n", "source"]


def explanation(a: Answer, said: Said) -> bytes:
    """The body of /explain: the answer's one row, then what the answer is about."""
    tail = (b',"agent":' + orjson.dumps(a.agent) + b',"version":' + orjson.dumps(a.version)
            + b',"method":' + orjson.dumps(a.method) + b',"style":' + orjson.dumps(a.style)
            + _calibration(a, b"") + b"}")
    return _results(a, said, tail)[int(a.order[0])]


def batch(a: Answer, said: Said) -> bytes:
    """The body of /explain/batch: what it is about, then one result per state asked."""
    head = (b'{"agent":' + orjson.dumps(a.agent) + b',"version":' + orjson.dumps(a.version)
            + b',"method":' + orjson.dumps(a.method) + b',"style":' + orjson.dumps(a.style)
            + b',"count":' + orjson.dumps(a.count) + _calibration(a, b"")
            + b',"results":[')
    rows = _results(a, said, b"}")
    order = a.order
    parts = rows if len(order) == len(rows) and bool((order == np.arange(len(rows))).all()) \
        else [rows[i] for i in order.tolist()]
    return head + b",".join(parts) + b"]}"


def _calibration(a: Answer, none: bytes) -> bytes:
    """The answer's `calibration` field, left out where it has none (as the models do)."""
    return none if a.calibration is None else b',"calibration":' + orjson.dumps(a.calibration)


def _numbers(a: NDArray[Any]) -> list[list[bytes]]:
    """(C, R) numbers as C columns of R JSON numbers (NaN: null)."""
    c, r = a.shape
    flat = orjson.dumps(a.ravel().tolist())[1:-1].split(b",") if a.size else []
    return [flat[i * r:(i + 1) * r] for i in range(c)]


def _strings(items: Iterable[str | None]) -> list[bytes]:
    """JSON strings (null for None), each distinct one encoded once."""
    items = list(items)
    known = {s: orjson.dumps(s) for s in set(items)}
    return [known[s] for s in items]


class _Row:
    """The pieces of every row, in order: a literal (the same on every row) or a column."""

    def __init__(self, n: int):
        self.n = n
        self.cols: list[list[bytes]] = []
        self._literal = b""

    def lit(self, text: bytes) -> None:
        self._literal += text

    def col(self, cells: list[bytes]) -> None:
        if self._literal:
            self.cols.append([self._literal] * self.n)
            self._literal = b""
        self.cols.append(cells)

    def rows(self) -> list[bytes]:
        if self._literal:
            self.cols.append([self._literal] * self.n)
            self._literal = b""
        return list(map(b"".join, zip(*self.cols, strict=True)))


def _results(a: Answer, said: Said, close: bytes) -> list[bytes]:
    """Each distinct row of the answer as an `ExplainResult` object, `close` its last bytes."""
    n, k = a.q.shape
    # Every float column: q, distance, policy, then each method's, (k columns each).
    blocks: list[NDArray[np.float64]] = [a.q, a.distance]
    if a.policy is not None:
        blocks.append(a.policy)
    at: dict[str, int] = {}
    for m in _PROBABILITIES:
        e = a.estimates.get(m)
        if e is None:
            continue
        at[m] = len(blocks)
        blocks.append(e.p)
        if e.low is not None and e.high is not None:
            blocks += [e.low, e.high]
    floats = _numbers(np.stack(blocks).transpose(0, 2, 1).reshape(-1, n))
    ints = [orjson.dumps(a.state.tolist())[1:-1].split(b",") if a.state is not None
            else [b"null"] * n]
    memory = a.estimates.get("memory")
    evidence = (_numbers(memory.evidence.T) if memory is not None and memory.evidence is not None
                else None)
    ids = [orjson.dumps(x) for x in a.actions]
    row = _Row(n)
    row.lit(b'{"state":')
    row.col(ints[0])
    row.lit(b',"state_label":')
    row.col(_strings(a.state_label))
    row.lit(b',"chosen_action":')
    row.col([ids[j] for j in a.chosen_columns])
    row.lit(b',"actions":[')
    phrases = a.templates.phrases
    for j, c in enumerate(a.compared):
        row.lit((b"," if j else b"") + b'{"action":' + ids[j] + b',"phrase":'
                + orjson.dumps(phrases[c]) + b',"q_value":')
        row.col(floats[0 * k + j])
        row.lit(b',"distance":')
        row.col(floats[1 * k + j])
        row.lit(b',"policy_probability":')
        if a.policy is not None:
            row.col(floats[2 * k + j])
        else:
            row.lit(b"null")
        row.lit(b',"probabilities":{')
        for i, m in enumerate(x for x in _PROBABILITIES if x in at):
            row.lit((b"," if i else b"") + orjson.dumps(m) + b':{"p":')
            row.col(floats[at[m] * k + j])
            if m == "memory" and evidence is not None:
                row.lit(b',"low":')
                row.col(floats[(at[m] + 1) * k + j])
                row.lit(b',"high":')
                row.col(floats[(at[m] + 2) * k + j])
                row.lit(b',"evidence":')
                row.col(evidence[j])
            row.lit(b"}")
        row.lit(b"}}")
    row.lit(b'],"explanation":')
    row.col(_strings(said.explanations))
    row.lit(b',"counterfactuals":[')
    cfs = list(zip(*said.counterfactuals, strict=True)) if k > 1 else []
    for j, column in enumerate(cfs):
        if j:
            row.lit(b",")
        row.col(_strings(column))
    row.lit(b"]" + close)
    return row.rows()
