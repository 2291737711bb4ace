"""What a web page could make a browser send: refused before any routing.

A page the developer visits can make their browser send requests to the local server: by
DNS rebinding (a name of the attacker's that resolves to 127.0.0.1, so the page's own origin
reaches the server and reads its answers), or by a plain cross-site form or `fetch` with
`mode: "no-cors"` (a multipart POST needs no CORS preflight, so it reaches a handler, and
only its answer stays hidden). Two checks, in both modes:

- the Host header must name the server as a local client does: localhost, 127.0.0.1, ::1,
  the address the connection came in on, or a name of XRL_ALLOWED_HOSTS; else 400. With API
  keys and no names set, any host (the keys guard the writes, and a deployment's public name
  is not known here). A request without a Host header (HTTP/1.0) comes from no browser.
- POST, PUT, PATCH and DELETE with an `Origin` other than the server's own (the Host header's
  host and port) or one of XRL_ALLOWED_ORIGINS, or with `Sec-Fetch-Site: cross-site`, are
  refused with 403. Browsers send `Origin` with every such request, the service's own pages
  included (same origin); robots calling over HTTP send neither header.
"""

from __future__ import annotations

import json
from urllib.parse import urlsplit

from starlette.types import ASGIApp, Receive, Scope, Send

LOOPBACK_NAMES = frozenset({"localhost", "127.0.0.1", "::1"})
UNSAFE = frozenset({"POST", "PUT", "PATCH", "DELETE"})
_DEFAULT_PORT = {"http": 80, "https": 443}


def split_host(value: str) -> tuple[str, int | None] | None:
    """The host (lower case, IPv6 without brackets) and port of a Host header; None when it
    is not one."""
    value = value.strip().lower()
    if value.startswith("["):
        host, sep, rest = value[1:].partition("]")
        if not sep or (rest and not rest.startswith(":")):
            return None
        port_text = rest[1:] if rest else ""
    else:
        host, _, port_text = value.partition(":")
        if ":" in port_text:
            return None  # an IPv6 address needs its brackets
    if not host:
        return None
    if not port_text:
        return host, None
    if not port_text.isdigit() or not 0 < int(port_text) < 65536:
        return None
    return host, int(port_text)


def _origin(value: str) -> tuple[str, str, int] | None:
    """The scheme, host and port (the scheme's default when none is written) of an Origin."""
    try:
        parts = urlsplit(value.strip())
        port = parts.port
    except ValueError:
        return None
    scheme = parts.scheme.lower()
    if scheme not in _DEFAULT_PORT or not parts.hostname or parts.path not in ("", "/"):
        return None
    return scheme, parts.hostname, port or _DEFAULT_PORT[scheme]


def same_origin(origin: str, host: str) -> bool:
    """Whether `origin` names the host and port of the Host header `host` (without a port:
    its scheme's default, which a proxy in front would have left out)."""
    o, h = _origin(origin), split_host(host)
    if o is None or h is None:
        return False
    scheme, o_host, o_port = o
    h_host, h_port = h
    return o_host == h_host and o_port == (h_port or _DEFAULT_PORT[scheme])


class SameOrigin:
    """Refuse requests that name another host (400), and unsafe ones sent by another site's
    page (403); see the module. `hosts`: the names allowed besides the loopback ones and the
    server's own address, None for any; `origins`: other origins whose pages may write."""

    def __init__(self, app: ASGIApp, hosts: frozenset[str] | None,
                 origins: frozenset[str] = frozenset()):
        self.app = app
        self.hosts = None if hosts is None else LOOPBACK_NAMES | hosts
        self.origins = origins

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        host = origin = fetch_site = None
        for name, value in scope["headers"]:
            if name == b"host":
                host = value.decode("latin-1")
            elif name == b"origin":
                origin = value.decode("latin-1")
            elif name == b"sec-fetch-site":
                fetch_site = value.decode("latin-1").strip().lower()
        if host is not None and self.hosts is not None and not self._trusted(host, scope):
            await _refuse(send, 400, f"the Host header names {host[:100]!r}, which this "
                          "server does not answer to: localhost, 127.0.0.1, ::1 or a name of "
                          "the setting XRL_ALLOWED_HOSTS")
            return
        if scope["method"] in UNSAFE and (origin is not None or fetch_site == "cross-site"):
            allowed = origin is not None and (
                origin.strip().lower().rstrip("/") in self.origins
                or (host is not None and same_origin(origin, host)))
            if not allowed:
                where = f"from {origin[:100]!r}" if origin is not None else "from another site"
                await _refuse(send, 403, f"a {scope['method']} sent by a web page {where} is "
                              "refused: only the server's own pages, robots (no Origin "
                              "header) and the origins of the setting XRL_ALLOWED_ORIGINS "
                              "may write")
                return
        await self.app(scope, receive, send)

    def _trusted(self, host: str, scope: Scope) -> bool:
        parts = split_host(host)
        if parts is None:
            return False
        name = parts[0]
        assert self.hosts is not None
        if name in self.hosts:
            return True
        # The address the client connected to (an IP literal under uvicorn): a name no DNS
        # answer can rebind.
        server = scope.get("server")
        return server is not None and name == str(server[0]).lower()


async def _refuse(send: Send, status: int, detail: str) -> None:
    body = json.dumps({"detail": detail}).encode()
    await send({"type": "http.response.start", "status": status,
                "headers": [(b"content-type", b"application/json"),
                            (b"content-length", str(len(body)).encode()),
                            (b"connection", b"close")]})
    await send({"type": "http.response.body", "body": body})
