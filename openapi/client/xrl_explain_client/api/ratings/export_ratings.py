from http import HTTPStatus
from typing import Any, cast
from urllib.parse import quote

import httpx

from ...client import AuthenticatedClient, Client
from ...types import Response, UNSET
from ... import errors

from ...models.error_public import ErrorPublic
from ...models.export_ratings_format import ExportRatingsFormat
from ...models.http_validation_error import HTTPValidationError
from ...models.ratings_public import RatingsPublic
from ...types import UNSET, Unset
from typing import cast



def _get_kwargs(
    *,
    agent: None | str | Unset = UNSET,
    format_: ExportRatingsFormat | Unset = ExportRatingsFormat.JSON,

) -> dict[str, Any]:
    

    

    params: dict[str, Any] = {}

    json_agent: None | str | Unset
    if isinstance(agent, Unset):
        json_agent = UNSET
    else:
        json_agent = agent
    params["agent"] = json_agent

    json_format_: str | Unset = UNSET
    if not isinstance(format_, Unset):
        json_format_ = format_.value

    params["format"] = json_format_


    params = {k: v for k, v in params.items() if v is not UNSET and v is not None}


    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/ratings",
        "params": params,
    }


    return _kwargs



def _parse_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> ErrorPublic | HTTPValidationError | RatingsPublic | None:
    if response.status_code == 200:
        response_200 = RatingsPublic.from_dict(response.json())



        return response_200

    if response.status_code == 401:
        response_401 = ErrorPublic.from_dict(response.json())



        return response_401

    if response.status_code == 403:
        response_403 = ErrorPublic.from_dict(response.json())



        return response_403

    if response.status_code == 408:
        response_408 = ErrorPublic.from_dict(response.json())



        return response_408

    if response.status_code == 413:
        response_413 = ErrorPublic.from_dict(response.json())



        return response_413

    if response.status_code == 422:
        response_422 = HTTPValidationError.from_dict(response.json())



        return response_422

    if response.status_code == 503:
        response_503 = ErrorPublic.from_dict(response.json())



        return response_503

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> Response[ErrorPublic | HTTPValidationError | RatingsPublic]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    *,
    client: AuthenticatedClient | Client,
    agent: None | str | Unset = UNSET,
    format_: ExportRatingsFormat | Unset = ExportRatingsFormat.JSON,

) -> Response[ErrorPublic | HTTPValidationError | RatingsPublic]:
    """ Export Ratings

     Export the ratings given outside studies (JSON or CSV), optionally of one agent: a key
    with the manage role on that agent (without `agent`, on every agent).

    Args:
        agent (None | str | Unset): Only this agent's ratings.
        format_ (ExportRatingsFormat | Unset):  Default: ExportRatingsFormat.JSON.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorPublic | HTTPValidationError | RatingsPublic]
     """


    kwargs = _get_kwargs(
        agent=agent,
format_=format_,

    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)

def sync(
    *,
    client: AuthenticatedClient | Client,
    agent: None | str | Unset = UNSET,
    format_: ExportRatingsFormat | Unset = ExportRatingsFormat.JSON,

) -> ErrorPublic | HTTPValidationError | RatingsPublic | None:
    """ Export Ratings

     Export the ratings given outside studies (JSON or CSV), optionally of one agent: a key
    with the manage role on that agent (without `agent`, on every agent).

    Args:
        agent (None | str | Unset): Only this agent's ratings.
        format_ (ExportRatingsFormat | Unset):  Default: ExportRatingsFormat.JSON.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorPublic | HTTPValidationError | RatingsPublic
     """


    return sync_detailed(
        client=client,
agent=agent,
format_=format_,

    ).parsed

async def asyncio_detailed(
    *,
    client: AuthenticatedClient | Client,
    agent: None | str | Unset = UNSET,
    format_: ExportRatingsFormat | Unset = ExportRatingsFormat.JSON,

) -> Response[ErrorPublic | HTTPValidationError | RatingsPublic]:
    """ Export Ratings

     Export the ratings given outside studies (JSON or CSV), optionally of one agent: a key
    with the manage role on that agent (without `agent`, on every agent).

    Args:
        agent (None | str | Unset): Only this agent's ratings.
        format_ (ExportRatingsFormat | Unset):  Default: ExportRatingsFormat.JSON.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorPublic | HTTPValidationError | RatingsPublic]
     """


    kwargs = _get_kwargs(
        agent=agent,
format_=format_,

    )

    response = await client.get_async_httpx_client().request(
        **kwargs
    )

    return _build_response(client=client, response=response)

async def asyncio(
    *,
    client: AuthenticatedClient | Client,
    agent: None | str | Unset = UNSET,
    format_: ExportRatingsFormat | Unset = ExportRatingsFormat.JSON,

) -> ErrorPublic | HTTPValidationError | RatingsPublic | None:
    """ Export Ratings

     Export the ratings given outside studies (JSON or CSV), optionally of one agent: a key
    with the manage role on that agent (without `agent`, on every agent).

    Args:
        agent (None | str | Unset): Only this agent's ratings.
        format_ (ExportRatingsFormat | Unset):  Default: ExportRatingsFormat.JSON.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorPublic | HTTPValidationError | RatingsPublic
     """


    return (await asyncio_detailed(
        client=client,
agent=agent,
format_=format_,

    )).parsed
