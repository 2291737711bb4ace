import base64
import io
import re
import time

import numpy as np
import pytest
from PIL import Image
from service_helpers import messages, tables, tabular_agent

from service.app import create_app
from service.schemas import ExplainBatchResponse
from xrl_core.agents.networks import MLP, PaperCNN, weights_to_bytes
from xrl_core.explain import format_percent, format_q
from xrl_core.success import IntrospectionEstimator, MemoryEstimator

PAPER_FORM = re.compile(r"^I chose to move to the (right|left) because it has an? "
                        r"\d{1,3}(\.\d)?% probability of reaching the table\.$")


def explain(client, **body):
    r = client.post("/explain", json=body)
    assert r.status_code == 200, r.text
    return r.json()


@pytest.mark.parametrize("agent", ["navigation-deterministic", "navigation-stochastic"])
def test_paper_situation_1_room_0_right(client, demo, agent):
    t = demo[agent]
    sigma = 0.0 if agent.endswith("deterministic") else 0.1
    out = explain(client, agent=agent, state="room 0", chosen_action="right")
    p = IntrospectionEstimator(t["q_table"], 1.0, sigma).estimate([0]).p[0]
    assert out["method"] == "introspection" and out["chosen_action"] == "right"
    assert out["state"] == 0 and out["state_label"] == "room 0"
    assert out["explanation"] == (f"I chose to move to the right because it has a "
                                  f"{format_percent(p[1])} probability of reaching the table.")
    assert PAPER_FORM.match(out["explanation"])
    cf = dict(zip(["left", "stay"], out["counterfactuals"], strict=True))
    assert cf["left"].startswith("I did not choose to move to the left ")
    assert f"{format_percent(p[0])} probability of reaching the table, compared to " \
           f"{format_percent(p[1])} for moving to the right." in cf["left"]
    assert cf["stay"].startswith("I did not choose to stay in the same room ")
    # The paper's baseline wording, for user studies that compare the two.
    out = explain(client, agent=agent, state="room 0", chosen_action="right", style="q_value")
    assert out["explanation"] == ("I chose to move to the right because it has a Q-value of "
                                  f"{format_q(t['q_table'][0, 1])}.")


def test_paper_situation_2_room_4_left_to_the_goal(client, demo):
    t = demo["navigation-deterministic"]
    out = explain(client, agent="navigation-deterministic", state="room 4")
    assert out["chosen_action"] == "left"  # the policy's own preference: the goal is left
    q = t["q_table"][4, 0]
    p = IntrospectionEstimator(t["q_table"], 1.0, 0.0).estimate([4]).p[0, 0]
    assert out["explanation"] == (f"I chose to move to the left because it has a "
                                  f"{format_percent(p)} probability of reaching the table.")
    assert PAPER_FORM.match(out["explanation"])
    assert q > 0.99 and format_percent(p) in ("100%", "99.9%")  # one action from the table
    right = next(a for a in out["actions"] if a["action"] == "right")
    assert "only" in out["counterfactuals"][0] and right["probabilities"]["introspection"][
        "p"] < p
    out = explain(client, agent="navigation-deterministic", state=4, style="q_value")
    assert out["explanation"] == f"I chose to move to the left because it has a Q-value of " \
                                 f"{format_q(q)}."


def test_every_number_of_the_response(client, demo):
    t = demo["navigation-stochastic"]
    out = explain(client, agent="navigation-stochastic", state=3)
    assert out["agent"] == "navigation-stochastic" and out["version"] == 1
    assert [a["action"] for a in out["actions"]] == ["left", "right", "stay"]
    mem = MemoryEstimator(t["t_total"], t["t_success"]).estimate([3])
    intro = IntrospectionEstimator(t["q_table"], 1.0, 0.1).estimate([3]).p
    q = t["q_table"][3]
    pol = np.exp(q / 0.25) / np.exp(q / 0.25).sum()
    for j, a in enumerate(out["actions"]):
        assert a["q_value"] == pytest.approx(q[j], abs=1e-6)
        expected_n = np.log(q[j]) / np.log(0.9) if q[j] > 0 else None
        assert a["distance"] == (None if expected_n is None else pytest.approx(expected_n,
                                                                                abs=1e-5))
        probs = a["probabilities"]
        assert probs["memory"]["evidence"] == t["t_total"][3, j]
        assert probs["memory"]["p"] == pytest.approx(mem.p[0, j], abs=1e-6)
        assert probs["memory"]["low"] == pytest.approx(mem.low[0, j], abs=1e-6)
        assert probs["memory"]["high"] == pytest.approx(mem.high[0, j], abs=1e-6)
        assert probs["learning"]["p"] == pytest.approx(np.clip(t["p_table"][3, j], 0, 1),
                                                       abs=1e-6)
        assert probs["introspection"]["p"] == pytest.approx(intro[0, j], abs=1e-6)
        assert a["policy_probability"] == pytest.approx(pol[j], abs=1e-6)
    assert out["chosen_action"] == ["left", "right", "stay"][int(np.argmax(q))]


def test_methods_choose_the_wording_and_what_is_reported(client, demo):
    t = demo["navigation-deterministic"]
    out = explain(client, agent="navigation-deterministic", state=0, chosen_action="right",
                  methods=["memory"])
    assert out["method"] == "memory"
    assert set(out["actions"][0]["probabilities"]) == {"memory"}
    p = t["t_success"][0, 1] / t["t_total"][0, 1]
    assert out["explanation"] == (f"I chose to move to the right because it has a "
                                  f"{format_percent(p)} probability of reaching the table.")
    out = explain(client, agent="navigation-deterministic", state=0, methods=["learning",
                                                                              "introspection"])
    assert out["method"] == "learning"
    assert set(out["actions"][0]["probabilities"]) == {"learning", "introspection"}


def test_actions_restrict_the_comparison(client, demo):
    out = explain(client, agent="navigation-deterministic", state=0, actions=["right", "stay"])
    assert [a["action"] for a in out["actions"]] == ["right", "stay"]
    assert out["chosen_action"] in ("right", "stay") and len(out["counterfactuals"]) == 1
    out = explain(client, agent="navigation-deterministic", state=0, actions=["stay"],
                  chosen_action="left")  # the chosen action is always compared
    assert [a["action"] for a in out["actions"]] == ["left", "stay"]


def test_thin_evidence_is_said_in_the_sentence(client, nav_tables):
    client.post("/v1/agents", json=tabular_agent())
    t = dict(nav_tables["navigation-deterministic"])
    t["t_total"] = np.array([[2, 40, 0]] + [[0, 0, 0]] * 6)
    t["t_success"] = np.array([[1, 39, 0]] + [[0, 0, 0]] * 6)
    client.post("/v1/agents/nav/versions", json=tables(t))
    out = explain(client, agent="nav", state=0, chosen_action="left", methods=["memory"])
    assert out["explanation"].startswith(
        "I chose to move to the left, although it has only a 50% probability of reaching the "
        "table (I have tried it only 2 times from room 0, so I am not sure yet); moving to the "
        "right has ")
    out = explain(client, agent="nav", state=0, chosen_action="right", methods=["memory"])
    assert "not sure" not in out["explanation"]  # 40 tries are enough
    out = explain(client, agent="nav", state=0, chosen_action="left", methods=["memory"])
    assert out["counterfactuals"][1].endswith("(I have never tried it from room 0, so this is "
                                              "only a guess).")
    assert "not sure" not in out["counterfactuals"][0]  # 40 tries are enough
    out = explain(client, agent="nav", state=0, chosen_action="left", style="q_value")
    assert "tried" not in out["explanation"]


@pytest.mark.parametrize(("body", "status", "words"), [
    ({"agent": "ghost", "state": 0}, 404, "unknown agent 'ghost'"),
    ({"agent": "navigation-deterministic", "state": 7}, 422,
     "state: state 7 is out of range; expected an integer from 0 to 6 or one of the labels"),
    ({"agent": "navigation-deterministic", "state": -1}, 422, "out of range"),
    ({"agent": "navigation-deterministic", "state": "kitchen"}, 422, "'room 0'"),
    ({"agent": "navigation-deterministic", "state": [0, 1]}, 422, "discrete states"),
    ({"agent": "navigation-deterministic", "state": 0.5}, 422, "state"),
    ({"agent": "navigation-deterministic", "state": 0, "chosen_action": "jump"}, 422,
     "chosen_action: unknown action 'jump'; expected one of ['left', 'right', 'stay']"),
    ({"agent": "navigation-deterministic", "state": 0, "actions": ["up"]}, 422,
     "actions.0: unknown action 'up'"),
    ({"agent": "navigation-deterministic", "state": 0, "methods": ["magic"]}, 422, "methods"),
    ({"agent": "navigation-deterministic", "state": 0, "style": "poem"}, 422, "style"),
    ({"agent": "navigation-deterministic", "state": 0, "version": 1, "alias": "beta"}, 404,
     "no alias 'beta'"),
    ({"agent": "navigation-deterministic", "state": 0, "version": 3}, 404, "no version 3"),
    ({"agent": "navigation-deterministic", "state": 0, "alias": "beta"}, 404, "no alias 'beta'"),
    ({"state": 0}, 422, "agent: Field required"),
    ({"agent": "navigation-deterministic", "state": 99999999999999999999999}, 422, "state"),
])
def test_explain_errors(client, demo, body, status, words):
    r = client.post("/explain", json=body)
    assert r.status_code == status, r.text
    assert words in messages(r)


def test_malformed_json_and_agent_without_versions(client, demo):
    r = client.post("/explain", content=b"{not json", headers={"content-type": "application/json"})
    assert r.status_code == 422
    client.post("/v1/agents", json=tabular_agent("empty"))
    r = client.post("/explain", json={"agent": "empty", "state": 0})
    assert r.status_code == 404 and "has no version yet" in r.json()["detail"]


def test_batch_is_the_single_answers_in_one_call(client, demo):
    states = [0, "room 4", 3, 0, 2, 6, 5, 1]
    r = client.post("/explain/batch", json={"agent": "navigation-stochastic", "states": states})
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["count"] == len(states) and out["method"] == "introspection"
    for s, res in zip(states, out["results"], strict=True):
        single = explain(client, agent="navigation-stochastic", state=s)
        for k in ("agent", "version", "method", "style"):
            single.pop(k)
        assert res == single
    chosen = ["right"] * len(states)
    out = client.post("/explain/batch", json={"agent": "navigation-stochastic", "states": states,
                                              "chosen_actions": chosen,
                                              "style": "q_value"}).json()
    assert all(r["chosen_action"] == "right" for r in out["results"])
    assert all("Q-value" in r["explanation"] or r["explanation"].startswith("Nothing I do")
               for r in out["results"])  # rooms 5 and 6 end the task


def test_batch_errors_name_the_index(client, demo):
    r = client.post("/explain/batch", json={"agent": "navigation-deterministic",
                                            "states": [0, 1, 9]})
    assert r.status_code == 422 and "states.2: state 9 is out of range" in messages(r)
    r = client.post("/explain/batch", json={"agent": "navigation-deterministic",
                                            "states": [0, "garden"]})
    assert r.status_code == 422 and "states.1" in messages(r)
    r = client.post("/explain/batch", json={"agent": "navigation-deterministic",
                                            "states": [0, 1], "chosen_actions": ["left"]})
    assert r.status_code == 422 and "expected one per state (2)" in messages(r)
    r = client.post("/explain/batch", json={"agent": "navigation-deterministic",
                                            "states": [0, 1], "chosen_actions": ["left", "fly"]})
    assert r.status_code == 422 and "chosen_actions.1: unknown action 'fly'" in messages(r)
    r = client.post("/explain/batch", json={"agent": "navigation-deterministic", "states": []})
    assert r.status_code == 422 and "states" in messages(r)


def test_batch_size_limit(settings, demo):
    from fastapi.testclient import TestClient

    small = settings.model_copy(update={"max_batch_states": 5})
    with TestClient(create_app(small)) as c:
        r = c.post("/explain/batch", json={"agent": "navigation-deterministic",
                                           "states": [0] * 6})
    assert r.status_code == 422 and "at most 5 per call" in messages(r)


def test_body_size_limit(client, demo):
    big = {"agent": "navigation-deterministic", "states": [0] * 1_000_000}
    r = client.post("/explain/batch", json=big)
    assert r.status_code == 413 and ("larger than the limit of 1048576 bytes (setting "
                                     "XRL_MAX_EXPLAIN_BODY_BYTES)") in r.json()["detail"]

    def chunks():  # no Content-Length: the limit counts the bytes as they arrive
        yield b'{"agent": "navigation-deterministic", "states": [0'
        for _ in range(300):
            yield b", 0" * 5000
        yield b"]}"

    r = client.post("/explain/batch", content=chunks(),
                    headers={"content-type": "application/json"})
    assert r.status_code == 413


def test_server_timing_header(client, demo):
    r = client.post("/explain", json={"agent": "navigation-deterministic", "state": 0})
    assert re.fullmatch(r"app;dur=\d+\.\d{3}", r.headers["server-timing"])


def box_agent(client, name, shape, dtype, actions=2):
    r = client.post("/v1/agents", json={
        "name": name, "goal": "sorting all the objects",
        "actions": [{"id": f"a{i}", "phrase": f"grab object {i}"} for i in range(actions)],
        "observation": {"type": "box", "shape": shape, "dtype": dtype},
        "r_t": 1.0, "gamma": 0.9})
    assert r.status_code == 201, r.text


def test_mlp_agent_explains_vectors(client):
    import torch

    box_agent(client, "mlp", [4], "float32")
    torch.manual_seed(2)  # Q-values above R_T / 100 for both states: "because", not "although"
    net = MLP(4, 2, hidden=[8], success_head=True)
    r = client.post("/v1/agents/mlp/versions/network",
                    data={"architecture": "mlp", "spec": '{"n_inputs": 4, "n_actions": 2, '
                          '"hidden": [8], "success_head": true}'},
                    files={"weights": ("w", weights_to_bytes(net))})
    assert r.status_code == 201, r.text
    x = [[0.1, -0.2, 0.3, 0.4], [1.0, 0.0, 0.0, 2.0]]
    out = client.post("/explain/batch", json={"agent": "mlp", "states": x}).json()
    with torch.no_grad():
        q, p = net.forward_both(torch.tensor(x, dtype=torch.float32))
    for i, res in enumerate(out["results"]):
        assert res["state"] is None
        assert [a["q_value"] for a in res["actions"]] == pytest.approx(q[i].tolist(), abs=1e-5)
        assert [a["probabilities"]["learning"]["p"] for a in res["actions"]] == pytest.approx(
            p[i].tolist(), abs=1e-5)
        assert "memory" not in res["actions"][0]["probabilities"]
        assert res["chosen_action"] == f"a{int(q[i].argmax())}"
        assert res["explanation"].startswith(f"I chose to grab object {int(q[i].argmax())} ")
        assert "probability of sorting all the objects" in res["explanation"]
    for bad, words in [([0.1, 0.2], "has shape [2]; expected [4]"),
                       ([[0.1] * 4], "expected [4]"),
                       ("not-base64!", "base64")]:
        r = client.post("/explain", json={"agent": "mlp", "state": bad})
        assert r.status_code == 422 and words in messages(r), messages(r)
    r = client.post("/explain", content='{"agent": "mlp", "state": [0.1, NaN, 0, 0]}',
                    headers={"content-type": "application/json"})
    assert r.status_code == 422 and "NaN or infinite" in messages(r)
    r = client.post("/explain", json={"agent": "mlp", "state": [0, 0, 0, 0],
                                      "methods": ["memory"]})
    assert r.status_code == 422 and "no memory counts" in messages(r)


def test_paper_cnn_agent_explains_png_images(client):
    box_agent(client, "cnn", [64, 64, 3], "uint8", actions=4)
    net = PaperCNN(n_actions=4)
    r = client.post("/v1/agents/cnn/versions/network",
                    data={"architecture": "paper-cnn", "spec": '{"n_actions": 4}'},
                    files={"weights": ("w", weights_to_bytes(net))})
    assert r.status_code == 201, r.text
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, size=(64, 64, 3), dtype=np.uint8)
    buf = io.BytesIO()
    Image.fromarray(img).save(buf, format="PNG")
    png = base64.b64encode(buf.getvalue()).decode()
    by_png = explain(client, agent="cnn", state=png)
    by_array = explain(client, agent="cnn", state=img.tolist())
    assert by_png["actions"] == by_array["actions"]
    import torch

    with torch.no_grad():
        q = net(torch.tensor(img, dtype=torch.float32).permute(2, 0, 1)[None] / 255.0)[0]
    assert [a["q_value"] for a in by_png["actions"]] == pytest.approx(q.tolist(), abs=1e-5)
    small = io.BytesIO()
    Image.fromarray(img[:32]).save(small, format="PNG")
    r = client.post("/explain", json={"agent": "cnn",
                                      "state": base64.b64encode(small.getvalue()).decode()})
    assert r.status_code == 422 and "expected 64x64" in messages(r)
    r = client.post("/explain", json={"agent": "cnn", "state": (img.astype(int) + 300).tolist()})
    assert r.status_code == 422 and "from 0 to 255" in messages(r)


def test_a_stalled_body_gets_408(settings):
    """A client that stops sending its body is answered (and let go) after the idle timeout."""
    import asyncio

    app = create_app(settings.model_copy(update={"body_idle_timeout_s": 0.2}))
    sent = []
    calls = 0

    async def receive():
        nonlocal calls
        calls += 1
        if calls == 1:
            return {"type": "http.request", "body": b'{"agent": "x", ', "more_body": True}
        await asyncio.sleep(30)  # never sends the rest
        return {"type": "http.disconnect"}

    async def send(message):
        sent.append(message)

    scope = {"type": "http", "asgi": {"version": "3.0"}, "http_version": "1.1",
             "method": "POST", "scheme": "http", "path": "/explain", "raw_path": b"/explain",
             "query_string": b"", "root_path": "", "server": ("127.0.0.1", 8000),
             "client": ("127.0.0.1", 5000),
             "headers": [(b"content-type", b"application/json"),
                         (b"host", b"127.0.0.1:8000")]}

    async def main():
        await asyncio.wait_for(app(scope, receive, send), timeout=10)

    start = time.monotonic()
    asyncio.run(main())
    assert time.monotonic() - start < 5
    assert sent[0]["status"] == 408
    assert (b"connection", b"close") in sent[0]["headers"]
    assert b"stopped arriving for 0.2 s" in sent[1]["body"]


def big_tabular(client, name, n, rng, labels=True, memory=True, temperature=0.25):
    acts = [{"id": "left", "phrase": 'move to the "left"'},
            {"id": "right", "phrase": "move to the right"},
            {"id": "stay", "phrase": "stay in the same room — waiting"}]
    body = {"name": name, "goal": "reaching the table", "actions": acts,
            "observation": {"type": "discrete", "n": n,
                            **({"labels": [f"room {i} \\ é" for i in range(n)]} if labels
                               else {})},
            "r_t": 1.0, "gamma": 0.9, "temperature": temperature}
    assert client.post("/v1/agents", json=body).status_code == 201
    q = rng.random((n, 3)) * 2 - 0.5
    q[::5, 1] = q[::5, 0]  # ties
    version = {"q_table": q.tolist(), "p_table": rng.random((n, 3)).tolist()}
    if memory:
        tt = rng.integers(0, 30, (n, 3))
        version |= {"t_total": tt.tolist(), "t_success": (tt // 2).tolist()}
    assert client.post(f"/v1/agents/{name}/versions", json=version).status_code == 201


@pytest.mark.parametrize("case", ["labels-memory", "no-labels", "q_value", "subset", "methods",
                                  "no-temperature", "chosen", "repeats"])
def test_the_batch_encoder_gives_the_models_json(client, case):
    rng = np.random.default_rng(0)
    big_tabular(client, "big", 300, rng, labels=case != "no-labels",
                temperature=None if case == "no-temperature" else 0.25)
    states = list(range(300)) if case != "repeats" else rng.integers(0, 300, 2000).tolist()
    body = {"agent": "big", "states": states}
    if case == "q_value":
        body["style"] = "q_value"
    if case == "subset":
        body["actions"] = ["stay", "left"]
    if case == "methods":
        body["methods"] = ["learning", "memory"]
    if case == "chosen":
        body["chosen_actions"] = rng.choice(["left", "right", "stay"], len(states)).tolist()
    fast = client.post("/explain/batch", json=body)
    assert fast.status_code == 200, fast.text[:300]
    assert fast.content == ExplainBatchResponse.model_validate_json(
        fast.content).model_dump_json().encode()
    one = client.post("/explain", json={"agent": "big", "state": 7,
                                        **{k: v for k, v in body.items()
                                           if k in ("style", "actions", "methods")}}).json()
    if case != "chosen":
        assert fast.json()["results"][states.index(7) if 7 in states else 0]["state"] in (7, None)
        if 7 in states:
            res = fast.json()["results"][states.index(7)]
            assert res == {k: v for k, v in one.items()
                           if k not in ("agent", "version", "method", "style")}


def test_the_batch_encoder_for_box_agents_and_huge_numbers(client):
    box_agent(client, "mlp2", [3], "float32", actions=3)
    net = MLP(3, 3, hidden=[4])
    r = client.post("/v1/agents/mlp2/versions/network",
                    data={"architecture": "mlp", "spec": '{"n_inputs": 3, "n_actions": 3, '
                          '"hidden": [4]}'}, files={"weights": ("w", weights_to_bytes(net))})
    assert r.status_code == 201
    states = np.random.default_rng(0).normal(size=(50, 3)).tolist()
    fast = client.post("/explain/batch", json={"agent": "mlp2", "states": states})
    assert fast.content == ExplainBatchResponse.model_validate_json(
        fast.content).model_dump_json().encode()
    client.post("/v1/agents", json=tabular_agent("huge", n=2))
    client.post("/v1/agents/huge/versions", json={"q_table": [[1e15, 2.0, 3.0], [1.0] * 3]})
    out = client.post("/explain/batch", json={"agent": "huge", "states": [0, 1]}).json()
    assert out["results"][0]["actions"][0]["q_value"] == 1e15


def test_version_and_alias_together_must_agree(client, demo):
    t = demo["navigation-deterministic"]
    client.post("/v1/agents/navigation-deterministic/versions",
                json={"q_table": t["q_table"].tolist()})
    ok = client.post("/explain", json={"agent": "navigation-deterministic", "state": 0,
                                       "version": 1, "alias": "production"})
    assert ok.status_code == 200 and ok.json()["version"] == 1
    r = client.post("/explain", json={"agent": "navigation-deterministic", "state": 0,
                                      "version": 2, "alias": "production"})
    assert r.status_code == 409
    assert r.json()["detail"] == ("alias 'production' of agent 'navigation-deterministic' "
                                  "points to version 1, not 2")


def test_405_allows_every_method_of_the_path(client):
    r = client.request("OPTIONS", "/v1/agents")
    assert r.status_code == 405 and r.headers["allow"] == "GET, POST"
    r = client.get("/v1/agents/x/versions/network")  # not taken for version "network"
    assert r.status_code == 405 and r.headers["allow"] == "POST"


def test_a_body_that_is_not_json_is_a_422(client):
    r = client.post("/v1/agents", content=b"\xff\xfe\x00", headers={"content-type":
                                                                     "application/json"})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body"]


def test_timestamps_carry_their_offset(client):
    client.post("/v1/agents", json=tabular_agent("tz"))
    created = client.get("/v1/agents/tz").json()["created_at"]
    assert created.endswith(("+00:00", "Z")), created
