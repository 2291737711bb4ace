"""The service plus a ceiling endpoint, for bench/http_load.py (run by uvicorn's workers).

`POST /bench/fixed` reads the request body and returns the bytes of XRL_BENCH_FIXED_BODY
(a real /explain answer saved by the benchmark): the cost of HTTP and the server alone.
`POST /bench/fixed-sorting` does the same with XRL_BENCH_FIXED_SORTING_BODY, the answer about a
camera image of the sorting DQN. They are plain Starlette routes, like the one that serves
POST /explain, and sit first in the table.
"""

from __future__ import annotations

import os
from collections.abc import Awaitable, Callable
from pathlib import Path

from fastapi import FastAPI, Request, Response
from starlette.routing import Route

from service.main import create_app


def create() -> FastAPI:
    app = create_app()
    for path, variable in (("/bench/fixed", "XRL_BENCH_FIXED_BODY"),
                           ("/bench/fixed-sorting", "XRL_BENCH_FIXED_SORTING_BODY")):
        if os.environ.get(variable):
            app.router.routes.insert(0, Route(path, fixed_body(os.environ[variable]),
                                              methods=["POST"]))
    return app


def fixed_body(path: str) -> Callable[[Request], Awaitable[Response]]:
    fixed = Path(path).read_bytes()

    async def bench_fixed(request: Request) -> Response:
        await request.body()
        return Response(fixed, media_type="application/json")

    return bench_fixed
