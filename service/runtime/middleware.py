"""ASGI middleware: body size limit, idle timeout and total deadline (before any parsing),
Server-Timing, and the headers every answer carries."""

from __future__ import annotations

import asyncio
import json
import time
from typing import Any

from fastapi import HTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send


def _message(limit: int, setting: str = "XRL_MAX_BODY_BYTES") -> str:
    return f"request body is larger than the limit of {limit} bytes (setting {setting})"


EXPLAIN_SETTING = "XRL_MAX_EXPLAIN_BODY_BYTES"
UPLOAD_SUFFIX = "/versions/network"
"""The path of the network upload (POST /v1/agents/{name}/versions/network) ends so."""
UPLOAD_SETTING = "XRL_MAX_MODEL_BYTES + XRL_MAX_BODY_BYTES"


class _TooLarge(HTTPException):
    """Raised from `receive`: FastAPI re-raises HTTPExceptions from body parsing as they are."""

    def __init__(self, limit: int, setting: str):
        super().__init__(status_code=413, detail=_message(limit, setting))


class _SlowBody(HTTPException):
    def __init__(self, detail: str):
        super().__init__(status_code=408, headers={"Connection": "close"}, detail=detail)


ALWAYS = ((b"x-content-type-options", b"nosniff"), (b"x-frame-options", b"DENY"))
"""On every answer: no browser guesses a JSON answer (which can echo a client's text) to be
HTML or script, and no page of another site frames ours (the rating buttons)."""


class LimitsAndTiming:
    """Refuse bodies over `max_body_bytes` with 413, and with 408 those that stall or that
    have not all arrived `body_timeout_s` after the request did; report server time as
    `Server-Timing`, and add the headers of `ALWAYS`.

    /explain's bodies have their own, smaller limit (`max_explain_body_bytes`): they are
    parsed on the event loop, and anyone may send them. The limit is checked on
    Content-Length first and then on the bytes actually received,
    so a chunked upload cannot get round it; a client that stops sending its body cannot
    hold a worker longer than `body_idle_timeout_s`, nor one that sends a byte now and then
    longer than `body_timeout_s`. Server time runs from the request's
    arrival to the response's start: routing, parsing, the work, and serialising the body.
    """

    def __init__(self, app: ASGIApp, max_body_bytes: int, body_idle_timeout_s: float = 10.0,
                 max_explain_body_bytes: int | None = None, max_model_bytes: int = 0,
                 body_timeout_s: float = 60.0):
        self.app = app
        self.limit = max_body_bytes
        self.explain_limit = min(max_body_bytes, max_explain_body_bytes or max_body_bytes)
        self.idle = body_idle_timeout_s
        # A network upload carries the model (up to XRL_MAX_MODEL_BYTES, which its route
        # checks and names) beside form fields: its body may be the model's limit plus the
        # ordinary one, so that the model's limit is the one a large model meets.
        self.upload_limit = max_body_bytes + max_model_bytes
        self.total = body_timeout_s

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        start = time.perf_counter()
        path = scope["path"]
        if path.startswith("/explain"):
            limit, setting = self.explain_limit, EXPLAIN_SETTING
        elif path.startswith("/v1/agents/") and path.endswith(UPLOAD_SUFFIX):
            limit, setting = self.upload_limit, UPLOAD_SETTING
        else:
            limit, setting = self.limit, "XRL_MAX_BODY_BYTES"
        for name, value in scope["headers"]:
            if name == b"content-length":
                try:
                    too_big = int(value) > limit
                except ValueError:
                    too_big = False
                if too_big:
                    await self._refuse(send, limit, setting)
                    return
        received = 0
        started = False
        body_done = False
        idle, total = self.idle, self.total
        loop = asyncio.get_running_loop()
        deadline = loop.time() + total

        async def limited_receive() -> Message:
            nonlocal received, body_done
            if body_done:  # later calls wait for a disconnect: no deadline on those
                return await receive()
            wait = min(idle, deadline - loop.time())
            try:
                async with asyncio.timeout(max(wait, 0.0)):
                    message = await receive()
            except TimeoutError:
                if wait < idle:
                    raise _SlowBody(f"the request body did not all arrive within {total:g} s "
                                    "(setting XRL_BODY_TIMEOUT_S)") from None
                raise _SlowBody(f"the request body stopped arriving for {idle:g} s "
                                "(setting XRL_BODY_IDLE_TIMEOUT_S)") from None
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > limit:
                    raise _TooLarge(limit, setting)
                body_done = not message.get("more_body", False)
            return message

        async def timed_send(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
                ms = (time.perf_counter() - start) * 1000.0
                headers = list(message.get("headers", []))
                headers.append((b"server-timing", f"app;dur={ms:.3f}".encode()))
                headers.extend(ALWAYS)
                message = {**message, "headers": headers}
            await send(message)

        try:
            await self.app(scope, limited_receive, timed_send)
        except _TooLarge:
            if not started:
                await self._refuse(send, limit, setting)

    async def _refuse(self, send: Send, limit: int, setting: str) -> None:
        body = json.dumps({"detail": _message(limit, setting)}).encode()
        headers: list[Any] = [(b"content-type", b"application/json"),
                              (b"content-length", str(len(body)).encode()),
                              (b"connection", b"close"), *ALWAYS]
        await send({"type": "http.response.start", "status": 413, "headers": headers})
        await send({"type": "http.response.body", "body": body})
