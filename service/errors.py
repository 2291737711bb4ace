"""Specific errors, each mapped to a 4xx whose message uses the same words.

Invalid input answers 422 in FastAPI's own shape (`{"detail": [{"loc", "msg", "type"}]}`),
so clients see one format for schema errors and for the registry's checks; the rest answer
`{"detail": "..."}` with 401, 404 or 409 (413 comes from service.runtime.middleware).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, Response
from fastapi.routing import APIRoute
from sqlalchemy.exc import DataError, InterfaceError, OperationalError
from starlette.exceptions import HTTPException as StarletteHTTPException

log = logging.getLogger("xrl.service")


class ServiceError(Exception):
    status_code = 400

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message

    def body(self) -> dict[str, Any]:
        return {"detail": self.message}

    def headers(self) -> dict[str, str] | None:
        return None


class NotFound(ServiceError):
    status_code = 404


class UnknownAgent(NotFound):
    def __init__(self, name: str):
        super().__init__(f"unknown agent {name!r}")


class UnknownVersion(NotFound):
    def __init__(self, agent: str, number: int):
        super().__init__(f"agent {agent!r} has no version {number}")


class UnknownAlias(NotFound):
    def __init__(self, agent: str, alias: str):
        super().__init__(f"agent {agent!r} has no alias {alias!r}")


class NoVersion(NotFound):
    def __init__(self, agent: str):
        super().__init__(f"agent {agent!r} has no version yet; add one with "
                         f"POST /v1/agents/{agent}/versions")


class Conflict(ServiceError):
    status_code = 409


class AgentExists(Conflict):
    def __init__(self, name: str):
        super().__init__(f"an agent named {name!r} already exists")


class ShuttingDown(ServiceError):
    """The worker is stopping (SIGTERM): its forward passes are stopped, new ones refused."""

    status_code = 503

    def headers(self) -> dict[str, str] | None:
        return {"Retry-After": "1"}


class UnsupportedMediaType(ServiceError):
    status_code = 415


class Unauthorized(ServiceError):
    status_code = 401

    def headers(self) -> dict[str, str] | None:
        return {"WWW-Authenticate": "Bearer"}


class Forbidden(ServiceError):
    """A valid key without the role the request needs on its agent."""

    status_code = 403


class TooManyRequests(ServiceError):
    status_code = 429

    def __init__(self, message: str, retry_after: int):
        super().__init__(message)
        self.retry_after = retry_after

    def headers(self) -> dict[str, str] | None:
        return {"Retry-After": str(self.retry_after)}


class TooManyAuthFailures(TooManyRequests):
    def __init__(self, retry_after: int):
        super().__init__(f"too many requests with a missing or wrong API key from this address "
                         f"(setting XRL_AUTH_FAILURES_PER_MINUTE); retry in {retry_after} s",
                         retry_after)


class InvalidInput(ServiceError):
    """A value that passed the schema but not the registry's checks: 422 naming the field."""

    status_code = 422
    type = "invalid"

    def __init__(self, field: str | Sequence[str | int], message: str):
        super().__init__(message)
        self.loc = [field] if isinstance(field, str) else list(field)

    def body(self) -> dict[str, Any]:
        where = ".".join(str(x) for x in self.loc)
        return {"detail": [{"loc": ["body", *self.loc], "msg": f"{where}: {self.message}",
                            "type": self.type}]}


class UnknownAction(InvalidInput):
    type = "unknown_action"

    def __init__(self, action: object, allowed: Sequence[str],
                 field: str | Sequence[str | int] = "action"):
        super().__init__(field, f"unknown action {action!r}; expected one of {list(allowed)}")


class StateOutOfRange(InvalidInput):
    type = "state_out_of_range"

    def __init__(self, state: object, n: int, labels: Sequence[str] | None,
                 field: str | Sequence[str | int] = "state"):
        hint = f" or one of the labels {list(labels)}" if labels else ""
        super().__init__(field, f"state {state!r} is out of range; expected an integer "
                                f"from 0 to {n - 1}{hint}")


class BadShape(InvalidInput):
    type = "bad_shape"


class NonFinite(InvalidInput):
    type = "non_finite"

    def __init__(self, field: str | Sequence[str | int]):
        super().__init__(field, "contains NaN or infinite numbers; expected finite numbers")


class BadArtifact(InvalidInput):
    type = "bad_artifact"


class NonFiniteOutput(InvalidInput):
    type = "non_finite"


class MethodUnavailable(InvalidInput):
    type = "method_unavailable"


UNKNOWN_FIELD = "unknown field: the request's schema has no such field (misspelt?)"


def install_handlers(app: FastAPI, routes: Sequence[APIRoute],
                     union_tags: frozenset[str] = frozenset()) -> None:
    """Every error the app answers, in one shape per kind. `routes`: the API's routes (a 405
    names every method of the path); `union_tags`: the tags of tagged unions in the schemas,
    which 422 messages leave out of the field's path."""
    from service.registry.artifacts import ArtifactCorrupt
    from xrl_core.extras import MissingExtra

    @app.exception_handler(ServiceError)
    async def _service_error(_request: Request, exc: ServiceError) -> JSONResponse:
        return JSONResponse(exc.body(), status_code=exc.status_code, headers=exc.headers())

    @app.exception_handler(RequestValidationError)
    async def _validation(_request: Request, exc: RequestValidationError) -> JSONResponse:
        # FastAPI's shape, each message naming its field, without echoing the input back.
        detail = []
        for e in exc.errors():
            loc = [x for x in e.get("loc", ()) if x != "body" and x not in union_tags] or ["body"]
            where = ".".join(str(x) for x in loc)
            msg = (UNKNOWN_FIELD if e.get("type") == "extra_forbidden" else e.get("msg"))
            detail.append({"loc": list(e.get("loc", ())), "msg": f"{where}: {msg}",
                           "type": e.get("type", "invalid")})
        return JSONResponse({"detail": detail}, status_code=422)

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(request: Request, exc: StarletteHTTPException) -> Response:
        if exc.status_code == 405:
            # Starlette names only the first route that matched the path; a path served by
            # several routes (GET and POST /v1/agents) allows all of their methods.
            path = request.url.path
            allowed = {m for route in routes if route.path_regex.match(path)
                       for m in route.methods or () if m != "HEAD"}
            headers = {**(exc.headers or {}), "Allow": ", ".join(sorted(allowed))}
            exc = StarletteHTTPException(405, exc.detail, headers=headers)
        elif exc.status_code == 400:  # a body that is not JSON (bad UTF-8, say): bad input
            return JSONResponse({"detail": [{
                "loc": ["body"], "msg": f"body: could not be parsed ({exc.detail})",
                "type": "body_unparsable"}]}, status_code=422)
        return await http_exception_handler(request, exc)

    @app.exception_handler(DataError)
    async def _unstorable(_request: Request, exc: DataError) -> JSONResponse:
        # A value the database refuses to store or compare (PostgreSQL text cannot hold NUL
        # characters, say): the client's input, and nothing was written (the transaction is
        # rolled back with its session).
        reason = str(exc.orig).splitlines()[0] if exc.orig is not None else "invalid value"
        return JSONResponse({"detail": f"a value in the request cannot be stored: {reason}"},
                            status_code=422)

    @app.exception_handler(OperationalError)
    @app.exception_handler(InterfaceError)
    async def _database_down(_request: Request, exc: Exception) -> JSONResponse:
        # The database is unreachable (network, disk, server down): not the client's fault,
        # and worth retrying. The pool drops broken connections, so recovery needs no restart.
        log.error("database unavailable: %s", exc)
        return JSONResponse({"detail": "the database is unavailable; retry shortly"},
                            status_code=503, headers={"Retry-After": "5"})

    @app.exception_handler(ArtifactCorrupt)
    async def _corrupt(_request: Request, exc: ArtifactCorrupt) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=500)

    @app.exception_handler(MissingExtra)
    async def _missing_extra(_request: Request, exc: MissingExtra) -> JSONResponse:
        # This install serves without an extra that the request's agent needs: the operator's
        # to add, the same words as the command line's.
        return JSONResponse({"detail": str(exc)}, status_code=501)
