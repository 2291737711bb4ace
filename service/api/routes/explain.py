from __future__ import annotations

import time
from collections.abc import Sequence

from fastapi import APIRouter, Response

from service import errors, inference
from service.api.deps import CacheDep, ReadAuth, SettingsDep
from service.observability import EXPLAIN_SECONDS
from service.schemas import (
    ExplainBatchRequest,
    ExplainBatchResponse,
    ExplainRequest,
    ExplainResponse,
    error_responses,
)

router = APIRouter(prefix="/explain", tags=["explain"],
                   responses=error_responses(401, 404, 408, 409, 413, 500, 503))


@router.post("", response_model=ExplainResponse, dependencies=[ReadAuth])
async def explain(body: ExplainRequest, cache: CacheDep) -> Response:
    """Why the agent chose (or would choose) an action in a state, in one English sentence."""
    d, lv = cache.get(body.agent, body.version, body.alias)
    chosen = [body.chosen_action] if body.chosen_action is not None else None
    start = time.perf_counter()
    content = inference.explain(d, lv, [body.state], body.actions, chosen, body.methods,
                                body.style, batch=False)
    _observe(d, lv, body.methods, start)
    return Response(content, media_type="application/json")


@router.post("/batch", response_model=ExplainBatchResponse, dependencies=[ReadAuth])
def explain_batch(body: ExplainBatchRequest, cache: CacheDep, settings: SettingsDep) -> Response:
    """Explanations for many states in one vectorised call."""
    if len(body.states) > settings.max_batch_states:
        raise errors.BadShape("states", f"has {len(body.states)} states; at most "
                                        f"{settings.max_batch_states} per call")
    d, lv = cache.get(body.agent, body.version, body.alias)
    start = time.perf_counter()
    content = inference.explain(d, lv, body.states, body.actions, body.chosen_actions,
                                body.methods, body.style, batch=True)
    _observe(d, lv, body.methods, start)
    return Response(content, media_type="application/json")


def _observe(d: inference.AgentDef, lv: inference.LoadedVersion, methods: Sequence[str] | None,
             start: float) -> None:
    lead = methods[0] if methods else (d.default_method if d.default_method in lv.methods
                                       else "introspection")
    EXPLAIN_SECONDS.labels(lead).observe(time.perf_counter() - start)
