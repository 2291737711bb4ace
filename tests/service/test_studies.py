"""Usefulness ratings and studies (the paper's real-world test): stored, exported, summarised."""

from __future__ import annotations

import csv
import io
import threading
from concurrent.futures import ThreadPoolExecutor
from datetime import UTC, datetime

import httpx
import pytest
import sqlalchemy as sa
import uvicorn
from fastapi.testclient import TestClient
from scipy import stats
from serverkit import free_port
from sqlalchemy import func, inspect, select
from sqlalchemy.exc import IntegrityError

from service import db, ratings
from service.app import create_app
from service.models import Rating
from service.studies import flow, shown

NAV = "navigation-deterministic"
ROOMS = ["room 0", "room 1", "room 2", "room 3", "room 4"]


def study(client, name="s1", **kw):
    body = {"agent": NAV, "states": ROOMS, **kw}
    return client.put(f"/v1/studies/{name}", json=body)


def run_participant(client, name, participant, scores, token=None):
    shown = []
    who = {"participant": participant} if token is None else {"token": token}
    for score in scores:
        t = client.post(f"/v1/studies/{name}/trials", json=who)
        assert t.status_code == 200, t.text
        shown.append(t.json())
        r = client.post(f"/v1/studies/{name}/trials/{t.json()['trial']}/rating",
                        json={**who, "rating": score})
        assert r.status_code == 204, r.text
    return shown


def test_the_migration_adds_and_removes_the_tables(database_url):
    engine = db.make_engine(database_url)
    assert {"studies", "ratings"} <= set(inspect(engine).get_table_names())
    db.downgrade(database_url, "7c2e5a9d4f18")
    assert not {"studies", "ratings"} & set(inspect(engine).get_table_names())
    db.upgrade(database_url)
    assert {"studies", "ratings"} <= set(inspect(engine).get_table_names())
    engine.dispose()


def test_a_study_is_checked_against_its_agent(client, demo):
    r = study(client)
    assert r.status_code == 201 and r.json()["styles"] == ["probability", "q_value"]
    assert study(client).status_code == 409
    bad = study(client, "s2", states=["room 0", "room 9"])
    assert bad.status_code == 422 and "room 9" in bad.text
    assert client.put("/v1/studies/s3", json={"agent": "nobody", "states": [0]}).status_code == 404
    assert client.get("/v1/studies/s1").json()["states"] == ROOMS
    assert client.get("/v1/studies/none").status_code == 404


def test_participants_never_see_the_style_and_the_export_has_it(client, demo):
    study(client, design="fixed", styles=["q_value", "probability"])
    shown = run_participant(client, "s1", "p1", [1, 2, 3, 4, 5])
    assert all("style" not in t for t in shown)
    assert [t["number"] for t in shown] == [1, 2, 3, 4, 5]
    assert client.post("/v1/studies/s1/trials", json={"participant": "p1"}).status_code == 204
    # The shown sentences are /explain's, in the design's styles, in order.
    for t, style, room in zip(shown, ["q_value", "probability"] * 3, ROOMS, strict=False):
        answer = client.post("/explain", json={"agent": NAV, "state": room, "style": style})
        assert t["explanation"] == answer.json()["explanation"]
        assert t["counterfactuals"] == answer.json()["counterfactuals"]
    out = client.get("/v1/studies/s1/ratings").json()
    assert out["count"] == 5
    assert [(r["participant"], r["style"], r["state"], r["rating"]) for r in out["data"]] == [
        ("p1", s, room, n) for s, room, n in zip(["q_value", "probability"] * 3, ROOMS,
                                                  [1, 2, 3, 4, 5], strict=False)]
    row = out["data"][0]
    assert row["agent"] == NAV and row["chosen_action"] == "right" and row["rated_at"]
    assert row["version"] == 1 and row["method"] == "introspection"
    text = client.get("/v1/studies/s1/ratings", params={"format": "csv"})
    assert text.headers["content-type"].startswith("text/csv")
    rows = list(csv.DictReader(io.StringIO(text.text)))
    assert [r["rating"] for r in rows] == ["1", "2", "3", "4", "5"]
    assert rows[0]["style"] == "q_value" and rows[0]["participant"] == "p1"


def test_a_random_design_draws_a_style_per_explanation(client, demo, monkeypatch):
    drawn = iter(["probability", "q_value", "q_value", "probability", "q_value"])
    monkeypatch.setattr(flow.secrets, "choice", lambda styles: next(drawn))
    study(client)
    run_participant(client, "s1", "p1", [3, 3, 3, 3, 3])
    styles = [r["style"] for r in client.get("/v1/studies/s1/ratings").json()["data"]]
    assert styles == ["probability", "q_value", "q_value", "probability", "q_value"]


def test_a_reload_shows_the_same_unrated_explanation(client, demo):
    study(client)
    first = client.post("/v1/studies/s1/trials", json={"participant": "p1"}).json()
    again = client.post("/v1/studies/s1/trials", json={"participant": "p1"}).json()
    assert first == again
    other = client.post("/v1/studies/s1/trials", json={"participant": "p2"}).json()
    assert other["trial"] != first["trial"]
    # A participant can rate only what they were shown, on the 1-5 scale.
    r = client.post(f"/v1/studies/s1/trials/{first['trial']}/rating",
                    json={"participant": "p2", "rating": 3})
    assert r.status_code == 404
    for bad in (0, 6, "3", 2.5):
        r = client.post(f"/v1/studies/s1/trials/{first['trial']}/rating",
                        json={"participant": "p1", "rating": bad})
        assert r.status_code == 422, bad
    assert client.get("/v1/studies/s1/ratings").json()["count"] == 0  # unrated rows stay out


def test_the_owner_summary_has_mean_interval_and_count(client, demo):
    study(client, design="fixed", styles=["probability", "q_value"])
    run_participant(client, "s1", "p1", [5, 2, 4, 1, 4])
    run_participant(client, "s1", "p2", [3, 2, 5, 3, 4])
    s = client.get("/v1/studies/s1/summary").json()
    assert s["count"] == 10 and s["participants"] == 2
    by = {x["style"]: x for x in s["styles"]}
    prob = [5, 4, 4, 3, 5, 4]
    q = [2, 1, 2, 3]
    for style, values in (("probability", prob), ("q_value", q)):
        mean = sum(values) / len(values)
        low, high = stats.t.interval(0.95, len(values) - 1, loc=mean,
                                     scale=stats.sem(values))
        assert by[style]["count"] == len(values)
        assert by[style]["mean"] == pytest.approx(mean)
        assert by[style]["low"] == pytest.approx(max(low, 1))
        assert by[style]["high"] == pytest.approx(min(high, 5))


def test_one_rating_has_no_interval():
    assert ratings.mean_interval([4]) == (4.0, None, None)
    assert ratings.mean_interval([]) == (None, None, None)


def test_the_t_quantile_is_scipys():
    for df in [*range(1, 41), 100, 1000, 10_000, 100_000]:
        for p in (0.5, 0.9, 0.975):
            assert ratings.t_quantile(p, df) == pytest.approx(float(stats.t.ppf(p, df)),
                                                              rel=1e-9, abs=1e-12), (p, df)
    with pytest.raises(ValueError, match="df >= 1"):
        ratings.t_quantile(0.975, 0)


def test_ratings_on_the_panel_and_their_export(client, demo):
    body = {"agent": NAV, "version": 1, "state": "room 0", "chosen_action": "right",
            "style": "probability", "method": "introspection", "rating": 4,
            "explanation": "I chose to move to the right because ...",
            "participant": "=HYPERLINK(\"x\")", "source": "live"}
    r = client.post("/v1/ratings", json=body)
    assert r.status_code == 201 and r.json()["study"] is None and r.json()["source"] == "live"
    assert client.post("/v1/ratings", json={**body, "rating": 9}).status_code == 422
    assert client.post("/v1/ratings", json={**body, "style": "x"}).status_code == 422
    out = client.get("/v1/ratings", params={"agent": NAV}).json()
    assert out["count"] == 1 and out["data"][0]["participant"] == "=HYPERLINK(\"x\")"
    text = client.get("/v1/ratings", params={"format": "csv"}).text
    assert "'=HYPERLINK" in text  # a spreadsheet shows it, does not run it


def test_exports_and_summaries_need_the_write_key(settings, demo, nav_tables):
    app = create_app(settings.model_copy(update={"api_keys": "owner-key"}))
    auth = {"Authorization": "Bearer owner-key"}
    with TestClient(app) as c:
        assert c.put("/v1/studies/s1", json={"agent": NAV, "states": ROOMS}).status_code == 401
        assert c.put("/v1/studies/s1", json={"agent": NAV, "states": ROOMS},
                     headers=auth).status_code == 201
        invited = c.post("/v1/studies/s1/participants", json={"participant": "p1"}, headers=auth)
        assert invited.status_code == 201, invited.text
        # Participants need no key: the token the owner was given for them.
        run_participant(c, "s1", "p1", [4], token=invited.json()["token"])
        for path in ("/v1/studies/s1/ratings", "/v1/studies/s1/ratings?format=csv",
                     "/v1/studies/s1/summary", "/v1/ratings"):
            assert c.get(path).status_code == 401, path
            assert c.get(path, headers=auth).status_code == 200, path


def test_two_next_requests_at_once_make_one_trial(settings, demo, monkeypatch):
    """A double click or a retried request: two "next" for one participant at once, over
    HTTP to a real server, both read "nothing pending" before either writes (the gate holds
    the first two until both are there); they get the same one trial."""
    gate = threading.Barrier(2, timeout=10)
    lock, calls = threading.Lock(), [0]
    real = shown.answer_of

    def answer_of(*args, **kwargs):
        with lock:
            calls[0] += 1
            first_two = calls[0] <= 2
        if first_two:
            gate.wait()
        return real(*args, **kwargs)

    monkeypatch.setattr(shown, "answer_of", answer_of)
    port = free_port()
    server = uvicorn.Server(uvicorn.Config(create_app(settings), host="127.0.0.1", port=port,
                                           log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    base = f"http://127.0.0.1:{port}"
    try:
        for _ in range(200):
            if server.started:
                break
            threading.Event().wait(0.05)
        assert httpx.put(f"{base}/v1/studies/s1", json={"agent": NAV, "states": ROOMS},
                         timeout=10).status_code == 201
        with ThreadPoolExecutor(2) as pool:
            answers = list(pool.map(lambda _: httpx.post(
                f"{base}/v1/studies/s1/trials", json={"participant": "p1"}, timeout=30),
                range(2)))
    finally:
        server.should_exit = True
        thread.join(10)
    assert [r.status_code for r in answers] == [200, 200], [r.text for r in answers]
    assert answers[0].json() == answers[1].json() and answers[0].json()["number"] == 1
    # The request that lost re-read the trial the other one made: shown again, a trial is
    # read back as stored, not asked of the explain layer again.
    assert calls[0] == 2
    engine = db.make_engine(settings.database_url)
    with db.session_factory(engine)() as s:
        assert s.scalar(select(func.count()).select_from(Rating)
                        .where(Rating.participant == "p1")) == 1
    engine.dispose()


def test_the_migration_numbers_the_trials_already_shown(database_url):
    db.downgrade(database_url, "9d4d7a578547")  # before trials had numbers
    engine = db.make_engine(database_url)
    now = datetime.now(UTC)
    studies = sa.table("studies", *(sa.column(c) for c in (
        "id", "name", "description", "agent", "design", "created_at", "updated_at")),
        sa.column("states", sa.JSON), sa.column("styles", sa.JSON))
    rows = sa.table("ratings", *(sa.column(c) for c in (
        "id", "study_id", "participant", "source", "agent", "version", "state",
        "chosen_action", "style", "method", "explanation", "created_at", "updated_at")))
    common = {"source": "study", "agent": NAV, "version": 1, "state": "room 0",
              "chosen_action": "right", "style": "q_value", "method": "introspection",
              "explanation": "e", "created_at": now, "updated_at": now}
    with engine.begin() as conn:
        conn.execute(sa.insert(studies).values(
            id=1, name="s", description="", agent=NAV, design="random", created_at=now,
            updated_at=now, states=["room 0", "room 1"], styles=["q_value"]))
        for id_, study_id, participant in ((1, 1, "p1"), (2, 1, "p2"), (3, 1, "p1"),
                                           (4, None, "p1")):
            conn.execute(sa.insert(rows).values(id=id_, study_id=study_id,
                                                participant=participant, **common))
    db.upgrade(database_url)
    with engine.connect() as conn:
        numbers = conn.execute(sa.text("SELECT id, number FROM ratings ORDER BY id")).all()
    assert [tuple(r) for r in numbers] == [(1, 1), (2, 1), (3, 2), (4, None)]
    with pytest.raises(IntegrityError), engine.begin() as conn:  # the number is unique
        conn.execute(sa.text("UPDATE ratings SET number = 1 WHERE id = 3"))
    engine.dispose()


def test_a_study_of_the_old_kind_survives_the_migration(database_url, settings, demo):
    """A study made before designs (its styles, a random design, participants invited and
    not, rated and shown-but-unrated trials): after the upgrade its trials, ratings and
    participants are all there, as responses to its usefulness item; the downgrade puts the
    ratings back."""
    with TestClient(create_app(settings)) as c:
        assert c.get("/v1/studies/none").status_code == 404  # the app has started: migrated
    db.downgrade(database_url, "4b7d2e9f1c60")  # before designs
    engine = db.make_engine(database_url)
    now = datetime.now(UTC)
    with engine.begin() as conn:
        conn.execute(sa.text(
            "INSERT INTO studies (id, name, description, agent, states, design, styles, "
            "created_at, updated_at) VALUES (1, 'old', 'd', :agent, :states, 'fixed', "
            ":styles, :now, :now)"), {"agent": NAV, "states": '["room 0", "room 1"]',
                                      "styles": '["q_value", "probability"]', "now": now})
        conn.execute(sa.text(
            "INSERT INTO study_participants (study_id, participant, token_sha256, created_at,"
            " updated_at) VALUES (1, 'p1', :sha, :now, :now)"), {"sha": "a" * 64, "now": now})
        for id_, who, number, state, style, rating in ((1, "p1", 1, "room 0", "q_value", 4),
                                                       (2, "p1", 2, "room 1", "probability", 2),
                                                       (3, "lab", 1, "room 0", "q_value", None)):
            conn.execute(sa.text(
                "INSERT INTO ratings (id, study_id, participant, source, agent, version, state,"
                " chosen_action, style, method, explanation, rating, rated_at, number, "
                "created_at, updated_at) VALUES (:id, 1, :who, 'study', :agent, 1, :state, "
                "'right', :style, 'introspection', 'e', :rating, :at, :number, :now, :now)"),
                {"id": id_, "who": who, "agent": NAV, "state": state, "style": style,
                 "rating": rating, "at": now if rating else None, "number": number,
                 "now": now})
    db.upgrade(database_url)
    with TestClient(create_app(settings)) as c:
        got = c.get("/v1/studies/old").json()
        assert got["states"] == ["room 0", "room 1"] and got["design"] == "fixed"
        assert [x["name"] for x in got["conditions"]] == ["q_value", "probability"]
        assert got["description"] == "d" and got["locked"] and got["version"] == 1
        rows = c.get("/v1/studies/old/export").json()["data"]
        assert [(r["participant"], r["trial"], r["condition"], r["item"], r["response"])
                for r in rows] == [("p1", 1, "q_value", "usefulness", "4"),
                                   ("p1", 2, "probability", "usefulness", "2")]
        legacy = c.get("/v1/studies/old/ratings").json()["data"]
        assert [(r["id"], r["rating"]) for r in legacy] == [(1, 4), (2, 2)]
        s = c.get("/v1/studies/old/summary").json()
        assert s["count"] == 2 and [x["mean"] for x in s["styles"]] == [4.0, 2.0]
        # The unrated trial is shown again to its participant, and can be answered.
        t = c.post("/v1/studies/old/trials", json={"participant": "lab"}).json()
        assert t["trial"] == 3
        assert c.post("/v1/studies/old/trials/3/rating",
                      json={"participant": "lab", "rating": 5}).status_code == 204
    db.downgrade(database_url, "4b7d2e9f1c60")
    with engine.connect() as conn:
        back = conn.execute(sa.text("SELECT id, rating FROM ratings ORDER BY id")).all()
        assert [tuple(r) for r in back] == [(1, 4), (2, 2), (3, 5)]
        assert conn.execute(sa.text("SELECT styles FROM studies")).scalar() in (
            '["q_value", "probability"]', ["q_value", "probability"])
        # p1, and `lab`, whom the owner named for their trial after the upgrade.
        assert conn.execute(sa.text("SELECT count(*) FROM study_participants")).scalar() == 2
    db.upgrade(database_url)
    engine.dispose()
