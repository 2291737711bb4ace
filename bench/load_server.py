"""The service plus a ceiling endpoint, for bench/http_load.py (run by uvicorn's workers).

`POST /bench/fixed` reads the request body and returns the bytes of XRL_BENCH_FIXED_BODY
(a real /explain answer saved by the benchmark): the cost of HTTP and the server alone. It is
a plain Starlette route, like the one that serves POST /explain, and sits first in the table.
"""

from __future__ import annotations

import os
from pathlib import Path

from fastapi import FastAPI, Request, Response
from starlette.routing import Route

from service.main import create_app


def create() -> FastAPI:
    app = create_app()
    fixed = Path(os.environ["XRL_BENCH_FIXED_BODY"]).read_bytes()

    async def bench_fixed(request: Request) -> Response:
        await request.body()
        return Response(fixed, media_type="application/json")

    app.router.routes.insert(0, Route("/bench/fixed", bench_fixed, methods=["POST"]))
    return app
