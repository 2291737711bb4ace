"""The read path as one pipeline (issue 22): a batch of one state and a single question give
the same answer, and the bytes of both endpoints are what serialising their response models
gives, for every demo agent and a broad set of questions."""

from __future__ import annotations

import itertools
from typing import Any

import pytest
from fastapi.testclient import TestClient

from service.demo import DEMO_AGENTS, register_sorting, sorting_samples
from service.schemas import ExplainBatchResponse, ExplainResponse

HEAD = ("agent", "version", "method", "style", "calibration")


def questions(agent: str) -> list[tuple[Any, dict[str, Any]]]:
    """(state, options) pairs: every style, several method lists, chosen actions and
    actions compared."""
    if agent == "sorting":
        states: list[Any] = [s.image for s in sorting_samples()][:2]
        actions, methods = ["grab", "drop", "right", "left"], [None, ["introspection"]]
    else:
        states = [0, 3, 4, 5, 6, "room 2"]
        actions = ["left", "right", "stay"]
        methods = [None, ["memory"], ["learning", "introspection"],
                   ["introspection", "memory", "learning"]]
    out = []
    for state, style, m, chosen, compared in itertools.product(
            states, ("probability", "q_value"), methods, [None, actions[1]],
            [None, actions[:2]]):
        o: dict[str, Any] = {"style": style}
        if m is not None:
            o["methods"] = m
        if chosen is not None:
            o["chosen_action"] = chosen
        if compared is not None:
            o["actions"] = compared
        out.append((state, o))
    return out


@pytest.fixture
def agents(app: Any, demo: Any) -> list[str]:
    with app.state.sessions() as session:
        register_sorting(session)
    return [*DEMO_AGENTS, "sorting"]


def test_a_batch_of_one_and_a_single_question_give_the_same_answer(client: TestClient,
                                                                    agents: list[str]):
    # Episodes for one agent: its answers carry a calibration.
    r = client.post("/v1/agents/navigation-stochastic/episodes", json={"episodes": [
        {"episode_id": f"e{k}", "success": k % 3 != 0,
         "steps": [{"state": 0, "action": "right"}, {"state": 2, "action": "left"}]}
        for k in range(40)]})
    assert r.status_code == 200, r.text
    seen_calibration = False
    for agent in agents:
        for state, o in questions(agent):
            one = client.post("/explain", json={"agent": agent, "state": state, **o})
            assert one.status_code == 200, one.text
            batch_body = {k: v for k, v in o.items() if k != "chosen_action"}
            if "chosen_action" in o:
                batch_body["chosen_actions"] = [o["chosen_action"]]
            batch = client.post("/explain/batch", json={"agent": agent, "states": [state],
                                                        **batch_body})
            assert batch.status_code == 200, batch.text
            # The bytes are the models' own serialisation.
            assert one.content == ExplainResponse.model_validate_json(
                one.content).model_dump_json().encode()
            assert batch.content == ExplainBatchResponse.model_validate_json(
                batch.content).model_dump_json().encode()
            single, many = one.json(), batch.json()
            assert many["count"] == 1
            assert {k: many.get(k) for k in HEAD} == {k: single.get(k) for k in HEAD}
            assert many["results"][0] == {k: v for k, v in single.items() if k not in HEAD}
            seen_calibration |= "calibration" in single
    assert seen_calibration


def test_a_batch_answers_each_state_as_a_single_question_does(client: TestClient,
                                                             agents: list[str]):
    for agent in agents:
        states = [s for s, _ in questions(agent)][::16]
        batch = client.post("/explain/batch", json={"agent": agent, "states": states * 2})
        assert batch.status_code == 200, batch.text
        assert batch.content == ExplainBatchResponse.model_validate_json(
            batch.content).model_dump_json().encode()
        for state, result in zip(states * 2, batch.json()["results"], strict=True):
            single = client.post("/explain", json={"agent": agent, "state": state}).json()
            assert result == {k: v for k, v in single.items() if k not in HEAD}
