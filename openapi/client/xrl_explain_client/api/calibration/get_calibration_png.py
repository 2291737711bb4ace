from http import HTTPStatus
from typing import Any, cast
from urllib.parse import quote

import httpx

from ...client import AuthenticatedClient, Client
from ...types import Response, UNSET
from ... import errors

from ...models.error_public import ErrorPublic
from ...models.get_calibration_png_method_type_0 import GetCalibrationPngMethodType0
from ...models.get_calibration_png_source import GetCalibrationPngSource
from ...models.http_validation_error import HTTPValidationError
from ...types import UNSET, Unset
from typing import cast



def _get_kwargs(
    name: str,
    *,
    version: int | None | Unset = UNSET,
    method: GetCalibrationPngMethodType0 | None | Unset = UNSET,
    source: GetCalibrationPngSource | Unset = GetCalibrationPngSource.STATEMENTS,

) -> dict[str, Any]:
    

    

    params: dict[str, Any] = {}

    json_version: int | None | Unset
    if isinstance(version, Unset):
        json_version = UNSET
    else:
        json_version = version
    params["version"] = json_version

    json_method: None | str | Unset
    if isinstance(method, Unset):
        json_method = UNSET
    elif isinstance(method, GetCalibrationPngMethodType0):
        json_method = method.value
    else:
        json_method = method
    params["method"] = json_method

    json_source: str | Unset = UNSET
    if not isinstance(source, Unset):
        json_source = source.value

    params["source"] = json_source


    params = {k: v for k, v in params.items() if v is not UNSET and v is not None}


    _kwargs: dict[str, Any] = {
        "method": "get",
        "url": "/v1/agents/{name}/calibration.png".format(name=quote(str(name), safe=""),),
        "params": params,
    }


    return _kwargs



def _parse_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> ErrorPublic | HTTPValidationError | None:
    if response.status_code == 401:
        response_401 = ErrorPublic.from_dict(response.json())



        return response_401

    if response.status_code == 403:
        response_403 = ErrorPublic.from_dict(response.json())



        return response_403

    if response.status_code == 404:
        response_404 = ErrorPublic.from_dict(response.json())



        return response_404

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


def _build_response(*, client: AuthenticatedClient | Client, response: httpx.Response) -> Response[ErrorPublic | HTTPValidationError]:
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
    version: int | None | Unset = UNSET,
    method: GetCalibrationPngMethodType0 | None | Unset = UNSET,
    source: GetCalibrationPngSource | Unset = GetCalibrationPngSource.STATEMENTS,

) -> Response[ErrorPublic | HTTPValidationError]:
    """ Get Calibration Png

     The reliability diagram of each method (observed frequency against stated probability).

    Args:
        name (str): The agent's name.
        version (int | None | Unset): Default `production`, else `latest`.
        method (GetCalibrationPngMethodType0 | None | Unset): One method (default all).
        source (GetCalibrationPngSource | Unset):  Default: GetCalibrationPngSource.STATEMENTS.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorPublic | HTTPValidationError]
     """


    kwargs = _get_kwargs(
        name=name,
version=version,
method=method,
source=source,

    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)

def sync(
    name: str,
    *,
    client: AuthenticatedClient | Client,
    version: int | None | Unset = UNSET,
    method: GetCalibrationPngMethodType0 | None | Unset = UNSET,
    source: GetCalibrationPngSource | Unset = GetCalibrationPngSource.STATEMENTS,

) -> ErrorPublic | HTTPValidationError | None:
    """ Get Calibration Png

     The reliability diagram of each method (observed frequency against stated probability).

    Args:
        name (str): The agent's name.
        version (int | None | Unset): Default `production`, else `latest`.
        method (GetCalibrationPngMethodType0 | None | Unset): One method (default all).
        source (GetCalibrationPngSource | Unset):  Default: GetCalibrationPngSource.STATEMENTS.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorPublic | HTTPValidationError
     """


    return sync_detailed(
        name=name,
client=client,
version=version,
method=method,
source=source,

    ).parsed

async def asyncio_detailed(
    name: str,
    *,
    client: AuthenticatedClient | Client,
    version: int | None | Unset = UNSET,
    method: GetCalibrationPngMethodType0 | None | Unset = UNSET,
    source: GetCalibrationPngSource | Unset = GetCalibrationPngSource.STATEMENTS,

) -> Response[ErrorPublic | HTTPValidationError]:
    """ Get Calibration Png

     The reliability diagram of each method (observed frequency against stated probability).

    Args:
        name (str): The agent's name.
        version (int | None | Unset): Default `production`, else `latest`.
        method (GetCalibrationPngMethodType0 | None | Unset): One method (default all).
        source (GetCalibrationPngSource | Unset):  Default: GetCalibrationPngSource.STATEMENTS.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorPublic | HTTPValidationError]
     """


    kwargs = _get_kwargs(
        name=name,
version=version,
method=method,
source=source,

    )

    response = await client.get_async_httpx_client().request(
        **kwargs
    )

    return _build_response(client=client, response=response)

async def asyncio(
    name: str,
    *,
    client: AuthenticatedClient | Client,
    version: int | None | Unset = UNSET,
    method: GetCalibrationPngMethodType0 | None | Unset = UNSET,
    source: GetCalibrationPngSource | Unset = GetCalibrationPngSource.STATEMENTS,

) -> ErrorPublic | HTTPValidationError | None:
    """ Get Calibration Png

     The reliability diagram of each method (observed frequency against stated probability).

    Args:
        name (str): The agent's name.
        version (int | None | Unset): Default `production`, else `latest`.
        method (GetCalibrationPngMethodType0 | None | Unset): One method (default all).
        source (GetCalibrationPngSource | Unset):  Default: GetCalibrationPngSource.STATEMENTS.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorPublic | HTTPValidationError
     """


    return (await asyncio_detailed(
        name=name,
client=client,
version=version,
method=method,
source=source,

    )).parsed
