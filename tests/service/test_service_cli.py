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
    assert r.exit_code == 1 and "xrl db upgrade" in r.output  # one line, no traceback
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


def test_a_wrong_setting_is_one_line_naming_its_variable(monkeypatch, tmp_path):
    monkeypatch.setenv("XRL_MAX_CONNECTIONS", "-5")
    monkeypatch.setenv("XRL_RATE_LIMIT_STORAGE", "foo://x")
    for args in (("serve", "--port", "1"), ("db", "current"), ("db", "expire-statements")):
        r = run(monkeypatch, f"sqlite:///{tmp_path / 'x.db'}", *args)
        assert r.exit_code == 2, r.output
        lines = r.output.strip().splitlines()
        assert "Traceback" not in r.output and len(lines) == 2, r.output
        assert any(line.startswith("XRL_MAX_CONNECTIONS: Input should be greater than or equal "
                                   "to 1 (got '-5')") for line in lines), lines
        assert any(line.startswith("XRL_RATE_LIMIT_STORAGE: Value error, unknown rate limit "
                                   "storage 'foo'; one of ") for line in lines), lines


def test_db_commands_print_one_line_when_the_database_is_unreachable(monkeypatch):
    url = "postgresql+psycopg://xrl:S3cretPW@127.0.0.1:1/xrl"
    for args in (("db", "current"), ("db", "upgrade"), ("db", "expire-statements"),
                 ("register", "navigation", "--episodes", "1")):
        r = run(monkeypatch, url, *args)
        assert r.exit_code == 1, r.output
        out = r.output.strip()
        assert "Traceback" not in out and "S3cretPW" not in out and "\n" not in out, out
        assert out.startswith("cannot reach the database postgresql+psycopg://xrl:***@"), out
        assert "check XRL_DATABASE_URL" in out


def test_a_url_of_no_known_database_is_one_line(monkeypatch):
    for args in (("db", "current"), ("serve", "--port", "1")):
        r = run(monkeypatch, "nosuchdb://xrl:S3cretPW@host/xrl", *args)
        assert r.exit_code == 1, r.output
        out = r.output.strip()
        assert "Traceback" not in out and "S3cretPW" not in out and "\n" not in out, out
        assert "cannot reach the database nosuchdb://xrl:***@host/xrl" in out, out
