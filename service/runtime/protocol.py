"""The limits uvicorn lacks against slow and greedy clients, around its own HTTP protocol.

uvicorn closes a keep-alive connection that stays idle (`timeout_keep_alive`) and answers 503
past `limit_concurrency`, but a connection that never finishes its request line and headers
is held for ever (each byte that arrives cancels the keep-alive timer), its headers may grow
without bound on the httptools parser, and every connection accepted takes a file descriptor
until the process has none left. `GuardedProtocol` is an asyncio protocol that holds
uvicorn's (`Config(http=...)` takes its class: `SettingsProtocol`) and passes every
event on to it, unchanged; it subclasses nothing of uvicorn's and reads none of its
attributes. It watches the bytes with a parser of its own (httptools', in C: the request's
head is parsed twice, a microsecond) and:

- closes a connection whose request line and headers are not all in `header_timeout` seconds
  after it opened, or after the first byte of its next request (XRL_HEADER_TIMEOUT_S); the
  idle time between requests is uvicorn's keep-alive timeout;
- answers 431 and closes a connection whose request line and headers pass `max_head_bytes`
  (16 KiB, as h11's limit; counted as the parser hands them over, so a head that arrives in
  one read may pass it by what that read holds);
- aborts a connection whose client takes nothing of a response for `send_timeout` seconds
  (its socket's buffers full; XRL_SEND_TIMEOUT_S): a client that asks and never reads cannot
  hold an answer in the worker's memory;
- past `max_per_address` connections from one client address
  (XRL_MAX_CONNECTIONS_PER_ADDRESS), answers a new connection 503 and closes it at once;
- past `max_connections` open connections in the worker (XRL_MAX_CONNECTIONS), closes the one
  that has waited longest for a request's headers (`HeaderWaiters`) for the new one:
  slow-header clients on several addresses, which together fill the worker, give way to
  whoever comes next, and a client that sends its request at once is served. Only when no
  connection is waiting (all are busy with requests) does the new one get the 503. Either
  way the worker always has descriptors left.

The protocol underneath is httptools' (uvicorn's fast one); h11's (pure Python) is about half
as fast on the same app (docs/benchmarks.md, `bench/http_load.py`).
"""

from __future__ import annotations

import asyncio
from collections import Counter
from typing import Any

import httptools
from uvicorn.config import HTTP_PROTOCOLS
from uvicorn.importer import import_from_string

from service.runtime.observability import CONNECTIONS_REFUSED, child


def _answer(status: str, detail: str) -> bytes:
    body = ('{"detail": "' + detail + '"}').encode()
    return (f"HTTP/1.1 {status}\r\ncontent-type: application/json\r\nconnection: close\r\n"
            "retry-after: 1\r\nx-content-type-options: nosniff\r\n"
            f"content-length: {len(body)}\r\n\r\n").encode() + body


BUSY = _answer("503 Service Unavailable",
               "the server has too many open connections; retry shortly")
HEAD_TOO_LARGE = _answer("431 Request Header Fields Too Large",
                         "the request line and headers are larger than 16384 bytes")
MAX_HEAD_BYTES = 16 * 1024


class HeaderWaiters:
    """The connections of one worker waiting for a request's headers, in the order they
    began to wait (opened, or began their next request): the oldest is the one to close when
    the worker is full. A client that sends its request at once waits milliseconds, one that
    trickles its headers waits up to XRL_HEADER_TIMEOUT_S, so it is the trickler that goes,
    from whichever address."""

    def __init__(self) -> None:
        self._waiting: dict[Any, None] = {}  # a dict keeps the order of insertion

    def waiting(self, connection: Any) -> None:
        self._waiting.pop(connection, None)
        self._waiting[connection] = None

    def done(self, connection: Any) -> None:
        self._waiting.pop(connection, None)

    def oldest(self) -> Any | None:
        return next(iter(self._waiting), None)


class Guards:
    """One worker's limits and its counts: connections open, per address, waiting."""

    def __init__(self, max_connections: int = 1000, max_per_address: int = 0,
                 header_timeout: float = 10.0, send_timeout: float = 60.0,
                 max_head_bytes: int = MAX_HEAD_BYTES):
        self.max_connections, self.max_per_address = max_connections, max_per_address
        self.header_timeout, self.send_timeout = header_timeout, send_timeout
        self.max_head_bytes = max_head_bytes
        self.open = 0
        self.per_address: Counter[str] = Counter()
        self.waiters = HeaderWaiters()


class GuardedProtocol(asyncio.Protocol):
    """uvicorn's HTTP protocol (`inner_class`) with the limits of the module (`guards`)."""

    guards: Guards
    inner_class: type[asyncio.Protocol]

    def __init__(self, config: Any, server_state: Any, app_state: dict[str, Any],
                 _loop: asyncio.AbstractEventLoop | None = None):
        # As uvicorn's server makes its protocol (uvicorn.Server's create_protocol).
        self.inner = self.inner_class(config=config, server_state=server_state,  # type: ignore[call-arg]
                                      app_state=app_state, _loop=_loop)
        self.loop = _loop or asyncio.get_event_loop()
        self.transport: asyncio.Transport | None = None
        self.parser: httptools.HttpRequestParser | None = httptools.HttpRequestParser(self)
        self.address = "-"
        self.made = False  # counted, and the inner protocol told
        self.refused = False  # answered by the limits and closing: nothing more goes in
        self.in_head = False  # between a request's first byte and the end of its headers
        self.head_bytes = 0  # the pieces of the head so far
        self.head_raw = 0  # the bytes of the chunks that began inside the head
        self.head_ended = False  # a head ended in the chunk being parsed
        self.header_timer: asyncio.TimerHandle | None = None
        self.send_timer: asyncio.TimerHandle | None = None

    # --- asyncio.Protocol: each event to the limits, then on to uvicorn's protocol ---

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        g = self.guards
        self.transport = transport  # type: ignore[assignment]
        peer = transport.get_extra_info("peername")
        if isinstance(peer, tuple | list) and len(peer) >= 2:
            self.address = str(peer[0])
        if g.max_per_address and g.per_address[self.address] >= g.max_per_address:
            self._refuse("address")
            return
        if g.open >= g.max_connections:
            oldest = g.waiters.oldest()
            if oldest is None:
                self._refuse("worker")
                return
            oldest._give_way()
        g.open += 1
        if g.max_per_address:
            g.per_address[self.address] += 1
        self.made = True
        self.inner.connection_made(transport)
        self._wait_for_head()

    def data_received(self, data: bytes) -> None:
        if self.refused:
            return
        if self.parser is not None:
            # The head's size: its pieces as the parser hands them over (the request line,
            # each header), and a chunk that began inside a head counted whole while the head
            # goes on (a header that never ends is counted as it grows).
            inside = self.in_head
            self.head_ended = False
            try:
                self.parser.feed_data(data)
            except httptools.HttpParserUpgrade:
                # Served as plain HTTP (no WebSockets: ws="none"); what follows is watched as
                # a new request, so an Upgrade header cannot switch the limits off.
                self.parser = httptools.HttpRequestParser(self)
            except httptools.HttpParserError:
                self.parser = None  # uvicorn's parser answers it (400)
            if self.in_head and inside and not self.head_ended:
                self.head_raw += len(data)
            too_large = max(self.head_bytes, self.head_raw) > self.guards.max_head_bytes
            if too_large:
                self._refuse("header size", HEAD_TOO_LARGE)
                return
        self.inner.data_received(data)

    def eof_received(self) -> bool | None:
        return self.inner.eof_received() if self.made and not self.refused else None

    def pause_writing(self) -> None:
        if self.made:
            self.inner.pause_writing()
            if self.send_timer is None:
                self.send_timer = self.loop.call_later(self.guards.send_timeout,
                                                       self._not_reading)

    def resume_writing(self) -> None:
        self._cancel_send_timer()
        if self.made:
            self.inner.resume_writing()

    def connection_lost(self, exc: Exception | None) -> None:
        self._cancel_header_timer()
        self._cancel_send_timer()
        if self.made:
            self._forget(exc)

    def _forget(self, exc: Exception | None) -> None:
        """This connection no longer counts, and uvicorn's protocol is told it is lost (it
        closes the transport, and leaves the server's connections at once: its own cap,
        `limit_concurrency`, must not count a connection that gave way)."""
        self.made = False
        g = self.guards
        g.open -= 1
        if g.max_per_address:
            g.per_address[self.address] -= 1
            if g.per_address[self.address] <= 0:
                del g.per_address[self.address]
        self.parser = None
        self.inner.connection_lost(exc)

    # --- the parser's callbacks (httptools calls those it finds) ---

    def on_message_begin(self) -> None:
        self.in_head, self.head_bytes, self.head_raw = True, 0, 0
        if self.header_timer is None:  # a connection just opened has its deadline already
            self._wait_for_head()

    def on_url(self, url: bytes) -> None:
        self.head_bytes += len(url) + 16  # with the method and version

    def on_header(self, name: bytes, value: bytes) -> None:
        self.head_bytes += len(name) + len(value) + 4

    def on_headers_complete(self) -> None:
        self.in_head, self.head_ended = False, True
        self._cancel_header_timer()

    # --- the limits ---

    def _wait_for_head(self) -> None:
        self._cancel_header_timer()
        self.header_timer = self.loop.call_later(self.guards.header_timeout, self._head_late)
        self.guards.waiters.waiting(self)

    def _cancel_header_timer(self) -> None:
        self.guards.waiters.done(self)
        if self.header_timer is not None:
            self.header_timer.cancel()
            self.header_timer = None

    def _head_late(self) -> None:
        self.header_timer = None
        self.guards.waiters.done(self)
        if self.transport is not None and not self.transport.is_closing():
            child(CONNECTIONS_REFUSED, "header timeout").inc()
            self.transport.close()

    def _give_way(self) -> None:
        """Close this connection, still waiting for its headers, for a newer one (with the
        503 a refused one gets: a client that was only slow retries)."""
        self._cancel_header_timer()
        self._refuse("evicted")

    def _refuse(self, why: str, answer: bytes = BUSY) -> None:
        child(CONNECTIONS_REFUSED, why).inc()
        self._cancel_header_timer()
        self.refused, self.parser = True, None
        if self.transport is not None:
            self.transport.write(answer)  # close() sends what was written first
            if self.made:
                self._forget(None)
            else:
                self.transport.close()

    def _cancel_send_timer(self) -> None:
        if self.send_timer is not None:
            self.send_timer.cancel()
            self.send_timer = None

    def _not_reading(self) -> None:
        self.send_timer = None
        child(CONNECTIONS_REFUSED, "send timeout").inc()
        if self.transport is not None:
            self.transport.abort()  # close() would wait for the buffer to drain: never


class SettingsProtocol(GuardedProtocol):
    """GuardedProtocol with the limits and the parser of this process's settings
    (service.settings.get_settings), made on its first connection: a class uvicorn's own
    worker processes can be handed (by name) and each sets up for itself."""

    def __init__(self, *args: Any, **kwargs: Any):
        cls = type(self)
        if "guards" not in cls.__dict__:
            from service.settings import get_settings

            settings = get_settings()
            cls.guards = Guards(settings.max_connections, settings.max_connections_per_address,
                                settings.header_timeout_s, settings.send_timeout_s)
            cls.inner_class = import_from_string(HTTP_PROTOCOLS[settings.http_protocol])
        super().__init__(*args, **kwargs)


def raise_file_limit(needed: int) -> None:
    """Raise this process's soft limit on open files towards `needed` (up to the hard limit),
    so that the connection cap, not the descriptors, is what runs out first."""
    try:
        import resource
    except ImportError:  # pragma: no cover - not POSIX
        return
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    target = needed if hard == resource.RLIM_INFINITY else min(needed, hard)
    if soft != resource.RLIM_INFINITY and soft < target:
        resource.setrlimit(resource.RLIMIT_NOFILE, (target, hard))


def uvicorn_options(settings: Any) -> dict[str, Any]:
    """The keyword arguments of uvicorn.Config / uvicorn.run that carry the service's
    connection limits (the settings', `settings` being get_settings()), on uvicorn's httptools
    protocol (XRL_HTTP_PROTOCOL=h11: its pure-Python one, for comparison) and uvloop."""
    raise_file_limit(2 * settings.max_connections + 256)
    allow = [a.strip() for a in settings.forwarded_allow_ips.split(",") if a.strip()]
    return {
        "http": SettingsProtocol,
        "loop": "uvloop",
        "ws": "none",  # no WebSocket routes: an upgrade would hand the connection elsewhere
        # One above our cap: uvicorn answers 503 to every request once this many connections
        # are open, and ours (closing a slow-header connection for a new one) must act first.
        "limit_concurrency": settings.max_connections + 1,
        "timeout_keep_alive": settings.keep_alive_timeout_s,
        "h11_max_incomplete_event_size": MAX_HEAD_BYTES,  # the same limit on h11
        "proxy_headers": bool(allow),
        "forwarded_allow_ips": allow or None,
    }
