"""PATCH an agent's words and parameters (answers follow on every worker), read back stored
tables and episodes, warnings at registration, and images with the wrong channels."""

from __future__ import annotations

import base64
import io

import numpy as np
from PIL import Image
from service_helpers import messages, tables, tabular_agent


def test_patch_changes_words_and_sigma_and_cached_answers_follow(client, demo):
    ask = {"agent": "navigation-stochastic", "state": "room 0", "chosen_action": "right"}
    before = client.post("/explain", json=ask).json()
    assert client.post("/explain", json=ask).json() == before  # now in the answer cache
    r = client.patch("/v1/agents/navigation-stochastic", json={
        "sigma": 0.5, "goal": "reaching the kitchen",
        "actions": [{"id": "left", "phrase": "go left"}, {"id": "right", "phrase": "go right"},
                    {"id": "stay", "phrase": "stay put"}]})
    assert r.status_code == 200, r.text
    assert r.json()["sigma"] == 0.5 and r.json()["actions"][1]["phrase"] == "go right"
    after = client.post("/explain", json=ask).json()
    assert after["explanation"].startswith("I chose to go right because it has")
    assert after["explanation"].endswith("probability of reaching the kitchen.")
    p = {a["action"]: a["probabilities"]["introspection"]["p"] for a in after["actions"]}
    p0 = {a["action"]: a["probabilities"]["introspection"]["p"] for a in before["actions"]}
    assert p["right"] < p0["right"]
    # A second worker (another app on the same database) sees the change through the stamp.
    r = client.patch("/v1/agents/navigation-stochastic", json={"temperature": None})
    assert r.status_code == 200 and r.json()["temperature"] is None


def test_patch_refuses_what_cannot_change(client, demo):
    r = client.patch("/v1/agents/navigation-stochastic",
                     json={"actions": [{"id": "up", "phrase": "go up"}]})
    assert r.status_code == 422 and "ids cannot change" in messages(r)
    r = client.patch("/v1/agents/navigation-stochastic", json={"r_min": 5.0})
    assert r.status_code == 422 and "r_min: must be below r_t" in messages(r)
    r = client.patch("/v1/agents/navigation-stochastic", json={"gamma": 0.5})
    assert r.status_code == 422
    r = client.patch("/v1/agents/navigation-stochastic", json={"sigma": None})
    assert r.status_code == 422 and "sigma: cannot be null" in messages(r)
    assert client.patch("/v1/agents/ghost", json={}).status_code == 404


def test_patch_reaches_another_worker(app, client, demo, settings):
    from fastapi.testclient import TestClient

    from service.app import create_app

    ask = {"agent": "navigation-deterministic", "state": "room 0", "chosen_action": "right"}
    with TestClient(create_app(settings)) as other:
        first = other.post("/explain", json=ask).json()
        client.patch("/v1/agents/navigation-deterministic", json={"goal": "finding the door"})
        second = other.post("/explain", json=ask).json()
    assert "reaching the table" in first["explanation"]
    assert "finding the door" in second["explanation"]


def test_tables_and_episodes_read_back(client, demo):
    base = "/v1/agents/navigation-deterministic"
    r = client.get(f"{base}/versions/1/tables/q_table")
    assert r.status_code == 200
    q = demo["navigation-deterministic"]["q_table"]
    assert r.json()["shape"] == list(q.shape)
    assert np.allclose(r.json()["data"], q)
    npy = client.get(f"{base}/versions/1/tables/t_total", params={"format": "npy"})
    assert npy.headers["content-type"] == "application/x-npy"
    t = np.load(io.BytesIO(npy.content), allow_pickle=False)
    ep = {"episode_id": "run-1", "steps": [{"state": "room 0", "action": "right"},
                                           {"state": 1, "action": "right"}], "success": True}
    assert client.post(f"{base}/episodes", json=ep).status_code == 200
    t2 = np.asarray(client.get(f"{base}/versions/1/tables/t_total").json()["data"])
    assert t2[0, 1] == t[0, 1] + 1 and t2.sum() == t.sum() + 2
    r = client.get(f"{base}/episodes/run-1")
    assert r.status_code == 200, r.text
    assert r.json()["steps"] == [{"state": 0, "state_label": "room 0", "action": "right"},
                                 {"state": 1, "state_label": "room 1", "action": "right"}]
    assert client.get(f"{base}/episodes/nope").status_code == 404
    assert client.get(f"{base}/versions/9/tables/q_table").status_code == 404
    assert client.get(f"{base}/versions/1/tables/weights").status_code == 422


def test_warnings_at_registration(client):
    client.post("/v1/agents", json=tabular_agent("neg", n=3, r_t=1.0))
    r = client.post("/v1/agents/neg/versions", json=tables({"q_table": -np.ones((3, 3))}))
    assert r.status_code == 201
    (w,) = r.json()["warnings"]
    assert "every Q-value is at or below 0" in w and "r_min=-1" in w
    client.post("/v1/agents", json=tabular_agent("big", n=3, r_t=1.0))
    r = client.post("/v1/agents/big/versions", json=tables({"q_table": np.full((3, 3), 2.0)}))
    assert "9 Q-values exceed r_t (1)" in r.json()["warnings"][0]
    client.post("/v1/agents", json=tabular_agent("far", n=3, r_t=100.0))
    r = client.post("/v1/agents/far/versions", json=tables({"q_table": np.full((3, 3), 0.5)}))
    assert "never approaches r_t (100)" in r.json()["warnings"][0]
    client.post("/v1/agents", json=tabular_agent("fine", n=3, r_t=1.0))
    r = client.post("/v1/agents/fine/versions", json=tables({"q_table": np.full((3, 3), 0.5)}))
    assert r.json()["warnings"] == []


def test_a_grayscale_png_for_an_rgb_agent_is_a_422(client):
    from test_service_sorting import register

    register(client)
    buf = io.BytesIO()
    Image.fromarray(np.zeros((64, 64), np.uint8)).save(buf, format="PNG")
    r = client.post("/explain", json={"agent": "sorting",
                                      "state": base64.b64encode(buf.getvalue()).decode()})
    assert r.status_code == 422
    assert "image has 1 channel (PNG mode L); the agent's observations have 3" in messages(r)
