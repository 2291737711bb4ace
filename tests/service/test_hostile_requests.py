"""Issue 24's request-level findings: what a web page could make a browser send (M6), unknown
fields (a 422 naming them), the text access log (L1), the headers answers carry and study
names (L5), and large bodies parsed off the event loop (L6)."""

from __future__ import annotations

import asyncio
import json
import logging
from typing import Any

import onnx_models as om
import pytest
from fastapi.testclient import TestClient
from serverkit import ServerProcess
from service_helpers import locs, messages, tabular_agent, vector_agent

from service.api import bodies
from service.app import create_app
from service.runtime.observability import TextFormatter, printable
from service.runtime.sameorigin import same_origin, split_host
from service.settings import Settings

NAV = "navigation-deterministic"
ATTACKER = "http://attacker.example"


def upload(client: Any, headers: dict[str, str] | None = None) -> Any:
    """The multipart upload a web page can send without a CORS preflight."""
    return client.post("/v1/agents/vec/versions/network",
                       data={"architecture": "onnx", "aliases": "production"},
                       files={"model": ("m.onnx", om.linear(), "application/octet-stream")},
                       headers=headers or {})


def keyed(settings: Settings, **kw: Any) -> TestClient:
    return TestClient(create_app(settings.model_copy(update={"api_keys": "k", **kw})))


# --- M6: local mode refuses what a web page could send ------------------------------------

def test_a_rebound_dns_name_is_refused_before_any_route(client):
    # The page of attacker.example, its name rebound to 127.0.0.1: same origin to the browser.
    hostile = {"host": "attacker.example:8000", "origin": "http://attacker.example:8000"}
    r = client.post("/v1/agents", json=tabular_agent(), headers=hostile)
    assert r.status_code == 400 and "XRL_ALLOWED_HOSTS" in r.json()["detail"], r.text
    assert client.get("/v1/agents", headers={"host": "attacker.example"}).status_code == 400
    assert client.get("/v1/agents").json()["count"] == 0
    for host in ("localhost:8000", "127.0.0.1:8000", "[::1]:8000", "LOCALHOST"):
        assert client.get("/v1/agents", headers={"host": host}).status_code == 200, host


def test_configured_names_and_keys_widen_the_hosts(settings):
    with TestClient(create_app(settings.model_copy(
            update={"allowed_hosts": "robots.lab"}))) as c:
        assert c.get("/healthz", headers={"host": "robots.lab:8000"}).status_code == 200
        assert c.get("/healthz", headers={"host": "attacker.example"}).status_code == 400
    with keyed(settings) as c:  # keys and no names: any host (a deployment's public name)
        assert c.get("/healthz", headers={"host": "xrl.example.org"}).status_code == 200
    with keyed(settings, allowed_hosts="xrl.example.org") as c:
        assert c.get("/healthz", headers={"host": "xrl.example.org"}).status_code == 200
        assert c.get("/healthz", headers={"host": "localhost"}).status_code == 200
        assert c.get("/healthz", headers={"host": "attacker.example"}).status_code == 400


def test_a_cross_site_multipart_upload_is_refused_and_stores_nothing(client):
    assert client.post("/v1/agents", json=vector_agent()).status_code == 201
    for headers in ({"origin": ATTACKER}, {"origin": "null"},
                    {"sec-fetch-site": "cross-site"},
                    {"origin": ATTACKER, "sec-fetch-site": "cross-site"},
                    {"origin": "http://localhost:3000"}):  # another local server's page
        r = upload(client, headers)
        assert r.status_code == 403, (headers, r.text)
        assert "XRL_ALLOWED_ORIGINS" in r.json()["detail"]
    assert client.get("/v1/agents/vec/versions").json()["count"] == 0
    assert client.get("/v1/agents/vec/aliases").json()["count"] == 0
    for method in ("put", "patch", "delete"):
        r = client.request(method.upper(), "/v1/agents/vec", json={},
                           headers={"origin": ATTACKER})
        assert r.status_code == 403, (method, r.text)
    assert client.get("/v1/agents/vec").status_code == 200
    # Reading from another site's page is a CORS matter (no CORS headers: the page cannot
    # read the answer); the Host check already stops a rebound name.
    assert client.get("/v1/agents", headers={"origin": ATTACKER}).status_code == 200


def test_robots_and_the_services_own_pages_still_write(client):
    assert client.post("/v1/agents", json=vector_agent()).status_code == 201  # no Origin
    own = {"host": "127.0.0.1:8000", "origin": "http://127.0.0.1:8000",
           "sec-fetch-site": "same-origin"}
    r = upload(client, own)
    assert r.status_code == 201, r.text
    assert client.post("/explain", json={"agent": "vec", "state": [0, 0, 0, 0]},
                       headers=own).status_code == 200
    assert client.delete("/v1/agents/vec", headers={"host": "localhost:8000",
                                                    "origin": "http://localhost:8000"}
                         ).status_code == 204


def test_configured_origins_may_write_in_both_modes(settings):
    page = {"origin": "https://dashboard.lab", "sec-fetch-site": "cross-site"}
    with TestClient(create_app(settings.model_copy(
            update={"allowed_origins": "https://dashboard.lab/"}))) as c:
        assert c.post("/v1/agents", json=vector_agent(), headers=page).status_code == 201
        assert c.post("/v1/agents", json=vector_agent("v2"),
                      headers={"origin": ATTACKER}).status_code == 403
    with keyed(settings) as c:  # a key does not make a cross-site write safe
        auth = {"authorization": "Bearer k"}
        assert c.post("/v1/agents", json=vector_agent(),
                      headers={**auth, "origin": ATTACKER}).status_code == 403
        assert c.post("/v1/agents", json=vector_agent("v3"), headers=auth).status_code == 201


def test_host_and_origin_parsing():
    assert split_host("[::1]:8000") == ("::1", 8000)
    assert split_host("Example.ORG") == ("example.org", None)
    for bad in ("::1", "[::1", "a:b", "x:0", "x:99999", ":80", "[::1]x"):
        assert split_host(bad) is None, bad
    assert same_origin("http://127.0.0.1:8000", "127.0.0.1:8000")
    assert same_origin("https://xrl.example.org", "xrl.example.org")
    assert same_origin("http://xrl.example.org:80", "xrl.example.org")
    assert not same_origin("http://127.0.0.1:8001", "127.0.0.1:8000")
    assert not same_origin("http://127.0.0.1", "127.0.0.1:8000")
    assert not same_origin("null", "127.0.0.1:8000")
    assert not same_origin("http://127.0.0.1:8000/path", "127.0.0.1:8000")


# --- unknown fields: a 422 that names them --------------------------------------------------

@pytest.mark.parametrize(("path", "body", "field"), [
    ("/explain", {"agent": NAV, "state": "room 0", "method": "memory"}, "method"),
    ("/explain/batch", {"agent": NAV, "states": [0], "chosen_action": "left"},
     "chosen_action"),
    ("/v1/agents", tabular_agent(colour="red"), "colour"),
    ("/v1/agents", tabular_agent(actions=[{"id": "left", "phrase": "go", "gerundive": "x"}]),
     "actions.0.gerundive"),
    ("/v1/agents", tabular_agent(observation={"type": "discrete", "n": 7, "lables": []}),
     "observation.discrete.lables"),
    (f"/v1/agents/{NAV}/episodes",
     {"episode_id": "e", "steps": [{"state": 0, "action": "left", "reward": 1}],
      "success": True}, "steps.0.reward"),
    (f"/v1/agents/{NAV}/episodes",
     {"episodes": [{"episode_id": "e", "steps": [], "success": True, "sucess": False}]},
     "episodes.0.sucess"),
    (f"/v1/agents/{NAV}/aliases/production", {"version": 1, "force": True}, "force"),
    ("/v1/studies/pilot", {"agent": NAV, "states": [0], "style": "probability"}, "style"),
])
def test_an_unknown_field_is_a_422_that_names_it(client, demo, path, body, field):
    method = "PUT" if "/aliases/" in path or "/studies/" in path else "POST"
    r = client.request(method, path, json=body)
    assert r.status_code == 422, r.text
    assert field.rsplit(".", 1)[-1] in [loc[-1] for loc in locs(r)], r.text
    assert f"{field}: unknown field" in messages(r), r.text


def test_the_known_fields_still_answer(client, demo):
    r = client.post("/explain", json={"agent": NAV, "state": "room 0", "methods": ["memory"]})
    assert r.status_code == 200, r.text
    assert r.json()["actions"][0]["probabilities"].keys() == {"memory"}


# --- L1: the text access log ----------------------------------------------------------------

def test_control_characters_are_escaped_in_the_text_access_log(database_url, tmp_path):
    server = ServerProcess(database_url, tmp_path / "server.log",
                           env={"XRL_LOG_FORMAT": "text", "XRL_AUTO_MIGRATE": "true"})
    try:
        base = server.ready()
        import httpx

        forged = "/x%0a2026-01-01 00:00:00,000 INFO xrl.access: 6.6.6.6 FORGED%1b[2J%00%0d\""
        assert httpx.get(base + forged, timeout=10).status_code == 404
        httpx.get(base + "/healthz", timeout=10)  # the writer flushes what came before
    finally:
        server.stop()
    log = server.output()
    lines = [line for line in log.splitlines() if "xrl.access" in line and "/x" in line]
    assert len(lines) == 1, log[-2000:]
    assert "FORGED" in lines[0] and "\\x0a2026" in lines[0] and "\\x1b[2J\\x00\\x0d\\\"" \
        in lines[0], lines[0]
    assert not any(line.startswith("2026-01-01") for line in log.splitlines())
    assert "\x1b" not in log and "\x00" not in log


def test_every_part_a_client_chose_is_escaped_in_a_text_line():
    record = logging.LogRecord("xrl.access", logging.INFO, "", 0, "request", None, None)
    record.__dict__.update({"client": "1.2.3.4\n", "method": "GE\x1bT", "status": 404,
                            "path": "/a\u2028b\u0085c\\", "duration_ms": 1.0,
                            "request_id": "r\r"})
    line = TextFormatter().format(record)
    assert "\n" not in line and "\r" not in line and "\x1b" not in line
    assert '1.2.3.4\\x0a "GE\\x1bT /a\\u2028b\\x85c\\\\" 404 1.0 ms r\\x0d' in line, line
    assert printable("/v1/agents/nav é") == "/v1/agents/nav é"


# --- L5: headers of every answer, /docs, study names ----------------------------------------

def test_answers_are_not_sniffed_nor_framed(client, demo):
    for r in (client.get("/v1/agents"), client.post("/explain", json={"agent": NAV}),
              client.get("/nowhere"), client.get(f"/agents/{NAV}"), client.get("/docs"),
              client.post("/explain", json={"agent": "x" * 2_000_000, "state": 0})):
        assert r.headers["x-content-type-options"] == "nosniff", r.url
        assert r.headers["x-frame-options"] == "DENY", r.url


def test_the_docs_run_only_their_own_scripts(client):
    for path in ("/docs", "/docs/oauth2-redirect"):
        r = client.get(path)
        assert r.status_code == 200
        policy = dict(p.strip().split(" ", 1) for p in
                      r.headers["content-security-policy"].split(";"))
        assert policy["default-src"] == "'none'" and policy["frame-ancestors"] == "'none'"
        script = policy["script-src"].split()
        assert script[0] == "'self'" and "'unsafe-inline'" not in script
        assert all(s.startswith("'sha256-") for s in script[1:]) and len(script) >= 2


def test_study_names_people_could_mistake_are_refused(client, demo):
    body = {"agent": NAV, "states": ["room 0", "room 1"]}
    assert client.put("/v1/studies/pilot", json=body).status_code == 201
    for near in ("Pilot", "pilot.", "PILOT_", "pilot-"):
        r = client.put(f"/v1/studies/{near}", json=body)
        assert r.status_code == 409, (near, r.text)
        assert "'pilot' already exists" in r.json()["detail"]
    assert client.put("/v1/studies/pilot", json=body).status_code == 409
    assert client.put("/v1/studies/pilot-2", json=body).status_code == 201
    assert client.get("/v1/studies/Pilot").status_code == 404


# --- L6: large bodies are parsed off the event loop -----------------------------------------

def test_the_event_loop_runs_while_a_large_body_is_parsed(settings):
    # 9 MB of steps whose last one is invalid: a 422 once the whole body is decoded and
    # validated, with no database work in between that would give the loop a turn anyway.
    steps: list[dict[str, Any]] = [{"state": i % 7, "action": "left"} for i in range(300_000)]
    steps.append({"state": 0})
    body = json.dumps({"episode_id": "big", "steps": steps, "success": True}).encode()
    app = create_app(settings.model_copy(update={"max_body_bytes": 16 * 1024 * 1024}))
    scope = {"type": "http", "asgi": {"version": "3.0"}, "http_version": "1.1",
             "method": "POST", "scheme": "http", "path": f"/v1/agents/{NAV}/episodes",
             "raw_path": f"/v1/agents/{NAV}/episodes".encode(), "query_string": b"",
             "root_path": "", "server": ("127.0.0.1", 8000), "client": ("127.0.0.1", 5000),
             "headers": [(b"content-type", b"application/json"), (b"host", b"127.0.0.1")]}
    sent: list[dict[str, Any]] = []

    async def main() -> int:
        given, answered = asyncio.Event(), asyncio.Event()
        turns = 0

        async def receive() -> dict[str, Any]:
            given.set()  # the whole body, at once: from here on it is parsing
            return {"type": "http.request", "body": body, "more_body": False}

        async def send(message: dict[str, Any]) -> None:
            answered.set()
            sent.append(message)

        async def others() -> None:  # what the worker's other clients need: loop turns
            nonlocal turns
            await given.wait()
            while not answered.is_set():
                turns += 1
                await asyncio.sleep(0.001)

        other = asyncio.create_task(others())
        await app(scope, receive, send)
        await other
        return turns

    turns = asyncio.run(main())
    assert sent[0]["status"] == 422
    assert b"steps.300000.action: Field required" in sent[1]["body"]
    # On the loop, decoding and validating would hold it from `given` to the answer: 0 turns.
    assert turns >= 10, turns


def test_bodies_parsed_off_the_loop_are_answered_as_fastapi_answers(client, demo):
    steps = [{"state": i % 7, "action": "left"} for i in range(20_000)]
    r = client.post(f"/v1/agents/{NAV}/episodes",
                    json={"episode_id": "big", "steps": steps, "success": True})
    assert r.status_code == 200, r.text
    r = client.post(f"/v1/agents/{NAV}/episodes",
                    json={"episode_id": "e", "steps": [{"state": "0"}], "success": True})
    assert r.status_code == 422
    assert "steps.0.action: Field required" in messages(r), r.text
    r = client.post(f"/v1/agents/{NAV}/episodes", content=b'{"episode_id": ',
                    headers={"content-type": "application/json"})
    assert r.status_code == 422 and r.json()["detail"][0]["type"] == "json_invalid"
    r = client.post(f"/v1/agents/{NAV}/episodes", content=b"[" * 100_000,
                    headers={"content-type": "application/json"})
    assert r.status_code == 422 and r.json()["detail"][0]["type"] == "body_unparsable", r.text
    r = client.post(f"/v1/agents/{NAV}/episodes", content=b"{}")  # no Content-Type
    assert r.status_code == 422, r.text
    assert len(client.get(f"/v1/agents/{NAV}/episodes").json()["data"]) == 1


def test_the_decoder_gives_json_loads_values():
    raw = json.dumps({"a": [1, 2.5, -0.0, 1e300, "x", None, True, {"b": [[]]}],
                      "big": 10**30}).encode()
    assert bodies.decode(raw) == json.loads(raw)
    assert repr(bodies.decode(b"[-0.0, 1E2, NaN]")) == repr(json.loads(b"[-0.0, 1E2, NaN]"))
