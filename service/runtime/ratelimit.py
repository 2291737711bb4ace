"""Rate limiting per API key (and per client address for requests without one)."""

from __future__ import annotations

import contextlib
import hashlib
import hmac
import json
import math
import mmap
import os
import tempfile
import time
from array import array
from typing import Any

from starlette.types import ASGIApp, Receive, Scope, Send


def refill_and_take(tokens: float, stamp: float, rate: float, burst: float,
                    now: float) -> tuple[float, float]:
    """A token bucket of `rate` requests a second on average and bursts of up to `burst`,
    holding `tokens` at time `stamp`: its tokens after a request at `now`, and 0 when that
    request took a token, else the seconds until one is available."""
    tokens = min(burst, tokens + (now - stamp) * rate)
    if tokens >= 1.0:
        return tokens - 1.0, 0.0
    return tokens, (1.0 - tokens) / rate


class Buckets:
    """The token buckets of a server's callers, in a fixed table: in this process, or in
    memory shared by all of its workers (`attach`), so that N workers enforce one limit
    rather than N.

    A caller's bucket sits at the slot a 64-bit hash of its name picks, or one of the
    PROBES slots after it. When all of those hold other callers, the one that has waited
    longest since its last request is replaced (it starts again with a full bucket): the
    table never grows, whatever a flood of new callers sends.
    """

    PROBES = 8

    def __init__(self, keys: Any, values: Any, lock: Any):
        self.keys = keys  # per slot: the caller's hash, 0 when free
        self.values = values  # per slot: tokens, then the time they were counted
        self.lock = lock
        self.slots = len(keys)

    @classmethod
    def local(cls, slots: int = 1 << 16) -> Buckets:
        """For one process: the middleware runs on its event loop, so no lock is needed."""
        return cls(array("Q", bytes(8 * slots)), array("d", bytes(16 * slots)),
                   contextlib.nullcontext())

    @staticmethod
    def make_shared_file(slots: int = 1 << 16, folder: str = "") -> str:
        """A zeroed table for `attach`, in a new file in `folder` (made if missing; empty: the
        system's temporary folder), which the caller removes."""
        if folder:
            os.makedirs(folder, exist_ok=True)
        fd, path = tempfile.mkstemp(prefix="xrl-ratelimit-", dir=folder or None)
        try:
            os.ftruncate(fd, 24 * slots)
        finally:
            os.close(fd)
        return path

    @classmethod
    def attach(cls, path: str) -> Buckets:
        """The table in the file `path`, mapped into this process and shared with every other
        process that attached it. The lock is an flock on the file, which the kernel releases
        when its process dies, so a worker killed mid-request cannot block the others."""
        fd = os.open(path, os.O_RDWR)
        table = memoryview(mmap.mmap(fd, 0))
        slots = len(table) // 24
        return cls(table[:8 * slots].cast("Q"), table[8 * slots:].cast("d"), _FileLock(fd))

    @staticmethod
    def _key(caller: str) -> int:
        return int.from_bytes(hashlib.blake2b(caller.encode(), digest_size=8).digest(),
                              "little") | 1

    def peek(self, caller: str, rate: float, burst: float, now: float) -> float:
        """0 when `caller` has a token now (a caller not in the table has a full bucket), else
        the seconds until it has one; takes nothing and adds no caller to the table."""
        key = self._key(caller)
        with self.lock:
            for probe in range(self.PROBES):
                j = (key + probe) % self.slots
                if self.keys[j] == key:
                    tokens = min(burst, self.values[2 * j]
                                 + (now - self.values[2 * j + 1]) * rate)
                    return 0.0 if tokens >= 1.0 else (1.0 - tokens) / rate
                if self.keys[j] == 0:
                    break
        return 0.0

    def take(self, caller: str, rate: float, burst: float, now: float) -> float:
        """0 when `caller` took a token, else the seconds until one is available."""
        key = self._key(caller)
        keys, values = self.keys, self.values
        with self.lock:
            slot, found = -1, False
            for probe in range(self.PROBES):
                j = (key + probe) % self.slots
                if keys[j] == key:
                    slot, found = j, True
                    break
                if keys[j] == 0:  # slots are never freed: the caller is not further on
                    slot = j
                    break
                if slot < 0 or values[2 * j + 1] < values[2 * slot + 1]:
                    slot = j  # the stalest so far
            if not found:  # a new caller (or one replaced since): a full bucket
                keys[slot], values[2 * slot], values[2 * slot + 1] = key, burst, now
            tokens, wait = refill_and_take(values[2 * slot], values[2 * slot + 1], rate, burst,
                                           now)
            values[2 * slot], values[2 * slot + 1] = tokens, now
        return wait


class _FileLock:
    """An exclusive flock on an open file (POSIX, as the shared tables are)."""

    def __init__(self, fd: int):
        import fcntl

        self.fd, self.fcntl = fd, fcntl

    def __enter__(self) -> None:
        self.fcntl.flock(self.fd, self.fcntl.LOCK_EX)

    def __exit__(self, *exc: object) -> None:
        self.fcntl.flock(self.fd, self.fcntl.LOCK_UN)


_shared: Buckets | None = None


def use_shared(buckets: Buckets) -> None:
    """Make `buckets` (Buckets.attach) this worker process's table: service.runtime.serving calls it
    in each worker before the app is made."""
    global _shared
    _shared = buckets


def client_address(scope: Scope) -> str:
    """The client's address: the peer's, or the one a trusted proxy forwarded (uvicorn puts it
    in the scope when the peer is in XRL_FORWARDED_ALLOW_IPS)."""
    client = scope.get("client")
    return client[0] if client else "-"


def verified_key(headers: Any, keys: tuple[str, ...]) -> str | None:
    """The API key of `Authorization: Bearer <key>` (the scheme in any case) when it is one of
    `keys`, else None. Every key is compared, so timing says nothing about which matched."""
    header = headers.get("authorization", "") if hasattr(headers, "get") else ""
    scheme, _, token = header.partition(" ")
    token = token.strip()
    if scheme.lower() != "bearer" or not token or not keys:
        return None
    match = None
    for k in keys:
        if hmac.compare_digest(token.encode(), k.encode()):
            match = k
    return match


class AuthFailures:
    """Requests with a missing or wrong key, per client address: past `per_minute` (bursts
    of a tenth of it) an address gets 429 on anything that needs a key, a right key
    included, until its bucket refills: keys cannot be guessed at speed."""

    def __init__(self, per_minute: float, buckets: Buckets | None = None):
        self.rate = per_minute / 60.0
        self.burst = max(1.0, per_minute / 6.0)
        self.buckets = buckets or _shared or Buckets.local(slots=1 << 12)

    def blocked(self, address: str) -> float:
        """Seconds until `address` may try a key again (0: now)."""
        return self.buckets.peek("authfail:" + address, self.rate, self.burst, time.monotonic())

    def failed(self, address: str) -> None:
        self.buckets.take("authfail:" + address, self.rate, self.burst, time.monotonic())


class RateLimit:
    """Answer 429 with Retry-After to a caller over `per_minute` requests a minute.

    Callers are told apart by the API key they send when it is a valid one (only a hash of
    it is kept), else by their address: made-up keys all count against their sender's
    address. The workers that `xrl serve --workers N` starts share one table of buckets,
    so the limit holds for the server as a whole; health checks and metrics are never limited.
    """

    EXEMPT = ("/healthz", "/readyz", "/metrics")

    def __init__(self, app: ASGIApp, per_minute: float, burst: float | None = None,
                 buckets: Buckets | None = None, keys: tuple[str, ...] = ()):
        self.app = app
        self.keys = keys
        self.rate = per_minute / 60.0
        self.burst = burst if burst is not None else max(1.0, per_minute / 6.0)
        self.buckets = buckets or _shared or Buckets.local()

    def caller(self, scope: Scope) -> str:
        for name, value in scope["headers"]:
            if name == b"authorization":
                key = verified_key({"authorization": value.decode("latin-1")}, self.keys)
                if key is not None:
                    return "key:" + hashlib.sha256(key.encode()).hexdigest()[:32]
                break
        return "addr:" + client_address(scope)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["path"] in self.EXEMPT:
            await self.app(scope, receive, send)
            return
        wait = self.buckets.take(self.caller(scope), self.rate, self.burst, time.monotonic())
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
