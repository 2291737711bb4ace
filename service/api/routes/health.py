from __future__ import annotations

import logging
from typing import Any

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse, Response

from service import db
from service.api.deps import KeyFirstRoute, ReadAnyAuth
from service.runtime.observability import metrics_body
from service.schemas import ErrorPublic, Health, Ready

router = APIRouter(tags=["health"], route_class=KeyFirstRoute)
log = logging.getLogger("xrl.service")


@router.get("/healthz")
async def healthz() -> Health:
    """The process is alive."""
    return Health(status="alive")


@router.head("/healthz", include_in_schema=False)
async def healthz_head() -> Response:
    return Response()


def _readiness(request: Request) -> tuple[int, dict[str, Any]]:
    engine, head = request.app.state.engine, request.app.state.head
    try:
        db.check_migrated(engine, head)
    except db.DatabaseBehind as e:
        return 503, {"detail": str(e)}
    except Exception as e:  # noqa: BLE001 - any driver error means "not ready"
        # The driver's words name hosts and ports: they go to the log, not to anyone asking.
        log.error("readiness check: database unreachable: %s: %s", type(e).__name__,
                  db.mask_passwords(str(e)).splitlines()[0] if str(e) else "")
        return 503, {"detail": "database unreachable"}
    return 200, {"status": "ready", "revision": head}


@router.get("/readyz", response_model=Ready,
            responses={503: {"model": ErrorPublic,
                             "description": "Database unreachable or behind."}})
def readyz(request: Request) -> Any:
    """The database is reachable and migrated to the newest schema."""
    status, body = _readiness(request)
    return JSONResponse(body, status_code=status) if status != 200 else Ready(**body)


@router.head("/readyz", include_in_schema=False)
def readyz_head(request: Request) -> Response:
    return Response(status_code=_readiness(request)[0])


@router.get("/metrics", include_in_schema=False, dependencies=[ReadAnyAuth])
def metrics() -> Response:
    """Prometheus metrics of this process, or of every worker (service.runtime.observability)."""
    body, content_type = metrics_body()
    return Response(body, media_type=content_type)
