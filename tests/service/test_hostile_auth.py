"""Who may do what (issue 24: H4, M3, M4, M5, L2): statements need a robot key and are capped,
study ratings need the participant's token, keys are scoped to agents and roles, only robots
drive the live view, and one client's bad keys do not lock out another's good one."""

from __future__ import annotations

import asyncio
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from service_helpers import tabular_agent
from sqlalchemy import func, select

from service import db
from service.app import create_app
from service.keys import KeyFileError, KeyRing, digest
from service.models import Rating, Statement
from service.runtime.ratelimit import AuthFailures

NAV = "navigation-deterministic"
OTHER = "navigation-stochastic"
ADMIN = "admin-key"  # a plain XRL_API_KEYS key: every role on every agent
EPISODE = {"episode_id": "run-1", "success": True,
           "steps": [{"state": "room 0", "action": "right"}, {"state": 2, "action": "left"}]}


def bearer(key: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {key}"}


def keys_file(tmp_path: Path) -> str:
    """A robot, a manager and a reader of NAV (the robot's key given by its SHA-256 only),
    and a robot of the other agent."""
    path = tmp_path / "keys.toml"
    path.write_text(f"""
[keys.nav-robot]
sha256 = "{digest('robot-nav').hex()}"
roles = ["robot"]
agents = ["{NAV}"]

[keys.nav-manager]
key = "manage-nav"
roles = ["manage"]
agents = ["{NAV}"]

[keys.nav-reader]
key = "read-nav"
roles = ["read"]
agents = ["{NAV}"]

[keys.other-robot]
key = "robot-other"
roles = ["robot"]
agents = ["{OTHER}"]
""")
    return str(path)


@pytest.fixture
def scoped(settings, demo, tmp_path):
    """The demo agents behind a service with the plain key ADMIN and the file's keys."""
    app = create_app(settings.model_copy(update={
        "api_keys": ADMIN, "api_keys_file": keys_file(tmp_path),
        "auth_failures_per_minute": 6000.0}))
    with TestClient(app) as c:
        yield c


def count(database_url: str, model: type, **where: object) -> int:
    engine = db.make_engine(database_url)
    try:
        with engine.connect() as conn:
            q = select(func.count()).select_from(model)
            for k, v in where.items():
                q = q.where(getattr(model, k) == v)
            return int(conn.execute(q).scalar_one())
    finally:
        engine.dispose()


# --- H4: an episode_id records statements: a write, for robots, capped ---------------------

def test_statements_need_a_robot_key_on_the_agent_and_are_capped(settings, demo, tmp_path):
    app = create_app(settings.model_copy(update={
        "api_keys": ADMIN, "api_keys_file": keys_file(tmp_path),
        "max_statements_per_episode": 5, "max_statements_per_key_per_minute": 8}))
    ask = {"agent": NAV, "state": "room 0", "episode_id": "e0", "step": 0}
    batch = {"agent": NAV, "states": [0, 1, 2, 3, 4], "episode_id": "e1"}
    with TestClient(app) as c:
        assert c.post("/explain", json={"agent": NAV, "state": 0}).status_code == 200  # a read
        r = c.post("/explain", json=ask)
        assert r.status_code == 401 and "robot role" in r.json()["detail"], r.text
        assert c.post("/explain/batch", json=batch).status_code == 401
        for key in ("read-nav", "manage-nav", "robot-other"):
            r = c.post("/explain", json=ask, headers=bearer(key))
            assert r.status_code == 403 and "robot role on agent" in r.json()["detail"], key
        assert c.post("/explain", json=ask, headers=bearer("made-up")).status_code == 401
        assert count(settings.database_url, Statement) == 0  # none of those wrote a row

        robot = bearer("robot-nav")
        assert c.post("/explain", json=ask, headers=robot).status_code == 200
        assert count(settings.database_url, Statement) == 1
        # Caps: an episode holds 5 statements at most; a key records 8 a minute at most.
        assert c.post("/explain/batch", json=batch, headers=robot).status_code == 200  # 6 used
        r = c.post("/explain", json={**ask, "episode_id": "e1", "step": 5}, headers=robot)
        assert r.status_code == 422 and "XRL_MAX_STATEMENTS_PER_EPISODE" in r.text, r.text
        assert r.json()["detail"][0]["loc"] == ["body", "step"]
        r = c.post("/explain", json={**ask, "episode_id": "e1", "step": 4}, headers=robot)
        assert r.status_code == 200  # asked again: recorded once (7 used)
        r = c.post("/explain/batch", json={**batch, "states": [0] * 9, "steps": [0] * 9,
                                           "episode_id": "e2"}, headers=robot)
        assert r.status_code == 422 and "XRL_MAX_STATEMENTS_PER_KEY_PER_MINUTE" in r.text
        r = c.post("/explain/batch", json={**batch, "states": [0, 1], "episode_id": "e3"},
                   headers=robot)  # 7 used, 2 more: 9 > 8
        assert r.status_code == 429 and int(r.headers["retry-after"]) >= 1, r.text
        assert "XRL_MAX_STATEMENTS_PER_KEY_PER_MINUTE" in r.json()["detail"]
        # Another key has its own minute. Statements without a step are counted per episode.
        no_step = {"agent": NAV, "state": 0, "episode_id": "e4"}
        for _ in range(5):
            assert c.post("/explain", json=no_step, headers=bearer(ADMIN)).status_code == 200
        r = c.post("/explain", json=no_step, headers=bearer(ADMIN))
        assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "episode_id"]
        assert "XRL_MAX_STATEMENTS_PER_EPISODE" in r.text
    assert count(settings.database_url, Statement) == 1 + 5 + 5
    assert count(settings.database_url, Statement, episode_id="e1") == 5


# --- M3: a study's ratings come from the participants it invited, once each ----------------

def test_study_ratings_need_the_participants_token_and_count_once(settings, demo):
    app = create_app(settings.model_copy(update={"api_keys": ADMIN}))
    owner = bearer(ADMIN)
    with TestClient(app) as c:
        body = {"agent": NAV, "states": ["room 0", "room 1"]}
        assert c.put("/v1/studies/s1", json=body, headers=owner).status_code == 201
        assert c.post("/v1/studies/s1/participants", json={"participant": "p1"}
                      ).status_code == 401
        p1 = c.post("/v1/studies/s1/participants", json={"participant": "p1"}, headers=owner)
        assert p1.status_code == 201 and p1.json()["url"].endswith(p1.json()["token"])
        assert c.post("/v1/studies/s1/participants", json={"participant": "p1"},
                      headers=owner).status_code == 409
        p2 = c.post("/v1/studies/s1/participants", json={"participant": "p2"}, headers=owner)
        t1, t2 = p1.json()["token"], p2.json()["token"]

        # A made-up participant, or a made-up token, gets nothing.
        r = c.post("/v1/studies/s1/trials", json={"participant": "p1"})
        assert r.status_code == 401 and "token" in r.json()["detail"]
        r = c.post("/v1/studies/s1/trials", json={"token": "guess"})
        assert r.status_code == 403 and "token" in r.json()["detail"]
        r = c.post("/v1/studies/s1/trials", json={"token": t1, "participant": "p1"})
        assert r.status_code == 422  # one or the other
        trial = c.post("/v1/studies/s1/trials", json={"token": t1})
        assert trial.status_code == 200, trial.text
        number = trial.json()["trial"]
        # Another participant cannot rate p1's trial, guessing its id or not.
        r = c.post(f"/v1/studies/s1/trials/{number}/rating", json={"token": t2, "rating": 1})
        assert r.status_code == 404
        r = c.post(f"/v1/studies/s1/trials/{number}/rating",
                   json={"participant": "p1", "rating": 1})
        assert r.status_code == 401
        r = c.post(f"/v1/studies/s1/trials/{number}/rating", json={"token": t1, "rating": 5})
        assert r.status_code == 204, r.text
        r = c.post(f"/v1/studies/s1/trials/{number}/rating", json={"token": t1, "rating": 1})
        assert r.status_code == 409 and "once" in r.json()["detail"]
        # The owner may run a session for a named participant with the key.
        t = c.post("/v1/studies/s1/trials", json={"participant": "lab-1"}, headers=owner)
        assert t.status_code == 200
        summary = c.get("/v1/studies/s1/summary", headers=owner).json()
        assert summary["participants"] == 1 and summary["count"] == 1
        assert [s["mean"] for s in summary["styles"] if s["count"]] == [5.0]

        # Ratings outside studies: a key where keys exist, and a version and state that exist.
        rating = {"agent": NAV, "version": 1, "state": "room 0", "chosen_action": "right",
                  "style": "probability", "method": "introspection", "rating": 4,
                  "explanation": "I chose to move to the right because ..."}
        assert c.post("/v1/ratings", json=rating).status_code == 401
        r = c.post("/v1/ratings", json={**rating, "version": 999999}, headers=owner)
        assert r.status_code == 404 and "no version 999999" in r.json()["detail"]
        r = c.post("/v1/ratings", json={**rating, "state": "nowhere"}, headers=owner)
        assert r.status_code == 422 and r.json()["detail"][0]["loc"][-1] == "state", r.text
        r = c.post("/v1/ratings", json={**rating, "chosen_action": "jump"}, headers=owner)
        assert r.status_code == 422 and "jump" in r.text
        assert c.post("/v1/ratings", json=rating, headers=owner).status_code == 201
    assert count(settings.database_url, Rating, study_id=None) == 1


# --- M4: a key has roles on agents ---------------------------------------------------------

def test_keys_are_scoped_to_their_agents_and_roles(scoped):
    robot, manager, reader = bearer("robot-nav"), bearer("manage-nav"), bearer("read-nav")
    episodes = f"/v1/agents/{NAV}/episodes"
    for key in (manager, reader, bearer("robot-other")):  # outcomes come from NAV's robots
        r = scoped.post(episodes, json=EPISODE, headers=key)
        assert r.status_code == 403 and "robot role" in r.json()["detail"], r.text
    assert scoped.post(episodes, json=EPISODE, headers=robot).status_code == 200
    assert scoped.post(f"/v1/agents/{OTHER}/episodes", json=EPISODE,
                       headers=robot).status_code == 403
    # Registering, aliasing and deleting: manage on the agent.
    for key in (robot, reader):
        assert scoped.put(f"/v1/agents/{NAV}/aliases/staging", json={"version": 1},
                          headers=key).status_code == 403
    assert scoped.put(f"/v1/agents/{NAV}/aliases/staging", json={"version": 1},
                      headers=manager).status_code == 200
    assert scoped.delete(f"/v1/agents/{OTHER}", headers=manager).status_code == 403
    r = scoped.post("/v1/agents", json=tabular_agent("new-agent"), headers=manager)
    assert r.status_code == 403 and "'new-agent'" in r.json()["detail"]  # checked on the name
    assert scoped.get(f"/v1/agents/{OTHER}").status_code == 200  # reads stay open
    # A plain key keeps every role on every agent.
    assert scoped.post(f"/v1/agents/{OTHER}/episodes", json=EPISODE,
                       headers=bearer(ADMIN)).status_code == 200
    assert scoped.delete(f"/v1/agents/{OTHER}", headers=bearer(ADMIN)).status_code == 204


def test_where_reads_need_a_key_a_reader_sees_its_agents_only(settings, demo, tmp_path):
    app = create_app(settings.model_copy(update={
        "api_keys": ADMIN, "api_keys_file": keys_file(tmp_path), "read_requires_key": True}))
    with TestClient(app) as c:
        listed = c.get("/v1/agents", headers=bearer("read-nav")).json()
        assert [a["name"] for a in listed["data"]] == [NAV] and listed["count"] == 1
        assert c.get("/v1/agents", headers=bearer(ADMIN)).json()["count"] == 2
        assert c.get(f"/v1/agents/{OTHER}", headers=bearer("read-nav")).status_code == 403
        r = c.post("/explain", json={"agent": OTHER, "state": 0}, headers=bearer("read-nav"))
        assert r.status_code == 403
        assert c.post("/explain", json={"agent": NAV, "state": 0},
                      headers=bearer("read-nav")).status_code == 200


def test_a_keys_file_with_a_mistake_names_it(tmp_path):
    bad = tmp_path / "bad.toml"
    for text, words in [
        ('[keys.a]\nkey = "x"\nroles = ["admin"]\n', "keys.a.roles"),
        ('[keys.a]\nroles = ["read"]\n', "exactly one of `key` or `sha256`"),
        ('[keys.a]\nsha256 = "abc"\nroles = ["read"]\n', "keys.a.sha256"),
        ('[keys.a]\nkey = "x"\nroles = ["read"]\nagent = ["n"]\n', "unknown fields ['agent']"),
        ('[keys.a]\nkey = "x"\nroles = ["read"]\n[keys.b]\nkey = "x"\nroles = ["robot"]\n',
         "the same key"),
        ("", "has no [keys.<name>]"),
    ]:
        bad.write_text(text)
        with pytest.raises(KeyFileError, match=words.replace("[", r"\[").replace("(", r"\(")):
            KeyRing.of("", str(bad))


# --- M5: only robots drive the live view ---------------------------------------------------

def test_only_robot_keys_on_the_agent_drive_its_live_view(scoped):
    live = scoped.app.state.live  # type: ignore[attr-defined]

    def latest() -> tuple[int, dict | None]:
        live.flush()
        r = scoped.get(f"/v1/agents/{NAV}/live")
        return r.status_code, r.json() if r.status_code == 200 else None

    for headers in ({}, bearer("read-nav"), bearer("manage-nav"), bearer("robot-other")):
        assert scoped.post("/explain", json={"agent": NAV, "state": "room 3"},
                           headers=headers).status_code == 200
        assert scoped.post("/explain/batch", json={"agent": NAV, "states": [3]},
                           headers=headers).status_code == 200
    assert latest()[0] == 404  # no robot has asked yet
    r = scoped.post("/explain", json={"agent": NAV, "state": "room 1"},
                    headers=bearer("robot-nav"))
    assert r.status_code == 200
    status, shown = latest()
    assert status == 200 and shown is not None and shown["answer"]["state_label"] == "room 1"
    # Anyone else asking changes nothing the people next to the robot see.
    assert scoped.post("/explain", json={"agent": NAV, "state": "room 4"}).status_code == 200
    assert scoped.post("/explain/batch", json={"agent": NAV, "states": ["room 4"]},
                       headers=bearer("read-nav")).status_code == 200
    assert latest()[1]["answer"]["state_label"] == "room 1"  # type: ignore[index]
    r = scoped.post("/explain/batch", json={"agent": NAV, "states": [0, "room 2"]},
                    headers=bearer("robot-nav"))
    assert r.status_code == 200
    assert latest()[1]["answer"]["state_label"] == "room 2"  # type: ignore[index]


# --- L2: bad keys from an address do not lock out a good key in use there -------------------

def test_a_key_in_use_is_not_locked_out_by_bad_keys_from_its_address(settings, demo, tmp_path):
    app = create_app(settings.model_copy(update={
        "api_keys": ADMIN, "api_keys_file": keys_file(tmp_path),
        # One bad key per 10,000 s: `limits` counts in windows aligned to the clock, and a
        # window's end lets one more through, so a short window makes this test flaky.
        "auth_failures_per_minute": 0.006}))
    alias = f"/v1/agents/{NAV}/aliases/staging"
    with TestClient(app) as c:
        assert c.put(alias, json={"version": 1}, headers=bearer(ADMIN)).status_code == 200
        codes = [c.put(alias, json={"version": 1}, headers=bearer(f"guess-{i}")).status_code
                 for i in range(10)]
        assert codes[0] == 401 and set(codes[1:]) == {429}, codes
        # The key already used from this address goes on working, every time ...
        for _ in range(5):
            assert c.put(alias, json={"version": 1}, headers=bearer(ADMIN)).status_code == 200
        # ... while guessing stays throttled: a right key not yet seen here waits like a
        # wrong one, so a guess learns nothing.
        r = c.put(alias, json={"version": 1}, headers=bearer("manage-nav"))
        assert r.status_code == 429 and int(r.headers["retry-after"]) >= 1
        assert c.put(alias, json={"version": 1}, headers=bearer("guess-x")).status_code == 429

        # Another worker (its own memory, the same counters) knows the key from the storage.
        keys = app.state.keys.keys  # type: ignore[attr-defined]
        admin = next(k for k in keys if k.name == "XRL_API_KEYS[0]")
        manager = next(k for k in keys if k.name == "nav-manager")
        other = AuthFailures(0.006, app.state.limiter)  # type: ignore[attr-defined]
        assert asyncio.run(other.admits("testclient", admin)) == 0.0
        assert asyncio.run(other.admits("testclient", manager)) > 0
        assert asyncio.run(other.admits("192.0.2.7", manager)) == 0.0  # another address


def test_xrl_serve_refuses_a_keys_file_with_a_mistake(monkeypatch, tmp_path):
    from typer.testing import CliRunner

    from service.cli import app as cli
    from service.settings import get_settings

    bad = tmp_path / "keys.toml"
    bad.write_text('[keys.a]\nkey = "x"\nroles = ["root"]\n')
    monkeypatch.setenv("XRL_API_KEYS_FILE", str(bad))
    get_settings.cache_clear()
    try:
        r = CliRunner().invoke(cli, ["serve", "--host", "0.0.0.0"])
    finally:
        get_settings.cache_clear()
    assert r.exit_code == 2 and "keys.a.roles" in r.output, r.output


def test_a_key_in_use_stays_admitted_by_every_worker(database_url, tmp_path):
    """Two workers of a real `xrl serve`, sharing the failed keys' table: after bad keys from
    the address, the key in use is admitted on new connections (either worker), a right key
    not seen there is not."""
    import httpx
    from serverkit import ServerProcess

    server = ServerProcess(database_url, tmp_path / "server.log", workers=2,
                           keys=f"{ADMIN},second-key",
                           env={"XRL_AUTH_FAILURES_PER_MINUTE": "0.006"})
    try:
        base = server.ready()
        agent = tabular_agent("nav")
        assert httpx.post(f"{base}/v1/agents", json=agent, headers=bearer(ADMIN),
                          timeout=10).status_code == 201
        def guess() -> int:  # a 401 counts (and throttles the address for 10,000 s), a 429
            return httpx.delete(f"{base}/v1/agents/nav", headers=bearer("guess"),
                                timeout=10).status_code

        assert [guess() for _ in range(3)] == [401, 429, 429]
        r = httpx.delete(f"{base}/v1/agents/nav", headers=bearer("second-key"), timeout=10)
        assert r.status_code == 429, r.text  # a right key not seen here: throttled too
        # Each request on a connection of its own: the workers take turns at random.
        for _ in range(10):
            assert guess() in (401, 429)  # throttled right after, either way
            r = httpx.get(f"{base}/v1/agents/nav/aliases", headers=bearer(ADMIN), timeout=10)
            assert r.status_code == 200, r.text
            r = httpx.put(f"{base}/v1/agents/nav/aliases/x", json={"version": 1},
                          headers=bearer(ADMIN), timeout=10)
            assert r.status_code == 404, r.text  # admitted (no version yet), not 429
    finally:
        server.stop()
