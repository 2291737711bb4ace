"""Read back what a version stores: its Q-table, P-table and memory counts."""

from __future__ import annotations

import io
from typing import Annotated, Literal

import numpy as np
from fastapi import APIRouter, Path, Query
from fastapi.responses import Response
from sqlalchemy.orm import Session

from service.api.deps import AgentPath, DbDep, KeyFirstRoute, ReadAuth
from service.registry import crud
from service.schemas import MAX_INT, ArtifactTable, error_responses

router = APIRouter(prefix="/v1/agents/{name}/versions/{number}/tables", tags=["versions"],
                   route_class=KeyFirstRoute,
                   responses=error_responses(401, 403, 404, 408, 413, 500, 503))

TableKind = Literal["q_table", "p_table", "t_total", "t_success"]


@router.get("/{kind}", dependencies=[ReadAuth], response_model=ArtifactTable, responses={
    200: {"content": {"application/x-npy": {}},
          "description": "The table as JSON, or as a .npy file with format=npy."}})
async def get_table(name: AgentPath, number: Annotated[int, Path(ge=1, le=MAX_INT)],
                    kind: TableKind, db: DbDep,
                    format: Literal["json", "npy"] = Query("json")) -> Response:
    """Read a version's table: Q, P or memory counts (T_t, T_s, as episodes left them)."""
    def work(s: Session) -> tuple[str, np.ndarray]:
        agent = crud.get_agent(s, name)
        return agent.name, crud.read_table(s, agent, number, kind)
    agent, table = await db.run(work)
    if format == "npy":
        buf = io.BytesIO()
        np.save(buf, table, allow_pickle=False)
        return Response(buf.getvalue(), media_type="application/x-npy", headers={
            "Content-Disposition": f'attachment; filename="{agent}-v{number}-{kind}.npy"'})
    body = ArtifactTable(agent=agent, version=number, kind=kind, shape=list(table.shape),
                         data=table.tolist())
    return Response(body.model_dump_json(), media_type="application/json")
