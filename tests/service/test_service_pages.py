"""The pages' routes, the live board, the sentences a person reads, and the docs' examples."""

from __future__ import annotations

import json

import pytest

from service.app import DESCRIPTION, TAGLINE
from service.live import LiveBoard, live_folder
from service.schemas import EXPLAIN_BATCH_EXAMPLE, EXPLAIN_EXAMPLES

NAV = "navigation-deterministic"


@pytest.mark.parametrize("path", ["/", f"/agents/{NAV}", f"/agents/{NAV}/live", "/study/s1"])
def test_the_pages_are_served_with_a_strict_policy(client, path):
    r = client.get(path)
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    csp = r.headers["content-security-policy"]
    assert "script-src 'self'" in csp and "unsafe-inline" not in csp
    assert "<script>" not in r.text  # scripts come from files only
    assert '<html lang="en">' in r.text and 'name="viewport"' in r.text


def test_the_pages_assets_are_served(client):
    scripts = ("common.js", "index.js", "agent.js", "samples.js", "live.js", "study.js")
    for name in ("site.css", *scripts):
        assert client.get(f"/static/pages/{name}").status_code == 200, name
    js = "".join(client.get(f"/static/pages/{n}").text for n in scripts)
    assert "innerHTML" not in js and "insertAdjacentHTML" not in js and "eval(" not in js


def test_the_tagline_is_the_demos_real_answer(client, demo):
    answer = client.post("/explain", json={"agent": NAV, "state": "room 0",
                                           "chosen_action": "right"}).json()
    assert answer["explanation"] == TAGLINE
    assert TAGLINE in DESCRIPTION
    assert TAGLINE in client.get("/openapi.json").json()["info"]["description"]


def test_the_swagger_examples_are_real_questions_about_the_demo(client, demo):
    spec = client.get("/openapi.json").json()
    body = spec["paths"]["/explain"]["post"]["requestBody"]["content"]["application/json"]
    assert body["examples"].keys() == EXPLAIN_EXAMPLES.keys()
    for example in body["examples"].values():
        r = client.post("/explain", json=example["value"])
        assert r.status_code == 200, (example, r.text)
    schemas = spec["components"]["schemas"]
    assert schemas["ExplainRequest"]["examples"][0]["agent"] == NAV
    assert client.post("/explain/batch", json=EXPLAIN_BATCH_EXAMPLE).status_code == 200
    for name in ("RatingCreate", "StudyCreate"):
        example = schemas[name]["examples"][0]
        assert example["agent"] == NAV
    r = client.put("/v1/studies/example", json=schemas["StudyCreate"]["examples"][0])
    assert r.status_code == 201
    assert client.post("/v1/ratings", json=schemas["RatingCreate"]["examples"][0]).status_code \
        == 201


def test_terminal_states_say_the_task_is_over(client, demo):
    goal = client.post("/explain", json={"agent": NAV, "state": "room 5"}).json()
    assert goal["explanation"] == ("Nothing I do from room 5 changes anything: the task is "
                                   "over, and it ended in reaching the table.")
    assert goal["counterfactuals"] == ["Moving to the right would not change anything either.",
                                       "Staying in the same room would not change anything "
                                       "either."]
    out = client.post("/explain", json={"agent": NAV, "state": "outside", "style": "q_value"})
    assert out.json()["explanation"].endswith("the task is over, and it ended without reaching "
                                              "the table.")
    agent = client.get(f"/v1/agents/{NAV}").json()
    assert agent["observation"]["goal_states"] == ["room 5"]
    bad = client.post("/v1/agents", json={**{k: agent[k] for k in (
        "goal", "actions", "r_t", "gamma")}, "name": "bad", "observation": {
        "type": "discrete", "n": 2, "goal_states": ["room 9"]}})
    assert bad.status_code == 422 and "goal_states" in bad.text


def test_a_chosen_action_at_zero_says_although(client, demo):
    out = client.post("/explain", json={"agent": NAV, "state": "room 4",
                                        "chosen_action": "right"}).json()
    assert out["explanation"] == (
        "I chose to move to the right, although it has only a 0% probability of reaching the "
        "table (I have tried it only 3 times from room 4, so I am not sure yet); moving to the "
        "left has 100%.")


@pytest.mark.parametrize("style", ["probability", "q_value"])
def test_a_batch_words_every_state_as_explain_does(client, demo, style):
    states = list(range(7)) * 3
    chosen = (["left"] * 7) + (["right"] * 7) + (["stay"] * 7)
    body = {"agent": NAV, "states": states, "chosen_actions": chosen, "style": style,
            "methods": ["memory", "learning", "introspection"]}
    fast = client.post("/explain/batch", json=body).json()
    for s, a, res in zip(states, chosen, fast["results"], strict=True):
        one = client.post("/explain", json={"agent": NAV, "state": s, "chosen_action": a,
                                            "style": style, "methods": body["methods"]}).json()
        assert (res["explanation"], res["counterfactuals"]) == (one["explanation"],
                                                                 one["counterfactuals"])
    words = " ".join(r["explanation"] for r in fast["results"])
    assert "although" in words and "Nothing I do from room 5" in words


def test_the_live_view_reads_what_explain_answered(client, demo):
    assert client.get(f"/v1/agents/{NAV}/live").status_code == 404
    answer = client.post("/explain", json={"agent": NAV, "state": "room 2"}).json()
    assert client.app.state.live.flush()
    r = client.get(f"/v1/agents/{NAV}/live")
    assert r.status_code == 200 and r.json()["answer"] == answer and r.json()["asked_at"]
    assert client.get(f"/v1/agents/{NAV}/live",
                      headers={"If-None-Match": r.headers["etag"]}).status_code == 304
    assert client.get("/v1/agents/..%2Fetc/live").status_code == 404


@pytest.mark.parametrize("states", [["room 0", "room 3", "room 1"], ["room 2", "room 0", "room 2"]])
def test_a_batchs_last_answer_is_the_latest_on_the_live_view(client, demo, states):
    methods = ["memory", "learning", "introspection"]
    r = client.post("/explain/batch", json={"agent": NAV, "states": states, "methods": methods,
                                            "chosen_actions": ["right", "left", "stay"]})
    assert r.status_code == 200, r.text
    assert client.app.state.live.flush()
    live = client.get(f"/v1/agents/{NAV}/live").json()
    one = client.post("/explain", json={"agent": NAV, "state": states[-1], "methods": methods,
                                        "chosen_action": "stay"}).json()
    assert live["answer"] == one
    assert live["answer"]["explanation"] == r.json()["results"][-1]["explanation"]


def test_the_live_board_is_shared_by_workers_and_outlives_them(tmp_path):
    one, two = LiveBoard(tmp_path, per_second=5), LiveBoard(tmp_path, per_second=5)
    one.record("bot", b'{"n": 1}')  # written at once
    assert one.flush()
    first = one._last["bot"]  # when the board wrote it (its own monotonic clock)
    for n in range(2, 7):  # a burst: one write when the interval is over, of the last
        one.record("bot", b'{"n": %d}' % n)
    assert json.loads(two.latest("bot")[1])["answer"] == {"n": 1}
    assert one.flush()
    assert one.writes == 2 and one.interval == 0.2
    assert one._last["bot"] - first >= one.interval  # the second waited out the interval
    assert json.loads(two.latest("bot")[1])["answer"] == {"n": 6}
    two.record("bot", b'{"n": 7}')  # another worker answers the next question
    assert two.flush()
    restarted = LiveBoard(tmp_path)
    etag, body = restarted.latest("bot")
    assert json.loads(body)["answer"] == {"n": 7} and etag == one.latest("bot")[0]
    assert restarted.latest("nobody") is None and restarted.latest("../x") is None
    assert not list(tmp_path.glob(".*.tmp"))


def test_the_live_folder_follows_the_database():
    assert str(live_folder("sqlite:///data/xrl.db")) == "data/live"
    assert str(live_folder("sqlite:////srv/x/xrl.db")) == "/srv/x/live"
    assert str(live_folder("postgresql+psycopg://u@h/db")) == "data/live"
    assert str(live_folder("sqlite:///a.db", "/tmp/live")) == "/tmp/live"
