"""An explanation as a value: the question's numbers, the action chosen, the evidence, the
calibration and the hedge, as arrays and fields (`Answer`), made by one function (`explain`)
for /explain, /explain/batch, the live view, the statements and the study trials.

Words come later (`sentences`: the renderer, `xrl_core.explain`), bytes last
(`service.explain.encode`); nothing downstream reads bytes back.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from service import errors
from service.calibration.summary import Summary
from service.explain.loaded import AgentDef, LoadedVersion
from service.explain.questions import Asked
from xrl_core.agents.policy import softmax_policy
from xrl_core.explain import Miscalibrated, Style, Templates, explain_rows, miscalibration
from xrl_core.success import estimated_distance

DECIMALS = 6
"""Numbers are stated to 6 decimals: shorter answers, nothing a reader needs lost."""


@dataclass(frozen=True)
class Estimate:
    """One method's probabilities of success, (R, K): rows by compared action."""

    p: NDArray[np.float64]
    low: NDArray[np.float64] | None = None
    high: NDArray[np.float64] | None = None
    evidence: NDArray[np.int64] | None = None
    """T_t, how many times each pair was tried (the memory-based method)."""


@dataclass(frozen=True)
class Answer:
    """The answer to an /explain question (one row) or an /explain/batch one (R distinct
    rows; `order` says which row answers each state asked, in the order asked)."""

    agent: str
    version: int
    method: str
    """The method the sentences quote."""
    style: Style
    methods: list[str]
    """The methods reported, in the order asked."""
    actions: list[str]
    """The ids of the actions compared, in the agent's order (the K columns)."""
    compared: list[int]
    """Their indices among the agent's actions."""
    state: NDArray[np.int64] | None
    """(R,) state ids of a discrete agent; None for observations."""
    state_label: list[str | None]
    chosen: NDArray[np.int64]
    """(R,) the chosen action of each row, as an index among the agent's actions."""
    q: NDArray[np.float64]
    distance: NDArray[np.float64]
    """(R, K) estimated actions to the goal; NaN where there is none (Q <= 0)."""
    policy: NDArray[np.float64] | None
    estimates: dict[str, Estimate]
    quoted: NDArray[np.float64]
    """(R, K) the numbers the sentences quote (the lead's P, or Q), unrounded."""
    evidence: NDArray[np.int64] | None
    """(R, K) how many times each pair was tried, where the agent has memory counts."""
    min_evidence: int
    """Fewer tries than this hedge a sentence (thin evidence)."""
    ends: NDArray[np.int64] | None
    """(R,) 0, or 1 (goal) / 2 (failure) for a terminal state."""
    order: NDArray[np.int64]
    templates: Templates
    """The agent's words, for the renderer."""
    labels: list[str] | None
    """The agent's state labels (for the places the hedges name)."""
    calibration: dict[str, dict[str, Any]] | None = None
    """Per reported method with enough resolved outcomes: ece, brier, n, source."""
    miscalibrated: Miscalibrated | None = None
    """Which way the lead's estimates have been off, where the sentences are hedged for it."""

    @property
    def chosen_columns(self) -> list[int]:
        """Per row, the chosen action's column among those compared."""
        col_of = {c: j for j, c in enumerate(self.compared)}
        return [col_of[c] for c in self.chosen.tolist()]

    @property
    def chosen_actions(self) -> list[str]:
        """Per row, the chosen action's id."""
        return [self.actions[j] for j in self.chosen_columns]

    @property
    def count(self) -> int:
        """The states asked."""
        return len(self.order)

    def row(self, i: int) -> Answer:
        """The answer to the i-th state asked, as if it alone had been asked."""
        r = int(self.order[i])
        at = slice(r, r + 1)

        def cut(a: Any) -> Any:
            return None if a is None else a[at]

        return dataclasses.replace(
            self, state=cut(self.state), state_label=self.state_label[at],
            chosen=self.chosen[at], q=self.q[at], distance=self.distance[at],
            policy=cut(self.policy),
            estimates={m: Estimate(e.p[at], cut(e.low), cut(e.high), cut(e.evidence))
                       for m, e in self.estimates.items()},
            quoted=self.quoted[at], evidence=cut(self.evidence), ends=cut(self.ends),
            order=np.zeros(1, dtype=np.int64))


def explain(d: AgentDef, lv: LoadedVersion, asked: Asked,
            summary: Summary | None = None) -> Answer:
    """The answer to a checked question, calibration and hedge included: every read endpoint
    takes its answer from here."""
    return calibrated(d, answer(d, lv, asked), summary)


def answer(d: AgentDef, lv: LoadedVersion, asked: Asked) -> Answer:
    """The numbers of every method for all the states at once (one call of the version's
    model); rows that are the same question (same state, same chosen action) made once."""
    x, chosen_given = asked.x, asked.chosen
    if d.discrete and len(x) > 1:
        key = x * (len(d.action_ids) + 1) + (0 if chosen_given is None else chosen_given + 1)
        _, first, order = np.unique(key, return_index=True, return_inverse=True)
        order = order.reshape(-1)
        ux = x[first]
        chosen_given = None if chosen_given is None else chosen_given[first]
    else:
        order = np.arange(len(x))
        ux = x
    q, p = lv.values(ux)
    cols = np.asarray(asked.compared)
    estimates_all = _estimates(d, lv, ux, q, p, asked.methods)
    policy = softmax_policy(q, d.temperature) if d.temperature else None
    # Every number but the distance (infinite: null) is finite.
    if not all(np.isfinite(v).all() for v in [q, *(e.p for e in estimates_all.values()),
                                                *([] if policy is None else [policy])]):
        raise errors.InvalidInput("states" if asked.batch else "state", "the agent's "
                                  "Q-network gives non-finite values for this input")
    chosen = (chosen_given if chosen_given is not None
              else cols[np.argmax(q[:, cols], axis=1)])
    quoted = (q if asked.style == "q_value" else estimates_all[asked.lead].p)[:, cols]
    memory = lv.memory
    evidence = memory.t_total[ux][:, cols] if (memory is not None and d.discrete) else None
    dist = estimated_distance(q, d.r_t, d.gamma)

    # Every number the answer states, rounded in one pass.
    floats = [q, np.where(np.isfinite(dist), dist, np.nan), *([] if policy is None else [policy])]
    for e in estimates_all.values():
        floats += [e.p] + ([] if e.low is None or e.high is None else [e.low, e.high])
    table = iter(np.round(np.stack(floats)[:, :, cols], DECIMALS))
    q_s, dist_s = next(table), next(table)
    policy_s = None if policy is None else next(table)
    estimates = {}
    for m, e in estimates_all.items():
        p_s = next(table)
        low = high = None
        if e.low is not None and e.high is not None:
            low, high = next(table), next(table)
        estimates[m] = Estimate(p_s, low, high,
                                None if e.evidence is None else e.evidence[:, cols])
    states = ux if d.discrete else None
    labels = d.labels
    return Answer(
        agent=d.name, version=lv.number, method=asked.lead, style=asked.style,
        methods=asked.methods, actions=[d.action_ids[a] for a in asked.compared],
        compared=asked.compared, state=states,
        state_label=([labels[s] for s in states.tolist()] if labels and states is not None
                     else [None] * len(ux)),
        chosen=chosen, q=q_s, distance=dist_s, policy=policy_s, estimates=estimates,
        quoted=quoted,
        evidence=evidence, min_evidence=d.min_evidence,
        ends=d.ends[ux] if (d.ends is not None and d.discrete) else None, order=order,
        templates=d.templates, labels=labels)


def _estimates(d: AgentDef, lv: LoadedVersion, ux: NDArray[Any], q: NDArray[np.float64],
               p: NDArray[np.float64] | None, methods: list[str]) -> dict[str, Estimate]:
    """Every requested method's estimates (all the agent's actions), in `methods`' order."""
    out: dict[str, Estimate] = {}
    for m in methods:
        if m == "introspection":
            out[m] = Estimate(d.introspection.from_q(q).p)
        elif m == "learning" and p is not None:
            out[m] = Estimate(np.clip(p, 0.0, 1.0))
        elif m == "memory" and lv.memory is not None:
            e = lv.memory.estimate(ux)
            out[m] = Estimate(e.p, e.low, e.high, e.evidence)
    return out


def calibrated(d: AgentDef, a: Answer, summary: Summary | None) -> Answer:
    """The answer with the version's calibration of the methods it reports, and the hedge
    where the lead's ECE is above the agent's `hedge_ece`."""
    if summary is None:
        return a
    calibration = summary.brief(a.methods)
    if calibration is None:
        return a
    bias = summary.hedge_bias(a.method, a.style, d.hedge_ece)
    return dataclasses.replace(a, calibration=calibration,
                               miscalibrated=None if bias is None else miscalibration(bias))


@dataclass(frozen=True)
class Said:
    """An answer's words: per row, the explanation and the counterfactuals."""

    explanations: list[str]
    counterfactuals: list[list[str]]


def sentences(a: Answer) -> Said:
    """The renderer's words for every row of the answer."""
    explanations, counterfactuals = explain_rows(
        a.templates, a.chosen, a.compared, a.quoted, a.style, a.evidence, a.min_evidence,
        a.labels, a.state, a.ends, a.miscalibrated)
    return Said(explanations, counterfactuals)
