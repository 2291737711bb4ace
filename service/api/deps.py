"""Shared dependencies: settings, sessions, the agent cache, and API-key checks."""

from __future__ import annotations

import hmac
from collections.abc import Iterator
from typing import Annotated

from fastapi import Depends, Request
from sqlalchemy.orm import Session

from service import errors
from service.inference import AgentCache
from service.settings import Settings


async def get_app_settings(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


def get_session(request: Request) -> Iterator[Session]:
    with request.app.state.sessions() as session:
        yield session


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
