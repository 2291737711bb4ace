"""Hostile uploads and names: refused with a 4xx, nothing stored, nothing unpickled."""

from __future__ import annotations

import io
import json
import pickle
import zipfile

import pytest

from service.demo import sorting_agent

SPEC = json.dumps({"n_actions": 4, "head": "linear", "success_head": True})


def versions(client) -> int:
    return client.get("/v1/agents/sorting/versions").json()["count"]


def pickled() -> bytes:
    class Boom:
        def __reduce__(self):  # what an attacker's pickle would run on load
            return (print, ("unpickled!",))

    return pickle.dumps({"weights": Boom()})


def zipped() -> bytes:
    # What torch.save writes: a zip archive with a pickle inside.
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("archive/data.pkl", pickle.dumps({"conv.weight": [0.0]}))
    return buf.getvalue()


@pytest.mark.parametrize("payload", [pickled(), zipped(), b"", b"\x00" * 64,
                                     b"\xff\xff\xff\xff\xff\xff\xff\x7f{}"])
def test_weights_that_are_not_safetensors_are_refused(client, payload, capsys):
    assert client.post("/v1/agents", json=sorting_agent().model_dump(mode="json")
                       ).status_code == 201
    r = client.post("/v1/agents/sorting/versions/network",
                    data={"architecture": "paper-cnn", "spec": SPEC},
                    files={"weights": ("weights.pt", payload, "application/octet-stream")})
    assert r.status_code == 422, r.text
    assert "safetensors" in r.text
    assert versions(client) == 0
    assert "unpickled!" not in capsys.readouterr().out


def test_unknown_architectures_and_specs_with_code_are_refused(client):
    client.post("/v1/agents", json=sorting_agent().model_dump(mode="json"))
    for architecture, spec in (("os.system", SPEC), ("paper-cnn", '{"__class__": "x"}'),
                               ("paper-cnn", json.dumps({"n_actions": "__import__('os')"}))):
        r = client.post("/v1/agents/sorting/versions/network",
                        data={"architecture": architecture, "spec": spec},
                        files={"weights": ("w", b"x", "application/octet-stream")})
        assert 400 <= r.status_code < 500, (architecture, spec, r.text)
    assert versions(client) == 0


@pytest.mark.parametrize("name", ["../../etc/passwd", "a/b", "..", "<script>alert(1)</script>",
                                  "name with spaces", "x" * 65, "", "%2e%2e", "robot\n1"])
def test_path_like_and_script_like_agent_names_are_refused(client, name):
    body = sorting_agent().model_dump(mode="json") | {"name": name}
    r = client.post("/v1/agents", json=body)
    assert r.status_code == 422, r.text
    assert "name" in r.text
    assert client.get("/v1/agents").json()["count"] == 0


def test_names_in_paths_never_reach_anything_but_a_lookup(client):
    for path in ("/v1/agents/..%2F..%2Fetc%2Fpasswd", "/v1/agents/%3Cscript%3E",
                 "/v1/agents/..", "/v1/agents/a%00b/versions"):
        r = client.get(path)
        assert 400 <= r.status_code < 500, (path, r.status_code)


def test_write_keys_are_compared_in_constant_time():
    # Timing cannot be asserted reliably on a shared machine; check the mechanism instead.
    import inspect

    from service.api import deps
    from service.runtime import ratelimit

    assert "verified_key" in inspect.getsource(deps.check_key)
    source = inspect.getsource(ratelimit.verified_key)
    assert "hmac.compare_digest" in source and "for k in keys" in source


def test_text_the_database_cannot_store_is_a_422_on_either_database(client, demo):
    # PostgreSQL text cannot hold NUL characters, SQLite's can: both refuse them up front, and
    # the message names the field.
    agents = client.get("/v1/agents").json()["count"]
    for field in ("description", "goal"):
        body = sorting_agent().model_dump(mode="json") | {"name": "nul", field: "a\u0000b"}
        r = client.post("/v1/agents", json=body)
        assert r.status_code == 422, r.text
        assert field in r.text and "NUL" in r.text
    assert client.get("/v1/agents").json()["count"] == agents
    episode = {"episode_id": "nul\u0000id", "success": True,
               "steps": [{"state": 0, "action": "right"}]}
    r = client.post("/v1/agents/navigation-deterministic/episodes", json=episode)
    assert r.status_code == 422 and "episode_id" in r.text and "NUL" in r.text, r.text
    assert client.get("/v1/agents/navigation-deterministic/episodes").json()["count"] == 0
    nav = client.get("/v1/agents/navigation-deterministic").json()
    q_table = [[0.0] * len(nav["actions"])] * nav["observation"]["n"]
    r = client.post("/v1/agents/navigation-deterministic/versions",
                    json={"q_table": q_table, "description": "a\u0000b"})
    assert r.status_code == 422 and "description" in r.text, r.text
    assert client.post("/v1/agents", json=sorting_agent().model_dump(mode="json")
                       ).status_code == 201
    r = client.post("/v1/agents/sorting/versions/network",
                    data={"architecture": "paper-cnn", "spec": SPEC, "description": "a\x00b"},
                    files={"weights": ("w", b"x", "application/octet-stream")})
    assert r.status_code == 422 and "description" in r.text and "NUL" in r.text, r.text
    assert versions(client) == 0
    after = client.get("/v1/agents/navigation-deterministic").json()
    assert after["versions"] == nav["versions"]
