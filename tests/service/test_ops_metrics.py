"""/metrics in Prometheus format, request ids, and JSON logs."""

from __future__ import annotations

import json
import logging

from prometheus_client.parser import text_string_to_metric_families

from service.runtime.observability import JsonFormatter, request_id


def samples(client) -> dict[tuple[str, tuple], float]:
    r = client.get("/metrics")
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("text/plain")
    out = {}
    for family in text_string_to_metric_families(r.text):
        for s in family.samples:
            out[(s.name, tuple(sorted(s.labels.items())))] = s.value
    return out


def value(snapshot, name, **labels) -> float:
    return snapshot.get((name, tuple(sorted(labels.items()))), 0.0)


def test_metrics_count_requests_explanations_cache_and_episodes(client, demo):
    before = samples(client)
    body = {"agent": "navigation-deterministic", "state": "room 0"}
    for _ in range(3):
        assert client.post("/explain", json=body).status_code == 200
    assert client.post("/explain", json={**body, "agent": "nobody"}).status_code == 404
    episode = {"episode_id": "m-1", "success": True,
               "steps": [{"state": 0, "action": "right"}, {"state": 2, "action": "left"}]}
    for _ in range(2):
        assert client.post("/v1/agents/navigation-deterministic/episodes",
                           json=episode).status_code == 200
    after = samples(client)

    def delta(name, **labels):
        return value(after, name, **labels) - value(before, name, **labels)

    assert delta("xrl_http_requests_total", method="POST", route="/explain", status="200") == 3
    assert delta("xrl_http_requests_total", method="POST", route="/explain", status="404") == 1
    assert delta("xrl_http_request_duration_seconds_count", method="POST", route="/explain") == 4
    assert delta("xrl_explain_duration_seconds_count", method="introspection") == 3
    hits, misses = delta("xrl_agent_cache_total", result="hit"), \
        delta("xrl_agent_cache_total", result="miss")
    assert hits + misses >= 3 and hits >= 1
    # The same question three times: made once, then answered from the answer cache.
    assert delta("xrl_explain_answer_cache_total", result="miss") == 1
    assert delta("xrl_explain_answer_cache_total", result="hit") == 2
    assert delta("xrl_episodes_ingested_total", status="recorded") == 1
    assert delta("xrl_episodes_ingested_total", status="already recorded") == 1


def test_every_response_carries_a_request_id(client):
    a = client.get("/healthz").headers["x-request-id"]
    b = client.get("/healthz").headers["x-request-id"]
    assert a and b and a != b
    # A caller's own id is kept, so it can follow the request through both sides' logs...
    assert client.get("/healthz", headers={"X-Request-ID": "robot-7.req-42"}
                      ).headers["x-request-id"] == "robot-7.req-42"
    # ...unless it is not a sane token.
    odd = client.get("/healthz", headers={"X-Request-ID": "<script>"}).headers["x-request-id"]
    assert odd != "<script>" and len(odd) == 32
    assert client.get("/no/such/path").headers["x-request-id"]


def test_access_log_is_json_with_the_request_id(client, caplog):
    with caplog.at_level(logging.INFO, logger="xrl.access"):
        r = client.get("/healthz", headers={"X-Request-ID": "trace-me"})
    records = [rec for rec in caplog.records if rec.name == "xrl.access"]
    assert records and r.headers["x-request-id"] == "trace-me"
    line = json.loads(JsonFormatter().format(records[-1]))
    assert line["request_id"] == "trace-me"
    assert line["msg"] == "request" and line["status"] == 200 and line["route"] == "/healthz"
    assert line["duration_ms"] >= 0 and line["level"] == "info"


def test_json_formatter_uses_the_current_request_id():
    token = request_id.set("abc123")
    try:
        record = logging.LogRecord("xrl.service", logging.WARNING, __file__, 1,
                                   "cache %s", ("stale",), None)
        line = json.loads(JsonFormatter().format(record))
    finally:
        request_id.reset(token)
    assert line == {**line, "msg": "cache stale", "level": "warning", "request_id": "abc123",
                    "logger": "xrl.service"}
