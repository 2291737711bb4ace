from http import HTTPStatus
from typing import Any, cast
from urllib.parse import quote

import httpx

from ...client import AuthenticatedClient, Client
from ...types import Response, UNSET
from ... import errors

from ...models.error_public import ErrorPublic
from ...models.http_validation_error import HTTPValidationError
from ...models.rating_create import RatingCreate
from ...models.rating_public import RatingPublic
from typing import cast



def _get_kwargs(
    *,
    body: RatingCreate,

) -> dict[str, Any]:
    headers: dict[str, Any] = {}


    

    

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/ratings",
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs



def _parse_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> ErrorPublic | HTTPValidationError | RatingPublic | None:
    if response.status_code == 201:
        response_201 = RatingPublic.from_dict(response.json())



        return response_201

    if response.status_code == 401:
        response_401 = ErrorPublic.from_dict(response.json())



        return response_401

    if response.status_code == 403:
        response_403 = ErrorPublic.from_dict(response.json())



        return response_403

    if response.status_code == 404:
        response_404 = ErrorPublic.from_dict(response.json())



        return response_404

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


def _build_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> Response[ErrorPublic | HTTPValidationError | RatingPublic]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    *,
    client: AuthenticatedClient | Client,
    body: RatingCreate,

) -> Response[ErrorPublic | HTTPValidationError | RatingPublic]:
    """ Add Rating

     Rate how useful an explanation read on an agent's page or live view was (1-5); the
    agent and version must exist (404), the state and action too (422). Where keys exist, a
    key with the read role on the agent.

    Args:
        body (RatingCreate): A rating of an explanation read on an agent's page or its live view.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorPublic | HTTPValidationError | RatingPublic]
     """


    kwargs = _get_kwargs(
        body=body,

    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)

def sync(
    *,
    client: AuthenticatedClient | Client,
    body: RatingCreate,

) -> ErrorPublic | HTTPValidationError | RatingPublic | None:
    """ Add Rating

     Rate how useful an explanation read on an agent's page or live view was (1-5); the
    agent and version must exist (404), the state and action too (422). Where keys exist, a
    key with the read role on the agent.

    Args:
        body (RatingCreate): A rating of an explanation read on an agent's page or its live view.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorPublic | HTTPValidationError | RatingPublic
     """


    return sync_detailed(
        client=client,
body=body,

    ).parsed

async def asyncio_detailed(
    *,
    client: AuthenticatedClient | Client,
    body: RatingCreate,

) -> Response[ErrorPublic | HTTPValidationError | RatingPublic]:
    """ Add Rating

     Rate how useful an explanation read on an agent's page or live view was (1-5); the
    agent and version must exist (404), the state and action too (422). Where keys exist, a
    key with the read role on the agent.

    Args:
        body (RatingCreate): A rating of an explanation read on an agent's page or its live view.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorPublic | HTTPValidationError | RatingPublic]
     """


    kwargs = _get_kwargs(
        body=body,

    )

    response = await client.get_async_httpx_client().request(
        **kwargs
    )

    return _build_response(client=client, response=response)

async def asyncio(
    *,
    client: AuthenticatedClient | Client,
    body: RatingCreate,

) -> ErrorPublic | HTTPValidationError | RatingPublic | None:
    """ Add Rating

     Rate how useful an explanation read on an agent's page or live view was (1-5); the
    agent and version must exist (404), the state and action too (422). Where keys exist, a
    key with the read role on the agent.

    Args:
        body (RatingCreate): A rating of an explanation read on an agent's page or its live view.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorPublic | HTTPValidationError | RatingPublic
     """


    return (await asyncio_detailed(
        client=client,
body=body,

    )).parsed
