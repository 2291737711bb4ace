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
- past `max_connections` open connections in the worker (XRL_MAX_CONNECTIONS), or
  `max_per_address` from one client address (XRL_MAX_CONNECTIONS_PER_ADDRESS), a new
  connection gets a 503 and is closed at once, so the worker always has descriptors left.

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
        b"connection: close\r\nretry-after: 1\r\ncontent-length: "
        + str(len(_BUSY_BODY)).encode() + b"\r\n\r\n" + _BUSY_BODY)


class GuardedH11Protocol(H11Protocol):
    """H11Protocol with a deadline on headers and caps on connections (see the module)."""

    max_connections = 1000
    max_per_address = 0  # 0: no cap per address
    header_timeout = 10.0
    send_timeout = 60.0
    _per_address: Counter[str] = Counter()

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        self._header_timer: asyncio.TimerHandle | None = None
        self._send_timer: asyncio.TimerHandle | None = None
        self._address = self.client[0] if self.client else "-"
        self._counted = False
        if len(self.connections) > self.max_connections:
            self._refuse("worker")
            return
        if self.max_per_address:
            if self._per_address[self._address] >= self.max_per_address:
                self._refuse("address")
                return
            self._per_address[self._address] += 1
            self._counted = True
        self._arm_header_timer()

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

    def _cancel_header_timer(self) -> None:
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
    """The protocol class with these limits (and its own count of connections per address)."""
    attrs: dict[str, Any] = {"max_connections": max_connections,
                             "max_per_address": max_per_address,
                             "header_timeout": header_timeout, "send_timeout": send_timeout,
                             "_per_address": Counter()}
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
        "limit_concurrency": settings.max_connections,
        "timeout_keep_alive": settings.keep_alive_timeout_s,
        "h11_max_incomplete_event_size": 16 * 1024,  # request line and headers at most
        "proxy_headers": bool(allow),
        "forwarded_allow_ips": allow or None,
    }
