import pytest
from fastapi.testclient import TestClient
from sqlalchemy import inspect

from service import db
from service.app import create_app
from service.settings import Settings


def test_migrations_build_the_schema_on_a_fresh_database(database_url):
    engine = db.make_engine(database_url)
    assert db.current_revision(engine) == db.head_revision(database_url)
    tables = set(inspect(engine).get_table_names())
    assert {"agents", "versions", "artifacts", "aliases", "episodes"} <= tables
    uniques = {tuple(u["column_names"]) for u in inspect(engine).get_unique_constraints("episodes")}
    assert ("agent_id", "episode_id") in uniques
    db.downgrade(database_url, "base")
    assert "agents" not in set(inspect(engine).get_table_names())
    db.upgrade(database_url)
    assert db.current_revision(engine) == db.head_revision(database_url)
    engine.dispose()


def test_sqlite_runs_in_wal_mode(tmp_path):
    url = f"sqlite:///{tmp_path / 'wal.db'}"  # SQLite whatever XRL_TEST_DATABASE_URL says
    db.upgrade(url)
    engine = db.make_engine(url)
    with engine.connect() as conn:
        assert conn.exec_driver_sql("PRAGMA journal_mode").scalar() == "wal"
    engine.dispose()


def test_refuses_to_start_on_a_database_that_is_behind(tmp_path):
    settings = Settings(database_url=f"sqlite:///{tmp_path / 'empty.db'}")
    app = create_app(settings)
    with pytest.raises(db.DatabaseBehind, match="xrl db upgrade"), TestClient(app):
        pass


def test_auto_migrate_upgrades_on_start(tmp_path):
    settings = Settings(database_url=f"sqlite:///{tmp_path / 'new' / 'xrl.db'}",
                        auto_migrate=True)
    with TestClient(create_app(settings)) as c:
        assert c.get("/readyz").json()["status"] == "ready"


def test_readyz_and_healthz(client, database_url, app):
    assert client.get("/healthz").json() == {"status": "alive"}
    r = client.get("/readyz")
    assert r.status_code == 200
    assert r.json() == {"status": "ready", "revision": db.head_revision(database_url)}
    db.downgrade(database_url, "base")  # the database falls behind while the service runs
    r = client.get("/readyz")
    assert r.status_code == 503
    assert "xrl db upgrade" in r.json()["detail"]
    db.upgrade(database_url)


def test_readyz_when_the_database_is_unreachable(tmp_path):
    settings = Settings(database_url=f"sqlite:///{tmp_path / 'x.db'}", auto_migrate=True)
    app = create_app(settings)
    with TestClient(app) as c:
        app.state.engine = db.make_engine(f"sqlite:///{tmp_path / 'missing' / 'dir' / 'x.db'}")
        (tmp_path / "missing" / "dir").rmdir()
        r = c.get("/readyz")
    assert r.status_code == 503
    assert "unreachable" in r.json()["detail"]


def test_a_lost_database_gives_503_then_recovers(tmp_path, nav_tables):
    import shutil

    from service.demo import register_navigation

    folder = tmp_path / "volume"
    url = f"sqlite:///{folder / 'xrl.db'}"
    db.upgrade(url)
    app = create_app(Settings(database_url=url))
    with TestClient(app) as c:
        with app.state.sessions() as s:
            register_navigation(s, "nav", 0.0, tables=nav_tables["navigation-deterministic"])
        body = {"agent": "nav", "state": 0}
        assert c.post("/explain", json=body).status_code == 200
        shutil.move(folder, tmp_path / "elsewhere")  # the volume goes away
        for r in (c.post("/explain", json=body), c.get("/v1/agents"),
                  c.post("/v1/agents/nav/episodes", json={
                      "episode_id": "e", "success": True, "steps": []})):
            assert r.status_code == 503, r.text
            assert r.json()["detail"] == "the database is unavailable; retry shortly"
            assert r.headers["retry-after"] == "5"
        shutil.move(tmp_path / "elsewhere", folder)
        assert c.post("/explain", json=body).status_code == 200
        assert c.get("/v1/agents").json()["count"] == 1
