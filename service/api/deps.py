"""Shared dependencies: settings, the session policy (`Db`), the agent cache, API-key checks."""

from __future__ import annotations

import math
from collections.abc import Callable, Coroutine
from typing import Annotated, Any, Concatenate, ParamSpec, TypeVar

from fastapi import Depends, Path, Request, params
from fastapi.routing import APIRoute
from sqlalchemy.orm import Session, sessionmaker
from starlette.concurrency import run_in_threadpool
from starlette.responses import Response

from service import errors
from service.explain.cache import AgentCache
from service.runtime.ratelimit import AuthFailures, client_address, verified_key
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


async def check_key(request: Request, settings: Settings) -> None:
    keys = settings.keys
    if not keys:
        return  # local mode: the server only listens on 127.0.0.1
    failures: AuthFailures | None = getattr(request.app.state, "auth_failures", None)
    address = client_address(request.scope)
    if failures is not None and (wait := await failures.blocked(address)):
        raise errors.TooManyAuthFailures(max(1, math.ceil(wait)))
    if verified_key(request.headers, keys) is not None:
        return
    if failures is not None:
        await failures.failed(address)
    scheme, _, token = request.headers.get("authorization", "").partition(" ")
    if scheme.lower() != "bearer" or not token:
        raise errors.Unauthorized("this endpoint needs an API key: send the header "
                                  "`Authorization: Bearer <key>`")
    raise errors.Unauthorized("the API key is not valid")


async def require_write_key(request: Request) -> None:
    await check_key(request, request.app.state.settings)


async def require_read_key(request: Request) -> None:
    # The settings straight from the app, not through SettingsDep: one dependency fewer to
    # solve on every read, /explain's included.
    settings: Settings = request.app.state.settings
    if settings.read_requires_key:
        await check_key(request, settings)


WriteAuth = Depends(require_write_key)
ReadAuth = Depends(require_read_key)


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
        calls = {d.call for d in self.dependant.dependencies}
        write, read = require_write_key in calls, require_read_key in calls
        json_body = bool(self.dependant.body_params) and not any(
            isinstance(f.field_info, params.Form | params.File)
            for f in self.dependant.body_params)
        if not (write or read or json_body):
            return handler

        async def key_first(request: Request) -> Response:
            settings: Settings = request.app.state.settings
            if write or (read and settings.read_requires_key):
                await check_key(request, settings)
            content_type = request.headers.get("content-type")
            if json_body and content_type is not None and not _is_json(content_type):
                raise errors.UnsupportedMediaType(
                    f"the body must be JSON (Content-Type: application/json), not "
                    f"{content_type.partition(';')[0].strip()[:100]!r}")
            return await handler(request)

        return key_first
