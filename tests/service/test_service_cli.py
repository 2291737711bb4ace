import json

from typer.testing import CliRunner

from service import db
from service.cli import app as cli
from service.settings import get_settings


def run(monkeypatch, url, *args):
    monkeypatch.setenv("XRL_DATABASE_URL", url)
    get_settings.cache_clear()
    try:
        return CliRunner().invoke(cli, list(args))
    finally:
        get_settings.cache_clear()


def test_db_upgrade_train_and_register(monkeypatch, tmp_path):
    url = f"sqlite:///{tmp_path / 'cli.db'}"
    r = run(monkeypatch, url, "register", "navigation")
    assert r.exit_code != 0 and "xrl db upgrade" in str(r.exception)
    r = run(monkeypatch, url, "db", "upgrade")
    assert r.exit_code == 0, r.output
    assert db.head_revision(url) in r.output
    r = run(monkeypatch, url, "db", "current")
    assert r.output.count(db.head_revision(url)) == 2
    out = tmp_path / "agent.json"
    r = run(monkeypatch, url, "train", "navigation", "--sigma", "0.1", "--episodes", "50",
            "--out", str(out))
    assert r.exit_code == 0, r.output
    tables = json.loads(out.read_text())
    assert tables["sigma"] == 0.1 and len(tables["q_table"]) == 7
    r = run(monkeypatch, url, "register", "navigation", "--name", "nav-cli", "--tables", str(out))
    assert r.exit_code == 0 and "registered nav-cli version 1" in r.output, r.output
    r = run(monkeypatch, url, "register", "navigation", "--name", "nav-cli", "--episodes", "20")
    assert "registered nav-cli version 2" in r.output

    from fastapi.testclient import TestClient

    from service.app import create_app
    from service.settings import Settings

    with TestClient(create_app(Settings(database_url=url))) as c:
        agent = c.get("/v1/agents/nav-cli").json()
        assert agent["sigma"] == 0.1 and agent["aliases"] == {"latest": 2, "production": 2}
        v1 = c.post("/explain", json={"agent": "nav-cli", "version": 1, "state": 0}).json()
        q = [a["q_value"] for a in v1["actions"]]
        assert q == [round(x, 6) for x in tables["q_table"][0]]


def test_export_openapi(monkeypatch, tmp_path):
    out = tmp_path / "spec.json"
    r = run(monkeypatch, "sqlite://", "export-openapi", "--out", str(out))
    assert r.exit_code == 0
    assert "/explain" in json.loads(out.read_text())["paths"]


def test_serve_refuses_a_database_that_is_behind(monkeypatch, tmp_path):
    r = run(monkeypatch, f"sqlite:///{tmp_path / 'old.db'}", "serve", "--port", "1")
    assert r.exit_code == 1
    assert "not starting" in r.output and "xrl db upgrade" in r.output
