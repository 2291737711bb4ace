"""Bad input to the studies, ratings, calibration, live, pages and network-upload routes:
every identifier, in a path, a query, a body or a form, has a length limit and refuses NUL and
lone surrogates with a 422 naming it (never a 500, never a 503 on PostgreSQL); the key is
checked before the body is parsed; and a request naming an agent or a study that does not
exist leaves nothing behind, in a cache, a file, the metrics or a table."""

from __future__ import annotations

import json
import re

import pytest
from fastapi.testclient import TestClient
from service_helpers import locs

from service.api.deps import KeyFirstRoute
from service.api.routes import calibration, live, pages, ratings, studies, versions
from service.app import create_app

NAV = "navigation-deterministic"
STUDY = {"agent": NAV, "states": ["room 0", "room 1"], "design": "fixed"}
RATING = {"agent": NAV, "version": 1, "state": "room 0", "chosen_action": "right",
          "style": "probability", "method": "introspection",
          "explanation": "I chose to move to the right.", "rating": 4}
INTERNALS = re.compile(r"Traceback|File \"|0x[0-9a-f]{6,}|psycopg|sqlite3", re.I)
# As a client can put them in a URL: NUL, too long, and the UTF-8 of a lone surrogate
# (decoded, it is three replacement characters).
BAD_NAMES = {"nul": "x%00", "long": "a" * 65, "surrogate": "%ED%A0%80", "space": "a%20b"}
KEY = {"Authorization": "Bearer k1"}


def json_body(obj: object) -> dict:
    """`obj` as a request body, lone surrogates included (httpx's json= cannot encode them)."""
    return {"content": json.dumps(obj).encode(), "headers": {"content-type": "application/json"}}


def assert_refused(r, field: str) -> None:
    """A 422 whose error names `field` (its path after body/path/query), in our words."""
    assert r.status_code == 422, (r.status_code, r.text[:300])
    assert any(".".join(str(x) for x in loc[1:]).startswith(field) for loc in locs(r)), (
        field, r.text[:300])
    assert not INTERNALS.search(r.text), r.text[:300]


# --- names in paths and queries --------------------------------------------------------------

PATHS = [
    ("get", "/v1/studies/{}", {}, "study"),
    ("put", "/v1/studies/{}", {"json": STUDY}, "study"),
    ("post", "/v1/studies/{}/trials", {"json": {"participant": "p1"}}, "study"),
    ("post", "/v1/studies/{}/trials/1/rating", {"json": {"participant": "p1", "rating": 3}},
     "study"),
    ("get", "/v1/studies/{}/ratings", {}, "study"),
    ("get", "/v1/studies/{}/summary", {}, "study"),
    ("get", "/v1/ratings?agent={}", {}, "agent"),
    ("get", "/v1/agents/{}/calibration", {}, "name"),
    ("get", "/v1/agents/{}/calibration.png", {}, "name"),
    ("get", "/v1/agents/{}/live", {}, "name"),
    ("get", "/agents/{}", {}, "name"),
    ("get", "/agents/{}/live", {}, "name"),
    ("get", "/study/{}", {}, "study"),
    ("get", "/v1/agents/{}/versions", {}, "name"),
    ("post", "/v1/agents/{}/versions/network",
     {"data": {"architecture": "onnx"}, "files": {"model": ("m.onnx", b"\x08\x07")}}, "name"),
]


@pytest.mark.parametrize("bad", sorted(BAD_NAMES))
@pytest.mark.parametrize(("method", "path", "kwargs", "field"), PATHS,
                         ids=[f"{m} {p}" for m, p, _, _ in PATHS])
def test_names_in_paths_and_queries_are_held_to_the_pattern(client, demo, method, path, kwargs,
                                                            field, bad):
    r = client.request(method, path.format(BAD_NAMES[bad]), **kwargs)
    assert_refused(r, field)


def test_a_trial_number_out_of_range_is_a_422(client, demo):
    assert client.put("/v1/studies/s", json=STUDY).status_code == 201
    for trial in ("0", str(2**31), "9" * 30, "-1"):
        r = client.post(f"/v1/studies/s/trials/{trial}/rating",
                        json={"participant": "p1", "rating": 3})
        assert_refused(r, "trial")


# --- identifiers in bodies and forms ---------------------------------------------------------

@pytest.mark.parametrize(("change", "field"), [
    ({"agent": "x\u0000"}, "agent"),
    ({"agent": "a" * 65}, "agent"),
    ({"agent": "nav\ud800"}, "agent"),
    ({"states": ["room 0", "x\u0000"]}, "states.1"),
    ({"states": ["\ud800"]}, "states.0"),
    ({"states": ["r" * 201]}, "states.0"),
    ({"states": [2**40]}, "states.0"),
    ({"states": [-1]}, "states.0"),
    ({"description": "about \udfff"}, "description"),
])
def test_a_study_body_is_held_to_storable_bounded_text(client, demo, change, field):
    assert_refused(client.put("/v1/studies/s", **json_body({**STUDY, **change})), field)
    assert client.get("/v1/studies/s").status_code == 404  # nothing stored


@pytest.mark.parametrize("participant", ["p\u0000", "p\ud800", "p" * 129, ""])
def test_participants_are_held_to_storable_bounded_text(client, demo, participant):
    assert client.put("/v1/studies/s", json=STUDY).status_code == 201
    r = client.post("/v1/studies/s/trials", **json_body({"participant": participant}))
    assert_refused(r, "participant")
    trial = client.post("/v1/studies/s/trials", json={"participant": "p1"}).json()["trial"]
    r = client.post(f"/v1/studies/s/trials/{trial}/rating",
                    **json_body({"participant": participant, "rating": 3}))
    assert_refused(r, "participant")


@pytest.mark.parametrize(("change", "field"), [
    ({"agent": "x\u0000"}, "agent"),
    ({"agent": "a" * 65}, "agent"),
    ({"chosen_action": "r\u0000"}, "chosen_action"),
    ({"chosen_action": "r" * 65}, "chosen_action"),
    ({"participant": "\ud800"}, "participant"),
    ({"participant": "p" * 129}, "participant"),
    ({"explanation": "I chose \u0000"}, "explanation"),
    ({"explanation": "x" * 10_001}, "explanation"),
    ({"state": "\ud800"}, "state"),
    ({"state": "s" * 201}, "state"),
    ({"state": 2**40}, "state"),
])
def test_a_rating_body_is_held_to_storable_bounded_text(client, demo, change, field):
    assert_refused(client.post("/v1/ratings", **json_body({**RATING, **change})), field)
    assert client.get("/v1/ratings").json()["count"] == 0


@pytest.mark.parametrize(("form", "field"), [
    ({"architecture": "onnx\u0000"}, "architecture"),
    ({"architecture": "a" * 65}, "architecture"),
    ({"architecture": "onnx", "description": "d\u0000"}, "description"),
    ({"architecture": "onnx", "aliases": "prod\u0000"}, "aliases.0"),
    ({"architecture": "onnx", "aliases": "p" * 65}, "aliases.0"),
    ({"architecture": "onnx", "probes": "[" * 100_000}, "probes"),
    ({"architecture": "onnx", "probes": "[" * 5000}, "probes"),
])
def test_the_network_upload_form_is_held_to_storable_bounded_text(client, demo, form, field):
    r = client.post(f"/v1/agents/{NAV}/versions/network", data=form,
                    files={"model": ("m.onnx", b"\x08\x07")})
    assert_refused(r, field)
    assert client.get(f"/v1/agents/{NAV}/versions").json()["count"] == 1  # the demo's own


# --- the key before the body -----------------------------------------------------------------

HUGE_BROKEN = b"[" * 1_500_000  # not JSON: parsed, it would be a 422


@pytest.fixture
def keyed(settings):
    app = create_app(settings.model_copy(update={"api_keys": "k1", "read_requires_key": True,
                                                 "auth_failures_per_minute": 6000.0}))
    with TestClient(app) as c:
        yield c


@pytest.mark.parametrize(("method", "path"), [
    ("put", "/v1/studies/s"),
    ("post", "/v1/studies/s/trials"),
    ("post", "/v1/studies/s/trials/1/rating"),
    ("post", "/v1/ratings"),
    ("post", f"/v1/agents/{NAV}/versions/network"),
])
def test_a_body_without_a_key_is_refused_before_it_is_parsed(keyed, method, path):
    multipart = path.endswith("/network")
    headers = {"content-type": "multipart/form-data; boundary=b" if multipart
               else "application/json"}
    r = keyed.request(method, path, content=HUGE_BROKEN, headers=headers)
    assert r.status_code == 401, r.text[:300]
    r = keyed.request(method, path, content=HUGE_BROKEN, headers={**headers, **KEY})
    assert r.status_code == 422, r.text[:300]  # with the key, it is read: not the JSON it says
    assert locs(r) == [["body"]] and "could not be parsed" in r.text, r.text[:300]


@pytest.mark.parametrize(("path", "status", "detail"), [
    ("/v1/studies/s", 404, "unknown study 's'"),
    ("/v1/studies/s/ratings", 404, "unknown study 's'"),
    ("/v1/studies/s/summary", 404, "unknown study 's'"),
    ("/v1/ratings", 200, None),
    (f"/v1/agents/{NAV}/calibration", 404, f"unknown agent '{NAV}'"),
    (f"/v1/agents/{NAV}/calibration.png", 404, f"unknown agent '{NAV}'"),
    (f"/v1/agents/{NAV}/live", 404, f"no explanation of agent '{NAV}' has been asked for yet"),
    (f"/v1/agents/{NAV}/versions", 404, f"unknown agent '{NAV}'"),
])
def test_reads_need_the_key_when_reading_does(keyed, path, status, detail):
    assert keyed.get(path).status_code == 401
    r = keyed.get(path, headers=KEY)  # with it, read: on this empty registry, nothing there
    assert r.status_code == status, r.text[:300]
    assert r.json() == ({"detail": detail} if detail else {"data": [], "count": 0})


def test_every_route_of_these_routers_checks_the_key_first():
    for module in (studies, ratings, calibration, live, versions):
        for route in module.router.routes:
            assert isinstance(route, KeyFirstRoute), (module.__name__, route.path)
    # The pages are shells holding no data, for anyone: no key, no body.
    for route in pages.router.routes:
        assert not route.dependant.body_params and not route.dependant.dependencies


# --- names that do not exist leave nothing behind --------------------------------------------

def leftovers(client: TestClient, name: str) -> list[str]:
    """Where `name` is still kept after requests that named it: the loaded agents, the
    stamp rows kept on the event loop (SQLite), the live board and its folder, /metrics."""
    state = client.app.state
    found = [f"cache entry {k}" for k in state.cache._entries if name in k]
    fresh = state.cache._fresh
    if hasattr(fresh, "_local") and client.portal is not None:  # read on the loop's thread
        seen = client.portal.call(lambda: getattr(fresh._local, "seen", (None, {}))[1])
        found += [f"stamp row {k}" for k in seen if name in k]
    board = state.live
    found += [f"live board {k}" for d in (board._latest, board._due, board._last) for k in d
              if name in k]
    if board.folder.exists():
        found += [f"live file {p.name}" for p in board.folder.iterdir() if name in p.name]
    found += [f"metric {line[:80]}" for line in client.get("/metrics").text.splitlines()
              if name in line]
    return found


def test_an_unknown_agent_leaves_nothing_behind(client, demo):
    # The known agent, asked about first, is what a cache would hold.
    assert client.post("/explain", json={"agent": NAV, "state": 0}).status_code == 200
    ghost = "ghost-agent"
    requests = [
        ("put", "/v1/studies/s", {"json": {**STUDY, "agent": ghost}}),
        ("post", "/v1/ratings", {"json": {**RATING, "agent": ghost}}),
        ("get", f"/v1/agents/{ghost}/calibration", {}),
        ("get", f"/v1/agents/{ghost}/calibration.png", {}),
        ("get", f"/v1/agents/{ghost}/live", {}),
        ("get", f"/v1/agents/{ghost}/versions", {}),
        ("post", f"/v1/agents/{ghost}/versions/network",
         {"data": {"architecture": "onnx"}, "files": {"model": ("m.onnx", b"\x08\x07")}}),
        ("post", "/explain", {"json": {"agent": ghost, "state": 0}}),
    ]
    for method, path, kwargs in requests * 3:
        r = client.request(method, path, **kwargs)
        assert r.status_code == 404, (path, r.text[:300])
        assert ghost in r.json()["detail"]
    assert leftovers(client, ghost) == []
    assert leftovers(client, NAV)  # the check sees what is kept
    assert client.get("/v1/studies/s").status_code == 404
    assert client.get("/v1/ratings").json()["count"] == 0  # no rating of an agent not there


def test_an_unknown_study_leaves_nothing_behind(client, demo):
    with client.app.state.sessions() as s:
        from service.models import Rating

        rows = s.query(Rating).count()
    for method, path, kwargs in [
        ("get", "/v1/studies/ghost-study", {}),
        ("post", "/v1/studies/ghost-study/trials", {"json": {"participant": "p1"}}),
        ("post", "/v1/studies/ghost-study/trials/1/rating",
         {"json": {"participant": "p1", "rating": 3}}),
        ("get", "/v1/studies/ghost-study/ratings", {}),
        ("get", "/v1/studies/ghost-study/summary", {}),
    ]:
        r = client.request(method, path, **kwargs)
        assert r.status_code == 404 and "ghost-study" in r.json()["detail"], (path, r.text)
    with client.app.state.sessions() as s:
        assert s.query(Rating).count() == rows  # no trial shown for it
    assert leftovers(client, "ghost-study") == []


def test_a_page_is_a_shell_for_any_name_and_keeps_nothing(client):
    from service.api.routes.pages import _page

    for i in range(20):
        assert client.get(f"/agents/ghost-{i}").status_code == 200
        assert client.get(f"/study/ghost-{i}").status_code == 200
    assert _page.cache_info().currsize <= 4  # one per page file, whatever the names
