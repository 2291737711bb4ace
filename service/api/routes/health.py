from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse, Response

from service import db
from service.runtime.observability import metrics_body
from service.schemas import ErrorPublic, Health, Ready

router = APIRouter(tags=["health"])


@router.get("/healthz")
async def healthz() -> Health:
    """The process is alive."""
    return Health(status="alive")


@router.get("/readyz", response_model=Ready,
            responses={503: {"model": ErrorPublic,
                             "description": "Database unreachable or behind."}})
def readyz(request: Request) -> Any:
    """The database is reachable and migrated to the newest schema."""
    engine, head = request.app.state.engine, request.app.state.head
    try:
        db.check_migrated(engine, head)
    except db.DatabaseBehind as e:
        return JSONResponse({"detail": str(e)}, status_code=503)
    except Exception as e:  # noqa: BLE001 - any driver error means "not ready"
        return JSONResponse({"detail": f"database unreachable: {type(e).__name__}: {e}"},
                            status_code=503)
    return Ready(status="ready", revision=head)


@router.get("/metrics", include_in_schema=False)
def metrics() -> Response:
    """Prometheus metrics of this process, or of every worker (service.runtime.observability)."""
    body, content_type = metrics_body()
    return Response(body, media_type=content_type)
