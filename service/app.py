"""The FastAPI application: `create_app(settings)` wires it together; `xrl serve` runs it.

Where a request goes: service.runtime (workers, middleware, observability) -> service.api
(one short handler per endpoint) -> service.explain (answers) or service.registry (storage).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any

from fastapi import FastAPI
from fastapi.routing import APIRoute
from fastapi.staticfiles import StaticFiles

from service import db, errors
from service.api.deps import Db
from service.api.main import ROUTERS, ROUTES
from service.calibration.answers import Calibration
from service.calibration.expiry import expire_periodically
from service.explain.batching import NetworkBatcher
from service.explain.cache import AgentCache, AnswerCache
from service.explain.runner import Deadlines
from service.keys import KeyRing
from service.live import LiveBoard, live_folder
from service.runtime.inflight import InFlight
from service.runtime.middleware import LimitsAndTiming
from service.runtime.observability import RequestContext
from service.runtime.ratelimit import AuthFailures, Limiter, RateLimit, make_storage
from service.runtime.sameorigin import SameOrigin
from service.schemas import UNION_TAGS
from service.settings import Settings, get_settings

log = logging.getLogger("xrl.service")
STATIC = Path(__file__).parent / "static"
TAGLINE = ("I chose to move to the right because it has a 93.2% probability of reaching the "
           "table.")
"""The demo's own answer to the paper's first question (tests/service/test_service_pages.py)."""
DESCRIPTION = (
    "Explanations of reinforcement-learning agents' decisions as probabilities of success "
    f"(Cruz et al., 2021): \"{TAGLINE}\" (the demo agent `navigation-deterministic`, asked "
    "about `right` in `room 0`). People read them at [/](/), the agents' pages."
)


def operation_id(route: APIRoute) -> str:
    """The endpoint function's name (`create_agent`): clean, stable SDK method names.

    The SDK groups them by tag already (`api.agents.create_agent`); names are unique across
    routes, which tests/service/test_service_openapi.py checks.
    """
    return route.name


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or get_settings()
    engine = db.make_engine(settings.database_url)
    head = db.head_revision(settings.database_url)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        if settings.auto_migrate:
            db.upgrade(settings.database_url)
        db.check_migrated(engine, head)  # refuses to start on a database that is behind
        if settings.local_mode:
            log.warning("xrl-explain: local mode, no API keys configured (XRL_API_KEYS, "
                        "XRL_API_KEYS_FILE): "
                        "write endpoints are open, so serve on 127.0.0.1 only")
        interval = settings.statement_expiry_interval_s
        expiry = (asyncio.get_running_loop().create_task(expire_periodically(engine, interval))
                  if interval > 0 else None)
        yield
        # Stopping: a forward pass still running (a slow model, a huge batch) is stopped now,
        # so that the worker's threads end and the process exits (SIGTERM within seconds).
        app.state.deadlines.close()
        if expiry is not None:
            expiry.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await expiry
        engine.dispose()

    app = FastAPI(
        title="xrl-explain", version="1.0.0", description=DESCRIPTION,
        generate_unique_id_function=operation_id, lifespan=lifespan,
        docs_url=None, redoc_url=None, openapi_url=None,  # ours, behind the read key
        # No redirect of /v1/agents/ to /v1/agents: Starlette would build its Location from
        # the Host header, which the client chooses.
        redirect_slashes=False,
        # FastAPI's own OpenTelemetry hooks look up the global providers on every request;
        # the service reports through /metrics and its JSON logs instead.
        telemetry={"tracing": False, "metrics": False, "logs": False},
    )
    sessions = db.session_factory(engine)
    app.state.settings = settings
    app.state.engine = engine
    app.state.head = head
    app.state.sessions = sessions
    app.state.db = Db(sessions)
    app.state.keys = KeyRing.of(settings.api_keys, settings.api_keys_file)
    app.state.deadlines = Deadlines()  # the forward passes of this app's versions
    app.state.cache = AgentCache(engine, sessions, settings.network_runtime,
                                 settings.model_limits, settings.run_limits,
                                 app.state.deadlines)
    app.state.answers = AnswerCache(settings.explain_cache_size, settings.explain_cache_bytes)
    limiter = Limiter(make_storage(settings.rate_limit_storage))
    app.state.limiter = limiter
    app.state.auth_failures = AuthFailures(settings.auth_failures_per_minute, limiter)
    app.state.in_flight = InFlight(settings.max_answer_bytes_in_flight)
    app.state.batcher = NetworkBatcher(settings.network_batch_size)
    app.state.live = LiveBoard(live_folder(settings.database_url, settings.live_dir),
                               settings.live_writes_per_second,
                               parents=bool(settings.live_dir)
                               or not settings.database_url.startswith("sqlite:///"))
    app.state.calibration = Calibration(engine, settings.statement_ttl_s,
                                        settings.max_statements_per_episode)
    for router in ROUTERS:
        app.include_router(router)
    # Outermost last: Server-Timing covers request ids, metrics and the rate limit too.
    if settings.rate_limit_per_minute > 0:
        app.add_middleware(RateLimit, per_minute=settings.rate_limit_per_minute,
                           limiter=limiter, keys=app.state.keys.keys)
    app.add_middleware(SameOrigin, hosts=settings.host_names, origins=settings.origins)
    app.add_middleware(RequestContext)
    app.add_middleware(LimitsAndTiming, max_body_bytes=settings.max_body_bytes,
                       body_idle_timeout_s=settings.body_idle_timeout_s,
                       max_explain_body_bytes=settings.max_explain_body_bytes,
                       max_model_bytes=settings.max_model_bytes,
                       body_timeout_s=settings.body_timeout_s)
    app.mount("/static", StaticFiles(directory=STATIC), name="static")
    errors.install_handlers(app, ROUTES, UNION_TAGS)
    return app


def openapi_document() -> dict[str, Any]:
    """The OpenAPI document, without touching any database."""
    app = create_app(Settings(database_url="sqlite://"))
    return app.openapi()
