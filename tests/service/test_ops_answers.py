"""The answer cache of /explain: least recently used out, never hiding a change."""

from __future__ import annotations

from fastapi.testclient import TestClient

from service.app import create_app
from service.explain.cache import AnswerCache


def test_least_recently_used_answers_go_first():
    cache = AnswerCache(size=2)
    cache.put(("a",), b"1")
    cache.put(("b",), b"2")
    assert cache.get(("a",)) == b"1"  # now b is the least recently used
    cache.put(("c",), b"3")
    assert cache.get(("b",)) is None and cache.get(("a",)) == b"1" and cache.get(("c",)) == b"3"
    off = AnswerCache(size=0)
    off.put(("a",), b"1")
    assert off.get(("a",)) is None


def test_an_episode_changes_the_next_answer(client, demo):
    body = {"agent": "navigation-deterministic", "state": "room 0", "methods": ["memory"]}
    before = client.post("/explain", json=body).json()
    assert client.post("/explain", json=body).json() == before  # the cached answer
    episode = {"episode_id": "answers-1", "success": True,
               "steps": [{"state": 0, "action": a} for a in ("left", "right", "stay")]}
    assert client.post("/v1/agents/navigation-deterministic/episodes",
                       json=episode).status_code == 200
    after = client.post("/explain", json=body).json()
    for old, new in zip(before["actions"], after["actions"], strict=True):
        assert new["probabilities"]["memory"]["evidence"] == \
            old["probabilities"]["memory"]["evidence"] + 1


def test_the_cache_can_be_turned_off(settings, demo):
    app = create_app(settings.model_copy(update={"explain_cache_size": 0}))
    with TestClient(app) as client:
        body = {"agent": "navigation-deterministic", "state": 0}
        first = client.post("/explain", json=body)
        assert client.post("/explain", json=body).json() == first.json()
        assert len(app.state.answers._answers) == 0
