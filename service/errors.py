"""Specific errors, each mapped to a 4xx whose message uses the same words.

Invalid input answers 422 in FastAPI's own shape (`{"detail": [{"loc", "msg", "type"}]}`),
so clients see one format for schema errors and for the registry's checks; the rest answer
`{"detail": "..."}` with 401, 404 or 409 (413 comes from service.middleware).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from fastapi import FastAPI, Request
from fastapi.responses import JSONResponse


class ServiceError(Exception):
    status_code = 400

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message

    def body(self) -> dict[str, Any]:
        return {"detail": self.message}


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


class Unauthorized(ServiceError):
    status_code = 401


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


class MethodUnavailable(InvalidInput):
    type = "method_unavailable"


def install_handlers(app: FastAPI) -> None:
    @app.exception_handler(ServiceError)
    async def _service_error(_request: Request, exc: ServiceError) -> JSONResponse:
        headers = {"WWW-Authenticate": "Bearer"} if isinstance(exc, Unauthorized) else None
        return JSONResponse(exc.body(), status_code=exc.status_code, headers=headers)
