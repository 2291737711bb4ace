import numpy as np
from service_helpers import messages, tables, tabular_agent

EPISODE = {"episode_id": "run-1", "success": True,
           "steps": [{"state": "room 0", "action": "right"}, {"state": 2, "action": "left"},
                     {"state": "room 4", "action": "left"}]}


def memory(client, agent="nav", version=1):
    r = client.post("/explain", json={"agent": agent, "version": version, "state": 0,
                                      "methods": ["memory"]})
    assert r.status_code == 200, r.text
    return {a["action"]: a["probabilities"]["memory"] for a in r.json()["actions"]}


def setup_agent(client, nav_tables, **version):
    client.post("/v1/agents", json=tabular_agent())
    t = {k: v for k, v in nav_tables["navigation-deterministic"].items()}
    r = client.post("/v1/agents/nav/versions", json=tables(t, **version))
    assert r.status_code == 201
    return t


def test_an_episode_updates_memory_counts_once(client, nav_tables):
    t = setup_agent(client, nav_tables)
    before = memory(client)
    assert before["right"]["evidence"] == t["t_total"][0, 1]
    r = client.post("/v1/agents/nav/episodes", json=EPISODE)
    assert r.status_code == 200, r.text
    assert r.json() == {"data": [{"episode_id": "run-1", "status": "recorded", "version": 1}],
                        "recorded": 1, "already_recorded": 0}
    after = memory(client)  # /explain sees the fresh counts at once
    assert after["right"]["evidence"] == before["right"]["evidence"] + 1
    assert after["right"]["p"] == round((t["t_success"][0, 1] + 1) / (t["t_total"][0, 1] + 1), 6)
    assert after["left"] == before["left"]
    # A robot retrying: same episode_id, nothing changes.
    for _ in range(3):
        r = client.post("/v1/agents/nav/episodes", json=EPISODE)
        assert r.status_code == 200
        assert r.json()["data"][0]["status"] == "already recorded"
        assert r.json()["recorded"] == 0 and r.json()["already_recorded"] == 1
    assert memory(client) == after
    listing = client.get("/v1/agents/nav/episodes").json()
    assert listing["count"] == 1 and listing["data"][0]["n_steps"] == 3


def test_a_failed_episode_adds_tries_but_not_successes(client, nav_tables):
    t = setup_agent(client, nav_tables)
    ep = {"episode_id": "fail-1", "success": False,
          "steps": [{"state": 0, "action": "stay"}, {"state": 0, "action": "stay"}]}
    client.post("/v1/agents/nav/episodes", json=ep)
    stay = memory(client)["stay"]
    assert stay["evidence"] == t["t_total"][0, 2] + 2
    assert stay["p"] == round(t["t_success"][0, 2] / (t["t_total"][0, 2] + 2), 6)


def test_many_episodes_at_once_and_duplicates_inside_a_call(client, nav_tables):
    t = setup_agent(client, nav_tables)
    eps = [{"episode_id": f"e{i}", "success": True,
            "steps": [{"state": 0, "action": "left"}]} for i in range(5)]
    eps.append(eps[0])
    r = client.post("/v1/agents/nav/episodes", json={"episodes": eps})
    assert r.status_code == 200, r.text
    assert r.json()["recorded"] == 5 and r.json()["already_recorded"] == 1
    assert memory(client)["left"]["evidence"] == t["t_total"][0, 0] + 5


def test_same_id_with_other_content_is_a_conflict(client, nav_tables):
    setup_agent(client, nav_tables)
    client.post("/v1/agents/nav/episodes", json=EPISODE)
    r = client.post("/v1/agents/nav/episodes", json={**EPISODE, "success": False})
    assert r.status_code == 409 and "different steps or outcome" in r.json()["detail"]


def memory_stamp(app, agent="nav"):
    from sqlalchemy import select

    from service.models import Agent

    with app.state.sessions() as s:
        return s.scalars(select(Agent.memory_stamp).where(Agent.name == agent)).one()


def test_a_bad_episode_records_nothing(client, nav_tables, app):
    setup_agent(client, nav_tables)
    before, stamp = memory(client), memory_stamp(app)
    good = {"episode_id": "ok", "success": True, "steps": [{"state": 0, "action": "left"}]}
    for bad, field, words in [
        ({"state": 0, "action": "jump"}, "episodes.1.steps.0.action", "unknown action 'jump'"),
        ({"state": 9, "action": "left"}, "episodes.1.steps.0.state", "out of range"),
        ({"state": "kitchen", "action": "left"}, "episodes.1.steps.0.state", "room 0"),
    ]:
        r = client.post("/v1/agents/nav/episodes", json={"episodes": [
            good, {"episode_id": "bad", "success": True, "steps": [bad]}]})
        assert r.status_code == 422, r.text
        assert field in messages(r) and words in messages(r)
    r = client.post("/v1/agents/nav/episodes", json={**EPISODE, "version": 5})
    assert r.status_code == 422 and "no version 5" in messages(r)
    r = client.post("/v1/agents/nav/episodes", json={"episodes": []})
    assert r.status_code == 422
    assert client.get("/v1/agents/nav/episodes").json()["count"] == 0
    assert memory(client) == before
    assert memory_stamp(app) == stamp  # the write lock's bump was rolled back too
    assert client.post("/v1/agents/ghost/episodes", json=EPISODE).status_code == 404


def test_episodes_count_into_production_and_can_start_memory(client, nav_tables):
    """Default: the version `production` points at; a version without counts gets them."""
    setup_agent(client, nav_tables)
    q = nav_tables["navigation-deterministic"]["q_table"]
    client.post("/v1/agents/nav/versions", json={"q_table": q.tolist(), "aliases": ["production"]})
    r = client.post("/explain", json={"agent": "nav", "state": 0, "methods": ["memory"]})
    assert r.status_code == 422 and "no memory counts" in messages(r)
    r = client.post("/v1/agents/nav/episodes", json=EPISODE)
    assert r.json()["data"][0]["version"] == 2
    mem = memory(client, version=2)
    assert mem["right"] == {"p": 1.0, "low": mem["right"]["low"], "high": 1.0, "evidence": 1}
    assert mem["left"]["evidence"] == 0
    # Version 1's own counts did not move.
    v1 = memory(client, version=1)
    assert v1["right"]["evidence"] == nav_tables["navigation-deterministic"]["t_total"][0, 1]
    # An explicit version wins.
    r = client.post("/v1/agents/nav/episodes", json={**EPISODE, "episode_id": "x", "version": 1})
    assert r.json()["data"][0]["version"] == 1
    assert memory(client, version=1)["right"]["evidence"] == v1["right"]["evidence"] + 1


def test_episodes_of_box_agents_are_refused(client):
    client.post("/v1/agents", json={
        "name": "img", "goal": "g", "actions": [{"id": "a", "phrase": "act"}],
        "observation": {"type": "box", "shape": [2], "dtype": "float32"}, "r_t": 1, "gamma": 0.9})
    r = client.post("/v1/agents/img/episodes", json=EPISODE)
    assert r.status_code == 422 and "discrete states only" in messages(r)


def test_memory_counts_stay_integers(client, nav_tables, app):
    setup_agent(client, nav_tables)
    client.post("/v1/agents/nav/episodes", json=EPISODE)
    from sqlalchemy import select

    from service.models import Artifact
    from service.registry.artifacts import npy_to_array

    with app.state.sessions() as s:
        art = s.scalars(select(Artifact).where(Artifact.kind == "t_total")).one()
        arr = npy_to_array(art.data, art.sha256, "t_total")
    assert arr.dtype == np.int64 and arr[0, 1] == nav_tables["navigation-deterministic"][
        "t_total"][0, 1] + 1


def test_concurrent_uploads_count_every_episode_once(client, nav_tables, settings):
    """Robots retrying at the same time, through two apps (workers): no lost or double count."""
    from concurrent.futures import ThreadPoolExecutor

    from fastapi.testclient import TestClient

    from service.app import create_app

    t = setup_agent(client, nav_tables)
    before = memory(client)["left"]["evidence"]
    ids = [f"c{i}" for i in range(12)]
    with TestClient(create_app(settings)) as other:
        clients = [client, other]

        def send(k):
            eid = ids[k % len(ids)]  # every id is sent three times
            r = clients[k % 2].post("/v1/agents/nav/episodes", json={
                "episode_id": eid, "success": True, "steps": [{"state": 0, "action": "left"}]})
            return r.status_code, r.json()["data"][0]["status"]

        with ThreadPoolExecutor(max_workers=6) as pool:
            results = list(pool.map(send, range(36)))
    assert all(code == 200 for code, _ in results)
    assert sum(status == "recorded" for _, status in results) == len(ids)
    assert memory(client)["left"]["evidence"] == before + len(ids)
    assert client.get("/v1/agents/nav/episodes").json()["count"] == len(ids)
    assert t["t_total"][0, 0] == before


def stored_episodes(app):
    from sqlalchemy import select

    from service.models import Episode

    with app.state.sessions() as s:
        return {e.episode_id: e for e in s.scalars(select(Episode))}


def test_a_batch_mixing_new_retried_labelled_and_duplicate_episodes(client, nav_tables, app):
    """One call: a retry, labels and ids, a duplicate inside the call, two versions, no steps."""
    import hashlib
    import json

    t = setup_agent(client, nav_tables)
    q = nav_tables["navigation-deterministic"]["q_table"]
    client.post("/v1/agents/nav/versions", json={"q_table": q.tolist(), "aliases": ["production"]})
    r = client.post("/v1/agents/nav/episodes", json={**EPISODE, "version": 1})
    assert r.json()["data"][0] == {"episode_id": "run-1", "status": "recorded", "version": 1}
    mixed = {"episode_id": "mixed", "success": False,
             "steps": [{"state": "room 6", "action": "stay"}, {"state": 0, "action": "right"},
                       {"state": 0.0, "action": "right"}]}
    eps = [EPISODE,  # a retry: counted into version 1 before, whatever the default is now
           mixed,
           {"episode_id": "v1", "success": True, "version": 1,
            "steps": [{"state": 0, "action": "left"}]},
           mixed,  # sent twice in one call
           {"episode_id": "empty", "success": True, "steps": []}]
    r = client.post("/v1/agents/nav/episodes", json={"episodes": eps})
    assert r.status_code == 200, r.text
    assert r.json() == {"data": [
        {"episode_id": "run-1", "status": "already recorded", "version": 1},
        {"episode_id": "mixed", "status": "recorded", "version": 2},
        {"episode_id": "v1", "status": "recorded", "version": 1},
        {"episode_id": "mixed", "status": "already recorded", "version": 2},
        {"episode_id": "empty", "status": "recorded", "version": 2},
    ], "recorded": 3, "already_recorded": 2}
    # Version 2 had no counts: made from its episodes alone; version 1's grew by "v1" only.
    v2 = memory(client, version=2)
    assert v2["right"] == {"p": 0.0, "low": 0.0, "high": v2["right"]["high"], "evidence": 2}
    assert v2["left"]["evidence"] == 0 and v2["stay"]["evidence"] == 0
    v1 = memory(client, version=1)
    assert v1["left"]["evidence"] == t["t_total"][0, 0] + 1
    assert v1["right"]["evidence"] == t["t_total"][0, 1] + 1  # run-1's step in room 0
    # Stored as before: pairs read back as lists, digests as json.dumps([pairs, success]) made
    # them (so retries of episodes recorded by earlier versions still match).
    stored = stored_episodes(app)
    assert stored["mixed"].pairs == [[6, 2], [0, 1], [0, 1]] and stored["mixed"].n_steps == 3
    assert stored["empty"].pairs == [] and stored["empty"].n_steps == 0
    for eid, pairs, success in [("run-1", [[0, 1], [2, 0], [4, 0]], True),
                                ("mixed", [[6, 2], [0, 1], [0, 1]], False),
                                ("v1", [[0, 0]], True), ("empty", [], True)]:
        digest = hashlib.sha256(json.dumps([pairs, success]).encode()).hexdigest()
        assert stored[eid].pairs == pairs and stored[eid].content_sha256 == digest, eid
    assert client.get("/v1/agents/nav/episodes").json()["count"] == 4


def test_a_conflict_or_bad_version_anywhere_in_a_batch_records_nothing(client, nav_tables, app):
    setup_agent(client, nav_tables)
    client.post("/v1/agents/nav/episodes", json=EPISODE)
    before = memory(client)
    new = {"episode_id": "new", "success": True, "steps": [{"state": 0, "action": "left"}]}
    for batch, code, words in [
        ([new, {**EPISODE, "success": False}], 409, "different steps or outcome"),
        ([new, {**new, "success": False}], 409, "different steps or outcome"),  # inside the call
        # The first failing episode decides, in order: a bad version before a conflict...
        ([{**new, "version": 3}, {**EPISODE, "success": False}], 422, "no version 3"),
        # ...and a bad step anywhere before either (every step is checked first).
        ([{**new, "version": 3}, {"episode_id": "x", "success": True,
                                  "steps": [{"state": 0, "action": "fly"}]}], 422,
         "unknown action 'fly'"),
    ]:
        r = client.post("/v1/agents/nav/episodes", json={"episodes": batch})
        assert r.status_code == code and words in messages(r), r.text
    # A retry naming a version that does not exist is still only a retry.
    r = client.post("/v1/agents/nav/episodes", json={**EPISODE, "version": 9})
    assert r.status_code == 200 and r.json()["data"][0]["status"] == "already recorded"
    assert set(stored_episodes(app)) == {"run-1"}
    assert memory(client) == before


def test_bad_steps_are_found_where_they_are(client, nav_tables):
    setup_agent(client, nav_tables)
    good = {"episode_id": "ok", "success": True,
            "steps": [{"state": "room 1", "action": "left"}, {"state": 3, "action": "right"}]}
    for step, words in [({"state": 2**70, "action": "left"}, "out of range"),
                        ({"state": -1, "action": "left"}, "out of range"),
                        ({"state": 7, "action": "left"}, "out of range"),
                        ({"state": "3", "action": "left"}, "room 0"),
                        ({"state": 1, "action": "Left"}, "unknown action 'Left'")]:
        bad = {"episode_id": "bad", "success": True, "steps": [*good["steps"], step]}
        r = client.post("/v1/agents/nav/episodes", json={"episodes": [good, good, bad]})
        assert r.status_code == 422, r.text
        field = "action" if "action" in words else "state"
        assert f"episodes.2.steps.2.{field}" in messages(r) and words in messages(r), r.text
    assert client.get("/v1/agents/nav/episodes").json()["count"] == 0


def test_a_bad_body_is_reported_against_the_shape_it_was_sent_in(client, nav_tables):
    setup_agent(client, nav_tables)

    def messages(body):
        r = client.post("/v1/agents/nav/episodes", json=body)
        assert r.status_code == 422, r.text
        return [d["msg"] for d in r.json()["detail"]]

    # One episode: only its own fields, not "episodes: Field required" from the other shape.
    assert messages(EPISODE | {"success": "yes"}) == [
        "success: Input should be a valid boolean"]
    assert messages({"episode_id": "x"}) == ["steps: Field required", "success: Field required"]
    # A batch: the place of the episode in it.
    bad = EPISODE | {"steps": [{"state": 0, "action": 3}]}
    assert messages({"episodes": [EPISODE, bad]}) == [
        "episodes.1.steps.0.action: Input should be a valid string"]
    assert messages({"episodes": []})[0].startswith("episodes: List should have at least 1")
    assert client.get("/v1/agents/nav/episodes").json()["count"] == 0
