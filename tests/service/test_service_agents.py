import io

import numpy as np
import pytest
import torch
from safetensors.torch import save as save_safetensors
from service_helpers import NAV_ACTIONS, messages, tables, tabular_agent

from xrl_core.agents.networks import MLP, weights_to_bytes


def test_create_get_list_delete(client):
    r = client.post("/v1/agents", json=tabular_agent("nav-a", description="first"))
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["name"] == "nav-a" and body["versions"] == 0 and body["aliases"] == {}
    assert body["actions"][1] == {"id": "right", "phrase": "move to the right", "gerund": None}
    assert body["observation"]["labels"][0] == "room 0"
    for name in ("nav-c", "nav-b"):
        assert client.post("/v1/agents", json=tabular_agent(name)).status_code == 201
    page = client.get("/v1/agents", params={"skip": 1, "limit": 1}).json()
    assert page["count"] == 3 and [a["name"] for a in page["data"]] == ["nav-b"]
    assert client.get("/v1/agents/nav-a").json()["description"] == "first"
    assert client.delete("/v1/agents/nav-a").status_code == 204
    r = client.get("/v1/agents/nav-a")
    assert r.status_code == 404 and r.json()["detail"] == "unknown agent 'nav-a'"
    assert client.delete("/v1/agents/nav-a").status_code == 404
    assert client.get("/v1/agents").json()["count"] == 2


def test_duplicate_name_is_a_conflict(client):
    assert client.post("/v1/agents", json=tabular_agent("dup")).status_code == 201
    r = client.post("/v1/agents", json=tabular_agent("dup"))
    assert r.status_code == 409 and "already exists" in r.json()["detail"]


@pytest.mark.parametrize(("change", "field", "words"), [
    ({"name": "has space"}, "name", "pattern"),
    ({"name": "a/b"}, "name", "pattern"),
    ({"actions": NAV_ACTIONS + [NAV_ACTIONS[0]]}, "body", "action ids must be unique"),
    ({"actions": []}, "actions", "at least 1"),
    ({"r_t": 0}, "r_t", "greater than 0"),
    ({"gamma": 1.5}, "gamma", "less than 1"),
    ({"observation": {"type": "discrete", "n": 3, "labels": ["a"]}}, "discrete",
     "labels must have n = 3 entries"),
    ({"observation": {"type": "grid"}}, "observation", "tag"),
    ({"goal": ""}, "goal", "at least 1 character"),
])
def test_bad_agents_name_the_field(client, change, field, words):
    r = client.post("/v1/agents", json=tabular_agent(**change))
    assert r.status_code == 422, r.text
    text = messages(r)
    assert field in text and words in text
    assert client.get("/v1/agents").json()["count"] == 0


def test_nan_and_infinity_are_refused(client):
    body = '{"name": "n", "goal": "g", "actions": [{"id": "a", "phrase": "act"}], ' \
           '"observation": {"type": "discrete", "n": 2}, "r_t": NaN, "gamma": 0.9}'
    r = client.post("/v1/agents", content=body, headers={"content-type": "application/json"})
    assert r.status_code == 422 and "r_t" in messages(r) and "finite" in messages(r)
    r = client.post("/v1/agents", content=body.replace("NaN", "Infinity"),
                    headers={"content-type": "application/json"})
    assert r.status_code == 422 and "r_t" in messages(r)


def test_add_list_get_versions_and_aliases(client, nav_tables):
    t = nav_tables["navigation-deterministic"]
    client.post("/v1/agents", json=tabular_agent())
    r = client.post("/v1/agents/nav/versions", json=tables(t, description="v1"))
    assert r.status_code == 201, r.text
    v1 = r.json()
    assert v1["number"] == 1 and v1["kind"] == "tabular" and v1["aliases"] == ["latest"]
    assert v1["methods"] == ["memory", "learning", "introspection"]
    kinds = {a["kind"]: a for a in v1["artifacts"]}
    assert set(kinds) == {"q_table", "p_table", "t_total", "t_success"}
    assert all(len(a["sha256"]) == 64 and a["format"] == "npy" for a in kinds.values())
    r = client.post("/v1/agents/nav/versions",
                    json={"q_table": t["q_table"].tolist(), "aliases": ["staging"]})
    assert r.json()["number"] == 2 and r.json()["methods"] == ["introspection"]
    assert sorted(r.json()["aliases"]) == ["latest", "staging"]
    listing = client.get("/v1/agents/nav/versions").json()
    assert listing["count"] == 2 and [v["number"] for v in listing["data"]] == [1, 2]
    assert client.get("/v1/agents/nav/versions/1").json()["description"] == "v1"
    assert client.get("/v1/agents/nav/versions/9").status_code == 404

    assert client.put("/v1/agents/nav/aliases/production", json={"version": 1}).json() == {
        "agent": "nav", "alias": "production", "version": 1}
    assert client.get("/v1/agents/nav/aliases/production").json()["version"] == 1
    assert client.get("/v1/agents/nav/aliases/latest").json()["version"] == 2
    aliases = client.get("/v1/agents/nav").json()["aliases"]
    assert aliases == {"latest": 2, "production": 1, "staging": 2}
    assert client.get("/v1/agents/nav/aliases").json()["count"] == 3
    r = client.put("/v1/agents/nav/aliases/production", json={"version": 7})
    assert r.status_code == 404 and "no version 7" in r.json()["detail"]
    r = client.put("/v1/agents/nav/aliases/latest", json={"version": 1})
    assert r.status_code == 422 and "maintained by the service" in messages(r)
    assert client.delete("/v1/agents/nav/aliases/staging").status_code == 204
    assert client.get("/v1/agents/nav/aliases/staging").status_code == 404
    assert client.delete("/v1/agents/nav/aliases/staging").status_code == 404


@pytest.mark.parametrize(("change", "field", "words"), [
    ({"q_table": [[0.0] * 3] * 6}, "q_table", "shape [6, 3]; expected (7, 3)"),
    ({"q_table": [[0.0] * 2] * 7}, "q_table", "expected (7, 3)"),
    ({"q_table": [[0.0, 1.0], [1.0]]}, "q_table", "rectangular"),
    ({"p_table": [[0.0] * 3] * 8}, "p_table", "expected (7, 3)"),
    ({"t_total": [[1] * 3] * 7}, "t_success", "give both"),
    ({"t_total": [[1] * 3] * 7, "t_success": [[2] * 3] * 7}, "t_success", "cannot exceed"),
    ({"t_total": [[-1] * 3] * 7, "t_success": [[0] * 3] * 7}, "t_total", "non-negative"),
    ({"aliases": ["latest"]}, "aliases", "maintained by the service"),
])
def test_bad_tables_name_the_field_and_leave_nothing_behind(client, change, field, words):
    client.post("/v1/agents", json=tabular_agent())
    body = {"q_table": [[0.5] * 3] * 7}
    body.update(change)
    r = client.post("/v1/agents/nav/versions", json=body)
    assert r.status_code == 422, r.text
    assert field in messages(r) and words in messages(r)
    assert client.get("/v1/agents/nav/versions").json()["count"] == 0
    assert client.get("/v1/agents/nav").json()["aliases"] == {}


def test_nan_in_a_table(client):
    client.post("/v1/agents", json=tabular_agent())
    rows = ", ".join(["[0.5, 0.5, 0.5]"] * 6 + ["[0.5, NaN, 0.5]"])
    r = client.post("/v1/agents/nav/versions", content='{"q_table": [' + rows + "]}",
                    headers={"content-type": "application/json"})
    assert r.status_code == 422 and "q_table" in messages(r) and "NaN" in messages(r)
    assert client.get("/v1/agents/nav/versions").json()["count"] == 0


def test_versions_of_unknown_agents(client):
    r = client.post("/v1/agents/ghost/versions", json={"q_table": [[0.0]]})
    assert r.status_code == 404 and "ghost" in r.json()["detail"]
    assert client.get("/v1/agents/ghost/versions").status_code == 404


def box_agent(name="mlp-bot", shape=(4,)):
    return {"name": name, "goal": "balancing the pole",
            "actions": [{"id": "push-left", "phrase": "push the cart to the left"},
                        {"id": "push-right", "phrase": "push the cart to the right"}],
            "observation": {"type": "box", "shape": list(shape), "dtype": "float32"},
            "r_t": 1.0, "gamma": 0.99}


def upload(client, name, weights, architecture="mlp", spec='{"n_inputs": 4, "n_actions": 2, '
           '"hidden": [8], "success_head": true}', aliases=""):
    return client.post(f"/v1/agents/{name}/versions/network",
                       data={"architecture": architecture, "spec": spec, "aliases": aliases},
                       files={"weights": ("w.safetensors", io.BytesIO(weights),
                                          "application/octet-stream")})


def test_network_versions(client):
    client.post("/v1/agents", json=box_agent())
    net = MLP(4, 2, hidden=[8], success_head=True)
    r = upload(client, "mlp-bot", weights_to_bytes(net), aliases="production")
    assert r.status_code == 201, r.text
    v = r.json()
    assert v["kind"] == "network" and v["methods"] == ["learning", "introspection"]
    arts = {a["kind"]: a for a in v["artifacts"]}
    art = arts["q_network"]
    assert art["format"] == "safetensors" and art["meta"]["architecture"] == "mlp"
    # Served on ONNX Runtime: the export made at registration is stored beside the weights.
    assert arts["onnx"]["meta"]["exported_from"] == "mlp"
    assert sorted(v["aliases"]) == ["latest", "production"]


@pytest.mark.parametrize(("kind", "field", "words"), [
    ("garbage", "weights", "not a valid safetensors file"),
    ("wrong-shape", "weights", "has shape"),
    ("nan", "weights", "NaN"),
    ("unknown-arch", "architecture", "unknown architecture 'resnet'"),
    ("bad-spec", "spec", "bad spec"),
    ("not-json", "spec", "expected a JSON object"),
    ("wrong-outputs", "spec", "the agent has 2 actions"),
    ("wrong-inputs", "spec", "does not accept observations"),
    ("too-big", "spec", "more than the limit"),
])
def test_bad_network_uploads(client, kind, field, words):
    client.post("/v1/agents", json=box_agent())
    good = weights_to_bytes(MLP(4, 2, hidden=[8], success_head=True))
    spec = '{"n_inputs": 4, "n_actions": 2, "hidden": [8], "success_head": true}'
    arch = "mlp"
    weights = good
    if kind == "garbage":
        weights = b"\x00" * 64
    elif kind == "wrong-shape":
        weights = weights_to_bytes(MLP(4, 2, hidden=[9], success_head=True))
    elif kind == "nan":
        sd = MLP(4, 2, hidden=[8], success_head=True).state_dict()
        sd["q_out.bias"] = torch.full_like(sd["q_out.bias"], float("nan"))
        weights = save_safetensors(sd)
    elif kind == "unknown-arch":
        arch = "resnet"
    elif kind == "bad-spec":
        spec = '{"n_inputs": 4, "n_actions": 2, "colour": "red"}'
    elif kind == "not-json":
        spec = "{n_inputs: 4"
    elif kind == "wrong-outputs":
        spec = '{"n_inputs": 4, "n_actions": 3, "hidden": [8], "success_head": true}'
        weights = weights_to_bytes(MLP(4, 3, hidden=[8], success_head=True))
    elif kind == "wrong-inputs":
        spec = '{"n_inputs": 5, "n_actions": 2, "hidden": [8], "success_head": true}'
        weights = weights_to_bytes(MLP(5, 2, hidden=[8], success_head=True))
    elif kind == "too-big":
        spec = '{"n_inputs": 4, "n_actions": 2, "hidden": [100000, 100000, 100000]}'
    r = upload(client, "mlp-bot", weights, arch, spec)
    assert r.status_code == 422, r.text
    assert field in messages(r) and words in messages(r), messages(r)
    assert client.get("/v1/agents/mlp-bot/versions").json()["count"] == 0


def test_artifacts_must_fit_the_observation_kind(client):
    client.post("/v1/agents", json=box_agent())
    client.post("/v1/agents", json=tabular_agent())
    r = client.post("/v1/agents/mlp-bot/versions", json={"q_table": [[0.0, 0.0]]})
    assert r.status_code == 422 and "Q-network" in messages(r)
    r = upload(client, "nav", weights_to_bytes(MLP(4, 2, hidden=[8], success_head=True)))
    assert r.status_code == 422 and "tabular" in messages(r)


def test_sha256_is_checked_on_load(client, app, nav_tables):
    from sqlalchemy import update

    from service.models import Artifact

    client.post("/v1/agents", json=tabular_agent())
    client.post("/v1/agents/nav/versions", json=tables(nav_tables["navigation-deterministic"]))
    bad = io.BytesIO()
    np.save(bad, np.zeros((7, 3)))
    with app.state.sessions() as s:
        s.execute(update(Artifact).where(Artifact.kind == "q_table").values(data=bad.getvalue()))
        s.commit()
    r = client.post("/explain", json={"agent": "nav", "state": 0})
    assert r.status_code == 500 and "sha256" in r.json()["detail"]
