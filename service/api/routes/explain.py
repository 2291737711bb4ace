from __future__ import annotations

import functools
import math
import time
from collections.abc import Sequence
from typing import Annotated

from fastapi import APIRouter, Body, Request, Response
from limits import RateLimitItem, RateLimitItemPerMinute
from starlette.concurrency import run_in_threadpool

from service import errors
from service.api.deps import CacheDep, KeyFirstRoute, ReadHandlerAuth, SettingsDep, allow, may
from service.calibration.answers import Calibration, batch_steps
from service.calibration.statements import check_steps
from service.explain import answer as answering
from service.explain import answers
from service.explain.answer import Answer, calibrated
from service.explain.batching import NetworkBatcher
from service.explain.cache import AgentCache, AnswerCache, Made
from service.explain.loaded import AgentDef, LoadedVersion
from service.explain.questions import (
    ANSWER_BYTES_PER_ACTION,
    ANSWER_BYTES_PER_STATE,
    ask,
    check_batch_size,
)
from service.keys import LOCAL
from service.registry.rules import lead_method
from service.runtime.inflight import InFlight
from service.runtime.observability import ANSWERS, EXPLAIN_SECONDS, child
from service.runtime.ratelimit import Limiter
from service.schemas import (
    EXPLAIN_EXAMPLES,
    ExplainBatchRequest,
    ExplainBatchResponse,
    ExplainRequest,
    ExplainResponse,
    error_responses,
)
from service.settings import Settings

router = APIRouter(prefix="/explain", tags=["explain"], dependencies=[ReadHandlerAuth],
                   route_class=KeyFirstRoute,
                   responses=error_responses(401, 403, 404, 408, 409, 413, 429, 500, 503))


@router.post("", response_model=ExplainResponse)
async def explain(body: Annotated[ExplainRequest, Body(openapi_examples=EXPLAIN_EXAMPLES)],
                  request: Request) -> Response:
    """Why the agent chose (or would choose) an action in a state, in one English sentence."""
    state = request.app.state
    await authorize(request, body.agent, body.episode_id, [body.step], "step")
    _, content = await answer(state.cache, state.answers, state.batcher, body, state.calibration)
    if may(request, "robot", body.agent):  # for /agents/{name}/live: the robots' questions
        state.live.record(body.agent, content)
    return Response(content, media_type="application/json")


@router.post("/batch", response_model=ExplainBatchResponse)
async def explain_batch(body: ExplainBatchRequest, cache: CacheDep, settings: SettingsDep,
                        request: Request) -> Response:
    """Explanations for many states in one vectorised call."""
    if len(body.states) > settings.max_batch_states:
        raise errors.BadShape("states", f"has {len(body.states)} states; at most "
                                        f"{settings.max_batch_states} per call (setting "
                                        "XRL_MAX_BATCH_STATES)")
    await authorize(request, body.agent, body.episode_id,
                    batch_steps(len(body.states), body.steps), "steps")
    # Reserved before it is computed, as estimated from the states and the actions compared
    # (the agent's, when it is loaded already), then set to the answer's size once made.
    in_flight: InFlight = request.app.state.in_flight
    k = len(set(body.actions)) if body.actions else cache.action_count(body.agent, 3)
    reserved = in_flight.reserve(min(settings.max_batch_answer_bytes, len(body.states) * (
        ANSWER_BYTES_PER_STATE + ANSWER_BYTES_PER_ACTION * k)))
    calibration: Calibration | None = request.app.state.calibration
    try:
        d, lv, made, content = await run_in_threadpool(answer_batch, cache, body, settings,
                                                       calibration)
        if body.episode_id is not None and calibration is not None:
            await calibration.record(d, lv, made, body.episode_id,
                                     batch_steps(len(body.states), body.steps))
    except BaseException:
        in_flight.release(reserved)
        raise
    in_flight.release(reserved)
    if may(request, "robot", body.agent):  # the batch's last answer is the latest asked
        last = made.row(made.count - 1)
        request.app.state.live.record(body.agent, lambda: answers.body(last, batch=False))
    return in_flight.response(content, in_flight.reserve(len(content), force=True))


@functools.cache
def _per_minute(n: int) -> RateLimitItem:
    return RateLimitItemPerMinute(n)


async def authorize(request: Request, agent: str, episode_id: str | None,
                    steps: Sequence[int | None], field: str) -> None:
    """What an /explain question needs of its key: `read` on the agent where reads need a key;
    with an `episode_id` (it records a statement per step) `robot` on the agent, steps below
    XRL_MAX_STATEMENTS_PER_EPISODE, and room in the key's statements of the last minute
    (XRL_MAX_STATEMENTS_PER_KEY_PER_MINUTE)."""
    settings: Settings = request.app.state.settings
    if settings.read_requires_key:
        allow(request, "read", agent)
    if episode_id is None:
        return
    key = allow(request, "robot", agent, "an episode_id (it records statements)")
    check_steps(steps, settings.max_statements_per_episode, field)
    if key is LOCAL:  # local mode: one user, no keys to tell apart
        return
    n = len(steps)
    cap = settings.max_statements_per_key_per_minute
    if n > cap:
        raise errors.BadShape("states", f"has {n} states with an episode_id; at most {cap} "
                                        "statements a minute per key (setting "
                                        "XRL_MAX_STATEMENTS_PER_KEY_PER_MINUTE)")
    limiter: Limiter = request.app.state.limiter
    wait = await limiter.wait(_per_minute(cap), "statements:" + key.id, take=True, cost=n)
    if wait:
        retry = max(1, math.ceil(wait))
        raise errors.TooManyRequests(
            f"{key.describe()} has recorded the {cap} statements a minute it may "
            f"(setting XRL_MAX_STATEMENTS_PER_KEY_PER_MINUTE); retry in {retry} s", retry)


async def answer(cache: AgentCache, made: AnswerCache, batcher: NetworkBatcher,
                 body: ExplainRequest,
                 calibration: Calibration | None = None) -> tuple[Answer, bytes]:
    """The answer to one question and its body, from the answer cache when it was asked
    before; with an `episode_id`, returned once its statement is committed."""
    row = await cache.stamps(body.agent)  # on the event loop: read after the request came
    if cache.loaded(body.agent, body.version, body.alias, row):
        d, lv = cache.get(body.agent, body.version, body.alias, row)
    else:  # reads the registry and builds the model: in the thread pool, the loop goes on
        d, lv = await run_in_threadpool(cache.get, body.agent, body.version, body.alias, row)
    a, content = await _answer(d, lv, row[2], made, batcher, body, calibration)
    if body.episode_id is not None and calibration is not None:
        await calibration.record(d, lv, a, body.episode_id, [body.step])
    return a, content


async def _answer(d: AgentDef, lv: LoadedVersion, memory_stamp: int, made: AnswerCache,
                  batcher: NetworkBatcher, body: ExplainRequest,
                  calibration: Calibration | None) -> tuple[Answer, bytes]:
    start = time.perf_counter()
    key = None
    if d.discrete and isinstance(body.state, int | str):  # an id or label: small, exact keys
        # The actions compared are a set (answers list them in the agent's order) and the
        # methods an ordered set: the key holds each once, whatever the request repeats. The
        # calibration sums change only with episodes, which move the memory stamp.
        key = (lv.token, lv.memory_stamp, body.state, body.chosen_action,
               tuple(sorted(set(body.actions or ()))), tuple(dict.fromkeys(body.methods or ())),
               body.style)
        kept: Made | None = made.get(key)
        child(ANSWERS, "hit" if kept is not None else "miss").inc()
        if kept is not None:
            _observe(d, lv, body.methods, start)
            return kept.answer, kept.body
    summary = calibration.summary(d, lv, memory_stamp) if calibration is not None else None
    chosen = [body.chosen_action] if body.chosen_action is not None else None
    asked = ask(d, lv, [body.state], body.actions, chosen, body.methods, False, body.style,
                summary)
    # A Q-network's questions waiting together share one forward pass (the batcher).
    a = calibrated(d, await batcher.explain(d, lv, asked), summary)
    content = answers.body(a, batch=False)
    _observe(d, lv, body.methods, start)
    if key is not None:
        made.put(key, Made(a, content))
    return a, content


def answer_batch(cache: AgentCache, body: ExplainBatchRequest, settings: Settings,
                 calibration: Calibration | None = None) -> tuple[
                     AgentDef, LoadedVersion, Answer, bytes]:
    """The answer to an /explain/batch question and its body (in the thread pool: a large
    batch takes a while)."""
    d, lv = cache.get(body.agent, body.version, body.alias)
    check_batch_size(d, body.states, body.actions, settings.max_batch_observation_bytes,
                     settings.max_batch_answer_bytes)
    start = time.perf_counter()
    summary = calibration.summary(d, lv, lv.memory_stamp) if calibration is not None else None
    asked = ask(d, lv, body.states, body.actions, body.chosen_actions, body.methods, True,
                body.style, summary)
    a = answering.explain(d, lv, asked, summary)
    content = answers.body(a, batch=True)
    _observe(d, lv, body.methods, start)
    return d, lv, a, content


def _observe(d: AgentDef, lv: LoadedVersion, methods: Sequence[str] | None,
             start: float) -> None:
    lead = lead_method(methods, d.default_method, lv.methods)
    child(EXPLAIN_SECONDS, lead).observe(time.perf_counter() - start)
