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

import functools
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
from xrl_core.success.estimators import METHODS

_PROBABILITIES = list(Probabilities.model_fields)
"""The methods in the order the model writes them (those reported only)."""
assert tuple(_PROBABILITIES) == METHODS  # the model's fields are the core's methods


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
    order = a.order
    distinct = len(order) == len(a.chosen) and bool((order == np.arange(len(order))).all())
    if distinct:  # each row once: the whole body in one join, copied once
        return _results(a, said, b"}", head, b"]}")[0]
    rows = _results(a, said, b"}")
    parts = [rows[i] for i in order.tolist()]
    parts[0] = head + parts[0]
    parts[-1] = parts[-1] + b"]}"
    return b",".join(parts)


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


def _sentences(items: list[str]) -> list[bytes]:
    """The insides of the JSON strings of sentences, in one `orjson.dumps`: split where one
    ends and the next begins (`","`, which no encoded sentence holds: a quote in one is
    escaped, and a sentence ends with its period, never with a quote)."""
    return orjson.dumps(items)[2:-2].split(b'","')


@functools.lru_cache(maxsize=1024)
def _layout(actions: tuple[bytes, ...], phrases: tuple[bytes, ...], policy: bool,
            methods: tuple[str, ...], cfs: int, close: bytes) -> tuple[bytes, ...]:
    """The bytes between the cells of every row of answers of this shape (see `_results` for
    the cells' order)."""
    out: list[bytes] = []
    lit = b'{"state":'

    def cell() -> None:
        nonlocal lit
        out.append(lit)
        lit = b""

    cell()
    lit = b',"state_label":'
    cell()
    lit = b',"chosen_action":'
    cell()
    lit = b',"actions":['
    for j, (action, phrase) in enumerate(zip(actions, phrases, strict=True)):
        lit += (b"," if j else b"") + b'{"action":' + action + b',"phrase":' + phrase \
            + b',"q_value":'
        cell()
        lit = b',"distance":'
        cell()
        lit = b',"policy_probability":'
        if policy:
            cell()
        else:
            lit += b"null"
        lit += b',"probabilities":{'
        for i, m in enumerate(methods):
            lit += (b"," if i else b"") + orjson.dumps(m) + b':{"p":'
            cell()
            if m == "memory":
                for name in (b"low", b"high", b"evidence"):
                    lit = b',"' + name + b'":'
                    cell()
            lit = b"}"
        lit += b"}}"
    # The sentences' cells are the insides of their strings (`_sentences`): the quotes here.
    lit += b'],"explanation":"'
    cell()
    lit = b'","counterfactuals":[' + (b'"' if cfs else b"")
    for j in range(cfs):
        if j:
            lit = b'","'
        cell()
    out.append(lit + (b'"' if cfs else b"") + b"]" + close)
    return tuple(out)


def _results(a: Answer, said: Said, close: bytes, head: bytes | None = None,
             tail: bytes = b"") -> list[bytes]:
    """Each distinct row of the answer as an `ExplainResult` object, `close` its last bytes;
    with a `head`, the rows joined as a batch's body is (head, rows, tail) instead."""
    n, k = a.q.shape
    methods = tuple(m for m in _PROBABILITIES if m in a.estimates)
    # Every float, one block of k columns each: q, distance, policy, each method's.
    blocks: list[NDArray[np.float64]] = [a.q, a.distance]
    if a.policy is not None:
        blocks.append(a.policy)
    for m in methods:
        e = a.estimates[m]
        blocks.append(e.p)
        if e.low is not None and e.high is not None:
            blocks += [e.low, e.high]
    b = len(blocks)
    floats = _numbers(np.stack(blocks).transpose(2, 0, 1).reshape(-1, n))  # by action, block
    memory = a.estimates.get("memory")
    evidence = (_numbers(memory.evidence.T) if memory is not None and memory.evidence is not None
                else None)
    ids = [orjson.dumps(x) for x in a.actions]
    phrases = tuple(orjson.dumps(a.templates.phrases[c]) for c in a.compared)
    layout = _layout(tuple(ids), phrases, a.policy is not None, methods, k - 1, close)
    cells: list[list[bytes]] = [
        orjson.dumps(a.state.tolist())[1:-1].split(b",") if a.state is not None
        else [b"null"] * n, _strings(a.state_label), [ids[j] for j in a.chosen_columns]]
    for j in range(k):
        at = floats[j * b:(j + 1) * b]
        if evidence is None:
            cells += at
        else:  # the memory-based method (the first) has its evidence after p, low and high
            first = 3 if a.policy is not None else 2
            cells += [*at[:first + 3], evidence[j], *at[first + 3:]]
    cells.append(_sentences(said.explanations))
    for column in (zip(*said.counterfactuals, strict=True) if k > 1 else ()):
        cells.append(_sentences(list(column)))
    cols: list[list[bytes]] = []
    for lit, cell in zip(layout, cells, strict=False):
        cols += [[lit] * n, cell]
    if head is None:
        cols.append([layout[-1]] * n)
        return list(map(b"".join, zip(*cols, strict=True)))
    # The whole body: between rows a comma, the head before the first, the tail after the last.
    cols.append([layout[-1]] * n)
    rows = list(map(b"".join, zip(*cols, strict=True)))
    rows[0] = head + rows[0]
    rows[-1] = rows[-1] + tail
    return [b",".join(rows)]
