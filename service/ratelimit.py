"""Rate limiting per API key (and per client address for requests without one)."""

from __future__ import annotations

import hashlib
import json
import math
import time

from starlette.types import ASGIApp, Receive, Scope, Send


class TokenBucket:
    """`rate` requests a second on average, bursts of up to `burst`."""

    __slots__ = ("tokens", "stamp")

    def __init__(self, burst: float, now: float):
        self.tokens = burst
        self.stamp = now

    def take(self, rate: float, burst: float, now: float) -> float:
        """0 when a token was taken, else the seconds until one is available."""
        self.tokens = min(burst, self.tokens + (now - self.stamp) * rate)
        self.stamp = now
        if self.tokens >= 1.0:
            self.tokens -= 1.0
            return 0.0
        return (1.0 - self.tokens) / rate


class RateLimit:
    """Answer 429 with Retry-After to a caller over `per_minute` requests a minute.

    Callers are told apart by the bearer key they send (only a hash of it is kept), else by
    their address. The buckets live in each worker process, so with N workers a caller can
    reach up to N times the limit; health checks and metrics are never limited.
    """

    EXEMPT = ("/healthz", "/readyz", "/metrics")

    def __init__(self, app: ASGIApp, per_minute: float, burst: float | None = None,
                 max_callers: int = 100_000):
        self.app = app
        self.rate = per_minute / 60.0
        self.burst = burst if burst is not None else max(1.0, per_minute / 6.0)
        self.max_callers = max_callers
        self.buckets: dict[str, TokenBucket] = {}

    def caller(self, scope: Scope) -> str:
        for name, value in scope["headers"]:
            if name == b"authorization":
                return "key:" + hashlib.sha256(value).hexdigest()[:32]
        client = scope.get("client")
        return f"addr:{client[0] if client else '-'}"

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["path"] in self.EXEMPT:
            await self.app(scope, receive, send)
            return
        now = time.monotonic()
        who = self.caller(scope)
        bucket = self.buckets.get(who)
        if bucket is None:
            if len(self.buckets) >= self.max_callers:
                self.buckets.clear()  # a flood of new callers must not grow memory for ever
            bucket = self.buckets[who] = TokenBucket(self.burst, now)
        wait = bucket.take(self.rate, self.burst, now)
        if wait == 0.0:
            await self.app(scope, receive, send)
            return
        retry = max(1, math.ceil(wait))
        body = json.dumps({"detail": f"rate limit of {self.rate * 60:g} requests a minute "
                                     f"exceeded (setting XRL_RATE_LIMIT_PER_MINUTE); retry in "
                                     f"{retry} s"}).encode()
        await send({"type": "http.response.start", "status": 429, "headers": [
            (b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
            (b"retry-after", str(retry).encode())]})
        await send({"type": "http.response.body", "body": body})
