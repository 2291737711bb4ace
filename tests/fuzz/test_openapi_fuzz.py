"""Schema-driven fuzzing of the whole API from openapi/openapi.json (schemathesis + hypothesis).

Every operation of the exported spec is called with generated inputs, valid and invalid, on
an app with the demo agents: no 5xx, and every response (status, headers, body) must match
the spec.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import schemathesis
from dbkit import empty_database
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, settings
from schemathesis.config import SchemathesisConfig
from schemathesis.specs.openapi.checks import positive_data_acceptance

from service.app import create_app
from service.demo import ensure_demo_agents
from service.settings import Settings

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow  # every operation of the API, 30 examples each


_live: dict[str, Any] = {}
# Schemathesis's "schema-valid data is accepted" check is left out: most operations also
# check a body against stored state that no JSON Schema can say (a table must have one row
# per state of *that* agent, a state must be in its range, `labels` must have `n` entries, the
# multipart `spec` must hold a JSON object), so a schema-valid body may rightly get a 422.
# Every other check runs on every operation: no 5xx, and status, headers and body as the
# spec says.
EXCLUDED = [positive_data_acceptance]


async def app_under_test(scope: Any, receive: Any, send: Any) -> None:
    """The ASGI app the `app` fixture built; the spec is loaded at import, the app per module."""
    await _live["app"](scope, receive, send)


# An invalid body is rejected with a 4xx. One over XRL_MAX_BODY_BYTES (say, more episodes than
# `maxItems` allows) gets 413 before it is parsed, as the spec documents; schemathesis's own
# list of the statuses that reject invalid data has no 413.
REJECTED = ["400", "401", "403", "404", "405", "406", "409", "413", "415", "422", "428", "429",
            "5xx"]
CONFIG = SchemathesisConfig.from_dict({"checks": {"negative_data_rejection": {
    "expected-statuses": REJECTED}}})
schema = schemathesis.openapi.from_path(ROOT / "openapi" / "openapi.json", config=CONFIG)
schema.app = app_under_test


@pytest.fixture(scope="module")
def app(tmp_path_factory: pytest.TempPathFactory) -> Iterator[object]:
    url = empty_database(tmp_path_factory.mktemp("fuzz"))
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
    case.call_and_validate(excluded_checks=EXCLUDED)
