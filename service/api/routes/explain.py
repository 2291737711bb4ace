from __future__ import annotations

import time
from collections.abc import Sequence

from fastapi import APIRouter, FastAPI, Request, Response
from fastapi.exceptions import RequestValidationError
from pydantic import ValidationError
from starlette.routing import Route

from service import errors, inference
from service.api.deps import CacheDep, ReadAuth, SettingsDep, check_key
from service.observability import ANSWERS, EXPLAIN_SECONDS, child
from service.schemas import (
    ExplainBatchRequest,
    ExplainBatchResponse,
    ExplainRequest,
    ExplainResponse,
    error_responses,
)

router = APIRouter(prefix="/explain", tags=["explain"],
                   responses=error_responses(401, 404, 408, 409, 413, 500, 503))


@router.post("", response_model=ExplainResponse)
async def explain(body: ExplainRequest, request: Request) -> Response:
    """Why the agent chose (or would choose) an action in a state, in one English sentence."""
    return await answer(request, body)


async def explain_fast(request: Request) -> Response:
    """POST /explain as served: the route above without FastAPI's per-request machinery.

    The route above stays the documented one (the spec, the SDK); this plain Starlette
    endpoint, placed before it (see `install_fast_path`), parses the same model with the same
    errors and calls the same `answer`. FastAPI's body and dependency handling is most of
    what a cached answer costs, and /explain is what robots call after every action.
    """
    request.scope["route"] = FAST_ROUTE  # as FastAPI's routes do: metrics label by template
    try:
        body = ExplainRequest.model_validate_json(await request.body())
    except ValidationError as e:
        raise RequestValidationError(
            [{**err, "loc": ("body", *err["loc"])} for err in e.errors()]) from None
    return await answer(request, body)


FAST_ROUTE = Route("/explain", explain_fast, methods=["POST"], name="explain")


def install_fast_path(app: FastAPI) -> None:
    """Serve POST /explain through `explain_fast`, ahead of the documented route."""
    app.router.routes.insert(0, FAST_ROUTE)


async def answer(request: Request, body: ExplainRequest) -> Response:
    """The explanation of one state, from the answer cache when it was asked before."""
    state = request.app.state
    if state.settings.read_requires_key:
        check_key(request, state.settings)  # before the database is asked anything
    cache: inference.AgentCache = state.cache
    answers: inference.AnswerCache = state.answers
    row = await cache.stamps(body.agent)
    d, lv = cache.get(body.agent, body.version, body.alias, row)
    start = time.perf_counter()
    key = None
    if d.discrete and isinstance(body.state, int | str):  # an id or label: small, exact keys
        key = (lv.token, lv.memory_stamp, body.state, body.chosen_action,
               tuple(body.actions or ()), tuple(body.methods or ()), body.style)
        content = answers.get(key)
        child(ANSWERS, "hit" if content is not None else "miss").inc()
        if content is not None:
            _observe(d, lv, body.methods, start)
            return Response(content, media_type="application/json")
    chosen = [body.chosen_action] if body.chosen_action is not None else None
    asked = inference.ask(d, lv, [body.state], body.actions, chosen, body.methods, batch=False)
    if d.discrete:
        content = inference.answers(d, lv, asked, body.style)[0]
    else:  # a Q-network: the questions waiting together share one forward pass
        content = await state.batcher.answer(d, lv, asked, body.style)
    _observe(d, lv, body.methods, start)
    if key is not None:
        answers.put(key, content)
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
    child(EXPLAIN_SECONDS, lead).observe(time.perf_counter() - start)
