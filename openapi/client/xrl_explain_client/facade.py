"""XrlExplain: the service in a few calls, over the generated client (sync and async).

Each call returns the response model of the generated client, or raises one typed exception
per kind of error with the service's own message:

    from xrl_explain_client.facade import XrlExplain

    xrl = XrlExplain("http://127.0.0.1:8000", api_key=None)
    answer = xrl.explain("navigation-deterministic", "room 0", chosen_action="right")
    print(answer.explanation)
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from http import HTTPStatus
from io import BytesIO
from pathlib import Path
from typing import Any, TypeVar

import httpx

from .api.agents import create_agent, get_agent, update_agent
from .api.episodes import report_episodes as report_episodes_api
from .api.explain import explain as explain_api
from .api.explain import explain_batch as explain_batch_api
from .api.versions import add_network_version as add_network_version_api
from .client import AuthenticatedClient, Client
from .models import (
    AgentCreate,
    AgentPublic,
    AgentUpdate,
    BodyAddNetworkVersion,
    EpisodeIn,
    EpisodesIn,
    EpisodesResult,
    ExplainBatchRequest,
    ExplainBatchResponse,
    ExplainRequest,
    ExplainResponse,
    VersionPublic,
)
from .types import File, Response

T = TypeVar("T")


class XrlError(Exception):
    """An error answer of the service: `status` and the service's `message`."""

    def __init__(self, status: int, message: str, body: Any = None):
        super().__init__(f"{status}: {message}")
        self.status = status
        self.message = message
        self.body = body


class InvalidInput(XrlError):
    """422: the request does not fit the agent or the schema; `errors` names each field."""

    @property
    def errors(self) -> list[dict[str, Any]]:
        detail = self.body.get("detail") if isinstance(self.body, dict) else None
        return detail if isinstance(detail, list) else []


class Unauthorized(XrlError):
    """401: a missing or wrong API key."""


class Forbidden(XrlError):
    """403: the API key lacks the role this needs on the agent (read, robot or manage)."""


class NotFound(XrlError):
    """404: an unknown agent, version, alias or episode."""


class Conflict(XrlError):
    """409: the name exists, or an episode_id was re-sent with other content."""


class PayloadTooLarge(XrlError):
    """413: the body is over the service's limit."""


class RateLimited(XrlError):
    """429: over the rate limit; retry after `retry_after` seconds."""

    retry_after: float | None = None


class Unavailable(XrlError):
    """503 (or no answer at all): the service or its database is down; retry shortly."""


class ServerError(XrlError):
    """Any other 5xx."""


_BY_STATUS: dict[int, type[XrlError]] = {401: Unauthorized, 403: Forbidden, 404: NotFound,
                                         409: Conflict,
                                         413: PayloadTooLarge, 422: InvalidInput,
                                         429: RateLimited, 503: Unavailable}


def error_of(status: int, content: bytes, headers: Any = None) -> XrlError:
    """The typed exception of an error answer."""
    try:
        body: Any = json.loads(content)
    except ValueError:
        body = content.decode(errors="replace")
    detail = body.get("detail") if isinstance(body, dict) else body
    if isinstance(detail, list):
        message = "; ".join(str(d.get("msg", d)) if isinstance(d, dict) else str(d)
                            for d in detail)
    else:
        message = str(detail)
    cls = _BY_STATUS.get(status, ServerError if status >= 500 else XrlError)
    err = cls(status, message, body)
    if isinstance(err, RateLimited) and headers is not None and headers.get("retry-after"):
        err.retry_after = float(headers["retry-after"])
    return err


def _result(response: Response[Any], kind: type[T]) -> T:
    if HTTPStatus.OK <= response.status_code < 300 and isinstance(response.parsed, kind):
        return response.parsed
    raise error_of(int(response.status_code), response.content, response.headers)


def jsonable(state: Any) -> Any:
    """A state as JSON: an id, a label, a base64 PNG, or an array (numpy's included)."""
    if hasattr(state, "tolist"):
        return state.tolist()
    return state


def _explain_body(agent: str, state: Any, options: dict[str, Any]) -> ExplainRequest:
    return ExplainRequest.from_dict({"agent": agent, "state": jsonable(state),
                                     **{k: v for k, v in options.items() if v is not None}})


def _batch_body(agent: str, states: Sequence[Any], options: dict[str, Any]
                ) -> ExplainBatchRequest:
    return ExplainBatchRequest.from_dict({
        "agent": agent, "states": [jsonable(s) for s in states],
        **{k: v for k, v in options.items() if v is not None}})


def _episodes_body(episodes: Sequence[EpisodeIn | dict[str, Any]]) -> EpisodesIn:
    return EpisodesIn(episodes=[e if isinstance(e, EpisodeIn) else EpisodeIn.from_dict(e)
                                for e in episodes])


def _network_body(model: bytes | Path | str, architecture: str, spec: dict[str, Any] | None,
                  probes: list[dict[str, Any]] | Path | str | None, aliases: Sequence[str],
                  description: str) -> BodyAddNetworkVersion:
    data = model if isinstance(model, bytes) else Path(model).read_bytes()
    if isinstance(probes, Path | str):
        probes_text = Path(probes).read_text()
    else:
        probes_text = json.dumps(probes) if probes else ""
    file = File(payload=BytesIO(data), file_name="model.onnx",
                mime_type="application/octet-stream")
    body = BodyAddNetworkVersion(architecture=architecture, spec=json.dumps(spec or {}),
                                 probes=probes_text, aliases=",".join(aliases),
                                 description=description)
    if architecture == "onnx":
        body.model = file
    else:
        body.weights = file
    return body


def _client(base_url: str, api_key: str | None, timeout: float) -> Client | AuthenticatedClient:
    t = httpx.Timeout(timeout)
    if api_key:
        return AuthenticatedClient(base_url=base_url, token=api_key, timeout=t)
    return Client(base_url=base_url, timeout=t)


class XrlExplain:
    """The service at `base_url`, with the bearer `api_key` for writes (None: local mode)."""

    def __init__(self, base_url: str, api_key: str | None = None, timeout: float = 10.0):
        self.client = _client(base_url, api_key, timeout)

    def __enter__(self) -> XrlExplain:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self.client.get_httpx_client().close()

    def _call(self, fn: Any, kind: type[T], *args: Any, **kw: Any) -> T:
        try:
            return _result(fn(*args, client=self.client, **kw), kind)
        except httpx.TransportError as e:
            raise Unavailable(0, f"the service cannot be reached: {e}") from e

    def explain(self, agent: str, state: Any, *, chosen_action: str | None = None,
                version: int | None = None, alias: str | None = None,
                actions: list[str] | None = None, methods: list[str] | None = None,
                style: str | None = None) -> ExplainResponse:
        """Why the agent chooses (or `chosen_action` is) the action for `state`."""
        body = _explain_body(agent, state, {
            "chosen_action": chosen_action, "version": version, "alias": alias,
            "actions": actions, "methods": methods, "style": style})
        return self._call(explain_api.sync_detailed, ExplainResponse, body=body)

    def explain_batch(self, agent: str, states: Sequence[Any], *,
                      chosen_actions: list[str] | None = None, version: int | None = None,
                      alias: str | None = None, actions: list[str] | None = None,
                      methods: list[str] | None = None,
                      style: str | None = None) -> ExplainBatchResponse:
        """Explanations of many states in one call."""
        body = _batch_body(agent, states, {
            "chosen_actions": chosen_actions, "version": version, "alias": alias,
            "actions": actions, "methods": methods, "style": style})
        return self._call(explain_batch_api.sync_detailed, ExplainBatchResponse, body=body)

    def report_episodes(self, agent: str,
                        episodes: Sequence[EpisodeIn | dict[str, Any]]) -> EpisodesResult:
        """Report finished episodes (idempotent by episode_id: retry freely)."""
        return self._call(report_episodes_api.sync_detailed, EpisodesResult, agent,
                          body=_episodes_body(episodes))

    def register_agent(self, agent: AgentCreate | dict[str, Any]) -> AgentPublic:
        """Register an agent (its words, observation, actions and parameters)."""
        body = agent if isinstance(agent, AgentCreate) else AgentCreate.from_dict(agent)
        return self._call(create_agent.sync_detailed, AgentPublic, body=body)

    def get_agent(self, name: str) -> AgentPublic:
        return self._call(get_agent.sync_detailed, AgentPublic, name)

    def update_agent(self, name: str, **changes: Any) -> AgentPublic:
        """Change an agent's words and parameters (PATCH: only those given)."""
        return self._call(update_agent.sync_detailed, AgentPublic, name,
                          body=AgentUpdate.from_dict(changes))

    def add_network_version(self, agent: str, model: bytes | Path | str, *,
                            architecture: str = "onnx", spec: dict[str, Any] | None = None,
                            probes: list[dict[str, Any]] | Path | str | None = None,
                            aliases: Sequence[str] = (),
                            description: str = "") -> VersionPublic:
        """Upload a Q-network: an ONNX file (or, with a known architecture, safetensors)."""
        body = _network_body(model, architecture, spec, probes, aliases, description)
        return self._call(add_network_version_api.sync_detailed, VersionPublic, agent,
                          body=body)


class AsyncXrlExplain:
    """XrlExplain for asyncio: the same calls, awaited."""

    def __init__(self, base_url: str, api_key: str | None = None, timeout: float = 10.0):
        self.client = _client(base_url, api_key, timeout)

    async def __aenter__(self) -> AsyncXrlExplain:
        return self

    async def __aexit__(self, *exc: object) -> None:
        await self.aclose()

    async def aclose(self) -> None:
        await self.client.get_async_httpx_client().aclose()

    async def _call(self, fn: Any, kind: type[T], *args: Any, **kw: Any) -> T:
        try:
            return _result(await fn(*args, client=self.client, **kw), kind)
        except httpx.TransportError as e:
            raise Unavailable(0, f"the service cannot be reached: {e}") from e

    async def explain(self, agent: str, state: Any, *, chosen_action: str | None = None,
                      version: int | None = None, alias: str | None = None,
                      actions: list[str] | None = None, methods: list[str] | None = None,
                      style: str | None = None) -> ExplainResponse:
        body = _explain_body(agent, state, {
            "chosen_action": chosen_action, "version": version, "alias": alias,
            "actions": actions, "methods": methods, "style": style})
        return await self._call(explain_api.asyncio_detailed, ExplainResponse, body=body)

    async def explain_batch(self, agent: str, states: Sequence[Any], *,
                            chosen_actions: list[str] | None = None,
                            version: int | None = None, alias: str | None = None,
                            actions: list[str] | None = None,
                            methods: list[str] | None = None,
                            style: str | None = None) -> ExplainBatchResponse:
        body = _batch_body(agent, states, {
            "chosen_actions": chosen_actions, "version": version, "alias": alias,
            "actions": actions, "methods": methods, "style": style})
        return await self._call(explain_batch_api.asyncio_detailed, ExplainBatchResponse,
                                body=body)

    async def report_episodes(self, agent: str,
                              episodes: Sequence[EpisodeIn | dict[str, Any]]) -> EpisodesResult:
        return await self._call(report_episodes_api.asyncio_detailed, EpisodesResult, agent,
                                body=_episodes_body(episodes))

    async def register_agent(self, agent: AgentCreate | dict[str, Any]) -> AgentPublic:
        body = agent if isinstance(agent, AgentCreate) else AgentCreate.from_dict(agent)
        return await self._call(create_agent.asyncio_detailed, AgentPublic, body=body)

    async def update_agent(self, name: str, **changes: Any) -> AgentPublic:
        return await self._call(update_agent.asyncio_detailed, AgentPublic, name,
                                body=AgentUpdate.from_dict(changes))

    async def add_network_version(self, agent: str, model: bytes | Path | str, *,
                                  architecture: str = "onnx",
                                  spec: dict[str, Any] | None = None,
                                  probes: list[dict[str, Any]] | Path | str | None = None,
                                  aliases: Sequence[str] = (),
                                  description: str = "") -> VersionPublic:
        body = _network_body(model, architecture, spec, probes, aliases, description)
        return await self._call(add_network_version_api.asyncio_detailed, VersionPublic,
                                agent, body=body)
