"""Shared dependencies: settings, the session policy (`Db`), the agent cache, API-key checks."""

from __future__ import annotations

import hmac
from collections.abc import Callable
from typing import Annotated, Concatenate, ParamSpec, TypeVar

from fastapi import Depends, Request
from sqlalchemy.orm import Session, sessionmaker
from starlette.concurrency import run_in_threadpool

from service import errors
from service.explain.cache import AgentCache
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


SettingsDep = Annotated[Settings, Depends(get_app_settings)]
DbDep = Annotated[Db, Depends(get_db)]
CacheDep = Annotated[AgentCache, Depends(get_cache)]


def check_key(request: Request, settings: Settings) -> None:
    keys = settings.keys
    if not keys:
        return  # local mode: the server only listens on 127.0.0.1
    header = request.headers.get("authorization", "")
    scheme, _, token = header.partition(" ")
    if scheme.lower() != "bearer" or not token:
        raise errors.Unauthorized("this endpoint needs an API key: send the header "
                                  "`Authorization: Bearer <key>`")
    ok = False
    for k in keys:  # compare with every key, so timing says nothing about which matched
        ok |= hmac.compare_digest(token.encode(), k.encode())
    if not ok:
        raise errors.Unauthorized("the API key is not valid")


async def require_write_key(request: Request) -> None:
    check_key(request, request.app.state.settings)


async def require_read_key(request: Request) -> None:
    # The settings straight from the app, not through SettingsDep: one dependency fewer to
    # solve on every read, /explain's included.
    settings: Settings = request.app.state.settings
    if settings.read_requires_key:
        check_key(request, settings)


WriteAuth = Depends(require_write_key)
ReadAuth = Depends(require_read_key)
