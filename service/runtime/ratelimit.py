"""Rate limiting per API key (and per client address for requests without one), and the
throttle on failed authentication: the `limits` library's sliding-window counter, on the
storage that XRL_RATE_LIMIT_STORAGE names.

`limits` keeps the counts in memory, Redis, Memcached, MongoDB or etcd; a fleet of servers
shares one limit through one of those (`redis://host:6379`). What it lacks is a storage that
the worker processes of one machine share without a server, which `xrl serve --workers N`
needs so that N workers enforce one limit rather than N: `SharedFileStorage`, a fixed table
of counters in a file that every worker maps into memory, is that storage and the only part
written here.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import hmac
import json
import logging
import math
import mmap
import os
import tempfile
import time
from collections import OrderedDict
from collections.abc import Iterator, Sequence
from typing import Any
from urllib.parse import urlparse

from limits import RateLimitItem, RateLimitItemPerSecond
from limits.aio.storage import SlidingWindowCounterSupport, Storage
from limits.aio.strategies import SlidingWindowCounterRateLimiter
from limits.errors import ConfigurationError
from limits.storage import storage_from_string
from limits.storage.base import TimestampedSlidingWindow
from starlette.types import ASGIApp, Receive, Scope, Send

from service.db import mask_passwords
from service.keys import ApiKey, digest
from service.settings import async_storage

log = logging.getLogger("xrl.ratelimit")

ROW = 24  # bytes per slot: the key's 64-bit hash, its count, its expiry (a float each)


class SharedFileStorage(Storage, SlidingWindowCounterSupport, TimestampedSlidingWindow):
    """`limits` counters in a table in the file `xrl-file:///PATH`, shared by every process
    that opens it (`make_file` makes one); an flock on the file, which the kernel releases when
    its process dies, makes each operation atomic across them.

    A key sits at the slot a 64-bit hash of it picks, or one of the PROBES slots after it. When
    all of those hold other live keys, the one that expires first is replaced: the table never
    grows, whatever a flood of new callers sends.
    """

    STORAGE_SCHEME = ["xrl-file"]
    PROBES = 8

    def __init__(self, uri: str, wrap_exceptions: bool = False, **options: Any):
        super().__init__(uri, wrap_exceptions=wrap_exceptions)
        self.path = urlparse(uri).path
        self.fd = os.open(self.path, os.O_RDWR)
        self.mm = mmap.mmap(self.fd, 0)
        table = memoryview(self.mm)
        self.slots = len(table) // ROW
        self.keys = table[:8 * self.slots].cast("Q")  # per slot: the key's hash, 0 when free
        self.values = table[8 * self.slots:ROW * self.slots].cast("d")  # count, expiry

    @staticmethod
    def make_file(slots: int = 1 << 16, folder: str = "") -> str:
        """A zeroed table in a new file in `folder` (made if missing; empty: the system's
        temporary folder), which the caller removes."""
        if folder:
            os.makedirs(folder, exist_ok=True)
        fd, path = tempfile.mkstemp(prefix="xrl-ratelimit-", dir=folder or None)
        try:
            os.ftruncate(fd, ROW * slots)
        finally:
            os.close(fd)
        return path

    @property
    def base_exceptions(self) -> type[Exception]:
        return OSError

    @contextlib.contextmanager
    def locked(self) -> Iterator[None]:
        fcntl.flock(self.fd, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(self.fd, fcntl.LOCK_UN)

    @staticmethod
    def _hash(key: str) -> int:
        return int.from_bytes(hashlib.blake2b(key.encode(), digest_size=8).digest(),
                              "little") | 1

    def _find(self, h: int, now: float, add: bool) -> int:
        """The slot of the key hashed `h` while it is live, else with `add` a slot for it (its
        count 0), else -1."""
        keys, values = self.keys, self.values
        best = -1
        for probe in range(self.PROBES):
            j = (h + probe) % self.slots
            if keys[j] == h:
                if values[2 * j + 1] > now:
                    return j
                best = j  # its own slot, expired
                break
            if keys[j] == 0:  # slots are never freed: the key is not further on
                best = j
                break
            if best < 0 or values[2 * j + 1] < values[2 * best + 1]:
                best = j  # the first to expire so far
        if not add:
            return -1
        keys[best], values[2 * best], values[2 * best + 1] = h, 0.0, 0.0
        return best

    def _count(self, h: int, now: float) -> tuple[int, float]:
        j = self._find(h, now, add=False)
        return (0, now) if j < 0 else (int(self.values[2 * j]), self.values[2 * j + 1])

    def _incr(self, h: int, expiry: float, amount: int, now: float) -> int:
        j = self._find(h, now, add=True)
        if self.values[2 * j + 1] <= now:
            self.values[2 * j + 1] = now + expiry
        self.values[2 * j] += amount
        return int(self.values[2 * j])

    async def incr(self, key: str, expiry: float, amount: int = 1) -> int:
        with self.locked():
            return self._incr(self._hash(key), expiry, amount, time.time())

    async def get(self, key: str) -> int:
        with self.locked():
            return self._count(self._hash(key), time.time())[0]

    async def get_expiry(self, key: str) -> float:
        with self.locked():
            return self._count(self._hash(key), time.time())[1]

    async def check(self) -> bool:
        return True

    async def reset(self) -> int | None:
        with self.locked():
            now = time.time()
            live = sum(1 for j in range(self.slots) if self.values[2 * j + 1] > now)
            self.mm[:] = bytes(len(self.mm))
            return live

    async def clear(self, key: str) -> None:
        with self.locked():
            j = self._find(self._hash(key), time.time(), add=False)
            if j >= 0:
                self.values[2 * j + 1] = 0.0

    def _window(self, key: str, expiry: int, now: float) -> tuple[int, float, int, float, int]:
        """The sliding window's (previous count, its ttl, current count, its ttl) and the
        current window's hash."""
        previous_key, current_key = self.sliding_window_keys(key, expiry, now)
        current_h = self._hash(current_key)
        previous, _ = self._count(self._hash(previous_key), now)
        current, _ = self._count(current_h, now)
        previous_ttl = (1 - (((now - expiry) / expiry) % 1)) * expiry if previous else 0.0
        current_ttl = (1 - ((now / expiry) % 1)) * expiry + expiry
        return previous, previous_ttl, current, current_ttl, current_h

    async def acquire_sliding_window_entry(self, key: str, limit: int, expiry: int,
                                           amount: int = 1) -> bool:
        if amount > limit:
            return False
        now = time.time()
        with self.locked():  # one lock for the check and the count: no race to undo
            previous, previous_ttl, current, _, current_h = self._window(key, expiry, now)
            if math.floor(previous * previous_ttl / expiry + current) + amount > limit:
                return False
            self._incr(current_h, 2 * expiry, amount, now)
            return True

    async def get_sliding_window(self, key: str, expiry: int) -> tuple[int, float, int, float]:
        with self.locked():
            return self._window(key, expiry, time.time())[:4]

    async def clear_sliding_window(self, key: str, expiry: int) -> None:
        for k in self.sliding_window_keys(key, expiry, time.time()):
            await self.clear(k)


_shared_file = ""


def use_shared_file(path: str) -> None:
    """Make the table in `path` (SharedFileStorage.make_file) this worker process's storage
    when no XRL_RATE_LIMIT_STORAGE is set: service.runtime.serving calls it in each worker
    before the app is made."""
    global _shared_file
    _shared_file = path


def make_storage(uri: str = "") -> Any:
    """The `limits` storage that `uri` names (XRL_RATE_LIMIT_STORAGE: `redis://host:6379`,
    `memcached://...`, `memory://`, the async variants of each), else this machine's workers'
    shared table, else (an app made without `xrl serve`) this process's memory."""
    if not uri:
        return SharedFileStorage(f"xrl-file://{_shared_file}") if _shared_file else \
            storage_from_string("async+memory://")
    variant = async_storage(uri)
    redis = "redis" in urlparse(variant).scheme
    options = {"implementation": "redispy"} if redis else {}  # redis-py, a dependency
    try:
        return storage_from_string(variant, **options)
    except ConfigurationError as e:
        raise ValueError(f"XRL_RATE_LIMIT_STORAGE={mask_passwords(uri)!r}: {e}") from None


def per_minute_item(per_minute: float) -> RateLimitItem:
    """`per_minute` requests a minute, in bursts of up to a sixth of it: that many in a
    window of 60 / 6 seconds (longer for fewer than 6 a minute, so that the rate holds)."""
    burst = max(1, round(per_minute / 6))
    return RateLimitItemPerSecond(burst, max(1, round(60 * burst / per_minute)))


class Limiter:
    """One `limits` sliding-window limiter on one storage, for the rate limit and the
    throttle on failed authentication of an app. A storage that fails lets requests through
    (a broken counter store must not take the service down with it) and says so in the log,
    at most once a minute."""

    def __init__(self, storage: Any):
        self.storage = storage
        self.strategy = SlidingWindowCounterRateLimiter(storage)
        self._warned = -math.inf

    def _failed(self, e: Exception) -> None:
        if time.monotonic() - self._warned > 60:
            self._warned = time.monotonic()
            log.warning("rate limit storage failed (%s: %s); requests are not limited while "
                        "it does", type(e).__name__, mask_passwords(str(e)))

    async def wait(self, item: RateLimitItem, caller: str, take: bool, cost: int = 1) -> float:
        """0 when `caller` may make a request under `item` now (counting it `cost` times, with
        `take`), else the seconds until it may."""
        try:
            check = self.strategy.hit if take else self.strategy.test
            allowed = await check(item, caller, cost=cost)
            if allowed:
                return 0.0
            stats = await self.strategy.get_window_stats(item, caller)
        except Exception as e:  # noqa: BLE001 - whatever the store's client raises
            self._failed(e)
            return 0.0
        return max(0.001, stats.reset_time - time.time())

    async def known(self, key: str) -> bool:
        """Whether the marker `key` is set (a failing storage: yes, as `wait` lets through)."""
        try:
            return bool(await self.storage.get(key))
        except Exception as e:  # noqa: BLE001 - whatever the store's client raises
            self._failed(e)
            return True

    async def mark(self, key: str, expiry: float) -> None:
        """Set the marker `key` for `expiry` seconds from its first setting."""
        try:
            await self.storage.incr(key, int(expiry))
        except Exception as e:  # noqa: BLE001
            self._failed(e)


def client_address(scope: Scope) -> str:
    """The client's address: the peer's, or the one a trusted proxy forwarded (uvicorn puts it
    in the scope when the peer is in XRL_FORWARDED_ALLOW_IPS)."""
    client = scope.get("client")
    return client[0] if client else "-"


def bearer_token(headers: Any) -> str | None:
    """The token of `Authorization: Bearer <token>` (the scheme in any case), else None."""
    header = headers.get("authorization", "") if hasattr(headers, "get") else ""
    scheme, _, token = header.partition(" ")
    token = token.strip()
    return token if scheme.lower() == "bearer" and token else None


def verified_key(headers: Any, keys: Sequence[ApiKey]) -> ApiKey | None:
    """The key of `Authorization: Bearer <key>` when it is one of `keys`, else None. The
    token's SHA-256 is compared with every key's, so timing says nothing about which
    matched (nor how much of it)."""
    token = bearer_token(headers)
    if token is None or not keys:
        return None
    token_digest = digest(token)
    match = None
    for k in keys:
        if hmac.compare_digest(token_digest, k.digest):
            match = k
    return match


KEY_STATE = "xrl.verified_key"
"""Where `verified_key_of` keeps a request's verified key, in the scope's state."""


def verified_key_of(scope: Scope, keys: Sequence[ApiKey]) -> ApiKey | None:
    """`verified_key` of the request's headers, worked out once per request: the first caller
    (the rate limit, before routing; else the route's key check, before the body) keeps it in
    the scope's state, and every later one reads it there."""
    state = scope.setdefault("state", {})
    if KEY_STATE not in state:
        header = None
        for name, value in scope["headers"]:
            if name == b"authorization":
                header = value.decode("latin-1")
                break
        state[KEY_STATE] = verified_key({"authorization": header or ""}, keys)
    key: ApiKey | None = state[KEY_STATE]
    return key


class AuthFailures:
    """Requests with a missing or wrong key, per client address: past `per_minute` (bursts
    of a sixth of it) an address gets 429 on anything that needs a key until its window
    allows again, so keys cannot be guessed at speed.

    A valid key that was already accepted from the address (in the last `KNOWN_S` seconds)
    goes on working while the address is throttled: one client's bad keys do not lock out
    another client behind the same address. Any other key, a right guess included, waits
    like a wrong one: while throttled, a guess learns nothing."""

    KNOWN_S = 600
    """How long a key accepted from an address stays known there (refreshed while in use)."""
    MEMO_S = 60.0
    """How long a worker trusts its own memory of that before asking the storage again."""
    MEMO_SIZE = 10_000

    def __init__(self, per_minute: float, limiter: Limiter):
        self.item = per_minute_item(per_minute)
        self.limiter = limiter
        self._known: OrderedDict[str, float] = OrderedDict()

    async def blocked(self, address: str) -> float:
        """Seconds until `address` may try a key again (0: now)."""
        return await self.limiter.wait(self.item, "authfail:" + address, take=False)

    async def failed(self, address: str) -> None:
        await self.limiter.wait(self.item, "authfail:" + address, take=True)

    async def admits(self, address: str, key: ApiKey) -> float:
        """0 when the valid `key` may be used from `address` now, else the seconds to wait."""
        pair = f"authok:{address}:{key.id}"
        now = time.monotonic()
        if self._known.get(pair, 0.0) > now:
            return 0.0
        # The marker lives in buckets of KNOWN_S seconds, this one's and the last's: a key in
        # use keeps it set (each admission marks the current bucket), an unused one drops out.
        bucket = int(time.time() // self.KNOWN_S)
        wait = await self.blocked(address)
        if wait and not (await self.limiter.known(f"{pair}:{bucket}")
                         or await self.limiter.known(f"{pair}:{bucket - 1}")):
            return wait
        self._known[pair] = now + self.MEMO_S
        self._known.move_to_end(pair)
        while len(self._known) > self.MEMO_SIZE:
            self._known.popitem(last=False)
        await self.limiter.mark(f"{pair}:{bucket}", 2 * self.KNOWN_S)
        return 0.0


class RateLimit:
    """Answer 429 with Retry-After to a caller over `per_minute` requests a minute.

    Callers are told apart by the API key they send when it is a valid one (only a hash of
    it is kept), else by their address: made-up keys all count against their sender's
    address. The limit holds for everything that shares the limiter's storage: the workers of
    one `xrl serve`, or a fleet sharing a Redis. Health checks and metrics are never limited.
    """

    EXEMPT = ("/healthz", "/readyz", "/metrics")

    def __init__(self, app: ASGIApp, per_minute: float, limiter: Limiter,
                 keys: Sequence[ApiKey] = ()):
        self.app = app
        self.keys = keys
        self.per_minute = per_minute
        self.item = per_minute_item(per_minute)
        self.limiter = limiter

    def caller(self, scope: Scope) -> str:
        key = verified_key_of(scope, self.keys)
        return "key:" + key.id if key is not None else "addr:" + client_address(scope)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope["path"] in self.EXEMPT:
            await self.app(scope, receive, send)
            return
        wait = await self.limiter.wait(self.item, self.caller(scope), take=True)
        if wait == 0.0:
            await self.app(scope, receive, send)
            return
        retry = max(1, math.ceil(wait))
        body = json.dumps({"detail": f"rate limit of {self.per_minute:g} requests a minute "
                                     f"exceeded (setting XRL_RATE_LIMIT_PER_MINUTE); retry in "
                                     f"{retry} s"}).encode()
        await send({"type": "http.response.start", "status": 429, "headers": [
            (b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
            (b"retry-after", str(retry).encode())]})
        await send({"type": "http.response.body", "body": body})
