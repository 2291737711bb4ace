"""An /explain question checked against its agent: states parsed, actions and methods
resolved. Everything a client can get wrong is refused here, as a 4xx naming the field."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from service import errors
from service.calibration.summary import Summary
from service.explain.images import decode_png
from service.explain.loaded import AgentDef, LoadedVersion
from service.registry.rules import BEST_CALIBRATED, lead_method
from xrl_core.explain import Style


def _field(batch: bool, name: str, i: int) -> list[str | int] | str:
    return [name + "s", i] if batch else name


def parse_states(d: AgentDef, states: list[Any], batch: bool) -> NDArray[Any]:
    """State ids (N,) for discrete agents, observations (N, *shape) for box agents."""
    if d.discrete:
        n = d.n_states
        if all(type(s) is int for s in states):
            try:
                idx = np.array(states, dtype=np.int64)
            except OverflowError:
                idx = np.array([s if -1 < s < n else -1 for s in states], dtype=np.int64)
            bad = np.flatnonzero((idx < 0) | (idx >= n))
            if bad.size:
                i = int(bad[0])
                raise errors.StateOutOfRange(states[i], n, d.labels, _field(batch, "state", i))
            return idx
        out = np.empty(len(states), dtype=np.int64)
        for i, s in enumerate(states):
            if type(s) is int and 0 <= s < n:
                out[i] = s
            elif isinstance(s, str) and s in d.label_index:
                out[i] = d.label_index[s]
            elif isinstance(s, int | str):
                raise errors.StateOutOfRange(s, n, d.labels, _field(batch, "state", i))
            else:
                raise errors.BadShape(_field(batch, "state", i), "this agent has discrete "
                                      "states: expected a state id or label, not an array")
        return out
    shape = list(d.observation["shape"])
    dtype = d.observation["dtype"]
    obs = np.empty([len(states), *shape], dtype=np.float64)
    for i, s in enumerate(states):
        f = _field(batch, "state", i)
        if isinstance(s, str):
            obs[i] = decode_png(s, shape, f)
            continue
        if not isinstance(s, list):
            raise errors.BadShape(f, f"expected an array of shape {shape} or a base64 PNG")
        try:
            a = np.asarray(s, dtype=np.float64)
        except (ValueError, TypeError) as e:
            raise errors.BadShape(f, f"expected a numeric array of shape {shape}") from e
        if list(a.shape) != shape:
            raise errors.BadShape(f, f"has shape {list(a.shape)}; expected {shape}")
        if not np.isfinite(a).all():
            raise errors.NonFinite(f)
        if dtype == "uint8" and ((a < 0) | (a > 255) | (a != np.round(a))).any():
            raise errors.BadShape(f, "expected integers from 0 to 255 (dtype uint8)")
        obs[i] = a
    return obs


def _action_indices(d: AgentDef, ids: list[str], name: str, batch: bool) -> list[int]:
    index = {a: i for i, a in enumerate(d.action_ids)}
    out = []
    for i, a in enumerate(ids):
        if a not in index:
            raise errors.UnknownAction(a, d.action_ids, [name, i] if batch else name)
        out.append(index[a])
    return out


def _methods(d: AgentDef, lv: LoadedVersion,
             methods: Sequence[str] | None) -> tuple[list[str], str]:
    """The methods to report (all the version has, unless asked) and the one that leads."""
    available = lv.methods
    lead = lead_method(methods, d.default_method, available)
    if methods is None:
        return available, lead
    for i, m in enumerate(methods):
        if m not in available:
            why = {"memory": "it has no memory counts (upload t_total and t_success, or report "
                             "episodes)",
                   "learning": "it has no P-table or success head"}[m]
            raise errors.MethodUnavailable(["methods", i], f"method {m!r} is not available for "
                                           f"version {lv.number} of agent {d.name!r}: {why}")
    return list(dict.fromkeys(methods)), lead


@dataclass
class Asked:
    """An /explain question checked against the agent, its states parsed."""

    methods: list[str]
    """The estimates to give, in the order the answer lists them."""
    lead: str
    """The method the sentences quote: the first asked for, else the agent's default (which
    need not be first in `methods`)."""
    compared: list[int]
    """The actions compared (indices, ascending)."""
    chosen: NDArray[np.int64] | None
    """The chosen action of each state, when the request names them."""
    x: NDArray[Any]
    """State ids (N,) of a discrete agent, observations (N, *shape) of a box agent."""
    batch: bool = False
    """Asked by /explain/batch (its fields are `states`, `chosen_actions`)."""
    style: Style = "probability"


def ask(d: AgentDef, lv: LoadedVersion, states: list[Any], actions: list[str] | None,
        chosen_actions: list[str] | None, methods: Sequence[str] | None, batch: bool,
        style: Style = "probability", summary: Summary | None = None) -> Asked:
    """Check an /explain (batch=False, one state) or /explain/batch question; raises its 4xx.

    With the version's calibration `summary`, an agent whose default method is
    `best_calibrated` is led, where the request names no method, by the one with the lowest
    Brier score among those with enough resolved outcomes."""
    methods_out, lead = _methods(d, lv, methods)
    if summary is not None and not methods and d.default_method == BEST_CALIBRATED:
        lead = summary.best(methods_out) or lead
    n_actions = len(d.action_ids)
    compared_set = set(_action_indices(d, actions, "actions", True) if actions
                       else range(n_actions))
    chosen_given: NDArray[np.int64] | None = None
    if chosen_actions is not None:
        if batch and len(chosen_actions) != len(states):
            raise errors.BadShape("chosen_actions", f"has {len(chosen_actions)} entries; "
                                  f"expected one per state ({len(states)})")
        chosen_given = np.asarray(_action_indices(
            d, chosen_actions, "chosen_actions" if batch else "chosen_action", batch),
            dtype=np.int64)
        compared_set.update(chosen_given.tolist())
    return Asked(methods_out, lead, sorted(compared_set), chosen_given,
                 parse_states(d, states, batch), batch, style)


ANSWER_BYTES_PER_STATE = 400
ANSWER_BYTES_PER_ACTION = 400
"""An /explain/batch answer's bytes per state and per compared action of a state, estimated
on the safe side (ids, phrases, numbers of every method, a sentence and a counterfactual)."""


def check_batch_size(d: AgentDef, states: list[Any], actions: list[str] | None,
                     max_observation_bytes: int, max_answer_bytes: int) -> None:
    """Refuse a batch whose observations would take more than `max_observation_bytes` decoded
    (XRL_MAX_BATCH_OBSERVATION_BYTES), or whose answer would be larger than `max_answer_bytes`
    (XRL_MAX_BATCH_ANSWER_BYTES), before any of it is decoded or computed."""
    n = len(states)
    if not d.discrete:
        per = 8 * math.prod(d.observation["shape"])  # decoded as float64
        if n * per > max_observation_bytes:
            raise errors.BadShape("states", f"has {n} observations of {per} bytes each "
                                  f"decoded; at most {max_observation_bytes // per} per call "
                                  "(setting XRL_MAX_BATCH_OBSERVATION_BYTES)")
    k = min(len(d.action_ids), len(set(actions))) if actions else len(d.action_ids)
    per_state = ANSWER_BYTES_PER_STATE + ANSWER_BYTES_PER_ACTION * k
    if n * per_state > max_answer_bytes:
        raise errors.BadShape("states", f"has {n} states comparing {k} actions each: the "
                              f"answer would take about {n * per_state} bytes; at most "
                              f"{max(1, max_answer_bytes // per_state)} states of {k} actions "
                              "per call (setting XRL_MAX_BATCH_ANSWER_BYTES)")
