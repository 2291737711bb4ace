"""The answers of /explain and /explain/batch: the numbers of every method for a batch of
states at once (one call of the version's model), then the sentences, then the JSON body."""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

import numpy as np
import orjson
from numpy.typing import NDArray

from service import errors
from service.calibration.summary import Summary
from service.explain import fastjson
from service.explain.batch_body import fast_batch_body
from service.explain.loaded import AgentDef, LoadedVersion
from service.explain.questions import Asked, ask
from xrl_core.agents.policy import softmax_policy
from xrl_core.calibration import hedge
from xrl_core.explain import Style, explain_rows
from xrl_core.success import estimated_distance

FAST_BATCH = True
"""Batches go through `fast_batch_body` (tests turn it off to compare with the plain encoder;
bench/explain.py measures both)."""


class _StateNames:
    """Stands in for labels of discrete agents without any: "state 3"."""

    def __getitem__(self, i: int) -> str:
        return f"state {i}"

    def __len__(self) -> int:
        return 0


def explain(d: AgentDef, lv: LoadedVersion, states: list[Any], actions: list[str] | None,
            chosen_actions: list[str] | None, methods: Sequence[str] | None, style: Style,
            batch: bool, summary: Summary | None = None) -> bytes:
    """The JSON body of /explain (batch=False, one state) or /explain/batch; a batch carries
    the version's calibration (`summary`) and hedge as /explain's answers do
    (`Summary.annotate`), once for all its results."""
    asked = ask(d, lv, states, actions, chosen_actions, methods, batch)
    if not batch:
        return answers(d, lv, asked, style)[0]
    calibration = summary.brief(asked.methods) if summary is not None else None
    bias = (summary.hedge_bias(asked.lead, style, d.hedge_ece)
            if summary is not None and calibration is not None else None)
    # Rows that are the same question (same state, same chosen action) are answered once.
    x, chosen_given = asked.x, asked.chosen
    if d.discrete and len(x) > 1:
        key = x * (len(d.action_ids) + 1) + (0 if chosen_given is None else chosen_given + 1)
        _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
        inverse = inverse.reshape(-1)
        ux = x[first]
    else:
        first = np.arange(len(states))
        inverse = first
        ux = x
    numbers, chosen, values, evidence = _answer(
        d, lv, asked, ux, None if chosen_given is None else chosen_given[first], style)
    head = json.dumps({"agent": d.name, "version": lv.number, "method": asked.lead,
                       "style": style, "count": len(states),
                       **({"calibration": calibration} if calibration else {})}
                      )[:-1] + ', "results": ['
    if FAST_BATCH and fastjson.fits(*[numbers[k] for k in ("q", "distance")]):
        return fast_batch_body(d, ux, chosen, asked.compared, numbers, asked.methods, values,
                               evidence, style, inverse, head, bias)
    rows = _sentenced_rows(d, asked, ux, numbers, chosen, values, evidence, style)
    if bias is not None:
        for r in rows:
            r["explanation"] = hedge(r["explanation"], bias)
    encoded = [orjson.dumps(r) for r in rows]
    parts = [encoded[i] for i in inverse.tolist()]
    parts[0] = head.encode() + parts[0]  # one join, so the (large) body is copied once
    parts[-1] = parts[-1] + b"]}"
    return b", ".join(parts)


def answers(d: AgentDef, lv: LoadedVersion, asked: Asked, style: Style) -> list[bytes]:
    """The /explain body of each state of `asked`, as if each had been asked on its own.

    Several states: questions that came together (see `service.explain.batching`), the
    Q-network run once for all of them.
    """
    numbers, chosen, values, evidence = _answer(d, lv, asked, asked.x, asked.chosen, style)
    rows = _sentenced_rows(d, asked, asked.x, numbers, chosen, values, evidence, style)
    head = {"agent": d.name, "version": lv.number, "method": asked.lead, "style": style}
    return [orjson.dumps({**head, **row}) for row in rows]


def _answer(d: AgentDef, lv: LoadedVersion, asked: Asked, ux: NDArray[Any],
            chosen_given: NDArray[np.int64] | None, style: Style) -> tuple[
                dict[str, Any], NDArray[np.int64], NDArray[np.float64], NDArray[np.int64] | None]:
    """For the states `ux`: the numbers, the chosen actions, the values the sentences quote
    and the evidence behind them."""
    numbers = _numbers(d, lv, ux, asked.methods)
    for k, v in numbers.items():  # every number but the distance (infinite: null) is finite
        if k not in ("distance", "memory_est") and v is not None and not np.isfinite(v).all():
            raise errors.InvalidInput("states" if asked.batch else "state", "the agent's "
                                      "Q-network gives non-finite values for this input")
    cols = np.asarray(asked.compared)
    if chosen_given is not None:
        chosen = chosen_given
    else:
        chosen = cols[np.argmax(numbers["q"][:, cols], axis=1)]
    values = (numbers["q"] if style == "q_value" else numbers[asked.lead])[:, cols]
    evidence = lv.memory.t_total[ux][:, cols] if (lv.memory is not None and d.discrete) else None
    return numbers, chosen, values, evidence


def _sentenced_rows(d: AgentDef, asked: Asked, ux: NDArray[Any], numbers: dict[str, Any],
                    chosen: NDArray[np.int64], values: NDArray[np.float64],
                    evidence: NDArray[np.int64] | None, style: Style) -> list[dict[str, Any]]:
    places: Any = (d.labels or _StateNames()) if d.discrete else None
    explanations, counterfactuals = explain_rows(
        d.templates, chosen, asked.compared, values, style, evidence, d.min_evidence,
        places, ux if d.discrete else None,
        d.ends[ux] if (d.ends is not None and d.discrete) else None)
    return _rows(d, ux, chosen, asked.compared, numbers, asked.methods, explanations,
                 counterfactuals)


def _numbers(d: AgentDef, lv: LoadedVersion, ux: NDArray[Any],
             methods: list[str]) -> dict[str, Any]:
    """Q, distance, policy and every requested method's estimate, for all rows at once."""
    q, p = lv.values(ux)
    out: dict[str, Any] = {"q": q}
    if "introspection" in methods:
        out["introspection"] = d.introspection.from_q(q).p
    if "learning" in methods and p is not None:
        out["learning"] = np.clip(p, 0.0, 1.0)
    if "memory" in methods and lv.memory is not None:
        out["memory_est"] = lv.memory.estimate(ux)
        out["memory"] = out["memory_est"].p
    out["distance"] = estimated_distance(q, d.r_t, d.gamma)
    out["policy"] = softmax_policy(q, d.temperature) if d.temperature else None
    return out


def _rows(d: AgentDef, ux: NDArray[Any], chosen: NDArray[np.int64], compared: list[int],
          numbers: dict[str, Any], methods: list[str], explanations: list[str],
          counterfactuals: list[list[str]]) -> list[dict[str, Any]]:
    cols = np.asarray(compared)
    # Every float the rows quote, stacked so that one round and one tolist make them all
    # Python floats (6 decimals: shorter JSON, nothing a reader needs).
    dist = numbers["distance"]
    floats = [numbers["q"], np.where(np.isfinite(dist), dist, np.nan)]
    if numbers["policy"] is not None:
        floats.append(numbers["policy"])
    at: dict[str, int] = {}
    for m in methods:
        at[m] = len(floats)
        if m == "memory":
            e = numbers["memory_est"]
            floats += [e.p, e.low, e.high]
        else:
            floats.append(numbers[m])
    table = np.round(np.stack(floats)[:, :, cols], 6).tolist()
    q, dist_l = table[0], table[1]
    pol = table[2] if numbers["policy"] is not None else None
    evidence = numbers["memory_est"].evidence[:, cols].tolist() if "memory" in at else None
    ids = [d.action_ids[a] for a in compared]
    phrases = [d.phrases[a] for a in compared]
    states = ux.tolist() if d.discrete else [None] * len(ux)
    labels = d.labels
    chosen_l = chosen.tolist()
    rows = []
    for i, s in enumerate(states):
        acts = []
        for j in range(len(compared)):
            probs: dict[str, Any] = {}
            for m, k in at.items():
                if m == "memory":
                    probs[m] = {"p": table[k][i][j], "low": table[k + 1][i][j],
                                "high": table[k + 2][i][j],
                                "evidence": evidence[i][j]}  # type: ignore[index]
                else:
                    probs[m] = {"p": table[k][i][j]}
            dj = dist_l[i][j]
            acts.append({"action": ids[j], "phrase": phrases[j], "q_value": q[i][j],
                         "distance": None if dj != dj else dj,
                         "policy_probability": None if pol is None else pol[i][j],
                         "probabilities": probs})
        rows.append({"state": s, "state_label": labels[s] if (labels and s is not None) else None,
                     "chosen_action": d.action_ids[chosen_l[i]], "actions": acts,
                     "explanation": explanations[i], "counterfactuals": counterfactuals[i]})
    return rows
