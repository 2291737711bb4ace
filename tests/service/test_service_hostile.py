"""Nothing a client can send gets a 500: odd numbers, sizes, types and names."""

import pytest
from service_helpers import tabular_agent

BIG = 10**30


@pytest.mark.parametrize(("method", "path", "kwargs"), [
    ("get", "/v1/agents", {"params": {"skip": BIG}}),
    ("get", "/v1/agents", {"params": {"limit": 0}}),
    ("get", "/v1/agents/navigation-deterministic/versions/99999999999999999999", {}),
    ("get", "/v1/agents/navigation-deterministic/versions/-1", {}),
    ("get", "/v1/agents/navigation-deterministic/episodes", {"params": {"skip": BIG}}),
    ("put", "/v1/agents/navigation-deterministic/aliases/" + "a" * 65, {"json": {"version": 1}}),
    ("put", "/v1/agents/navigation-deterministic/aliases/prod", {"json": {"version": BIG}}),
    ("put", "/v1/agents/navigation-deterministic/aliases/prod", {"json": {"version": "one"}}),
    ("post", "/explain", {"json": {"agent": "navigation-deterministic", "state": 0,
                                   "version": BIG}}),
    ("post", "/explain", {"json": {"agent": "navigation-deterministic", "state": True}}),
    ("post", "/explain", {"json": {"agent": "navigation-deterministic", "state": None}}),
    ("post", "/explain", {"json": {"agent": "navigation-deterministic", "state": {"x": 1}}}),
    ("post", "/explain", {"json": {"agent": "navigation-deterministic", "state": 0,
                                   "actions": []}}),
    ("post", "/explain", {"json": ["not", "an", "object"]}),
    ("post", "/explain", {"content": b"[" * 100_000, "headers": {"content-type":
                                                                  "application/json"}}),
    ("post", "/explain", {"content": b"\xff\xfe", "headers": {"content-type":
                                                             "application/json"}}),
    ("post", "/explain/batch", {"json": {"agent": "navigation-deterministic",
                                         "states": [[[0]]]}}),
    ("post", "/v1/agents", {"json": tabular_agent("x", min_evidence=BIG)}),
    ("post", "/v1/agents", {"json": tabular_agent("x", observation={"type": "box",
                                                                    "shape": [100000, 100000]})}),
    ("post", "/v1/agents", {"json": tabular_agent("x", observation={"type": "discrete",
                                                                    "n": BIG})}),
    ("post", "/v1/agents", {"json": tabular_agent("x", actions=[{"id": "a" * 65,
                                                                  "phrase": "p"}])}),
    ("post", "/v1/agents/navigation-deterministic/versions", {
        "content": '{"q_table": [' + ", ".join(["[1e400, 0, 0]"] * 7) + "]}",
        "headers": {"content-type": "application/json"}}),
    ("post", "/v1/agents/navigation-deterministic/versions", {"json": {"q_table": "table"}}),
    ("post", "/v1/agents/navigation-deterministic/versions", {
        "json": {"q_table": [[0.0] * 3] * 7, "t_total": [[BIG] * 3] * 7,
                 "t_success": [[0] * 3] * 7}}),
    ("post", "/v1/agents/navigation-deterministic/versions/network", {"data": {}}),
    ("post", "/v1/agents/navigation-deterministic/versions/network", {
        "content": b"--x\r\nbroken", "headers": {"content-type": "multipart/form-data; "
                                                                 "boundary=x"}}),
    ("post", "/v1/agents/navigation-deterministic/episodes", {"json": {
        "episode_id": "x" * 129, "success": True, "steps": []}}),
    ("post", "/v1/agents/navigation-deterministic/episodes", {"json": {
        "episode_id": "e", "success": "maybe", "steps": []}}),
    ("post", "/v1/agents/navigation-deterministic/episodes", {"json": {
        "episode_id": "e", "success": True, "steps": [{"state": BIG, "action": "left"}]}}),
    ("post", "/v1/agents/navigation-deterministic/episodes", {"json": {
        "episode_id": "e", "success": True, "version": BIG, "steps": []}}),
])
def test_bad_requests_get_a_4xx(client, demo, method, path, kwargs):
    r = client.request(method, path, **kwargs)
    assert 400 <= r.status_code < 500, (r.status_code, r.text[:300])
    assert r.json()["detail"]


def test_box_specs_that_torch_rejects(client):
    client.post("/v1/agents", json={
        "name": "box", "goal": "g", "actions": [{"id": "a", "phrase": "act"}],
        "observation": {"type": "box", "shape": [4], "dtype": "float32"}, "r_t": 1, "gamma": 0.9})
    for spec in ['{"n_inputs": 4, "n_actions": -1}', '{"n_inputs": 4, "n_actions": 1, '
                 '"hidden": "abc"}', '{"n_inputs": 4, "n_actions": 1, "hidden": [1e30]}',
                 '{"n_inputs": 4, "n_actions": 1, "hidden": [99999999999999999999]}', "[]"]:
        r = client.post("/v1/agents/box/versions/network",
                        data={"architecture": "mlp", "spec": spec},
                        files={"weights": ("w", b"\x00" * 16)})
        assert r.status_code == 422, (spec, r.text)
        assert "spec" in r.text
