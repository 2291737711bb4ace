"""uvicorn's HTTP/1.1 protocol (h11) with what it lacks against slow and greedy clients.

uvicorn closes a keep-alive connection that stays idle (`timeout_keep_alive`) and answers 503
past `limit_concurrency`, but a connection that never finishes its request line and headers
is held for ever (each byte that arrives cancels the keep-alive timer), and every connection
accepted takes a file descriptor until the process has none left. Here:

- a connection whose request line and headers are not all in `header_timeout` seconds after
  it opened, or after its last response, is closed (XRL_HEADER_TIMEOUT_S);
- a connection whose client takes nothing of a response for `send_timeout` seconds (its
  socket's buffers full) is aborted (XRL_SEND_TIMEOUT_S): a client that asks and never
  reads cannot hold an answer in the worker's memory;
- past `max_per_address` connections from one client address
  (XRL_MAX_CONNECTIONS_PER_ADDRESS), a new connection gets a 503 and is closed at once;
- past `max_connections` open connections in the worker (XRL_MAX_CONNECTIONS), a new
  connection closes the one that has waited longest for a request's headers
  (`HeaderWaiters`): slow-header clients on several addresses, which together fill the
  worker, give way to whoever comes next, and a client that sends its request at once is
  served. Only when no connection is waiting (all are busy with requests) does the new one
  get the 503. Either way the worker always has descriptors left.

`configured(...)` makes the class `uvicorn.Config(http=...)` takes.
"""

from __future__ import annotations

import asyncio
from collections import Counter
from typing import Any

import h11
from uvicorn.protocols.http.h11_impl import H11Protocol

from service.runtime.observability import CONNECTIONS_REFUSED, child

_BUSY_BODY = b'{"detail": "the server has too many open connections; retry shortly"}'
BUSY = (b"HTTP/1.1 503 Service Unavailable\r\ncontent-type: application/json\r\n"
        b"connection: close\r\nretry-after: 1\r\nx-content-type-options: nosniff\r\n"
        b"content-length: "
        + str(len(_BUSY_BODY)).encode() + b"\r\n\r\n" + _BUSY_BODY)


class HeaderWaiters:
    """The connections of one worker waiting for a request's headers, in the order they
    began to wait (opened, or finished their last response): the oldest is the one to close
    when the worker is full. A client that sends its request at once waits milliseconds, one
    that trickles its headers waits up to XRL_HEADER_TIMEOUT_S, so it is the trickler that
    goes, from whichever address."""

    def __init__(self) -> None:
        self._waiting: dict[Any, None] = {}  # a dict keeps the order of insertion

    def waiting(self, connection: Any) -> None:
        self._waiting.pop(connection, None)
        self._waiting[connection] = None

    def done(self, connection: Any) -> None:
        self._waiting.pop(connection, None)

    def oldest(self) -> Any | None:
        return next(iter(self._waiting), None)


class GuardedH11Protocol(H11Protocol):
    """H11Protocol with a deadline on headers and caps on connections (see the module)."""

    max_connections = 1000
    max_per_address = 0  # 0: no cap per address
    header_timeout = 10.0
    send_timeout = 60.0
    _per_address: Counter[str] = Counter()
    _waiters = HeaderWaiters()

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        self._header_timer: asyncio.TimerHandle | None = None
        self._send_timer: asyncio.TimerHandle | None = None
        self._address = self.client[0] if self.client else "-"
        self._counted = False
        if self.max_per_address:
            if self._per_address[self._address] >= self.max_per_address:
                self._refuse("address")
                return
            self._per_address[self._address] += 1
            self._counted = True
        if len(self.connections) > self.max_connections:
            oldest = self._waiters.oldest()
            if oldest is None:
                self._refuse("worker")
                return
            oldest._give_way()
        self._arm_header_timer()

    def _give_way(self) -> None:
        """Close this connection, still waiting for its headers, for a newer one (with the
        503 a refused one gets: a client that was only slow retries)."""
        self._cancel_header_timer()
        self._refuse("evicted")

    def _refuse(self, why: str) -> None:
        child(CONNECTIONS_REFUSED, why).inc()
        self.connections.discard(self)  # not counted against the others while it closes
        self.transport.write(BUSY)
        self.transport.close()

    def data_received(self, data: bytes) -> None:
        super().data_received(data)
        if self.conn.their_state is not h11.IDLE:  # the request line and headers are in
            self._cancel_header_timer()

    def on_response_complete(self) -> None:
        super().on_response_complete()
        if not self.transport.is_closing() and self.conn.their_state is h11.IDLE:
            self._arm_header_timer()  # the next request's headers have the same deadline

    def pause_writing(self) -> None:
        super().pause_writing()
        if getattr(self, "_send_timer", None) is None:
            self._send_timer = self.loop.call_later(self.send_timeout, self._not_reading)

    def resume_writing(self) -> None:
        self._cancel_send_timer()
        super().resume_writing()

    def _cancel_send_timer(self) -> None:
        timer = getattr(self, "_send_timer", None)
        if timer is not None:
            timer.cancel()
            self._send_timer = None

    def _not_reading(self) -> None:
        self._send_timer = None
        child(CONNECTIONS_REFUSED, "send timeout").inc()
        self.transport.abort()  # close() would wait for the buffer to drain: never

    def connection_lost(self, exc: Exception | None) -> None:
        self._cancel_header_timer()
        self._waiters.done(self)
        self._cancel_send_timer()
        if getattr(self, "_counted", False):
            self._counted = False
            self._per_address[self._address] -= 1
            if self._per_address[self._address] <= 0:
                del self._per_address[self._address]
        super().connection_lost(exc)

    def _arm_header_timer(self) -> None:
        self._cancel_header_timer()
        self._header_timer = self.loop.call_later(self.header_timeout, self._headers_late)
        self._waiters.waiting(self)

    def _cancel_header_timer(self) -> None:
        self._waiters.done(self)
        timer = getattr(self, "_header_timer", None)
        if timer is not None:
            timer.cancel()
            self._header_timer = None

    def _headers_late(self) -> None:
        self._header_timer = None
        if self.conn.their_state is h11.IDLE and not self.transport.is_closing():
            child(CONNECTIONS_REFUSED, "header timeout").inc()
            self.transport.close()


def configured(max_connections: int, max_per_address: int, header_timeout: float,
               send_timeout: float = 60.0) -> type[GuardedH11Protocol]:
    """The protocol class with these limits (and its own count of connections per address,
    and of those waiting for headers)."""
    attrs: dict[str, Any] = {"max_connections": max_connections,
                             "max_per_address": max_per_address,
                             "header_timeout": header_timeout, "send_timeout": send_timeout,
                             "_per_address": Counter(), "_waiters": HeaderWaiters()}
    return type("ConfiguredH11Protocol", (GuardedH11Protocol,), attrs)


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
    connection limits (service.settings.Settings)."""
    raise_file_limit(2 * settings.max_connections + 256)
    allow = [a.strip() for a in settings.forwarded_allow_ips.split(",") if a.strip()]
    return {
        "http": configured(settings.max_connections, settings.max_connections_per_address,
                           settings.header_timeout_s, settings.send_timeout_s),
        # One above our cap: uvicorn answers 503 to every request once this many connections
        # are open, and ours (closing a slow-header connection for a new one) must act first.
        "limit_concurrency": settings.max_connections + 1,
        "timeout_keep_alive": settings.keep_alive_timeout_s,
        "h11_max_incomplete_event_size": 16 * 1024,  # request line and headers at most
        "proxy_headers": bool(allow),
        "forwarded_allow_ips": allow or None,
    }
