"""Shared dependencies: settings, the session policy (`Db`), the agent cache, API-key checks."""

from __future__ import annotations

import math
from collections.abc import Callable, Coroutine
from typing import Annotated, Any, Concatenate, Literal, ParamSpec, TypeVar

from fastapi import Depends, Path, Request, params
from fastapi.routing import APIRoute
from sqlalchemy.orm import Session, sessionmaker
from starlette.concurrency import run_in_threadpool
from starlette.responses import Response

from service import errors
from service.explain.cache import AgentCache
from service.keys import LOCAL, ApiKey, KeyRing, Role
from service.runtime.ratelimit import AuthFailures, bearer_token, client_address, verified_key_of
from service.schemas import NAME_PATTERN
from service.settings import Settings

P = ParamSpec("P")
T = TypeVar("T")


async def get_app_settings(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


class Db:
    """The session policy of every route: `run(fn, *args)` calls `fn(session, *args)` in the
    thread pool, the session opened, used and closed in that one trip (closing it hands its
    connection back, which may talk to the database). A trip costs about as much as a small
    query, so a route makes one."""

    def __init__(self, sessions: sessionmaker[Session]):
        self.sessions = sessions

    async def run(self, fn: Callable[Concatenate[Session, P], T], *args: P.args,
                  **kwargs: P.kwargs) -> T:
        def call() -> T:
            with self.sessions() as session:
                return fn(session, *args, **kwargs)

        return await run_in_threadpool(call)


async def get_db(request: Request) -> Db:
    db: Db = request.app.state.db
    return db


async def get_cache(request: Request) -> AgentCache:
    cache: AgentCache = request.app.state.cache
    return cache


# Names in paths, held to the names' own pattern (which caps them at 64 characters and
# leaves out NUL) before any query, cache or file: a name that cannot exist is a 422.
AgentPath = Annotated[str, Path(max_length=64, pattern=NAME_PATTERN,
                                description="The agent's name.")]
StudyPath = Annotated[str, Path(max_length=64, pattern=NAME_PATTERN,
                                description="The study's name: letters, digits, . _ -")]

SettingsDep = Annotated[Settings, Depends(get_app_settings)]
DbDep = Annotated[Db, Depends(get_db)]
CacheDep = Annotated[AgentCache, Depends(get_cache)]


def _key_ring(request: Request) -> KeyRing:
    ring: KeyRing = request.app.state.keys
    return ring


async def check_key(request: Request, required: bool = True) -> ApiKey | None:
    """Who sends the request: its verified key, LOCAL in local mode, or None (no key, where
    `required` is false). A wrong key is a 401 wherever it is sent, a missing one where a key
    is `required`; both count against the address (XRL_AUTH_FAILURES_PER_MINUTE). Checked
    once per request (KeyFirstRoute, before the body), kept in `request.state.key`; the key
    itself is verified once per request (`verified_key_of`: the rate limit, when on, has
    verified it already)."""
    ring = _key_ring(request)
    if not ring:
        return LOCAL  # local mode: the server only listens on loopback addresses
    failures: AuthFailures | None = getattr(request.app.state, "auth_failures", None)
    address = client_address(request.scope)
    key = verified_key_of(request.scope, ring.keys)
    if key is not None:
        if failures is not None and (wait := await failures.admits(address, key)):
            raise errors.TooManyAuthFailures(max(1, math.ceil(wait)))
        return key
    if not required and bearer_token(request.headers) is None:
        return None
    if failures is not None:
        if wait := await failures.blocked(address):
            raise errors.TooManyAuthFailures(max(1, math.ceil(wait)))
        await failures.failed(address)
    if bearer_token(request.headers) is None:
        raise errors.Unauthorized("this endpoint needs an API key: send the header "
                                  "`Authorization: Bearer <key>`")
    raise errors.Unauthorized("the API key is not valid")


def caller(request: Request) -> ApiKey | None:
    """The request's key as KeyFirstRoute checked it (None: none sent, where none was needed)."""
    key: ApiKey | None = getattr(request.state, "key", None)
    return key


def allow(request: Request, role: Role, agent: str | None, why: str = "") -> ApiKey:
    """The request's key when it has `role` on `agent` (None: every agent); else 401 without a
    key and 403 with one that lacks it. `why` says what needs the role."""
    key = caller(request)
    needs = f"{why} needs" if why else "this needs"
    on = f"agent {agent!r}" if agent is not None else "every agent"
    if key is None:
        raise errors.Unauthorized(f"{needs} an API key with the {role} role on {on}: send the "
                                  "header `Authorization: Bearer <key>`")
    if not key.can(role, agent):
        raise errors.Forbidden(f"{needs} the {role} role on {on}; {key.describe()} has not")
    return key


def may(request: Request, role: Role, agent: str) -> bool:
    """Whether the request's key has `role` on `agent` (local mode: yes)."""
    key = caller(request)
    return key is not None and key.can(role, agent)


AgentFrom = Literal["path", "handler", "any"]


class Needs:
    """A route's key: `role` on the agent its path names (`path`), on an agent the handler
    finds in the body or the database (`handler`: it calls `allow` then), or on some agent
    (`any`). A `read` needs a key only with XRL_READ_REQUIRES_KEY, unless the route is a
    `write` (a rating); without one, a key sent is still checked (a study's participants
    bring their token in the body instead).

    KeyFirstRoute checks it before the body is read; as a dependency (the OpenAPI document,
    a route of another class) it checks the same, once."""

    def __init__(self, role: Role | None, agent: AgentFrom, write: bool = False):
        self.role, self.agent, self.write = role, agent, write

    def required(self, settings: Settings) -> bool:
        return self.role is not None and (self.write or self.role != "read"
                                          or settings.read_requires_key)

    async def check(self, request: Request) -> None:
        settings: Settings = request.app.state.settings
        required = self.required(settings)
        key = await check_key(request, required)
        request.state.key = key
        if not required or self.role is None:
            return
        if self.agent == "path":
            allow(request, self.role, request.path_params.get("name"))
        elif self.agent == "any" and (key is None or not key.can_some(self.role)):
            allow(request, self.role, None)

    async def __call__(self, request: Request) -> None:
        if not hasattr(request.state, "key"):
            await self.check(request)


# The routes' keys. Roles (service.keys): read; robot (statements, outcomes, the live view);
# manage (agents, versions, aliases, studies, exports).
ReadAuth = Depends(Needs("read", "path"))
ReadAnyAuth = Depends(Needs("read", "any"))
ReadHandlerAuth = Depends(Needs("read", "handler"))
ReadWriteAuth = Depends(Needs("read", "handler", write=True))
RobotAuth = Depends(Needs("robot", "path"))
ManageAuth = Depends(Needs("manage", "path"))
ManageHandlerAuth = Depends(Needs("manage", "handler"))
KeyOrTokenAuth = Depends(Needs("read", "handler"))
"""A study participant's: their token in the body, or a key (the handler tells which)."""


def _is_json(content_type: str) -> bool:
    kind = content_type.partition(";")[0].strip().lower()
    return kind == "application/json" or (kind.startswith("application/")
                                          and kind.endswith("+json"))


class KeyFirstRoute(APIRoute):
    """A route whose API key is checked before its body is read and parsed: a request without
    a valid key costs a header lookup, whatever body it sends. (FastAPI reads the body before
    it solves dependencies; the dependency stays, for the OpenAPI document and direct calls.)
    A route that takes a JSON body refuses another declared content type with 415, as
    plainly as it refuses a bad key."""

    def get_route_handler(self) -> Callable[[Request], Coroutine[Any, Any, Response]]:
        handler = super().get_route_handler()
        needs = next((d.call for d in self.dependant.dependencies if isinstance(d.call, Needs)),
                     None)
        json_body = bool(self.dependant.body_params) and not any(
            isinstance(f.field_info, params.Form | params.File)
            for f in self.dependant.body_params)
        if not (needs or json_body):
            return handler

        async def key_first(request: Request) -> Response:
            if needs is not None:
                await needs.check(request)
            content_type = request.headers.get("content-type")
            if json_body and content_type is not None and not _is_json(content_type):
                raise errors.UnsupportedMediaType(
                    f"the body must be JSON (Content-Type: application/json), not "
                    f"{content_type.partition(';')[0].strip()[:100]!r}")
            return await handler(request)

        return key_first
