from http import HTTPStatus
from typing import Any, cast
from urllib.parse import quote

import httpx

from ...client import AuthenticatedClient, Client
from ...types import Response, UNSET
from ... import errors

from ...models.artifact_table import ArtifactTable
from ...models.error_public import ErrorPublic
from ...models.get_table_format import GetTableFormat
from ...models.get_table_kind import GetTableKind
from ...models.http_validation_error import HTTPValidationError
from ...types import UNSET, Unset
from typing import cast



def _get_kwargs(
    name: str,
    number: int,
    kind: GetTableKind,
    *,
    format_: GetTableFormat | Unset = GetTableFormat.JSON,

) -> dict[str, Any]:
    

    

    params: dict[str, Any] = {}

    json_format_: str | Unset = UNSET
    if not isinstance(format_, Unset):
        json_format_ = format_.value

    params["format"] = json_format_


    params = {k: v for k, v in params.items() if v is not UNSET and v is not None}


    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/agents/{name}/versions/{number}/tables/{kind}".format(name=quote(str(name), safe=""),number=quote(str(number), safe=""),kind=quote(str(kind), safe=""),),
        "params": params,
    }


    return _kwargs



def _parse_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> ArtifactTable | ErrorPublic | HTTPValidationError | None:
    if response.status_code == 200:
        response_200 = ArtifactTable.from_dict(response.json())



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

    if response.status_code == 500:
        response_500 = ErrorPublic.from_dict(response.json())



        return response_500

    if response.status_code == 503:
        response_503 = ErrorPublic.from_dict(response.json())



        return response_503

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> Response[ArtifactTable | ErrorPublic | HTTPValidationError]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    name: str,
    number: int,
    kind: GetTableKind,
    *,
    client: AuthenticatedClient | Client,
    format_: GetTableFormat | Unset = GetTableFormat.JSON,

) -> Response[ArtifactTable | ErrorPublic | HTTPValidationError]:
    """ Get Table

     Read a version's table: Q, P or memory counts (T_t, T_s, as episodes left them).

    Args:
        name (str): The agent's name.
        number (int):
        kind (GetTableKind):
        format_ (GetTableFormat | Unset):  Default: GetTableFormat.JSON.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ArtifactTable | ErrorPublic | HTTPValidationError]
     """


    kwargs = _get_kwargs(
        name=name,
number=number,
kind=kind,
format_=format_,

    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)

def sync(
    name: str,
    number: int,
    kind: GetTableKind,
    *,
    client: AuthenticatedClient | Client,
    format_: GetTableFormat | Unset = GetTableFormat.JSON,

) -> ArtifactTable | ErrorPublic | HTTPValidationError | None:
    """ Get Table

     Read a version's table: Q, P or memory counts (T_t, T_s, as episodes left them).

    Args:
        name (str): The agent's name.
        number (int):
        kind (GetTableKind):
        format_ (GetTableFormat | Unset):  Default: GetTableFormat.JSON.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ArtifactTable | ErrorPublic | HTTPValidationError
     """


    return sync_detailed(
        name=name,
number=number,
kind=kind,
client=client,
format_=format_,

    ).parsed

async def asyncio_detailed(
    name: str,
    number: int,
    kind: GetTableKind,
    *,
    client: AuthenticatedClient | Client,
    format_: GetTableFormat | Unset = GetTableFormat.JSON,

) -> Response[ArtifactTable | ErrorPublic | HTTPValidationError]:
    """ Get Table

     Read a version's table: Q, P or memory counts (T_t, T_s, as episodes left them).

    Args:
        name (str): The agent's name.
        number (int):
        kind (GetTableKind):
        format_ (GetTableFormat | Unset):  Default: GetTableFormat.JSON.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ArtifactTable | ErrorPublic | HTTPValidationError]
     """


    kwargs = _get_kwargs(
        name=name,
number=number,
kind=kind,
format_=format_,

    )

    response = await client.get_async_httpx_client().request(
        **kwargs
    )

    return _build_response(client=client, response=response)

async def asyncio(
    name: str,
    number: int,
    kind: GetTableKind,
    *,
    client: AuthenticatedClient | Client,
    format_: GetTableFormat | Unset = GetTableFormat.JSON,

) -> ArtifactTable | ErrorPublic | HTTPValidationError | None:
    """ Get Table

     Read a version's table: Q, P or memory counts (T_t, T_s, as episodes left them).

    Args:
        name (str): The agent's name.
        number (int):
        kind (GetTableKind):
        format_ (GetTableFormat | Unset):  Default: GetTableFormat.JSON.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ArtifactTable | ErrorPublic | HTTPValidationError
     """


    return (await asyncio_detailed(
        name=name,
number=number,
kind=kind,
client=client,
format_=format_,

    )).parsed
