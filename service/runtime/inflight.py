"""A worker's budget for the large answers it is still sending.

A /explain/batch answer is bounded (XRL_MAX_BATCH_ANSWER_BYTES), but a client that asks for
many and never reads them keeps every one in the worker's memory: the body is made before it
is sent, and stays until the socket takes it. So the answers being sent share a budget
(XRL_MAX_ANSWER_BYTES_IN_FLIGHT): a batch that would go past it is answered 503 with
Retry-After before it is computed; a connection whose client takes nothing for
XRL_SEND_TIMEOUT_S is aborted (service.runtime.protocol), which gives its answer's bytes back.
"""

from __future__ import annotations

import logging

from starlette.responses import Response
from starlette.types import Receive, Scope, Send

from service import errors

log = logging.getLogger("xrl.service")
CHUNK = 64 * 1024
"""Bytes written at a time: uvicorn waits for a slow reader between chunks (flow control)."""


class Busy(errors.ServiceError):
    status_code = 503

    def __init__(self) -> None:
        super().__init__("this worker is sending as many large answers as it may at once "
                         "(setting XRL_MAX_ANSWER_BYTES_IN_FLIGHT); retry shortly")

    def headers(self) -> dict[str, str] | None:
        return {"Retry-After": "1"}


class InFlight:
    """Bytes of large answers reserved or being sent in this worker, at most `max_bytes`."""

    def __init__(self, max_bytes: int):
        self.max_bytes = max_bytes
        self.bytes = 0

    def reserve(self, n: int, force: bool = False) -> int:
        """Reserve `n` bytes (on the event loop) or raise Busy; `force`: an answer made
        already, whose bytes are held anyway, is counted without a check."""
        if not force and self.bytes + n > self.max_bytes and self.bytes > 0:
            raise Busy()
        self.bytes += n
        return n

    def release(self, n: int) -> None:
        self.bytes = max(0, self.bytes - n)

    def response(self, body: bytes, reserved: int) -> BudgetedResponse:
        return BudgetedResponse(body, self, reserved)


class BudgetedResponse(Response):
    """A JSON body sent in chunks; its reservation is given back once it is sent, or when
    its connection is gone."""

    media_type = "application/json"

    def __init__(self, body: bytes, budget: InFlight, reserved: int):
        super().__init__(body, media_type=self.media_type)
        self.budget, self.reserved = budget, reserved

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        # A reader that stalls stalls `send` (flow control) until the protocol's send timeout
        # aborts its connection (service.runtime.protocol), which ends `send` too.
        try:
            await send({"type": "http.response.start", "status": self.status_code,
                        "headers": self.raw_headers})
            body = memoryview(self.body)
            for i in range(0, len(body), CHUNK):
                await send({"type": "http.response.body", "body": bytes(body[i:i + CHUNK]),
                            "more_body": i + CHUNK < len(body)})
            if not body:
                await send({"type": "http.response.body", "body": b""})
        finally:
            self.body = b""
            self.budget.release(self.reserved)
