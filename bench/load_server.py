"""The service plus ceiling endpoints, for bench/http_load.py and bench/explain.py.

A ceiling is an endpoint built the way the API's routes are built (a FastAPI route with the
same body model and the same auth dependency as POST /explain) that returns a fixed body of
the same size as the real answer: the cost of HTTP, the framework and the request's
validation, without the explanation. `POST /bench/fixed` returns XRL_BENCH_FIXED_BODY (a real
/explain answer saved by the benchmark), `POST /bench/fixed-sorting` XRL_BENCH_FIXED_SORTING_BODY
(the answer about a camera image of the sorting DQN).

`bare` is the floor under all of it: a Starlette app of one route returning a fixed body,
without our middleware, framework routing or access log, for bench/http_load.py to run on the
same server and settings as `create`.
"""

from __future__ import annotations

import inspect
import os
from collections.abc import Awaitable, Callable
from pathlib import Path
from typing import Any

from fastapi import APIRouter, FastAPI, Response
from pydantic import BaseModel

from service.api.deps import ReadHandlerAuth
from service.app import create_app
from service.schemas import ExplainRequest


def create() -> FastAPI:
    app = create_app()
    bodies = {path: Path(os.environ[variable]).read_bytes()
              for path, variable in (("/bench/fixed", "XRL_BENCH_FIXED_BODY"),
                                     ("/bench/fixed-sorting", "XRL_BENCH_FIXED_SORTING_BODY"))
              if os.environ.get(variable)}
    app.include_router(ceiling_router({p: (b, ExplainRequest) for p, b in bodies.items()}))
    return app


BARE_BODY = b'{"status":"alive"}'
"""What /healthz answers, byte for byte."""


def bare() -> Any:
    """A bare Starlette app: GET /healthz returns BARE_BODY (see the module)."""
    from starlette.applications import Starlette
    from starlette.requests import Request
    from starlette.routing import Route

    async def healthz(request: Request) -> Response:
        return Response(BARE_BODY, media_type="application/json")

    return Starlette(routes=[Route("/healthz", healthz), Route("/readyz", healthz)])


def ceiling_router(bodies: dict[str, tuple[bytes, type[BaseModel]]]) -> APIRouter:
    """POST routes answering path -> (fixed body, after validating the request as model)."""
    router = APIRouter(dependencies=[ReadHandlerAuth], include_in_schema=False)
    for path, (content, model) in bodies.items():
        router.add_api_route(path, fixed_endpoint(content, model), methods=["POST"])
    return router


def fixed_endpoint(content: bytes, model: type[BaseModel]) -> Callable[..., Awaitable[Response]]:
    async def bench_fixed(body: Any) -> Response:
        return Response(content, media_type="application/json")

    # The body parameter as the routes declare theirs, so FastAPI parses and validates it.
    bench_fixed.__signature__ = inspect.Signature(  # type: ignore[attr-defined]
        [inspect.Parameter("body", inspect.Parameter.POSITIONAL_OR_KEYWORD, annotation=model)],
        return_annotation=Response)
    return bench_fixed
