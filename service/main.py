"""The FastAPI application: `create_app(settings)` builds it; `xrl serve` runs it."""

from __future__ import annotations

import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from fastapi.openapi.docs import get_swagger_ui_html, get_swagger_ui_oauth2_redirect_html
from fastapi.responses import HTMLResponse, JSONResponse, Response
from fastapi.routing import APIRoute
from fastapi.staticfiles import StaticFiles
from sqlalchemy.exc import DataError, InterfaceError, OperationalError
from starlette.exceptions import HTTPException as StarletteHTTPException

from service import db, errors
from service.api.main import ROUTERS, api_router
from service.api.routes import explain as explain_routes
from service.batching import NetworkBatcher
from service.inference import AgentCache, AnswerCache
from service.middleware import LimitsAndTiming
from service.observability import RequestContext, metrics_body
from service.ratelimit import RateLimit
from service.registry import ArtifactCorrupt
from service.schemas import UNION_TAGS
from service.settings import Settings, get_settings

log = logging.getLogger("xrl.service")
STATIC = Path(__file__).parent / "static"
DESCRIPTION = (
    "Explanations of reinforcement-learning agents' decisions as probabilities of success "
    "(Cruz et al., 2021): \"I chose to move to the right because it has a 95.8% probability "
    "of reaching the table.\""
)


def operation_id(route: APIRoute) -> str:
    """The endpoint function's name (`create_agent`): clean, stable SDK method names.

    The SDK groups them by tag already (`api.agents.create_agent`); names are unique across
    routes, which tests/service/test_openapi.py checks.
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
            log.warning("xrl-explain: local mode, no API keys configured (XRL_API_KEYS): "
                        "write endpoints are open, so serve on 127.0.0.1 only")
        yield
        engine.dispose()

    app = FastAPI(
        title="xrl-explain", version="1.0.0", description=DESCRIPTION,
        generate_unique_id_function=operation_id, lifespan=lifespan,
        docs_url=None, redoc_url=None,
        # FastAPI's own OpenTelemetry hooks look up the global providers on every request;
        # the service reports through /metrics and its JSON logs instead.
        telemetry={"tracing": False, "metrics": False, "logs": False},
    )
    app.state.settings = settings
    app.state.engine = engine
    app.state.head = head
    app.state.sessions = db.session_factory(engine)
    app.state.cache = AgentCache(engine)
    app.state.answers = AnswerCache(settings.explain_cache_size)
    app.state.batcher = NetworkBatcher(settings.network_batch_size)
    app.include_router(api_router)
    explain_routes.install_fast_path(app)
    # Outermost last: Server-Timing covers request ids, metrics and the rate limit too.
    if settings.rate_limit_per_minute > 0:
        app.add_middleware(RateLimit, per_minute=settings.rate_limit_per_minute)
    app.add_middleware(RequestContext)
    app.add_middleware(LimitsAndTiming, max_body_bytes=settings.max_body_bytes,
                       body_idle_timeout_s=settings.body_idle_timeout_s)
    app.mount("/static", StaticFiles(directory=STATIC), name="static")
    errors.install_handlers(app)

    @app.exception_handler(RequestValidationError)
    async def _validation(_request: Request, exc: RequestValidationError) -> JSONResponse:
        # FastAPI's shape, each message naming its field, without echoing the input back.
        detail = []
        for e in exc.errors():
            loc = [x for x in e.get("loc", ()) if x != "body" and x not in UNION_TAGS] or ["body"]
            where = ".".join(str(x) for x in loc)
            detail.append({"loc": list(e.get("loc", ())), "msg": f"{where}: {e.get('msg')}",
                           "type": e.get("type", "invalid")})
        return JSONResponse({"detail": detail}, status_code=422)

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(request: Request, exc: StarletteHTTPException) -> Response:
        if exc.status_code == 405:
            # Starlette names only the first route that matched the path; a path served by
            # several routes (GET and POST /v1/agents) allows all of their methods.
            path = request.url.path
            allowed = {m for router in ROUTERS for route in router.routes
                       if isinstance(route, APIRoute) and route.path_regex.match(path)
                       for m in route.methods or () if m != "HEAD"}
            headers = {**(exc.headers or {}), "Allow": ", ".join(sorted(allowed))}
            exc = StarletteHTTPException(405, exc.detail, headers=headers)
        elif exc.status_code == 400:  # a body that is not JSON (bad UTF-8, say): bad input
            return JSONResponse({"detail": [{
                "loc": ["body"], "msg": f"body: could not be parsed ({exc.detail})",
                "type": "body_unparsable"}]}, status_code=422)
        return await http_exception_handler(request, exc)

    @app.exception_handler(DataError)
    async def _unstorable(_request: Request, exc: DataError) -> JSONResponse:
        # A value the database refuses to store or compare (PostgreSQL text cannot hold NUL
        # characters, say): the client's input, and nothing was written (the transaction is
        # rolled back with its session).
        reason = str(exc.orig).splitlines()[0] if exc.orig is not None else "invalid value"
        return JSONResponse({"detail": f"a value in the request cannot be stored: {reason}"},
                            status_code=422)

    @app.exception_handler(OperationalError)
    @app.exception_handler(InterfaceError)
    async def _database_down(_request: Request, exc: Exception) -> JSONResponse:
        # The database is unreachable (network, disk, server down): not the client's fault,
        # and worth retrying. The pool drops broken connections, so recovery needs no restart.
        log.error("database unavailable: %s", exc)
        return JSONResponse({"detail": "the database is unavailable; retry shortly"},
                            status_code=503, headers={"Retry-After": "5"})

    @app.exception_handler(ArtifactCorrupt)
    async def _corrupt(_request: Request, exc: ArtifactCorrupt) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=500)

    @app.get("/metrics", include_in_schema=False)
    def metrics() -> Response:
        body, content_type = metrics_body()
        return Response(body, media_type=content_type)

    @app.get("/docs", include_in_schema=False)
    async def docs() -> HTMLResponse:
        return get_swagger_ui_html(
            openapi_url=app.openapi_url or "/openapi.json", title="xrl-explain API",
            swagger_js_url="/static/swagger-ui/swagger-ui-bundle.js",
            swagger_css_url="/static/swagger-ui/swagger-ui.css",
            swagger_favicon_url="/static/swagger-ui/favicon-32x32.png",
            oauth2_redirect_url="/docs/oauth2-redirect",
        )

    @app.get("/docs/oauth2-redirect", include_in_schema=False)
    async def oauth2_redirect() -> HTMLResponse:
        return get_swagger_ui_oauth2_redirect_html()

    return app


def openapi_document() -> dict[str, Any]:
    """The OpenAPI document, without touching any database."""
    app = create_app(Settings(database_url="sqlite://"))
    return app.openapi()
