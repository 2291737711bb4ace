from http import HTTPStatus
from typing import Any, cast
from urllib.parse import quote

import httpx

from ...client import AuthenticatedClient, Client
from ...types import Response, UNSET
from ... import errors

from ...models.aliases_public import AliasesPublic
from ...models.error_public import ErrorPublic
from ...models.http_validation_error import HTTPValidationError
from typing import cast



def _get_kwargs(
    name: str,

) -> dict[str, Any]:
    

    

    

    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/agents/{name}/aliases".format(name=quote(str(name), safe=""),),
    }


    return _kwargs



def _parse_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> AliasesPublic | ErrorPublic | HTTPValidationError | None:
    if response.status_code == 200:
        response_200 = AliasesPublic.from_dict(response.json())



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


def _build_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> Response[AliasesPublic | ErrorPublic | HTTPValidationError]:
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

) -> Response[AliasesPublic | ErrorPublic | HTTPValidationError]:
    """ List Aliases

     List an agent's aliases, `latest` included.

    Args:
        name (str): The agent's name.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[AliasesPublic | ErrorPublic | HTTPValidationError]
     """


    kwargs = _get_kwargs(
        name=name,

    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)

def sync(
    name: str,
    *,
    client: AuthenticatedClient | Client,

) -> AliasesPublic | ErrorPublic | HTTPValidationError | None:
    """ List Aliases

     List an agent's aliases, `latest` included.

    Args:
        name (str): The agent's name.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        AliasesPublic | ErrorPublic | HTTPValidationError
     """


    return sync_detailed(
        name=name,
client=client,

    ).parsed

async def asyncio_detailed(
    name: str,
    *,
    client: AuthenticatedClient | Client,

) -> Response[AliasesPublic | ErrorPublic | HTTPValidationError]:
    """ List Aliases

     List an agent's aliases, `latest` included.

    Args:
        name (str): The agent's name.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[AliasesPublic | ErrorPublic | HTTPValidationError]
     """


    kwargs = _get_kwargs(
        name=name,

    )

    response = await client.get_async_httpx_client().request(
        **kwargs
    )

    return _build_response(client=client, response=response)

async def asyncio(
    name: str,
    *,
    client: AuthenticatedClient | Client,

) -> AliasesPublic | ErrorPublic | HTTPValidationError | None:
    """ List Aliases

     List an agent's aliases, `latest` included.

    Args:
        name (str): The agent's name.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        AliasesPublic | ErrorPublic | HTTPValidationError
     """


    return (await asyncio_detailed(
        name=name,
client=client,

    )).parsed
