from http import HTTPStatus
from typing import Any, cast
from urllib.parse import quote

import httpx

from ...client import AuthenticatedClient, Client
from ...types import Response, UNSET
from ... import errors

from ...models.episodes_public import EpisodesPublic
from ...models.error_public import ErrorPublic
from ...models.http_validation_error import HTTPValidationError
from ...types import UNSET, Unset
from typing import cast



def _get_kwargs(
    name: str,
    *,
    skip: int | Unset = 0,
    limit: int | Unset = 100,

) -> dict[str, Any]:
    

    

    params: dict[str, Any] = {}

    params["skip"] = skip

    params["limit"] = limit


    params = {k: v for k, v in params.items() if v is not UNSET and v is not None}


    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/agents/{name}/episodes".format(name=quote(str(name), safe=""),),
        "params": params,
    }


    return _kwargs



def _parse_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> EpisodesPublic | ErrorPublic | HTTPValidationError | None:
    if response.status_code == 200:
        response_200 = EpisodesPublic.from_dict(response.json())



        return response_200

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

    if response.status_code == 409:
        response_409 = ErrorPublic.from_dict(response.json())



        return response_409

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


def _build_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> Response[EpisodesPublic | ErrorPublic | HTTPValidationError]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    name: str,
    *,
    client: AuthenticatedClient | Client,
    skip: int | Unset = 0,
    limit: int | Unset = 100,

) -> Response[EpisodesPublic | ErrorPublic | HTTPValidationError]:
    """ List Episodes

     List the episodes reported for an agent, oldest first.

    Args:
        name (str): The agent's name.
        skip (int | Unset):  Default: 0.
        limit (int | Unset):  Default: 100.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[EpisodesPublic | ErrorPublic | HTTPValidationError]
     """


    kwargs = _get_kwargs(
        name=name,
skip=skip,
limit=limit,

    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)

def sync(
    name: str,
    *,
    client: AuthenticatedClient | Client,
    skip: int | Unset = 0,
    limit: int | Unset = 100,

) -> EpisodesPublic | ErrorPublic | HTTPValidationError | None:
    """ List Episodes

     List the episodes reported for an agent, oldest first.

    Args:
        name (str): The agent's name.
        skip (int | Unset):  Default: 0.
        limit (int | Unset):  Default: 100.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        EpisodesPublic | ErrorPublic | HTTPValidationError
     """


    return sync_detailed(
        name=name,
client=client,
skip=skip,
limit=limit,

    ).parsed

async def asyncio_detailed(
    name: str,
    *,
    client: AuthenticatedClient | Client,
    skip: int | Unset = 0,
    limit: int | Unset = 100,

) -> Response[EpisodesPublic | ErrorPublic | HTTPValidationError]:
    """ List Episodes

     List the episodes reported for an agent, oldest first.

    Args:
        name (str): The agent's name.
        skip (int | Unset):  Default: 0.
        limit (int | Unset):  Default: 100.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[EpisodesPublic | ErrorPublic | HTTPValidationError]
     """


    kwargs = _get_kwargs(
        name=name,
skip=skip,
limit=limit,

    )

    response = await client.get_async_httpx_client().request(
        **kwargs
    )

    return _build_response(client=client, response=response)

async def asyncio(
    name: str,
    *,
    client: AuthenticatedClient | Client,
    skip: int | Unset = 0,
    limit: int | Unset = 100,

) -> EpisodesPublic | ErrorPublic | HTTPValidationError | None:
    """ List Episodes

     List the episodes reported for an agent, oldest first.

    Args:
        name (str): The agent's name.
        skip (int | Unset):  Default: 0.
        limit (int | Unset):  Default: 100.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        EpisodesPublic | ErrorPublic | HTTPValidationError
     """


    return (await asyncio_detailed(
        name=name,
client=client,
skip=skip,
limit=limit,

    )).parsed
