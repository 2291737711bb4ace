import pytest
from fastapi.testclient import TestClient
from service_helpers import tabular_agent
from typer.testing import CliRunner

from service.app import create_app
from service.cli import app as cli


@pytest.fixture
def keyed(settings):
    with TestClient(create_app(settings.model_copy(update={"api_keys": "k1, k2"}))) as c:
        yield c


def test_writes_need_a_key(keyed):
    r = keyed.post("/v1/agents", json=tabular_agent())
    assert r.status_code == 401 and "Authorization: Bearer <key>" in r.json()["detail"]
    assert r.headers["www-authenticate"] == "Bearer"
    r = keyed.post("/v1/agents", json=tabular_agent(), headers={"Authorization": "Bearer k3"})
    assert r.status_code == 401 and r.json()["detail"] == "the API key is not valid"
    r = keyed.post("/v1/agents", json=tabular_agent(), headers={"Authorization": "Basic k1"})
    assert r.status_code == 401
    r = keyed.post("/v1/agents", json=tabular_agent(), headers={"Authorization": "Bearer k2"})
    assert r.status_code == 201
    for method, path in [("delete", "/v1/agents/nav"), ("put", "/v1/agents/nav/aliases/x"),
                         ("post", "/v1/agents/nav/versions"), ("post", "/v1/agents/nav/episodes"),
                         ("delete", "/v1/agents/nav/aliases/x")]:
        assert keyed.request(method, path, json={}).status_code == 401, path
    # Reading and /explain stay open.
    assert keyed.get("/v1/agents").status_code == 200
    assert keyed.get("/v1/agents/nav").status_code == 200
    assert keyed.post("/explain", json={"agent": "nav", "state": 0}).status_code == 404


def test_reads_can_require_a_key(settings):
    s = settings.model_copy(update={"api_keys": "k1", "read_requires_key": True})
    with TestClient(create_app(s)) as c:
        assert c.get("/v1/agents").status_code == 401
        assert c.post("/explain", json={"agent": "nav", "state": 0}).status_code == 401
        ok = c.get("/v1/agents", headers={"Authorization": "Bearer k1"})
        assert ok.status_code == 200
        assert c.get("/healthz").status_code == 200


def test_local_mode_refuses_other_addresses(monkeypatch):
    monkeypatch.setenv("XRL_API_KEYS", "")
    from service.settings import get_settings

    get_settings.cache_clear()
    try:
        r = CliRunner().invoke(cli, ["serve", "--host", "0.0.0.0"])
    finally:
        get_settings.cache_clear()
    assert r.exit_code == 2
    assert "refusing to serve on 0.0.0.0 without API keys" in r.output


def test_local_mode_is_logged(settings, caplog):
    with caplog.at_level("WARNING", logger="xrl.service"), TestClient(create_app(settings)):
        pass
    assert "local mode" in caplog.text and "127.0.0.1" in caplog.text
