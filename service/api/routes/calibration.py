from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Query, Response
from starlette.concurrency import run_in_threadpool

from service.api.deps import AgentPath, DbDep, KeyFirstRoute, ReadAuth
from service.calibration.summary import SOURCES, calibration_of, reliability_png
from service.registry.rules import METHOD_ORDER
from service.schemas import (
    MAX_INT,
    CalibrationPublic,
    CalibrationSource,
    Method,
    MethodCalibration,
    StatementCounts,
    error_responses,
)

router = APIRouter(prefix="/v1/agents/{name}", tags=["calibration"], route_class=KeyFirstRoute,
                   dependencies=[ReadAuth],
                   responses=error_responses(401, 403, 404, 503))

VersionQuery = Annotated[int | None, Query(ge=1, le=MAX_INT, description="Default "
                                           "`production`, else `latest`.")]
MethodQuery = Annotated[Method | None, Query(description="One method (default all).")]
SourceQuery = Annotated[CalibrationSource | None, Query(
    description="`statements` (what /explain said for named episodes) or `episodes` (every "
                "step of reported episodes, scored before its counts were added); default both.")]


def _order(key: tuple[str, str]) -> tuple[int, int]:
    return SOURCES.index(key[0]), METHOD_ORDER.index(key[1])


@router.get("/calibration")
async def get_calibration(name: AgentPath, db: DbDep, version: VersionQuery = None,
                          method: MethodQuery = None,
                          source: SourceQuery = None) -> CalibrationPublic:
    """How well each method's stated probabilities matched the outcomes robots reported."""
    number, sums, counts = await db.run(calibration_of, name, version,
                                        None if method is None else [method],
                                        SOURCES if source is None else [source])
    data = [MethodCalibration.model_validate({"method": m, "source": src, "n": s.n,
                                              "brier": s.brier, "ece": s.ece, "bias": s.bias,
                                              "bins": s.table()})
            for (src, m), s in sorted(sums.items(), key=lambda kv: _order(kv[0]))]
    return CalibrationPublic(agent=name, version=number, data=data,
                             statements=StatementCounts(**counts))


@router.get("/calibration.png", response_class=Response,
            responses={200: {"content": {"image/png": {}},
                             "description": "The reliability diagram."}})
async def get_calibration_png(name: AgentPath, db: DbDep, version: VersionQuery = None,
                              method: MethodQuery = None,
                              source: CalibrationSource = "statements") -> Response:
    """The reliability diagram of each method (observed frequency against stated probability)."""
    number, sums, _ = await db.run(calibration_of, name, version,
                                   None if method is None else [method], [source])
    by_method = {m: s for (_, m), s in sorted(sums.items(), key=lambda kv: _order(kv[0]))}
    png = await run_in_threadpool(reliability_png, f"{name} v{number}: {source}", by_method)
    return Response(png, media_type="image/png")
