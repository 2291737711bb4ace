"""Calibration (issue 15): statements recorded by /explain, resolved by the episodes robots
report, scored prequentially; the endpoint, the answers' calibration and hedge, and the two
proofs that it measures the right thing."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient
from service_helpers import tabular_agent

from service.app import create_app
from service.settings import Settings
from xrl_core.agents.policy import softmax_policy
from xrl_core.agents.sarsa import TabularModel
from xrl_core.envs.navigation import ACTIONS, GOAL, START, RoomNavigationEnv
from xrl_core.evaluation import exact_success, expected_calibration_error
from xrl_core.success.formulas import wilson_interval

NAV = "navigation-stochastic"


def explain(client: TestClient, **body: Any) -> dict[str, Any]:
    r = client.post("/explain", json=body)
    assert r.status_code == 200, r.text
    return r.json()


def report(client: TestClient, agent: str, episodes: list[dict[str, Any]]) -> dict[str, Any]:
    r = client.post(f"/v1/agents/{agent}/episodes", json={"episodes": episodes})
    assert r.status_code == 200, r.text
    return r.json()


def calibration(client: TestClient, agent: str, **params: Any) -> dict[str, Any]:
    r = client.get(f"/v1/agents/{agent}/calibration", params=params)
    assert r.status_code == 200, r.text
    return r.json()


def by_method(cal: dict[str, Any], source: str) -> dict[str, dict[str, Any]]:
    return {d["method"]: d for d in cal["data"] if d["source"] == source}


def test_a_statement_is_recorded_once_and_resolved_once(client, demo):
    a = explain(client, agent=NAV, state="room 0", chosen_action="right", episode_id="e1", step=0)
    explain(client, agent=NAV, state="room 0", chosen_action="right", episode_id="e1", step=0)
    cal = calibration(client, NAV)
    assert cal["statements"] == {"recorded": 1, "resolved": 0, "pending": 1, "unresolved": 0}
    assert by_method(cal, "statements") == {}
    ep = {"episode_id": "e1", "success": True,
          "steps": [{"state": 0, "action": "right"}, {"state": 2, "action": "left"}]}
    report(client, NAV, [ep])
    report(client, NAV, [ep])  # a retry changes nothing
    cal = calibration(client, NAV)
    assert cal["statements"] == {"recorded": 1, "resolved": 1, "pending": 0, "unresolved": 0}
    stated = by_method(cal, "statements")
    assert set(stated) == {"memory", "learning", "introspection"}
    p = a["actions"][1]["probabilities"]["introspection"]["p"]
    assert stated["introspection"]["n"] == 1
    assert stated["introspection"]["brier"] == pytest.approx((p - 1) ** 2, abs=1e-6)
    assert stated["introspection"]["bins"][0]["count"] == 1
    # Prequential: both steps scored by introspection and learning, memory where tried before.
    episodes = by_method(cal, "episodes")
    assert episodes["introspection"]["n"] == 2 and episodes["memory"]["n"] == 2
    only = calibration(client, NAV, method="learning", source="statements")
    assert [(d["method"], d["source"]) for d in only["data"]] == [("learning", "statements")]


def test_statements_expire_as_unresolved(tmp_path, database_url, nav_tables):
    from service.demo import register_navigation

    app = create_app(Settings(database_url=database_url, statement_ttl_s=1e-6))
    with TestClient(app) as client:
        with app.state.sessions() as session:
            register_navigation(session, NAV, 0.1, tables=nav_tables[NAV])
        explain(client, agent=NAV, state="room 0", episode_id="late", step=0)
        report(client, NAV, [{"episode_id": "late", "success": False,
                              "steps": [{"state": 0, "action": "right"}]}])
        cal = calibration(client, NAV)
        assert cal["statements"] == {"recorded": 1, "resolved": 0, "pending": 0,
                                     "unresolved": 1}
        assert by_method(cal, "statements") == {}


def test_a_batch_records_one_statement_per_state(client, demo):
    r = client.post("/explain/batch", json={"agent": NAV, "states": [0, 2, 4],
                                            "episode_id": "b1"})
    assert r.status_code == 200, r.text
    bad = client.post("/explain/batch", json={"agent": NAV, "states": [0, 2],
                                              "episode_id": "b2", "steps": [0]})
    assert bad.status_code == 422 and "steps" in bad.text
    assert calibration(client, NAV)["statements"]["recorded"] == 3


def register_wrong(client: TestClient) -> None:
    """A Q-table that promises 80% (introspection) everywhere; its P-table says 30%."""
    body = tabular_agent("wrong", n=2, default_method="best_calibrated", hedge_ece=0.2,
                         calibration_min_n=20)
    assert client.post("/v1/agents", json=body).status_code == 201
    q = 10 ** ((0.8 - 1) / 0.5)  # introspection P_s = 0.5 log10(Q / R_T) + 1 = 0.8
    version = {"q_table": [[q, q, q]] * 2, "p_table": [[0.3, 0.3, 0.3]] * 2}
    assert client.post("/v1/agents/wrong/versions", json=version).status_code == 201


def feed_wrong(client: TestClient) -> None:
    """40 statements about moving right from state 0; 30% of their episodes succeed."""
    for k in range(40):
        explain(client, agent="wrong", state=0, chosen_action="right", episode_id=f"w{k}")
    report(client, "wrong", [{"episode_id": f"w{k}", "success": k % 10 < 3,
                              "steps": [{"state": 0, "action": "right"}]} for k in range(40)])


def test_a_deliberately_wrong_agent_gets_an_ece_near_one_half_and_the_hedge(client):
    """Episodes succeed 30% of the time where introspection promises 80%; the P-table says
    30%, so best_calibrated picks the learning-based estimate."""
    register_wrong(client)
    first = explain(client, agent="wrong", state=0, chosen_action="right")
    assert first["method"] == "introspection" and "calibration" not in first
    feed_wrong(client)
    stated = by_method(calibration(client, "wrong"), "statements")
    assert stated["introspection"]["ece"] == pytest.approx(0.5, abs=1e-6)
    assert stated["introspection"]["bias"] == pytest.approx(0.5, abs=1e-6)
    assert stated["learning"]["ece"] == pytest.approx(0.0, abs=1e-6)
    assert stated["introspection"]["bins"] == [{
        "low": 0.8, "high": 0.9, "count": 40, "mean_p": pytest.approx(0.8),
        "observed": pytest.approx(0.3), "low_ci": pytest.approx(0.1806, abs=1e-3),
        "high_ci": pytest.approx(0.4543, abs=1e-3)}]
    # The lowest Brier score leads; introspection, asked for, is hedged.
    best = explain(client, agent="wrong", state=0, chosen_action="right")
    assert best["method"] == "learning"
    assert best["calibration"]["introspection"] == {"ece": pytest.approx(0.5), "n": 40,
                                                    "brier": pytest.approx(0.46),
                                                    "source": "statements"}
    assert "too optimistic" not in best["explanation"]
    hedged = explain(client, agent="wrong", state=0, chosen_action="right",
                     methods=["introspection"])
    assert hedged["explanation"] == (
        "I chose to move to the right because it has an 80% probability of reaching the "
        "table, though my estimates for this task have been too optimistic so far.")
    assert list(hedged["calibration"]) == ["introspection"]
    metrics = client.get("/metrics").text
    assert 'xrl_calibration_ece{agent="wrong",method="introspection",source="statements"' \
           ',version="1"} 0.5' in metrics
    assert "xrl_calibration_statements_total" in metrics
    png = client.get("/v1/agents/wrong/calibration.png")
    assert png.status_code == 200 and png.content.startswith(b"\x89PNG")


def test_a_batch_carries_the_calibration_and_hedge_of_explain(client):
    """Per state, a batch result's sentence is the single /explain's for the same question,
    hedged alike (state 1 was never tried: the calibration hedge is a second sentence), and
    the batch's calibration is the single answers'."""
    register_wrong(client)
    feed_wrong(client)
    states = [0, 1, 0, "room 1"]
    for methods in (["introspection"], ["learning", "introspection"], None):
        for style in ("probability", "q_value"):
            asked: dict[str, Any] = {"agent": "wrong", "style": style}
            if methods:
                asked["methods"] = methods
            r = client.post("/explain/batch", json={**asked, "states": states})
            assert r.status_code == 200, r.text
            batch = r.json()
            singles = [explain(client, **asked, state=s) for s in states]
            assert batch["method"] == singles[0]["method"]
            assert batch["calibration"] == singles[0]["calibration"]
            assert [x["explanation"] for x in batch["results"]] == [
                x["explanation"] for x in singles]
    hedged = client.post("/explain/batch", json={
        "agent": "wrong", "states": [0, 1], "chosen_actions": ["right", "right"],
        "methods": ["introspection"]}).json()
    assert set(hedged["calibration"]) == {"introspection"}
    assert hedged["results"][0]["explanation"].endswith(
        "table, though my estimates for this task have been too optimistic so far.")
    assert hedged["results"][1]["explanation"].endswith(
        "so this is only a guess. My estimates for this task have also been too optimistic "
        "so far.")
    plain = client.post("/explain/batch", json={"agent": "wrong", "states": [0]}).json()
    assert plain["method"] == "learning" and "too optimistic" not in str(plain)


@pytest.mark.slow
def test_the_service_measures_what_the_exact_truth_says(client, demo):
    """Simulated robots run the agent's own policy, each asks /explain once per episode (at a
    random step, with its episode id) and reports the outcome. Per method and bin, the mean
    exact probability of the statements lies in the binomial interval of the observed rate,
    and the service's ECE agrees with the offline ECE against the exact truth."""
    q = demo[NAV]["q_table"]
    env = RoomNavigationEnv(sigma=0.1, max_steps=100)
    model = TabularModel.from_gym(env.P, goal=GOAL, start=START)
    policy = softmax_policy(q, 0.25)
    truth = exact_success(model.transitions, model.goal, model.terminal, policy)
    rng = np.random.default_rng(7)
    stated: dict[str, list[float]] = {}
    true_p: list[float] = []
    n_episodes, per_report = 1200, 100
    for start in range(0, n_episodes, per_report):
        episodes = []
        for k in range(start, start + per_report):
            s, _ = env.reset(seed=int(rng.integers(2**31)))
            steps, done, ok = [], False, False
            while not done:
                a = int(rng.choice(3, p=policy[s]))
                steps.append((s, a))
                s, _, terminated, truncated, info = env.step(a)
                done, ok = terminated or truncated, bool(info["reached_goal"])
            t = int(rng.integers(len(steps)))
            st, at = steps[t]
            answer = explain(client, agent=NAV, state=st, chosen_action=ACTIONS[at],
                             episode_id=f"robot-{k}", step=t)
            chosen = next(x for x in answer["actions"] if x["action"] == ACTIONS[at])
            for m, v in chosen["probabilities"].items():
                stated.setdefault(m, []).append(v["p"])
            true_p.append(float(truth[st, at]))
            episodes.append({"episode_id": f"robot-{k}", "success": ok,
                             "steps": [{"state": x, "action": ACTIONS[y]} for x, y in steps]})
        report(client, NAV, episodes)
    cal = calibration(client, NAV, source="statements")
    assert cal["statements"]["resolved"] == n_episodes
    exact = np.array(true_p)
    for method, service in by_method(cal, "statements").items():
        p = np.array(stated[method])
        assert service["n"] == n_episodes
        which = np.clip((p * 10).astype(int), 0, 9)
        for b in service["bins"]:
            k = int(round(b["low"] * 10))
            assert b["count"] == int((which == k).sum())
            if b["count"] < 20:
                continue
            # 99.9% intervals: a dozen bins are checked, each must hold.
            lo, hi = wilson_interval(b["observed"] * b["count"], b["count"], 3.29)
            assert lo <= exact[which == k].mean() <= hi, (method, b)
        offline = expected_calibration_error(p, exact)
        assert service["ece"] == pytest.approx(offline, abs=0.04), (method, offline)


def test_statements_of_requests_waiting_together_share_one_commit(app, client, demo):
    import asyncio

    from service.explain.answer import explain as made
    from service.explain.questions import ask

    d, lv = app.state.cache.get(NAV, None, None)
    content = made(d, lv, ask(d, lv, [0], None, None, None, False))
    writer = app.state.calibration.writer
    before = writer.commits

    async def many() -> None:
        await asyncio.gather(*(app.state.calibration.record(d, lv, content, f"c{k}", [0])
                               for k in range(30)))

    asyncio.run(many())
    assert writer.commits - before <= 2  # the first alone, the 29 that waited together
    assert calibration(client, NAV)["statements"]["recorded"] == 30


def test_a_network_agent_is_calibrated_from_outcomes_only(client):
    """Box (e.g. image) agents have no memory counts: their episodes report outcomes only
    (`steps: []`), which resolve what /explain told them."""
    from xrl_core.agents.networks import MLP, weights_to_bytes

    client.post("/v1/agents", json={
        "name": "mlp", "goal": "sorting all the objects", "calibration_min_n": 5,
        "actions": [{"id": f"a{i}", "phrase": f"grab object {i}"} for i in range(2)],
        "observation": {"type": "box", "shape": [4], "dtype": "float32"},
        "r_t": 1.0, "gamma": 0.9})
    r = client.post("/v1/agents/mlp/versions/network",
                    data={"architecture": "mlp", "spec": '{"n_inputs": 4, "n_actions": 2, '
                          '"hidden": [8], "success_head": true}'},
                    files={"weights": ("w", weights_to_bytes(MLP(4, 2, hidden=[8],
                                                                 success_head=True)))})
    assert r.status_code == 201, r.text
    x = [0.1, -0.2, 0.3, 0.4]
    for k in range(6):
        explain(client, agent="mlp", state=x, episode_id=f"img-{k}", step=0)
    refused = client.post("/v1/agents/mlp/episodes", json={
        "episode_id": "img-0", "success": True, "steps": [{"state": 0, "action": "a0"}]})
    assert refused.status_code == 422 and "steps: []" in refused.text
    report(client, "mlp", [{"episode_id": f"img-{k}", "success": k < 3, "steps": []}
                           for k in range(6)])
    cal = calibration(client, "mlp")
    assert cal["statements"]["resolved"] == 6
    assert {m: d["n"] for m, d in by_method(cal, "statements").items()} == {
        "learning": 6, "introspection": 6}
    assert by_method(cal, "episodes") == {}
    assert set(explain(client, agent="mlp", state=x)["calibration"]) == {"learning",
                                                                        "introspection"}
