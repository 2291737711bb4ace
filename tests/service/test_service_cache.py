from fastapi.testclient import TestClient
from service_helpers import tables, tabular_agent

from service.app import create_app


def q_of(out, action):
    return next(a["q_value"] for a in out["actions"] if a["action"] == action)


def test_explain_reads_artifacts_once(client, app, demo):
    body = {"agent": "navigation-deterministic", "state": 0}
    client.post("/explain", json=body)
    loads = app.state.cache.loads
    for _ in range(20):
        assert client.post("/explain", json=body).status_code == 200
        client.post("/explain/batch", json={**{"agent": body["agent"]}, "states": [0, 1]})
    assert app.state.cache.loads == loads == 1


def test_other_workers_changes_are_seen(settings, nav_tables):
    """Two apps on one database stand for two worker processes, each with its own cache."""
    t = nav_tables["navigation-deterministic"]
    with TestClient(create_app(settings)) as a, TestClient(create_app(settings)) as b:
        b.post("/v1/agents", json=tabular_agent())
        b.post("/v1/agents/nav/versions", json=tables(t, aliases=["production"]))
        first = a.post("/explain", json={"agent": "nav", "state": 0}).json()
        assert first["version"] == 1
        flipped = t["q_table"].copy()
        flipped[0] = [0.1, 0.2, 0.9]
        r = b.post("/v1/agents/nav/versions", json={"q_table": flipped.tolist()})
        assert r.json()["number"] == 2
        # production still points at 1: same answer, though the stamp moved.
        assert a.post("/explain", json={"agent": "nav", "state": 0}).json()["version"] == 1
        assert a.post("/explain", json={"agent": "nav", "state": 0,
                                        "alias": "latest"}).json()["version"] == 2
        b.put("/v1/agents/nav/aliases/production", json={"version": 2})
        out = a.post("/explain", json={"agent": "nav", "state": 0}).json()
        assert out["version"] == 2 and out["chosen_action"] == "stay"
        assert q_of(out, "stay") == 0.9
        b.delete("/v1/agents/nav/aliases/production")  # back to latest, which is 2
        assert a.post("/explain", json={"agent": "nav", "state": 0}).json()["version"] == 2
        # Deleted and created again under the same name: a different agent.
        b.delete("/v1/agents/nav")
        assert a.post("/explain", json={"agent": "nav", "state": 0}).status_code == 404
        b.post("/v1/agents", json=tabular_agent())
        assert a.post("/explain", json={"agent": "nav", "state": 0}).status_code == 404
        b.post("/v1/agents/nav/versions", json={"q_table": flipped.tolist()})
        out = a.post("/explain", json={"agent": "nav", "state": 0}).json()
        assert out["version"] == 1 and out["chosen_action"] == "stay"


def test_episodes_refresh_memory_without_reloading_the_rest(settings, nav_tables):
    t = nav_tables["navigation-deterministic"]
    app_a = create_app(settings)
    with TestClient(app_a) as a, TestClient(create_app(settings)) as b:
        b.post("/v1/agents", json=tabular_agent())
        b.post("/v1/agents/nav/versions", json=tables(t))
        body = {"agent": "nav", "state": 0, "methods": ["memory"]}

        def evidence():
            out = a.post("/explain", json=body).json()
            return next(x for x in out["actions"] if x["action"] == "right")[
                "probabilities"]["memory"]["evidence"]

        before = evidence()
        loads = app_a.state.cache.loads
        b.post("/v1/agents/nav/episodes", json={
            "episode_id": "e1", "success": True, "steps": [{"state": 0, "action": "right"}]})
        assert evidence() == before + 1
        assert app_a.state.cache.loads == loads  # only the counts were read again
