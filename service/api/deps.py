"""Shared dependencies: settings, sessions, the agent cache, and API-key checks."""

from __future__ import annotations

import hmac
from collections.abc import AsyncIterator
from typing import Annotated

import anyio
from fastapi import Depends, Request
from sqlalchemy.orm import Session

from service import errors
from service.inference import AgentCache
from service.settings import Settings


async def get_app_settings(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


async def get_session(request: Request) -> AsyncIterator[Session]:
    """A session for one request. Made here: a new session does no I/O until its first query
    (in the route, in the thread pool). Closed in the thread pool, since handing its connection
    back may talk to the database, with a limiter of its own as FastAPI closes sync
    dependencies: a request waiting for a pool thread must not keep its connection from the
    requests that hold the threads. A sync generator would cost a trip to the thread pool
    for the opening as well, and a trip costs about as much as a small query."""
    session = request.app.state.sessions()
    try:
        yield session
    finally:
        with anyio.CancelScope(shield=True):
            await anyio.to_thread.run_sync(session.close, limiter=anyio.CapacityLimiter(1))


async def get_cache(request: Request) -> AgentCache:
    cache: AgentCache = request.app.state.cache
    return cache


SettingsDep = Annotated[Settings, Depends(get_app_settings)]
SessionDep = Annotated[Session, Depends(get_session)]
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


async def require_write_key(request: Request, settings: SettingsDep) -> None:
    check_key(request, settings)


async def require_read_key(request: Request, settings: SettingsDep) -> None:
    if settings.read_requires_key:
        check_key(request, settings)


WriteAuth = Depends(require_write_key)
ReadAuth = Depends(require_read_key)
