"""JSON bodies decoded and validated in the thread pool, not on the event loop.

FastAPI decodes a JSON body (`json.loads`) and validates it (pydantic) on the event loop: a
15.8 MB episode batch took 2 s there, and every other request of the worker, /healthz's
included, waited. `OffLoopBodyRoute` does both in a thread, for every body of its routes
whatever its size (one code path), and hands FastAPI the validated model, which FastAPI's own
validation then passes through untouched (pydantic does not revalidate a model instance).

A thread alone is not enough: the loop gets the interpreter back only when the thread runs
Python code, and `json.loads`'s C scanner runs none, so the decoder's hooks (`_same`, a
Python function for every object, integer and float) are what hand it back every few
milliseconds; pydantic's validators of our field types call Python too. A body of nothing but
strings still decodes in one stretch: the body limit (XRL_MAX_BODY_BYTES) bounds it.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Coroutine
from typing import Any

from fastapi import params
from fastapi.exceptions import RequestValidationError
from fastapi.routing import APIRoute
from starlette.concurrency import run_in_threadpool
from starlette.requests import Request
from starlette.responses import Response

from service.api.deps import KeyFirstRoute


def _same(x: Any) -> Any:
    return x


def _int(text: str) -> int:
    return int(text)


def _float(text: str) -> float:
    return float(text)


def decode(raw: bytes) -> Any:
    """`json.loads(raw)`, the same value, letting other threads run as it goes (see the
    module)."""
    return json.loads(raw, object_hook=_same, parse_int=_int, parse_float=_float)


class _Read(Request):
    """The request with its body read, and decoded (or the decoding's error) already."""

    def __init__(self, request: Request, raw: bytes, decoded: Any,
                 error: BaseException | None):
        super().__init__(request.scope, request.receive)
        self._read_raw, self._read_value, self._read_error = raw, decoded, error

    async def body(self) -> bytes:
        return self._read_raw

    async def json(self) -> Any:
        if self._read_error is not None:
            raise self._read_error  # FastAPI answers it as it answers its own decoding's
        return self._read_value


class _OffLoopBody(APIRoute):
    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        handler = super().get_route_handler()
        field = self.body_field
        if (field is None or len(self.dependant.body_params) != 1
                or isinstance(field.field_info, params.Form | params.File)
                or getattr(field.field_info, "embed", False)):
            return handler

        def work(raw: bytes) -> tuple[Any, BaseException | None, list[Any]]:
            try:
                decoded = decode(raw)
            except Exception as e:  # noqa: BLE001 - FastAPI's own handling answers it
                return None, e, []
            value, problems = field.validate(decoded, {}, loc=("body",))
            return (decoded if problems else value), None, problems

        async def read_off_loop(request: Request) -> Response:
            # Without a Content-Type FastAPI takes the body as bytes (and refuses it): its way.
            if request.headers.get("content-type") is None:
                return await handler(request)
            raw = await request.body()
            if not raw:
                return await handler(request)
            value, error, problems = await run_in_threadpool(work, raw)
            if problems:
                raise RequestValidationError(problems, body=value)
            return await handler(_Read(request, raw, value, error))

        return read_off_loop


class OffLoopBodyRoute(KeyFirstRoute, _OffLoopBody):
    """KeyFirstRoute (the key checked first, 415 for other content types), then the body
    decoded and validated in the thread pool (see the module)."""
