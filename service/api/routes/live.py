from __future__ import annotations

from fastapi import APIRouter, Request, Response

from service import errors
from service.api.deps import AgentPath, KeyFirstRoute, ReadAuth
from service.live import LiveBoard
from service.schemas import LivePublic, error_responses

router = APIRouter(prefix="/v1/agents/{name}/live", tags=["explain"], route_class=KeyFirstRoute,
                   responses=error_responses(401, 403, 404))


@router.get("", dependencies=[ReadAuth], response_model=LivePublic,
            responses={304: {"description": "Unchanged since the ETag sent."}})
async def latest_explanation(name: AgentPath, request: Request) -> Response:
    """The latest explanation a robot asked for about this agent (any worker, any restart)."""
    board: LiveBoard = request.app.state.live
    latest = board.latest(name)
    if latest is None:
        raise errors.NotFound(f"no explanation of agent {name!r} has been asked for yet")
    etag, body = latest
    headers = {"ETag": etag, "Cache-Control": "no-cache"}
    if request.headers.get("if-none-match") == etag:
        return Response(status_code=304, headers=headers)
    return Response(body, media_type="application/json", headers=headers)
