"""Schema-driven fuzzing of the whole API from openapi/openapi.json (schemathesis + hypothesis).

Every operation of the exported spec is called with generated inputs, valid and invalid, on
an app with the demo agents: no 5xx, and every response (status, headers, body) must match
the spec.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import schemathesis
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, settings
from schemathesis.specs.openapi.checks import positive_data_acceptance

from service import db
from service.demo import ensure_demo_agents
from service.main import create_app
from service.settings import Settings

ROOT = Path(__file__).resolve().parents[2]


_live: dict[str, Any] = {}
# Operations with rules a JSON Schema cannot say (`observation.labels` must have `n` entries;
# the multipart `spec` field must hold a JSON object), so schema-valid bodies may rightly get
# a 422: every other check still applies to them.
CROSS_FIELD_RULES = {("POST", "/v1/agents"), ("POST", "/v1/agents/{name}/versions/network")}


async def app_under_test(scope: Any, receive: Any, send: Any) -> None:
    """The ASGI app the `app` fixture built; the spec is loaded at import, the app per module."""
    await _live["app"](scope, receive, send)


schema = schemathesis.openapi.from_path(ROOT / "openapi" / "openapi.json")
schema.app = app_under_test


@pytest.fixture(scope="module")
def app(tmp_path_factory: pytest.TempPathFactory) -> Iterator[object]:
    url = os.environ.get("XRL_TEST_DATABASE_URL")
    if url:
        db.downgrade(url, "base")
    else:
        url = f"sqlite:///{tmp_path_factory.mktemp('fuzz') / 'xrl.db'}"
    db.upgrade(url)
    app = create_app(Settings(database_url=url, max_body_bytes=1_000_000))
    with TestClient(app):  # runs the app's start-up: engine, checks, cache
        with app.state.sessions() as session:
            ensure_demo_agents(session)
        _live["app"] = app
        yield app
        _live.clear()


@schema.parametrize()
@settings(max_examples=30, deadline=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
def test_every_operation_answers_within_its_spec(app, case):
    excluded = []
    if (case.method, case.path) in CROSS_FIELD_RULES:
        excluded.append(positive_data_acceptance)
    case.call_and_validate(excluded_checks=excluded)
