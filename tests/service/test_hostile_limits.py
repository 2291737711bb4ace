"""Issue 12's findings about limits that could be walked around and what leaked: the key is
checked before the body, rate limits key on verified keys (else the address), failed keys are
throttled, no password or driver detail reaches a log, an error or /readyz, and the docs,
metrics and OpenAPI document need the read key when reading does."""

from __future__ import annotations

import logging
import secrets

import pytest
from fastapi.testclient import TestClient
from service_helpers import tabular_agent

from service.app import create_app

KEY = {"Authorization": "Bearer k1"}


@pytest.fixture
def keyed(settings):
    with TestClient(create_app(settings.model_copy(update={"api_keys": "k1"}))) as c:
        yield c


def test_a_write_without_a_key_is_refused_before_its_body_is_parsed(keyed):
    # Not JSON at all: parsed first, it would be a 422; checked first, it is a 401.
    r = keyed.post("/v1/agents", content=b"{" * 100_000,
                   headers={"content-type": "application/json"})
    assert r.status_code == 401, r.text
    r = keyed.post("/v1/agents/x/versions/network", content=b"--b\r\nbroken",
                   headers={"content-type": "multipart/form-data; boundary=b"})
    assert r.status_code == 401, r.text


def test_made_up_keys_are_limited_by_address(settings):
    app = create_app(settings.model_copy(update={"api_keys": "k1",
                                                 "rate_limit_per_minute": 60.0}))
    with TestClient(app) as c:
        codes = [c.get("/v1/agents", headers={"Authorization": f"Bearer {secrets.token_hex(8)}"}
                       ).status_code for _ in range(30)]
    assert 429 in codes, codes  # a fresh made-up key per request is still one caller


def test_one_key_is_one_bucket_whatever_the_scheme_is_spelt(settings):
    app = create_app(settings.model_copy(update={"api_keys": "k1",
                                                 "rate_limit_per_minute": 60.0}))
    with TestClient(app) as c:
        codes = [c.get("/v1/agents", headers={"Authorization": f"{scheme} k1"}).status_code
                 for _ in range(8) for scheme in ("Bearer", "bearer", "BEARER")]
    assert codes.count(200) <= 11 and 429 in codes, codes  # a burst of 10, shared


def test_key_guessing_is_throttled_even_when_rate_limits_are_off(settings):
    app = create_app(settings.model_copy(update={"api_keys": "k1", "read_requires_key": True,
                                                 "auth_failures_per_minute": 30.0}))
    with TestClient(app) as c:
        codes = [c.get("/v1/agents", headers={"Authorization": f"Bearer guess{i}"}
                       ).status_code for i in range(20)]
        assert codes[:5] == [401] * 5 and codes[-1] == 429, codes
        r = c.get("/v1/agents", headers=KEY)  # the right key, from the same address, waits
        assert r.status_code == 429 and int(r.headers["retry-after"]) >= 1
        assert "XRL_AUTH_FAILURES_PER_MINUTE" in r.json()["detail"]


@pytest.mark.parametrize("path", ["/metrics", "/docs", "/openapi.json"])
def test_docs_metrics_and_openapi_need_the_read_key_when_reads_do(settings, path):
    app = create_app(settings.model_copy(update={"api_keys": "k1", "read_requires_key": True}))
    with TestClient(app) as c:
        assert c.get(path).status_code == 401
        assert c.get(path, headers=KEY).status_code == 200
    with TestClient(create_app(settings.model_copy(update={"api_keys": "k1"}))) as c:
        assert c.get(path).status_code == 200  # open reads: open docs


def test_readyz_says_unreachable_and_logs_the_detail_masked(settings, caplog):
    url = "postgresql+psycopg://xrl:S3cretPW@127.0.0.1:1/xrl"
    app = create_app(settings)
    from service import db

    app.state.engine = db.make_engine(url)
    with TestClient(app) as c, caplog.at_level(logging.ERROR, logger="xrl.service"):
        r = c.get("/readyz")
    assert r.status_code == 503 and r.json() == {"detail": "database unreachable"}
    logged = " ".join(rec.getMessage() for rec in caplog.records)
    assert "unreachable" in logged and "S3cretPW" not in logged


def test_passwords_are_masked_in_every_log_line():
    from service.runtime.observability import JsonFormatter, TextFormatter

    record = logging.LogRecord("xrl.service", logging.INFO, __file__, 1,
                               "database %s", ("postgresql+psycopg://xrl:S3cretPW@db:5432/xrl",),
                               None)
    for formatter in (TextFormatter(), JsonFormatter()):
        line = formatter.format(record)
        assert "S3cretPW" not in line and "xrl:***@db:5432" in line


def test_serve_prints_one_line_when_the_database_is_unreachable(monkeypatch):
    from typer.testing import CliRunner

    from service.cli import app as cli
    from service.settings import get_settings

    monkeypatch.setenv("XRL_DATABASE_URL", "postgresql+psycopg://xrl:S3cretPW@127.0.0.1:1/xrl")
    get_settings.cache_clear()
    root = logging.getLogger()
    handlers, level = root.handlers[:], root.level
    try:
        r = CliRunner().invoke(cli, ["serve", "--port", "1"])
    finally:
        get_settings.cache_clear()
        root.handlers, root.level = handlers, level  # serve set up logging to its stderr
    assert r.exit_code == 1
    out = r.output.strip()
    assert "Traceback" not in out and "S3cretPW" not in out
    assert out.startswith("not starting: cannot reach the database") and "\n" not in out
    assert "check XRL_DATABASE_URL" in out


def test_repeated_log_lines_cannot_flood():
    from service.runtime.observability import FloodGate

    gate = FloodGate(burst=5, window_s=10.0)

    def rec(t: float, name: str = "asyncio") -> logging.LogRecord:
        r = logging.LogRecord(name, logging.ERROR, __file__, 1, "socket.accept() out of "
                              "system resource", None, None)
        r.created = t
        return r

    kept = [gate.filter(rec(i * 0.001)) for i in range(10_000)]
    assert sum(kept) == 5
    later = rec(11.0)
    assert gate.filter(later) and "9995 more like it" in later.getMessage()
    assert all(gate.filter(rec(0.0, "xrl.access")) for _ in range(100))  # one a request


def test_writers_of_a_deleted_agent_get_404_not_500(client):
    # The race, stepped by hand: the route read the agent, then it was deleted.
    from service.registry import crud
    from service.schemas import VersionCreate

    assert client.post("/v1/agents", json=tabular_agent("gone")).status_code == 201
    sessions = client.app.state.sessions
    with sessions() as s:
        agent = crud.get_agent(s, "gone")
        with sessions() as other:
            crud.delete_agent(other, "gone")
        from service import errors

        with pytest.raises(errors.UnknownAgent):
            crud._new_version(s, agent, "tabular", "")
    body = VersionCreate(q_table=[[0.0] * 3] * 7)
    with sessions() as s, pytest.raises(errors.UnknownAgent):
        crud.add_tabular_version(s, "gone", body)


def test_a_name_the_database_refuses_fails_only_its_own_stamp_read(app, client, demo):
    # The schema refuses NUL before any query; behind it, the coalesced stamp query of
    # PostgreSQL still keeps one request's bad data from failing the others waiting with it.
    import asyncio

    from sqlalchemy.exc import DataError

    coalesced = app.state.cache.coalesced
    if app.state.engine.dialect.name != "postgresql":
        assert coalesced is None  # the coalesced stamp query is PostgreSQL's: nothing to test
        return
    assert coalesced is not None

    async def together():
        return await asyncio.gather(coalesced.get("navigation-deterministic"),
                                    coalesced.get("x\x00"), coalesced.get("ghost"),
                                    return_exceptions=True)

    good, bad, missing = asyncio.run(together())
    assert good is not None and not isinstance(good, Exception)
    assert isinstance(bad, DataError)
    assert missing is None
